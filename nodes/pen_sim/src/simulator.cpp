#include "fires/pen_sim/simulator.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "fires/firmware_sim/protocol.hpp"

namespace fires::pen_sim {

using namespace fires::firmware_sim;
using namespace fires::motion;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::int64_t kHostPollNs = 20'000'000;  // host open/close and termios checks
constexpr std::int64_t kSettingsCheckNs = 100'000'000;
constexpr double kUartBytesPerSecond = kBaud / 10.0;  // 8N1: 10 bits per byte

/// Minimal JSON object builder for the log lines.
class J {
 public:
  J& k(const char* key) {
    s_ += first_ ? "{\"" : ",\"";
    first_ = false;
    s_ += key;
    s_ += "\":";
    return *this;
  }
  J& num(const char* key, double v) {
    k(key);
    if (!std::isfinite(v)) {
      s_ += "null";
      return *this;
    }
    char b[40];
    std::snprintf(b, sizeof b, "%.10g", v);
    s_ += b;
    return *this;
  }
  J& integer(const char* key, long long v) {
    k(key);
    s_ += std::to_string(v);
    return *this;
  }
  J& uint(const char* key, unsigned long long v) {
    k(key);
    s_ += std::to_string(v);
    return *this;
  }
  J& boolean(const char* key, bool v) {
    k(key);
    s_ += v ? "true" : "false";
    return *this;
  }
  J& str(const char* key, const std::string& v) {
    k(key);
    s_ += '"';
    for (char c : v) {
      if (c == '"' || c == '\\') s_ += '\\';
      if (static_cast<unsigned char>(c) < 0x20) continue;
      s_ += c;
    }
    s_ += '"';
    return *this;
  }
  template <class V>
  J& vec(const char* key, const V& v, int n) {
    k(key);
    s_ += '[';
    for (int i = 0; i < n; ++i) {
      char b[40];
      std::snprintf(b, sizeof b, "%.10g", static_cast<double>(v[i]));
      if (i) s_ += ',';
      s_ += b;
    }
    s_ += ']';
    return *this;
  }
  J& raw(const char* key, const std::string& json) {
    k(key);
    s_ += json;
    return *this;
  }
  std::string done() {
    if (first_) return "{}";
    s_.push_back('}');
    return std::move(s_);
  }

 private:
  std::string s_;
  bool first_ = true;
};

const char* command_name(unsigned char b) {
  if (b == kCmdStart) return "BT_START";
  if (b == kCmdStop) return "BT_STOP";
  return "unknown";
}

}  // namespace

