// `fires replay FILE.db`: publishes a recording again with its original timing.
//
// Two ways to run:
//  - as a node of a graph, in place of a node whose outputs were recorded:
//      fires launch GRAPH --replace camera_left=replay:FILE.db        (or, in a graph file,
//      executable: fires, args: [replay, FILE.db, --node, camera_left])
//    It is a real runtime node: same id, same outputs and types, the greeting/readiness
//    protocol, origin = the node id, so downstream nodes cannot tell it from the live node.
//  - standalone: `fires replay FILE.db` launches a graph of such nodes (one per recorded node)
//    in namespace "replay", so `fires tap`, `fires topics` and `fires record` find them.
//
// Timing (docs/architecture.md §4): the message published at p in the recording goes out at
//   T0 + (p − origin) / rate, and its source_ns s becomes T0 + (s − origin) / rate,
// where origin is the recording's first publish time (+ --start) and T0 the replay's start: one
// offset for every stamp (and every replay process of the same file), so latencies downstream
// stay meaningful and messages that shared a capture time still share it. The instants inside the
// payload (every `_ns` field, fires/msgs/instants.hpp) are moved the same way, so a replayed
// message is the recorded one on the replay's clock.
#include <malloc.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "fires/graph_file/graph_file.hpp"
#include "fires/graph_file/run_node.hpp"
#include "fires/launch/launcher.hpp"
#include "fires/msgs/instants.hpp"
#include "fires/msgs/schema.hpp"
#include "fires/recording/recording.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/endpoints.hpp"
#include "fires/runtime/node.hpp"
#include "fires/runtime/stats.hpp"

namespace fs = std::filesystem;

namespace fires::cli {

using runtime::Node;
using runtime::NodeInterface;
using runtime::RawOutput;
namespace {

constexpr const char* kHelp =
    R"(fires replay — publishes a recording again, with its original timing (scaled by --rate).

Usage: fires replay FILE.db [--rate R] [--loop] [--topics T,...] [--start S] [--end S]
                            [--delay S] [--namespace NS] [--duration S] [--json]
       fires launch GRAPH --replace NODE=replay:FILE.db [--rate R ...]   (in place of a node)

Standalone, it runs one replay node per recorded node, each publishing that node's recorded
topics under its id (namespace "replay" by default), so `fires tap NODE/OUTPUT` and any graph
wired to those topics see them as if live. In place of a node (--replace, or a graph entry
`executable: fires, args: [replay, FILE.db, --node NODE]`) it is that node: same outputs and
types, same greeting and readiness protocol, origin = the node id.

Options:
  --node ID      the recorded node to replay (default: the only one in the recording)
  --rate R       speed factor (2 = twice as fast); default 1
  --loop         start over at the end (timestamps keep increasing)
  --topics T,..  only these topics (NODE/OUTPUT, or OUTPUT with --node)
  --start S      skip the first S seconds of the recording
  --end S        stop at S seconds into the recording
  --delay S      wait S seconds after the start before the first message
  --namespace NS standalone: namespace of the replay graph (default "replay")
  --duration S   standalone: stop after S seconds
  --json         standalone: JSON summary as the last stdout line
Timestamps: publish times follow the recording; source_ns is shifted by the same offset (and
scaled by 1/R), so now − source_ns downstream measures what it measured live.
)";

struct Options {
  std::string file, node, ns = "replay";
  double rate = 1, start = 0, end = 0, delay = 0, duration = 0;
  bool loop = false, json = false, end_set = false;
  std::vector<std::string> topics;
  std::vector<std::string> runtime_args;  // forwarded to the node runtime
  bool node_mode = false, describe = false;
};

struct Usage : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

double number(const std::string& opt, const std::string& v) {
  try {
    std::size_t used = 0;
    const double x = std::stod(v, &used);
    if (used != v.size()) throw std::invalid_argument(v);
    return x;
  } catch (const std::exception&) {
    throw Usage(opt + " needs a number, got '" + v + "'");
  }
}

Options parse_options(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw Usage(a + " needs a value");
      return argv[++i];
    };
    if (a == "--node") {
      o.node = value();
    } else if (a == "--rate") {
      o.rate = number(a, value());
      if (!(o.rate > 0 && o.rate <= 1000)) throw Usage("--rate must be in (0, 1000]");
    } else if (a == "--loop") {
      o.loop = true;
    } else if (a == "--topics") {
      std::stringstream ss(value());
      for (std::string t; std::getline(ss, t, ',');)
        if (!t.empty()) o.topics.push_back(t);
    } else if (a == "--start") {
      o.start = number(a, value());
      if (o.start < 0) throw Usage("--start must be >= 0");
    } else if (a == "--end") {
      o.end = number(a, value());
      o.end_set = true;
    } else if (a == "--delay") {
      o.delay = number(a, value());
      if (o.delay < 0) throw Usage("--delay must be >= 0");
    } else if (a == "--duration") {
      o.duration = number(a, value());
    } else if (a == "--namespace") {
      // Standalone: the replay graph's namespace; as a node: the runtime's (set by the launcher).
      o.ns = value();
      o.runtime_args.insert(o.runtime_args.end(), {a, o.ns});
    } else if (a == "--json") {
      o.json = true;
    } else if (a == "--describe") {
      o.describe = true;
      o.runtime_args.push_back(a);
    } else if (a == "--graph" || a == "--id" || a == "--control" || a == "--log-level" || a == "--set") {
      o.node_mode |= a == "--graph";
      o.runtime_args.insert(o.runtime_args.end(), {a, value()});
    } else if (!a.empty() && a[0] == '-') {
      throw Usage("unknown option '" + a + "'");
    } else if (o.file.empty()) {
      o.file = a;
    } else {
      throw Usage("unexpected argument '" + a + "' (one recording at a time)");
    }
  }
  if (o.file.empty()) throw Usage("name the recording to replay (FILE.db)");
  if (o.end_set && o.end <= o.start) throw Usage("--end must be after --start");
  return o;
}

