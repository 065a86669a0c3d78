// fires/firmware_sim/firmware.hpp — the smart pen's power/streaming state machine (thesis App. B).
//
//   Off ──press──> Init (green LED blinks fast, `init_s`) ──> Idle (green on)
//   Idle ──'=' BT_START──> Streaming (green blinks slowly) ──':' BT_STOP──> Idle
//   Streaming ──host disconnected──> Idle
//   Idle ──`idle_timeout_s` in Idle──> Off
//   any state but Off ──button held `long_press_s`──> Off (LED off)
//
// The idle timer restarts on every entry into Idle. A long press counts only for presses that
// began while the pen was on (the press that switches it on does not switch it off again).
// Commands in other states are ignored (and reported as such). Pure logic on a caller-supplied
// time axis (seconds), so tests drive it with virtual time.
#pragma once

#include <functional>
#include <limits>
#include <string>

namespace fires::firmware_sim {

enum class PowerState { Off, Init, Idle, Streaming };
enum class Led { Off, BlinkFast, On, BlinkSlow };

const char* to_string(PowerState s);
const char* to_string(Led l);
/// LED pattern shown in a state.
Led led_for(PowerState s);

struct FirmwareTiming {
  double init_s = 1.0;
  double idle_timeout_s = 120.0;
  double long_press_s = 5.0;
};

struct Transition {
  double t = 0;
  PowerState from = PowerState::Off, to = PowerState::Off;
  /// "button", "init done", "BT_START", "BT_STOP", "idle timeout", "long press", "host disconnected".
  std::string cause;
};

class Firmware {
 public:
  /// Throws std::invalid_argument for non-positive or non-finite timings.
  explicit Firmware(FirmwareTiming timing = {});

  /// Called on every state change, in order.
  void on_transition(std::function<void(const Transition&)> cb) { cb_ = std::move(cb); }

  /// Runs the timers (init end, idle timeout, long press) up to time t. Times must not decrease.
  void advance(double t);
  /// The power button changes to pressed/released at time t (advance(t) first).
  void power_button(double t, bool pressed);
  /// A byte from the host at time t; true when it was a command the current state accepts.
  bool command(double t, unsigned char byte);
  /// The host side of the link opened/closed at time t.
  void host_connected(double t, bool connected);

  PowerState state() const { return state_; }
  Led led() const { return led_for(state_); }
  bool streaming() const { return state_ == PowerState::Streaming; }
  /// Bluetooth is up (the pen is connectable) in Idle and Streaming.
  bool radio_on() const { return state_ == PowerState::Idle || state_ == PowerState::Streaming; }
  /// Earliest time a timer fires, +inf when none is armed.
  double next_deadline() const;
  const FirmwareTiming& timing() const { return timing_; }

 private:
  void go(double t, PowerState to, const std::string& cause);
  FirmwareTiming timing_;
  PowerState state_ = PowerState::Off;
  double entered_ = 0;
  bool pressed_ = false;
  bool press_counts_ = false;  // the current press began while on
  double pressed_at_ = 0;
  double now_ = -std::numeric_limits<double>::infinity();
  std::function<void(const Transition&)> cb_;
};

}  // namespace fires::firmware_sim
