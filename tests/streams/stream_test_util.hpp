// Helpers of the stream-tool tests: `fires info` summaries, streams read back from recordings.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fires/msgs/messages.hpp"
#include "fires/recording/recording.hpp"
#include "fires/test/support.hpp"

namespace fires::test {

/// Topic rows of `fires info --json` by topic name.
inline std::map<std::string, nlohmann::json> info_topics(const nlohmann::json& info) {
  std::map<std::string, nlohmann::json> out;
  for (const auto& t : info["topics"]) out[t["topic"].get<std::string>()] = t;
  return out;
}

inline std::uint64_t fnv1a(const std::uint8_t* p, std::size_t n) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

/// One topic of a recording, in arrival order.
struct RecordedStream {
  std::vector<std::uint64_t> hashes;
  std::vector<std::vector<std::uint8_t>> payloads;  // only when asked for
  std::vector<std::int64_t> source_ns, publish_ns, receive_ns;
  std::vector<std::string> origins;
  std::size_t size() const { return hashes.size(); }
};

inline RecordedStream read_stream(const std::string& path, const std::string& topic, bool keep_payloads = false) {
  recording::RecordingReader r(path);
  RecordedStream s;
  const auto* t = r.find_topic(topic);
  if (!t) return s;
  auto cur = r.read({t->id}, INT64_MIN, INT64_MAX);
  recording::MessageView v;
  while (cur.next(v)) {
    s.hashes.push_back(fnv1a(v.payload.data(), v.payload.size()));
    if (keep_payloads) s.payloads.emplace_back(v.payload.begin(), v.payload.end());
    s.source_ns.push_back(v.source_ns);
    s.publish_ns.push_back(v.publish_ns);
    s.receive_ns.push_back(v.receive_ns);
    std::vector<std::uint64_t> aligned((v.envelope.size() + 7) / 8);
    std::memcpy(aligned.data(), v.envelope.data(), v.envelope.size());
    const auto* bytes = reinterpret_cast<const std::uint8_t*>(aligned.data());
    const bool ok = msgs::verify<msgs::Envelope>(bytes, v.envelope.size());
    const auto* env = ok ? flatbuffers::GetRoot<msgs::Envelope>(bytes) : nullptr;
    s.origins.push_back(env && env->origin() ? env->origin()->str() : "?");
  }
  return s;
}

/// Quantile q of |a_i − b_i| over consecutive differences of two time series (seconds).
inline double interarrival_error(const std::vector<std::int64_t>& a, const std::vector<std::int64_t>& b, double q,
                                 double* max_out = nullptr) {
  std::vector<double> e;
  for (std::size_t i = 1; i < std::min(a.size(), b.size()); ++i)
    e.push_back(std::abs(static_cast<double>((a[i] - a[i - 1]) - (b[i] - b[i - 1]))) * 1e-9);
  if (e.empty()) return 0;
  std::sort(e.begin(), e.end());
  if (max_out) *max_out = e.back();
  return e[static_cast<std::size_t>(q * static_cast<double>(e.size() - 1))];
}

}  // namespace fires::test
