#include "fires/geometry/reconstruction/example_networks.hpp"

#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <stdexcept>

#include "fires/geometry/reconstruction/catmull_clark.hpp"
#include "fires/geometry/reconstruction/sharpness.hpp"

namespace fires::geometry {

namespace {

using Vec = Eigen::Vector3d;

// Builds a network from vertices, curves given as point lists and faces as vertex loops; each
// face side must match exactly one curve (by its end vertices).
class NetworkBuilder {
 public:
  int vertex(const Vec& p) { return static_cast<int>(mesh_.add_vertex(p)); }
  void curve(int a, int b, std::vector<Vec> points, float sharpness = 0.0f) {
    const CurveId id = mesh_.new_curve({sharpness, CurveKind::kDrawn});
    points.front() = mesh_.vertex(a).position;
    points.back() = mesh_.vertex(b).position;
    const EdgeIndex e = mesh_.add_edge(a, b, make_polyline(std::move(points)), id);
    edges_[std::minmax(a, b)].push_back(e);
  }
  void curve(int a, int b, const std::function<Vec(double)>& at, int samples, float sharpness = 0.0f) {
    std::vector<Vec> pts;
    for (int k = 0; k < samples; ++k) pts.push_back(at(static_cast<double>(k) / (samples - 1)));
    curve(a, b, std::move(pts), sharpness);
  }
  /// With `latest`, a side joined by several curves takes the one added last (else the first).
  void face(const std::vector<int>& loop, bool latest = false) {
    std::vector<FaceEdge> fes;
    for (std::size_t k = 0; k < loop.size(); ++k) {
      const int a = loop[k], b = loop[(k + 1) % loop.size()];
      const auto it = edges_.find(std::minmax(a, b));
      if (it == edges_.end() || it->second.empty())
        throw std::logic_error("example network: no curve between vertices " + std::to_string(a) + " and " +
                               std::to_string(b));
      const EdgeIndex e = latest ? it->second.back() : it->second.front();
      fes.push_back({e, static_cast<int>(mesh_.edge(e).vertices[0]) != a});
    }
    mesh_.add_face(std::move(fes));
  }
  PolylineMesh take() { return std::move(mesh_); }

