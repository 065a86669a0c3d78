// fires-bench-recording: how fast the recording writer stores 640x480 frames (no ZeroMQ): two
// topics of `size`-byte payloads pushed as fast as the writer takes them (a full queue makes
// the producer wait, so nothing is dropped), for `seconds`. Prints MB/s and msgs/s of ingest and
// including the final checkpoint, as text and as one JSON line. tools/bench/recording/record_throughput.sh
// runs it next to dd.
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>

#include "fires/msgs/schema.hpp"
#include "fires/recording/recording.hpp"
#include "fires/runtime/clock.hpp"

using namespace fires;
using namespace fires::runtime;

int main(int argc, char** argv) {
  std::string dir = ".";
  double seconds = 5;
  std::size_t size = 307200 + 96;  // a 640x480 Gray8 CameraFrame
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "fires-bench-recording: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--dir")
      dir = value();
    else if (a == "--seconds")
      seconds = std::stod(value());
    else if (a == "--size")
      size = std::stoul(value());
    else if (a == "-h" || a == "--help") {
      std::printf("usage: fires-bench-recording [--dir DIR] [--seconds S] [--size BYTES]\n");
      return 0;
    } else {
      std::fprintf(stderr, "fires-bench-recording: unknown option '%s' (try --help)\n", a.c_str());
      return 2;
    }
  }
  const std::string path = dir + "/bench-storage-" + std::to_string(::getpid()) + ".db";
  std::uint64_t pushed = 0, waits = 0;
  double ingest_s = 0, total_s = 0;
  recording::WriterProgress p;
  try {
    recording::AsyncRecordingWriter w(path);
    const auto type = std::string("fires.msgs.CameraFrame");
    int ids[2];
    for (int k = 0; k < 2; ++k)
      ids[k] = w.add_topic({k ? "right/frame" : "left/frame", type, msgs::schema_hash(type), msgs::schema_text(type),
                            k ? "right" : "left", ""});
    // A pool of distinct payloads (the writer holds them until stored).
    std::vector<std::shared_ptr<std::vector<std::uint8_t>>> pool;
    for (int k = 0; k < 64; ++k) {
      auto b = std::make_shared<std::vector<std::uint8_t>>(size + 128);
      for (std::size_t i = 0; i < b->size(); ++i) (*b)[i] = static_cast<std::uint8_t>(i * 13 + k);
      pool.push_back(b);
    }
    const auto t0 = now_ns();
    const auto end = t0 + s_to_ns(seconds);
    while (now_ns() < end) {
      const auto& b = pool[pushed % pool.size()];
      recording::PendingMessage m;
      m.topic = ids[pushed % 2];
      m.seq = pushed / 2;
      m.source_ns = m.publish_ns = m.receive_ns = now_ns();
      m.envelope = {b->data(), 128};
      m.payload = {b->data() + 128, size};
      m.owner = b;
      // Back-pressure instead of drops: wait while the queue is at its limit.
      while (w.progress().queued_bytes > (std::size_t{256} << 20)) {
        ++waits;
        ::usleep(200);
      }
      if (!w.push(std::move(m))) {
        std::fprintf(stderr, "fires-bench-recording: the writer refused a message: %s\n", w.error().c_str());
        return 1;
      }
      ++pushed;
    }
    while (w.progress().stored < pushed && !w.failed()) ::usleep(500);
    ingest_s = ns_to_s(now_ns() - t0);
    p = w.progress();
    w.finish();
    total_s = ns_to_s(now_ns() - t0);
  } catch (const recording::RecordingError& e) {
    std::fprintf(stderr, "fires-bench-recording: %s\n", e.what());
    return 1;
  }
  std::error_code ec;
  const auto file_bytes = std::filesystem::file_size(path, ec);
  std::filesystem::remove(path, ec);
  const double mb = static_cast<double>(p.stored_bytes) / 1e6;
  std::printf(
      "storage: %llu messages, %.0f MB in %.2f s = %.0f MB/s, %.0f msgs/s (%.0f MB/s including the final checkpoint); "
      "max commit %.1f ms, %llu commits, %llu producer waits\n",
      static_cast<unsigned long long>(p.stored), mb, ingest_s, mb / ingest_s, static_cast<double>(p.stored) / ingest_s,
      mb / total_s, p.max_commit_s * 1e3, static_cast<unsigned long long>(p.commits),
      static_cast<unsigned long long>(waits));
  std::printf(
      "{\"messages\":%llu,\"bytes\":%llu,\"file_bytes\":%llu,\"ingest_s\":%.4f,\"total_s\":%.4f,\"MBps\":%.2f,"
      "\"MBps_with_checkpoint\":%.2f,\"msgs_per_s\":%.1f,\"max_commit_s\":%.5f,\"dropped\":%llu}\n",
      static_cast<unsigned long long>(p.stored), static_cast<unsigned long long>(p.stored_bytes),
      static_cast<unsigned long long>(file_bytes), ingest_s, total_s, mb / ingest_s, mb / total_s,
      static_cast<double>(p.stored) / ingest_s, p.max_commit_s, static_cast<unsigned long long>(p.overflow + p.lost));
  return 0;
}
