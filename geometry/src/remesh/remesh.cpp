#include "fires/geometry/remesh/remesh.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>

#include "fires/geometry/coordinates.hpp"
#include "fires/geometry/mesh_measures.hpp"
#include "fires/geometry/remesh/features.hpp"
#include "fires/geometry/remesh/sizing.hpp"
#include "fires/geometry/simplify/triangle_bvh.hpp"
#include "fires/geometry/vertex_area.hpp"

namespace fires::geometry {

RemeshMethod parse_remesh_method(const std::string& name) {
  if (name == "adaptive") return RemeshMethod::Adaptive;
  if (name == "uniform") return RemeshMethod::Uniform;
  if (name == "ar") return RemeshMethod::AR;
  if (name == "lf") return RemeshMethod::LF;
  throw std::invalid_argument("unknown remeshing method '" + name + "' (use adaptive, uniform, ar or lf)");
}

const char* to_string(RemeshMethod m) {
  switch (m) {
    case RemeshMethod::Adaptive: return "adaptive";
    case RemeshMethod::Uniform: return "uniform";
    case RemeshMethod::AR: return "ar";
    case RemeshMethod::LF: return "lf";
  }
  return "?";
}

namespace {

constexpr double kPi = 3.14159265358979323846;
// The final passes (remesh.hpp "Quality pass"): a quality collapse may create an edge up to
// twice its target (splits no longer run, and the worst triangles sit next to features and
// boundaries, where a 4/3 bound blocks the collapses that remove them); valence flips keep every
// angle above min(old, 23.5°); the last quality pass repairs the faces below 25°. Chosen on the
// remeshing benchmark's five meshes (tools/bench/remeshing/README.md).
constexpr double kQualityCollapseLong = 2.0;
constexpr double kValenceGuardDeg = 23.5;
constexpr double kRepairDeg = 25.0;
// The chord check (remesh.hpp): edges whose midpoint lies more than this times ε from the input
// lower the sizing; run after the relax pass of iterations 3 and 6, so that the splits and
// collapses of the following iterations act on it and the last ones relax the result. Chosen
// on the remeshing benchmark's five meshes: with 1.0 at iterations 3, 5 and 7, horse's smallest
// angle outside sectors fell to 19°; one check (1.0, iteration 5) left horse at 1.006 × pmp's
// vertex count at pmp's Hausdorff distance.
constexpr double kChordBound = 1.2;
using VH = TriMesh::VertexHandle;
using EH = TriMesh::EdgeHandle;
using HH = TriMesh::HalfedgeHandle;
using FH = TriMesh::FaceHandle;

Vec3 tri_cross(const Vec3& a, const Vec3& b, const Vec3& c) { return OpenMesh::cross(b - a, c - a); }

double angle_of(const Vec3& u, const Vec3& v) {
  const double nu = u.norm(), nv = v.norm();
  if (!(nu > 0) || !(nv > 0)) return 0;
  return std::acos(std::clamp(OpenMesh::dot(u, v) / (nu * nv), -1.0, 1.0));
}

// Smallest interior angle of a triangle, radians (0 when degenerate).
double min_angle(const Vec3& a, const Vec3& b, const Vec3& c) {
  return std::min({angle_of(b - a, c - a), angle_of(a - b, c - b), angle_of(a - c, b - c)});
}

double segment_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double l2 = d.sqrnorm();
  const double t = l2 > 0 ? std::clamp(OpenMesh::dot(p - a, d) / l2, 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

class Remesher {
 public:
  Remesher(TriMesh& mesh, const RemeshOptions& o) : m_(mesh), o_(o), ref_(mesh) {}
  RemeshReport run();

 private:
  struct Hit {
    Vec3 point;
    double sizing = 0;
    int triangle = -1;
  };

  void prepare();
  void choose_sizing();
  Hit closest_in_patch(int patch, const Vec3& p, int hint) const;
  Hit closest_anywhere(const Vec3& p) const;
  /// Closest point of polyline `chain` to p, searching outwards from segment `seg` while the
  /// distance falls (the whole polyline when seg < 0); returns the point and sets seg.
  Vec3 closest_on_chain(int chain, const Vec3& p, int& seg) const;
  int vertex_patch(VH v) const;

  bool too_long(VH a, VH b) const {
    return (m_.point(a) - m_.point(b)).norm() > 4.0 / 3.0 * std::min(m_.property(target_, a), m_.property(target_, b));
  }
  FeatureRole role(VH v) const { return static_cast<FeatureRole>(m_.property(role_, v)); }
  bool feature(EH e) const { return m_.property(feature_, e) != 0; }

  std::size_t split_long_edges();
  std::size_t collapse_short_edges();
  Hit collapse_point(HH h) const;
  /// The conditions of a collapse that do not depend on where the kept vertex goes (checked
  /// first: collapse_point may project onto the surface, which costs more).
  bool collapse_allowed(HH h) const;
  bool collapse_ok(HH h, const Vec3& at);
  void collapse(HH h, const Hit& at);
  /// STEP 0's flips (and the valence rounds after the quality pass): sweeps over the interior
  /// non-feature edges flipping those that lower Σ (valence − target)² over their four vertices.
  /// `angle_limit` > 0 (radians): only flips that keep the smallest angle of the two faces at
  /// least min(its old value, angle_limit), so that valence 6 comes back after the quality pass
  /// without an angle below the limit.
  std::size_t valence_flips(double angle_limit);
  /// Flips e; the two new faces keep the patch of the old ones (a flipped edge is never a feature).
  void flip_keeping_patch(EH e);
  bool flip_geometry_ok(EH e) const;
  void relax(RegularizationMethod method, int iterations, RegularizationReport* out);
  void project_free_vertices(TriMesh& mesh);
  void update_targets();
  /// Measures every edge's chord against the input (its midpoint's distance to the surface, or
  /// to its polyline for a feature edge) and lowers the sizing where it exceeds the bound; returns how many.
  std::size_t bound_chord_errors();
  /// Largest distance of polyline `chain`'s vertices between the points a and b (on it) to the
  /// chord ab.
  double chord_deviation(int chain, const Vec3& a, const Vec3& b) const;
  /// `moves_only`: vertex moves only (no flip, no collapse), so valences stay as they are.
  void quality_pass(RemeshReport& rep, bool moves_only = false, double limit_deg = -1);
  double star_min_angle(VH v) const;
  /// RemeshOptions::cancel, sticky: once it said stop, every later pass boundary stops too.
  bool cancelled() {
    if (!cancelled_ && o_.cancel) cancelled_ = o_.cancel();
    return cancelled_;
  }

  TriMesh& m_;
  const RemeshOptions& o_;
  const TriMesh ref_;
  double diagonal_ = 0;
  MeshFeatures feat_;
  Eigen::VectorXd ref_sizing_;
  std::vector<int> ref_patch_;               // per reference face
  std::vector<std::array<int, 3>> ref_tri_;  // per reference face: its vertices
  std::vector<Vec3> ref_point_;
  std::vector<int> ref_vf_start_, ref_vf_;  // reference vertex → faces (compressed rows)
  std::unique_ptr<TriangleBVH> all_tree_;
  bool connectivity_ = false;
  double error_ = 0, lmin_ = 0, lmax_ = 0, predicted_ = 0;
  std::size_t reverted_ = 0;
  bool cancelled_ = false;
  /// A collapse may not create an edge longer than this times its target: 4/3 in STEP 0 (so
  /// that no collapse undoes a split), more in the quality pass, where splits no longer run.
  double collapse_long_ = 4.0 / 3.0;
  bool project_collapses_ = true;  ///< false in STEP 0's collapse pass (collapse_point)
  std::vector<int> vpatch_;        // per vertex during relax()

  OpenMesh::VPropHandleT<double> target_;
  OpenMesh::VPropHandleT<std::uint8_t> role_;
  OpenMesh::VPropHandleT<int> hint_;
  OpenMesh::VPropHandleT<int> chain_, seg_;  // a sliding vertex's polyline and segment hint
  OpenMesh::EPropHandleT<std::uint8_t> feature_;
  OpenMesh::EPropHandleT<int> echain_;  // a feature edge's polyline
  OpenMesh::FPropHandleT<int> patch_;
  // The input's feature polylines as point lists (a closed loop repeats its first point).
  std::vector<std::vector<Vec3>> chains_;
  std::vector<char> chain_closed_;
};

void Remesher::prepare() {
  diagonal_ = bounding_box_diagonal(ref_);
  FeatureOptions fo;
  fo.angle_deg = o_.feature_angle_deg;
  // Half the tolerance: sliding vertices stay on the polylines, but an output edge is a chord
  // between two arbitrary polyline points, which Douglas–Peucker's bound (for the chords between
  // kept vertices) covers only approximately.
  fo.tolerance = o_.pin_tolerance_fraction >= 0 ? 0.5 * o_.pin_tolerance_fraction * diagonal_ : -1.0;
  feat_ = detect_features(ref_, fo);
  chains_.clear();
  chain_closed_.clear();
  for (const auto& chain : feat_.polylines) {
    std::vector<Vec3> pts;
    for (int i : chain) pts.push_back(ref_.point(VH(i)));
    chains_.push_back(std::move(pts));
    chain_closed_.push_back(chain.front() == chain.back());
  }
  // Patches: faces connected across non-feature edges.
  ref_patch_.assign(ref_.n_faces(), -1);
  int patches = 0;
  std::vector<int> stack;
  for (const auto f : ref_.faces()) {
    if (ref_patch_[f.idx()] >= 0) continue;
    ref_patch_[f.idx()] = patches;
    stack.push_back(f.idx());
    while (!stack.empty()) {
      const FH g(stack.back());
      stack.pop_back();
      for (const auto h : ref_.fh_range(g)) {
        if (feat_.edge[ref_.edge_handle(h).idx()]) continue;
        const FH o = ref_.opposite_face_handle(h);
        if (o.is_valid() && ref_patch_[o.idx()] < 0) {
          ref_patch_[o.idx()] = patches;
          stack.push_back(o.idx());
        }
      }
    }
    ++patches;
  }
  ref_point_.clear();
  for (const auto v : ref_.vertices()) ref_point_.push_back(ref_.point(v));
  ref_tri_.assign(ref_.n_faces(), {0, 0, 0});
  ref_vf_start_.assign(ref_.n_vertices() + 1, 0);
  for (const auto f : ref_.faces()) {
    int k = 0;
    for (const auto v : ref_.fv_range(f)) {
      ref_tri_[f.idx()][k++] = v.idx();
      ++ref_vf_start_[v.idx() + 1];
    }
  }
  for (std::size_t i = 0; i < ref_.n_vertices(); ++i) ref_vf_start_[i + 1] += ref_vf_start_[i];
  ref_vf_.assign(ref_vf_start_.back(), 0);
  std::vector<int> fill(ref_vf_start_.begin(), ref_vf_start_.end() - 1);
  for (std::size_t f = 0; f < ref_tri_.size(); ++f)
    for (int v : ref_tri_[f]) ref_vf_[fill[v]++] = static_cast<int>(f);
  all_tree_ = std::make_unique<TriangleBVH>(ref_);
}

void Remesher::choose_sizing() {
  const int given = (o_.edge_length > 0) + (o_.vertices > 0) + (o_.error > 0);
  if (given > 1) throw std::invalid_argument("remesh: give at most one of edge length, vertex count and error");
  const double area = surface_area(ref_);
  const std::size_t n = ref_.n_vertices();
  auto sizing_for = [&](const Eigen::VectorXd& kappa, double eps, double lo, double hi) {
    SizingOptions so;
    so.creases = o_.method == RemeshMethod::Adaptive;
    so.error = eps;
    so.min_length = lo;
    so.max_length = hi;
    so.gradation = o_.gradation;
    return curvature_sizing(ref_, feat_, kappa, so);
  };
  if (o_.method == RemeshMethod::Adaptive) {
    const Eigen::VectorXd kappa = sizing_curvature(ref_, feat_, 1);
    auto make = [&](double eps) {
      error_ = eps;
      lmin_ = o_.min_length_factor * eps;
      lmax_ = o_.max_length_factor * eps;
      ref_sizing_ = sizing_for(kappa, eps, lmin_, lmax_);
      predicted_ = predicted_vertex_count(ref_, ref_sizing_);
    };
    double budget = 0;
    if (o_.vertices > 0) budget = static_cast<double>(o_.vertices);
    if (o_.edge_length > 0) budget = 2.0 * area / (std::sqrt(3.0) * o_.edge_length * o_.edge_length);
    make(o_.error > 0 ? o_.error : o_.error_fraction * diagonal_);
    if (budget > 0) {
      // The count scales roughly as 1/ε: fixed-point iteration on ε·count/budget.
      for (int k = 0; k < 16 && std::abs(predicted_ / budget - 1.0) > 0.01; ++k)
        make(error_ * std::pow(predicted_ / budget, 1.0));
    }
  } else {
    double L = 0;
    if (o_.edge_length > 0) {
      L = o_.edge_length;
    } else if (o_.vertices > 0) {
      L = std::sqrt(2.0 * area / (std::sqrt(3.0) * static_cast<double>(o_.vertices)));
    } else if (o_.error > 0) {
      const Eigen::VectorXd kappa = sizing_curvature(ref_, feat_, 1);
      std::vector<double> k;
      for (std::size_t i = 0; i < n; ++i)
        if (feat_.role[i] == FeatureRole::Free) k.push_back(kappa[static_cast<Eigen::Index>(i)]);
      L = std::min(edge_length_for_error(percentile(k, 0.95), o_.error), diagonal_);
      if (!(L > 0)) L = edge_lengths(ref_).mean;
      error_ = o_.error;
    } else {
      L = edge_lengths(ref_).mean;
    }
    lmax_ = L;
    lmin_ = L / 8.0;
    ref_sizing_ = sizing_for(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n)), 1.0, lmin_, lmax_);
    predicted_ = predicted_vertex_count(ref_, ref_sizing_);
  }
}

// Closest point of the patch to p by a walk over the reference faces from `hint` (a reference
// face): while a face sharing a vertex with the current one is closer, move there. Vertices move
// by a fraction of an edge between projections, so the walk is short, and it never jumps to
// another sheet of the surface that happens to be nearer. Without a usable hint, the BVH.
Remesher::Hit Remesher::closest_in_patch(int patch, const Vec3& p, int hint) const {
  if (hint < 0 || hint >= static_cast<int>(ref_tri_.size()) || ref_patch_[hint] != patch) {
    const auto hit = all_tree_->closest(p);
    const int f = hit.triangle >= 0 ? all_tree_->face_handle(hit.triangle).idx() : -1;
    if (f < 0 || ref_patch_[f] != patch) return {};
    hint = f;
  }
  auto test = [&](int f) {
    const auto& t = ref_tri_[f];
    return closest_point_barycentric(p, ref_point_[t[0]], ref_point_[t[1]], ref_point_[t[2]]);
  };
  int face = hint;
  TrianglePoint best = test(face);
  double best_d = (best.point - p).sqrnorm();
  // Faces tested so far: none of them can beat the current best any more (it only falls), so
  // the rings of later steps skip them — the rings of neighbouring faces overlap by half.
  std::array<int, 96> tested;
  std::size_t n_tested = 0;
  tested[n_tested++] = face;
  auto seen = [&](int g) {
    for (std::size_t i = 0; i < n_tested; ++i)
      if (tested[i] == g) return true;
    if (n_tested < tested.size()) tested[n_tested++] = g;
    return false;
  };
  for (int step = 0; step < 256; ++step) {
    int next = -1;
    for (int v : ref_tri_[face])
      for (int k = ref_vf_start_[v]; k < ref_vf_start_[v + 1]; ++k) {
        const int g = ref_vf_[k];
        if (g == face || ref_patch_[g] != patch || seen(g)) continue;
        const TrianglePoint c = test(g);
        const double d = (c.point - p).sqrnorm();
        if (d < best_d * (1 - 1e-12)) best = c, best_d = d, next = g;
      }
    if (next < 0) break;
    face = next;
  }
  Hit out;
  out.point = best.point;
  out.triangle = face;
  if (ref_sizing_.size()) {
    const auto& t = ref_tri_[face];
    out.sizing = best.barycentric[0] * ref_sizing_[t[0]] + best.barycentric[1] * ref_sizing_[t[1]] +
                 best.barycentric[2] * ref_sizing_[t[2]];
  }
  return out;
}

Remesher::Hit Remesher::closest_anywhere(const Vec3& p) const {
  const auto hit = all_tree_->closest(p);
  Hit out;
  out.point = hit.point;
  out.triangle = hit.triangle >= 0 ? all_tree_->face_handle(hit.triangle).idx() : -1;
  if (hit.triangle >= 0 && ref_sizing_.size()) {
    const auto& t = all_tree_->triangle(hit.triangle);
    out.sizing = hit.barycentric[0] * ref_sizing_[t[0]] + hit.barycentric[1] * ref_sizing_[t[1]] +
                 hit.barycentric[2] * ref_sizing_[t[2]];
  }
  return out;
}

int Remesher::vertex_patch(VH v) const {
  for (const auto f : m_.vf_range(v)) return m_.property(patch_, f);
  return 0;
}

Vec3 Remesher::closest_on_chain(int chain, const Vec3& p, int& seg) const {
  const auto& c = chains_[chain];
  const int n = static_cast<int>(c.size()) - 1;  // segments
  auto at = [&](int k, double& d) {
    const Vec3 a = c[k], ab = c[k + 1] - c[k];
    const double l2 = ab.sqrnorm();
    const double u = l2 > 0 ? std::clamp(OpenMesh::dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
    const Vec3 q = a + u * ab;
    d = (q - p).sqrnorm();
    return q;
  };
  double best_d = std::numeric_limits<double>::infinity();
  Vec3 best = p;
  if (seg < 0 || seg >= n) {
    for (int k = 0; k < n; ++k) {
      double d;
      const Vec3 q = at(k, d);
      if (d < best_d) best_d = d, best = q, seg = k;
    }
    return best;
  }
  best = at(seg, best_d);
  const bool closed = chain_closed_[chain];
  for (const int dir : {1, -1}) {
    int k = seg;
    for (int step = 0; step < n; ++step) {
      k += dir;
      if (k < 0 || k >= n) {
        if (!closed) break;
        k = (k + n) % n;
      }
      double d;
      const Vec3 q = at(k, d);
      if (d > best_d) break;
      best_d = d, best = q, seg = k;
    }
  }
  return best;
}

std::size_t Remesher::split_long_edges() {
  std::size_t total = 0;
  for (int sweep = 0; sweep < 8; ++sweep) {
    std::vector<EH> list;
    for (const auto e : m_.edges()) {
      const auto h = m_.halfedge_handle(e, 0);
      if (too_long(m_.from_vertex_handle(h), m_.to_vertex_handle(h))) list.push_back(e);
    }
    if (list.empty()) break;
    for (const EH e : list) {
      const HH h0 = m_.halfedge_handle(e, 0), h1 = m_.halfedge_handle(e, 1);
      const VH a = m_.from_vertex_handle(h0), b = m_.to_vertex_handle(h0);
      const bool feat = feature(e);
      VH c, d;
      int pc = -1, pd = -1;
      if (!m_.is_boundary(h0))
        c = m_.to_vertex_handle(m_.next_halfedge_handle(h0)), pc = m_.property(patch_, m_.face_handle(h0));
      if (!m_.is_boundary(h1))
        d = m_.to_vertex_handle(m_.next_halfedge_handle(h1)), pd = m_.property(patch_, m_.face_handle(h1));
      const Vec3 mid = 0.5 * (m_.point(a) + m_.point(b));
      const double ta = m_.property(target_, a), tb = m_.property(target_, b);
      Hit hit;
      int hint = -1;
      if (!feat) {
        const int patch = pc >= 0 ? pc : pd;
        hit = closest_in_patch(patch, mid, m_.property(hint_, a));
        hint = hit.triangle;
      } else {
        hit = closest_anywhere(mid);
        hint = hit.triangle;
      }
      const int chain = feat ? m_.property(echain_, e) : -1;
      int seg = -1;
      Vec3 at = mid;
      if (chain >= 0) {
        // On the polyline, not on the chord: start from a sliding end's segment.
        seg = role(a) == FeatureRole::Slide && m_.property(chain_, a) == chain   ? m_.property(seg_, a)
              : role(b) == FeatureRole::Slide && m_.property(chain_, b) == chain ? m_.property(seg_, b)
                                                                                 : -1;
        at = closest_on_chain(chain, mid, seg);
      }
      const VH v = m_.split(e, at);
      m_.property(role_, v) = static_cast<std::uint8_t>(feat ? FeatureRole::Slide : FeatureRole::Free);
      m_.property(target_, v) = hit.triangle >= 0 ? hit.sizing : std::min(ta, tb);
      m_.property(hint_, v) = hint;
      m_.property(chain_, v) = chain;
      m_.property(seg_, v) = seg;
      for (const auto h : m_.voh_range(v)) {
        const VH w = m_.to_vertex_handle(h);
        const bool half = feat && (w == a || w == b);
        m_.property(feature_, m_.edge_handle(h)) = static_cast<std::uint8_t>(half);
        m_.property(echain_, m_.edge_handle(h)) = half ? chain : -1;
      }
      for (const auto f : m_.vf_range(v)) {
        bool has_c = false;
        for (const auto w : m_.fv_range(f)) has_c = has_c || (c.is_valid() && w == c);
        m_.property(patch_, f) = has_c ? pc : pd;
      }
      ++total;
    }
  }
  return total;
}

// Where the kept vertex goes: the midpoint of the edge when both ends are free (collapsing into
// an end blocks many collapses of anisotropic meshes: the far neighbours of the removed vertex end
// up too far away), else the kept, more constrained end. The quality pass projects the midpoint
// onto the surface; STEP 0 does not (projecting every collapse cost 15 % of a run, and its relax
// pass projects every free vertex anyway).
Remesher::Hit Remesher::collapse_point(HH h) const {
  const VH from = m_.from_vertex_handle(h), to = m_.to_vertex_handle(h);
  Hit out;
  out.point = m_.point(to);
  out.sizing = m_.property(target_, to);
  out.triangle = m_.property(hint_, to);
  if (role(from) != FeatureRole::Free || role(to) != FeatureRole::Free) return out;
  if (!project_collapses_) {
    // STEP 0: the midpoint itself; the relax pass of the same iteration projects every free
    // vertex onto the surface (and reads its target there) before anything else is measured.
    out.point = 0.5 * (m_.point(from) + m_.point(to));
    out.sizing = 0.5 * (m_.property(target_, from) + m_.property(target_, to));
    return out;
  }
  const Hit hit = closest_in_patch(vertex_patch(to), 0.5 * (m_.point(from) + m_.point(to)), out.triangle);
  return hit.triangle >= 0 ? hit : out;
}

bool Remesher::collapse_allowed(HH h) const {
  const FeatureRole r = role(m_.from_vertex_handle(h));
  const EH e = m_.edge_handle(h);
  if (r >= FeatureRole::Pinned) return false;
  if (r == FeatureRole::Slide && !feature(e)) return false;
  if (r == FeatureRole::Free && feature(e)) return false;
  return m_.is_collapse_ok(h);
}

// The geometric conditions (after collapse_allowed).
bool Remesher::collapse_ok(HH h, const Vec3& pt) {
  const VH from = m_.from_vertex_handle(h), to = m_.to_vertex_handle(h);
  for (const VH s : {from, to})
    for (const auto h : m_.voh_range(s)) {
      const VH w = m_.to_vertex_handle(h);
      if (w == from || w == to) continue;
      // A feature edge is a chord of the input's polyline: it keeps the 4/3 bound, so that it
      // stays within the approximation bound of the polyline.
      const double factor = feature(m_.edge_handle(h)) ? std::min(collapse_long_, 4.0 / 3.0) : collapse_long_;
      if ((pt - m_.point(w)).norm() > factor * std::min(m_.property(target_, to), m_.property(target_, w)))
        return false;
      // Adaptive: nor may the new chord leave the polyline by more than the chord check's bound.
      if (s == from && feature(m_.edge_handle(h)) && o_.method == RemeshMethod::Adaptive && o_.chord_check) {
        const int chain = m_.property(echain_, m_.edge_handle(h));
        if (chain >= 0 && chord_deviation(chain, pt, m_.point(w)) > kChordBound * error_) return false;
      }
    }
  const FH fl = m_.face_handle(h), fr = m_.face_handle(m_.opposite_halfedge_handle(h));
  const double cos_limit = std::cos(60.0 * kPi / 180.0);
  // The star's area-weighted normal: a new face must also face its way (on a bumpy surface a
  // face can stay within 60° of a tilted old face and still turn over).
  Vec3 star(0, 0, 0);
  for (const VH s : {from, to})
    for (const auto f : m_.vf_range(s)) {
      Vec3 p[3];
      int k = 0;
      for (const auto w : m_.fv_range(f)) p[k++] = m_.point(w);
      star += tri_cross(p[0], p[1], p[2]);
    }
  for (const VH s : {from, to})
    for (const auto f : m_.vf_range(s)) {
      if (f == fl || f == fr) continue;
      Vec3 p[3], q[3];
      int k = 0;
      for (const auto w : m_.fv_range(f)) {
        p[k] = m_.point(w);
        q[k] = (w == from || w == to) ? pt : p[k];
        ++k;
      }
      const Vec3 n0 = tri_cross(p[0], p[1], p[2]), n1 = tri_cross(q[0], q[1], q[2]);
      const double l0 = n0.norm(), l1 = n1.norm();
      if (!(l1 > 1e-12 * l0) || !(l1 > 0)) return false;
      if (OpenMesh::dot(n0, n1) < cos_limit * l0 * l1 || OpenMesh::dot(star, n1) <= 0) return false;
    }
  return true;
}

void Remesher::collapse(HH h, const Hit& at) {
  const VH from = m_.from_vertex_handle(h), to = m_.to_vertex_handle(h);
  // The wings: edges (from, w) and (to, w) of the two faces at the edge merge; keep their flags.
  struct Wing {
    VH w;
    bool feat;
    int chain;
  };
  Wing wings[2];
  int nw = 0;
  for (const HH g : {h, m_.opposite_halfedge_handle(h)}) {
    if (m_.is_boundary(g)) continue;
    const VH w = m_.to_vertex_handle(m_.next_halfedge_handle(g));
    Wing wing{w, false, -1};
    for (const HH x : {m_.find_halfedge(from, w), m_.find_halfedge(to, w)})
      if (x.is_valid() && feature(m_.edge_handle(x)))
        wing.feat = true, wing.chain = m_.property(echain_, m_.edge_handle(x));
    wings[nw++] = wing;
  }
  m_.collapse(h);
  for (int k = 0; k < nw; ++k) {
    const HH g = m_.find_halfedge(to, wings[k].w);
    if (!g.is_valid()) continue;
    m_.property(feature_, m_.edge_handle(g)) = wings[k].feat;
    m_.property(echain_, m_.edge_handle(g)) = wings[k].chain;
  }
  m_.set_point(to, at.point);
  m_.property(target_, to) = at.sizing;
  m_.property(hint_, to) = at.triangle;
}

std::size_t Remesher::collapse_short_edges() {
  std::size_t total = 0;
  project_collapses_ = false;
  const std::size_t ne = m_.n_edges();
  for (std::size_t i = 0; i < ne; ++i) {
    const EH e(static_cast<int>(i));
    if (m_.status(e).deleted()) continue;
    const HH h0 = m_.halfedge_handle(e, 0), h1 = m_.halfedge_handle(e, 1);
    const VH a = m_.from_vertex_handle(h0), b = m_.to_vertex_handle(h0);
    const double len = (m_.point(a) - m_.point(b)).norm();
    if (!(len < 0.8 * std::min(m_.property(target_, a), m_.property(target_, b)))) continue;
    // Remove the less constrained vertex; between equals, the one of lower valence.
    HH first = h0, second = h1;
    if (role(b) < role(a) || (role(a) == role(b) && m_.valence(b) < m_.valence(a))) std::swap(first, second);
    for (const HH h : {first, second}) {
      if (!collapse_allowed(h)) continue;
      const Hit at = collapse_point(h);
      if (!collapse_ok(h, at.point)) continue;
      collapse(h, at);
      ++total;
      break;
    }
  }
  project_collapses_ = true;
  m_.garbage_collection();
  return total;
}

bool Remesher::flip_geometry_ok(EH e) const {
  const HH h = m_.halfedge_handle(e, 0), g = m_.halfedge_handle(e, 1);
  const Vec3 a = m_.point(m_.from_vertex_handle(h)), b = m_.point(m_.to_vertex_handle(h));
  const Vec3 c = m_.point(m_.to_vertex_handle(m_.next_halfedge_handle(h)));
  const Vec3 d = m_.point(m_.to_vertex_handle(m_.next_halfedge_handle(g)));
  const Vec3 n1 = tri_cross(a, b, c), n2 = tri_cross(b, a, d);
  const Vec3 m1 = tri_cross(a, d, c), m2 = tri_cross(d, b, c);
  const double limit = o_.flip_normal_deg * kPi / 180.0;
  if (angle_of(n1, n2) > limit) return false;
  const double scale = std::max(n1.norm(), n2.norm());
  if (!(m1.norm() > 1e-12 * scale) || !(m2.norm() > 1e-12 * scale)) return false;
  const Vec3 avg = n1 / std::max(n1.norm(), 1e-300) + n2 / std::max(n2.norm(), 1e-300);
  if (OpenMesh::dot(m1, avg) <= 0 || OpenMesh::dot(m2, avg) <= 0) return false;
  return angle_of(m1, m2) <= limit;
}

void Remesher::flip_keeping_patch(EH e) {
  const int patch = m_.property(patch_, m_.face_handle(m_.halfedge_handle(e, 0)));
  m_.flip(e);
  m_.property(patch_, m_.face_handle(m_.halfedge_handle(e, 0))) = patch;
  m_.property(patch_, m_.face_handle(m_.halfedge_handle(e, 1))) = patch;
}

std::size_t Remesher::valence_flips(double angle_limit) {
  std::size_t total = 0;
  std::vector<int> deviation(m_.n_vertices());  // valence − target (6 inside, 4 on the boundary)
  for (const auto v : m_.vertices()) deviation[v.idx()] = static_cast<int>(m_.valence(v)) - (m_.is_boundary(v) ? 4 : 6);
  for (int sweep = 0; sweep < 10; ++sweep) {
    std::size_t flips = 0;
    for (const auto e : m_.edges()) {
      if (feature(e) || m_.is_boundary(e)) continue;
      const HH h = m_.halfedge_handle(e, 0), g = m_.halfedge_handle(e, 1);
      const VH a = m_.from_vertex_handle(h), b = m_.to_vertex_handle(h);
      const VH c = m_.to_vertex_handle(m_.next_halfedge_handle(h));
      const VH d = m_.to_vertex_handle(m_.next_halfedge_handle(g));
      const int da = deviation[a.idx()], db = deviation[b.idx()], dc = deviation[c.idx()], dd = deviation[d.idx()];
      const int before = da * da + db * db + dc * dc + dd * dd;
      const int after = (da - 1) * (da - 1) + (db - 1) * (db - 1) + (dc + 1) * (dc + 1) + (dd + 1) * (dd + 1);
      if (after >= before) continue;
      if (angle_limit > 0) {
        const Vec3 pa = m_.point(a), pb = m_.point(b), pc = m_.point(c), pd = m_.point(d);
        const double old_min = std::min(min_angle(pa, pb, pc), min_angle(pb, pa, pd));
        const double new_min = std::min(min_angle(pa, pd, pc), min_angle(pd, pb, pc));
        if (new_min < std::min(old_min, angle_limit)) continue;
      }
      if (!m_.is_flip_ok(e) || !flip_geometry_ok(e)) continue;
      flip_keeping_patch(e);
      --deviation[a.idx()], --deviation[b.idx()], ++deviation[c.idx()], ++deviation[d.idx()];
      ++flips;
    }
    total += flips;
    if (!flips) break;
  }
  return total;
}

void Remesher::project_free_vertices(TriMesh& mesh) {
  for (const auto v : mesh.vertices()) {
    if (role(v) == FeatureRole::Slide) {
      const int chain = mesh.property(chain_, v);
      if (chain < 0) continue;
      int seg = mesh.property(seg_, v);
      mesh.set_point(v, closest_on_chain(chain, mesh.point(v), seg));
      mesh.property(seg_, v) = seg;
      continue;
    }
    if (role(v) != FeatureRole::Free) continue;
    const Hit hit = closest_in_patch(vpatch_[v.idx()], mesh.point(v), mesh.property(hint_, v));
    if (hit.triangle < 0) continue;
    mesh.set_point(v, hit.point);
    mesh.property(hint_, v) = hit.triangle;
    if (connectivity_) mesh.property(target_, v) = hit.sizing;
  }
}

// Free vertices got their targets at the last projection; sliding ones need the surface's.
void Remesher::update_targets() {
  for (const auto v : m_.vertices()) {
    if (role(v) != FeatureRole::Slide) continue;
    const Hit hit = closest_anywhere(m_.point(v));
    if (hit.triangle >= 0) m_.property(target_, v) = hit.sizing;
  }
}

double Remesher::chord_deviation(int chain, const Vec3& a, const Vec3& b) const {
  int sa = -1, sb = -1;
  closest_on_chain(chain, a, sa);
  closest_on_chain(chain, b, sb);
  if (sa > sb) std::swap(sa, sb);
  const auto& c = chains_[chain];
  const int n = static_cast<int>(c.size()) - 1;  // segments
  // The polyline vertices between the two ends; on a closed loop the shorter way round.
  const bool wrap = chain_closed_[chain] && 2 * (sb - sa) > n;
  double worst = 0;
  const int count = wrap ? n - (sb - sa) : sb - sa;
  for (int k = 1; k <= count; ++k) {
    const int i = wrap ? (sb + k) % n : sa + k;
    worst = std::max(worst, segment_distance(c[i], a, b));
  }
  return worst;
}

std::size_t Remesher::bound_chord_errors() {
  const double delta = kChordBound * error_;
  std::size_t lowered = 0;
  auto lower = [&](int face, double want) {
    if (face < 0 || face >= static_cast<int>(ref_tri_.size())) return;
    for (const int i : ref_tri_[face]) ref_sizing_[i] = std::min(ref_sizing_[i], want);
  };
  for (const auto e : m_.edges()) {
    const HH h = m_.halfedge_handle(e, m_.is_boundary(m_.halfedge_handle(e, 0)) ? 1 : 0);
    const VH a = m_.from_vertex_handle(h), b = m_.to_vertex_handle(h);
    const Vec3 mid = 0.5 * (m_.point(a) + m_.point(b));
    double dev = 0;
    int face = -1;
    if (feature(e)) {
      // A feature edge is a chord of its polyline: measured against the polyline.
      const int chain = m_.property(echain_, e);
      if (chain < 0) continue;
      dev = chord_deviation(chain, m_.point(a), m_.point(b));
      if (!(dev > delta)) continue;
      face = closest_anywhere(mid).triangle;
    } else {
      const Hit hit = closest_in_patch(m_.property(patch_, m_.face_handle(h)), mid, m_.property(hint_, a));
      if (hit.triangle < 0) continue;
      dev = (hit.point - mid).norm();
      if (!(dev > delta)) continue;
      face = hit.triangle;
    }
    // The chord's deviation grows as its length squared on a smooth surface.
    const double want = std::max(lmin_, (m_.point(a) - m_.point(b)).norm() * std::sqrt(delta / dev));
    lower(face, want);
    lower(m_.property(hint_, a), want);
    lower(m_.property(hint_, b), want);
    ++lowered;
  }
  if (!lowered) return 0;
  grade_sizing(ref_, ref_sizing_, o_.gradation);
  // The vertices read their targets at the next projection; until then (the next split and
  // collapse passes) the mean over their last reference face.
  for (const auto v : m_.vertices()) {
    const int face = m_.property(hint_, v);
    if (role(v) != FeatureRole::Free || face < 0 || face >= static_cast<int>(ref_tri_.size())) continue;
    const auto& t = ref_tri_[face];
    m_.property(target_, v) =
        std::min(m_.property(target_, v), (ref_sizing_[t[0]] + ref_sizing_[t[1]] + ref_sizing_[t[2]]) / 3.0);
  }
  return lowered;
}

void Remesher::relax(RegularizationMethod method, int iterations, RegularizationReport* out) {
  RegularizationOptions ro = o_.regularization;
  ro.method = method;

  ro.iterations = iterations;
  ro.progress = nullptr;
  if (!connectivity_) {
    ro.tolerance = o_.tolerance;
    if (o_.progress) ro.progress = [&](int done, int total) { o_.progress(to_string(o_.method), done, total); };
    ro.cancel = [this] { return cancelled(); };
  }
  RegularizationConstraints c;
  c.role.resize(m_.n_vertices());
  for (const auto v : m_.vertices()) c.role[v.idx()] = role(v);
  c.feature_edge.resize(m_.n_edges());
  for (const auto e : m_.edges()) c.feature_edge[e.idx()] = m_.property(feature_, e);
  vpatch_.assign(m_.n_vertices(), 0);
  for (const auto v : m_.vertices()) vpatch_[v.idx()] = vertex_patch(v);
  c.project = [this](TriMesh& mesh) { project_free_vertices(mesh); };
  c.project_every = 5;
  if (o_.method == RemeshMethod::Adaptive) {
    // An equilateral mesh of edge l has the vertex area 2 · (√3/4) l².
    c.desired_area.resize(static_cast<Eigen::Index>(m_.n_vertices()));
    for (const auto v : m_.vertices()) {
      const double t = m_.property(target_, v);
      c.desired_area[v.idx()] = 0.5 * std::sqrt(3.0) * t * t;
    }
  }
  const RegularizationReport r = regularize(m_, ro, c);
  reverted_ += r.reverted_vertices;
  if (out) *out = r;
}

double Remesher::star_min_angle(VH v) const {
  double worst = kPi;
  for (const auto f : m_.vf_range(v)) {
    Vec3 p[3];
    int k = 0;
    for (const auto w : m_.fv_range(f)) p[k++] = m_.point(w);
    worst = std::min(worst, min_angle(p[0], p[1], p[2]));
  }
  return worst;
}

void Remesher::quality_pass(RemeshReport& rep, bool moves_only, double limit_deg) {
  collapse_long_ = kQualityCollapseLong;
  const double limit = (limit_deg > 0 ? limit_deg : o_.quality_angle_deg) * kPi / 180.0;
  auto face_min = [&](FH f) {
    Vec3 p[3];
    int k = 0;
    for (const auto w : m_.fv_range(f)) p[k++] = m_.point(w);
    return min_angle(p[0], p[1], p[2]);
  };
  std::vector<double> fmin;
  auto refresh = [&] {
    fmin.assign(m_.n_faces(), kPi);
    for (const auto f : m_.faces()) fmin[f.idx()] = face_min(f);
  };
  for (int round = 0; round < 10; ++round) {
    if (cancelled()) return;
    std::size_t changed = 0;
    refresh();
    // Flips that raise the smallest angle of the two faces (never feature edges).
    for (const auto e : m_.edges()) {
      if (moves_only) break;
      if (feature(e) || m_.is_boundary(e)) continue;
      const HH h = m_.halfedge_handle(e, 0), g = m_.halfedge_handle(e, 1);
      const FH f0 = m_.face_handle(h), f1 = m_.face_handle(g);
      const double old_min = std::min(fmin[f0.idx()], fmin[f1.idx()]);
      if (old_min >= limit) continue;
      const Vec3 a = m_.point(m_.from_vertex_handle(h)), b = m_.point(m_.to_vertex_handle(h));
      const Vec3 c = m_.point(m_.to_vertex_handle(m_.next_halfedge_handle(h)));
      const Vec3 d = m_.point(m_.to_vertex_handle(m_.next_halfedge_handle(g)));
      const double new_min = std::min(min_angle(a, d, c), min_angle(d, b, c));
      const VH vc = m_.to_vertex_handle(m_.next_halfedge_handle(h)),
               vd = m_.to_vertex_handle(m_.next_halfedge_handle(g));
      if (!(new_min > old_min + 1e-9) || too_long(vc, vd) || !m_.is_flip_ok(e) || !flip_geometry_ok(e)) continue;
      flip_keeping_patch(e);
      for (const FH f : {m_.face_handle(m_.halfedge_handle(e, 0)), m_.face_handle(m_.halfedge_handle(e, 1))})
        fmin[f.idx()] = face_min(f);
      ++rep.quality_flips;
      ++changed;
    }
    // Collapses of the shortest edge of a bad face, if the new star is better than the old one.
    for (const auto f : m_.faces()) {
      if (moves_only) break;
      if (m_.status(f).deleted() || fmin[f.idx()] >= limit) continue;
      // Shortest edge first; the others too (next to a feature or boundary the shortest edge is
      // often the one that may not collapse).
      std::array<std::pair<double, HH>, 3> sides;
      int n_sides = 0;
      for (const auto h : m_.fh_range(f)) sides[n_sides++] = {m_.calc_edge_length(h), h};
      std::sort(sides.begin(), sides.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
      std::array<HH, 6> tries;
      for (int k = 0; k < 3; ++k)
        tries[2 * k] = sides[k].second, tries[2 * k + 1] = m_.opposite_halfedge_handle(sides[k].second);
      for (const HH h : tries) {
        if (m_.status(f).deleted()) break;
        if (!collapse_allowed(h)) continue;
        const Hit at = collapse_point(h);
        if (!collapse_ok(h, at.point)) continue;
        const VH from = m_.from_vertex_handle(h), to = m_.to_vertex_handle(h);
        const double old_min = std::min(star_min_angle(from), star_min_angle(to));
        // The new star of `to`: its faces and from's, with from moved onto to, minus the two
        // faces at the edge.
        const FH fl = m_.face_handle(h), fr = m_.face_handle(m_.opposite_halfedge_handle(h));
        double new_min = kPi;
        for (const VH s : {from, to})
          for (const auto g : m_.vf_range(s)) {
            if (g == fl || g == fr) continue;
            Vec3 p[3];
            int k = 0;
            for (const auto w : m_.fv_range(g)) p[k++] = (w == from || w == to) ? at.point : m_.point(w);
            new_min = std::min(new_min, min_angle(p[0], p[1], p[2]));
          }
        if (!(new_min > old_min + 1e-9)) continue;
        collapse(h, at);
        ++rep.quality_collapses;
        ++changed;
        break;
      }
    }
    m_.garbage_collection();
    refresh();
    // Moves of free vertices of bad faces: to the projected centroid of their ring, or to the
    // mean of the apexes that would make each incident face equilateral over its far edge;
    // whichever gives the star the larger smallest angle, if larger than now.
    std::vector<VH> candidates, sliding;
    std::vector<char> seen(m_.n_vertices(), 0);
    for (const auto f : m_.faces()) {
      if (fmin[f.idx()] >= limit) continue;
      for (const auto v : m_.fv_range(f)) {
        if (seen[v.idx()]) continue;
        seen[v.idx()] = 1;
        if (role(v) == FeatureRole::Free) candidates.push_back(v);
        if (role(v) == FeatureRole::Slide && m_.property(chain_, v) >= 0) sliding.push_back(v);
      }
    }
    // A sliding vertex of a bad face (bad faces along features and boundaries cannot be flipped
    // away) moves along its polyline, between its two feature neighbours, if that raises the
    // smallest angle of its star without turning a face over.
    for (const VH v : sliding) {
      VH ends[2];
      int n_ends = 0;
      for (const auto h : m_.voh_range(v))
        if (feature(m_.edge_handle(h)) && n_ends < 3) {
          if (n_ends < 2) ends[n_ends] = m_.to_vertex_handle(h);
          ++n_ends;
        }
      if (n_ends != 2) continue;
      const Vec3 old = m_.point(v);
      std::vector<Vec3> before;
      for (const auto f : m_.vf_range(v)) {
        Vec3 p[3];
        int j = 0;
        for (const auto w : m_.fv_range(f)) p[j++] = m_.point(w);
        before.push_back(tri_cross(p[0], p[1], p[2]));
      }
      const int chain = m_.property(chain_, v);
      double best = star_min_angle(v);
      Vec3 best_point = old;
      int best_seg = -1;
      for (const double t : {0.5, 0.35, 0.65, 0.2, 0.8}) {
        int seg = m_.property(seg_, v);
        const Vec3 at = closest_on_chain(chain, (1 - t) * m_.point(ends[0]) + t * m_.point(ends[1]), seg);
        m_.set_point(v, at);
        const double now = star_min_angle(v);
        bool same_side = true;
        int j = 0;
        for (const auto f : m_.vf_range(v)) {
          Vec3 p[3];
          int q = 0;
          for (const auto w : m_.fv_range(f)) p[q++] = m_.point(w);
          same_side = same_side && OpenMesh::dot(tri_cross(p[0], p[1], p[2]), before[j++]) > 0;
        }
        if (now > best + 1e-9 && same_side) best = now, best_point = at, best_seg = seg;
        m_.set_point(v, old);
      }
      if (best_seg < 0) continue;
      m_.set_point(v, best_point);
      m_.property(seg_, v) = best_seg;
      if (connectivity_) {
        const Hit hit = closest_anywhere(best_point);
        if (hit.triangle >= 0) m_.property(target_, v) = hit.sizing;
      }
      ++rep.quality_moves;
      ++changed;
    }
    for (const VH v : candidates) {
      const double old_min = star_min_angle(v);
      const Vec3 old = m_.point(v);
      Vec3 centroid(0, 0, 0), apex(0, 0, 0);
      int k = 0, faces = 0;
      for (const auto w : m_.vv_range(v)) centroid += m_.point(w), ++k;
      for (const auto h : m_.voh_range(v)) {
        if (m_.is_boundary(h)) continue;
        const Vec3 a = m_.point(m_.to_vertex_handle(h));
        const Vec3 b = m_.point(m_.to_vertex_handle(m_.next_halfedge_handle(h)));
        const Vec3 mid = 0.5 * (a + b), ab = b - a;
        Vec3 up = old - mid;
        up -= ab * (OpenMesh::dot(up, ab) / std::max(ab.sqrnorm(), 1e-300));
        const double lu = up.norm();
        if (!(lu > 0)) continue;
        apex += mid + up * (0.5 * std::sqrt(3.0) * ab.norm() / lu);
        ++faces;
      }
      if (!k || !faces) continue;
      std::vector<Vec3> before;
      for (const auto f : m_.vf_range(v)) {
        Vec3 p[3];
        int j = 0;
        for (const auto w : m_.fv_range(f)) p[j++] = m_.point(w);
        before.push_back(tri_cross(p[0], p[1], p[2]));
      }
      auto star_ok = [&] {
        int j = 0;
        for (const auto f : m_.vf_range(v)) {
          Vec3 p[3];
          int q = 0;
          for (const auto w : m_.fv_range(f)) p[q++] = m_.point(w);
          if (OpenMesh::dot(tri_cross(p[0], p[1], p[2]), before[j++]) <= 0) return false;
        }
        return true;
      };
      double best = old_min;
      Hit best_hit;
      for (const Vec3& target : {centroid / k, apex / faces}) {
        const Hit hit = closest_in_patch(vertex_patch(v), target, m_.property(hint_, v));
        if (hit.triangle < 0) continue;
        m_.set_point(v, hit.point);
        const double now = star_min_angle(v);
        if (now > best + 1e-9 && star_ok()) best = now, best_hit = hit;
        m_.set_point(v, old);
      }
      if (best_hit.triangle < 0) continue;
      m_.set_point(v, best_hit.point);
      m_.property(hint_, v) = best_hit.triangle;
      if (connectivity_) m_.property(target_, v) = best_hit.sizing;
      ++rep.quality_moves;
      ++changed;
    }
    if (!changed) break;
  }
}

RemeshReport Remesher::run() {
  const auto t0 = std::chrono::steady_clock::now();
  require_compact(m_, "remesh");
  if (m_.n_faces() == 0) throw std::invalid_argument("remesh: the mesh has no faces");
  if (o_.iterations < 0) throw std::invalid_argument("remesh: iterations must be non-negative");
  if (!(o_.edge_length >= 0) || !(o_.error >= 0) || !std::isfinite(o_.edge_length) || !std::isfinite(o_.error))
    throw std::invalid_argument("remesh: the edge length and the error must be non-negative numbers");
  connectivity_ = o_.method == RemeshMethod::Adaptive || o_.method == RemeshMethod::Uniform;
  const int iterations = o_.iterations > 0 ? o_.iterations : (connectivity_ ? 10 : 20);

  RemeshReport rep;
  rep.method = o_.method;
  auto stage = [&](const char* s, int done, int total) {
    if (o_.progress) o_.progress(s, done, total);
  };
  stage("features and sizing", 0, 1);
  prepare();
  rep.sharp_edges = feat_.sharp_edges;
  rep.boundary_edges = feat_.boundary_edges;
  rep.corners = feat_.corners;
  rep.pinned = feat_.pinned;
  if (connectivity_) choose_sizing();
  rep.error = error_;
  rep.min_length = lmin_;
  rep.max_length = lmax_;
  rep.predicted_vertices = predicted_;

  m_.add_property(target_);
  m_.add_property(role_);
  m_.add_property(hint_);
  m_.add_property(feature_);
  m_.add_property(patch_);
  m_.add_property(chain_);
  m_.add_property(seg_);
  m_.add_property(echain_);
  for (const auto v : m_.vertices()) {
    m_.property(target_, v) = ref_sizing_.size() ? ref_sizing_[v.idx()] : 0.0;
    m_.property(role_, v) = static_cast<std::uint8_t>(feat_.role[v.idx()]);
    m_.property(hint_, v) = -1;
  }
  for (const auto e : m_.edges()) {
    m_.property(feature_, e) = feat_.edge[e.idx()];
    m_.property(echain_, e) = -1;
  }
  for (const auto v : m_.vertices()) m_.property(chain_, v) = m_.property(seg_, v) = -1;
  for (std::size_t c = 0; c < feat_.polylines.size(); ++c) {
    const auto& chain = feat_.polylines[c];
    for (std::size_t k = 0; k + 1 < chain.size(); ++k) {
      const HH h = m_.find_halfedge(VH(chain[k]), VH(chain[k + 1]));
      if (h.is_valid()) m_.property(echain_, m_.edge_handle(h)) = static_cast<int>(c);
      for (const int i : {chain[k], chain[k + 1]})
        if (feat_.role[i] == FeatureRole::Slide) {
          m_.property(chain_, VH(i)) = static_cast<int>(c);
          m_.property(seg_, VH(i)) = static_cast<int>(k);
        }
    }
  }
  for (const auto f : m_.faces()) {
    m_.property(patch_, f) = ref_patch_[f.idx()];
    for (const auto v : m_.fv_range(f)) m_.property(hint_, v) = f.idx();
  }

  const double var_input = [&] {
    const Eigen::VectorXd a = vertex_areas(m_);
    return (a.array() - a.mean()).square().sum();
  }();
  if (cancelled()) {
    // Stopped before the first pass: the mesh is the input.
  } else if (!connectivity_) {
    RegularizationReport r;
    relax(o_.method == RemeshMethod::AR ? RegularizationMethod::AR : RegularizationMethod::LF, iterations, &r);
    if (o_.observer) o_.observer("relax", m_);
    rep.iterations = r.iterations;
    rep.converged = r.converged;
    for (std::size_t k = 1; k < r.area_variance.size(); ++k) {
      RemeshIteration h;
      h.vertices = m_.n_vertices();
      h.area_variance = r.area_variance[k];
      rep.history.push_back(h);
    }
  } else {
    const RegularizationMethod method =
        o_.method == RemeshMethod::Adaptive ? RegularizationMethod::AR : RegularizationMethod::LF;
    double var_prev = var_input;
    for (int it = 0; it < iterations; ++it) {
      auto observe = [&](const char* pass) {
        if (o_.observer) o_.observer(pass, m_);
      };
      RemeshIteration h;
      h.splits = split_long_edges();
      observe("split");
      if (cancelled()) break;
      h.collapses = collapse_short_edges();
      observe("collapse");
      if (cancelled()) break;
      h.flips = valence_flips(-1);
      observe("flip");
      if (cancelled()) break;
      RegularizationReport r;
      relax(method, 1, &r);
      update_targets();
      if (o_.method == RemeshMethod::Adaptive && o_.chord_check && (it == 2 || it == 5)) bound_chord_errors();
      observe("relax");
      h.area_variance = r.area_variance.back();
      h.vertices = m_.n_vertices();
      rep.history.push_back(h);
      rep.iterations = it + 1;
      stage(to_string(o_.method), it + 1, iterations);
      if (cancelled()) break;
      const bool unchanged = h.splits + h.collapses + h.flips == 0;
      const double change = std::abs(h.area_variance - var_prev) / std::max(var_prev, 1e-300);
      var_prev = h.area_variance;
      if (unchanged && change < o_.tolerance) {
        rep.converged = true;
        break;
      }
    }
    if (o_.quality_pass && !cancelled()) {
      stage("quality pass", 0, 1);
      quality_pass(rep);
      if (o_.valence_pass) {
        // The quality pass's flips trade valence 6 for angles. Two rounds of valence flips that
        // keep every angle above min(its old value, kValenceGuardDeg), each followed by vertex
        // moves for the faces below the quality angle (valences unchanged), then a last quality
        // pass on the faces below kRepairDeg (valence flips may leave a few just under 25°).
        for (int round = 0; round < 2 && !cancelled(); ++round) {
          rep.valence_flips += valence_flips(kValenceGuardDeg * kPi / 180.0);
          quality_pass(rep, true);
        }
        if (!cancelled()) quality_pass(rep, false, std::min(kRepairDeg, o_.quality_angle_deg));
      }
      if (o_.observer) o_.observer("quality", m_);
    }
  }
  rep.cancelled = cancelled_;
  if (rep.cancelled) rep.converged = false;
  rep.stop = rep.cancelled ? "cancelled" : rep.converged ? "converged" : "iteration cap";
  rep.reverted_vertices = reverted_;
  m_.remove_property(target_);
  m_.remove_property(role_);
  m_.remove_property(hint_);
  m_.remove_property(feature_);
  m_.remove_property(patch_);
  m_.remove_property(chain_);
  m_.remove_property(seg_);
  m_.remove_property(echain_);
  m_.garbage_collection();
  m_.update_normals();
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

}  // namespace

RemeshReport remesh(TriMesh& mesh, const RemeshOptions& options) {
  Remesher r(mesh, options);
  return r.run();
}

}  // namespace fires::geometry
