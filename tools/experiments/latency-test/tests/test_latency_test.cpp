// latency-test on the real tracking graph for a few seconds: its three figures per rate are
// consistent with their definitions (no timing bound: each is a difference of stamps of the same
// messages, so the ordering holds at any load).
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>

#include "fires/test/process.hpp"

using nlohmann::json;

TEST_CASE("latency-test reports total, after-exposure and pipeline latency with the pipeline split into hops") {
  fires::test::TempDir tmp;
  const auto run =
      fires::test::run_tool("latency-test", {"--rates", "60", "--seconds", "3", "--out", tmp.path(), "--json"}, 150);
  REQUIRE_MESSAGE(run.code == 0, run.output);
  const auto last = run.output.substr(run.output.rfind("\n{") + 1);
  const json j = json::parse(last);
  REQUIRE(j["rates"].size() == 1);
  const json& r = j["rates"][0];
  INFO(r.dump());
  CHECK(r["run"] == 1);
  CHECK(r["preview_messages"].get<int>() > 20);
  // Every preview is traced back to its two frames (the tool subscribes before the drawing starts).
  CHECK(r["pipeline_messages"].get<int>() + r["pipeline_unmatched"].get<int>() == r["preview_messages"].get<int>());
  CHECK(r["pipeline_messages"].get<int>() >= r["preview_messages"].get<int>() * 9 / 10);
  // The later frame is published after both exposures ended, and the tool receives after the
  // preview's publish: pipeline < after exposure < total, for every message and so for the p50.
  const double pipeline = r["pipeline_p50_ms"], after = r["pipeline_added_p50_ms"], total = r["p50_ms"];
  CHECK(pipeline > 0);
  CHECK(pipeline < after);
  CHECK(after < total);
  CHECK(r["pipeline_p99_ms"].get<double>() >= pipeline);
  // Six hops, each measured for every traced preview, none negative at the median.
  REQUIRE(r["hops"].size() == 6);
  for (const auto& h : r["hops"]) {
    CHECK(h["messages"] == r["pipeline_messages"]);
    CHECK(h["p50_ms"].get<double>() >= 0);
  }
  CHECK(r["graph_cpu_s"].get<double>() > 0);
  CHECK(r.contains("load_before"));
  CHECK(r.contains("pipeline_goal_met"));
}
