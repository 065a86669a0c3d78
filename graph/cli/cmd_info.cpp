// `fires info FILE.db`: what a recording holds — duration, topics, counts, rates, sizes, sequence
// gaps, and the recorder's own accounting (lost / overflow / rejected / published).
#include <filesystem>
#include <fstream>
#include <iostream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "fires/recording/recording.hpp"
#include "fires/runtime/clock.hpp"
#include "stream_common.hpp"

namespace fs = std::filesystem;

namespace fires::cli {

int cmd_info(int argc, char** argv) {
  CLI::App app(
      "Describes a recording made by fires record: duration, topics with type, message count, rate,\n"
      "size and gaps in sequence numbers, and what the recorder counted as dropped. A file that is\n"
      "not a recording, or is damaged or truncated, is reported in one line (exit code 2).",
      "fires info");
  std::string path;
  bool json = false, check = false;
  app.add_option("recording", path, "recording (FILE.db)")->required();
  app.add_flag("--json", json, "print a JSON object as the last stdout line");
  app.add_flag("--check", check, "also run SQLite's full integrity check (reads every page)");
  if (int r = parse(app, argc, argv); r >= 0) return r;

  recording::RecordingSummary s;
  try {
    recording::RecordingReader reader(path);
    s = reader.summarize();
    if (check)
      if (const auto problem = reader.integrity_problem(); !problem.empty()) {
        std::cerr << "fires info: " << path << " is damaged (SQLite integrity check: " << problem << ")\n";
        return 2;
      }
  } catch (const recording::RecordingError& e) {
    std::cerr << "fires info: " << e.what() << "\n";
    return e.exit_code();
  }
  auto meta = [&](const std::string& k) {
    const auto it = s.meta.find(k);
    return it == s.meta.end() ? std::string() : it->second;
  };

  // Not closed: either its recorder still runs, or it was killed (the file then holds what was
  // committed until then).
  bool recording_now = false;
  if (!s.closed_cleanly && !meta("recorder_pid").empty()) {
    std::ifstream cmdline("/proc/" + meta("recorder_pid") + "/cmdline");
    std::string args((std::istreambuf_iterator<char>(cmdline)), std::istreambuf_iterator<char>());
    recording_now =
        args.find("record") != std::string::npos && args.find(fs::path(path).filename().string()) != std::string::npos;
  }
  std::cout << path << ": FIRES recording (format " << meta("format") << "), "
            << human_bytes(static_cast<double>(s.file_bytes)) << " on disk, "
            << (s.closed_cleanly ? "closed cleanly"
                : recording_now
                    ? "still being recorded (recorder pid " + meta("recorder_pid") + ")"
                    : "NOT closed cleanly (the recorder was killed or crashed; it holds what was committed until then)")
            << "\n";
  std::cout << "graph '" << meta("graph") << "' (namespace " << meta("namespace") << "), recorded by "
            << meta("recorder") << " on " << meta("host") << ", started " << meta("started_utc") << "\n";
  // A restarted `fires launch --record` recorder goes on in the same file: one segment per run.
  const int segments = meta("segments").empty() ? 1 : std::atoi(meta("segments").c_str());
  if (segments > 1)
    std::cout << segments << " recorder runs (segments): the recorder was restarted " << segments - 1
              << " time(s); what it missed meanwhile is counted as lost\n";
  std::cout << fmt::format("duration {:.3f} s (first to last publish), {} messages, {} of payload\n", s.duration_s(),
                           s.messages, human_bytes(static_cast<double>(s.bytes)));
  std::cout << fmt::format("  {:<28} {:<22} {:>8} {:>9} {:>10} {:>9} {:>14} {:>8} | {:>6} {:>8} {:>8} {:>9}\n", "topic",
                           "type", "messages", "rate_hz", "bytes", "mean", "gaps(missing)", "restarts", "lost",
                           "overflow", "rejected", "published");
  nlohmann::json topics = nlohmann::json::array();
  for (const auto& t : s.topics) {
    const auto& d = t.topic.decl;
    const std::string type = d.type.substr(d.type.rfind('.') + 1);
    const double mean = t.messages ? static_cast<double>(t.bytes) / static_cast<double>(t.messages) : 0;
    const auto rc = t.recorder.value_or(recording::TopicCounters{});
    std::cout << fmt::format("  {:<28} {:<22} {:>8} {:>9.1f} {:>10} {:>9} {:>14} {:>8} | {:>6} {:>8} {:>8} {:>9}\n",
                             d.name, type, t.messages, t.rate_hz(), human_bytes(static_cast<double>(t.bytes)),
                             human_bytes(mean), std::to_string(t.gaps) + "(" + std::to_string(t.missing) + ")",
                             t.restarts, rc.lost, rc.overflow, rc.rejected,
                             rc.published ? std::to_string(*rc.published) : "?");
    nlohmann::json j{{"topic", d.name},
                     {"type", d.type},
                     {"publisher", d.publisher},
                     {"schema_hash", d.schema_hash},
                     {"messages", t.messages},
                     {"bytes", t.bytes},
                     {"mean_bytes", mean},
                     {"rate_hz", t.rate_hz()},
                     {"first_seq", t.first_seq},
                     {"last_seq", t.last_seq},
                     {"gaps", t.gaps},
                     {"missing", t.missing},
                     {"restarts", t.restarts},
                     {"first_publish_ns", t.first_publish_ns},
                     {"last_publish_ns", t.last_publish_ns},
                     {"first_receive_ns", t.first_receive_ns},
                     {"last_receive_ns", t.last_receive_ns}};
    if (t.recorder) {
      j["lost"] = rc.lost;
      j["overflow"] = rc.overflow;
      j["rejected"] = rc.rejected;
      j["published"] = rc.published ? nlohmann::json(*rc.published) : nlohmann::json(nullptr);
    }
    topics.push_back(std::move(j));
  }
  std::cout << "  lost = published but never reached the recorder (sequence gaps); overflow = dropped by the recorder "
               "(queue full);\n  published = sent by the publisher while the recorder was attached (known once its "
               "stream ended)\n";
  if (json)
    std::cout << nlohmann::json{{"file", path},
                                {"format", meta("format")},
                                {"file_bytes", s.file_bytes},
                                {"closed_cleanly", s.closed_cleanly},
                                {"recording_now", recording_now},
                                {"graph", meta("graph")},
                                {"namespace", meta("namespace")},
                                {"started_utc", meta("started_utc")},
                                {"segments", segments},
                                {"start_ns", s.start_ns},
                                {"end_ns", s.end_ns},
                                {"duration_s", s.duration_s()},
                                {"messages", s.messages},
                                {"bytes", s.bytes},
                                {"topics", topics}}
                     .dump()
              << std::endl;
  return 0;
}

}  // namespace fires::cli
