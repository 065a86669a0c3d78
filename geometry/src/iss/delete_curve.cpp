// Curve delete (§5.1.1; the rules are ours, docs/iss.md "Delete").
#include "fires/geometry/iss/delete_curve.hpp"

#include <algorithm>

#include "network_edit.hpp"

namespace fires::geometry::iss {

DeleteResult delete_curve(const PolylineMesh& mesh, CurveId curve) {
  if (!mesh.has_curve(curve) || mesh.curve_edges(curve).empty())
    throw IssRejection(rules::kNothingSelected, "there is no " + detail::curve_name(curve) + " in the network.");
  DeleteResult r;
  r.mesh = mesh;
  PolylineMesh& m = r.mesh;
  const std::string what = "deleting " + detail::curve_name(curve);
  while (true) {
    const auto es = m.curve_edges(curve);
    if (es.empty()) break;
    const EdgeIndex e = es.front();
    const auto faces = m.edge(e).faces;
    if (faces[0] != kNoIndex && faces[1] != kNoIndex && faces[0] != faces[1]) {
      // Merge the two faces: each loop without e, the second one after the first.
      const FaceIndex f = faces[0], g = faces[1];
      auto without = [&](FaceIndex face) {
        const auto& loop = m.face(face).edges;
        const auto it = std::find_if(loop.begin(), loop.end(), [&](const FaceEdge& fe) { return fe.edge == e; });
        const std::size_t i = static_cast<std::size_t>(it - loop.begin());
        std::vector<FaceEdge> rest;
        for (std::size_t k = 1; k < loop.size(); ++k) rest.push_back(loop[(i + k) % loop.size()]);
        return std::make_pair(rest, it->reversed);
      };
      auto [lf, rf] = without(f);
      auto [lg, rg] = without(g);
      if (rf == rg) {  // both walk e the same way: walk g backwards
        std::reverse(lg.begin(), lg.end());
        for (auto& fe : lg) fe.reversed = !fe.reversed;
      }
      std::vector<FaceEdge> merged = lf;
      merged.insert(merged.end(), lg.begin(), lg.end());
      m.remove_face(g);
      m.set_face_edges(g < f ? f - 1 : f, std::move(merged));
      ++r.faces_merged;
    } else if (faces[0] != kNoIndex && faces[0] == faces[1]) {
      // A slit: the face walks e on both sides.
      const FaceIndex f = faces[0];
      const auto loop = m.face(f).edges;
      std::vector<std::size_t> at;
      for (std::size_t i = 0; i < loop.size(); ++i)
        if (loop[i].edge == e) at.push_back(i);
      std::vector<FaceEdge> x, y;
      for (std::size_t i = at[0] + 1; i < at[1]; ++i) x.push_back(loop[i]);
      for (std::size_t i = at[1] + 1; i < loop.size() + at[0]; ++i) y.push_back(loop[i % loop.size()]);
      if (!x.empty() && !y.empty())
        throw IssRejection(rules::kDelete, what + " would leave face " + std::to_string(f) +
                                               " with two separate borders (a ring), which a polyline mesh face "
                                               "cannot have; delete a curve across the ring first.");
      m.set_face_edges(f, x.empty() ? y : x);
    } else if (faces[0] != kNoIndex) {
      m.remove_face(faces[0]);
      ++r.faces_removed;
    }
    m.remove_edge(e);
    ++r.edges_removed;
  }
  detail::remove_unused(m, rules::kDelete, what);
  for (const auto& f : m.faces())
    if (f.edges.empty()) throw IssRejection(rules::kDelete, what + " would leave an empty face.");
  r.dissolved = detail::dissolve_split_points(m);
  m.prune_curves();
  detail::check_result(m, "curve delete");
  return r;
}

}  // namespace fires::geometry::iss
