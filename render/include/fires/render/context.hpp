// fires/render/context.hpp — where the library's OpenGL 3.3 core contexts come from.
//
// HeadlessContext: EGL on Mesa's surfaceless platform (EGL_MESA_platform_surfaceless), falling
// back to the first EGL device and then to the default display. It needs no X server, no
// display number and no window: everything is drawn into a Framebuffer (renderer.hpp). This is
// what snapshots, picking runs, tests and a headless renderer use (docs/rendering.md argues the
// choice over Xvfb: no display races between parallel tests, no xauth, no screen-size limit,
// the same llvmpipe rasteriser, and no driver leaks under LeakSanitizer).
// Window: a GLFW window (X11) with its own context and the Dear ImGui GLFW + OpenGL3 backends.
//
// Both make a 3.3 core profile context (Mesa's llvmpipe gives 4.5 core); GL calls go through
// gl.hpp on the thread the context is current on.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

struct GLFWwindow;

namespace fires::render {

/// No OpenGL context could be made (no EGL/Mesa, no display for a window). The message is one
/// sentence saying what is missing.
class ContextError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class HeadlessContext {
 public:
  /// Creates the context and makes it current on the calling thread. Throws ContextError.
  HeadlessContext();
  ~HeadlessContext();
  HeadlessContext(const HeadlessContext&) = delete;
  HeadlessContext& operator=(const HeadlessContext&) = delete;

  /// Makes the context current on the calling thread (one thread at a time).
  void make_current();
  /// "surfaceless", "device" or "default": the EGL platform that worked.
  const std::string& platform() const { return platform_; }

 private:
  void* display_ = nullptr;
  void* context_ = nullptr;
  std::string platform_;
};

struct WindowOptions {
  int width = 1280;
  int height = 800;
  std::string title = "FIRES";
  bool visible = true;
  bool vsync = true;
  /// Initialise Dear ImGui (context, GLFW and OpenGL3 backends, no imgui.ini file).
  bool imgui = true;
};

class Window {
 public:
  /// Opens the window and makes its context current. Throws ContextError with GLFW's reason
  /// (e.g. "X11: The DISPLAY environment variable is missing").
  explicit Window(const WindowOptions& options = {});
  ~Window();
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;

  GLFWwindow* handle() const { return window_; }
  void make_current();
  bool should_close() const;
  void request_close();
  void set_title(const std::string& title);
  /// Size of the default framebuffer in pixels.
  std::pair<int, int> framebuffer_size() const;
  void swap_buffers();
  void poll_events();
  /// Sleeps until an event arrives or `timeout_s` passes (an idle viewer uses no CPU).
  void wait_events(double timeout_s);
  /// Wakes a wait_events() from another thread (a worker that finished).
  static void post_empty_event();

  /// Dear ImGui frame brackets (options.imgui must be true).
  void begin_ui_frame();
  void end_ui_frame();

 private:
  GLFWwindow* window_ = nullptr;
  bool imgui_ = false;
};

}  // namespace fires::render
