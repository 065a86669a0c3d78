// fires-curve-smoother: brackets the fused pose stream into strokes with the pen's draw button,
// publishes the causal preview of the stroke being drawn and, when the button is released, the
// final curve (thesis §4.1.3). Message ↔ struct conversion and wiring only; the stage is
// fires/curve_smoother/curve_smoother.hpp.
#include "fires/curve_smoother/curve_smoother.hpp"
#include "fires/graph_file/run_node.hpp"
#include "fires/msgs/eigen.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/node.hpp"
#include "fires/runtime/params.hpp"

namespace {
using namespace fires;
using namespace fires::runtime;
namespace m = fires::msgs;
struct Smoother {
  Node& node;
  curve_smoother::CurveSmoother stage;
  Output<m::Stroke> preview = node.output<m::Stroke>("preview"), strokes = node.output<m::Stroke>("strokes");
  Output<m::SmoothedCurve> curves = node.output<m::SmoothedCurve>("curves");

  void publish_preview(std::int64_t source_ns) {
    const auto* pv = stage.recorder().preview();
    const auto* cur = stage.recorder().current();
    if (!pv || !cur) return;
    m::StrokeT t;
    t.stroke_id = cur->id;
    t.points = m::to_msgs(pv->points());
    for (double x : pv->times()) t.times_ns.push_back(cur->begin_ns + static_cast<std::int64_t>(std::llround(x * 1e9)));
    t.preview = true;
    t.tool = static_cast<m::Tool>(cur->tool);
    t.lag_s = pv->lag();
    preview.publish(t, source_ns);
  }

  void finish(const std::vector<curve_smoother::Finished>& done) {
    for (const auto& f : done) {
      const auto& s = f.stroke;
      const std::int64_t source_ns = s.samples.empty() ? s.end_ns : s.samples.back().t_ns;
      m::StrokeT t;
      t.stroke_id = s.id;
      for (const auto& q : s.samples) {
        t.points.push_back(m::to_msg(q.tip));
        t.times_ns.push_back(q.t_ns);
        t.confidence.push_back(static_cast<float>(q.confidence));
      }
      t.complete = true;
      t.tool = static_cast<m::Tool>(s.tool);
      strokes.publish(t, source_ns);
      if (!f.curve) {
        node.diagnostic(m::Severity::Info, "stroke_dropped", f.dropped, "curves");
        continue;
      }
      const auto& c = *f.curve;
      m::SmoothedCurveT o;
      o.stroke_id = c.stroke_id;
      o.points = m::to_msgs(c.points);
      o.spacing = c.spacing;
      o.sharp = c.sharp;
      o.control_points = m::to_msgs(c.spline.control_points);
      o.knots = c.spline.knots;
      o.degree = static_cast<std::uint8_t>(c.spline.degree);
      o.rms_residual = c.rms_residual;
      o.tool = static_cast<m::Tool>(c.tool);
      o.begin_ns = c.begin_ns;
      o.end_ns = c.end_ns;
      o.raw_samples = static_cast<std::uint32_t>(c.raw_samples);
      o.sampled_points = static_cast<std::uint32_t>(c.sampled_points);
      o.length = c.length;
      curves.publish(o, source_ns);
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  NodeInterface iface(
      "curve_smoother",
      "strokes from the draw button; causal preview; final smoothed curve (Gaussian, sampling, B-spline, resampling)");
  iface.input<m::PenPose>("pose", "fused pen pose (kalman_fuser)")
      .input<m::PenEvent>("events", "pen events: StrokeBegin/StrokeEnd (draw button), SharpCorner, ToolSelected", false)
      .output<m::Stroke>("preview",
                         "the stroke being drawn, causally smoothed (fixed lag); source_ns = the newest pose's")
      .output<m::Stroke>("strokes", "every finished stroke's raw poses (times, confidences)")
      .output<m::SmoothedCurve>("curves", "the final curve of every stroke");
  declare_params<curve_smoother::Params>(iface);
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    auto s = std::make_shared<Smoother>(
        Smoother{node, curve_smoother::CurveSmoother(read_params<curve_smoother::Params>(node))});
    node.on_message<m::PenPose>("pose", [s](const Message<m::PenPose>& msg) {
      if (msg->valid() && msg->tip()) {
        const Eigen::Vector3d tip = m::to_eigen(*msg->tip());
        if (tip.allFinite() &&
            s->stage.on_pose({msg->time_ns() != 0 ? msg->time_ns() : msg.info.source_ns, tip,
                              std::clamp(msg->confidence(), 0.0, 1.0), msg->source() == m::PoseSource::DeadReckoned}))
          s->publish_preview(msg.info.source_ns);
      }
      s->finish(s->stage.flush(now_ns()));
    });
    if (node.input_connected("events"))
      node.on_message<m::PenEvent>("events", [s](const Message<m::PenEvent>& msg) {
        const std::int64_t t = msg->host_receive_ns() != 0 ? msg->host_receive_ns() : msg.info.source_ns;
        s->stage.on_event(static_cast<curve_smoother::Event>(msg->kind()), static_cast<std::uint8_t>(msg->tool()), t);
        s->finish(s->stage.flush(now_ns()));
      });
    node.every(0.05, [s] { s->finish(s->stage.flush(now_ns())); });
    node.on_stop([s] { s->finish(s->stage.stop(now_ns())); });
  });
}
