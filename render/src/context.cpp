#include "fires/render/context.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <mutex>
#include <sstream>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include "fires/render/gl.hpp"

namespace fires::render {

void check_gl(const char* what) {
  const GLenum e = glGetError();
  if (e == GL_NO_ERROR) return;
  std::ostringstream s;
  s << "OpenGL error 0x" << std::hex << e << " in " << what << ".";
  throw std::runtime_error(s.str());
}

std::string gl_description() {
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  return std::string("GL ") + (version ? version : "?") + " | " + (renderer ? renderer : "?");
}

namespace {

// One EGL display per process: eglTerminate would destroy every context on it, so it is
// initialised once and counted.
struct EglDisplay {
  std::mutex mutex;
  EGLDisplay display = EGL_NO_DISPLAY;
  std::string platform;
  int users = 0;
};
EglDisplay& egl_display() {
  static EglDisplay d;
  return d;
}

bool has_extension(const char* list, const char* name) {
  if (!list) return false;
  const std::string all = std::string(" ") + list + " ";
  return all.find(std::string(" ") + name + " ") != std::string::npos;
}

std::string egl_error_text() {
  std::ostringstream s;
  s << "EGL error 0x" << std::hex << eglGetError();
  return s.str();
}

// Tries surfaceless, then the first device, then the default display.
void open_display(EglDisplay& d) {
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  auto get_platform_display =
      reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  EGLint major = 0, minor = 0;
  auto try_display = [&](EGLDisplay display, const char* name) {
    if (display == EGL_NO_DISPLAY) return false;
    if (!eglInitialize(display, &major, &minor)) return false;
    d.display = display;
    d.platform = name;
    return true;
  };
  if (get_platform_display && has_extension(client, "EGL_MESA_platform_surfaceless") &&
      try_display(get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr), "surfaceless"))
    return;
  if (get_platform_display && has_extension(client, "EGL_EXT_platform_device")) {
    auto query_devices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
    EGLDeviceEXT devices[4];
    EGLint n = 0;
    if (query_devices && query_devices(4, devices, &n) && n > 0 &&
        try_display(get_platform_display(EGL_PLATFORM_DEVICE_EXT, devices[0], nullptr), "device"))
      return;
  }
  if (try_display(eglGetDisplay(EGL_DEFAULT_DISPLAY), "default")) return;
  throw ContextError("cannot open an EGL display for headless OpenGL (" + egl_error_text() +
                     "); install Mesa's EGL and software rasteriser (libegl-mesa0, libgl1-mesa-dri).");
}

}  // namespace

HeadlessContext::HeadlessContext() {
  EglDisplay& d = egl_display();
  std::lock_guard lock(d.mutex);
  if (d.users == 0) open_display(d);
  if (!eglBindAPI(EGL_OPENGL_API))
    throw ContextError("EGL cannot bind the desktop OpenGL API (" + egl_error_text() + ").");
  // Surfaceless contexts need no config when EGL_KHR_no_config_context is there; otherwise
  // pick any config that renders desktop GL into pbuffers.
  EGLConfig config = nullptr;
  const bool no_config = has_extension(eglQueryString(d.display, EGL_EXTENSIONS), "EGL_KHR_no_config_context");
  if (!no_config) {
    const EGLint attributes[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLint n = 0;
    if (!eglChooseConfig(d.display, attributes, &config, 1, &n) || n < 1)
      throw ContextError("EGL offers no configuration for desktop OpenGL (" + egl_error_text() + ").");
  }
  const EGLint context_attributes[] = {
      EGL_CONTEXT_MAJOR_VERSION,           3,       EGL_CONTEXT_MINOR_VERSION, 3, EGL_CONTEXT_OPENGL_PROFILE_MASK,
      EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
  EGLContext context = eglCreateContext(d.display, config, EGL_NO_CONTEXT, context_attributes);
  if (context == EGL_NO_CONTEXT)
    throw ContextError("EGL cannot create an OpenGL 3.3 core context (" + egl_error_text() + ").");
  if (!eglMakeCurrent(d.display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
    const std::string why = egl_error_text();
    eglDestroyContext(d.display, context);
    throw ContextError("EGL cannot make a context current without a surface (" + why + ").");
  }
  ++d.users;
  display_ = d.display;
  context_ = context;
  platform_ = d.platform;
}

HeadlessContext::~HeadlessContext() {
  EglDisplay& d = egl_display();
  std::lock_guard lock(d.mutex);
  if (eglGetCurrentContext() == context_) eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(display_, context_);
  // The display stays initialised for the life of the process (a later context reuses it);
  // releasing the thread lets EGL free its per-thread state.
  --d.users;
  eglReleaseThread();
}

void HeadlessContext::make_current() {
  if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
    throw ContextError("EGL cannot make the headless context current (" + egl_error_text() + ").");
}

// --- Window --------------------------------------------------------------------------------

namespace {
std::string glfw_error() {
  const char* description = nullptr;
  glfwGetError(&description);
  return description ? description : "unknown GLFW error";
}
}  // namespace

Window::Window(const WindowOptions& o) {
  if (!glfwInit()) throw ContextError("cannot open a window (" + glfw_error() + ").");
  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_VISIBLE, o.visible ? GLFW_TRUE : GLFW_FALSE);
  window_ = glfwCreateWindow(o.width, o.height, o.title.c_str(), nullptr, nullptr);
  if (!window_) {
    const std::string why = glfw_error();
    glfwTerminate();
    throw ContextError("cannot open a " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                       " OpenGL 3.3 window (" + why + ").");
  }
  glfwMakeContextCurrent(window_);
  glfwSwapInterval(o.vsync ? 1 : 0);
  if (o.imgui) {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;
    ImGui::StyleColorsDark();
    ImGui_ImplGlfw_InitForOpenGL(window_, true);
    ImGui_ImplOpenGL3_Init("#version 330 core");
    imgui_ = true;
  }
}

Window::~Window() {
  glfwMakeContextCurrent(window_);
  if (imgui_) {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
  }
  glfwDestroyWindow(window_);
  glfwTerminate();
}

void Window::make_current() { glfwMakeContextCurrent(window_); }
bool Window::should_close() const { return glfwWindowShouldClose(window_); }
void Window::request_close() { glfwSetWindowShouldClose(window_, GLFW_TRUE); }
void Window::set_title(const std::string& title) { glfwSetWindowTitle(window_, title.c_str()); }
std::pair<int, int> Window::framebuffer_size() const {
  int w = 0, h = 0;
  glfwGetFramebufferSize(window_, &w, &h);
  return {w, h};
}
void Window::swap_buffers() { glfwSwapBuffers(window_); }
void Window::poll_events() { glfwPollEvents(); }
void Window::wait_events(double timeout_s) { glfwWaitEventsTimeout(timeout_s); }
void Window::post_empty_event() { glfwPostEmptyEvent(); }

void Window::begin_ui_frame() {
  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
}

void Window::end_ui_frame() {
  ImGui::Render();
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

}  // namespace fires::render
