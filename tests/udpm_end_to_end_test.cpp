// End to end over real LCM multicast (udpm), inside a private network namespace the test
// creates (test::rerunInPrivateNetworkNamespace re-runs it there): `changemon replay` publishes
// a small frames-format scan and this process receives it.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "daemon/lcm/frame_message.h"
#include "daemon/lcm/lcm_types.h"
#include "tests/support/daemon_process.h"
#include "tests/support/test_util.h"

namespace changemon {
namespace {

constexpr int kFrames = 12;
constexpr int kWidth = 16, kHeight = 12;
const char* kUrl = "udpm://239.255.76.68:7668?ttl=0";

// A 7-Scenes style scan: intrinsics, 16-bit depth PNGs (mm) and camera-to-world poses.
void writeFramesScan(const std::string& dir) {
  std::ofstream(dir + "/camera-intrinsics.txt") << "20 0 8\n0 20 6\n0 0 1\n";
  for (int k = 0; k < kFrames; ++k) {
    char name[64];
    cv::Mat depth(kHeight, kWidth, CV_16UC1, cv::Scalar(1000 + 10 * k));
    std::snprintf(name, sizeof name, "/frame-%06d.depth.png", k);
    ASSERT_TRUE(cv::imwrite(dir + name, depth));
    std::snprintf(name, sizeof name, "/frame-%06d.pose.txt", k);
    std::ofstream(dir + name) << "1 0 0 " << 0.1 * k << "\n0 1 0 0\n0 0 1 0\n0 0 0 1\n";
  }
}

TEST(UdpmEndToEnd, ReplayIsReceivedInPrivateNamespace) {
  if (test::rerunInPrivateNetworkNamespace("UdpmEndToEnd.ReplayIsReceivedInPrivateNamespace"))
    return;
  test::TempDir dir;
  writeFramesScan(dir.path());
  const std::string scan = dir.path();
  lcm::LCM lcm(kUrl);
  ASSERT_TRUE(lcm.good());
  std::vector<RawFrame> received;
  struct Handler {
    std::vector<RawFrame>* out;
    void onFrame(const lcm::ReceiveBuffer*, const std::string&, const rgbd_frame_t* msg) {
      out->push_back(toRawFrame(*msg));
    }
  } handler{&received};
  lcm::Subscription* sub = lcm.subscribe("CHANGEMON_FRAMES", &Handler::onFrame, &handler);
  sub->setQueueCapacity(1000);

  std::string cmd = std::string(CHANGEMON_BIN) + " replay " + test::shellQuote(scan) +
                    " --format frames --rate max --session pass1 --rig rigA --lcm-url " +
                    test::shellQuote(kUrl) + " > /dev/null 2>&1";
  std::thread replay([&] { EXPECT_EQ(std::system(cmd.c_str()), 0); });
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (received.size() < kFrames && std::chrono::steady_clock::now() < deadline)
    lcm.handleTimeout(100);
  replay.join();

  ASSERT_EQ(received.size(), static_cast<size_t>(kFrames));
  for (int k = 0; k < kFrames; ++k) {
    const RawFrame& f = received[k];
    EXPECT_EQ(f.seq, k);
    EXPECT_EQ(f.session_id, "pass1");
    EXPECT_EQ(f.rig_id, "rigA");
    EXPECT_EQ(f.depth_camera.width, kWidth);
    EXPECT_DOUBLE_EQ(f.depth_camera.fx, 20.0);
    EXPECT_NEAR(f.world_T_camera[3], 0.1 * k, 1e-12);  // translation x, row-major
    ASSERT_EQ(f.depth_format, 1);                      // uint16 millimetres
    ASSERT_EQ(f.depth.size(), static_cast<size_t>(kWidth * kHeight * 2));
    EXPECT_EQ(f.depth[0] | (f.depth[1] << 8), 1000 + 10 * k);
  }
}

}  // namespace
}  // namespace changemon
