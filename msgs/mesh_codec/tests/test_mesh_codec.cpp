// PolylineMesh <-> message: exact round trips through real FlatBuffers bytes (multi-edges,
// reversed face entries, sharpness, generated curves, corners, split curves), and one clear
// error per malformed message.
#include <doctest/doctest.h>

#include <cmath>

#include "fires/geometry/iss/session.hpp"
#include "fires/mesh_codec/polyline_mesh_codec.hpp"

using namespace fires;
using Eigen::Vector3d;
using geometry::CurveInfo;
using geometry::CurveKind;
using geometry::FaceEdge;
using geometry::make_polyline;
using geometry::PolylineMesh;

namespace {

std::vector<Vector3d> arc(double z, double a0, double a1, int n = 12) {
  std::vector<Vector3d> p;
  for (int i = 0; i <= n; ++i) {
    const double a = a0 + (a1 - a0) * i / n;
    p.push_back({std::cos(a), std::sin(a), z + 0.01 * std::sin(3 * a)});
  }
  return p;
}

// A tube of two faces between two rings (parallel edges between the same vertex pairs), one ring
// split once more, a sharp generated curve, a corner vertex.
PolylineMesh tube() {
  PolylineMesh m;
  const auto ring0 = m.new_curve(), ring1 = m.new_curve(CurveInfo{0.25f, CurveKind::kDrawn});
  const auto side = m.new_curve(CurveInfo{1.0f, CurveKind::kGenerated});
  const auto a0 = m.add_vertex({1, 0, 0}), b0 = m.add_vertex({-1, 0, 0});
  const auto a1 = m.add_vertex({1, 0, 1}, true), b1 = m.add_vertex({-1, 0, 1});
  const auto r0a = m.add_edge(a0, b0, make_polyline(arc(0, 0, M_PI)), ring0);
  const auto r0b = m.add_edge(b0, a0, make_polyline(arc(0, M_PI, 2 * M_PI)), ring0);
  const auto r1a = m.add_edge(a1, b1, make_polyline(arc(1, 0, M_PI)), ring1);
  const auto r1b = m.add_edge(b1, a1, make_polyline(arc(1, M_PI, 2 * M_PI)), ring1);
  const auto la = m.add_edge(a0, a1, make_polyline({{1, 0, 0}, {1.1, 0, 0.5}, {1, 0, 1}}), side);
  const auto lb = m.add_edge(b0, b1, make_polyline({{-1, 0, 0}, {-1.1, 0.01, 0.5}, {-1, 0, 1}}), side);
  m.add_face({{r0a, false}, {lb, false}, {r1a, true}, {la, true}});
  m.add_face({{r0b, false}, {la, false}, {r1b, true}, {lb, true}});
  m.split_edge(r1b, {3, 0.37}, m.edge_polyline(r1b).points[3] * 0.63 + m.edge_polyline(r1b).points[4] * 0.37);
  return m;
}

PolylineMesh through_bytes(const PolylineMesh& m, std::uint64_t revision, std::uint64_t* revision_out = nullptr) {
  flatbuffers::FlatBufferBuilder b;
  b.Finish(mesh_codec::build_message(b, m, revision));
  std::vector<std::uint8_t> bytes(b.GetBufferPointer(), b.GetBufferPointer() + b.GetSize());
  REQUIRE(msgs::verify<msgs::PolylineMesh>(bytes.data(), bytes.size()));
  const auto* msg = flatbuffers::GetRoot<msgs::PolylineMesh>(bytes.data());
  if (revision_out) *revision_out = msg->revision();
  return mesh_codec::from_message(*msg);
}

}  // namespace

TEST_CASE("round trip through the message is exact") {
  const PolylineMesh m = tube();
  REQUIRE(m.validate().ok);
  std::uint64_t rev = 0;
  const PolylineMesh back = through_bytes(m, 41, &rev);
  CHECK(rev == 41);
  CHECK(back == m);
  CHECK(back.stats().euler_characteristic == 0);
  // The message's view: curve ids shared by split polylines, float sharpness, network vertices.
  const auto msg = mesh_codec::to_message(m, 1);
  CHECK(msg.network_vertices.size() == m.n_vertices());
  CHECK(msg.curves.size() == m.n_edges());
  std::size_t ring1_pieces = 0;
  for (const auto& c : msg.curves) ring1_pieces += c->id == 2 ? 1 : 0;
  CHECK(ring1_pieces == 3);
  CHECK(msg.curves[4]->sharp);
  CHECK(msg.curves[4]->generated);
  CHECK(msg.curves[2]->sharpness == 0.25f);
  CHECK(msg.corner_vertices[2]);
  CHECK(msg.faces[0]->curves[2] == -3);  // r1a walked backwards
  // Empty mesh.
  CHECK(through_bytes(PolylineMesh{}, 0) == PolylineMesh{});
}

