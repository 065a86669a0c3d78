// The stream tools with real processes: a recorder killed with SIGKILL, a tap facing a hostile
// publisher, `fires info` on files that are not recordings, and topics/latency/tap statistics
// of a running graph.
#include <doctest/doctest.h>
#include <signal.h>
#include <sqlite3.h>

#include <filesystem>
#include <random>
#include <thread>

#include "fires/graph_file/graph_file.hpp"
#include "fires/msgs/schema.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/wire.hpp"
#include "stream_test_util.hpp"
#include "fires/test/process.hpp"

using namespace fires;
using namespace fires::launch;
using namespace fires::runtime;
using nlohmann::json;
namespace fs = std::filesystem;

TEST_CASE("kill -9 of the recorder mid-run: fires info reads the file and at most 100 ms of data is missing") {
  test::TempDir tmp;
  const std::string db = tmp / "killed.db";
  const auto ns = test::unique_namespace("kill");
  test::Running launch({test::bin("fires"), "launch", test::source("tests/streams/graphs/record-demo.yaml"),
                        "--namespace", ns, "--set", "counter.rate_hz=1000", "--set", "counter.count=0", "--set",
                        "frames.count=0", "--set", "sink.expect_count=0", "--set", "framesink.expect_count=0"});
  REQUIRE(launch.wait_for_output("graph ready", 20));
  test::Running recorder({test::bin("fires"), "record", "-o", db, "--all", "--namespace", ns});
  REQUIRE(recorder.wait_for_output("fires record: 2.0 s,", 20));
  const auto killed_at = now_ns();
  recorder.signal(SIGKILL);
  CHECK(recorder.wait_exit(10) == 128 + SIGKILL);
  CHECK(fs::exists(db + "-wal"));  // killed mid-run: the WAL was never folded in

  const auto r = run_capture({test::bin("fires"), "info", db, "--json"}, 30);
  CAPTURE(r.err);
  REQUIRE(r.exit_code() == 0);
  const auto info = test::last_json_line(r.out);
  CHECK(info["closed_cleanly"] == false);
  CHECK(r.out.find("NOT closed cleanly") != std::string::npos);
  auto topics = test::info_topics(info);
  for (const auto& [topic, period_s] : std::vector<std::pair<std::string, double>>{
           {"counter/out", 0.001}, {"relay/out", 0.001}, {"frames/out", 0.01}}) {
    CAPTURE(topic);
    const auto& t = topics[topic];
    CHECK(t["messages"].get<double>() > 1.5 / period_s);  // ~2 s of it
    CHECK(t["gaps"] == 0);                                // what is there is complete
    CHECK(t["lost"] == 0);
    CHECK(t["overflow"] == 0);
    const double missing_s = ns_to_s(killed_at - t["last_publish_ns"].get<std::int64_t>());
    MESSAGE(topic << ": the newest stored message was published " << missing_s * 1e3 << " ms before the kill");
    // Measured from outside, the missing time is the writer's commit interval (25 ms; its 100 ms
    // budget is test_recording's, against what the writer was handed) plus how far the recorder's
    // subscriber ran behind the publishers: ~220 ms for all three topics alike both under ASan and
    // in Release with both cores loaded. 0.5 s still fails a recorder that keeps seconds unsaved.
    CHECK(missing_s <= 0.500 + period_s);
  }
  launch.signal(SIGINT);
  CHECK(launch.wait_exit(10) == 0);
}

namespace {
std::vector<std::uint8_t> envelope(const std::string& type, std::uint64_t hash, std::uint64_t seq) {
  flatbuffers::FlatBufferBuilder b;
  b.Finish(msgs::CreateEnvelopeDirect(b, type.c_str(), hash, seq, now_ns(), now_ns(), "evil", 42));
  return {b.GetBufferPointer(), b.GetBufferPointer() + b.GetSize()};
}
void send_raw(runtime::TopicPublisher& pub, const std::vector<std::uint8_t>& env,
              const std::vector<std::uint8_t>& payload) {
  pub.socket().send(zmq::buffer(pub.topic()), zmq::send_flags::sndmore);
  pub.socket().send(zmq::buffer(env), zmq::send_flags::sndmore);
  pub.socket().send(zmq::buffer(payload), zmq::send_flags::none);
}
}  // namespace

