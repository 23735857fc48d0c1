#pragma once
// The two forms of `changemon eval`'s output: an operator's table and one JSON object. Both
// show the same numbers (change_metrics.h defines them); undefined ratios (0/0) print as "-"
// in the table and null in JSON.

#include <string>

#include "detection/evaluation/change_metrics.h"

namespace changemon::eval {

// Pretty-printed JSON: the totals' keys at the top level (recall_no_change, recall_removed,
// recall_removed_observed, recall_added, recall_added_observed, precision_removed, precision_added,
// f1_*, false_alarms_unobservable, unmatched_events, latency_frames_median, latency_frames_p90,
// latency_ms_*, objects, removed_objects, added_objects, recall_removed_by_visibility,
// recall_added_by_visibility, confusion, ...), then "scenes" (the same keys per scene and per pass
// pair), "unmatched" and "false_alarms" (the events, with their scene and why they are listed).
std::string reportToJson(const EvaluationReport& report);

std::string reportToTable(const EvaluationReport& report);

}  // namespace changemon::eval