std::string node_of(const std::string& topic) { return topic.substr(0, topic.find('/')); }
std::string output_of(const std::string& topic) { return topic.substr(topic.find('/') + 1); }
bool internal(const std::string& topic) {
  const auto out = output_of(topic);
  return out == runtime::kStatsOutput || out == runtime::kDiagOutput;
}

/// Nodes with data topics in the recording, and their topics.
std::map<std::string, std::vector<const recording::TopicRow*>> nodes_in(const recording::RecordingReader& r) {
  std::map<std::string, std::vector<const recording::TopicRow*>> out;
  for (const auto& t : r.topics())
    if (!internal(t.decl.name)) out[node_of(t.decl.name)].push_back(&t);
  return out;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s;
}

/// The topics of `node` to replay, checked against this build's schemas. Throws Usage.
std::vector<const recording::TopicRow*> select_topics(const recording::RecordingReader& r, const Options& o,
                                                      std::string& node) {
  const auto nodes = nodes_in(r);
  std::vector<std::string> names;
  for (const auto& [n, ts] : nodes) names.push_back(n);
  if (nodes.empty()) throw Usage(r.path() + " holds no data topics to replay");
  if (node.empty()) {
    if (nodes.size() > 1)
      throw Usage(r.path() + " holds topics of several nodes (" + join(names) + "); pass --node NODE");
    node = nodes.begin()->first;
  }
  const auto it = nodes.find(node);
  if (it == nodes.end())
    throw Usage(r.path() + " holds no topics of node '" + node + "' (it has topics of: " + join(names) + ")");
  std::vector<const recording::TopicRow*> out;
  for (const auto* t : it->second) {
    if (!o.topics.empty()) {
      const bool wanted = std::any_of(o.topics.begin(), o.topics.end(), [&](const std::string& w) {
        return w == t->decl.name || w == output_of(t->decl.name);
      });
      if (!wanted) continue;
    }
    const auto local = msgs::schema_hash(t->decl.type);
    if (local == 0)
      throw Usage(r.path() + ": topic '" + t->decl.name + "' has type " + t->decl.type + ", unknown to this build");
    if (local != t->decl.schema_hash)
      throw Usage(r.path() + ": topic '" + t->decl.name + "' was recorded with another schema version of " +
                  t->decl.type + " (hash mismatch); replaying it would mislead its receivers");
    out.push_back(t);
  }
  for (const auto& w : o.topics) {
    const bool found = std::any_of(it->second.begin(), it->second.end(), [&](const recording::TopicRow* t) {
      return w == t->decl.name || w == output_of(t->decl.name);
    });
    if (!found) throw Usage("--topics: node '" + node + "' has no recorded topic '" + w + "'");
  }
  if (out.empty()) throw Usage("nothing to replay from " + r.path());
  return out;
}

