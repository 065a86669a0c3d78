// meshproc — mesh inspection, noise, smoothing (§2.1), remeshing (§2.2), comparison and curvature maps.
//
//   meshproc info IN [--repair] [--json]
//   meshproc repair IN OUT [--binary] [--json]
//   meshproc noise IN OUT --c1 C1 --c2 C2 [--seed N] [--repair] [--binary] [--json]
//   meshproc smooth IN OUT --method mcf|mcf-explicit|blf|amcf|tvf|sdf|nlsdf [--iterations N]
//            [--tau T|auto] [--sigma S] [--lambda L] [--laplacian cotan|uniform|scaled|meanvalue]
//            [--normalization identity|unit|geometric] [--solver auto|ldlt|cholmod|pcg|cg|bicgstab|lu]
//            [--scalar] [--no-volume-constraint] [--free-boundary] [--repair] [--binary] [--json]
//   meshproc remesh IN OUT [--method adaptive|uniform|ar|lf] [--iterations N]
//            [--edge-length L | --vertices N | --error E] [--feature-angle DEG] [--repair] [--binary] [--json]
//   meshproc quality MESH [--reference REF] [--feature-angle DEG] [--repair] [--json]
//   meshproc compare REF TEST [--repair] [--json]
//   meshproc curvature IN OUT.ply --kind mean|gauss|area [--method laplacian|divgrad] [--repair] [--json]
//
// Exit codes: 0 success, 2 bad usage or input (one sentence on stderr, no output file), 1 internal
// failure (including a linear solver that fails). --json prints one JSON object as the last stdout
// line. Runs over a second report progress on stderr. Each command is one cmd_*.cpp file that
// registers itself (common.hpp: MESHPROC_COMMAND); this file only dispatches.
#include <algorithm>
#include <iostream>
#include <string>

#include "common.hpp"
#include "fires/args/subcommands.hpp"
#include "fires/geometry/solvers.hpp"

using namespace fires::geometry;
using namespace fires::meshproc;

namespace {

// A command's exceptions mapped onto the exit codes above, each message prefixed "meshproc NAME: ".
int run_guarded(const Command& c, int argc, char** argv) {
  const std::string prog = argv[0];
  try {
    return c.run(argc, argv);
  } catch (const HelpShown&) {
    return 0;
  } catch (const UsageError& e) {
    std::cerr << prog << ": " << e.what() << "\n";
    return 2;
  } catch (const MeshInputError& e) {
    std::cerr << prog << ": " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << prog << ": " << e.what() << ".\n";
    return 2;
  } catch (const SolverError& e) {
    std::cerr << prog << ": the linear solver failed: " << e.what() << ".\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << prog << ": internal error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  auto sorted = commands();
  std::sort(sorted.begin(), sorted.end(), [](const Command& a, const Command& b) { return a.order < b.order; });
  std::vector<fires::args::Subcommand> list;
  for (const auto& c : sorted)
    list.push_back({c.name, c.summary, [c](int ac, char** av) { return run_guarded(c, ac, av); }});
  return fires::args::dispatch_subcommand("meshproc", list, argc, argv,
                                          "\nExit codes: 0 success, 2 bad usage or input, 1 internal failure.\n");
}
