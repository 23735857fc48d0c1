// The running sensor check: one report per rig session once enough frames are sampled, the
// measured model beside the configured one, and a mismatch only when they differ by over 1.5x.
#include "mapping/core/sensor_noise_check.h"

#include <gtest/gtest.h>

#include <vector>

#include "tests/support/noisy_plane.h"

namespace changemon {
namespace {

using test::noisyPlane;

// Frames of a session: planes at 0.8-3 m in turn, with noise base + quadratic d^2.
void feedSession(SensorNoiseCheck* check, const std::string& session, int frames, double base,
                 double quadratic, std::mt19937_64& rng) {
  for (int k = 0; k < frames; ++k) {
    DecodedFrame f = noisyPlane(0.8 + 0.2 * (k % 12), base, quadratic, rng);
    f.session_id = session;
    check->observe(f);
  }
}

TEST(SensorNoiseCheck, ReportsEachSessionOnceAndFlagsANoisierSensor) {
  std::mt19937_64 rng(11);
  SensorNoiseCheck check(0.001, 0.0025);  // the defaults
  const int enough = SensorNoiseCheck::kSampleEvery * SensorNoiseCheck::kSamplesPerTry;
  feedSession(&check, "s1", enough - 1, 0.001, 0.0025, rng);
  EXPECT_FALSE(check.takeReport().has_value());  // one sample short
  feedSession(&check, "s1", 1, 0.001, 0.0025, rng);
  std::optional<SensorNoiseReport> matched = check.takeReport();
  ASSERT_TRUE(matched.has_value());
  EXPECT_EQ(matched->session_id, "s1");
  EXPECT_EQ(matched->frames_sampled, SensorNoiseCheck::kSamplesPerTry);
  EXPECT_NEAR(matched->ratio_at_2m, 1.0, 0.15);
  EXPECT_FALSE(matched->mismatch);
  EXPECT_DOUBLE_EQ(matched->configured_quadratic, 0.0025);
  feedSession(&check, "s1", 2 * enough, 0.001, 0.0025, rng);
  EXPECT_FALSE(check.takeReport().has_value());  // once per session

  // A new session of a sensor twice as noisy: reported again, as a mismatch.
  feedSession(&check, "s2", enough, 0.002, 0.005, rng);
  std::optional<SensorNoiseReport> noisy = check.takeReport();
  ASSERT_TRUE(noisy.has_value());
  EXPECT_EQ(noisy->session_id, "s2");
  EXPECT_NEAR(noisy->ratio_at_2m, 2.0, 0.3);
  EXPECT_TRUE(noisy->mismatch);
  EXPECT_NEAR(noisy->measured.quadratic, 0.005, 0.0006);
}

TEST(SensorNoiseCheck, FollowsInterleavedRigsApart) {
  // Two rigs' frames alternate on one bus; the noisy one is flagged, the other is not.
  std::mt19937_64 rng(13);
  SensorNoiseCheck check(0.001, 0.0025);
  const int enough = SensorNoiseCheck::kSampleEvery * SensorNoiseCheck::kSamplesPerTry;
  std::vector<SensorNoiseReport> reports;
  for (int k = 0; k < enough; ++k)
    for (const std::string rig : {"quiet", "noisy"}) {
      const bool noisy = rig == "noisy";
      DecodedFrame f =
          noisyPlane(0.8 + 0.2 * (k % 12), noisy ? 0.002 : 0.001, noisy ? 0.005 : 0.0025, rng);
      f.rig_id = rig;
      f.session_id = "s1";
      check.observe(f);
      while (auto r = check.takeReport()) reports.push_back(*r);
    }
  ASSERT_EQ(reports.size(), 2u);
  EXPECT_EQ(reports[0].rig_id, "quiet");
  EXPECT_FALSE(reports[0].mismatch);
  EXPECT_EQ(reports[1].rig_id, "noisy");
  EXPECT_TRUE(reports[1].mismatch);
}

TEST(SensorNoiseCheck, GivesUpOnASessionWithoutPlanesAtTwoDepths) {
  std::mt19937_64 rng(5);
  SensorNoiseCheck check(0.001, 0.0025);
  const int frames = SensorNoiseCheck::kSampleEvery * SensorNoiseCheck::kSamplesPerTry *
                     (SensorNoiseCheck::kTries + 1);
  for (int k = 0; k < frames; ++k) {
    DecodedFrame f = noisyPlane(1.5, 0.001, 0.0025, rng, 0.0);  // one depth only
    f.session_id = "s1";
    check.observe(f);
  }
  EXPECT_FALSE(check.takeReport().has_value());
}

}  // namespace
}  // namespace changemon
