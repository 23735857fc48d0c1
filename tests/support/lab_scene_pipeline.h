#pragma once
// A test fixture for ChangePipeline runs over the simulated lab scene (two clean passes of 90
// frames, generated once per test binary): its frames, running a pipeline over a range of them
// and finishing it, both collecting the events as JSON lines (event_seq is the daemon's, 0
// here), and a snapshot through the StateStore file encoding, as the daemon stores it.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "daemon/lcm/frame_message.h"
#include "daemon/lcm/lcm_log.h"
#include "detection/change_pipeline.h"
#include "detection/io/event_json.h"
#include "mapping/io/state_store.h"
#include "tests/support/daemon_process.h"

namespace changemon::test {

class LabScenePipelineTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (frames_) return;
    TempDir dir;
    const std::string log = simulateLabScene(dir.path());
    ASSERT_FALSE(log.empty());
    frames_ = new std::vector<RawFrame>(framesInLog(log));
  }

  // Events of frames [begin, end).
  static void run(ChangePipeline& p, size_t begin, size_t end, std::vector<std::string>* out) {
    for (size_t i = begin; i < end; ++i)
      for (const ChangeEvent& e : p.process((*frames_)[i]).events)
        out->push_back(eventToJsonLine(e));
  }
  static void finish(ChangePipeline& p, std::vector<std::string>* out) {
    for (const ChangeEvent& e : p.finish()) out->push_back(eventToJsonLine(e));
  }
  static StateSnapshot roundTrip(const StateSnapshot& s) {
    return StateStore::decode(StateStore::encode(s));
  }

  // Kept for the whole binary: both fixtures using it read the same scene.
  static inline std::vector<RawFrame>* frames_ = nullptr;
};

}  // namespace changemon::test
