// The chaos soak's logic (fires/chaos/chaos.hpp): schedule, recovery tracking, counts check.
#include "fires/chaos/chaos.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace fires::chaos {

const char* to_string(FaultKind k) { return k == FaultKind::Kill ? "kill" : "stop"; }

std::vector<PlannedFault> make_schedule(const ScheduleOptions& o) {
  if (o.nodes.empty()) throw std::invalid_argument("chaos schedule: no nodes to fault");
  if (!(o.seconds > 0) || !(o.spacing_s > 0))
    throw std::invalid_argument("chaos schedule: seconds and spacing must be > 0");
  if (!(o.stop_share >= 0 && o.stop_share <= 1))
    throw std::invalid_argument("chaos schedule: stop share outside [0, 1]");
  const double span = o.seconds - o.warmup_s - o.cooldown_s;
  if (span < 0) return {};
  const auto count = static_cast<std::size_t>(std::floor(span / o.spacing_s)) + 1;
  std::mt19937_64 rng(o.seed);
  std::vector<std::string> order = o.nodes;
  std::shuffle(order.begin(), order.end(), rng);
  std::bernoulli_distribution stop(o.stop_share);
  std::vector<PlannedFault> out;
  for (std::size_t i = 0; i < count; ++i)
    out.push_back({o.warmup_s + static_cast<double>(i) * o.spacing_s, order[i % order.size()],
                   stop(rng) ? FaultKind::Stop : FaultKind::Kill});
  // At least one of each kind when there is room (and a share that allows it).
  if (out.size() >= 2 && o.stop_share > 0 && o.stop_share < 1) {
    auto has = [&](FaultKind k) {
      return std::any_of(out.begin(), out.end(), [k](const PlannedFault& f) { return f.kind == k; });
    };
    if (!has(FaultKind::Stop)) out[1].kind = FaultKind::Stop;
    if (!has(FaultKind::Kill)) out[0].kind = FaultKind::Kill;
  }
  return out;
}

std::optional<double> Fault::recovery_s() const {
  if (!recovered_ns) return std::nullopt;
  return static_cast<double>(*recovered_ns - at_ns) * 1e-9;
}

std::optional<double> percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::nullopt;
  std::sort(v.begin(), v.end());
  // Nearest rank: the smallest value with at least p of the values at or below it.
  const auto rank = static_cast<std::size_t>(std::ceil(std::clamp(p, 0.0, 1.0) * static_cast<double>(v.size())));
  return v[std::max<std::size_t>(rank, 1) - 1];
}

Percentiles summarize(const std::vector<Fault>& faults, std::optional<FaultKind> kind) {
  std::vector<double> r;
  Percentiles p;
  for (const auto& f : faults) {
    if (kind && f.kind != *kind) continue;
    ++p.n;
    if (auto s = f.recovery_s()) r.push_back(*s);
  }
  p.p50 = percentile(r, 0.5);
  p.p95 = percentile(r, 0.95);
  p.max = percentile(r, 1.0);
  return p;
}

void RecoveryTracker::fault(const std::string& node, FaultKind kind, std::int64_t at_ns) {
  if (open_) throw std::logic_error("RecoveryTracker: a fault is still open");
  Fault f;
  f.node = node;
  f.kind = kind;
  f.at_ns = at_ns;
  faults_.push_back(f);
  open_ = true;
}

void RecoveryTracker::pose(std::int64_t receive_ns, std::int64_t source_ns, bool valid) {
  if (!open_ || !valid) return;
  auto& f = faults_.back();
  if (source_ns <= f.at_ns) return;  // captured before the fault: still in flight, proves nothing
  f.recovered_ns = receive_ns;
  open_ = false;
}

void RecoveryTracker::node_output(const std::string& node, std::int64_t receive_ns) {
  for (auto it = faults_.rbegin(); it != faults_.rend(); ++it)
    if (it->node == node) {
      if (!it->node_back_ns && receive_ns > it->at_ns) it->node_back_ns = receive_ns;
      return;
    }
}

void RecoveryTracker::curve(std::int64_t receive_ns, std::int64_t stroke_begin_ns) {
  curves_.push_back({receive_ns, stroke_begin_ns});
}

bool RecoveryTracker::recovered() const { return !open_; }

void RecoveryTracker::give_up() { open_ = false; }

std::vector<int> RecoveryTracker::curves_after_each() const {
  std::vector<int> out(faults_.size(), 0);
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    if (!faults_[i].recovered_ns) continue;
    const auto from = *faults_[i].recovered_ns;
    const auto to = i + 1 < faults_.size() ? faults_[i + 1].at_ns : INT64_MAX;
    for (const auto& c : curves_)
      if (c.begin_ns > from && c.begin_ns < to && c.receive_ns < to) ++out[i];
  }
  return out;
}

int RecoveryTracker::curves_after_last_fault() const {
  if (faults_.empty()) return curves();
  if (!faults_.back().recovered_ns) return 0;
  const auto from = *faults_.back().recovered_ns;
  return static_cast<int>(
      std::count_if(curves_.begin(), curves_.end(), [from](const Curve& c) { return c.begin_ns > from; }));
}

int RecoveryTracker::curves_received_before(std::int64_t t_ns) const {
  return static_cast<int>(
      std::count_if(curves_.begin(), curves_.end(), [t_ns](const Curve& c) { return c.receive_ns < t_ns; }));
}

CountsCheck check_counts(const std::vector<TopicAccount>& topics) {
  CountsCheck c;
  for (const auto& t : topics) {
    if (!t.published) {
      ++c.unknown;
      continue;
    }
    ++c.checked;
    const auto accounted = t.stored + t.lost + t.overflow;
    if (accounted != *t.published) {
      c.consistent = false;
      c.problems.push_back(t.topic + ": stored " + std::to_string(t.stored) + " + lost " + std::to_string(t.lost) +
                           " + overflow " + std::to_string(t.overflow) + " != published " +
                           std::to_string(*t.published));
    }
    if (t.publisher_messages && *t.publisher_messages != *t.published) {
      c.consistent = false;
      c.problems.push_back(t.topic + ": the recorder counted " + std::to_string(*t.published) +
                           " published, the publisher's own stats say " + std::to_string(*t.publisher_messages));
    }
  }
  return c;
}

}  // namespace fires::chaos
