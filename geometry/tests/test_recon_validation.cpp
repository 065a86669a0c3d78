// The synthetic validation of thesis §7.2: a coarse cage subdivided k = 3 times by Catmull–Clark,
// the fine mesh's images of the cage edges as polylines, the reconstruction from (cage topology +
// polylines) measured against the fine mesh (one-sided vertex-to-surface distance both ways, as a
// fraction of the fine mesh's bounding-box diagonal). tools/experiments/recon-table prints the full
// table with two subdivision steps; this test runs one step to stay fast.
#include <doctest/doctest.h>

#include <cstdio>

#include "fires/geometry/mesh_io.hpp"
#include "fires/geometry/reconstruction/validation.hpp"
#include "fires/test/support.hpp"

using namespace fires::geometry;

namespace {

void print(const std::string& name, const std::vector<ValidationRow>& rows) {
  for (const auto& r : rows)
    MESSAGE(name, " ", r.label, " (", r.subdivision, ", ", r.surface_faces, " faces): mean ", 100 * r.mean(),
            " % diag, max ", 100 * r.max(), " % diag, ", r.seconds, " s");
}

}  // namespace

TEST_CASE("§7.2 validation, the unit cube") {
  const SyntheticNetwork input = synthetic_network(unit_cube_cage(), 3);
  CHECK(input.fine.num_faces() == 6 * 64);
  CHECK(input.network.n_faces() == 6);
  CHECK(input.network.edge_polyline(0).points.size() == 9u);  // 2^3 segments per cage edge
  const auto rows = validation_table(input, 1);
  print("cube", rows);
  REQUIRE(rows.size() == 4);
  // V2 meets the max (1 % of the diagonal) on the cube; its mean (0.3 %) and every V1 row
  // do not reach the targets (mean 0.1 %, max 1 %): a cube face spans a quarter of the
  // rounded blob, and its bilinear Coons patch sits 3.9 % of the diagonal below the blob's centre
  // (README of tools/experiments/recon-table). These bounds guard the measured values.
  const ValidationRow& v2 = rows[3];
  CHECK(v2.max() < 0.01);
  CHECK(v2.mean() < 0.005);
  for (int k = 0; k < 3; ++k) {
    CHECK(rows[k].max() < 0.05);
    CHECK(rows[k].mean() < 0.025);
    CHECK(v2.mean() < rows[k].mean());
  }
  // NULISSmod interpolates the polylines at least as well as NULISS and Catmull-Clark.
  CHECK(rows[2].mean() <= rows[1].mean() + 1e-4);
  CHECK(rows[2].mean() < rows[0].mean());
}

TEST_CASE("§7.2 validation, decimated-knight (1,000 faces)") {
  const std::string shared = fires::test::shared_dir();
  if (shared.empty()) {
    MESSAGE("decimated-knight skipped: ../shared/meshes not found");
    return;
  }
  const ControlMesh coarse = from_polygon_soup(read_polygon_soup(shared + "/meshes/decimated-knight.off"));
  REQUIRE(coarse.num_faces() == 1000);
  const SyntheticNetwork input = synthetic_network(coarse, 3);
  ReconstructionOptions base;
  base.basic_refinement_steps = 2;
  const auto rows = validation_table(input, 1, base);
  print("knight", rows);
  // The targets for V1 + NULISSmod and V2: mean 0.1 %, max 1 % of the diagonal.
  for (int k : {2, 3}) {
    CAPTURE(rows[k].label);
    CHECK(rows[k].mean() < 0.001);
    CHECK(rows[k].max() < 0.01);
  }
  CHECK(rows[0].max() < 0.01);
  CHECK(rows[1].max() < 0.01);
}
