#include "cli.hpp"

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdlib>
#include <iostream>

#include "fires/args/parse_or_throw.hpp"

namespace fires::meshviz {

namespace {
// "A,B" → two finite numbers.
bool parse_pair(const std::string& text, char separator, double& a, double& b) {
  const auto at = text.find(separator);
  if (at == std::string::npos) return false;
  const std::string x = text.substr(0, at), y = text.substr(at + 1);
  char* end = nullptr;
  a = std::strtod(x.c_str(), &end);
  if (x.empty() || *end) return false;
  b = std::strtod(y.c_str(), &end);
  if (y.empty() || *end) return false;
  return std::isfinite(a) && std::isfinite(b);
}
}  // namespace

Options parse_command_line(int argc, char** argv) {
  CLI::App app{
      "meshviz: view a mesh in the App. A render modes (window), or render a snapshot / pick a vertex headless.\n"
      "  meshviz FILE [--mode M] [--view V] [--range MIN,MAX] [--snapshot OUT.png --size WxH] [--pick X,Y --json]\n"
      "Exit codes: 0 success, 2 bad usage or input (one sentence on stderr), 1 internal failure."};
  app.name("meshviz");
  Options o;
  std::string mode = "smooth", view = "free", range, size, pick;
  app.add_option("FILE", o.file, "mesh file: .obj .off .ply .stl (optional in the window)");
  app.add_option("--mode", mode, "wireframe | normals | smooth | flat | operator | mean | gaussian | area");
  app.add_option("--view", view, "free | rotating | top | side (camera preset)");
  app.add_option("--range", range, "MIN,MAX: fixed colour range of the false-colour modes (default 2-98 %)");
  app.add_option("--snapshot", o.snapshot, "render FILE into this PNG and exit (no window)");
  app.add_option("--size", size, "WxH of the snapshot/pick view in pixels (default 1280x720)");
  app.add_option("--pick", pick, "X,Y: report the vertex under this pixel (from the top-left) and exit");
  app.add_flag("--json", o.json, "print one JSON object as the last stdout line");
  args::parse_or_throw<HelpShown, UsageError>(app, argc, argv, " (try --help).");
  const auto m = render::parse_render_mode(mode);
  if (!m)
    throw UsageError("unknown --mode '" + mode + "' (use wireframe, normals, smooth, flat, operator, mean, " +
                     "gaussian or area).");
  o.mode = *m;
  const auto v = render::parse_view_preset(view);
  if (!v) throw UsageError("unknown --view '" + view + "' (use free, rotating, top or side).");
  o.view = *v;
  if (!range.empty()) {
    double lo, hi;
    if (!parse_pair(range, ',', lo, hi) || !(lo < hi))
      throw UsageError("--range must be MIN,MAX with finite numbers and MIN < MAX, not '" + range + "'.");
    o.range = std::make_pair(lo, hi);
  }
  if (!size.empty()) {
    double w, h;
    if (!parse_pair(size, 'x', w, h) || w != std::floor(w) || h != std::floor(h) || w < 16 || h < 16 || w > 8192 ||
        h > 8192)
      throw UsageError("--size must be WxH with whole numbers from 16 to 8192, not '" + size + "'.");
    o.width = static_cast<int>(w);
    o.height = static_cast<int>(h);
  }
  if (!pick.empty()) {
    double x, y;
    if (!parse_pair(pick, ',', x, y)) throw UsageError("--pick must be X,Y (pixels), not '" + pick + "'.");
    if (x < 0 || y < 0 || x > o.width || y > o.height)
      throw UsageError("--pick " + pick + " is outside the " + std::to_string(o.width) + "x" +
                       std::to_string(o.height) + " view.");
    o.pick = std::make_pair(x, y);
  }
  if (!o.snapshot.empty()) {
    std::string ext = o.snapshot.size() >= 4 ? o.snapshot.substr(o.snapshot.size() - 4) : "";
    for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext != ".png") throw UsageError("--snapshot must name a .png file, not '" + o.snapshot + "'.");
  }
  if (o.headless() && o.file.empty()) throw UsageError("--snapshot and --pick need a FILE to show.");
  if (o.json && !o.headless()) throw UsageError("--json goes with --snapshot or --pick.");
  return o;
}

}  // namespace fires::meshviz
