#include "fires/geometry/reconstruction/reconstruct.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "fires/geometry/closest_point.hpp"
#include "fires/geometry/reconstruction/basic_refinement.hpp"
#include "fires/geometry/reconstruction/catmull_clark.hpp"
#include "fires/geometry/reconstruction/nuliss.hpp"
#include "fires/geometry/reconstruction/quad_laplacian.hpp"
#include "fires/geometry/reconstruction/triquadrification.hpp"

namespace fires::geometry {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

int parse_count(const std::string& text, const std::string& whole) {
  std::size_t used = 0;
  int value = -1;
  try {
    value = std::stoi(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || value < 0 || value > 16)
    throw std::invalid_argument("subdivision '" + whole + "': the step counts must be integers 0..16");
  return value;
}

// Polylines that follow moved vertices: end points moved, straight polylines rebuilt.
void follow_vertices(RefinedMesh& mesh) {
  for (auto& e : mesh.edges) {
    const Eigen::Vector3d& a = mesh.vertices[e.vertices[0]];
    const Eigen::Vector3d& b = mesh.vertices[e.vertices[1]];
    if (e.drawn && e.original) {
      e.polyline.points.front() = a;
      e.polyline.points.back() = b;
    } else {
      e.polyline = straight_polyline(a, b, static_cast<int>(e.polyline.points.size()));
    }
  }
}

// H of a cage; at boundary vertices (one-sided rows, no curvature) the mean of their interior face
// neighbours' H, so a colour map does not darken the rims of open surfaces.
std::vector<double> cage_curvature(const ControlMesh& cage) {
  std::vector<char> boundary;
  const Eigen::VectorXd h = quad_mean_curvature(cage, QuadTriangulation::Delaunay, &boundary);
  std::vector<double> out(h.data(), h.data() + h.size());
  std::vector<double> sum(out.size(), 0.0);
  std::vector<int> count(out.size(), 0);
  for (int f = 0; f < cage.num_faces(); ++f) {
    const auto loop = cage.face(f);
    for (int v : loop)
      if (boundary[v])
        for (int w : loop)
          if (!boundary[w]) sum[v] += out[w], ++count[v];
  }
  for (std::size_t v = 0; v < out.size(); ++v)
    if (boundary[v] && count[v]) out[v] = sum[v] / count[v];
  return out;
}

}  // namespace

ReconstructionMethod parse_reconstruction_method(const std::string& name) {
  if (name == "v1" || name == "V1") return ReconstructionMethod::V1;
  if (name == "v2" || name == "V2") return ReconstructionMethod::V2;
  throw std::invalid_argument("unknown reconstruction method '" + name + "' (use v1 or v2)");
}

const char* to_string(ReconstructionMethod method) { return method == ReconstructionMethod::V1 ? "v1" : "v2"; }

SubdivisionPlan parse_subdivision(const std::string& text, int steps) {
  if (steps < 0 || steps > 16) throw std::invalid_argument("the number of subdivision steps must be 0..16");
  SubdivisionPlan plan;
  plan.steps = steps;
  if (text == "cc") {
    plan.scheme = SubdivisionScheme::CatmullClark;
  } else if (text == "cc-interp") {
    plan.scheme = SubdivisionScheme::InterpolatingCatmullClark;
  } else if (text == "nuliss") {
    plan.scheme = SubdivisionScheme::Nuliss;
  } else if (text == "nulissmod") {
    plan.scheme = SubdivisionScheme::NulissMod;
  } else if (text.rfind("hybrid:", 0) == 0) {
    const std::string rest = text.substr(7);
    const auto plus = rest.find('+');
    if (plus == std::string::npos)
      throw std::invalid_argument("subdivision '" + text + "': a hybrid is written hybrid:K+M (e.g. hybrid:1+2)");
    plan.scheme = SubdivisionScheme::Hybrid;
    plan.nuliss_steps = parse_count(rest.substr(0, plus), text);
    plan.steps = parse_count(rest.substr(plus + 1), text);
  } else {
    throw std::invalid_argument("unknown subdivision '" + text +
                                "' (use cc, cc-interp, nuliss, nulissmod or hybrid:K+M)");
  }
  return plan;
}

std::string to_string(const SubdivisionPlan& plan) {
  switch (plan.scheme) {
    case SubdivisionScheme::CatmullClark: return "cc";
    case SubdivisionScheme::InterpolatingCatmullClark: return "cc-interp";
    case SubdivisionScheme::Nuliss: return "nuliss";
    case SubdivisionScheme::NulissMod: return "nulissmod";
    case SubdivisionScheme::Hybrid:
      return "hybrid:" + std::to_string(plan.nuliss_steps) + "+" + std::to_string(plan.steps);
  }
  return "?";
}

ControlMesh subdivide(const RefinedMesh& refined, const SubdivisionPlan& plan, std::vector<double>* values) {
  switch (plan.scheme) {
    case SubdivisionScheme::CatmullClark: {
      Refinement r = refine_catmull_clark(to_control_mesh(refined), plan.steps, {}, values);
      if (values) *values = std::move(r.values);
      return std::move(r.mesh);
    }
    case SubdivisionScheme::InterpolatingCatmullClark: {
      const ControlMesh cage = interpolating_cage(to_control_mesh(refined), {}, values);
      CatmullClarkOptions o;
      o.project_to_limit = true;
      Refinement r = refine_catmull_clark(cage, plan.steps, o, values);
      if (values) *values = std::move(r.values);
      return std::move(r.mesh);
    }
    case SubdivisionScheme::Nuliss:
    case SubdivisionScheme::NulissMod: {
      RefinedMesh m = refined;
      const auto variant = plan.scheme == SubdivisionScheme::Nuliss ? NulissVariant::Plain : NulissVariant::Modified;
      for (int s = 0; s < plan.steps; ++s) m = nuliss_step(m, variant);
      if (values) values->clear();
      return to_control_mesh(m);
    }
    case SubdivisionScheme::Hybrid: {
      RefinedMesh m = refined;
      for (int s = 0; s < plan.nuliss_steps; ++s) m = nuliss_step(m, NulissVariant::Modified);
      if (values) values->clear();
      return catmull_clark(to_control_mesh(m), plan.steps);
    }
  }
  throw std::invalid_argument("unknown subdivision scheme");
}

void check_network(const PolylineMesh& network) { (void)refined_mesh_from_network(network); }

Reconstruction reconstruct(const PolylineMesh& network, const ReconstructionOptions& options,
                           ReconstructionCache* cache) {
  const auto start = Clock::now();
  if (options.split_levels < 1 || options.split_levels > 6) throw std::invalid_argument("V2 split levels must be 1..6");
  if (options.basic_refinement_steps < -1 || options.basic_refinement_steps > 6)
    throw std::invalid_argument("V1 basic refinement steps must be 0..6 (or -1 for automatic)");
  Reconstruction r;
  auto t = Clock::now();
  if (options.method == ReconstructionMethod::V1) {
    TriquadrificationOptions tq;
    tq.polylines = NewPolylines::Coons;
    tq.tangent_fraction = options.tangent_fraction;
    r.base = triquadrify(network, tq);
    r.stats.seconds_base = since(t);
    t = Clock::now();
    const int S =
        options.basic_refinement_steps >= 0 ? options.basic_refinement_steps : automatic_basic_refinement_steps(r.base);
    r.stats.basic_refinement_steps = S;
    r.refined = basic_refinement(r.base, S);
  } else {
    if (options.v2_triquadrify) {
      TriquadrificationOptions tq;
      tq.polylines = NewPolylines::Straight;
      tq.tangent_fraction = options.tangent_fraction;
      r.base = triquadrify(network, tq);
    } else {
      r.base = refined_mesh_from_network(network);
    }
    r.stats.seconds_base = since(t);
    t = Clock::now();
    RefinedMesh mesh = r.base;
    for (int l = 0; l < options.split_levels; ++l) mesh = generalized_split(mesh);
    ControlMesh cage = to_control_mesh(mesh);
    std::vector<int> constrained;
    std::vector<char> seen(mesh.vertices.size(), 0);
    for (const auto& e : mesh.edges)
      if (e.drawn && e.original)
        for (int v : e.vertices)
          if (!seen[v]) seen[v] = 1, constrained.push_back(v);
    if (constrained.empty())
      throw MeshInputError("the curve network has no drawn curve to fit (every curve is generated by a tool).");
    std::vector<Vec3> targets;
    for (int v : constrained) targets.push_back(cage.points[v]);
    ReconstructionCache local;
    r.stats.diffusion =
        surface_diffusion(cage, constrained, targets, options.diffusion, (cache ? *cache : local).diffusion);
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
      mesh.vertices[i] = Eigen::Vector3d(cage.points[i][0], cage.points[i][1], cage.points[i][2]);
    follow_vertices(mesh);
    r.refined = std::move(mesh);
  }
  r.stats.seconds_refinement = since(t);
  t = Clock::now();
  std::vector<double> H;
  const bool interpolated = options.curvature == CurvatureSource::Interpolated;
  if (interpolated) {
    H = cage_curvature(to_control_mesh(r.refined));
  }
  r.surface = subdivide(r.refined, options.subdivision, interpolated ? &H : nullptr);
  bool quads_and_triangles = true;
  for (int f = 0; f < r.surface.num_faces(); ++f) quads_and_triangles &= r.surface.face_size(f) <= 4;
  if (H.size() == r.surface.points.size()) {
    r.mean_curvature = std::move(H);
  } else if (quads_and_triangles) {
    r.mean_curvature = cage_curvature(r.surface);
  } else {
    r.mean_curvature.assign(r.surface.points.size(), 0.0);
  }
  r.stats.seconds_subdivision = since(t);
  r.stats.base_faces = static_cast<int>(r.base.faces.size());
  r.stats.refined_faces = static_cast<int>(r.refined.faces.size());
  r.stats.seconds = since(start);
  return r;
}

CurveDistance curve_distance(const PolylineMesh& network, const ControlMesh& surface) {
  if (surface.num_faces() == 0) throw std::invalid_argument("curve_distance: the surface has no faces");
  const TriangleTree tree(to_trimesh(surface));
  CurveDistance d;
  for (std::size_t e = 0; e < network.n_edges(); ++e) {
    const auto& edge = network.edge(static_cast<EdgeIndex>(e));
    if (network.has_curve(edge.curve) && network.curve(edge.curve).kind != CurveKind::kDrawn) continue;
    for (const auto& p : network.edge_polyline(static_cast<EdgeIndex>(e)).points) {
      const double dist = tree.closest(Vec3(p.x(), p.y(), p.z())).distance;
      d.max = std::max(d.max, dist);
      d.mean += dist;
      ++d.points;
    }
  }
  if (d.points) d.mean /= static_cast<double>(d.points);
  return d;
}

}  // namespace fires::geometry
