// The chaos soak, short: config/sim-tracking.yaml as shipped, recorded with `fires launch
// --record`, while four faults (SIGKILL and SIGSTOP; the SQLite recorder, the curve recorder, the
// fuser and the triangulator) hit it in 50 s. Every fault recovers (a fused pose captured after it
// arrives), curves are drawn again after the last fault, no process of the graph is left, the
// restarted recorders went on in their files, and the recording's counts agree with the
// publishers' (stored + lost + overflow == published == the publisher's own count).
// No timing bound is asserted beyond "recovered within the tool's 30 s give-up": the recovery
// times are the experiment's output (tools/experiments/chaos-soak), not a test's.
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>

#include "fires/test/process.hpp"

using namespace fires;
using nlohmann::json;

TEST_CASE("chaos soak: four faults in 50 s on the recorded tracking graph, all recovered, nothing left") {
  test::TempDir tmp;
  const auto r =
      launch::run_capture({test::bin("chaos-soak"), "--seconds", "50", "--spacing", "7", "--seed", "3", "--nodes",
                           "fires_record,recorder,fuser,triangulator", "--out", tmp.path(), "--json"},
                          170);
  CAPTURE(r.err);
  CAPTURE(r.out);
  REQUIRE(r.exit_code() == 0);
  const auto nl = r.out.rfind('\n', r.out.size() - 2);
  const json j = json::parse(r.out.substr(nl == std::string::npos ? 0 : nl + 1));
  CHECK(j["faults"].get<int>() >= 3);
  CHECK(j["kills"].get<int>() >= 1);
  CHECK(j["stops"].get<int>() >= 1);
  CHECK(j["recovered"] == j["faults"]);
  CHECK(j["curves_after_last_fault"].get<int>() >= 1);
  CHECK(j["leftover_processes"] == 0);
  CHECK(j["counts_consistent"] == true);
  CHECK(j["topics_checked"].get<int>() >= 10);  // the sources' streams at least
  CHECK(j["launcher_exit_code"] == 0);
  CHECK(j["closed_cleanly"] == true);
  // The SQLite recorder was faulted and restarted: the file has a segment per run.
  bool recorder_faulted = false;
  for (const auto& f : j["per_fault"]) recorder_faulted |= f["node"] == "fires_record";
  CHECK(recorder_faulted);
  // Strokes drawn after each recovery became curves again (the tool waits for one before the next fault).
  for (const auto& f : j["per_fault"]) CHECK_MESSAGE(f["curves_after"].get<int>() >= 1, f.dump());
  CHECK(j["segments"].get<int>() >= 2);
  // The restarted curve recorder kept the curves its file held before (it goes on with the file).
  CHECK(j["curve_file_kept"] == true);
  CHECK(j["curves_before_recorder_fault"].get<int>() >= 1);
}
