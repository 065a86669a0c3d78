#include "fires/geometry/reconstruction/sharpness.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

namespace fires::geometry {

double opensubdiv_sharpness(double curve_sharpness) {
  if (!(curve_sharpness >= 0 && curve_sharpness <= 1)) throw std::invalid_argument("curve sharpness must be in [0, 1]");
  return kInfinitelySharp * curve_sharpness;
}

double curve_sharpness_from_opensubdiv(double s) { return std::clamp(s / kInfinitelySharp, 0.0, 1.0); }

const char* to_string(VertexFeature feature) {
  switch (feature) {
    case VertexFeature::Smooth: return "smooth";
    case VertexFeature::Dart: return "dart";
    case VertexFeature::Crease: return "crease";
    case VertexFeature::Corner: return "corner";
  }
  return "?";
}

namespace {

// Each crease edge once (a cage may list an edge twice; the larger sharpness wins).
std::vector<ControlMesh::Crease> unique_creases(const ControlMesh& mesh) {
  std::vector<ControlMesh::Crease> out;
  std::set<std::pair<int, int>> seen;
  std::vector<ControlMesh::Crease> sorted = mesh.creases;
  std::sort(sorted.begin(), sorted.end(), [](const auto& x, const auto& y) { return x.sharpness > y.sharpness; });
  for (const auto& c : sorted)
    if (c.sharpness > 0 && seen.insert(std::minmax(c.a, c.b)).second) out.push_back(c);
  return out;
}

}  // namespace

std::vector<double> vertex_sharpness(const ControlMesh& mesh) {
  std::vector<double> s(mesh.points.size(), 0.0);
  for (const auto& c : unique_creases(mesh)) {
    const double w = curve_sharpness_from_opensubdiv(c.sharpness);
    s.at(c.a) += w;
    s.at(c.b) += w;
  }
  return s;
}

std::vector<VertexFeature> classify_vertices(const ControlMesh& mesh) {
  std::vector<int> count(mesh.points.size(), 0);
  for (const auto& c : unique_creases(mesh)) {
    ++count.at(c.a);
    ++count.at(c.b);
  }
  std::vector<VertexFeature> out(mesh.points.size(), VertexFeature::Smooth);
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = count[i] == 0   ? VertexFeature::Smooth
             : count[i] == 1 ? VertexFeature::Dart
             : count[i] == 2 ? VertexFeature::Crease
                             : VertexFeature::Corner;
  for (const auto& c : mesh.corners)
    if (c.sharpness > 0) out.at(c.vertex) = VertexFeature::Corner;
  return out;
}

}  // namespace fires::geometry
