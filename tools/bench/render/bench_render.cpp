// bench-render: frame time of meshviz (smooth and mean-curvature modes, panels and legend drawn)
// against a bare draw of the same vertex buffer with no UI, in the same run and the same GL
// context (EGL, Mesa's llvmpipe here), at 1280x720; and picking by ray cast.
//   bench-render [--mesh FILE] [--frames N] [--rounds R] [--picks P] [--json]
// Meshes: FILE (default ../shared/meshes/igea.ply) and FILE split once (every triangle into four
// at its edge midpoints: igea gives 1.07 M triangles), made here.
// A frame is timed from its first GL call to glFinish() returning (the image is complete).
// Rounds alternate the viewer and the bare draw, so both see the same machine load.
#include <CLI/CLI.hpp>
#include <imgui.h>
#include <backends/imgui_impl_opengl3.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <random>
#include <time.h>

#include "app.hpp"
#include "document.hpp"
#include "fires/geometry/mesh_validation.hpp"
#include "fires/render/context.hpp"
#include "fires/render/gl.hpp"
#include "fires/render/picking.hpp"
#include "fires/render/renderer.hpp"

using namespace fires;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kWidth = 1280, kHeight = 720;

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// CPU time of the whole process (llvmpipe's rasteriser threads included), ms: on a loaded
// machine it is the steadier measure of what a frame costs.
double cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

// Wall and CPU time of one call.
struct Timing {
  double wall, cpu;
};
template <class F>
Timing timed(F&& f) {
  const auto t0 = Clock::now();
  const double c0 = cpu_ms();
  f();
  glFinish();
  return {ms_since(t0), cpu_ms() - c0};
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::min<double>(v.size() - 1, std::floor(q * (v.size() - 1) + 0.5)))];
}

// Every triangle into four at its edge midpoints (shared midpoints, so the result stays closed).
geometry::PolygonSoup split_once(const geometry::TriMesh& mesh) {
  geometry::PolygonSoup s;
  for (auto v : mesh.vertices()) s.points.push_back(mesh.point(v));
  std::vector<int> midpoint(mesh.n_edges(), -1);
  for (auto e : mesh.edges()) {
    const auto h = mesh.halfedge_handle(e, 0);
    midpoint[e.idx()] = static_cast<int>(s.points.size());
    s.points.push_back(0.5 * (mesh.point(mesh.from_vertex_handle(h)) + mesh.point(mesh.to_vertex_handle(h))));
  }
  for (auto f : mesh.faces()) {
    int c[3], m[3], k = 0;
    for (auto h : mesh.fh_range(f)) {  // h goes from corner k to corner k+1
      c[k] = mesh.from_vertex_handle(h).idx();
      m[k] = midpoint[mesh.edge_handle(h).idx()];
      ++k;
    }
    s.faces.push_back({c[0], m[0], m[2]});
    s.faces.push_back({c[1], m[1], m[0]});
    s.faces.push_back({c[2], m[2], m[1]});
    s.faces.push_back({m[0], m[1], m[2]});
  }
  return s;
}

// The bare draw: the renderer's own vertex and index buffers, a minimal program (position
// through the matrix, a constant colour), no UI.
class BareDraw {
 public:
  BareDraw() {
    const char* vs =
        "#version 330 core\nlayout(location = 0) in vec3 p;\nuniform mat4 m;\n"
        "void main() { gl_Position = m * vec4(p, 1.0); }\n";
    const char* fs = "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(0.7, 0.7, 0.75, 1.0); }\n";
    program_ = glCreateProgram();
    for (auto [type, text] : {std::pair{GL_VERTEX_SHADER, vs}, std::pair{GL_FRAGMENT_SHADER, fs}}) {
      const GLuint s = glCreateShader(type);
      glShaderSource(s, 1, &text, nullptr);
      glCompileShader(s);
      glAttachShader(program_, s);
      glDeleteShader(s);
    }
    glLinkProgram(program_);
  }
  ~BareDraw() { glDeleteProgram(program_); }
  void draw(const render::GpuMeshBuffers& b, const render::ViewParams& view) {
    glViewport(0, 0, view.width, view.height);
    glClearColor(0.12f, 0.13f, 0.15f, 1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glUseProgram(program_);
    const Eigen::Matrix4f m = (view.projection * view.view).cast<float>();
    glUniformMatrix4fv(glGetUniformLocation(program_, "m"), 1, GL_FALSE, m.data());
    glBindVertexArray(b.vertex_array);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, b.index_buffer);
    glDrawElements(GL_TRIANGLES, b.index_count, GL_UNSIGNED_INT, nullptr);
    glBindVertexArray(0);
  }

