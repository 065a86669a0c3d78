// SurfaceMesh messages of reconstructed surfaces: a round trip through FlatBuffers keeps the
// faces (quads), positions, curvature and sharp edges; malformed messages are refused.
#include <doctest/doctest.h>

#include "fires/geometry/reconstruction/example_networks.hpp"
#include "fires/geometry/reconstruction/reconstruct.hpp"
#include "fires/mesh_codec/surface_mesh_codec.hpp"

using namespace fires;
using namespace fires::geometry;

TEST_CASE("a reconstructed surface survives the SurfaceMesh message") {
  ReconstructionOptions o;
  o.subdivision.steps = 1;
  const Reconstruction r = reconstruct(box_network(0.1, box_top_face_edges(), 9), o);
  mesh_codec::Surface in;
  in.mesh = r.surface;
  in.mean_curvature = r.mean_curvature;
  in.revision = 7;
  in.source_revision = 42;
  in.method = "v2";
  in.subdivision = to_string(o.subdivision);
  flatbuffers::FlatBufferBuilder builder;
  builder.Finish(mesh_codec::build_message(builder, in));
  flatbuffers::Verifier verifier(builder.GetBufferPointer(), builder.GetSize());
  REQUIRE(verifier.VerifyBuffer<msgs::SurfaceMesh>(nullptr));
  const auto* msg = flatbuffers::GetRoot<msgs::SurfaceMesh>(builder.GetBufferPointer());
  CHECK(msg->quads()->size() == 4u * r.surface.num_faces());
  CHECK(msg->triangles()->size() == 6u * r.surface.num_faces());
  CHECK(msg->normals()->size() == r.surface.points.size());
  const mesh_codec::Surface out = mesh_codec::surface_from_message(*msg);
  CHECK(out.revision == 7);
  CHECK(out.source_revision == 42);
  CHECK(out.method == "v2");
  CHECK(out.subdivision == "cc-interp");
  CHECK(out.mesh.points == in.mesh.points);
  CHECK(out.mesh.face_vertices == in.mesh.face_vertices);
  REQUIRE(out.mean_curvature.size() == in.mean_curvature.size());
  for (std::size_t i = 0; i < out.mean_curvature.size(); ++i)
    CHECK(out.mean_curvature[i] == doctest::Approx(in.mean_curvature[i]).epsilon(1e-6));
  CHECK(out.mesh.creases.size() == in.mesh.creases.size());
  CHECK(!out.mesh.creases.empty());
  // The unit normal of the top face's middle vertex points up.
  for (std::size_t i = 0; i < out.mesh.points.size(); ++i)
    if (std::abs(out.mesh.points[i][0]) < 1e-12 && std::abs(out.mesh.points[i][1]) < 1e-12 && out.mesh.points[i][2] > 0)
      CHECK(msg->normals()->Get(i)->z() == doctest::Approx(1.0));
}

TEST_CASE("malformed SurfaceMesh messages are refused with one sentence") {
  msgs::SurfaceMeshT m;
  m.vertices = {msgs::Vec3(0, 0, 0), msgs::Vec3(1, 0, 0), msgs::Vec3(0, 1, 0)};
  m.triangles = {0, 1, 2};
  CHECK(mesh_codec::surface_from_message(m).mesh.num_faces() == 1);
  m.triangles = {0, 1, 5};
  CHECK_THROWS_WITH_AS(mesh_codec::surface_from_message(m), doctest::Contains("out of range"), mesh_codec::CodecError);
  m.triangles = {0, 1};
  CHECK_THROWS_AS(mesh_codec::surface_from_message(m), mesh_codec::CodecError);
  m.triangles = {0, 1, 2};
  m.quality = {1.0f};
  CHECK_THROWS_WITH_AS(mesh_codec::surface_from_message(m), doctest::Contains("quality"), mesh_codec::CodecError);
  m.quality.clear();
  m.sharp_edges = {0};
  CHECK_THROWS_AS(mesh_codec::surface_from_message(m), mesh_codec::CodecError);
}
