// fires-curve-smoother: brackets the fused pose stream into strokes with the pen's draw button,
// publishes the causal preview of the stroke being drawn and, when the button is released, the
// final curve (thesis §4.1.3: Gaussian convolution, distance sampling, weighted constrained
// B-spline, arc-length resampling). Wiring only; the algorithms are in lib/.
#include "fires/curve_smoother/stroke.hpp"
#include "fires/graph_file/run_node.hpp"
#include "fires/msgs/eigen.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/node.hpp"

namespace {
using namespace fires;
using namespace fires::runtime;
namespace m = fires::msgs;
using msgs::to_eigen;
using msgs::to_msg;

class Smoother {
 public:
  Smoother(Node& node, curve_smoother::SmootherParams p, bool preview)
      : node_(node),
        p_(p),
        rec_(p),
        preview_out_(node.output<m::Stroke>("preview")),
        raw_out_(node.output<m::Stroke>("strokes")),
        curve_out_(node.output<m::SmoothedCurve>("curves")),
        publish_preview_(preview) {}

  void on_event(const Message<m::PenEvent>& msg) {
    const std::int64_t t = msg->host_receive_ns() != 0 ? msg->host_receive_ns() : msg.info.source_ns;
    switch (msg->kind()) {
      case m::PenEventKind::StrokeBegin:
        rec_.begin(t, static_cast<std::uint8_t>(tool_ != m::Tool::None ? tool_ : m::Tool::Draw));
        break;
      case m::PenEventKind::StrokeEnd: rec_.end(t); break;
      case m::PenEventKind::SharpCorner: rec_.mark_sharp(); break;
      case m::PenEventKind::ToolSelected: tool_ = msg->tool(); break;
      case m::PenEventKind::Disconnected: rec_.end(t); break;
      default: break;
    }
    flush(now_ns());
  }

  void on_pose(const Message<m::PenPose>& msg) {
    if (msg->valid() && msg->tip()) {
      const std::int64_t t = msg->time_ns() != 0 ? msg->time_ns() : msg.info.source_ns;
      const Eigen::Vector3d tip = to_eigen(*msg->tip());
      if (tip.allFinite() &&
          rec_.add({t, tip, std::clamp(msg->confidence(), 0.0, 1.0), msg->source() == m::PoseSource::DeadReckoned}) &&
          publish_preview_)
        publish_preview(msg.info.source_ns);
    }
    flush(now_ns());
  }

  void flush(std::int64_t now) {
    for (auto& s : rec_.take_finished(now)) finish(s);
  }

  void stop() {
    rec_.end(now_ns());
    for (auto& s : rec_.take_finished(std::numeric_limits<std::int64_t>::max())) finish(s);
  }

 private:
  void publish_preview(std::int64_t source_ns) {
    const auto* pv = rec_.preview();
    const auto* cur = rec_.current();
    if (!pv || !cur) return;
    auto& b = preview_out_.builder();
    std::vector<m::Vec3> pts;
    std::vector<std::int64_t> times;
    for (std::size_t i = 0; i < pv->points().size(); ++i) {
      pts.push_back(to_msg(pv->points()[i]));
      times.push_back(cur->begin_ns + static_cast<std::int64_t>(std::llround(pv->times()[i] * 1e9)));
    }
    const auto vp = b.CreateVectorOfStructs(pts);
    const auto vt = b.CreateVector(times);
    m::StrokeBuilder sb(b);
    sb.add_stroke_id(cur->id);
    sb.add_points(vp);
    sb.add_times_ns(vt);
    sb.add_preview(true);
    sb.add_complete(false);
    sb.add_tool(static_cast<m::Tool>(cur->tool));
    sb.add_lag_s(pv->lag());
    preview_out_.publish(sb.Finish(), source_ns);
  }

  void finish(const curve_smoother::RawStroke& s) {
    const std::int64_t source_ns = s.samples.empty() ? s.end_ns : s.samples.back().t_ns;
    {
      // The recorded raw stroke.
      auto& b = raw_out_.builder();
      std::vector<m::Vec3> pts;
      std::vector<std::int64_t> times;
      std::vector<float> conf;
      for (const auto& q : s.samples) {
        pts.push_back(to_msg(q.tip));
        times.push_back(q.t_ns);
        conf.push_back(static_cast<float>(q.confidence));
      }
      const auto vp = b.CreateVectorOfStructs(pts);
      const auto vt = b.CreateVector(times);
      const auto vc = b.CreateVector(conf);
      m::StrokeBuilder sb(b);
      sb.add_stroke_id(s.id);
      sb.add_points(vp);
      sb.add_times_ns(vt);
      sb.add_confidence(vc);
      sb.add_preview(false);
      sb.add_complete(true);
      sb.add_tool(static_cast<m::Tool>(s.tool));
      raw_out_.publish(sb.Finish(), source_ns);
    }
    std::string why;
    const auto c = curve_smoother::finalize(s, p_, &why);
    if (!c) {
      node_.diagnostic(m::Severity::Info, "stroke_dropped", why, "curves");
      return;
    }
    auto& b = curve_out_.builder();
    std::vector<m::Vec3> pts, ctrl;
    for (const auto& q : c->points) pts.push_back(to_msg(q));
    for (const auto& q : c->spline.control_points) ctrl.push_back(to_msg(q));
    const auto vp = b.CreateVectorOfStructs(pts);
    const auto vc = b.CreateVectorOfStructs(ctrl);
    const auto vk = b.CreateVector(c->spline.knots);
    m::SmoothedCurveBuilder cb(b);
    cb.add_stroke_id(c->stroke_id);
    cb.add_points(vp);
    cb.add_spacing(c->spacing);
    cb.add_sharp(c->sharp);
    cb.add_control_points(vc);
    cb.add_knots(vk);
    cb.add_degree(static_cast<std::uint8_t>(c->spline.degree));
    cb.add_rms_residual(c->rms_residual);
    cb.add_tool(static_cast<m::Tool>(c->tool));
    cb.add_begin_ns(c->begin_ns);
    cb.add_end_ns(c->end_ns);
    cb.add_raw_samples(static_cast<std::uint32_t>(c->raw_samples));
    cb.add_sampled_points(static_cast<std::uint32_t>(c->sampled_points));
    cb.add_length(c->length);
    curve_out_.publish(cb.Finish(), source_ns);
  }