 private:
  PolylineMesh mesh_;
  std::map<std::pair<int, int>, std::vector<EdgeIndex>> edges_;
};

}  // namespace

PolylineMesh sphere_network(double R, int samples) {
  NetworkBuilder b;
  const Vec axis[6] = {{R, 0, 0}, {-R, 0, 0}, {0, R, 0}, {0, -R, 0}, {0, 0, R}, {0, 0, -R}};
  for (const auto& p : axis) b.vertex(p);
  for (int i = 0; i < 6; ++i)
    for (int j = i + 1; j < 6; ++j) {
      if (j == i + 1 && i % 2 == 0) continue;  // antipodal pair
      const Vec p = axis[i], q = axis[j];
      b.curve(
          i, j, [&](double t) { return (std::cos(t * M_PI / 2) * p + std::sin(t * M_PI / 2) * q).eval(); }, samples);
    }
  const int tri[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (const auto& t : tri) b.face({t[0], t[1], t[2]});
  return b.take();
}

std::vector<std::pair<int, int>> box_top_face_edges() { return {{4, 5}, {5, 7}, {6, 7}, {4, 6}}; }

std::vector<std::pair<int, int>> box_all_edges() {
  std::vector<std::pair<int, int>> out;
  for (int i = 0; i < 8; ++i)
    for (int k = 0; k < 3; ++k)
      if (!(i & (1 << k))) out.push_back({i, i | (1 << k)});
  return out;
}

PolylineMesh box_network(double edge, const std::vector<std::pair<int, int>>& sharp, int samples) {
  NetworkBuilder b;
  const double h = edge / 2;
  std::vector<Vec> p;
  for (int i = 0; i < 8; ++i) p.emplace_back(i & 1 ? h : -h, i & 2 ? h : -h, i & 4 ? h : -h);
  for (const auto& q : p) b.vertex(q);
  for (const auto& [i, j] : box_all_edges()) {
    bool is_sharp = false;
    for (const auto& s : sharp) is_sharp |= std::minmax(s.first, s.second) == std::minmax(i, j);
    b.curve(
        i, j, [&](double t) { return ((1 - t) * p[i] + t * p[j]).eval(); }, samples, is_sharp ? 1.0f : 0.0f);
  }
  b.face({0, 2, 3, 1});
  b.face({4, 5, 7, 6});
  b.face({0, 1, 5, 4});
  b.face({2, 6, 7, 3});
  b.face({0, 4, 6, 2});
  b.face({1, 3, 7, 5});
  return b.take();
}

PolylineMesh cylinder_network(double r, double height, int profiles, int samples) {
  if (profiles < 2) throw std::invalid_argument("cylinder_network: at least two profiles");
  NetworkBuilder b;
  std::vector<int> front, back;  // x = +r and x = −r per profile
  for (int k = 0; k < profiles; ++k) {
    const double z = height * k / (profiles - 1);
    front.push_back(b.vertex({r, 0, z}));
    back.push_back(b.vertex({-r, 0, z}));
  }
  for (int k = 0; k < profiles; ++k) {
    const double z = height * k / (profiles - 1);
    b.curve(
        front[k], back[k], [&](double t) { return Vec(r * std::cos(M_PI * t), r * std::sin(M_PI * t), z); },
        samples);  // y > 0
    b.curve(
        back[k], front[k], [&](double t) { return Vec(-r * std::cos(M_PI * t), -r * std::sin(M_PI * t), z); },
        samples);  // y < 0
  }
  for (int k = 0; k + 1 < profiles; ++k) {
    const double z0 = height * k / (profiles - 1), z1 = height * (k + 1) / (profiles - 1);
    for (double x : {r, -r})
      b.curve(
          x > 0 ? front[k] : back[k], x > 0 ? front[k + 1] : back[k + 1],
          [&](double t) { return Vec(x, 0, (1 - t) * z0 + t * z1); }, samples);
  }
  // Two curves join front[k] and back[k] (the two half circles): faces are added edge by edge.
  PolylineMesh mesh = b.take();
  auto find = [&](int a, int c, bool upper) -> FaceEdge {
    for (std::size_t e = 0; e < mesh.n_edges(); ++e) {
      const auto& ed = mesh.edge(static_cast<EdgeIndex>(e));
      const int v0 = static_cast<int>(ed.vertices[0]), v1 = static_cast<int>(ed.vertices[1]);
      if (!((v0 == a && v1 == c) || (v0 == c && v1 == a))) continue;
      const auto& pts = mesh.edge_polyline(static_cast<EdgeIndex>(e)).points;
      const double y = pts[pts.size() / 2].y();
      if (std::abs(y) > 1e-9 * r && (y > 0) != upper) continue;  // the other half circle
      return {static_cast<EdgeIndex>(e), v0 != a};
    }
    throw std::logic_error("cylinder_network: missing curve");
  };
  for (int k = 0; k + 1 < profiles; ++k) {
    // Side y > 0, outward +y: bottom arc front→back, spine up at −r, top arc back→front, spine down.
    mesh.add_face({find(front[k], back[k], true), find(back[k], back[k + 1], true),
                   find(back[k + 1], front[k + 1], true), find(front[k + 1], front[k], true)});
    // Side y < 0: bottom arc back→front, spine up at +r, top arc front→back, spine down at −r.
    mesh.add_face({find(back[k], front[k], false), find(front[k], front[k + 1], false),
                   find(front[k + 1], back[k + 1], false), find(back[k + 1], back[k], false)});
  }
  return mesh;
}

PolylineMesh handle_network(double s, int samples) {
  NetworkBuilder b;
  const double xs[6] = {-2, -1.3, -0.7, 0.7, 1.3, 2}, ys[4] = {-1, -0.3, 0.3, 1};
  int id[6][4];
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 4; ++j) id[i][j] = b.vertex(Vec(xs[i], ys[j], 0) * s);
  auto line = [&](int i0, int j0, int i1, int j1) {
    const Vec p = Vec(xs[i0], ys[j0], 0) * s, q = Vec(xs[i1], ys[j1], 0) * s;
    b.curve(
        id[i0][j0], id[i1][j1], [&](double t) { return ((1 - t) * p + t * q).eval(); }, samples);
  };
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j + 1 < 4; ++j) line(i, j, i, j + 1);
  for (int i = 0; i + 1 < 6; ++i)
    for (int j = 0; j < 4; ++j) line(i, j, i + 1, j);
  auto is_hole = [](int i, int j) { return j == 1 && (i == 1 || i == 3); };
  for (int i = 0; i + 1 < 6; ++i)
    for (int j = 0; j + 1 < 4; ++j)
      if (!is_hole(i, j)) b.face({id[i][j], id[i + 1][j], id[i + 1][j + 1], id[i][j + 1]});
  // Arches from the left hole's corners (columns 1, 2) over to their mirror images (columns 4, 3).
  for (int i : {1, 2})
    for (int j : {1, 2}) {
      const double radius = std::abs(xs[i]) * s, y = ys[j] * s;
      b.curve(
          id[i][j], id[5 - i][j],
          [&](double t) { return Vec(-radius * std::cos(M_PI * t), y, radius * std::sin(M_PI * t)); }, samples);
    }
  // Tube faces. The disk faces walk the left hole's rim clockwise (seen from +z): p → q below. A
  // tube face walks that edge the other way and the mirrored edge (σ: x → −x) the other way from
  // the disk there, which the mirror makes σp → σq: the face q → p → σp → σq.
  const std::pair<std::pair<int, int>, std::pair<int, int>> rim[4] = {
      {{1, 1}, {1, 2}}, {{1, 2}, {2, 2}}, {{2, 2}, {2, 1}}, {{2, 1}, {1, 1}}};
  for (const auto& [p, q] : rim)
    b.face({id[q.first][q.second], id[p.first][p.second], id[5 - p.first][p.second], id[5 - q.first][q.second]},
           true);  // the inner arches join the same vertices as the straight middle lines
  return b.take();
}

