// fires-pen-driver: the smart pen's host driver (thesis App. B, §4.1.4). Opens the pen's serial
// tty or a BlueZ RFCOMM socket, sends '=' (BT_START) on connect and ':' (BT_STOP) on a clean
// stop, decodes the byte stream and publishes ImuSample, PenEvent and PenLinkStats; reconnects
// with backoff. The link is the stage fires/pen_driver/driver.hpp; this file gives it the node's
// clock, timers, fds and outputs (the Host) and converts its structs to messages.
#include "fires/graph_file/run_node.hpp"
#include "fires/msgs/eigen.hpp"
#include "fires/pen_driver/driver.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/node.hpp"
#include "fires/runtime/params.hpp"

namespace {
using namespace fires;
using namespace fires::runtime;
using namespace fires::pen_driver;
using pen_driver::Params;
namespace m = fires::msgs;

struct NodeHost : Host {
  Node& node;
  Params p;
  Output<m::ImuSample> imu_out = node.output<m::ImuSample>("imu");
  Output<m::PenEvent> events = node.output<m::PenEvent>("events");
  Output<m::PenLinkStats> link = node.output<m::PenLinkStats>("link");
  NodeHost(Node& n, Params params) : node(n), p(std::move(params)) {}

  std::int64_t now_ns() override { return runtime::now_ns(); }
  int after(double s, std::function<void()> cb) override { return node.after(s, std::move(cb)); }
  int every(double s, std::function<void()> cb) override { return node.every(s, std::move(cb)); }
  void cancel(int id) override { node.cancel(id); }
  void watch(int fd, short ev, std::function<void(short)> cb) override { node.watch_fd(fd, ev, std::move(cb)); }
  void unwatch(int fd) override { node.unwatch_fd(fd); }
  DeviceOpen open_device() override { return p.device.empty() ? open_rfcomm(p.bdaddr, p.channel) : open_tty(p.device); }
  std::string finish_connect(int fd) override { return pen_driver::finish_connect(fd, p.what()); }
  void stop(int code) override { node.stop(code); }
  void report(Severity s, const std::string& code, const std::string& text) override {
    if (!code.empty())
      return node.diagnostic(s == Severity::Fatal ? m::Severity::Fatal : m::Severity::Warning, code, text, p.what());
    s == Severity::Debug     ? node.log().debug("{}", text)
    : s == Severity::Warning ? node.log().warn("{}", text)
                             : node.log().info("{}", text);
  }
  void imu(const ImuOut& s) override {
    const auto i16 = [](const auto& r) { return m::Int16x3(r[0], r[1], r[2]); };
    const m::Int16x3 ar = i16(s.accel_raw), gr = i16(s.gyro_raw), mr = i16(s.mag_raw);
    const m::Vec3 av = msgs::to_msg(s.accel), gv = msgs::to_msg(s.gyro), mv = msgs::to_msg(s.mag);
    imu_out.publish(m::CreateImuSample(imu_out.builder(), s.counter, &ar, &gr, &mr, &av, &gv, &mv, s.host_receive_ns,
                                       s.device_ns, s.pitch, s.roll, s.lost_before, s.sample_index, s.session),
                    s.device_ns);
  }
  void event(const EventOut& e) override {
    auto& b = events.builder();
    events.publish(m::CreatePenEvent(b, e.kind, e.buttons, e.changed, e.tool, e.counter, b.CreateString(e.text),
                                     e.host_receive_ns, e.session, e.gap_s),
                   e.host_receive_ns);
  }
  void link_stats(const LinkStatsOut& s) override {
    m::PenLinkStatsT o;
    o.device = s.device;
    o.connected = s.connected;
    o.session = s.session;
    o.bytes = s.bytes;
    o.imu_packets = s.imu_packets;
    o.button_packets = s.button_packets;
    o.rate_hz = s.rate_hz;
    o.device_rate_hz = s.device_rate_hz;
    o.checksum_errors = s.checksum_errors;
    o.lost_packets = s.lost_packets;
    o.lost_button_packets = s.lost_button_packets;
    o.resyncs = s.resyncs;
    o.discarded_bytes = s.discarded_bytes;
    o.duplicates = s.duplicates;
    o.reconnects = s.reconnects;
    o.disconnected_s = s.disconnected_s;
    o.last_gap_s = s.last_gap_s;
    link.publish(o, s.now_ns);
  }
};

}  // namespace

int main(int argc, char** argv) {
  NodeInterface iface(
      "pen_driver",
      "smart-pen driver: serial tty or BlueZ RFCOMM → ImuSample, PenEvent, PenLinkStats (App. B packets)");
  iface
      .output<m::ImuSample>("imu",
                            "one message per IMU packet: raw counts, SI values (pen frame), device time, pitch/roll")
      .output<m::PenEvent>(
          "events", "buttons, strokes, tool selection, confirm/cancel/undo/redo, sharp marks, connect/disconnect")
      .output<m::PenLinkStats>("link", "link health every stats_period");
  declare_params<pen_driver::Params>(iface);
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    const auto p = read_params<pen_driver::Params>(node);  // std::invalid_argument → exit 2
    auto host = std::make_shared<NodeHost>(node, p);
    auto driver = std::make_shared<pen_driver::Driver>(p, *host);
    node.on_start([driver] { driver->start(); });
    node.on_stop([driver, host] { driver->stop(); });
  });
}
