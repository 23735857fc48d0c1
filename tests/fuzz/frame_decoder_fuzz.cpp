// libFuzzer target for the daemon's frame input path: arbitrary bytes as an encoded
// rgbd_frame_t through frameWireProblem/decodeMessage (decodeFrameMessage), toRawFrame and
// FrameDecoder/decodeFrame. A crash, a sanitizer report, an escaping exception or a broken
// invariant of an accepted frame is a bug. CI runs it through the deterministic smoke driver (ctest
// -R fuzz_frame_decoder, tests/fuzz/fuzz_driver_main.cpp) and for a minute coverage-guided with
// libFuzzer (scripts/fuzz.sh); by hand:
//
//   scripts/fuzz.sh --seconds 300 --target frame_decoder
//
// which builds it (CXX=clang++, -DCHANGEMON_FUZZ=ON, in build-fuzz/), writes the seeds with
// frame_decoder_fuzz_seeds and adds tests/fuzz/regressions/frame_decoder/ to the corpus.
//
// Each input is tried twice: as it is (mostly exercising the fingerprint and length checks) and
// with rgbd_frame_t's fingerprint in front, so mutations reach the fields behind it.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "daemon/lcm/frame_message.h"
#include "daemon/lcm/frame_wire_check.h"
#include "mapping/core/frame_decoder.h"

namespace {

void require(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "invariant broken: %s\n", what);
  std::abort();
}

void checkDecoded(const changemon::RawFrame& raw, const changemon::DecodeResult& r) {
  using namespace changemon;
  if (!r.ok()) {
    require(r.reason != RejectReason::kCount, "rejection without a reason");
    require(!r.detail.empty(), "rejection without a detail");
    return;
  }
  const DecodedFrame& d = *r.frame;
  const size_t pixels = static_cast<size_t>(d.width()) * d.height();
  require(d.width() == raw.depth_camera.width && d.height() == raw.depth_camera.height, "size");
  require(d.depth_m.size() == pixels && d.confidence.size() == pixels &&
              d.segment_index.size() == pixels,
          "per-pixel arrays must have width*height entries");
  int64_t invalid = 0;
  for (size_t i = 0; i < pixels; ++i) {
    require(d.depth_m[i] >= 0 && std::isfinite(d.depth_m[i]), "depth must be finite, >= 0");
    invalid += d.depth_m[i] == 0;
    require(d.confidence[i] <= kConfidenceHigh, "confidence level out of range");
    require(
        d.segment_index[i] >= -1 && d.segment_index[i] < static_cast<int64_t>(d.segments.size()),
        "segment index out of range");
  }
  require(invalid == d.invalid_depth_pixels, "invalid_depth_pixels miscounted");
  require(d.world_T_camera.matrix().allFinite(), "pose must be finite");
}

// Through FrameDecoder, the daemon's path: decodeFrame's verdict, counted once under a named
// reason; after an accepted frame the rig's clock accepts the same utime again and rejects an
// earlier one.
void checkStream(const changemon::RawFrame& raw) {
  using namespace changemon;
  FrameDecoder decoder;
  const DecodeResult r = decoder.decode(raw);
  checkDecoded(raw, r);
  require(decoder.accepted() + decoder.rejected() == 1, "a frame must be counted once");
  if (!r.ok()) {
    require(std::strcmp(rejectReasonName(r.reason), "unknown_reason") != 0, "unnamed reason");
    require(decoder.rejectCount(r.reason) == 1, "rejection counted under another reason");
    return;
  }
  require(decoder.decode(raw).ok(), "an equal utime must be accepted");
  if (raw.utime == std::numeric_limits<int64_t>::min()) return;
  RawFrame earlier = raw;
  --earlier.utime;
  const DecodeResult back = decoder.decode(earlier);
  require(!back.ok() && back.reason == RejectReason::kTimeWentBackwards,
          "an earlier utime of the same rig must be rejected");
  require(decoder.rigClocks().at(raw.rig_id) == raw.utime, "a rejected frame moved the clock");
}

void decodeBytes(const std::vector<uint8_t>& bytes) {
  changemon::rgbd_frame_t msg;
  std::string problem;
  if (!changemon::decodeFrameMessage(bytes, &msg, &problem)) {
    require(!problem.empty(), "undecodable message without a problem");
    return;
  }
  const changemon::RawFrame raw = changemon::toRawFrame(msg);
  checkStream(raw);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<uint8_t> bytes(data, data + size);
  decodeBytes(bytes);
  const uint64_t hash = static_cast<uint64_t>(changemon::rgbd_frame_t::getHash());
  std::vector<uint8_t> typed(8);
  for (int i = 0; i < 8; ++i) typed[i] = static_cast<uint8_t>(hash >> (56 - 8 * i));
  typed.insert(typed.end(), data, data + size);
  decodeBytes(typed);
  return 0;
}
