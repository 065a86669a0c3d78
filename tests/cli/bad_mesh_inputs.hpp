// The bad mesh files every mesh tool must refuse (docs/architecture.md §5: one sentence naming the
// input and the problem, exit 2, no output file), shared by the mesh CLI tests.
#pragma once

#include <doctest/doctest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "fires/geometry/mesh_io.hpp"
#include "fires/geometry/primitives.hpp"
#include "fires/test/process.hpp"

namespace fires::test {

/// A file a mesh tool must refuse, and the word its one-sentence refusal must contain.
struct BadMeshInput {
  std::string path;
  std::string problem;
};

/// Writes into `dir` an empty OBJ, a closed pyramid plus one face on a NaN vertex (nan.obj), a
/// truncated binary PLY, and the valid icosphere it was cut from (full.ply, a good second input);
/// returns the bad ones, a missing file, and ../shared's cube_40k-nonmanifold.obj when present.
inline std::vector<BadMeshInput> write_bad_mesh_inputs(const TempDir& dir) {
  write_file(dir / "empty.obj", "");
  write_file(dir / "nan.obj",
             "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 1\nv 0.5 NaN 0.5\n"
             "f 1 2 5\nf 2 3 5\nf 3 4 5\nf 4 1 5\nf 1 3 2\nf 1 4 3\nf 2 6 3\n");
  geometry::write_mesh(geometry::make_icosphere(3), dir / "full.ply", {.binary = true});
  const std::string bytes = read_file(dir / "full.ply");
  write_file(dir / "truncated.ply", bytes.substr(0, bytes.size() * 2 / 3));
  std::vector<BadMeshInput> inputs = {{dir / "empty.obj", "empty"},
                                      {dir / "nan.obj", "NaN"},
                                      {dir / "truncated.ply", "truncated"},
                                      {dir / "missing.off", "no such file"}};
  if (const std::string shared = shared_dir(); !shared.empty())
    inputs.push_back({shared + "/meshes/cube_40k-nonmanifold.obj", "non-manifold edges"});
  else
    MESSAGE("cube_40k-nonmanifold.obj skipped: ../shared/meshes not found");
  return inputs;
}

/// Checks a run that must have refused `input`: exit 2, one line naming the input and the problem.
inline void check_refused(const ToolRun& run, const BadMeshInput& input) {
  CAPTURE(run.output);
  CHECK(run.code == 2);
  CHECK(run.output.find(input.path) != std::string::npos);
  CHECK(run.output.find(input.problem) != std::string::npos);
  CHECK(std::count(run.output.begin(), run.output.end(), '\n') == 1);
}

}  // namespace fires::test
