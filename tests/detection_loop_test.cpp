// DetectionLoop: the detectors follow the map's instances, and forget the ones a merge absorbed
// (checked only on frames after the registry erased a record, InstanceRegistry::recordsErased).
#include "detection/detection_loop.h"

#include <gtest/gtest.h>

#include <sstream>

#include "mapping/integration/labelled_map.h"
#include "tests/support/box_frames.h"

namespace changemon {
namespace {

using test::Box;
using test::everyPixelConfig;
using test::renderBoxes;
using test::tableBox;

DecodedFrame frontFrame(const std::vector<Box>& boxes, int64_t t) {
  return renderBoxes(boxes, test::frontView(int(t)), t, t * 1000, "t0", 128, 96, 106.0);
}

TEST(DetectionLoop, AnInstanceAbsorbedByAMergeIsForgottenAlsoAfterARestore) {
  // A keyboard seen first as its two ends (two instances), then whole (one, the older id).
  const Box left{Eigen::Vector3d(0, -0.25, 0.7), Eigen::Vector3d(0.15, -0.1, 0.73), "keyboard"};
  const Box right{Eigen::Vector3d(0, 0.1, 0.7), Eigen::Vector3d(0.15, 0.25, 0.73), "keyboard"};
  const Box whole{Eigen::Vector3d(0, -0.25, 0.7), Eigen::Vector3d(0.15, 0.25, 0.73), "keyboard"};
  for (bool restart : {false, true}) {
    LabelledMap map(everyPixelConfig());
    DetectionLoop loop(DetectionConfig{}, &map, {true, false});
    int64_t t = 0;
    const auto step = [&](const std::vector<Box>& boxes) {
      const DecodedFrame f = frontFrame(boxes, t++);
      map.integrate(f);
      loop.afterIntegrate(f);
    };
    for (int i = 0; i < 3; ++i) step({tableBox(), left});
    for (int i = 0; i < 3; ++i) step({tableBox(), right});
    std::vector<int64_t> tracked;
    for (const auto& s : loop.visibility()->statuses()) tracked.push_back(s.id);
    ASSERT_EQ(tracked.size(), 2u);
    if (restart) {  // the loop's state saved and read back before the merge
      std::stringstream state;
      loop.writeStateTo(state);
      loop.readStateFrom(state);
    }
    step({tableBox(), whole});
    ASSERT_EQ(map.registry().root(uint32_t(tracked[1])), uint32_t(tracked[0]));
    EXPECT_TRUE(loop.visibility()->status(tracked[0]).has_value());
    EXPECT_FALSE(loop.visibility()->status(tracked[1]).has_value()) << "restart " << restart;
    // A frame without a merge keeps it that way.
    step({tableBox(), whole});
    EXPECT_EQ(loop.visibility()->statuses().size(), 1u);
  }
}

}  // namespace
}  // namespace changemon