// ---- the replay node ------------------------------------------------------------------------

/// Plays the selected topics on the node's loop thread: one message ahead is read, so the timer
/// that fires at its time only copies, verifies and publishes.
class Player {
 public:
  Player(runtime::Node& node, const Options& o, std::shared_ptr<recording::RecordingReader> reader,
         std::vector<const recording::TopicRow*> topics)
      : node_(node), o_(o), reader_(std::move(reader)) {
    for (const auto* t : topics) {
      ids_.push_back(t->id);
      outputs_[t->id] = node.raw_output(output_of(t->decl.name));
      types_[t->id] = t->decl.type;
    }
    // The origin is the recording's start over all its data topics, so every replay process
    // of the same file (one per replaced node) shares it.
    std::vector<int> all;
    for (const auto& t : reader_->topics())
      if (!internal(t.decl.name)) all.push_back(t.id);
    const auto whole = reader_->time_range(all);
    const auto mine = reader_->time_range(ids_);
    if (!whole || !mine) return;
    origin_ = whole->first + runtime::s_to_ns(o.start);
    to_ = o.end_set ? whole->first + runtime::s_to_ns(o.end) : mine->second;
    const auto n = reader_->count(ids_, origin_, to_);
    const auto first = std::max(origin_, mine->first);
    // One loop lasts the window plus one mean interval, so the first message of the next loop
    // does not collide with the last of this one.
    const auto span = std::max<std::int64_t>(0, to_ - origin_);
    period_ = span + (n > 1 ? (std::min(to_, mine->second) - first) / static_cast<std::int64_t>(n - 1) : 1'000'000);
    count_ = n;
  }

  void start() {
    t0_ = shared_start();
    started_ = true;
    cursor_.emplace(reader_->read(ids_, origin_, to_));
    if (!fetch()) return finish();
    tick();
  }

  std::uint64_t published() const { return published_; }
  std::uint64_t window_messages() const { return count_; }
  bool started() const { return started_; }

 private:
  /// The replay start T0, the same in every replay node of one launch: the graph's common start
  /// epoch (sent by the launcher with "start") plus a margin that covers the spread of the nodes'
  /// start messages, plus --delay. So topics replayed by different processes keep their recorded
  /// relative timing, and messages that shared a source_ns live still share it. A node that
  /// starts long after the graph (a restart) starts from its own time instead of catching up.
  std::int64_t shared_start() const {
    constexpr std::int64_t kMargin = 20'000'000;
    const auto now = runtime::now_ns();
    const auto epoch = node_.graph_start_ns() + kMargin + runtime::s_to_ns(o_.delay);
    return node_.graph_start_ns() > 0 && now < epoch + 1'000'000'000 ? epoch : now + kMargin;
  }

  std::int64_t at(std::int64_t recorded) const {
    return t0_ + loop_base_ + static_cast<std::int64_t>(static_cast<double>(recorded - origin_) / o_.rate);
  }

  bool fetch() {
    const auto t0 = runtime::now_ns();
    has_ = cursor_->next(view_);
    fetch_max_ = std::max(fetch_max_, runtime::now_ns() - t0);
    return has_;
  }

  void tick() {
    while (has_) {
      const auto due = at(view_.publish_ns);
      const auto now = runtime::now_ns();
      if (due > now + 20'000) {
        node_.after(runtime::ns_to_s(due - now), [this] { tick(); });
        return;
      }
      lateness_.add(runtime::ns_to_s(std::max<std::int64_t>(0, now - due)));
      publish();
      if (!fetch()) {
        if (!o_.loop) return finish();
        ++loops_;
        loop_base_ += static_cast<std::int64_t>(static_cast<double>(period_) / o_.rate);
        cursor_.emplace(reader_->read(ids_, origin_, to_));
        if (!fetch()) return finish();
      }
    }
  }

