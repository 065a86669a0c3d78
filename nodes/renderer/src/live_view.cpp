#include "fires/renderer/live_view.hpp"

#include <GLFW/glfw3.h>
#include <imgui.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "fires/geometry/mesh_validation.hpp"
#include "fires/render/camera.hpp"
#include "fires/render/context.hpp"
#include "fires/render/image.hpp"
#include "fires/render/live_scene.hpp"
#include "fires/render/mesh_fields.hpp"
#include "fires/render/overlay.hpp"
#include "fires/render/pen_navigation.hpp"
#include "fires/render/picking.hpp"
#include "fires/render/renderer.hpp"
#include "fires/render/view_json.hpp"

namespace fires::renderer {
namespace r = fires::render;

void Params::validate() const {
  auto fail = [](const std::string& s) { throw std::invalid_argument(s); };
  if (!(fps > 0 && fps <= 240)) fail("renderer parameter fps must be in (0, 240].");
  if (width < 16 || height < 16 || width > 8192 || height > 8192)
    fail("renderer parameters width and height must be between 16 and 8192 pixels.");
  if (trail < 0) fail("renderer parameter trail must not be negative.");
  if (event_capacity < 1) fail("renderer parameter event_capacity must be at least 1.");
  if (!(snapshot_every >= 0)) fail("renderer parameter snapshot_every must not be negative.");
  if (!(navigate_behind >= 0)) fail("renderer parameter navigate_behind must not be negative.");
  if (!r::parse_view_preset(view))
    fail("renderer parameter view must be free, rotating, top or side, not '" + view + "'.");
  parse_script(script);
}

std::vector<ScriptStep> parse_script(const std::vector<std::string>& script) {
  std::vector<ScriptStep> steps;
  for (const std::string& item : script) {
    const auto bad = [&](const std::string& why) {
      return std::invalid_argument("renderer parameter script: step '" + item + "' " + why + ".");
    };
    const std::size_t colon = item.find(':');
    if (colon == std::string::npos) throw bad("is not KIND:ARGUMENT");
    const std::string kind = item.substr(0, colon), arg = item.substr(colon + 1);
    const auto number = [&](bool integer) {
      std::size_t used = 0;
      double v = 0;
      try {
        v = std::stod(arg, &used);
      } catch (const std::logic_error&) {
        used = 0;
      }
      if (used == 0 || used != arg.size() || !std::isfinite(v) || v < 0 || (integer && v != std::floor(v)))
        throw bad(integer ? "needs a whole number >= 0" : "needs a number of seconds >= 0");
      return v;
    };
    ScriptStep st;
    if (kind == "wait") {
      st.kind = ScriptStep::Kind::Wait;
      st.seconds = number(false);
    } else if (kind == "wait_network") {
      st.kind = ScriptStep::Kind::WaitNetwork;
      st.number = static_cast<std::uint64_t>(number(true));
    } else if (kind == "click") {
      if (arg.empty()) throw bad("needs a button label");
      st.kind = ScriptStep::Kind::Click;
      st.label = arg;
    } else if (kind == "click_network") {
      st.kind = ScriptStep::Kind::ClickNetwork;
      st.number = static_cast<std::uint64_t>(number(true));
    } else {
      throw bad("has an unknown kind (wait, wait_network, click, click_network)");
    }
    steps.push_back(std::move(st));
  }
  return steps;
}

namespace {
constexpr r::Color kRed{0.9f, 0.15f, 0.12f, 1}, kBlue{0.15f, 0.35f, 1, 1}, kYellow{1, 0.85f, 0.1f, 1};
constexpr r::Color kGreen{0.3f, 1, 0.4f, 1}, kWhite{0.95f, 0.95f, 0.95f, 1}, kTrail{0.3f, 0.8f, 0.5f, 1};

r::Polyline polyline(const Curve& c) {
  r::Polyline l;
  l.id = c.id;
  l.closed = c.closed;
  l.color = c.sharp ? kBlue : kRed;
  l.points.reserve(c.points.size());
  for (const auto& p : c.points) l.points.push_back(p.cast<float>());
  return l;
}

std::int64_t monotonic_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();  // CLOCK_MONOTONIC on Linux
}

struct PostedSurface {
  std::shared_ptr<const Surface> surface;
  std::int64_t posted_ns = 0;  // when post_surface handed it over
};

/// Where one frame's time went, CLOCK_MONOTONIC ns (0: the stage did not happen in this frame). Written
/// into the snapshot's JSON as "timing_ns" so a run's recording says which stage a latency came from.
struct FrameTiming {
  std::int64_t surface_posted = 0, frame = 0, installed = 0, drawn = 0, read = 0, encoded = 0, written = 0;
  nlohmann::json json() const {
    return {{"surface_posted", surface_posted},
            {"frame", frame},
            {"installed", installed},
            {"drawn", drawn},
            {"read", read},
            {"encoded", encoded},
            {"written", written}};
  }
};

struct PoseSample {
  Eigen::Vector3d tip, direction;
  std::int64_t time_ns = 0;
};

void write_text_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::trunc);
    f << text << '\n';
    if (!f) throw std::runtime_error("cannot write " + path + ".");
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace

struct LiveView::Impl {
  explicit Impl(Params params)
      : p(std::move(params)),
        live(static_cast<std::size_t>(p.event_capacity)),
        diagnostics(static_cast<std::size_t>(p.event_capacity)) {}

  Params p;
  r::LiveScene live;
  r::BoundedQueue<std::string> diagnostics;
  r::KeepLast<PostedSurface> surface;
  r::KeepLast<PoseSample> pose;
  r::KeepLast<std::string> tool;
  std::mutex trail_mutex;
  std::deque<Eigen::Vector3f> trail;

  // The render thread.
  std::thread thread;
  std::mutex wake_mutex;
  std::condition_variable wake;
  bool stop_requested = false;
  bool surface_waiting = false;  // a surface was posted: draw it now, not at the next frame tick
  mutable std::mutex error_mutex;
  std::string error;

  // Drawing state (owned by whichever thread draws).
  struct Gl {
    std::unique_ptr<r::HeadlessContext> headless;
    std::unique_ptr<r::Window> window;
    std::unique_ptr<r::Renderer> renderer;
    std::unique_ptr<r::Framebuffer> target;
    std::unique_ptr<r::ImGuiOverlay> overlay;
  } gl;
  r::Scene scene;
  r::Camera camera{-Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitZ()};  // tracking world: y down, z ahead
  r::PenNavigator navigator;
  std::uint64_t surface_revision = 0, snapshot_index = 0;
  bool surface_new = false;
  FrameTiming timing;  // the frame being drawn
  std::string current_tool = "none", last_diagnostic;
  std::atomic<std::uint64_t> frames{0}, snapshots{0}, curves_shown{0};
  bool user_camera = false, n_down = false, f_down = false;
  r::LegendLayout status_box;
  // The command panel.
  r::BoundedQueue<msgs::CommandT> commands{256};
  std::mutex mouse_mutex;
  struct Mouse {
    double x = -1, y = -1;
    bool down = false;
  } mouse, mouse_prev;
  bool mouse_injected = false, press_on_view = false;
  double press_x = 0, press_y = 0;
  std::optional<r::CurvePick> picked;
  float sharpness = 1;
  std::uint64_t command_id = 0;
  std::map<std::string, std::array<float, 4>> buttons;           // label → x, y, w, h (the last frame's)
  std::map<std::string, std::array<float, 4>> previous_buttons;  // the frame before's
  double last_x = 0, last_y = 0;
  // Scripted panel input (Params::script): the step running, its phase and start.
  std::vector<ScriptStep> script;
  std::size_t script_index = 0;
  int script_phase = 0;
  std::chrono::steady_clock::time_point step_started;
  double target_x = 0, target_y = 0;
  std::atomic<bool> script_done{false};
  std::atomic<std::uint64_t> network_posted{0};
  std::uint64_t network_drawn = 0;