TEST_CASE("malformed messages are one clear error each") {
  auto expect_error = [](const msgs::PolylineMeshT& m, const std::string& text) {
    try {
      mesh_codec::from_message(m);
      FAIL("no error for: " << text);
    } catch (const mesh_codec::CodecError& e) {
      CHECK_MESSAGE(std::string(e.what()).find(text) != std::string::npos, e.what());
    }
  };
  {
    auto m = mesh_codec::to_message(tube(), 1);
    m.curves[0]->vertices.back() = 999999;
    expect_error(m, "names point 999999");
  }
  {
    auto m = mesh_codec::to_message(tube(), 1);
    m.curves[1]->params.pop_back();
    expect_error(m, "parameters for");
  }
  {
    auto m = mesh_codec::to_message(tube(), 1);
    m.curves[1]->sharpness = 0.9f;  // curve 1 has two polylines
    expect_error(m, "disagrees");
  }
  {
    auto m = mesh_codec::to_message(tube(), 1);
    m.faces[0]->curves.pop_back();
    expect_error(m, "invariant 4");
  }
  {
    auto m = mesh_codec::to_message(tube(), 1);
    m.curves[0]->vertices.front() = m.curves[0]->vertices[1];  // starts at an interior point
    expect_error(m, "network vertices");
  }
  {
    auto m = mesh_codec::to_message(tube(), 1);
    m.faces[0]->curves.push_back(77);
    expect_error(m, "names polyline 77");
  }
}

TEST_CASE("sketched networks round-trip exactly: the sphere of three circles, a holed and glued handle") {
  using namespace fires::geometry::iss;
  auto circle = [](Vector3d c, double r, Vector3d a, Vector3d b) {
    std::vector<Vector3d> p;
    for (int i = 0; i <= 400; ++i) {
      const double t = 2 * M_PI * (i % 400) / 400.0 + 0.3;
      p.push_back(c + r * (std::cos(t) * a + std::sin(t) * b));
    }
    return p;
  };
  IssSession s;
  const Vector3d o(0, 0, 0.6), X(1, 0, 0), Y(0, 1, 0), Z(0, 0, 1);
  for (const auto& p : {circle(o, 0.1, X, Y), circle(o, 0.1, X, Z), circle(o, 0.1, Y, Z)})
    REQUIRE(s.apply(InsertOp{CurveInput(p), std::nullopt}).applied);
  REQUIRE(s.apply(SharpnessOp{o + Vector3d(0.1, 0, 0), 1.0}).applied);
  REQUIRE(s.network().n_faces() == 8);
  CHECK(through_bytes(s.network(), 3) == s.network());
  // A hole with generated radials in a square.
  IssSession h;
  std::vector<Vector3d> sq;
  for (const auto& c :
       {Vector3d(0, 0, 0), Vector3d(0.2, 0, 0), Vector3d(0.2, 0.2, 0), Vector3d(0, 0.2, 0), Vector3d(0, 0, 0)})
    sq.push_back(c);
  std::vector<Vector3d> dense;
  for (std::size_t i = 0; i + 1 < sq.size(); ++i)
    for (int k = 0; k < 100; ++k) dense.push_back(sq[i] + (sq[i + 1] - sq[i]) * (k / 100.0));
  dense.push_back(sq.back());
  REQUIRE(h.apply(InsertOp{CurveInput(dense), std::nullopt}).applied);
  REQUIRE(h.apply(HoleOp{CurveInput(circle({0.1, 0.1, 0}, 0.03, X, Y)), std::nullopt}).applied);
  const auto back = through_bytes(h.network(), 9);
  CHECK(back == h.network());
  std::size_t generated = 0;
  for (const auto& [id, info] : back.curves()) generated += info.kind == CurveKind::kGenerated ? 1 : 0;
  CHECK(generated == 4);
}