Simulator::Simulator(SimConfig cfg, Hooks hooks)
    : cfg_(std::move(cfg)),
      hooks_(std::move(hooks)),
      motion_(PenMotion::from_spec(cfg_.motion)),
      imu_(cfg_.imu),
      fw_(cfg_.timing),
      faults_(cfg_.faults),
      garble_rng_(cfg_.faults.seed ^ 0xA5A5A5A5ull) {
  if (!(cfg_.rate_hz > 0 && cfg_.rate_hz <= 10000)) throw std::invalid_argument("rate must be in (0, 10000] Hz");
  if (!(cfg_.time_scale > 0 && cfg_.time_scale <= 1000)) throw std::invalid_argument("time scale must be in (0, 1000]");
  if (!(std::abs(cfg_.clock_ppm) < 1e5)) throw std::invalid_argument("clock error must be below 100000 ppm");
  if (!(cfg_.duration_s >= 0)) throw std::invalid_argument("duration must be ≥ 0 s");
  if (!(cfg_.reappear_after_s > 0)) throw std::invalid_argument("reappear-after must be > 0 s");
  for (const auto& [t, hold] : cfg_.power_presses)
    if (!(t >= 0) || !(hold > 0)) throw std::invalid_argument("power presses need times ≥ 0 s and holds > 0 s");
  for (double t : cfg_.disconnect_at)
    if (!(t >= 0)) throw std::invalid_argument("disconnect times must be ≥ 0 s");
  std::sort(cfg_.disconnect_at.begin(), cfg_.disconnect_at.end());
  for (const auto& [t, hold] : cfg_.power_presses) {
    power_events_.emplace_back(t, true);
    power_events_.emplace_back(t + hold, false);
  }
  std::stable_sort(power_events_.begin(), power_events_.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  period_ = 1.0 / (cfg_.rate_hz * (1 + cfg_.clock_ppm * 1e-6));
  fw_.on_transition([this](const Transition& tr) { transition(tr); });
  if (!cfg_.log_path.empty()) {
    log_tmp_ = cfg_.log_path + ".tmp" + std::to_string(::getpid());
    log_ = std::fopen(log_tmp_.c_str(), "w");
    if (!log_)
      throw std::invalid_argument("cannot write the ground-truth log " + cfg_.log_path + ": " + std::strerror(errno));
  }
}

Simulator::~Simulator() {
  if (log_) {
    std::fclose(log_);
    std::error_code ec;
    std::filesystem::remove(log_tmp_, ec);  // an unfinished run leaves no partial log behind
  }
}

void Simulator::log_line(const std::string& json) {
  if (!log_) return;
  std::fputs(json.c_str(), log_);
  std::fputc('\n', log_);
}

void Simulator::start(std::int64_t now_ns, std::int64_t motion_origin_ns) {
  start_ns_ = now_ns;
  tokens_ns_ = now_ns;
  last_now_ = now_ns;
  const std::int64_t origin = cfg_.motion_origin_ns ? cfg_.motion_origin_ns
                              : motion_origin_ns    ? motion_origin_ns
                                                    : now_ns;
  motion_offset_ = static_cast<double>(now_ns - origin) * 1e-9 * cfg_.time_scale;
  started_ = true;
  J j;
  j.str("ev", "start")
      .integer("start_ns", start_ns_)
      .num("time_scale", cfg_.time_scale)
      .num("rate_hz", cfg_.rate_hz)
      .num("clock_ppm", cfg_.clock_ppm)
      .num("period_s", period_)
      .str("motion", cfg_.motion)
      .integer("motion_origin_ns", origin)
      .num("motion_offset_s", motion_offset_)
      .num("idle_timeout_s", cfg_.timing.idle_timeout_s)
      .num("long_press_s", cfg_.timing.long_press_s)
      .num("init_s", cfg_.timing.init_s)
      .num("drop_rate", cfg_.faults.drop_rate)
      .num("bit_flip_rate", cfg_.faults.bit_flip_rate)
      .num("dup_rate", cfg_.faults.dup_rate)
      .integer("bursts", cfg_.faults.bursts)
      .num("jitter_s", cfg_.faults.jitter_s)
      .uint("seed", cfg_.faults.seed)
      .vec("accel_scale_bias",
           std::array<double, 4>{cfg_.imu.accel.scale, cfg_.imu.accel.bias.x(), cfg_.imu.accel.bias.y(),
                                 cfg_.imu.accel.bias.z()},
           4)
      .vec("gravity", cfg_.imu.gravity, 3);
  log_line(j.done());
  service(now_ns);
}

void Simulator::transition(const Transition& tr) {
  ++sum_.transitions;
  J j;
  j.str("ev", "state")
      .num("t", tr.t)
      .integer("ns", wall(tr.t))
      .str("from", to_string(tr.from))
      .str("to", to_string(tr.to))
      .str("cause", tr.cause)
      .str("led", to_string(led_for(tr.to)));
  log_line(j.done());
  if (hooks_.info)
    hooks_.info(std::string("state ") + to_string(tr.from) + " -> " + to_string(tr.to) + " (" + tr.cause + "), LED " +
                to_string(led_for(tr.to)));
  if (tr.to == PowerState::Streaming) next_sample_t_ = tr.t + period_;
}

double Simulator::next_button_change(double t) const {
  const auto& ev = motion_.button_events();
  if (ev.empty()) return kInf;
  const double m = motion_t(t);
  const double d = motion_.duration();
  if (motion_.loops() && d > 0) {
    const double base = std::floor(m / d) * d;
    const double r = m - base;
    for (const auto& e : ev)
      if (e.t > r + 1e-9) return base + e.t - motion_offset_;
    return base + d + ev.front().t - motion_offset_;
  }
  for (const auto& e : ev)
    if (e.t > m + 1e-9) return e.t - motion_offset_;
  return kInf;
}

void Simulator::emit_imu(double t) {
  ImuRecord r;
  r.packet = packet_index_++;
  r.n = imu_n_++;
  r.counter = static_cast<std::uint8_t>(r.n & 0xFF);
  r.t = t;
  r.motion_t = motion_t(t);
  r.sample_ns = wall(t);
  r.state = motion_.at(r.motion_t);
  r.truth = imu_.truth(r.state);
  r.counts = imu_.measure(r.truth);
  const Packet p = encode_imu_packet(r.counter, r.counts);
  r.fate = faults_.apply(r.packet, p);
  ++sum_.imu_packets;
  if (r.fate.dropped) ++sum_.dropped;
  if (r.fate.damaged()) ++sum_.damaged;
  if (r.fate.undetectable) ++sum_.undetectable;
  if (r.fate.lost()) ++sum_.lost;
  const char* fate = r.fate.dropped        ? "dropped"
                     : r.fate.intact       ? "ok"
                     : r.fate.undetectable ? "undetectable"
                                           : "damaged";
  J j;
  j.str("ev", "imu")
      .uint("i", r.packet)
      .uint("n", r.n)
      .integer("counter", r.counter)
      .num("t", t)
      .num("mt", r.motion_t)
      .integer("sample_ns", r.sample_ns)
      .vec("accel", r.counts.accel, 3)
      .vec("gyro", r.counts.gyro, 3)
      .vec("mag", r.counts.mag, 3)
      .vec("f", r.truth.specific_force, 3)
      .vec("w", r.truth.angular_rate, 3)
      .vec("b", r.truth.magnetic_field, 3)
      .vec("tip", r.state.tip, 3)
      .vec("q",
           std::array<double, 4>{r.state.orientation.w(), r.state.orientation.x(), r.state.orientation.y(),
                                 r.state.orientation.z()},
           4)
      .vec("v", r.state.velocity, 3)
      .integer("buttons", r.state.buttons)
      .str("fate", fate);
  if (r.fate.flipped_bits) j.integer("flips", r.fate.flipped_bits);
  if (r.fate.duplicated_bytes) j.integer("dups", r.fate.duplicated_bytes);
  if (r.fate.burst) j.integer("burst", r.fate.burst).integer("burst_bytes", r.fate.burst_bytes);
  log_line(j.done());
  if (r.fate.burst && faults_.bursts().size() > static_cast<std::size_t>(sum_.bursts)) {
    const auto& b = faults_.bursts().back();
    ++sum_.bursts;
    J jb;
    jb.str("ev", "burst")
        .integer("id", b.id)
        .uint("packet", b.packet)
        .integer("offset", b.offset)
        .integer("length", b.length);
    log_line(jb.done());
  }
  if (hooks_.imu_packet) hooks_.imu_packet(r);
  if (!r.fate.dropped) {
    const double delay = faults_.delay_s();
    enqueue(r.packet, std::move(r.fate.wire), wall(t + delay));
  }
}

void Simulator::emit_buttons(double t, std::uint8_t mask) {
  const std::uint64_t index = packet_index_++;
  const auto counter = static_cast<std::uint8_t>(button_n_++ & 0xFF);
  const Packet p = encode_button_packet(counter, mask);
  auto fate = faults_.apply(index, p);
  ++sum_.button_packets;
  if (fate.dropped) ++sum_.dropped;
  if (fate.damaged()) ++sum_.damaged;
  if (fate.undetectable) ++sum_.undetectable;
  J j;
  j.str("ev", "button")
      .uint("i", index)
      .integer("counter", counter)
      .num("t", t)
      .integer("ns", wall(t))
      .integer("buttons", mask)
      .str("fate", fate.dropped        ? "dropped"
                   : fate.intact       ? "ok"
                   : fate.undetectable ? "undetectable"
                                       : "damaged");
  log_line(j.done());
  if (!fate.dropped) enqueue(index, std::move(fate.wire), wall(t));
}

void Simulator::enqueue(std::uint64_t packet_index, std::vector<std::uint8_t> bytes, std::int64_t ready_ns) {
  ready_ns = std::max(ready_ns, last_ready_ns_);  // the link keeps the order
  last_ready_ns_ = ready_ns;
  queue_.push_back({packet_index, std::move(bytes), 0, ready_ns});
  const double backlog_limit = std::max(64.0, cfg_.rate_hz);  // about 1 simulated second of packets
  if (!saturated_warned_ && static_cast<double>(queue_.size()) > backlog_limit) {
    saturated_warned_ = true;
    if (hooks_.info)
      hooks_.info(
          "warning: the link is saturated — the packet rate exceeds what 230400 baud can carry (lower --rate-hz or use "
          "--baud-limit false)");
    log_line(J().str("ev", "saturated").uint("queued", queue_.size()).done());
  }
}

void Simulator::drop_queue(const std::string& reason) {
  if (queue_.empty()) return;
  std::string list = "[";
  for (const auto& p : queue_) {
    if (list.size() > 1) list += ',';
    list += std::to_string(p.packet);
  }
  list += ']';
  sum_.discarded_packets += queue_.size();
  log_line(J().str("ev", "discard").str("reason", reason).raw("packets", list).done());
  queue_.clear();
}

void Simulator::update_link(double t) {
  const bool want = fw_.radio_on() && !fault_down_;
  if (want && !pty_.is_open()) {
    pty_.open(cfg_.link);
    ++sum_.links;
    host_ = false;
    settings_text_.clear();
    log_line(J().str("ev", "link")
                 .num("t", t)
                 .integer("ns", wall(t))
                 .boolean("up", true)
                 .str("pty", pty_.slave_path())
                 .str("link", cfg_.link)
                 .done());
    if (hooks_.info) hooks_.info("pty " + pty_.slave_path() + (cfg_.link.empty() ? "" : " (link " + cfg_.link + ")"));
  } else if (!want && pty_.is_open()) {
    if (host_ && hooks_.fd_closed) hooks_.fd_closed(pty_.fd());
    drop_queue(fault_down_ ? "link dropped" : "pen off");
    log_line(J().str("ev", "link")
                 .num("t", t)
                 .integer("ns", wall(t))
                 .boolean("up", false)
                 .str("cause", fault_down_ ? "fault" : "power")
                 .done());
    if (hooks_.info) hooks_.info(std::string("link down (") + (fault_down_ ? "injected disconnect" : "pen off") + ")");
    pty_.close();
    if (host_) {
      host_ = false;
      fw_.host_connected(t, false);
    }
  }
}

void Simulator::update_host(double t, std::int64_t now) {
  if (!pty_.is_open()) return;
  const bool c = pty_.host_connected();
  if (c == host_) return;
  // The host's last bytes (BT_STOP before its close) are in the pty ahead of the hang-up: act on
  // them before the hang-up, whichever of the two this process notices first.
  if (!c) read_commands(now);
  host_ = c;
  log_line(J().str("ev", "host").num("t", t).integer("ns", wall(t)).boolean("connected", c).done());
  if (hooks_.info) hooks_.info(c ? "host connected" : "host disconnected");
  if (c) {
    settings_checked_ns_ = 0;
    if (hooks_.fd_opened) hooks_.fd_opened(pty_.fd());
  } else {
    if (hooks_.fd_closed) hooks_.fd_closed(pty_.fd());
    drop_queue("host disconnected");
    fw_.host_connected(t, false);
  }
}

void Simulator::transmit(std::int64_t now) {
  if (!pty_.is_open() || !host_) return;
  if (now - settings_checked_ns_ >= kSettingsCheckNs) {
    settings_checked_ns_ = now;
    const LineSettings s = pty_.settings();
    const std::string text = s.describe();
    if (text != settings_text_) {
      settings_text_ = text;
      settings_ok_ = s.matches_pen();
      log_line(J().str("ev", "termios")
                   .num("t", sim_t(now))
                   .str("settings", text)
                   .boolean("ok", settings_ok_)
                   .boolean("raw", s.raw)
                   .done());
      if (!settings_ok_ && hooks_.info)
        hooks_.info("warning: the host set the line to " + text +
                    "; the pen speaks 230400 8N1, so the host will read garbage");
    }
  }
  if (cfg_.baud_limit) {
    // The UART runs on simulated time too: an accelerated run keeps the link's utilisation.
    tokens_ =
        std::min(64.0, tokens_ + static_cast<double>(now - tokens_ns_) * 1e-9 * kUartBytesPerSecond * cfg_.time_scale);
  }
  tokens_ns_ = now;
  std::uint8_t scratch[256];
  while (!queue_.empty() && queue_.front().ready_ns <= now) {
    auto& p = queue_.front();
    std::size_t n = p.bytes.size() - p.sent;
    if (cfg_.baud_limit) n = std::min(n, static_cast<std::size_t>(tokens_));
    if (n == 0) break;
    const std::uint8_t* data = p.bytes.data() + p.sent;
    if (!settings_ok_) {
      // A UART at the wrong speed or framing decodes line noise, not the pen's bytes.
      n = std::min(n, sizeof scratch);
      for (std::size_t i = 0; i < n; ++i) scratch[i] = static_cast<std::uint8_t>(garble_rng_());
      data = scratch;
    }
    const ssize_t w = ::write(pty_.fd(), data, n);
    if (w <= 0) {
      blocked_until_ = now + 2'000'000;  // the host is not reading (buffer full) or went away
      break;
    }
    if (!settings_ok_) sum_.garbled_bytes += static_cast<std::uint64_t>(w);
    p.sent += static_cast<std::size_t>(w);
    sum_.bytes_written += static_cast<std::uint64_t>(w);
    if (cfg_.baud_limit) tokens_ -= static_cast<double>(w);
    if (p.sent == p.bytes.size()) queue_.pop_front();
  }
}

void Simulator::service(std::int64_t now) {
  if (!started_ || finished_) return;
  last_now_ = now;
  const double T = sim_t(now);
  for (;;) {
    double t_event = fw_.next_deadline();
    if (power_next_ < power_events_.size()) t_event = std::min(t_event, power_events_[power_next_].first);
    if (disconnect_next_ < cfg_.disconnect_at.size()) t_event = std::min(t_event, cfg_.disconnect_at[disconnect_next_]);
    if (fault_down_) t_event = std::min(t_event, fault_up_at_);
    const double t_stop = std::min(T, t_event);
    // Samples and button changes up to the next firmware event, in time order.
    for (;;) {
      const double ts = fw_.streaming() ? next_sample_t_ : kInf;
      const double tb = next_button_change(buttons_checked_t_);
      const double t = std::min(ts, tb);
      if (!(t <= t_stop)) break;
      if (ts <= tb) {
        emit_imu(ts);
        next_sample_t_ += period_;
      } else {
        buttons_checked_t_ = tb;
        const std::uint8_t mask = motion_.buttons_at(motion_t(tb) + 1e-9);
        if (mask != buttons_sent_) {
          if (fw_.radio_on() && host_) emit_buttons(tb, mask);
          buttons_sent_ = mask;
        }
      }
    }
    if (!(t_event <= T)) break;
    // The event itself.
    if (power_next_ < power_events_.size() && power_events_[power_next_].first <= t_event) {
      const auto [t, pressed] = power_events_[power_next_++];
      log_line(J().str("ev", "power_button").num("t", t).boolean("pressed", pressed).done());
      fw_.power_button(t, pressed);
    } else if (disconnect_next_ < cfg_.disconnect_at.size() && cfg_.disconnect_at[disconnect_next_] <= t_event) {
      const double t = cfg_.disconnect_at[disconnect_next_++];
      if (pty_.is_open()) {
        fault_down_ = true;
        fault_up_at_ = t + cfg_.reappear_after_s;
        log_line(J().str("ev", "disconnect").num("t", t).integer("ns", wall(t)).num("reappear_t", fault_up_at_).done());
      }
    } else if (fault_down_ && fault_up_at_ <= t_event) {
      fault_down_ = false;
      log_line(J().str("ev", "reappear").num("t", fault_up_at_).integer("ns", wall(fault_up_at_)).done());
    } else {
      fw_.advance(t_event);
    }
    update_link(t_event);
  }
  fw_.advance(T);
  update_link(T);
  update_host(T, now);
  transmit(now);
  if (cfg_.duration_s > 0 && T >= cfg_.duration_s) finish(now, "duration reached");
}

void Simulator::on_readable(std::int64_t now) {
  if (!pty_.is_open()) return;
  read_commands(now);
  service(now);
}

void Simulator::read_commands(std::int64_t now) {
  const double T = sim_t(now);
  std::uint8_t buf[256];
  for (;;) {
    const ssize_t r = ::read(pty_.fd(), buf, sizeof buf);
    if (r <= 0) break;  // EAGAIN, or EIO when the host closed its side
    for (ssize_t i = 0; i < r; ++i) {
      ++sum_.commands;
      const bool accepted = fw_.command(T, buf[i]);
      log_line(J().str("ev", "command")
                   .num("t", T)
                   .integer("ns", now)
                   .integer("byte", buf[i])
                   .str("name", command_name(buf[i]))
                   .boolean("accepted", accepted)
                   .done());
    }
  }
}

std::int64_t Simulator::next_wake_ns() const {
  if (!started_ || finished_) return std::numeric_limits<std::int64_t>::max();
  double t = kInf;
  if (fw_.streaming()) t = std::min(t, next_sample_t_);
  t = std::min(t, next_button_change(buttons_checked_t_));
  t = std::min(t, fw_.next_deadline());
  if (power_next_ < power_events_.size()) t = std::min(t, power_events_[power_next_].first);
  if (disconnect_next_ < cfg_.disconnect_at.size()) t = std::min(t, cfg_.disconnect_at[disconnect_next_]);
  if (fault_down_) t = std::min(t, fault_up_at_);
  if (cfg_.duration_s > 0) t = std::min(t, cfg_.duration_s);
  std::int64_t w = std::isfinite(t) ? wall(t) : std::numeric_limits<std::int64_t>::max();
  if (pty_.is_open()) w = std::min(w, last_now_ + kHostPollNs);
  if (!queue_.empty() && host_) {
    std::int64_t q = std::max(queue_.front().ready_ns, blocked_until_);
    if (cfg_.baud_limit && tokens_ < 1)
      q = std::max(
          q, tokens_ns_ + static_cast<std::int64_t>((1 - tokens_) / (kUartBytesPerSecond * cfg_.time_scale) * 1e9) + 1);
    w = std::min(w, std::max(q, last_now_ + 100'000));  // at most every 0.1 ms while sending
  }
  return w;
}

void Simulator::finish(std::int64_t now, const std::string& reason) {
  if (finished_) return;
  finished_ = true;
  drop_queue("finished");
  if (pty_.is_open()) {
    if (host_ && hooks_.fd_closed) hooks_.fd_closed(pty_.fd());
    pty_.close();
  }
  sum_.final_state = to_string(fw_.state());
  log_line(J().str("ev", "finish").num("t", sim_t(now)).str("reason", reason).done());
  log_line(J().str("ev", "summary").raw("summary", summary_json()).done());
  if (log_) {
    std::fflush(log_);
    const bool ok = std::ferror(log_) == 0;
    std::fclose(log_);
    log_ = nullptr;
    std::error_code ec;
    if (ok) std::filesystem::rename(log_tmp_, cfg_.log_path, ec);
    if (!ok || ec) {
      std::filesystem::remove(log_tmp_, ec);
      throw std::runtime_error("cannot write the ground-truth log " + cfg_.log_path);
    }
  }
}

std::string Simulator::summary_json() const {
  return J()
      .uint("imu_packets", sum_.imu_packets)
      .uint("button_packets", sum_.button_packets)
      .uint("dropped", sum_.dropped)
      .uint("damaged", sum_.damaged)
      .uint("undetectable", sum_.undetectable)
      .uint("lost", sum_.lost)
      .uint("bytes_written", sum_.bytes_written)
      .uint("garbled_bytes", sum_.garbled_bytes)
      .uint("discarded_packets", sum_.discarded_packets)
      .uint("commands", sum_.commands)
      .integer("bursts", sum_.bursts)
      .integer("links", sum_.links)
      .integer("transitions", sum_.transitions)
      .str("final_state", sum_.final_state.empty() ? to_string(fw_.state()) : sum_.final_state)
      .done();
}

}  // namespace fires::pen_sim
