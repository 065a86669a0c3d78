// The reconstructor stage without the runtime: Params{} is the node's configuration (V2,
// cc-interp, 2 steps), a rebuild of the Fig. 7.7 sphere network is the sphere with the network's
// revision as source_revision, rebuilds of the same topology reuse V2's analyses, bad networks are
// failed rebuilds with one sentence (never exceptions), and the latest-only worker drops all but
// the newest of the jobs that arrive while it works.
#include <doctest/doctest.h>
#include <poll.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "fires/geometry/reconstruction/example_networks.hpp"
#include "fires/mesh_codec/polyline_mesh_codec.hpp"
#include "fires/reconstructor/latest_only.hpp"
#include "fires/reconstructor/reconstructor.hpp"

using namespace fires;
namespace rc = fires::reconstructor;

namespace {
std::vector<std::string> names(rc::Params p) {
  std::vector<std::string> out;
  p.visit([&](const char* name, auto&, const char* doc) {
    CHECK(std::string(doc).size() > 10);
    out.emplace_back(name);
  });
  return out;
}

double max_radial_error(const geometry::ControlMesh& m, double R) {
  double e = 0;
  for (const auto& p : m.points) e = std::max(e, std::abs(p.norm() - R) / R);
  return e;
}

rc::NetworkMessage message_of(const geometry::PolylineMesh& net, std::uint64_t revision) {
  flatbuffers::FlatBufferBuilder b;
  b.Finish(mesh_codec::build_message(b, net, revision));
  rc::NetworkMessage m;
  m.payload.assign(b.GetBufferPointer(), b.GetBufferPointer() + b.GetSize());
  m.source_ns = 123;
  m.received_ns = 456;
  return m;
}
}  // namespace

TEST_CASE("reconstructor params: names, defaults, validation") {
  CHECK(names({}) == std::vector<std::string>{"method", "subdivision", "steps", "refinement_steps", "curve_distance"});
  const rc::Params p;
  CHECK(p.method == "v2");
  CHECK(p.subdivision == "cc-interp");
  CHECK(p.steps == 2);
  const auto o = p.options();
  CHECK(o.method == geometry::ReconstructionMethod::V2);
  CHECK(o.subdivision.scheme == geometry::SubdivisionScheme::InterpolatingCatmullClark);
  CHECK(o.subdivision.steps == 2);
  CHECK(o.basic_refinement_steps == -1);
  rc::Params h;
  h.method = "v1";
  h.subdivision = "hybrid:1+2";
  CHECK(h.options().subdivision.nuliss_steps == 1);
  CHECK(h.options().subdivision.steps == 2);

  rc::Params bad;
  bad.method = "v3";
  CHECK_THROWS_AS(rc::Reconstructor{bad}, std::invalid_argument);
  bad = {};
  bad.subdivision = "loop";
  CHECK_THROWS_AS(rc::Reconstructor{bad}, std::invalid_argument);
  bad = {};
  bad.steps = -1;
  CHECK_THROWS_WITH_AS(rc::Reconstructor{bad}, doctest::Contains("steps"), std::invalid_argument);
  bad = {};
  bad.refinement_steps = -2;
  CHECK_THROWS_WITH_AS(rc::Reconstructor{bad}, doctest::Contains("refinement_steps"), std::invalid_argument);
}

TEST_CASE("reconstructor stage: the sphere network's surface, revisions, the cache, failures") {
  const double R = 0.05;
  rc::Reconstructor stage(rc::Params{});
  const auto a = stage.rebuild(geometry::sphere_network(R), 7);
  REQUIRE(a.surface);
  CHECK(a.report.ok);
  CHECK(a.report.error.empty());
  CHECK(a.surface->source_revision == 7);
  CHECK(a.surface->revision == 1);
  CHECK(a.report.surface_revision == 1);
  CHECK(a.surface->method == "v2");
  CHECK(a.surface->subdivision == "cc-interp");
  CHECK(a.report.network_faces == 8);
  CHECK(a.report.surface_faces == a.surface->mesh.num_faces());
  CHECK(a.report.surface_faces == 8 * 48 * 16);  // 16n = 48 quads per triangle, ×16 by the 2 steps
  CHECK(a.surface->mean_curvature.size() == a.surface->mesh.points.size());
  CHECK(max_radial_error(a.surface->mesh, R) < 0.005);  // issue 15: the default pipeline within 0.5 % R
  CHECK(a.report.max_curve_distance < 0);               // not measured by default

  // The same topology, a larger sphere: the analyses are reused and the surface follows the network.
  const auto b = stage.rebuild(geometry::sphere_network(1.2 * R), 8);
  REQUIRE(b.surface);
  CHECK(b.surface->revision == 2);
  CHECK(b.report.pattern_reuses > a.report.pattern_reuses);
  CHECK(max_radial_error(b.surface->mesh, 1.2 * R) < 0.005);

  // Curves only (no face yet): an empty surface, so a viewer clears the old one.
  const auto empty = stage.rebuild(geometry::PolylineMesh{}, 9);
  REQUIRE(empty.surface);
  CHECK(empty.report.ok);
  CHECK(empty.surface->mesh.points.empty());
  CHECK(empty.surface->source_revision == 9);

  // Measured curve distance (V1 this time): the drawn circles lie on the surface.
  rc::Params v1;
  v1.method = "v1";
  v1.curve_distance = true;
  rc::Reconstructor s1(v1);
  const auto c = s1.rebuild(geometry::sphere_network(R), 3);
  REQUIRE(c.surface);
  CHECK(c.report.max_curve_distance >= 0);
  CHECK(c.report.max_curve_distance < 0.01 * R);
  CHECK(c.report.mean_curve_distance <= c.report.max_curve_distance);
}

