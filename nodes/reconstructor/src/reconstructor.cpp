#include "fires/reconstructor/reconstructor.hpp"

#include <chrono>
#include <exception>
#include <stdexcept>

#include "fires/geometry/mesh_io.hpp"
#include "fires/mesh_codec/polyline_mesh_codec.hpp"

namespace fires::reconstructor {

namespace g = fires::geometry;

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

void Params::validate() const {
  g::parse_reconstruction_method(method);
  if (steps < 0 || steps > 6) throw std::invalid_argument("steps must be in 0..6, not " + std::to_string(steps));
  if (refinement_steps < -1 || refinement_steps > 6)
    throw std::invalid_argument("refinement_steps must be -1 (automatic) or in 0..6, not " +
                                std::to_string(refinement_steps));
  g::parse_subdivision(subdivision, steps);
}

g::ReconstructionOptions Params::options() const {
  validate();
  g::ReconstructionOptions o;
  o.method = g::parse_reconstruction_method(method);
  o.subdivision = g::parse_subdivision(subdivision, steps);
  o.basic_refinement_steps = refinement_steps;
  return o;
}

Reconstructor::Reconstructor(const Params& p) : p_(p), options_(p.options()) {}

Rebuild Reconstructor::rebuild(const g::PolylineMesh& network, std::uint64_t source_revision) {
  const auto t0 = std::chrono::steady_clock::now();
  Rebuild out;
  Report& r = out.report;
  r.source_revision = source_revision;
  r.method = g::to_string(options_.method);
  r.subdivision = g::to_string(options_.subdivision);
  r.network_faces = static_cast<int>(network.n_faces());
  try {
    mesh_codec::Surface s;
    s.source_revision = source_revision;
    s.method = r.method;
    s.subdivision = r.subdivision;
    if (network.n_faces() == 0) {
      // Curves only (the first strokes of a sketch): nothing to reconstruct yet, but the network
      // must be a valid one for the empty surface to stand for it.
      if (const auto v = network.validate(); !v.ok)
        throw g::MeshInputError("the network of revision " + std::to_string(source_revision) +
                                " is invalid: " + v.message);
    } else {
      auto rec = g::reconstruct(network, options_, &cache_);
      r.base_faces = rec.stats.base_faces;
      r.refined_faces = rec.stats.refined_faces;
      r.outer_iterations = rec.stats.diffusion.outer_iterations;
      r.pattern_reuses = rec.stats.diffusion.pattern_reuses;
      r.seconds_reconstruct = rec.stats.seconds;
      if (p_.curve_distance) {
        const auto d = g::curve_distance(network, rec.surface);
        r.max_curve_distance = d.max;
        r.mean_curve_distance = d.mean;
      }
      s.mesh = std::move(rec.surface);
      s.mean_curvature = std::move(rec.mean_curvature);
    }
    s.revision = ++surfaces_;
    r.surface_revision = s.revision;
    r.surface_vertices = s.mesh.num_vertices();
    r.surface_faces = s.mesh.num_faces();
    r.ok = true;
    out.surface = std::move(s);
  } catch (const std::exception& e) {
    r.error = e.what();
  }
  r.seconds = seconds_since(t0);
  return out;
}

EncodedRebuild Reconstructor::rebuild(const NetworkMessage& message) {
  const auto t0 = std::chrono::steady_clock::now();
  EncodedRebuild out;
  out.source_ns = message.source_ns;
  out.received_ns = message.received_ns;
  const auto* msg = flatbuffers::GetRoot<msgs::PolylineMesh>(message.payload.data());
  g::PolylineMesh network;
  try {
    network = mesh_codec::from_message(*msg);
  } catch (const std::exception& e) {
    out.report.source_revision = msg->revision();
    out.report.method = g::to_string(options_.method);
    out.report.subdivision = g::to_string(options_.subdivision);
    out.report.error =
        std::string("the network of revision ") + std::to_string(msg->revision()) + " cannot be decoded: " + e.what();
    out.report.seconds = seconds_since(t0);
    return out;
  }
  Rebuild built = rebuild(network, msg->revision());
  out.report = std::move(built.report);
  if (built.surface) {
    flatbuffers::FlatBufferBuilder b(1024 + 64 * built.surface->mesh.points.size());
    b.Finish(mesh_codec::build_message(b, *built.surface));
    out.surface.assign(b.GetBufferPointer(), b.GetBufferPointer() + b.GetSize());
  }
  out.report.seconds = seconds_since(t0);
  return out;
}

flatbuffers::Offset<msgs::ReconstructionReport> build_report(flatbuffers::FlatBufferBuilder& b, const Report& r,
                                                             const Totals& totals, double latency_s) {
  msgs::ReconstructionReportT m;
  m.source_revision = r.source_revision;
  m.surface_revision = r.surface_revision;
  m.ok = r.ok;
  m.error = r.error;
  m.method = r.method;
  m.subdivision = r.subdivision;
  m.seconds = r.seconds;
  m.seconds_reconstruct = r.seconds_reconstruct;
  m.latency_s = latency_s;
  m.network_faces = static_cast<std::uint32_t>(r.network_faces);
  m.base_faces = static_cast<std::uint32_t>(r.base_faces);
  m.refined_faces = static_cast<std::uint32_t>(r.refined_faces);
  m.surface_vertices = static_cast<std::uint32_t>(r.surface_vertices);
  m.surface_faces = static_cast<std::uint32_t>(r.surface_faces);
  m.outer_iterations = static_cast<std::uint32_t>(r.outer_iterations);
  m.pattern_reuses = static_cast<std::uint32_t>(r.pattern_reuses);
  m.networks_received = totals.received;
  m.networks_dropped = totals.dropped;
  m.rebuilds_failed = totals.failed;
  m.max_curve_distance = r.max_curve_distance;
  m.mean_curve_distance = r.mean_curve_distance;
  return msgs::ReconstructionReport::Pack(b, &m);
}

}  // namespace fires::reconstructor
