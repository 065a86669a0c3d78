// The synthetic validation of thesis §7.2: a coarse cage subdivided k = 3 times by Catmull–Clark,
// the fine mesh's images of the cage edges as polylines, the reconstruction from (cage topology +
// polylines) measured against the fine mesh (one-sided vertex-to-surface distance both ways, as a
// fraction of the fine mesh's bounding-box diagonal). tools/experiments/recon-table prints the full
// table with two subdivision steps; this test runs one step to stay fast.
#include <doctest/doctest.h>

#include <cmath>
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
  // The floor of the measure: the cube's own Catmull–Clark limit surface, which the fine mesh is the
  // level-3 control mesh of, is 0.17 % (surface → fine, the 384 facets are chords of it) and 0.32 %
  // (fine → surface, control points lie off their limit) of the diagonal from the fine mesh. No
  // smooth surface reaches the mean target (0.1 %) on the cube at k = 3.
  const ValidationRow floor = limit_surface_row(input);
  print("cube", {floor});
  CHECK(floor.surface_to_fine_mean > 0.0015);
  CHECK(floor.fine_to_surface_mean > 0.003);
  CHECK(floor.max() < 0.005);
  // V2 meets the max target (1 %) and is within 0.1 % of the floor's mean.
  const ValidationRow& v2 = rows[3];
  CHECK(v2.max() < 0.01);
  CHECK(v2.mean() < floor.mean() + 0.001);
  // V1 interpolates bilinearly blended Coons patches of the four curves of each face (§6.2), and on
  // the cube a face is a sixth of the blob: the patch's centre sits 3.9 % of the diagonal inside it,
  // whatever subdivision follows (README of tools/experiments/recon-table). Guards on the measured
  // values.
  for (int k = 0; k < 3; ++k) {
    CAPTURE(rows[k].label);
    CHECK(rows[k].max() > 0.03);
    CHECK(rows[k].max() < 0.05);
    CHECK(rows[k].mean() < 0.025);
    CHECK(v2.mean() < rows[k].mean());
  }
  // NULISSmod interpolates the polylines at least as well as NULISS and Catmull-Clark.
  CHECK(rows[2].mean() <= rows[1].mean() + 1e-4);
  CHECK(rows[2].mean() < rows[0].mean());
}

TEST_CASE("§7.2 validation, the unit cube at k = 5: the floor vanishes, V2's own gap remains") {
  // With a fine mesh of 6,144 quads the floor drops 16-fold, to 0.02 % of the diagonal; V2 stays
  // 0.25 % (mean) and 0.76 % (max) away: its surface (harmonic mean curvature through the twelve
  // curves, eq. 6.1) is not the Catmull–Clark blob, and more outer iterations do not change it.
  const SyntheticNetwork input = synthetic_network(unit_cube_cage(), 5);
  const ValidationRow floor = limit_surface_row(input);
  ReconstructionOptions o;
  o.method = ReconstructionMethod::V2;
  const ValidationRow v2 = validate_reconstruction(input, o, "V2");
  o.diffusion.outer_iterations = 20;
  const ValidationRow v2_long = validate_reconstruction(input, o, "V2, 20 outer iterations");
  print("cube k = 5", {floor, v2, v2_long});
  CHECK(floor.mean() < 0.0003);
  CHECK(floor.max() < 0.0003);
  CHECK(v2.max() < 0.01);
  CHECK(v2.mean() > 0.002);
  CHECK(v2.mean() < 0.003);
  CHECK(std::abs(v2_long.mean() - v2.mean()) < 0.0001);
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