  void make_gl(bool window) {
    if (window) {
      r::WindowOptions o;
      o.width = static_cast<int>(p.width);
      o.height = static_cast<int>(p.height);
      o.title = "FIRES renderer";
      o.imgui = false;
      gl.window = std::make_unique<r::Window>(o);
      gl.window->make_current();
    } else {
      gl.headless = std::make_unique<r::HeadlessContext>();
      gl.headless->make_current();
      gl.target = std::make_unique<r::Framebuffer>(static_cast<int>(p.width), static_cast<int>(p.height));
    }
    gl.renderer = std::make_unique<r::Renderer>();
    // Finished curves over the trail that runs along them and over a surface through them.
    auto curves = std::make_shared<r::PolylineSet>();
    curves->on_top = true;
    curves->width_px = 3;
    scene.set_polylines("curves", curves);
    gl.overlay = std::make_unique<r::ImGuiOverlay>();
    camera.set_preset(*r::parse_view_preset(p.view), scene.bounding_sphere(), double(p.width) / p.height);
  }

  void install_surface(const Surface& s) {
    auto data = std::make_shared<r::MeshData>();
    try {
      geometry::PolygonSoup soup;
      for (const auto& v : s.vertices) soup.points.emplace_back(v.x(), v.y(), v.z());
      for (std::size_t i = 0; i + 2 < s.triangles.size(); i += 3)
        soup.faces.push_back({int(s.triangles[i]), int(s.triangles[i + 1]), int(s.triangles[i + 2])});
      const geometry::TriMesh mesh = geometry::build_trimesh(soup, "surface");
      *data = r::mesh_data(mesh);
      r::add_app_a_fields(*data, mesh);
    } catch (const std::exception&) {
      // Not a manifold triangle mesh: drawn as given, coloured by its own quality values.
      *data = r::MeshData{};
      for (const auto& v : s.vertices) data->positions.push_back(v.cast<float>());
      for (std::size_t i = 0; i + 2 < s.triangles.size(); i += 3)
        if (s.triangles[i] < s.vertices.size() && s.triangles[i + 1] < s.vertices.size() &&
            s.triangles[i + 2] < s.vertices.size())
          data->add_face({s.triangles[i], s.triangles[i + 1], s.triangles[i + 2]});
      data->normals = data->computed_normals();
      if (s.quality.size() == s.vertices.size()) data->fields[r::ScalarField::MeanCurvature] = s.quality;
    }
    scene.set_mesh("surface", data);
    surface_revision = s.revision;
    surface_new = true;
  }