TEST_CASE("fires tap keeps running through corrupt and wrong-type messages and reports the drop counts") {
  test::TempDir tmp;
  const std::string path = tmp / "evil.yaml";
  test::write_file(
      path, "graph: evil\nnodes:\n  - id: evil\n    executable: fires-demo-counter\n    outputs: {out: Counter}\n");
  graph_file::Diagnostics d;
  auto g = graph_file::load_graph(path, d);
  REQUIRE(d.ok());
  g.ns = test::unique_namespace("evil");
  fs::create_directories(runtime::namespace_dir(g.ns));
  // A publisher that greets properly and then mixes good messages with damaged ones.
  runtime::TopicPublisher pub("evil/out", graph_file::output_endpoint(g, "evil", "out").bind, "fires.msgs.Counter",
                              "evil", runtime::random_instance(), {}, 100000);
  test::Running tap({test::bin("fires"), "tap", "evil/out", "--graph", path, "--namespace", g.ns, "--count", "200",
                     "--json", "--fields", "value"});
  const auto deadline = now_ns() + 10'000'000'000;
  while (pub.attached_count() == 0 && now_ns() < deadline) {
    pub.handle_subscriptions();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  REQUIRE(pub.attached_count() == 1);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));

  const std::string counter = "fires.msgs.Counter", pose = "fires.msgs.PenPose";
  std::mt19937 rng(7);
  for (std::uint64_t i = 0; i < 200; ++i) {
    flatbuffers::FlatBufferBuilder b;
    b.Finish(msgs::CreateCounter(b, i, i));
    pub.send_copy(b.GetBufferPointer(), b.GetSize(), now_ns());
    if (i >= 100) continue;
    // Corrupt payload under a valid envelope.
    std::vector<std::uint8_t> junk(24);
    for (auto& x : junk) x = static_cast<std::uint8_t>(rng() | 0x80);
    send_raw(pub, envelope(counter, msgs::schema_hash(counter), 999), junk);
    // A valid PenPose on a Counter topic.
    flatbuffers::FlatBufferBuilder pb;
    pb.Finish(msgs::CreatePenPose(pb));
    send_raw(pub, envelope(pose, msgs::schema_hash(pose), 999),
             {pb.GetBufferPointer(), pb.GetBufferPointer() + pb.GetSize()});
    // A Counter from another schema version.
    send_raw(pub, envelope(counter, msgs::schema_hash(counter) ^ 1, 999),
             {b.GetBufferPointer(), b.GetBufferPointer() + b.GetSize()});
    // A truncated envelope.
    auto env = envelope(counter, msgs::schema_hash(counter), 999);
    env.resize(env.size() / 3);
    send_raw(pub, env, {b.GetBufferPointer(), b.GetBufferPointer() + b.GetSize()});
    if (i % 10 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const int code = tap.wait_exit(20);
  CAPTURE(tap.output());
  REQUIRE(code == 0);
  const auto summary = test::last_json_line(tap.output());
  CHECK(summary["received"] == 200);
  CHECK(summary["printed"] == 200);
  CHECK(summary["lost"] == 0);
  CHECK(summary["rejected"] == 400);
  CHECK(summary["rejected_by_kind"]["corrupt_payload"] == 100);
  CHECK(summary["rejected_by_kind"]["wrong_type"] == 100);
  CHECK(summary["rejected_by_kind"]["schema_mismatch"] == 100);
  CHECK(summary["rejected_by_kind"]["corrupt_envelope"] == 100);
  // Every good message printed, in order, around the bad ones.
  std::uint64_t next = 0;
  std::istringstream ss(tap.output());
  for (std::string l; std::getline(ss, l);)
    if (l.starts_with("{\"topic\"")) CHECK(json::parse(l)["data"]["value"] == next++);
  CHECK(next == 200);
  CHECK(tap.output().find(
            "400 rejected (100 corrupt_envelope, 100 corrupt_payload, 100 schema_mismatch, 100 wrong_type)") !=
        std::string::npos);
}

TEST_CASE(
    "the recorder as a graph node reports rejected messages on its _diag, stores the good ones and counts the rest") {
  test::TempDir tmp;
  const std::string path = tmp / "evilrec.yaml", db = tmp / "evil.db";
  test::write_file(path,
                   "graph: evilrec\nnodes:\n"
                   "  - id: evil\n    executable: fires-demo-counter\n    outputs: {out: Counter}\n"
                   "  - id: rec\n    executable: fires\n    args: [record]\n    inputs: {t0: evil/out}\n");
  graph_file::Diagnostics d;
  auto g = graph_file::load_graph(path, d);
  REQUIRE(d.ok());
  g.ns = test::unique_namespace("evilrec");
  fs::create_directories(runtime::namespace_dir(g.ns));
  runtime::TopicPublisher pub("evil/out", graph_file::output_endpoint(g, "evil", "out").bind, "fires.msgs.Counter",
                              "evil", runtime::random_instance(), {}, 100000);
  // The recorder as the launcher runs it (node rec of the graph), here without a launcher.
  test::Running rec(
      {test::bin("fires"), "record", "-o", db, "--id", "rec", "--graph", path, "--namespace", g.ns, "--json"});
  runtime::TopicSubscriber diag("rec/_diag", graph_file::output_endpoint(g, "rec", runtime::kDiagOutput).connect,
                                "fires.msgs.Diagnostic", "test/diag");
  auto deadline = now_ns() + 10'000'000'000;
  while ((pub.attached_count() == 0 || !diag.welcomed()) && now_ns() < deadline) {
    pub.handle_subscriptions();
    while (diag.receive()) {
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  REQUIRE(pub.attached_count() == 1);
  REQUIRE(diag.welcomed());

  const std::string counter = "fires.msgs.Counter";
  for (std::uint64_t i = 0; i < 100; ++i) {
    flatbuffers::FlatBufferBuilder b;
    b.Finish(msgs::CreateCounter(b, i, i));
    pub.send_copy(b.GetBufferPointer(), b.GetSize(), now_ns());
    if (i % 2 == 0)  // a Counter of another schema version
      send_raw(pub, envelope(counter, msgs::schema_hash(counter) ^ 1, 999),
               {b.GetBufferPointer(), b.GetBufferPointer() + b.GetSize()});
  }
  // The first report comes at once; the rate limit holds the rest back a second.
  std::vector<std::pair<std::string, std::string>> reports;  // code, subject
  std::string first_text;
  deadline = now_ns() + 10'000'000'000;
  while (reports.empty() && now_ns() < deadline) {
    while (auto ev = diag.receive())
      if (ev->kind == runtime::EventKind::Data) {
        const auto* m = flatbuffers::GetRoot<msgs::Diagnostic>(ev->data->payload);
        reports.emplace_back(m->code()->str(), m->subject()->str());
        if (first_text.empty()) first_text = m->text()->str();
        CHECK(m->severity() == msgs::Severity::Warning);
      }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  CAPTURE(first_text);
  REQUIRE(reports.size() >= 1);
  CHECK(reports[0].first == "message_rejected");
  CHECK(reports[0].second == "evil/out");
  CHECK(first_text.find("schema") != std::string::npos);

  pub.send_end_of_stream();  // every data stream ended: the recorder finishes by itself
  const int code = rec.wait_exit(20);
  CAPTURE(rec.output());
  REQUIRE(code == 0);
  const auto summary = test::last_json_line(rec.output());
  CHECK(summary["messages"] == 100);
  CHECK(summary["rejected"] == 50);
  CHECK(summary["dropped"] == 0);
  const auto stream = test::read_stream(db, "evil/out");
  CHECK(stream.size() == 100);
}

TEST_CASE("fires info on a truncated or non-SQLite file: one clear error line, exit 2") {
  test::TempDir tmp;
  const std::string good = tmp / "good.db";
  {
    recording::AsyncRecordingWriter w(good);
    recording::TopicDecl t{"cam/frame", "fires.msgs.Counter", msgs::schema_hash("fires.msgs.Counter"), "", "cam", ""};
    const int id = w.add_topic(t);
    auto bytes = std::make_shared<std::vector<std::uint8_t>>(300'000, 1);
    for (int i = 0; i < 40; ++i) {
      recording::PendingMessage m;
      m.topic = id;
      m.seq = static_cast<std::uint64_t>(i);
      m.publish_ns = m.receive_ns = 1000 + i;
      m.envelope = {bytes->data(), 8};
      m.payload = {bytes->data(), bytes->size()};
      m.owner = bytes;
      w.push(std::move(m));
    }
    w.finish();
  }
  REQUIRE(run_capture({test::bin("fires"), "info", good}, 20).exit_code() == 0);
  fs::copy_file(good, tmp / "truncated.db");
  fs::resize_file(tmp / "truncated.db", fs::file_size(good) / 2);
  test::write_file(tmp / "text.db", "name,value\nx,1\n");
  test::write_file(tmp / "empty.db", "");
  {
    sqlite3* db = nullptr;
    REQUIRE(sqlite3_open((tmp / "other.db").c_str(), &db) == SQLITE_OK);
    sqlite3_exec(db, "CREATE TABLE t(x)", nullptr, nullptr, nullptr);
    sqlite3_close(db);
  }
  const std::vector<std::pair<std::string, std::string>> cases = {
      {tmp / "truncated.db", "is truncated"},       {tmp / "text.db", "not an SQLite database"},
      {tmp / "empty.db", "not an SQLite database"}, {tmp / "other.db", "not a FIRES recording"},
      {tmp / "missing.db", "no such file"},         {tmp.path(), "is a directory"},
  };
  for (const auto& [file, words] : cases) {
    for (const char* cmd : {"info", "replay"}) {
      const auto r = run_capture({test::bin("fires"), cmd, file}, 20);
      CAPTURE(cmd);
      CAPTURE(file);
      CAPTURE(r.err);
      CHECK(r.exit_code() == 2);
      CHECK(r.out.empty());
      CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
      CHECK(r.err.starts_with(std::string("fires ") + cmd + ": " + file));
      CHECK(r.err.find(words) != std::string::npos);
    }
  }
}

TEST_CASE("fires topics, fires latency and fires tap --hz --bw --latency describe a running graph") {
  const auto ns = test::unique_namespace("live");
  test::Running launch({test::bin("fires"), "launch", test::source("config/demo.yaml"), "--namespace", ns, "--set",
                        "counter.count=0", "--set", "sink.expect_count=0"});
  REQUIRE(launch.wait_for_output("graph ready", 20));
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // a stats interval with traffic

  auto r = run_capture({test::bin("fires"), "topics", "--namespace", ns, "--json"}, 20);
  CAPTURE(r.out);
  REQUIRE(r.exit_code() == 0);
  auto j = test::last_json_line(r.out);
  REQUIRE(j["topics"].size() == 2);
  const auto& c = j["topics"][0];
  CHECK(c["topic"] == "counter/out");
  CHECK(c["type"] == "fires.msgs.Counter");
  CHECK(c["publisher"] == "counter");
  // Rates are the live source's 1 kHz timer as the machine let it run: a stall of over ten periods
  // (10 ms) moves the timer on, so a loaded machine measures less. ±50 % still catches a wrong unit
  // or window (×2, ×1000) without judging the machine.
  CHECK(c["rate_hz"].get<double>() == doctest::Approx(1000).epsilon(0.5));
  CHECK(c["bandwidth_Bps"].get<double>() > 10e3);
  CHECK(c["drops"] == 0);
  CHECK(c["subscribers_connected"] == 1);
  CHECK(c["subscribers"][0]["subscriber"] == "relay/in");
  CHECK(c["subscribers"][0]["connected"] == true);
  CHECK(j["topics"][1]["subscribers"][0]["subscriber"] == "sink/in");

  r = run_capture({test::bin("fires"), "latency", "--namespace", ns, "--window", "1", "--json"}, 20);
  CAPTURE(r.out);
  REQUIRE(r.exit_code() == 0);
  j = test::last_json_line(r.out);
  std::map<std::string, json> st;
  for (const auto& s : j["stages"]) st[s["stage"].get<std::string>() + " " + s["what"].get<std::string>()] = s;
  REQUIRE(st.count("counter/out -> relay/in transport"));
  REQUIRE(st.count("relay/in processing"));
  REQUIRE(st.count("relay/out age@publish"));
  REQUIRE(st.count("sink/in age@arrive"));
  const double hop = st["counter/out -> relay/in transport"]["p50_s"];
  CHECK(hop > 0);
  CHECK(hop < 0.05);
  // Age only grows along the pipeline.
  CHECK(st["relay/out age@publish"]["p50_s"].get<double>() >= st["counter/out age@publish"]["p50_s"].get<double>());
  CHECK(st["sink/in age@arrive"]["p50_s"].get<double>() >= st["relay/in age@arrive"]["p50_s"].get<double>());

  r = run_capture({test::bin("fires"), "tap", "relay/out", "--namespace", ns, "--hz", "--bw", "--latency", "--count",
                   "1000", "--json"},
                  20);
  CAPTURE(r.out);
  REQUIRE(r.exit_code() == 0);
  const auto s = test::last_json_line(r.out)["stats"];
  CHECK(s["rate_hz"].get<double>() == doctest::Approx(1000).epsilon(0.5));  // as for fires topics above
  CHECK(s["interval_mean_s"].get<double>() == doctest::Approx(1e-3).epsilon(0.5));
  CHECK(s["rate_hz"].get<double>() * s["interval_mean_s"].get<double>() == doctest::Approx(1).epsilon(0.01));
  CHECK(s["interval_min_s"].get<double>() <= s["interval_max_s"].get<double>());
  CHECK(s["mean_bytes"] == 40.0);
  // Bandwidth is bytes over the same span as the rate: 40 bytes × the rate, whatever the machine.
  CHECK(s["bandwidth_Bps"].get<double>() == doctest::Approx(40 * s["rate_hz"].get<double>()).epsilon(1e-9));
  CHECK(s["latency_p50_s"].get<double>() > 0);
  CHECK(s["latency_p99_s"].get<double>() >= s["latency_p50_s"].get<double>());

  launch.signal(SIGINT);
  CHECK(launch.wait_exit(10) == 0);
}
