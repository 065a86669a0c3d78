// fires/sketch/measures.hpp — what a drawing session is judged by (docs/sessions.md, report.json):
// one-sided distances between the reconstructed surface and the object's ground truth, the
// surface's topology, the latency from each stroke's draw-button release to its surface.
//
// Distances: every vertex of the surface to the truth's enclosed part ("surface → truth"), and every
// vertex of a dense triangulation of that part to the surface ("truth → surface"), both exact
// point–triangle distances (geometry's TriangleBVH), summarised as mean, 95th percentile (nearest
// rank) and maximum, in metres.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "fires/geometry/polyline_mesh.hpp"
#include "fires/geometry/reconstruction/control_mesh.hpp"
#include "fires/motion/session.hpp"

namespace fires::sketch {

struct DistanceSummary {
  double mean = 0, p95 = 0, max = 0;
  std::size_t samples = 0;
};
/// Mean, nearest-rank 95th percentile and maximum; all zero for no values.
DistanceSummary summarize(std::vector<double> values);

struct PercentileSummary {
  double p50 = 0, p95 = 0, max = 0;
  std::size_t samples = 0;
};
/// Nearest-rank median, 95th percentile and maximum; all zero for no values.
PercentileSummary percentiles(std::vector<double> values);

struct SurfaceAccuracy {
  DistanceSummary surface_to_truth, truth_to_surface;  ///< metres
};
/// Distances between `surface` (quads or any polygons, split into triangles) and the enclosed part
/// of `truth`, triangulated at `truth_spacing` metres. Throws std::invalid_argument for a surface
/// without faces.
SurfaceAccuracy measure_accuracy(const geometry::ControlMesh& surface, const motion::TruthShape& truth,
                                 double truth_spacing = 0.0015);

struct SurfaceTopology {
  std::size_t vertices = 0, edges = 0, faces = 0, boundary_loops = 0, components = 0;
  long euler_characteristic = 0;
  /// (2·components − χ − boundary loops) / 2 for an orientable surface.
  long genus = 0;
};
SurfaceTopology surface_topology(const geometry::ControlMesh& surface);

/// The network the ISS tools build from the session's true curves (each stroke's aimed path,
/// sharp when the stroke presses mark_sharp), inserted in the session's order with the default
/// tolerances — the reconstruction error without any tracking error. Rejected insertions are
/// listed in `rejected` (one sentence each).
struct TrueCurvesNetwork {
  geometry::PolylineMesh network;
  std::vector<std::string> rejected;
};
TrueCurvesNetwork network_from_true_curves(const motion::Session& session, const motion::CompiledSession& compiled);

/// Latency of one stroke: release → the first surface built from a network revision that
/// contains the stroke, published; → that surface's snapshot written. Times CLOCK_MONOTONIC ns.
struct Publication {
  std::int64_t publish_ns = 0;
  std::uint64_t revision = 0;         ///< network revision, or surface revision
  std::uint64_t source_revision = 0;  ///< surfaces: the network revision they were built from
};
struct StrokeLatency {
  std::int64_t release_ns = 0;
  std::uint64_t network_revision = 0;  ///< 0 when no network followed the release
  /// Release → the smoother's curve, → the editor's network, → the surface, → its snapshot.
  std::optional<double> to_curve_s, to_network_s, to_surface_s, to_snapshot_s;
};
/// For each release: the first curve and the first network published after it and before the next
/// release (the network's revision holds the stroke's edit), the first surface whose source revision
/// is at least that one, and the snapshot of the first surface revision at or after it that has one
/// (`snapshots`: surface revision → written ns). `curves`: publish times of the smoother's curves.
std::vector<StrokeLatency> stroke_latencies(const std::vector<std::int64_t>& releases_ns,
                                            const std::vector<std::int64_t>& curves_ns,
                                            const std::vector<Publication>& networks,
                                            const std::vector<Publication>& surfaces,
                                            const std::vector<std::pair<std::uint64_t, std::int64_t>>& snapshots);

}  // namespace fires::sketch
