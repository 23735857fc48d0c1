#pragma once
// The JSON form of a ChangeEvent: one object per line (events.jsonl: the daemon's journal, the
// evaluation's input, tool output), field names exactly those of change_event_t, `kind` as
// "removed" / "added" / "returned". Every writer and reader of that form goes through here.

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "detection/core/change_event.h"

namespace changemon {

// One JSON object on one line, without the trailing newline. Floats are written with the
// fewest digits that read back to the same float, doubles and integers exactly.
std::string eventToJsonLine(const ChangeEvent& event);

// Throws std::runtime_error naming the field ("bbox_min: expected 3 numbers"). Every field is
// required; unknown extra fields are ignored.
ChangeEvent eventFromJson(const YAML::Node& node);
ChangeEvent eventFromJsonLine(const std::string& line);

// Reads a JSON-lines file of events; blank lines are skipped. Throws std::runtime_error naming
// the file and the line ("events.jsonl:12: kind: expected removed, added or returned ...").
std::vector<ChangeEvent> readEventsJsonl(const std::string& path);

}  // namespace changemon