 private:
  GLuint program_ = 0;
};

struct Row {
  std::string mesh, mode;
  std::size_t triangles = 0;
  // p50 over the frames, wall and CPU ms: the viewer (mesh + panels + legend), the library's
  // renderer alone (no UI), the bare draw.
  double viewer = 0, viewer_cpu = 0, renderer = 0, renderer_cpu = 0, bare = 0, bare_cpu = 0;
  // fastest frame (wall): the least disturbed by the machine's other work
  double viewer_min = 0, renderer_min = 0, bare_min = 0;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"bench-render: meshviz frame time vs a bare draw of the same buffers, and picking."};
  std::string mesh_file;
  int frames = 10, rounds = 5, picks = 500;
  bool as_json = false;
  std::string ui_png;
  cli.add_option("--ui-png", ui_png,
                 "write the last viewer frame (mesh, panels, legend) of each mode to PREFIX-MODE.png");
  cli.add_option("--mesh", mesh_file, "mesh (default: igea.ply from the shared meshes)");
  cli.add_option("--frames", frames, "frames per round (default 10)");
  cli.add_option("--rounds", rounds, "rounds (default 5): frames x rounds interleaved frames of each kind");
  cli.add_option("--picks", picks, "random picks on the split mesh (default 500)");
  cli.add_flag("--json", as_json, "print one JSON object as the last line");
  CLI11_PARSE(cli, argc, argv);
  if (mesh_file.empty()) {
    const char* shared = std::getenv("FIRES_SHARED_DIR");
    mesh_file = std::string(shared ? shared : "/work/shared") + "/meshes/igea.ply";
  }

  render::HeadlessContext context;
  std::cerr << "bench-render: " << render::gl_description() << " (EGL " << context.platform() << ")" << std::endl;
  ImGuiContext* imgui = ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;
  ImGui_ImplOpenGL3_Init("#version 330 core");
  render::Framebuffer target(kWidth, kHeight);
  nlohmann::json out;
  std::vector<Row> rows;
  {
    meshviz::App app;
    BareDraw bare;
    auto frame = [&] {
      return timed([&] {
        ImGuiIO& io = ImGui::GetIO();
        io.DisplaySize = ImVec2(kWidth, kHeight);
        io.DeltaTime = 1.0f / 60.0f;
        ImGui_ImplOpenGL3_NewFrame();
        ImGui::NewFrame();
        target.bind();
        app.frame(kWidth, kHeight, 0);
        ImGui::Render();
        ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
      });
    };

    std::cerr << "bench-render: loading " << mesh_file << std::endl;
    const meshviz::OperatorSpec op = meshviz::default_operator();
    meshviz::Loaded loaded = meshviz::load_mesh(mesh_file, op);
    std::vector<std::pair<std::string, std::shared_ptr<const meshviz::MeshState>>> meshes;
    meshes.emplace_back(std::filesystem::path(mesh_file).filename().string(), loaded.state);
    std::cerr << "bench-render: splitting every triangle in four" << std::endl;
    geometry::TriMesh split = geometry::build_trimesh(split_once(loaded.state->mesh()), "split mesh");
    meshes.emplace_back(
        meshes[0].first + " split",
        std::make_shared<meshviz::MeshState>(std::move(split), std::vector<std::vector<int>>(), "split once", op));
    for (const auto& [name, state] : meshes) {
      app.set_document(name, state);
      for (render::RenderMode mode : {render::RenderMode::Smooth, render::RenderMode::MeanCurvature}) {
        app.options().mode = mode;
        for (int i = 0; i < 3; ++i) frame();  // upload, range, fonts
        const auto buffers = app.renderer().mesh_buffers("mesh");
        if (!buffers) throw std::runtime_error("the viewer did not upload the mesh");
        const render::ViewParams view = app.camera().view(kWidth, kHeight);
        std::vector<double> viewer, viewer_cpu, lib, lib_cpu, baseline, baseline_cpu;
        auto keep = [](Timing t, std::vector<double>& wall, std::vector<double>& cpu) {
          wall.push_back(t.wall);
          cpu.push_back(t.cpu);
        };
        // Interleaved frame by frame (viewer, renderer, bare, viewer, ...): the three see the same
        // machine load, which on a shared machine drifts within seconds.
        for (int r = 0; r < rounds * frames; ++r) {
          keep(frame(), viewer, viewer_cpu);
          keep(timed([&] {
                 target.bind();
                 app.renderer().render(app.scene(), view, app.options());
               }),
               lib, lib_cpu);
          keep(timed([&] {
                 target.bind();
                 bare.draw(*buffers, view);
               }),
               baseline, baseline_cpu);
        }
        if (!ui_png.empty() && &state == &meshes.front().second) {
          frame();
          render::write_png(target.read(), ui_png + "-" + render::to_string(mode) + ".png");
        }
        Row row{name,
                render::label(mode),
                state->mesh().n_faces(),
                quantile(viewer, 0.5),
                quantile(viewer_cpu, 0.5),
                quantile(lib, 0.5),
                quantile(lib_cpu, 0.5),
                quantile(baseline, 0.5),
                quantile(baseline_cpu, 0.5),
                quantile(viewer, 0),
                quantile(lib, 0),
                quantile(baseline, 0)};
        std::cerr << "bench-render: " << name << " " << row.mode << ": viewer " << row.viewer << " ms, bare "
                  << row.bare << " ms" << std::endl;
        rows.push_back(row);
      }
    }

    // Picking on the split mesh: hierarchy build once, then rays through random pixels of the view.
    const auto& [split_name, split_state] = meshes.back();
    app.set_document(split_name, split_state);
    frame();
    const auto t_build = Clock::now();
    const render::MeshRayCaster caster(*split_state->display());
    const double build_ms = ms_since(t_build);
    const render::ViewParams view = app.camera().view(kWidth, kHeight);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> ux(0, kWidth), uy(0, kHeight);
    std::vector<double> hit_ms, miss_ms, hit_cpu_ms;
    auto thread_cpu_ms = [] {
      timespec t{};
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
      return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
    };
    for (int i = 0; i < picks; ++i) {
      // Half the rays through random pixels, half through the projection of random vertices (hits).
      double x = ux(rng), y = uy(rng);
      if (i % 2) {
        const auto& p = split_state->display()->positions[rng() % split_state->display()->positions.size()];
        const Eigen::Vector3d px = view.project(p.cast<double>());
        x = std::clamp(px.x(), 0.0, double(kWidth));
        y = std::clamp(px.y(), 0.0, double(kHeight));
      }
      const double c0 = thread_cpu_ms();
      const auto t0 = Clock::now();
      const auto hit = caster.intersect(view.ray(x, y));
      const double wall = ms_since(t0), cpu = thread_cpu_ms() - c0;
      (hit ? hit_ms : miss_ms).push_back(wall);
      if (hit) hit_cpu_ms.push_back(cpu);
    }
    // The viewer's click: its first one on a mesh builds the hierarchy and starts assembling the
    // Selection Info's operators on a helper thread (the window keeps drawing meanwhile).
    const auto t_click = Clock::now();
    app.pick(kWidth / 2.0, kHeight / 2.0, kWidth, kHeight);
    const double first_click_ms = ms_since(t_click);
    const auto t_ready = Clock::now();
    app.finish_selection();
    const double operators_ms = first_click_ms + ms_since(t_ready);
    const auto t_click2 = Clock::now();
    app.pick(kWidth / 2.0 + 20, kHeight / 2.0, kWidth, kHeight);
    const double next_click_ms = ms_since(t_click2);

    std::printf("\nframe time at %dx%d, %s\n", kWidth, kHeight, render::gl_description().c_str());
    std::printf("p50 per frame, wall / CPU (all threads) ms; ratios to the bare draw\n");
    std::printf("%-16s %-15s %9s %17s %17s %17s %13s %13s\n", "mesh", "mode", "triangles", "meshviz (UI)",
                "renderer only", "bare draw", "meshviz/bare", "renderer/bare");
    for (const Row& r : rows)
      std::printf("%-16s %-15s %9zu %8.1f / %6.1f %8.1f / %6.1f %8.1f / %6.1f %6.2f / %4.2f %6.2f / %4.2f\n",
                  r.mesh.c_str(), r.mode.c_str(), r.triangles, r.viewer, r.viewer_cpu, r.renderer, r.renderer_cpu,
                  r.bare, r.bare_cpu, r.viewer / r.bare, r.viewer_cpu / r.bare_cpu, r.renderer / r.bare,
                  r.renderer_cpu / r.bare_cpu);
    std::printf("\nfastest frame (wall ms), least disturbed by other load\n");
    std::printf("%-16s %-15s %12s %14s %10s %13s %14s\n", "mesh", "mode", "meshviz (UI)", "renderer only", "bare",
                "meshviz/bare", "renderer/bare");
    for (const Row& r : rows)
      std::printf("%-16s %-15s %12.1f %14.1f %10.1f %12.2fx %13.2fx\n", r.mesh.c_str(), r.mode.c_str(), r.viewer_min,
                  r.renderer_min, r.bare_min, r.viewer_min / r.bare_min, r.renderer_min / r.bare_min);
    std::printf(
        "\npicking on %s (%zu triangles): hierarchy %.0f ms once; ray cast p50 %.3f ms, p99 %.3f ms, max "
        "%.3f ms over %zu hits (%zu misses, max %.3f ms)\n",
        split_name.c_str(), caster.triangle_count(), build_ms, quantile(hit_ms, 0.5), quantile(hit_ms, 0.99),
        hit_ms.empty() ? 0 : *std::max_element(hit_ms.begin(), hit_ms.end()), hit_ms.size(), miss_ms.size(),
        miss_ms.empty() ? 0 : *std::max_element(miss_ms.begin(), miss_ms.end()));
    std::printf(
        "viewer click: first %.0f ms (builds the hierarchy); Selection Info complete after %.0f ms (L and the "
        "gradient assembled on a helper thread); next click with its Selection Info %.1f ms\n",
        first_click_ms, operators_ms, next_click_ms);
    out["gl"] = render::gl_description();
    out["size"] = {kWidth, kHeight};
    for (const Row& r : rows)
      out["frames"].push_back({{"mesh", r.mesh},
                               {"mode", r.mode},
                               {"triangles", r.triangles},
                               {"viewer_ms", r.viewer},
                               {"viewer_cpu_ms", r.viewer_cpu},
                               {"renderer_ms", r.renderer},
                               {"renderer_cpu_ms", r.renderer_cpu},
                               {"bare_ms", r.bare},
                               {"bare_cpu_ms", r.bare_cpu},
                               {"ratio", r.viewer / r.bare},
                               {"ratio_cpu", r.viewer_cpu / r.bare_cpu},
                               {"viewer_min_ms", r.viewer_min},
                               {"renderer_min_ms", r.renderer_min},
                               {"bare_min_ms", r.bare_min},
                               {"ratio_min", r.viewer_min / r.bare_min}});
    out["picking"] = {{"triangles", caster.triangle_count()},
                      {"build_ms", build_ms},
                      {"p50_ms", quantile(hit_ms, 0.5)},
                      {"p99_ms", quantile(hit_ms, 0.99)},
                      {"max_ms", hit_ms.empty() ? 0 : *std::max_element(hit_ms.begin(), hit_ms.end())},
                      {"max_cpu_ms", hit_cpu_ms.empty() ? 0 : *std::max_element(hit_cpu_ms.begin(), hit_cpu_ms.end())},
                      {"hits", hit_ms.size()},
                      {"first_click_ms", first_click_ms},
                      {"selection_info_ready_ms", operators_ms},
                      {"next_click_ms", next_click_ms}};
  }
  ImGui_ImplOpenGL3_Shutdown();
  ImGui::DestroyContext(imgui);
  if (as_json) std::cout << out.dump() << std::endl;
  return 0;
}
