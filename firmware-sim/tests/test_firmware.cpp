// The Appendix B state machine on virtual time: power-on, init, BT_START/BT_STOP, idle
// timeout, long press from every state, host disconnect, ignored commands.
#include <doctest/doctest.h>

#include <stdexcept>
#include <vector>

#include "fires/firmware_sim/firmware.hpp"
#include "fires/firmware_sim/protocol.hpp"

using namespace fires::firmware_sim;

namespace {
struct Recorder {
  std::vector<Transition> log;
  explicit Recorder(Firmware& f) {
    f.on_transition([this](const Transition& t) { log.push_back(t); });
  }
  std::string path() const {
    std::string s;
    for (const auto& t : log) s += std::string(to_string(t.to)) + "(" + t.cause + ") ";
    return s;
  }
};
Firmware on_and_idle(FirmwareTiming timing = {}) {
  Firmware f(timing);
  f.power_button(0.0, true);
  f.power_button(0.2, false);
  f.advance(timing.init_s + 0.01);
  return f;
}
}  // namespace

TEST_CASE("power on: Off → Init (fast blink) → Idle (green on) after init_s") {
  Firmware f;
  Recorder r(f);
  CHECK(f.state() == PowerState::Off);
  CHECK(f.led() == Led::Off);
  f.power_button(1.0, true);
  CHECK(f.state() == PowerState::Init);
  CHECK(f.led() == Led::BlinkFast);
  CHECK_FALSE(f.radio_on());
  f.power_button(1.2, false);
  CHECK(f.next_deadline() == doctest::Approx(2.0));
  f.advance(1.99);
  CHECK(f.state() == PowerState::Init);
  f.advance(2.0);
  CHECK(f.state() == PowerState::Idle);
  CHECK(f.led() == Led::On);
  CHECK(f.radio_on());
  REQUIRE(r.log.size() == 2);
  CHECK(r.log[1].t == doctest::Approx(2.0));
  CHECK(r.path() == "init(button) idle(init done) ");
}

TEST_CASE("BT_START streams (slow blink), BT_STOP returns to idle; wrong-state commands are ignored") {
  Firmware f = on_and_idle();
  Recorder r(f);
  CHECK_FALSE(f.command(2.0, kCmdStop));
  CHECK_FALSE(f.command(2.0, 'x'));
  CHECK(f.command(2.0, kCmdStart));
  CHECK(f.streaming());
  CHECK(f.led() == Led::BlinkSlow);
  CHECK_FALSE(f.command(2.5, kCmdStart));
  CHECK(f.command(3.0, kCmdStop));
  CHECK(f.state() == PowerState::Idle);
  CHECK(r.path() == "streaming(BT_START) idle(BT_STOP) ");
}

TEST_CASE("idle timeout: 2 minutes in Idle switch the pen off; streaming never times out") {
  Firmware f = on_and_idle();  // idle since 1.0
  Recorder r(f);
  f.advance(120.9);
  CHECK(f.state() == PowerState::Idle);
  f.advance(121.0);
  CHECK(f.state() == PowerState::Off);
  CHECK(r.log.back().cause == "idle timeout");
  CHECK(r.log.back().t == doctest::Approx(121.0));

  Firmware g = on_and_idle();
  g.command(10, kCmdStart);
  g.advance(1000);
  CHECK(g.streaming());
  g.command(1000, kCmdStop);  // idle timer restarts on entry
  g.advance(1119.9);
  CHECK(g.state() == PowerState::Idle);
  g.advance(1120);
  CHECK(g.state() == PowerState::Off);
}

TEST_CASE("a shortened idle timeout applies") {
  Firmware f = on_and_idle({.init_s = 0.5, .idle_timeout_s = 2.0, .long_press_s = 5.0});
  f.advance(2.49);
  CHECK(f.state() == PowerState::Idle);
  f.advance(2.5);
  CHECK(f.state() == PowerState::Off);
}

TEST_CASE("long press ≈ 5 s switches off from Init, Idle and Streaming, at the 5 s mark") {
  for (PowerState from : {PowerState::Init, PowerState::Idle, PowerState::Streaming}) {
    CAPTURE(to_string(from));
    Firmware f;
    f.power_button(0, true);
    f.power_button(0.1, false);
    if (from != PowerState::Init) f.advance(1.5);
    if (from == PowerState::Streaming) f.command(1.5, kCmdStart);
    const double t0 = from == PowerState::Init ? 0.5 : 2.0;
    REQUIRE(f.state() == from);
    Recorder r(f);
    f.power_button(t0, true);
    f.advance(t0 + 4.9);
    CHECK(f.state() == (from == PowerState::Init ? PowerState::Idle : from));  // init finished meanwhile
    f.advance(t0 + 5.0);
    CHECK(f.state() == PowerState::Off);
    CHECK(r.log.back().cause == "long press");
    CHECK(r.log.back().t == doctest::Approx(t0 + 5.0));
    f.power_button(t0 + 7, false);  // releasing does not switch it on again
    f.advance(t0 + 10);
    CHECK(f.state() == PowerState::Off);
  }
  // The press that switches the pen on does not count as a long press.
  Firmware g;
  g.power_button(0, true);
  g.advance(8);
  CHECK(g.state() == PowerState::Idle);
  // A short press while on does nothing.
  g.power_button(8, false);
  g.power_button(9, true);
  g.power_button(10, false);
  g.advance(20);
  CHECK(g.state() == PowerState::Idle);
}

TEST_CASE("host disconnect while streaming returns to Idle") {
  Firmware f = on_and_idle();
  f.command(2, kCmdStart);
  f.host_connected(3, false);
  CHECK(f.state() == PowerState::Idle);
  CHECK_THROWS_AS(Firmware({.init_s = 0, .idle_timeout_s = 1, .long_press_s = 1}), std::invalid_argument);
}
