// fires/reconstructor/reconstructor.hpp — the reconstructor stage (thesis Fig. 3.2, §6): a curve
// network (PolylineMesh) becomes the smooth surface, FIRES V1 or V2 with the chosen subdivision
// (fires/geometry/reconstruction/reconstruct.hpp), plus a report of the rebuild.
//
// Params is the only home of the stage's defaults: the node declares its parameters from it
// (visit), tests and tools construct the stage from Params{} with their changes applied. The
// stage keeps geometry's ReconstructionCache, so a network whose topology did not change since the
// last rebuild (curves moved, re-drawn, re-sharpened) only refactorises V2's systems.
//
//   reconstructor::Reconstructor r(reconstructor::Params{});          // V2, cc-interp, 2 steps
//   auto built = r.rebuild(network, /*source_revision*/ 7);
//   if (built.surface) show(built.surface->mesh); else log(built.report.error);
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "fires/geometry/polyline_mesh.hpp"
#include "fires/geometry/reconstruction/reconstruct.hpp"
#include "fires/mesh_codec/surface_mesh_codec.hpp"
#include "fires/msgs/messages.hpp"

namespace fires::reconstructor {

struct Params {
  std::string method = "v2";
  std::string subdivision = "cc-interp";
  int steps = 2;
  int refinement_steps = -1;
  bool curve_distance = false;

  /// Calls v(name, field, doc) for every parameter, in the order the node declares them.
  template <class V>
  void visit(V&& v) {
    v("method", method, "v1 (Coons patches + basic refinement, thesis §6.1-6.3) | v2 (surface diffusion, §6.4)");
    v("subdivision", subdivision,
      "final subdivision: cc-interp (Catmull-Clark whose limit interpolates the Refined Mesh) | cc | nuliss | "
      "nulissmod | hybrid:K+M (K NULISSmod then M Catmull-Clark steps)");
    v("steps", steps, "subdivision steps (ignored by hybrid:K+M, which names its own)");
    v("refinement_steps", refinement_steps,
      "v1: basic refinement steps S (thesis §6.2); -1 = automatic (2, or 3 when the curves are dense)");
    v("curve_distance", curve_distance,
      "measure the drawn curves' distance to each surface for the diagnostics (costs about a rebuild's tenth)");
  }
  /// Throws std::invalid_argument naming the first bad value (unknown method or subdivision,
  /// steps or refinement_steps outside 0..6, refinement_steps may be −1).
  void validate() const;
  /// The reconstruction options these params select.
  geometry::ReconstructionOptions options() const;
};

/// What one rebuild did (the node publishes it on `diagnostics`).
struct Report {
  std::uint64_t source_revision = 0;
  std::uint64_t surface_revision = 0;  ///< 0 when the rebuild failed
  bool ok = false;
  std::string error;  ///< one sentence when !ok
  std::string method, subdivision;
  double seconds = 0;              ///< decoding + reconstruction + encoding
  double seconds_reconstruct = 0;  ///< the reconstruction alone
  int network_faces = 0, base_faces = 0, refined_faces = 0, surface_vertices = 0, surface_faces = 0;
  int outer_iterations = 0, pattern_reuses = 0;
  double max_curve_distance = -1, mean_curve_distance = -1;  ///< metres; −1 when not measured
};

struct Rebuild {
  /// The surface (revision and source_revision set), or nothing when the rebuild failed. A valid
  /// network without faces (a sketch with curves only) gives a surface without vertices, so a
  /// viewer clears what it showed.
  std::optional<mesh_codec::Surface> surface;
  Report report;
};

/// A received network message, copied out of the runtime's buffer (valid only during the
/// callback). The payload must have been verified as a PolylineMesh.
struct NetworkMessage {
  std::vector<std::uint8_t> payload;
  std::int64_t source_ns = 0;
  std::int64_t received_ns = 0;
};

/// A rebuild encoded for publication: the SurfaceMesh message (empty when the rebuild failed).
struct EncodedRebuild {
  std::vector<std::uint8_t> surface;
  Report report;
  std::int64_t source_ns = 0;
  std::int64_t received_ns = 0;
};

/// Totals the node adds to every report.
struct Totals {
  std::uint64_t received = 0, dropped = 0, failed = 0;
};

class Reconstructor {
 public:
  /// Throws std::invalid_argument (Params::validate).
  explicit Reconstructor(const Params& p);

  /// Rebuilds the surface of `network`. Never throws for a bad network: an invalid network or a
  /// solve that fails gives no surface and the error in the report.
  Rebuild rebuild(const geometry::PolylineMesh& network, std::uint64_t source_revision);
  /// Decodes the message (a message that is no valid polyline mesh is a failed rebuild with the
  /// codec's sentence), rebuilds, encodes the surface.
  EncodedRebuild rebuild(const NetworkMessage& message);

  const Params& params() const { return p_; }
  /// Surfaces built so far (the last one's revision).
  std::uint64_t surfaces() const { return surfaces_; }

 private:
  Params p_;
  geometry::ReconstructionOptions options_;
  geometry::ReconstructionCache cache_;
  std::uint64_t surfaces_ = 0;
};

/// The ReconstructionReport message of a report, with the node's totals and the latency from the
/// network's arrival to the surface's publication (s).
flatbuffers::Offset<msgs::ReconstructionReport> build_report(flatbuffers::FlatBufferBuilder& b, const Report& r,
                                                             const Totals& totals, double latency_s);

}  // namespace fires::reconstructor
