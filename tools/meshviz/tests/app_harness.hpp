// meshviz's App driven frame by frame as its window drives it, under a real OpenGL context (EGL)
// with Dear ImGui's OpenGL3 backend: scripted mouse and keys, frames until the worker is idle,
// panels by name, world points to pixels. Shared by the App and panel tests.
#pragma once

#include <imgui.h>
#include <backends/imgui_impl_opengl3.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <string>
#include <thread>

#include <Eigen/Core>

#include "app.hpp"
#include "fires/render/context.hpp"
#include "fires/render/renderer.hpp"

namespace fires::test {

struct AppHarness {
  static constexpr int kWidth = 1280, kHeight = 800;

  render::HeadlessContext context;
  ImGuiContext* imgui;
  render::Framebuffer target{kWidth, kHeight};
  std::unique_ptr<meshviz::App> app;
  Eigen::Vector2d mouse{kWidth / 2.0, kHeight / 2.0};
  bool button = false;
  int key = 0;

  AppHarness() {
    imgui = ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;
    ImGui::GetIO().DisplaySize = ImVec2(kWidth, kHeight);
    ImGui_ImplOpenGL3_Init("#version 330 core");
    app = std::make_unique<meshviz::App>();
  }
  ~AppHarness() {
    app.reset();
    ImGui_ImplOpenGL3_Shutdown();
    ImGui::DestroyContext(imgui);
  }
  AppHarness(const AppHarness&) = delete;
  AppHarness& operator=(const AppHarness&) = delete;

  /// One frame with the current mouse position, left button and key.
  void frame() {
    ImGuiIO& io = ImGui::GetIO();
    io.DisplaySize = ImVec2(kWidth, kHeight);
    io.DeltaTime = 1.0f / 30.0f;
    io.MousePos = ImVec2(static_cast<float>(mouse.x()), static_cast<float>(mouse.y()));
    io.MouseDown[0] = button;
    for (bool& k : io.KeysDown) k = false;
    if (key) io.KeysDown[key] = true;
    ImGui_ImplOpenGL3_NewFrame();
    ImGui::NewFrame();
    target.bind();
    app->frame(kWidth, kHeight, io.DeltaTime);
    ImGui::Render();
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  }

  /// Frames until no job is active (or `timeout_s`); returns how many, and the largest progress
  /// fraction seen strictly between 0 and 1.
  int run_until_idle(double* fraction_seen = nullptr, double timeout_s = 120) {
    const auto t0 = std::chrono::steady_clock::now();
    int frames = 0;
    do {
      if (fraction_seen) {
        const double f = app->jobs().fraction();
        if (f > 0 && f < 1) *fraction_seen = std::max(*fraction_seen, f);
      }
      frame();
      ++frames;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    } while (app->jobs().active() &&
             std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < timeout_s);
    frame();
    return frames;
  }

  /// The index of the panel called `name` (panel_names().size() when there is none).
  int panel_index(const std::string& name) const {
    const auto& names = app->panel_names();
    return static_cast<int>(std::find(names.begin(), names.end(), name) - names.begin());
  }

  /// Key `k` down for one frame, then up for one.
  void press_key(int k) {
    key = k;
    frame();
    key = 0;
    frame();
  }

  /// Left button pressed at `a`, moved to `b` in `steps` frames, released there.
  void stroke(const Eigen::Vector2d& a, const Eigen::Vector2d& b, int steps) {
    mouse = a;
    frame();
    button = true;
    frame();
    for (int i = 1; i <= steps; ++i) {
      mouse = a + (b - a) * (static_cast<double>(i) / steps);
      frame();
    }
    button = false;
    frame();
  }

  /// The document's mesh as the scene shows it.
  const render::MeshData& shown() const { return *app->scene().meshes().at("mesh").data; }

  /// The window pixel where the current camera projects `world`.
  Eigen::Vector2d pixel(const Eigen::Vector3d& world) const {
    return app->camera().view(kWidth, kHeight).project(world).head<2>();
  }
};

}  // namespace fires::test