  void publish() {
    // Recorded bytes are untrusted like any input: align, verify, then send.
    const auto size = view_.payload.size();
    buf_.resize((size + 7) / 8);
    std::memcpy(buf_.data(), view_.payload.data(), size);
    const auto* p = reinterpret_cast<const std::uint8_t*>(buf_.data());
    const auto& type = types_[view_.topic];
    if (!msgs::verify_by_name(type, p, size)) {
      ++bad_;
      if (bad_ == 1 || bad_ % 1000 == 0)
        node_.diagnostic(
            msgs::Severity::Warning, "bad_recorded_message",
            "a recorded " + type + " failed verification and was skipped (" + std::to_string(bad_) + " so far)");
      return;
    }
    // The payload's own instants (a BlobList's exposure start, an IMU sample's receive time) move
    // with the envelope's: downstream nodes compare the two (fires/msgs/instants.hpp).
    msgs::remap_instants(type, reinterpret_cast<std::uint8_t*>(buf_.data()), size,
                         [this](std::int64_t t) { return at(t); });
    const auto source = view_.source_ns > 0 ? at(view_.source_ns) : 0;
    outputs_[view_.topic].publish(p, size, source);
    ++published_;
  }

  void finish() {
    node_.log().info(
        "replayed {} message(s){} from {}; publish time vs schedule: p50 {:.3f} ms, p99 {:.3f} ms, max {:.3f} ms "
        "(slowest read {:.3f} ms)",
        published_, loops_ ? " in " + std::to_string(loops_ + 1) + " loops" : "", o_.file,
        lateness_.percentile(0.5) * 1e3, lateness_.percentile(0.99) * 1e3, lateness_.max() * 1e3,
        runtime::ns_to_s(fetch_max_) * 1e3);
    node_.stop(0);  // ends every output with end-of-stream, so downstream finishes too
  }

  runtime::Node& node_;
  Options o_;
  std::shared_ptr<recording::RecordingReader> reader_;
  std::vector<int> ids_;
  std::map<int, runtime::RawOutput> outputs_;
  std::map<int, std::string> types_;
  std::optional<recording::RecordingReader::Cursor> cursor_;
  recording::MessageView view_;
  bool has_ = false, started_ = false;
  std::int64_t origin_ = 0, to_ = 0, period_ = 0, t0_ = 0, loop_base_ = 0;
  std::uint64_t count_ = 0, published_ = 0, bad_ = 0, loops_ = 0;
  std::vector<std::uint64_t> buf_;
  runtime::RollingSamples lateness_{100000};
  std::int64_t fetch_max_ = 0;
};

int run_as_node(const Options& o, const std::string& prog) {
  std::shared_ptr<recording::RecordingReader> reader;
  std::string node = o.node;
  std::vector<const recording::TopicRow*> topics;
  try {
    reader = std::make_shared<recording::RecordingReader>(o.file);
    topics = select_topics(*reader, o, node);
  } catch (const recording::RecordingError& e) {
    std::cerr << prog << ": " << e.what() << "\n";
    return e.exit_code();
  }
  nlohmann::json desc{{"fires_node", 1},
                      {"kind", "replay"},
                      {"summary", "replays node '" + node + "' from " + o.file},
                      {"inputs", nlohmann::json::array()},
                      {"outputs", nlohmann::json::array()},
                      {"params", nlohmann::json::array()}};
  for (const auto* t : topics)
    desc["outputs"].push_back(
        {{"name", output_of(t->decl.name)}, {"type", t->decl.type}, {"help", "recorded " + t->decl.name}});
  const runtime::NodeInterface iface = runtime::NodeInterface::from_json(desc.dump());
  std::vector<std::string> args{prog};
  args.insert(args.end(), o.runtime_args.begin(), o.runtime_args.end());
  std::vector<char*> cargs;
  for (auto& a : args) cargs.push_back(a.data());
  cargs.push_back(nullptr);
  return graph_file::run_node(static_cast<int>(args.size()), cargs.data(), iface, [&](runtime::Node& n) {
    auto player = std::make_shared<Player>(n, o, reader, topics);
    n.on_start([player] { player->start(); });
  });
}

// ---- standalone: a graph of replay nodes ------------------------------------------------------

