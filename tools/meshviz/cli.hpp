// meshviz's command line (App. A viewer; docs/rendering.md):
//   meshviz [FILE] [--mode M] [--view V] [--range MIN,MAX] [--snapshot OUT.png --size WxH] [--pick X,Y --json]
// Without --snapshot/--pick it opens the window (FILE optional there); with them it runs
// headless and exits: --snapshot renders FILE into OUT.png (default size 1280x720), --pick
// reports the vertex under pixel (X, Y) of that view (pixels from the top-left corner).
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include "fires/render/camera.hpp"
#include "fires/render/renderer.hpp"

namespace fires::meshviz {

/// Bad usage: exit code 2 with what() on stderr.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
/// --help was printed: exit 0.
struct HelpShown {};

struct Options {
  std::string file;
  render::RenderMode mode = render::RenderMode::Smooth;
  render::ViewPreset view = render::ViewPreset::Free;
  std::optional<std::pair<double, double>> range;
  std::string snapshot;
  int width = 1280, height = 720;
  std::optional<std::pair<double, double>> pick;
  bool json = false;
  bool headless() const { return !snapshot.empty() || pick.has_value(); }
};

/// Parses argv; throws UsageError or HelpShown (after printing the help on stdout).
Options parse_command_line(int argc, char** argv);

}  // namespace fires::meshviz