TEST_CASE("reconstructor stage: messages in, encoded surface out, undecodable networks fail with a sentence") {
  rc::Reconstructor stage(rc::Params{});
  const auto net = geometry::sphere_network(0.05);
  const auto enc = stage.rebuild(message_of(net, 42));
  CHECK(enc.report.ok);
  CHECK(enc.source_ns == 123);
  CHECK(enc.received_ns == 456);
  REQUIRE(!enc.surface.empty());
  flatbuffers::Verifier v(enc.surface.data(), enc.surface.size());
  REQUIRE(v.VerifyBuffer<msgs::SurfaceMesh>(nullptr));
  const auto s = mesh_codec::surface_from_message(*flatbuffers::GetRoot<msgs::SurfaceMesh>(enc.surface.data()));
  CHECK(s.source_revision == 42);
  CHECK(s.revision == 1);
  rc::Reconstructor direct(rc::Params{});
  const auto d = direct.rebuild(net, 42);
  REQUIRE(d.surface);
  REQUIRE(s.mesh.points.size() == d.surface->mesh.points.size());
  double diff = 0;
  for (std::size_t i = 0; i < s.mesh.points.size(); ++i)
    diff = std::max(diff, (s.mesh.points[i] - d.surface->mesh.points[i]).norm());
  CHECK(diff == 0);

  // A face walking a polyline that does not exist.
  auto bad = mesh_codec::to_message(net, 43);
  bad.faces[0]->curves[0] = 999;
  flatbuffers::FlatBufferBuilder b;
  b.Finish(msgs::PolylineMesh::Pack(b, &bad));
  rc::NetworkMessage m;
  m.payload.assign(b.GetBufferPointer(), b.GetBufferPointer() + b.GetSize());
  const auto failed = stage.rebuild(m);
  CHECK_FALSE(failed.report.ok);
  CHECK(failed.surface.empty());
  CHECK(failed.report.source_revision == 43);
  CHECK(failed.report.error.find("revision 43 cannot be decoded") != std::string::npos);
  CHECK(stage.surfaces() == 1);

  // The report message carries the totals and the latency.
  flatbuffers::FlatBufferBuilder rb;
  rb.Finish(rc::build_report(rb, enc.report, rc::Totals{10, 7, 1}, 0.25));
  const auto* r = flatbuffers::GetRoot<msgs::ReconstructionReport>(rb.GetBufferPointer());
  CHECK(r->source_revision() == 42);
  CHECK(r->surface_revision() == 1);
  CHECK(r->ok());
  CHECK(r->networks_received() == 10);
  CHECK(r->networks_dropped() == 7);
  CHECK(r->rebuilds_failed() == 1);
  CHECK(r->latency_s() == 0.25);
  CHECK(r->surface_faces() == static_cast<std::uint32_t>(s.mesh.num_faces()));
  CHECK(r->max_curve_distance() < 0);
}

TEST_CASE("latest-only worker: jobs arriving during a rebuild collapse to the newest, counted") {
  std::mutex mu;
  std::condition_variable cv;
  bool release = false, first_started = false;
  rc::LatestOnlyWorker<int, int> w([&](int& job) {
    std::unique_lock lock(mu);
    if (job == 0) {
      first_started = true;
      cv.notify_all();
      cv.wait(lock, [&] { return release; });  // the first job runs until the burst is in
    }
    return 10 * job;
  });
  CHECK(w.idle());
  w.submit(0);
  {
    std::unique_lock lock(mu);
    cv.wait(lock, [&] { return first_started; });
  }
  for (int j = 1; j <= 9; ++j) w.submit(j);
  CHECK_FALSE(w.idle());
  CHECK(w.submitted() == 10);
  CHECK(w.dropped() == 8);  // 1..8 replaced while 0 ran; 9 waits
  {
    std::lock_guard lock(mu);
    release = true;
  }
  cv.notify_all();
  w.wait_done();
  pollfd p{w.notify_fd(), POLLIN, 0};
  CHECK(::poll(&p, 1, 1000) == 1);
  CHECK_FALSE(w.idle());  // results wait for take()
  CHECK(w.take() == std::vector<int>{0, 90});
  CHECK(w.completed() == 2);
  CHECK(w.idle());
  p.revents = 0;
  CHECK(::poll(&p, 1, 0) == 0);  // drained
  CHECK(w.take().empty());

  // Idle again: the next job starts at once and nothing is dropped.
  w.submit(5);
  w.wait_done();
  CHECK(w.take() == std::vector<int>{50});
  CHECK(w.dropped() == 8);
}

TEST_CASE("latest-only worker: destruction discards the pending job and waits for the running one") {
  std::vector<int> ran;
  std::mutex mu;
  std::atomic<bool> started{false};
  {
    rc::LatestOnlyWorker<int, int> w([&](int& job) {
      started = true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      std::lock_guard lock(mu);
      ran.push_back(job);
      return job;
    });
    w.submit(1);
    while (!started) std::this_thread::yield();
    w.submit(2);
  }
  CHECK(ran == std::vector<int>{1});
}