  Node& node_;
  curve_smoother::SmootherParams p_;
  curve_smoother::StrokeRecorder rec_;
  Output<m::Stroke> preview_out_, raw_out_;
  Output<m::SmoothedCurve> curve_out_;
  bool publish_preview_;
  m::Tool tool_ = m::Tool::Draw;
};

}  // namespace

int main(int argc, char** argv) {
  const curve_smoother::SmootherParams d;
  NodeInterface iface(
      "curve_smoother",
      "strokes from the draw button; causal preview; final smoothed curve (Gaussian, sampling, B-spline, resampling)");
  iface.input<m::PenPose>("pose", "fused pen pose (kalman_fuser)")
      .input<m::PenEvent>("events", "pen events: StrokeBegin/StrokeEnd (draw button), SharpCorner, ToolSelected", false)
      .output<m::Stroke>("preview",
                         "the stroke being drawn, causally smoothed (fixed lag); source_ns = the newest pose's")
      .output<m::Stroke>("strokes", "every finished stroke's raw poses (times, confidences)")
      .output<m::SmoothedCurve>("curves", "the final curve of every stroke")
      .param("window", d.window_s, "final Gaussian window, s (kernel over ±window/2, σ = window/6)")
      .param("kernel_taps", static_cast<std::int64_t>(d.kernel_taps), "points of the discretised kernel (thesis: 300)")
      .param("passes", static_cast<std::int64_t>(d.passes), "convolution passes (thesis: 3)")
      .param("sample_distance", d.sample_distance, "distance-threshold sampling, m")
      .param("span_length", d.span_length, "B-spline knot span, m")
      .param("smoothness", d.smoothness, "B-spline second-difference regulariser (relative)")
      .param("corner_angle", d.corner_angle_deg,
             "turn (deg) over ±corner_arm of arc that makes a C0 corner in the spline (0 = none)")
      .param("corner_arm", d.corner_arm, "arc before and after a point over which its turn is measured, m")
      .param("correct_drift", d.correct_drift,
             "final curve: move a dead-reckoned span by the drift seen when vision returns")
      .param("spacing", d.spacing, "arc-length resampling spacing, m")
      .param("min_length", d.min_length, "strokes shorter than this are dropped (diagnostic), m")
      .param("min_samples", static_cast<std::int64_t>(d.min_samples), "strokes with fewer poses are dropped")
      .param("min_confidence", d.min_confidence, "poses below this confidence are left out")
      .param("preview_lag", d.preview_lag_s, "preview smoothing lag (kernel half-width), s")
      .param("preview", true, "publish the live preview")
      .param("end_grace", d.end_grace_s, "after the button is released, wait at most this long for the last poses, s");
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    curve_smoother::SmootherParams p;
    p.window_s = node.param<double>("window");
    p.kernel_taps = static_cast<int>(node.param<std::int64_t>("kernel_taps"));
    p.passes = static_cast<int>(node.param<std::int64_t>("passes"));
    p.sample_distance = node.param<double>("sample_distance");
    p.span_length = node.param<double>("span_length");
    p.smoothness = node.param<double>("smoothness");
    p.corner_angle_deg = node.param<double>("corner_angle");
    p.corner_arm = node.param<double>("corner_arm");
    p.correct_drift = node.param<bool>("correct_drift");
    p.spacing = node.param<double>("spacing");
    p.min_length = node.param<double>("min_length");
    p.min_samples = static_cast<int>(node.param<std::int64_t>("min_samples"));
    p.min_confidence = node.param<double>("min_confidence");
    p.preview_lag_s = node.param<double>("preview_lag");
    p.end_grace_s = node.param<double>("end_grace");
    p.validate();
    auto s = std::make_shared<Smoother>(node, p, node.param<bool>("preview"));
    node.on_message<m::PenPose>("pose", [s](const auto& msg) { s->on_pose(msg); });
    if (node.input_connected("events"))
      node.on_message<m::PenEvent>("events", [s](const auto& msg) { s->on_event(msg); });
    node.every(0.05, [s] { s->flush(now_ns()); });
    node.on_stop([s] { s->stop(); });
  });
}
