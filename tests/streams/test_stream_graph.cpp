// Graph edits of the stream tools: `--replace NODE=replay:FILE.db`, the recorder node that
// `fires launch --record` adds, and validation of a replay node (its interface comes from the
// recording, through `fires replay FILE --describe`).
#include <doctest/doctest.h>

#include <filesystem>

#include "fires/graph_file/graph_file.hpp"
#include "fires/launch/recorder_node.hpp"
#include "fires/msgs/schema.hpp"
#include "fires/recording/recording.hpp"
#include "fires/test/process.hpp"

using namespace fires;
using namespace fires::runtime;
using namespace fires::launch;
namespace fs = std::filesystem;

namespace {
const char* kDemo = R"(
graph: demo
nodes:
  - id: counter
    executable: fires-demo-counter
    params: {rate_hz: 10, count: 5}
    outputs: {out: Counter}
  - id: relay
    executable: fires-demo-relay
    inputs: {in: counter/out}
    outputs: {out: Counter}
  - id: sink
    executable: fires-demo-sink
    inputs: {in: relay/out}
)";

graph_file::GraphSpec demo() {
  graph_file::Diagnostics d;
  auto g = graph_file::parse_graph(kDemo, "demo.yaml", d);
  REQUIRE_MESSAGE(d.ok(), d.format());
  return g;
}

/// A recording holding `topics` (Counter each, a few messages).
void make_recording(const std::string& path, const std::vector<std::string>& topics) {
  recording::AsyncRecordingWriter w(path);
  for (const auto& name : topics) {
    recording::TopicDecl t{name,
                           "fires.msgs.Counter",
                           msgs::schema_hash("fires.msgs.Counter"),
                           msgs::schema_text("fires.msgs.Counter"),
                           name.substr(0, name.find('/')),
                           ""};
    const int id = w.add_topic(t);
    for (std::uint64_t i = 0; i < 3; ++i) {
      auto fbb = std::make_shared<flatbuffers::FlatBufferBuilder>();
      fbb->Finish(msgs::CreateCounter(*fbb, i, i));
      recording::PendingMessage m;
      m.topic = id;
      m.seq = i;
      m.source_ns = m.publish_ns = m.receive_ns = 1'000'000 * static_cast<std::int64_t>(i + 1);
      m.envelope = {fbb->GetBufferPointer(), 4};
      m.payload = {fbb->GetBufferPointer(), fbb->GetSize()};
      m.owner = fbb;
      w.push(std::move(m));
    }
  }
  w.finish();
}
}  // namespace

TEST_CASE("--replace NODE=replay:FILE runs fires replay under the node's id, without its params and inputs") {
  auto g = demo();
  graph_file::Diagnostics d;
  CHECK(graph_file::apply_replace(g, "relay=replay:rec/session.db --rate 2 --loop", d));
  CHECK(d.ok());
  const auto* n = g.find_node("relay");
  CHECK(n->executable == "fires");
  CHECK(n->args == std::vector<std::string>{"replay",
                                            (fs::current_path() / "rec/session.db").lexically_normal().string(),
                                            "--node", "relay", "--rate", "2", "--loop"});
  CHECK(n->inputs.empty());
  CHECK_FALSE((n->params.IsDefined() && n->params.size() > 0));
  CHECK(n->outputs.size() == 1);  // the outputs downstream is wired to stay
  graph_file::Diagnostics no_file, typo;
  CHECK_FALSE(graph_file::apply_replace(g, "relay=replay:", no_file));
  CHECK(no_file.summary() == "--replace 'relay=replay:': expected NODE=replay:FILE.db");
  CHECK_FALSE(graph_file::apply_replace(g, "rela=replay:x.db", typo));
  CHECK(typo.summary().find("did you mean 'relay'") != std::string::npos);
}

TEST_CASE("the recorder node subscribes to every topic (or the chosen ones) so that publishers wait for it") {
  test::TempDir tmp;
  auto g = demo();
  launch::RecorderNodeOptions o;
  o.output = tmp / "all.db";
  REQUIRE(launch::add_recorder_node(g, o).empty());
  const auto* r = g.find_node("fires_record");
  REQUIRE(r);
  CHECK(r->inputs.size() == 2 + 3 * 2);  // two outputs plus every node's _stats and _diag
  CHECK(r->inputs[0].from == "counter/out");
  CHECK(r->inputs[0].name == "t0");
  CHECK(graph_file::subscribers_of(g, "counter", "out") == std::vector<std::string>{"relay/in", "fires_record/t0"});
  CHECK(r->args[0] == "record");
  // Supervised like any node; a restart goes on in the same file.
  CHECK(r->restart_policy == graph_file::RestartPolicy::OnFailure);
  CHECK(r->max_restarts > 0);
  CHECK(std::find(r->args.begin(), r->args.end(), "--append") != r->args.end());
  // The resolved graph (what the nodes load) reads back.
  graph_file::Diagnostics d;
  auto back = graph_file::parse_graph(graph_file::to_yaml(g), "back.yaml", d);
  CHECK_MESSAGE(d.ok(), d.format());

  auto g2 = demo();
  o.topics = {"relay/out"};
  REQUIRE(launch::add_recorder_node(g2, o).empty());
  CHECK(g2.find_node("fires_record")->inputs.size() == 1);
  o.topics = {"relay/outt"};
  CHECK(launch::add_recorder_node(g2, o).find("did you mean 'relay/out'") != std::string::npos);
  test::write_file(tmp / "exists.db", "x");
  o.topics = {};
  o.output = tmp / "exists.db";
  CHECK(launch::add_recorder_node(g2, o).find("already exists") != std::string::npos);
}

TEST_CASE("fires validate checks a replay node against the recording") {
  test::TempDir tmp;
  const std::string db = tmp / "session.db";
  make_recording(db, {"counter/out", "relay/out"});
  test::write_file(tmp / "demo.yaml", kDemo);
  auto r = run_capture({test::bin("fires"), "validate", tmp / "demo.yaml", "--replace", "counter=replay:" + db}, 30);
  CAPTURE(r.err);
  CHECK(r.exit_code() == 0);
  // The recording has no output the graph needs from this node.
  make_recording(tmp / "other.db", {"camera/frame"});
  r = run_capture(
      {test::bin("fires"), "validate", tmp / "demo.yaml", "--replace", "counter=replay:" + (tmp / "other.db")}, 30);
  CHECK(r.exit_code() == 2);
  CHECK(r.err.find("holds no topics of node 'counter' (it has topics of: camera)") != std::string::npos);
  r = run_capture(
      {test::bin("fires"), "validate", tmp / "demo.yaml", "--replace", "counter=replay:" + (tmp / "none.db")}, 30);
  CHECK(r.exit_code() == 2);
  CHECK(r.err.find("none.db: no such file") != std::string::npos);
  // The replay node's interface, as --describe prints it.
  r = run_capture({test::bin("fires"), "replay", db, "--node", "relay", "--describe"}, 10);
  REQUIRE(r.exit_code() == 0);
  const auto iface = NodeInterface::from_json(r.out);
  REQUIRE(iface.outputs().size() == 1);
  CHECK(iface.outputs()[0].name == "out");
  CHECK(iface.outputs()[0].type == "fires.msgs.Counter");
  CHECK(iface.inputs().empty());
}
