#pragma once
// Conversion between the LCM event message and detection's plain ChangeEvent: the only place
// where change_event_t's fields are read or written, so detection/ never sees LCM.

#include <string>
#include <vector>

#include "daemon/lcm/lcm_types.h"
#include "detection/core/change_event.h"

namespace changemon {

inline constexpr const char* kDefaultEventsChannel = "CHANGEMON_EVENTS";

change_event_t toEventMessage(const ChangeEvent& event);
// Throws std::runtime_error if the message's kind is none of REMOVED, ADDED, RETURNED.
ChangeEvent toChangeEvent(const change_event_t& msg);

// All change_event_t messages on `channel` of an LCM log, in log order; other channels are
// skipped. Throws std::runtime_error naming the file and the message's index in the log if a
// message on the channel does not decode as change_event_t or has a bad kind.
std::vector<ChangeEvent> readEventsFromLcmLog(const std::string& path,
                                              const std::string& channel = kDefaultEventsChannel);

}  // namespace changemon
