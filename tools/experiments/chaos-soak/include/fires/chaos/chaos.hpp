// fires/chaos/chaos.hpp — the chaos soak's logic without I/O (tools/experiments/chaos-soak): the
// seeded fault schedule, recovery per fault, the curves after each recovery, and the summary.
// chaos_soak_main.cpp only wires it to the real graph (fires launch, signals, a tap on fuser/pose).
//
// A fault is a SIGKILL or a SIGSTOP of one non-source node. A stopped node is never continued:
// the launcher's health check finds its heartbeats missing after health_check_timeout, kills it
// and restarts it — what would happen to a node hung for real. Faults come one at a time, each
// once the previous one has recovered (or given up on), so every recovery belongs to one fault.
// Recovery of a fault = fault → the first valid fused pose (`fuser/pose`) whose frame was captured
// after the fault (source_ns > fault), as received by the soak.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace fires::chaos {

enum class FaultKind { Kill, Stop };
const char* to_string(FaultKind k);

struct PlannedFault {
  /// Planned time from the start of the soak (graph ready), seconds; a fault waits for the
  /// previous one's recovery, so it may happen later.
  double at_s = 0;
  std::string node;
  FaultKind kind = FaultKind::Kill;
  bool operator==(const PlannedFault&) const = default;
};

struct ScheduleOptions {
  double seconds = 600;
  std::uint64_t seed = 1;
  /// Nodes to fault; each gets at least one fault when the run has room for as many.
  std::vector<std::string> nodes;
  /// No fault in the first warmup_s (the graph settles) nor in the last cooldown_s (curves after
  /// the last fault are drawn then).
  double warmup_s = 6;
  double cooldown_s = 15;
  /// Planned time between faults, seconds.
  double spacing_s = 9.5;
  /// Share of stops among the faults (the rest are kills); at least one of each when ≥ 2 faults.
  double stop_share = 0.3;
};

/// Faults in time order: the nodes in one seeded order, repeated (so a node's faults are
/// nodes × spacing apart — with 7 nodes at 9.5 s, 66.5 s, beyond the launcher's 60 s restart
/// window even after a stop's 5 s health timeout, so the restart backoff does not build up),
/// kinds drawn with the seed. Same options, same schedule.
/// Throws std::invalid_argument for no nodes, seconds/spacing ≤ 0 or a share outside [0, 1].
std::vector<PlannedFault> make_schedule(const ScheduleOptions& o);

/// A fault as it happened.
struct Fault {
  std::string node;
  FaultKind kind = FaultKind::Kill;
  std::int64_t at_ns = 0;
  /// First valid fused pose captured after the fault, receive time; nullopt = not recovered.
  std::optional<std::int64_t> recovered_ns;
  /// The node's first message on its own output (or _stats) after its restart; nullopt = none seen.
  std::optional<std::int64_t> node_back_ns;
  std::optional<double> recovery_s() const;
};

/// Nearest-rank percentile of values (p in [0, 1]); nullopt when empty.
std::optional<double> percentile(std::vector<double> values, double p);

struct Percentiles {
  std::size_t n = 0;
  std::optional<double> p50, p95, max;
};
Percentiles summarize(const std::vector<Fault>& faults, std::optional<FaultKind> kind);

/// Tracks the open fault: feed it every fused pose and every curve as they arrive.
class RecoveryTracker {
 public:
  /// Starts a fault (the previous one must be closed: recovered() or give_up()).
  void fault(const std::string& node, FaultKind kind, std::int64_t at_ns);
  /// A fused pose: receive time, the frame's capture time (envelope source_ns), valid flag.
  void pose(std::int64_t receive_ns, std::int64_t source_ns, bool valid);
  /// A message from the faulted node itself after the fault (its own output or _stats).
  void node_output(const std::string& node, std::int64_t receive_ns);
  /// A finished curve: receive time and the stroke's begin (the curve's begin_ns).
  void curve(std::int64_t receive_ns, std::int64_t stroke_begin_ns);
  /// The open fault is recovered (its pose seen); true also when no fault is open.
  bool recovered() const;
  /// Ends the open fault unrecovered (recovery_ns stays empty).
  void give_up();

  const std::vector<Fault>& faults() const { return faults_; }
  /// Curves whose stroke began after fault i's recovery and before the next fault.
  std::vector<int> curves_after_each() const;
  /// Curves whose stroke began after the last fault's recovery.
  int curves_after_last_fault() const;
  /// Curves received before t_ns.
  int curves_received_before(std::int64_t t_ns) const;
  /// Curves received in total.
  int curves() const { return static_cast<int>(curves_.size()); }

 private:
  std::vector<Fault> faults_;
  bool open_ = false;
  struct Curve {
    std::int64_t receive_ns, begin_ns;
  };
  std::vector<Curve> curves_;
};

/// One recorded topic's accounting against its publisher (from `fires info --json` and the
/// launcher's summary).
struct TopicAccount {
  std::string topic;
  std::uint64_t stored = 0, lost = 0, overflow = 0;
  /// The recorder's published count (known once the stream ended cleanly and its publisher was
  /// never restarted in between).
  std::optional<std::uint64_t> published;
  /// The publisher's own final count (its last _stats / heartbeat), when it never restarted.
  std::optional<std::uint64_t> publisher_messages;
};

struct CountsCheck {
  bool consistent = true;
  /// Topics checked: published known.
  int checked = 0;
  /// Topics whose publisher was restarted (published unknown): not checkable.
  int unknown = 0;
  std::vector<std::string> problems;  // one sentence each
};
/// stored + lost + overflow == published for every topic whose published is known, and
/// published == the publisher's own count where both are known.
CountsCheck check_counts(const std::vector<TopicAccount>& topics);

}  // namespace fires::chaos
