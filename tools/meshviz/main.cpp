// meshviz — the App. A viewer: the window with the Display/Model tabs, Selection Info and Log,
// or headless snapshots and picks (cli.hpp has the command line). main only wires.
#include <atomic>
#include <chrono>
#include <csignal>
#include <iostream>

#include "app.hpp"
#include "cli.hpp"
#include "fires/render/context.hpp"
#include "fires/render/gl.hpp"
#include "headless.hpp"

using namespace fires;
using namespace fires::meshviz;

namespace {

std::atomic<bool> stop_requested{false};
void on_stop_signal(int) { stop_requested = true; }

int run_window(const Options& o) {
  std::unique_ptr<render::Window> window;
  try {
    window =
        std::make_unique<render::Window>(render::WindowOptions{o.width, o.height + 80, "meshviz", true, true, true});
  } catch (const render::ContextError& e) {
    std::cerr << "meshviz: " << e.what() << " --snapshot and --pick run without a display." << std::endl;
    return 1;
  }
  App app;
  app.wake = [] { render::Window::post_empty_event(); };
  app.options().mode = o.mode;
  if (o.range) app.options().fixed_range = render::fixed_range(o.range->first, o.range->second);
  app.camera().set_preset(o.view, {}, 1.0);
  if (!o.file.empty()) app.open(o.file);
  // SIGINT/SIGTERM close the window like Quit (the wait below wakes at least every 0.25 s).
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  std::cerr << "meshviz: window open (" << render::gl_description() << ")" << std::endl;
  auto last = std::chrono::steady_clock::now();
  while (!window->should_close() && !app.quit_requested() && !stop_requested) {
    // Idle: sleep until input (or a quarter second); animating: draw continuously.
    if (app.animating())
      window->poll_events();
    else
      window->wait_events(0.25);
    const auto now = std::chrono::steady_clock::now();
    const double dt = std::chrono::duration<double>(now - last).count();
    last = now;
    const auto [w, h] = window->framebuffer_size();
    if (w <= 0 || h <= 0) continue;  // minimised
    window->begin_ui_frame();
    render::Framebuffer::bind_default(w, h);
    app.frame(w, h, dt);
    window->end_ui_frame();
    window->swap_buffers();
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  try {
    options = parse_command_line(argc, argv);
  } catch (const HelpShown&) {
    return 0;
  } catch (const UsageError& e) {
    std::cerr << "meshviz: " << e.what() << std::endl;
    return 2;
  }
  try {
    return options.headless() ? run_headless(options) : run_window(options);
  } catch (const std::exception& e) {
    std::cerr << "meshviz: internal error: " << e.what() << std::endl;
    return 1;
  }
}
