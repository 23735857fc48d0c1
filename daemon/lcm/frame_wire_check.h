#pragma once
// A bounds check of an encoded rgbd_frame_t before LCM's generated decoder sees it. That decoder
// trusts the message's length fields: it resizes each byte array to its declared length before
// checking that the bytes are there (a 100-byte message can make it allocate 2 GiB per array,
// or ~100 GB for num_segments), and a string of declared length 0 makes it throw. Input from the
// network or from a log file must pass this check first.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "daemon/lcm/lcm_types.h"

namespace changemon {

// Empty when data is exactly one well-formed rgbd_frame_t encoding (fingerprint, every length
// field within the remaining bytes, no trailing bytes); otherwise what is wrong, naming the
// field, e.g. "depth_nbytes 2000000000 > 57 bytes left".
std::string frameWireProblem(const uint8_t* data, size_t size);

// frameWireProblem, then decodeMessage. Returns false and sets *problem when undecodable.
bool decodeFrameMessage(const std::vector<uint8_t>& data, rgbd_frame_t* msg, std::string* problem);

}  // namespace changemon
