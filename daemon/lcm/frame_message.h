#pragma once
// Conversion between the LCM frame message and mapping's plain RawFrame. The only place where
// rgbd_frame_t's fields are read or written, so mapping/ never sees LCM.

#include "daemon/lcm/lcm_types.h"

#include "mapping/core/frame.h"

namespace changemon {

RawFrame toRawFrame(const rgbd_frame_t& msg);
rgbd_frame_t toFrameMessage(const RawFrame& frame);

}  // namespace changemon
