#include "fires/firmware_sim/firmware.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "fires/firmware_sim/protocol.hpp"

namespace fires::firmware_sim {

const char* to_string(PowerState s) {
  switch (s) {
    case PowerState::Off: return "off";
    case PowerState::Init: return "init";
    case PowerState::Idle: return "idle";
    case PowerState::Streaming: return "streaming";
  }
  return "?";
}

const char* to_string(Led l) {
  switch (l) {
    case Led::Off: return "off";
    case Led::BlinkFast: return "green-blink-fast";
    case Led::On: return "green-on";
    case Led::BlinkSlow: return "green-blink-slow";
  }
  return "?";
}

Led led_for(PowerState s) {
  switch (s) {
    case PowerState::Off: return Led::Off;
    case PowerState::Init: return Led::BlinkFast;
    case PowerState::Idle: return Led::On;
    case PowerState::Streaming: return Led::BlinkSlow;
  }
  return Led::Off;
}

Firmware::Firmware(FirmwareTiming timing) : timing_(timing) {
  for (double v : {timing_.init_s, timing_.idle_timeout_s, timing_.long_press_s})
    if (!(v > 0) || !std::isfinite(v)) throw std::invalid_argument("firmware timings must be finite and > 0 s");
}

void Firmware::go(double t, PowerState to, const std::string& cause) {
  if (to == state_) return;
  Transition tr{t, state_, to, cause};
  state_ = to;
  entered_ = t;
  if (cb_) cb_(tr);
}

double Firmware::next_deadline() const {
  double d = std::numeric_limits<double>::infinity();
  if (state_ == PowerState::Init) d = std::min(d, entered_ + timing_.init_s);
  if (state_ == PowerState::Idle) d = std::min(d, entered_ + timing_.idle_timeout_s);
  if (pressed_ && press_counts_ && state_ != PowerState::Off) d = std::min(d, pressed_at_ + timing_.long_press_s);
  return d;
}

void Firmware::advance(double t) {
  now_ = std::max(now_, t);
  // Fire due timers in time order (one can enable another, e.g. init done → idle timer).
  for (;;) {
    const double d = next_deadline();
    if (d > t) break;
    if (pressed_ && press_counts_ && state_ != PowerState::Off && d == pressed_at_ + timing_.long_press_s) {
      press_counts_ = false;
      go(d, PowerState::Off, "long press");
    } else if (state_ == PowerState::Init) {
      go(d, PowerState::Idle, "init done");
    } else if (state_ == PowerState::Idle) {
      go(d, PowerState::Off, "idle timeout");
    } else {
      break;
    }
  }
}

void Firmware::power_button(double t, bool pressed) {
  advance(t);
  if (pressed == pressed_) return;
  pressed_ = pressed;
  if (pressed) {
    pressed_at_ = t;
    press_counts_ = state_ != PowerState::Off;
    if (state_ == PowerState::Off) go(t, PowerState::Init, "button");
  } else {
    press_counts_ = false;
  }
}

bool Firmware::command(double t, unsigned char byte) {
  advance(t);
  if (byte == kCmdStart && state_ == PowerState::Idle) {
    go(t, PowerState::Streaming, "BT_START");
    return true;
  }
  if (byte == kCmdStop && state_ == PowerState::Streaming) {
    go(t, PowerState::Idle, "BT_STOP");
    return true;
  }
  return false;
}

void Firmware::host_connected(double t, bool connected) {
  advance(t);
  if (!connected && state_ == PowerState::Streaming) go(t, PowerState::Idle, "host disconnected");
}

}  // namespace fires::firmware_sim
