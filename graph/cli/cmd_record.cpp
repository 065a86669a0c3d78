// `fires record`: topics of a running graph into an SQLite recording (fires/recording/recording.hpp).
//
// One thread receives (its own subscriber per topic, so the graph never waits for it unless it
// was launched with `fires launch --record`, where it joins the graph as a node); the writer
// thread stores. Every message is stored or counted: sequence gaps (lost before the recorder),
// overflow (the recorder's queue was full), rejected (failed verification) — in the file's stats
// table and printed at exit.
#include <malloc.h>
#include <unistd.h>

#include <ctime>
#include <future>
#include <iostream>
#include <map>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "fires/launch/discovery.hpp"
#include "fires/msgs/schema.hpp"
#include "fires/recording/recording.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/control_link.hpp"
#include "fires/runtime/event_loop.hpp"
#include "fires/runtime/stats.hpp"
#include "fires/runtime/wire.hpp"
#include "stream_common.hpp"

namespace fires::cli {
namespace {

struct RecTopic {
  std::string name, type, endpoint, input;
  bool internal = false;  // _stats / _diag: never end, so the recorder does not wait for them
  int id = 0;
  std::unique_ptr<runtime::TopicSubscriber> sub;
  bool ended = false;
  bool attached = false;  // attach_seq is known for the current publisher instance
  std::uint64_t attach_seq = 0;
  std::string publisher;
  // Appended file (a restarted recorder): where the previous recorder stood in this stream, until
  // the first word from a publisher says whether it is the same instance (see resume() below).
  std::optional<recording::StreamPosition> resume;
  // The launcher's "upstream_ended" for this stream: the publisher instance and its final count.
  std::optional<std::pair<std::uint64_t, std::uint64_t>> announced;
  runtime::TrafficCounter traffic;
  runtime::RollingSamples latency{1024}, transport{1024};
};

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

bool is_internal(const std::string& topic) {
  return topic.ends_with(std::string("/") + runtime::kStatsOutput) ||
         topic.ends_with(std::string("/") + runtime::kDiagOutput);
}

}  // namespace

int cmd_record(int argc, char** argv) {
  // Keep large frames on the heap (see cmd_replay): no mmap + page faults per message.
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  CLI::App app(
      "Records topics of a running graph into an SQLite file (WAL mode, committed at least every 25 ms,\n"
      "so even a killed recorder leaves a readable file). Every message is either stored or counted\n"
      "as dropped; the counts are in the file's stats table and printed at exit. To record from the\n"
      "very first message, let the launcher start the recorder: fires launch GRAPH --record FILE.db",
      "fires record");
  std::string output, graph_path, ns, node_id, control, log_level;
  std::vector<std::string> topics;
  bool all = false, overwrite = false, append = false, json = false;
  double duration = 0, buffer_mb = 512;
  app.add_option("topics", topics, "topics NODE/OUTPUT to record");
  app.add_option("-o,--output", output, "recording to write (FILE.db)")->required();
  app.add_flag("--all", all, "record every topic of the graph, _stats and _diag included");
  app.add_option("--graph", graph_path, "graph file (default: the graph running here)");
  app.add_option("--namespace", ns, "namespace of the running graph");
  app.add_option("--duration", duration, "stop after this many seconds (default: until Ctrl-C or every stream ended)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--buffer-mb", buffer_mb,
                 "memory for messages waiting to be written; beyond it they are dropped and counted")
      ->check(CLI::PositiveNumber);
  app.add_flag("--overwrite", overwrite, "replace an existing file");
  app.add_flag("--append", append,
               "go on in an existing recording (a new segment; counts continue, messages missed meanwhile are "
               "counted as lost); fires launch --record restarts its recorder so")
      ->excludes("--overwrite");
  app.add_flag("--json", json, "print a JSON summary as the last stdout line");
  // Set by the launcher when it runs the recorder as a node of the graph (--record).
  app.add_option("--id", node_id, "(launcher) node id of this recorder in the graph")->group("");
  app.add_option("--control", control, "(launcher) control endpoint")->group("");
  app.add_option("--log-level", log_level, "(launcher) log level")->group("");
  if (int r = parse(app, argc, argv); r >= 0) return r;
  const bool node_mode = !node_id.empty();
  auto usage = [](const std::string& msg) {
    std::cerr << "fires record: " << msg << "\n";
    return 2;
  };

  // ---- what to record -------------------------------------------------------------------
  graph_file::GraphSpec g;
  std::vector<RecTopic> recs;
  std::string error;
  if (node_mode) {
    if (graph_path.empty()) return usage("--id needs --graph (it is set by fires launch --record)");
    graph_file::Diagnostics d;
    g = graph_file::load_graph(graph_path, d);
    if (!d.ok()) return usage(d.format());
    g.ns = ns.empty() ? g.name : ns;
    const auto* me = g.find_node(node_id);
    if (!me) return usage("the graph " + graph_path + " has no node '" + node_id + "'");
    for (const auto& in : me->inputs) {
      RecTopic t;
      t.name = in.from;
      t.type = in.type;
      t.input = in.name;
      recs.push_back(std::move(t));
    }
  } else {
    auto target = find_graph(graph_path, ns, error);
    if (!target) return usage(error);
    g = std::move(target->graph);
    if (!target->live)
      std::cerr << "fires record: graph '" << g.name << "' is not running yet; waiting for its topics\n";
    const auto every = launch::topics_of(g);
    if (all) {
      if (!topics.empty()) return usage("pass topics or --all, not both");
      topics = every;
    }
    if (topics.empty()) return usage("name the topics to record (NODE/OUTPUT ...) or pass --all");
    for (const auto& name : topics) {
      if (std::find(every.begin(), every.end(), name) == every.end()) {
        const auto near = graph_file::closest(name, every);
        return usage("graph '" + g.name + "' has no topic '" + name + "'" +
                     (near.empty() ? "" : " (did you mean '" + near + "'?)"));
      }
      RecTopic t;
      t.name = name;
      t.input = fmt::format("t{}", recs.size());
      recs.push_back(std::move(t));
    }
  }
  if (recs.empty()) return usage("nothing to record");
  for (auto& t : recs) {
    const auto slash = t.name.find('/');
    const std::string node = t.name.substr(0, slash), out = t.name.substr(slash + 1);
    t.internal = is_internal(t.name);
    if (t.type.empty()) {
      const auto* n = g.find_node(node);
      const auto* o = n ? n->find_output(out) : nullptr;
      t.type = o                              ? o->type
               : out == runtime::kStatsOutput ? "fires.msgs.Stats"
               : out == runtime::kDiagOutput  ? "fires.msgs.Diagnostic"
                                              : "";
    }
    if (t.type.empty() || msgs::schema_hash(t.type) == 0)
      return usage("topic '" + t.name + "' has no known message type in graph '" + g.name + "' (is it launched?)");
    try {
      t.endpoint = graph_file::output_endpoint(g, node, out).connect;
    } catch (const std::exception& e) {
      return usage(e.what());
    }
    t.publisher = node;
  }

  // ---- the file ---------------------------------------------------------------------------
  recording::WriterOptions wo;
  wo.overwrite = overwrite;
  wo.append = append;
  wo.max_queue_bytes = static_cast<std::size_t>(buffer_mb * 1024 * 1024);
  std::unique_ptr<recording::AsyncRecordingWriter> writer;
  try {
    writer = std::make_unique<recording::AsyncRecordingWriter>(output, wo);
  } catch (const recording::RecordingError& e) {
    std::cerr << "fires record: " << e.what() << "\n";
    return e.exit_code();
  }
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  const int segment = writer->segment();
  if (segment == 1) {  // a later segment keeps the first one's description and start
    writer->set_meta("graph", g.name);
    writer->set_meta("namespace", g.ns);
    writer->set_meta("graph_yaml", graph_file::to_yaml(g));
    writer->set_meta("recorder", node_mode ? "fires launch --record (node " + node_id + ")" : "fires record");
    writer->set_meta("host", host);
    writer->set_meta("started_utc", utc_now());
    writer->set_meta("started_ns", std::to_string(runtime::now_ns()));
  } else {
    std::cerr << "fires record: going on in " << output << " (segment " << segment << ")\n";
  }
  writer->set_meta("recorder_pid", std::to_string(::getpid()));
  writer->set_meta("segment." + std::to_string(segment) + ".started_utc", utc_now());

  const std::string owner_prefix = node_mode ? node_id : "record-" + std::to_string(::getpid());
  for (auto& t : recs) {
    recording::TopicDecl d;
    d.name = t.name;
    d.type = t.type;
    d.schema_hash = msgs::schema_hash(t.type);
    d.schema = msgs::schema_text(t.type);
    d.publisher = t.publisher;
    d.endpoint = t.endpoint;
    t.id = writer->add_topic(d);
    t.resume = writer->resumed_position(t.name);
    if (t.resume && t.resume->ended) t.ended = true;  // until another instance publishes
    t.sub = std::make_unique<runtime::TopicSubscriber>(t.name, t.endpoint, t.type, owner_prefix + "/" + t.input, 1000);
  }

  runtime::StopSignals::install();
  std::unique_ptr<runtime::ControlLink> link;
  std::unique_ptr<runtime::TopicPublisher> stats_pub, diag_pub;
  const auto instance = runtime::random_instance();
  if (node_mode && !control.empty()) link = std::make_unique<runtime::ControlLink>(control, node_id);
  if (node_mode) {
    try {
      const auto ep = graph_file::output_endpoint(g, node_id, runtime::kStatsOutput);
      stats_pub =
          std::make_unique<runtime::TopicPublisher>(node_id + "/" + runtime::kStatsOutput, ep.bind, "fires.msgs.Stats",
                                                    node_id, instance, std::vector<std::string>{}, 100);
      const auto dep = graph_file::output_endpoint(g, node_id, runtime::kDiagOutput);
      diag_pub = std::make_unique<runtime::TopicPublisher>(node_id + "/" + runtime::kDiagOutput, dep.bind,
                                                           "fires.msgs.Diagnostic", node_id, instance,
                                                           std::vector<std::string>{}, 1000);
    } catch (const std::exception& e) {
      std::cerr << "fires record: cannot publish " << node_id << "/_stats and _diag: " << e.what() << "\n";
    }
  }
  // Drops and failures also go to _diag (at most once a second per kind), like any node's.
  std::map<std::string, std::int64_t> last_diag;
  auto diagnose = [&](msgs::Severity sev, const std::string& code, const std::string& text,
                      const std::string& subject = {}) {
    const auto now = runtime::now_ns();
    if (now - last_diag[code] < 1'000'000'000) return false;
    last_diag[code] = now;
    std::cerr << "fires record: " << text << "\n";
    if (diag_pub) {
      flatbuffers::FlatBufferBuilder b(256);
      b.Finish(msgs::CreateDiagnosticDirect(b, sev, code.c_str(), text.c_str(),
                                            subject.empty() ? output.c_str() : subject.c_str()));
      diag_pub->send_copy(b.GetBufferPointer(), b.GetSize(), now);
    }
    return true;
  };
  std::uint64_t reported_overflow = 0, reported_lost = 0;

  const auto started = runtime::now_ns();
  auto build_stats = [&](flatbuffers::FlatBufferBuilder& b, const char* state) {
    const auto now = runtime::now_ns();
    const auto counts = writer->counters();
    std::vector<flatbuffers::Offset<msgs::TopicStats>> ts;
    for (auto& t : recs) {
      const auto& c = counts.at(t.name);
      t.traffic.messages = t.sub->messages;
      t.traffic.bytes = t.sub->bytes;
      t.traffic.snapshot(now);
      ts.push_back(msgs::CreateTopicStats(
          b, b.CreateString(t.input), b.CreateString(t.name), msgs::TopicDirection::Input, b.CreateString(t.type),
          t.sub->messages, t.sub->bytes, c.lost + c.overflow, c.rejected, t.traffic.rate_hz, t.traffic.bandwidth_bps,
          t.latency.percentile(0.5), t.latency.percentile(0.99), t.latency.max(), 0, 0, t.sub->welcomed() ? 1u : 0u, 1u,
          t.sub->restarts, t.transport.percentile(0.5), t.transport.percentile(0.99)));
    }
    b.Finish(msgs::CreateStats(b, b.CreateString(node_mode ? node_id : owner_prefix), static_cast<int>(::getpid()),
                               instance, runtime::ns_to_s(now - started), b.CreateString(state), b.CreateVector(ts)));
  };

  std::uint64_t rejects_unlogged = 0;
  // First word of a publisher after this recorder took over a file: the same instance goes on
  // (what it sent while no recorder ran is counted as lost, and its published count continues),
  // another one means the previous instance's tail is unknown unless it had ended.
  auto resume = [&](RecTopic& t, runtime::Event& ev) {
    const auto inst = t.sub->publisher_instance();
    if (!t.resume || inst == 0 || ev.kind == runtime::EventKind::Rejected) return;
    const auto was = *t.resume;
    t.resume.reset();
    if (inst == was.instance && !was.ended) {
      const std::uint64_t at = ev.kind == runtime::EventKind::Data ? ev.data->envelope->seq() : ev.publisher_seq;
      if (at > was.next_seq) writer->note_lost(t.id, at - was.next_seq);
      // The position moves past the gap with it, or a recorder killed before the next message
      // would count the gap again.
      writer->note_position(t.id, {inst, was.attach_seq, std::max(at, was.next_seq), false});
      ev.gap = 0;  // counted just now from the position; the fresh subscriber knew none before
      t.attached = true;
      t.attach_seq = was.attach_seq;
    } else if (inst != was.instance) {
      if (!was.ended) writer->note_published_unknown(t.id);
      t.ended = false;
    }
  };
  auto handle = [&](RecTopic& t, runtime::Event& ev) {
    resume(t, ev);
    if (ev.upstream_restarted) {
      if (t.attached && !t.ended) writer->note_published_unknown(t.id);  // it restarted without ending
      t.attached = false;
      t.ended = false;
    }
    if (ev.gap) writer->note_lost(t.id, ev.gap);
    switch (ev.kind) {
      case runtime::EventKind::Welcome:
        if (!t.attached) {
          t.attached = true;
          t.attach_seq = ev.publisher_seq;
          writer->note_position(t.id, {t.sub->publisher_instance(), t.attach_seq, ev.publisher_seq, false});
        }
        if (!ev.publisher.empty() && ev.publisher != t.publisher) {
          t.publisher = ev.publisher;
          recording::TopicDecl d{t.name,      t.type,    msgs::schema_hash(t.type), msgs::schema_text(t.type),
                                 t.publisher, t.endpoint};
          writer->update_topic(t.id, d);
        }
        break;
      case runtime::EventKind::Data: {
        auto& rx = *ev.data;
        const auto* env = rx.envelope;
        if (!t.attached) {
          t.attached = true;
          t.attach_seq = env->seq() - ev.gap;
        }
        if (env->source_ns() > 0) t.latency.add(runtime::ns_to_s(rx.receive_ns - env->source_ns()));
        t.transport.add(runtime::ns_to_s(rx.receive_ns - env->publish_ns()));
        recording::PendingMessage m;
        m.topic = t.id;
        m.seq = env->seq();
        m.source_ns = env->source_ns();
        m.publish_ns = env->publish_ns();
        m.receive_ns = rx.receive_ns;
        m.envelope = {rx.envelope_bytes, rx.envelope_size};
        m.payload = {rx.payload, rx.payload_size};
        m.instance = env->instance();
        m.attach_seq = t.attach_seq;
        m.owner = std::shared_ptr<const runtime::Received>(std::move(ev.data));
        writer->push(std::move(m));  // a full queue counts it as overflow
        break;
      }
      case runtime::EventKind::EndOfStream:
        t.ended = true;
        if (t.attached && ev.publisher_seq >= t.attach_seq) {
          writer->note_published(t.id, ev.publisher_seq - t.attach_seq);
          writer->note_position(t.id, {t.sub->publisher_instance(), t.attach_seq, ev.publisher_seq, true});
        }
        t.attached = false;
        break;
      case runtime::EventKind::Rejected: {
        writer->note_rejected(t.id);
        if (diagnose(
                msgs::Severity::Warning, "message_rejected",
                "dropped a message on " + t.name + ": " + ev.reason +
                    (rejects_unlogged ? " (" + std::to_string(rejects_unlogged) + " more since the last report)" : ""),
                t.name))
          rejects_unlogged = 0;
        else
          ++rejects_unlogged;
        break;
      }
    }
  };
  auto drain = [&](RecTopic& t, int max_events) {
    for (int i = 0; i < max_events; ++i) {
      auto ev = t.sub->receive();
      if (!ev) return false;
      handle(t, *ev);
    }
    return true;  // more may be pending
  };

  // ---- receive loop ---------------------------------------------------------------------
  bool ready_sent = false, stopping = false;
  // What is left of the graph's stop budget when the launcher stopped this recorder ("stop SECONDS";
  // docs/runtime.md), or < 0 (a stop without one: Ctrl-C on a standalone recorder).
  double stop_budget_s = -1;
  runtime::EventLoop loop;
  std::vector<char> readable(recs.size(), 0);  // topics the last round saw ready
  for (std::size_t i = 0; i < recs.size(); ++i)
    loop.watch_socket(recs[i].sub->socket(), [&, i](short) { readable[i] = 1; });
  loop.on_stop_signal([&] { stopping = true; });
  if (link)
    loop.watch_socket(link->socket(), [&](short) {
      for (const auto& cmd : link->receive()) {
        if (cmd.kind == "stop") {
          stopping = true;
          if (!cmd.arg.empty()) stop_budget_s = std::max(0.0, std::strtod(cmd.arg.c_str(), nullptr));
        }
        // A publisher finished; if its end of stream never reaches us, the stream ends by itself
        // with the missing messages counted as lost (TopicSubscriber::expect_end).
        if (cmd.kind != "upstream_ended") continue;
        std::istringstream is(cmd.arg);
        std::string topic, instance;
        std::uint64_t total = 0;
        if (!(is >> topic >> instance >> total)) continue;
        for (auto& t : recs)
          if (t.name == topic) {
            t.announced.emplace(std::strtoull(instance.c_str(), nullptr, 16), total);
            t.sub->expect_end(t.announced->first, total, 1.0);
          }
      }
    });
  if (stats_pub) loop.watch_socket(stats_pub->socket(), [&](short) { stats_pub->handle_subscriptions(); });
  if (diag_pub) loop.watch_socket(diag_pub->socket(), [&](short) { diag_pub->handle_subscriptions(); });

  std::int64_t next_hb = 0, next_stats = started + runtime::s_to_ns(g.stats_interval_s),
               next_progress = started + 1'000'000'000;
  std::int64_t ended_at = 0;
  const bool has_data_topics = std::any_of(recs.begin(), recs.end(), [](const RecTopic& t) { return !t.internal; });
  const double progress_every = node_mode ? 5.0 : 1.0;
  int exit_code = 0;
  if (!node_mode)
    std::cerr << "fires record: recording " << recs.size() << " topic(s) of graph '" << g.name << "' into " << output
              << " (Ctrl-C to stop)\n";
  while (!stopping) {
    std::fill(readable.begin(), readable.end(), 0);
    loop.run_once(0.02);
    bool more = true;
    for (int round = 0; more && round < 64; ++round) {
      more = false;
      for (std::size_t i = 0; i < recs.size(); ++i)
        if (readable[i] || round > 0 || recs[i].sub->end_expected()) more |= drain(recs[i], 256);
    }
    const auto now = runtime::now_ns();
    if (link && !ready_sent &&
        std::all_of(recs.begin(), recs.end(), [](const RecTopic& t) { return t.sub->welcomed(); })) {
      link->send("ready");
      ready_sent = true;
    }
    if (link && now >= next_hb) {
      flatbuffers::FlatBufferBuilder b(1024);
      build_stats(b, ready_sent ? "running" : "connecting");
      link->send("hb", b.GetBufferPointer(), b.GetSize());
      next_hb = now + runtime::s_to_ns(g.heartbeat_interval_s);
    }
    if (stats_pub && now >= next_stats) {
      flatbuffers::FlatBufferBuilder b(1024);
      build_stats(b, "running");
      stats_pub->send_copy(b.GetBufferPointer(), b.GetSize(), now);
      next_stats += runtime::s_to_ns(g.stats_interval_s);
    }
    if (now >= next_progress) {
      const auto p = writer->progress();
      std::cerr << "fires record: " << fmt::format("{:.1f}", runtime::ns_to_s(now - started)) << " s, " << p.stored
                << " messages (" << human_bytes(static_cast<double>(p.stored_bytes)) << ") stored, "
                << p.lost + p.overflow << " dropped"
                << (p.rejected ? ", " + std::to_string(p.rejected) + " rejected" : "") << ", queue "
                << human_bytes(static_cast<double>(p.queued_bytes)) << "\n";
      next_progress = now + runtime::s_to_ns(progress_every);
    }
    if (writer->failed()) {
      diagnose(msgs::Severity::Error, "recording_failed", writer->error() + "; stopping");
      exit_code = 1;
      stopping = true;
    }
    // Totals so far, at most once a second each: what a suppressed report missed, the next says.
    const auto wp = writer->progress();
    if (wp.overflow > reported_overflow &&
        diagnose(msgs::Severity::Warning, "recording_overflow",
                 std::to_string(wp.overflow) + " message(s) dropped so far: the disk does not keep up (queue " +
                     human_bytes(static_cast<double>(wp.queued_bytes)) + ")"))
      reported_overflow = wp.overflow;
    if (wp.lost > reported_lost &&
        diagnose(
            msgs::Severity::Warning, "recording_lost",
            std::to_string(wp.lost) + " message(s) published but lost before reaching the recorder (sequence gaps)"))
      reported_lost = wp.lost;
    if (duration > 0 && runtime::ns_to_s(now - started) >= duration) stopping = true;
    // Every data stream ended: wait a moment for the last _stats/_diag, then finish.
    const bool all_ended = has_data_topics && std::all_of(recs.begin(), recs.end(),
                                                          [](const RecTopic& t) { return t.internal || t.ended; });
    if (!all_ended)
      ended_at = 0;
    else if (!ended_at)
      ended_at = now;
    if (ended_at && now - ended_at > 300'000'000) stopping = true;
  }
  // Stopped after its publishers (the launcher stops recorders last): their ends of stream, or the
  // final counts the launcher announced (upstream_ended) for those whose end was lost, are due now
  // or soon. Wait for the ends still missing, heartbeating meanwhile — within the launcher's stop
  // budget, a third of what is left, the rest being the final commit's (its fsyncs take tenths of a
  // second on a loaded disk). Then an announced end is taken as
  // it stands (what did not arrive is counted as lost, the published count being known); a stream
  // with neither its end nor an announcement keeps an unknown published count.
  const auto stop_ns = runtime::now_ns();
  // The launcher's SIGTERM may have come before its "stop SECONDS" was read: as a node, this
  // recorder then assumes what is left after the launcher's first third of the budget.
  if (link && stop_budget_s < 0) stop_budget_s = g.stop_timeout_s * 2 / 3;
  const bool budgeted = stop_budget_s >= 0;
  const auto ends_until = stop_ns + runtime::s_to_ns(budgeted ? stop_budget_s / 3 : 1.5);
  // Messages already in our sockets were published before we stopped: store them too.
  const auto drain_until = std::min(ends_until, stop_ns + 200'000'000);
  for (bool more = true; more && runtime::now_ns() < drain_until;) {
    more = false;
    for (auto& t : recs) more |= drain(t, 256);
  }
  auto ends_pending = [&] {
    return std::any_of(recs.begin(), recs.end(), [&](const RecTopic& t) {
      return !t.internal && !t.ended && (t.sub->end_expected() || (budgeted && t.attached));
    });
  };
  while (ends_pending() && runtime::now_ns() < ends_until) {
    loop.run_once(0.02);
    for (auto& t : recs) drain(t, 256);
    if (link && runtime::now_ns() >= next_hb) {
      flatbuffers::FlatBufferBuilder b(1024);
      build_stats(b, "stopping");
      link->send("hb", b.GetBufferPointer(), b.GetSize());
      next_hb = runtime::now_ns() + runtime::s_to_ns(g.heartbeat_interval_s);
    }
  }
  for (auto& t : recs)
    if (!t.ended && t.announced && t.sub->end_expected()) {
      t.sub->expect_end(t.announced->first, t.announced->second, 0.0);  // due at once
      drain(t, 256);
    }

  // The queue may hold seconds of data and the final checkpoint copies the whole WAL: finish on
  // another thread and keep heartbeating meanwhile, or the launcher takes a long drain for a hang.
  auto finished = std::async(std::launch::async, [&] { writer->finish(); });
  while (finished.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
    if (link && runtime::now_ns() >= next_hb) {
      flatbuffers::FlatBufferBuilder b(1024);
      build_stats(b, "stopping");
      link->send("hb", b.GetBufferPointer(), b.GetSize());
      next_hb = runtime::now_ns() + runtime::s_to_ns(g.heartbeat_interval_s);
    }
  }
  try {
    finished.get();
  } catch (const recording::RecordingError& e) {
    std::cerr << "fires record: " << e.what() << "\n";
    exit_code = 1;
  }
  const auto p = writer->progress();
  const auto counts = writer->counters();
  const double took = runtime::ns_to_s(runtime::now_ns() - started);
  if (link) {
    flatbuffers::FlatBufferBuilder b(1024);
    build_stats(b, "stopping");
    link->send("hb", b.GetBufferPointer(), b.GetSize());
    const std::string code = std::to_string(exit_code);
    link->send("bye", reinterpret_cast<const std::uint8_t*>(code.data()), code.size());
  }

  // ---- summary --------------------------------------------------------------------------
  std::uint64_t dropped = 0;
  std::cout << "fires record: " << output << ": " << p.stored << " messages ("
            << human_bytes(static_cast<double>(p.stored_bytes)) << ") in " << fmt::format("{:.2f}", took) << " s; "
            << p.lost + p.overflow << " dropped (" << p.lost << " lost before the recorder, " << p.overflow
            << " by the recorder), " << p.rejected << " rejected\n";
  std::cout << fmt::format("  {:<32} {:>9} {:>10} {:>7} {:>9} {:>9} {:>10}\n", "topic", "stored", "bytes", "lost",
                           "overflow", "rejected", "published");
  nlohmann::json jt = nlohmann::json::array();
  for (const auto& t : recs) {
    const auto& c = counts.at(t.name);
    dropped += c.dropped();
    std::cout << fmt::format("  {:<32} {:>9} {:>10} {:>7} {:>9} {:>9} {:>10}\n", t.name, c.stored,
                             human_bytes(static_cast<double>(c.stored_bytes)), c.lost, c.overflow, c.rejected,
                             c.published ? std::to_string(*c.published) : "?");
    jt.push_back({{"topic", t.name},
                  {"type", t.type},
                  {"stored", c.stored},
                  {"bytes", c.stored_bytes},
                  {"lost", c.lost},
                  {"overflow", c.overflow},
                  {"rejected", c.rejected},
                  {"published", c.published ? nlohmann::json(*c.published) : nlohmann::json(nullptr)}});
  }
  if (json)
    std::cout << nlohmann::json{{"output", output},
                                {"exit_code", exit_code},
                                {"duration_s", took},
                                {"messages", p.stored},
                                {"bytes", p.stored_bytes},
                                {"dropped", dropped},
                                {"rejected", p.rejected},
                                {"max_commit_s", p.max_commit_s},
                                {"commits", p.commits},
                                {"max_queued_bytes", p.max_queued_bytes},
                                {"topics", jt}}
                     .dump()
              << std::endl;
  return exit_code;
}

}  // namespace fires::cli