  void window_input(int w, int h) {
    GLFWwindow* win = gl.window->handle();
    const bool n = glfwGetKey(win, GLFW_KEY_N) == GLFW_PRESS, f = glfwGetKey(win, GLFW_KEY_F) == GLFW_PRESS;
    if (n && !n_down) navigate->store(!navigate->load());
    if (f && !f_down) user_camera = false;
    n_down = n;
    f_down = f;
    double x = 0, y = 0;
    glfwGetCursorPos(win, &x, &y);
    const double dx = x - last_x, dy = y - last_y;
    last_x = x;
    last_y = y;
    const bool left = glfwGetMouseButton(win, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
    {
      std::lock_guard lock(mouse_mutex);
      if (!mouse_injected) mouse = {x, y, left};
    }
    if (left && press_on_view) camera.rotate_drag(dx, dy), user_camera = true;
    if (glfwGetMouseButton(win, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS) camera.zoom_drag(dy), user_camera = true;
    if (glfwGetMouseButton(win, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS) camera.pan_drag(dx, dy, h), user_camera = true;
    (void)w;
  }

  std::atomic<bool>* navigate = nullptr;

  /// One frame into the bound target; `png` non-empty: also written, with its .json.
  void draw(const std::string& png, double dt) {
    timing = FrameTiming{};
    timing.frame = monotonic_ns();
    int w = static_cast<int>(p.width), h = static_cast<int>(p.height);
    if (gl.window) {
      gl.window->poll_events();
      std::tie(w, h) = gl.window->framebuffer_size();
      window_input(w, h);
      r::Framebuffer::bind_default(w, h);
    } else {
      gl.target->bind();
    }
    const std::uint64_t network_revision = network_posted.load();  // read first: the applied set is as new
    live.apply(scene);
    network_drawn = network_revision;
    if (auto s = surface.take()) {
      timing.surface_posted = s->posted_ns;
      install_surface(*s->surface);
      timing.installed = monotonic_ns();
    }
    if (auto t = tool.take()) current_tool = *t;
    for (auto& d : diagnostics.drain()) last_diagnostic = std::move(d);
    const auto it = scene.polylines().find("curves");
    curves_shown = it == scene.polylines().end() || !it->second.data ? 0 : it->second.data->lines.size();

    const double aspect = double(w) / std::max(h, 1);
    const auto sample = pose.take();
    if (navigate->load()) {
      if (sample) navigator.update(sample->tip, sample->direction, sample->time_ns);
      camera.set_view_override(navigator.has_view() ? std::optional<Eigen::Matrix4d>(navigator.view()) : std::nullopt);
    } else {
      camera.set_view_override(std::nullopt);
      navigator.reset();
      if (camera.preset() == r::ViewPreset::Rotating) camera.advance(dt);
      if (!user_camera) camera.fit(scene.bounding_sphere(), aspect);
    }
    const r::ViewParams view = camera.view(w, h);
    r::RenderOptions options;
    const bool has_surface = scene.meshes().count("surface") > 0;
    options.mode = has_surface ? r::RenderMode::MeanCurvature : r::RenderMode::Smooth;
    gl.renderer->render(scene, view, options);

    ImDrawList* list = gl.overlay->begin(w, h);
    const r::LiveScene::Stats st = live.stats();
    std::vector<std::string> lines{"tool: " + current_tool,
                                   "curves: " + std::to_string(curves_shown.load()) +
                                       "   skipped: " + std::to_string(st.replaced) +
                                       "   dropped: " + std::to_string(st.events_dropped + diagnostics.dropped())};
    if (!last_diagnostic.empty()) lines.push_back("diagnostic: " + last_diagnostic);
    if (navigate->load()) lines.push_back("navigation by the pen (N)");
    if (has_surface) {
      lines.push_back("surface revision " + std::to_string(surface_revision));
      if (const auto range = gl.renderer->scalar_range(scene, "surface", options))
        r::draw_legend(list, r::legend_layout(w, h), gl.renderer->color_map(), *range, "Mean curvature");
    }
    status_box = r::draw_status(list, lines);
    bool panel = gl.window != nullptr;  // headless only when a caller or the script feeds it mouse input
    if (!script.empty()) {
      panel = true;
      run_script(view);
    }
    {
      std::lock_guard lock(mouse_mutex);
      panel = panel || mouse_injected;
    }
    // The panel sits at the top-right, left of the legend when there is one.
    if (panel) draw_panel(view, has_surface ? r::legend_layout(w, h).x - 60 : static_cast<float>(w) - 10);
    gl.overlay->end();
    timing.drawn = monotonic_ns();  // issued; the read below waits for the drawing to finish
    ++frames;
    // The window's PNG is its back buffer, read before the swap shows it.
    if (gl.window && !png.empty()) write_snapshot(png, view, r::Framebuffer::read_default(w, h));
    if (gl.window) gl.window->swap_buffers();
    if (gl.target && (surface_new || !png.empty())) {
      const r::Image image = gl.target->read();  // one read for both files
      if (surface_new) {
        surface_new = false;
        write_snapshot(out("surface-" + std::to_string(surface_revision) + ".png"), view, image);
      }
      if (!png.empty()) write_snapshot(png, view, image);
    }
  }

  void send(msgs::CommandT c) {
    c.command_id = ++command_id;
    c.time_ns =
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
            .count();  // CLOCK_MONOTONIC on Linux
    if (c.name.empty()) c.name = msgs::EnumNameCommandKind(c.kind);
    commands.push(std::move(c));
  }

  bool button(const char* label) {
    const bool clicked = ImGui::Button(label);
    const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
    buttons[label] = {a.x, a.y, b.x - a.x, b.y - a.y};
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", label);
    return clicked;
  }

  /// Advances the script by one frame: waits, or one phase of a click (move, press, release, settle)
  /// written into the mouse state the panel reads. Throws std::runtime_error when a step's target
  /// does not show in time.
  void run_script(const r::ViewParams& view) {
    if (script_index >= script.size()) return;
    const ScriptStep& st = script[script_index];
    const auto now = std::chrono::steady_clock::now();
    if (script_phase == 0) {
      step_started = now;
      script_phase = 1;
    }
    const double elapsed = std::chrono::duration<double>(now - step_started).count();
    const auto fail = [&](const std::string& what) {
      throw std::runtime_error("script step " + std::to_string(script_index + 1) + ": " + what + ".");
    };
    const auto next = [&] {
      script_phase = 0;
      if (++script_index == script.size()) script_done = true;
    };
    const auto set_mouse = [&](bool down) {
      std::lock_guard lock(mouse_mutex);
      mouse = {target_x, target_y, down};
    };
    switch (st.kind) {
      case ScriptStep::Kind::Wait:
        if (elapsed >= st.seconds) next();
        return;
      case ScriptStep::Kind::WaitNetwork:
        if (network_drawn >= st.number) return next();
        if (elapsed > 30) fail("no network of revision " + std::to_string(st.number) + " within 30 s");
        return;
      case ScriptStep::Kind::Click:
      case ScriptStep::Kind::ClickNetwork: break;
    }
    if (script_phase == 1) {  // find the target: a button of the last frame, or a curve's projection
      std::optional<std::pair<double, double>> at;
      if (st.kind == ScriptStep::Kind::Click) {
        // Where the button was in the last two frames: the panel resizes itself a frame after its
        // content changes (a picked curve adds the sharpness controls), moving the buttons.
        const auto b = buttons.find(st.label), b0 = previous_buttons.find(st.label);
        if (b != buttons.end() && b0 != previous_buttons.end() && b->second == b0->second)
          at = {b->second[0] + b->second[2] / 2.0, b->second[1] + b->second[3] / 2.0};
      } else if (const auto it = scene.polylines().find("network");
                 it != scene.polylines().end() && it->second.data && st.number < it->second.data->lines.size()) {
        const auto& pts = it->second.data->lines[st.number].points;
        if (!pts.empty()) {
          const Eigen::Vector3d px = view.project(pts[pts.size() / 2].cast<double>());
          if (px.x() >= 0 && px.y() >= 0 && px.x() < view.width && px.y() < view.height) at = {px.x(), px.y()};
        }
      }
      if (!at) {
        if (elapsed > 10)
          fail(st.kind == ScriptStep::Kind::Click
                   ? "no panel button '" + st.label + "' within 10 s"
                   : "network curve " + std::to_string(st.number) + " not in view within 10 s");
        return;
      }
      std::tie(target_x, target_y) = *at;
      set_mouse(false);
    } else if (script_phase == 2) {
      set_mouse(true);
    } else if (script_phase == 3) {
      set_mouse(false);
    } else {
      return next();
    }
    ++script_phase;
  }

  /// The command panel (top-right, under the legend's space) and picking by click.
  void draw_panel(const r::ViewParams& view, float right) {
    previous_buttons = std::move(buttons);
    buttons.clear();  // the buttons of this frame only
    Mouse m;
    {
      std::lock_guard lock(mouse_mutex);
      m = mouse;
    }
    ImGuiIO& io = ImGui::GetIO();  // the overlay's context: read at its next frame
    io.MousePos = ImVec2(static_cast<float>(m.x), static_cast<float>(m.y));
    io.MouseDown[0] = m.down;
    ImGui::SetNextWindowPos(ImVec2(right, 10), ImGuiCond_Always, ImVec2(1, 0));
    ImGui::SetNextWindowBgAlpha(0.6f);
    ImGui::Begin("Commands", nullptr,
                 ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_AlwaysAutoResize |
                     ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoSavedSettings);
    const msgs::Tool tools[] = {msgs::Tool::Insert, msgs::Tool::Hole,    msgs::Tool::Glue,   msgs::Tool::Skin,
                                msgs::Tool::Mirror, msgs::Tool::Align,   msgs::Tool::Delete, msgs::Tool::Sharpness,
                                msgs::Tool::Select, msgs::Tool::Navigate};
    int i = 0;
    for (const msgs::Tool t : tools) {
      if (i++ % 3 != 0) ImGui::SameLine();
      if (button(msgs::EnumNameTool(t))) {
        msgs::CommandT c;
        c.kind = msgs::CommandKind::SelectTool;
        c.tool = t;
        send(std::move(c));
        current_tool = msgs::EnumNameTool(t);
        navigate->store(t == msgs::Tool::Navigate);
      }
    }
    ImGui::Separator();
    const std::pair<const char*, msgs::CommandKind> actions[] = {{"Confirm", msgs::CommandKind::Confirm},
                                                                 {"Cancel", msgs::CommandKind::Cancel},
                                                                 {"Undo", msgs::CommandKind::Undo},
                                                                 {"Redo", msgs::CommandKind::Redo},
                                                                 {"Save", msgs::CommandKind::Save}};
    i = 0;
    for (const auto& [label, kind] : actions) {
      if (i++ % 3 != 0) ImGui::SameLine();
      if (button(label)) {
        msgs::CommandT c;
        c.kind = kind;
        send(std::move(c));
      }
    }
    ImGui::Separator();
    if (picked) {
      ImGui::Text("picked curve %llu", static_cast<unsigned long long>(picked->id));
      ImGui::SliderFloat("sharpness", &sharpness, 0, 1, "%.2f");
      if (button("Apply sharpness")) {
        msgs::CommandT c;
        c.kind = msgs::CommandKind::SetSharpness;
        c.value = sharpness;
        c.point = std::make_unique<msgs::Vec3>(picked->point.x(), picked->point.y(), picked->point.z());
        send(std::move(c));
      }
    } else {
      ImGui::TextUnformatted("click a curve to pick it");
    }
    const bool over_panel =
        ImGui::IsWindowHovered(ImGuiHoveredFlags_AllowWhenBlockedByActiveItem) || ImGui::IsAnyItemActive();
    ImGui::End();
    // A click (press and release within 3 px) on the view, not on the panel, picks a curve.
    if (m.down && !mouse_prev.down) {
      press_on_view = !over_panel;
      press_x = m.x;
      press_y = m.y;
    }
    if (!m.down && mouse_prev.down && press_on_view && std::hypot(m.x - press_x, m.y - press_y) <= 3) {
      picked.reset();
      if (auto p = r::pick_curve(scene, view, m.x, m.y); p && (p->set == "curves" || p->set == "network")) picked = p;
      if (picked) {
        msgs::CommandT c;
        c.kind = msgs::CommandKind::SelectNear;
        c.point = std::make_unique<msgs::Vec3>(picked->point.x(), picked->point.y(), picked->point.z());
        send(std::move(c));
      }
    }
    mouse_prev = m;
  }

  void write_snapshot(const std::string& path, const r::ViewParams& view, const r::Image& image) {
    timing.read = monotonic_ns();
    std::filesystem::create_directories(std::filesystem::path(path).parent_path());
    const std::vector<std::uint8_t> bytes = r::encode_png(image, path);
    timing.encoded = monotonic_ns();
    r::write_file_atomically(bytes, path);
    timing.written = monotonic_ns();
    nlohmann::json ids = nlohmann::json::array();
    if (const auto it = scene.polylines().find("curves"); it != scene.polylines().end() && it->second.data)
      for (const auto& l : it->second.data->lines) ids.push_back(l.id);
    const Counts c = counts();
    const std::string json_path = path.substr(0, path.size() - 4) + ".json";
    nlohmann::json shot = r::view_params_json(view);  // width, height, view, projection, eye
    shot.update(nlohmann::json{{"png", path},
                               {"curves", ids},
                               {"buttons", buttons},
                               {"picked", picked ? nlohmann::json(picked->id) : nlohmann::json()},
                               {"status_box", {status_box.x, status_box.y, status_box.w, status_box.h}},
                               {"surface_revision", surface_revision},
                               {"network_revision", network_drawn},
                               {"tool", current_tool},
                               {"diagnostic", last_diagnostic},
                               {"navigating", navigate->load()},
                               {"window", gl.window != nullptr},
                               {"posted", c.posted},
                               {"skipped", c.skipped},
                               {"events", c.events},
                               {"events_dropped", c.events_dropped},
                               {"frames", c.frames},
                               {"timing_ns", timing.json()}});
    write_text_atomically(json_path, shot.dump());
    ++snapshots;
  }

  std::string out(const std::string& name) const { return (std::filesystem::path(p.out_dir) / name).string(); }

  void run(const std::function<void(int)>& finished) {
    try {
      make_gl(!p.headless);
      const auto period = std::chrono::duration<double>(1.0 / p.fps);
      auto next = std::chrono::steady_clock::now();
      auto last = next, last_snapshot = next;
      while (true) {
        {
          // A new surface wakes the thread at once (its picture is the latency budget's last part); other
          // state waits for the next tick, so the thread draws at most fps frames a second plus one per
          // surface revision.
          std::unique_lock lock(wake_mutex);
          wake.wait_until(lock, next, [&] { return stop_requested || surface_waiting; });
          if (stop_requested) break;
          surface_waiting = false;
        }
        const auto now = std::chrono::steady_clock::now();
        if (now >= next)
          next = std::max(next + std::chrono::duration_cast<std::chrono::steady_clock::duration>(period), now);
        const double dt = std::chrono::duration<double>(now - last).count();
        last = now;
        std::string png;
        if (p.headless && p.snapshot_every > 0 &&
            std::chrono::duration<double>(now - last_snapshot).count() >= p.snapshot_every) {
          last_snapshot = now;
          png = out("snapshot-" + std::to_string(snapshot_index++) + ".png");
        }
        draw(png, dt);  // a frame that installs a new surface also writes surface-<revision>.png
        if (gl.window && gl.window->should_close()) {
          draw(out("final.png"), 0);
          if (finished) finished(0);
          release_gl();  // the window closes now, not when the node gets round to stopping
          return;
        }
      }
      draw(out("final.png"), 0);  // headless: the offscreen target; a window: its back buffer
    } catch (const std::exception& e) {
      std::lock_guard lock(error_mutex);
      error = e.what();
      if (finished) finished(1);
    }
    release_gl();
  }

  // GL objects first, while their context is current; the context (window) last.
  void release_gl() {
    gl.overlay.reset();
    gl.target.reset();
    gl.renderer.reset();
    gl.window.reset();
    gl.headless.reset();
  }

  Counts counts() const {
    const r::LiveScene::Stats st = live.stats();
    Counts c;
    c.posted = st.posted + surface.posted() + pose.posted() + tool.posted();
    c.skipped = st.replaced + surface.replaced() + pose.replaced() + tool.replaced();
    c.events = st.events + diagnostics.pushed();
    c.events_dropped = st.events_dropped + diagnostics.dropped();
    c.frames = frames.load();
    c.snapshots = snapshots.load();
    c.curves_shown = curves_shown.load();
    return c;
  }
};

LiveView::LiveView(Params params) {
  params.validate();
  navigate_ = params.navigate;
  impl_ = std::make_unique<Impl>(std::move(params));
  impl_->navigator = r::PenNavigator([&] {
    r::PenNavigationOptions o;
    o.behind = impl_->p.navigate_behind;
    return o;
  }());
  impl_->navigate = &navigate_;
  impl_->script = parse_script(impl_->p.script);
  if (!impl_->script.empty()) impl_->mouse_injected = true;  // the script's input replaces the mouse
}

LiveView::~LiveView() { stop(); }

void LiveView::post_frame(const CameraImage& image) {
  auto f = std::make_shared<r::FrameImage>();
  f->width = image.width;
  f->height = image.height;
  f->channels = 1;
  f->pixels = image.gray;
  // Left at the bottom-left, right beside it; a quarter of the view wide, at the image's aspect.
  const double aspect = double(impl_->p.width) / impl_->p.height;
  f->w = 0.24f;
  f->h = image.width > 0 ? static_cast<float>(f->w * aspect * image.height / image.width) : 0.2f;
  f->x = image.camera == "right" ? 0.26f : 0.01f;
  f->y = 0.99f - f->h;
  for (const auto& b : image.blobs)
    f->markers.push_back({static_cast<float>(b.x()), static_cast<float>(b.y()), std::max(3.0f, image.width / 80.0f)});
  impl_->live.post_frame("camera-" + image.camera, std::move(f));
}

void LiveView::post_points(const std::vector<Eigen::Vector3d>& points) {
  auto s = std::make_shared<r::PointSet>();
  for (const auto& q : points) s->positions.push_back(q.cast<float>());
  s->color = kYellow;
  s->size_px = 5;
  impl_->live.post_points("points", std::move(s));
}

void LiveView::post_pose(const Eigen::Vector3d& tip, const Eigen::Vector3d& direction, std::int64_t time_ns) {
  if (!tip.allFinite() || !direction.allFinite() || direction.norm() < 1e-9) return;
  auto pen = std::make_shared<r::PenGlyph>();
  pen->tip = tip.cast<float>();
  pen->direction = direction.normalized().cast<float>();
  pen->color = kGreen;
  impl_->live.post_pen("pen", std::move(pen));
  auto trail = std::make_shared<r::PolylineSet>();
  {
    std::lock_guard lock(impl_->trail_mutex);
    impl_->trail.push_back(tip.cast<float>());
    while (impl_->trail.size() > static_cast<std::size_t>(impl_->p.trail)) impl_->trail.pop_front();
    r::Polyline l;
    l.points.assign(impl_->trail.begin(), impl_->trail.end());
    l.color = kTrail;
    trail->lines.push_back(std::move(l));
  }
  trail->width_px = 1;
  impl_->live.post_polylines("trail", std::move(trail));
  impl_->pose.post({tip, direction.normalized(), time_ns});
}

void LiveView::post_preview(const std::vector<Eigen::Vector3d>& points) {
  auto s = std::make_shared<r::PolylineSet>();
  s->lines.push_back(polyline({0, points, false, false}));
  s->lines.back().color = kYellow;
  s->width_px = 2;
  impl_->live.post_polylines("preview", std::move(s));
}

void LiveView::post_network(const Network& network) {
  auto s = std::make_shared<r::PolylineSet>();
  for (const auto& c : network.curves) s->lines.push_back(polyline(c));
  s->width_px = 3;
  s->on_top = true;
  impl_->live.post_polylines("network", std::move(s));
  impl_->network_posted = network.revision;
}

void LiveView::post_surface(Surface surface) {
  impl_->surface.post({std::make_shared<const Surface>(std::move(surface)), monotonic_ns()});
  {
    std::lock_guard lock(impl_->wake_mutex);
    impl_->surface_waiting = true;
  }
  impl_->wake.notify_all();
}

void LiveView::post_truth(const Eigen::Vector3d& tip) {
  auto s = std::make_shared<r::PointSet>();
  s->positions.push_back(tip.cast<float>());
  s->color = kWhite;
  s->size_px = 4;
  impl_->live.post_points("truth", std::move(s));
}

void LiveView::post_tool(const std::string& tool) { impl_->tool.post(tool); }

bool LiveView::push_curve(Curve curve) {
  impl_->live.post_polylines("preview", nullptr);  // the stroke is finished: its preview goes
  return impl_->live.push_polyline("curves", polyline(curve));
}

bool LiveView::push_diagnostic(const std::string& text) { return impl_->diagnostics.push(text); }

void LiveView::start() {
  if (impl_->thread.joinable()) return;
  impl_->stop_requested = false;
  impl_->thread = std::thread([this] { impl_->run(finished_); });
}

void LiveView::stop() {
  if (!impl_ || !impl_->thread.joinable()) return;
  {
    std::lock_guard lock(impl_->wake_mutex);
    impl_->stop_requested = true;
  }
  impl_->wake.notify_all();
  impl_->thread.join();
}

void LiveView::render_once(const std::string& png) {
  if (!impl_->gl.headless) impl_->make_gl(false);
  impl_->gl.headless->make_current();
  impl_->draw(png, 0);
}

Counts LiveView::counts() const { return impl_->counts(); }

bool LiveView::script_finished() const { return impl_->script_done.load(); }

std::vector<msgs::CommandT> LiveView::take_commands() { return impl_->commands.drain(); }

void LiveView::inject_mouse(double x, double y, bool left_down) {
  std::lock_guard lock(impl_->mouse_mutex);
  impl_->mouse_injected = true;
  impl_->mouse = {x, y, left_down};
}

void LiveView::select_tool(msgs::Tool tool) {
  impl_->tool.post(msgs::EnumNameTool(tool));
  navigate_.store(tool == msgs::Tool::Navigate);
}

std::string LiveView::error() const {
  std::lock_guard lock(impl_->error_mutex);
  return impl_->error;
}

}  // namespace fires::renderer