SyntheticNetwork synthetic_network(const ControlMesh& coarse, int levels) {
  CatmullClarkOptions o;
  o.track_edges = true;
  const Refinement r = refine_catmull_clark(coarse, levels, o);
  SyntheticNetwork out;
  out.fine = r.mesh;
  out.coarse = coarse;
  out.levels = levels;
  ControlMesh cage = coarse;
  for (int v = 0; v < coarse.num_vertices(); ++v) cage.points[v] = r.mesh.points[r.vertex_image[v]];
  std::vector<EdgePolyline> polylines;
  const auto edges = control_mesh_edges(coarse);
  for (std::size_t k = 0; k < edges.size(); ++k) {
    EdgePolyline p;
    p.a = edges[k].first;
    p.b = edges[k].second;
    for (int v : r.edge_chains[k]) p.points.emplace_back(r.mesh.points[v][0], r.mesh.points[v][1], r.mesh.points[v][2]);
    polylines.push_back(std::move(p));
  }
  out.network = network_from_cage(cage, polylines);
  return out;
}

PolylineMesh network_from_cage(const ControlMesh& cage, const std::vector<EdgePolyline>& polylines) {
  check_control_mesh(cage, "network cage");
  double size = 0;
  for (const auto& p : cage.points) size = std::max(size, p.norm());
  const double tol = 1e-6 * std::max(size, 1e-12);
  std::map<std::pair<int, int>, double> crease;
  for (const auto& c : cage.creases) crease[std::minmax(c.a, c.b)] = curve_sharpness_from_opensubdiv(c.sharpness);
  std::map<std::pair<int, int>, const EdgePolyline*> given;
  for (const auto& p : polylines) given[std::minmax(p.a, p.b)] = &p;
  NetworkBuilder b;
  for (const auto& p : cage.points) b.vertex(Vec(p[0], p[1], p[2]));
  std::set<std::pair<int, int>> cage_edges;
  for (const auto& [a, c] : control_mesh_edges(cage)) cage_edges.insert({a, c});
  for (const auto& [key, p] : given)
    if (!cage_edges.count(key))
      throw MeshInputError("network: the polyline from vertex " + std::to_string(p->a) + " to vertex " +
                           std::to_string(p->b) + " does not lie on an edge of the control mesh.");
  for (const auto& [a, c] : control_mesh_edges(cage)) {
    const auto it = given.find({a, c});
    const auto cit = crease.find({a, c});
    float sharpness = cit == crease.end() ? 0.0f : static_cast<float>(cit->second);
    const Vec pa(cage.points[a][0], cage.points[a][1], cage.points[a][2]);
    const Vec pc(cage.points[c][0], cage.points[c][1], cage.points[c][2]);
    if (it == given.end()) {
      b.curve(a, c, {pa, pc}, sharpness);
      continue;
    }
    const EdgePolyline& p = *it->second;
    if (p.points.size() < 2)
      throw MeshInputError("network: the polyline of edge " + std::to_string(a) + "-" + std::to_string(c) +
                           " has fewer than two points.");
    std::vector<Vec> pts = p.points;
    if (p.a != a) std::reverse(pts.begin(), pts.end());
    if ((pts.front() - pa).norm() > tol || (pts.back() - pc).norm() > tol)
      throw MeshInputError("network: the polyline of edge " + std::to_string(a) + "-" + std::to_string(c) +
                           " does not start and end at the edge's vertices.");
    if (p.sharpness >= 0) sharpness = p.sharpness;
    b.curve(a, c, std::move(pts), sharpness);
  }
  for (int f = 0; f < cage.num_faces(); ++f) {
    const auto loop = cage.face(f);
    b.face(std::vector<int>(loop.begin(), loop.end()));
  }
  return b.take();
}

}  // namespace fires::geometry