int run_standalone(const Options& o) {
  std::map<std::string, std::vector<const recording::TopicRow*>> plan;
  std::string abs_file = fs::absolute(o.file).lexically_normal().string();
  std::unique_ptr<recording::RecordingReader> reader;
  try {
    reader = std::make_unique<recording::RecordingReader>(o.file);
    const auto nodes = nodes_in(*reader);
    if (!o.node.empty() && !nodes.count(o.node)) {
      std::string node = o.node;
      select_topics(*reader, o, node);  // throws the sentence naming the nodes it has
    }
    std::set<std::string> wanted(o.topics.begin(), o.topics.end());
    for (const auto& [n, ts] : nodes) {
      if (!o.node.empty() && n != o.node) continue;
      Options per = o;
      per.topics.clear();
      for (const auto* t : ts)
        if (wanted.empty() || wanted.count(t->decl.name)) per.topics.push_back(t->decl.name);
      if (per.topics.empty()) continue;
      std::string node = n;
      plan[n] = select_topics(*reader, per, node);
    }
    for (const auto& w : wanted)
      if (!reader->find_topic(w) || internal(w))
        throw Usage("--topics: " + o.file + " has no data topic '" + w + "' (use NODE/OUTPUT names)");
    if (plan.empty()) throw Usage("nothing to replay from " + o.file);
  } catch (const recording::RecordingError& e) {
    std::cerr << "fires replay: " << e.what() << "\n";
    return e.exit_code();
  } catch (const Usage& e) {
    std::cerr << "fires replay: " << e.what() << "\n";
    return 2;
  }
  // The graph: one replay node per recorded node, its recorded topics as outputs.
  YAML::Emitter e;
  e << YAML::BeginMap << YAML::Key << "graph" << YAML::Value << "replay";
  e << YAML::Key << "description" << YAML::Value << "replay of " + abs_file;
  e << YAML::Key << "nodes" << YAML::Value << YAML::BeginSeq;
  for (const auto& [n, ts] : plan) {
    std::vector<std::string> args{"replay", abs_file, "--node", n, "--rate", fmt::format("{}", o.rate)};
    if (o.loop) args.push_back("--loop");
    if (o.start > 0) args.insert(args.end(), {"--start", fmt::format("{}", o.start)});
    if (o.end_set) args.insert(args.end(), {"--end", fmt::format("{}", o.end)});
    if (o.delay > 0) args.insert(args.end(), {"--delay", fmt::format("{}", o.delay)});
    std::string list;
    for (const auto* t : ts) list += (list.empty() ? "" : ",") + t->decl.name;
    args.insert(args.end(), {"--topics", list});
    e << YAML::BeginMap << YAML::Key << "id" << YAML::Value << n << YAML::Key << "executable" << YAML::Value << "fires";
    e << YAML::Key << "args" << YAML::Value << YAML::Flow << args;
    e << YAML::Key << "restart_policy" << YAML::Value << "never";
    e << YAML::Key << "outputs" << YAML::Value << YAML::BeginMap;
    for (const auto* t : ts) e << YAML::Key << output_of(t->decl.name) << YAML::Value << t->decl.type;
    e << YAML::EndMap << YAML::EndMap;
  }
  e << YAML::EndSeq << YAML::EndMap;
  reader.reset();
  std::error_code ec;
  fs::create_directories(runtime::run_dir(), ec);
  const std::string path = runtime::run_dir() + "/replay-" + std::to_string(::getpid()) + ".yaml";
  {
    std::ofstream f(path);
    f << e.c_str() << "\n";
    if (!f) {
      std::cerr << "fires replay: cannot write " << path << "\n";
      return 1;
    }
  }
  launch::LaunchOptions lo;
  lo.graph_path = path;
  lo.ns = o.ns;
  lo.duration_s = o.duration;
  lo.json = o.json;
  const int code = launch::launch(lo);
  fs::remove(path, ec);
  return code;
}

}  // namespace

int cmd_replay(int argc, char** argv) {
  // Frames of 300 KB would otherwise be mmap'ed and page-faulted afresh for every message
  // until glibc's dynamic threshold adapts, which shows as late messages in the first second.
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "-h" || std::string(argv[i]) == "--help") {
      std::cout << kHelp;
      return 0;
    }
  Options o;
  try {
    o = parse_options(argc, argv);
  } catch (const Usage& e) {
    std::cerr << "fires replay: " << e.what() << " (try --help)\n";
    return 2;
  }
  try {
    if (o.node_mode || o.describe) return run_as_node(o, "fires replay");
    return run_standalone(o);
  } catch (const Usage& e) {
    std::cerr << "fires replay: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace fires::cli
