// fires-iss-editor: the interactive surface sketching editor (thesis §5; docs/interaction.md). Drawn
// curves, pen events and commands in; the polyline mesh (revision +1 per change) and diagnostics
// out. Message ↔ struct conversion and wiring only; the stage is fires/iss_editor/editor.hpp.
#include "fires/graph_file/run_node.hpp"
#include "fires/iss_editor/editor.hpp"
#include "fires/mesh_codec/polyline_mesh_codec.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/node.hpp"
#include "fires/runtime/params.hpp"

namespace {
using namespace fires;
using namespace fires::runtime;
namespace m = fires::msgs;
namespace ed = fires::iss_editor;

// A bad session file at start is bad configuration (exit 2 with its sentence), as bad params are.
std::shared_ptr<ed::Editor> make_editor(const Node& node) {
  const auto p = read_params<ed::Params>(node);  // std::invalid_argument → exit 2
  try {
    return std::make_shared<ed::Editor>(p);
  } catch (const geometry::iss::SessionError& e) {
    throw std::invalid_argument(e.what());
  }
}

ed::Command to_command(const m::Command& c) {
  ed::Command out;
  switch (c.kind()) {
    case m::CommandKind::SelectTool: out.action = ed::Action::SelectTool; break;
    case m::CommandKind::SelectNear: out.action = ed::Action::SelectNear; break;
    case m::CommandKind::Confirm: out.action = ed::Action::Confirm; break;
    case m::CommandKind::Cancel: out.action = ed::Action::Cancel; break;
    case m::CommandKind::Undo: out.action = ed::Action::Undo; break;
    case m::CommandKind::Redo: out.action = ed::Action::Redo; break;
    case m::CommandKind::SetSharpness: out.action = ed::Action::SetSharpness; break;
    case m::CommandKind::Save: out.action = ed::Action::Save; break;
    case m::CommandKind::Load: out.action = ed::Action::Load; break;
    case m::CommandKind::Custom: throw std::invalid_argument("a custom command the editor does not know");
  }
  out.tool = c.tool();
  if (c.point()) out.point = Eigen::Vector3d(c.point()->x(), c.point()->y(), c.point()->z());
  out.radius = c.radius();
  out.value = c.value();
  out.path = c.path() ? c.path()->str() : "";
  out.steps = c.steps();
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  NodeInterface iface("iss_editor", "interactive surface sketching: drawn curves become a curve network with topology");
  iface.input<m::SmoothedCurve>("curves", "finished smoothed curves (curve smoother)")
      .input<m::PenEvent>("events", "pen events: ToolSelected, Confirm, Cancel, Undo, Redo", false)
      .input<m::Command>("commands", "Command messages (docs/interaction.md §2) from a GUI or script", false)
      .output<m::PolylineMesh>("network", "the curve network, revision +1 per change; republished on start")
      .output<m::Diagnostic>("diagnostics", "what each stroke or command did, or why it was refused");
  declare_params<ed::Params>(iface);
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    const auto editor = make_editor(node);
    auto network = node.output<m::PolylineMesh>("network");
    auto diagnostics = node.output<m::Diagnostic>("diagnostics");
    auto emit = [editor, network, diagnostics](const ed::Outcome& o, std::int64_t source_ns) mutable {
      if (o.network_changed)
        network.publish(mesh_codec::build_message(network.builder(), editor->session().network(), editor->revision()),
                        source_ns);
      for (const auto& d : o.diagnostics) {
        m::DiagnosticT msg;
        msg.severity = d.severity == ed::Severity::Info      ? m::Severity::Info
                       : d.severity == ed::Severity::Warning ? m::Severity::Warning
                                                             : m::Severity::Error;
        msg.code = d.code;
        msg.text = d.text;
        msg.subject = ed::tool_name(editor->tool());
        diagnostics.publish(msg, source_ns);
      }
    };
    node.on_start([editor, emit]() mutable { emit({true, {}}, now_ns()); });
    node.on_message<m::SmoothedCurve>("curves", [editor, emit](const Message<m::SmoothedCurve>& msg) mutable {
      ed::Curve c{msg->stroke_id(), {}, msg->sharp(), msg->tool(), msg->end_ns()};
      if (msg->points())
        for (const auto* p : *msg->points()) c.points.emplace_back(p->x(), p->y(), p->z());
      emit(editor->on_curve(c, now_ns()), msg.info.source_ns);
    });
    node.on_message<m::PenEvent>("events", [editor, emit](const Message<m::PenEvent>& msg) mutable {
      const auto k = msg->kind();
      const std::int64_t t = now_ns();
      if (k == m::PenEventKind::ToolSelected) emit(editor->on_tool_selected(msg->tool(), t), t);
      if (k == m::PenEventKind::Confirm) emit(editor->on_command({ed::Action::Confirm}, t), t);
      if (k == m::PenEventKind::Cancel) emit(editor->on_pen_cancel(t), t);
      if (k == m::PenEventKind::Undo) emit(editor->on_command({ed::Action::Undo}, t), t);
      if (k == m::PenEventKind::Redo) emit(editor->on_command({ed::Action::Redo}, t), t);
    });
    node.on_message<m::Command>("commands", [editor, emit](const Message<m::Command>& msg) mutable {
      const std::int64_t t = now_ns();
      try {
        emit(editor->on_command(to_command(*msg.operator->()), t), msg.info.source_ns);
      } catch (const std::invalid_argument& e) {
        const std::string name = msg->name() ? msg->name()->str() : "";
        emit({false, {{ed::Severity::Warning, "ignored", std::string(e.what()) + ": '" + name + "'"}}}, t);
      }
    });
    node.every(1.0, [editor, emit]() mutable { emit(editor->on_tick(now_ns()), now_ns()); });
  });
}
