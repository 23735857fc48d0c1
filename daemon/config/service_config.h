#pragma once
// Parameters of the daemon's own components (LCM transport, frame queue, state persistence,
// logging), with documented defaults. As in mapping/core/mapping_config.h, visit() lists every
// field once with its documentation, unit and range; the YAML loader and --print-config are
// driven by it.

#include <string>

namespace changemon {

struct LcmConfig {
  // Input and output are separate so a daemon can read a file:// log and publish elsewhere.
  std::string input_url = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=8388608";
  std::string output_url = "udpm://239.255.76.67:7667?ttl=0";
  std::string frames_channel = "CHANGEMON_FRAMES";        // rgbd_frame_t in
  std::string events_channel = "CHANGEMON_EVENTS";        // change_event_t out
  std::string status_channel = "CHANGEMON_STATUS";        // status_t out
  std::string instances_channel = "CHANGEMON_INSTANCES";  // instance_list_t out
  std::string query_channel = "CHANGEMON_QUERY";          // query_t in

  template <class Visitor>
  void visit(Visitor& v) {
    v.field("input_url", input_url,
            "LCM URL frames and queries are received from (udpm://, file://LOG?mode=r, memq://)");
    v.field("output_url", output_url, "LCM URL events, status and instance lists are published to");
    v.field("frames_channel", frames_channel, "channel of incoming rgbd_frame_t messages");
    v.field("events_channel", events_channel, "channel change_event_t messages are published on");
    v.field("status_channel", status_channel, "channel status_t messages are published on");
    v.field("instances_channel", instances_channel,
            "channel instance_list_t messages are published on");
    v.field("query_channel", query_channel,
            "channel of incoming query_t messages (each answered with an instance list)");
  }
};

struct ServiceConfig {
  // Frames waiting for integration; beyond this the oldest is dropped. 128 frames (about 2 s at
  // 60 Hz, ~40 MB at 256x192) absorb the worker's periodic snapshot (about a second for a
  // room at 2 cm), which the worker then catches up on at 3-5 ms per frame.
  int queue_capacity = 128;
  double status_period_s = 1.0;      // s between status_t messages
  double instances_period_s = 10.0;  // s between unsolicited instance lists
  double drain_timeout_s = 5.0;      // s the queue may take to drain on shutdown
  // Whether the end of a file:// input ends the pass: the visits still going on are then
  // decided (parts of instances, the k-NN classifier's session end). A stop (SIGTERM) never
  // does: a restart continues the pass and decides them as an uninterrupted run would. false for
  // a log that is one piece of a longer recording, continued by the next run on the same state.
  bool input_end_ends_pass = true;

  template <class Visitor>
  void visit(Visitor& v) {
    v.field("queue_capacity", queue_capacity,
            "frames waiting for integration; a frame arriving at a full queue is dropped (and "
            "counted)",
            "frames", 1, 10000);
    v.field("status_period_s", status_period_s, "time between status messages", "s", 0.01, 3600.0);
    v.field("instances_period_s", instances_period_s,
            "time between unsolicited instance lists (a query is answered at once)", "s", 0.1,
            86400.0);
    v.field("drain_timeout_s", drain_timeout_s,
            "on shutdown, time the queued frames may take to be integrated before the rest are "
            "dropped",
            "s", 0.0, 600.0);
    v.field("input_end_ends_pass", input_end_ends_pass,
            "the end of a file:// input ends the pass: the parts of instances still in view and "
            "the k-NN session are decided then (a stop never does); false for a log that is one "
            "piece of a longer recording, continued by the next run on the same state");
  }
};

struct StateConfig {
  std::string directory = "/var/lib/changemon";  // map, instances and event counter live here
  double snapshot_period_s = 60.0;               // s between state snapshots
  int keep_generations = 2;                      // snapshots kept (the newest first)

  template <class Visitor>
  void visit(Visitor& v) {
    v.field("directory", directory,
            "directory holding the persistent state (map, instances, event counter)");
    v.field("snapshot_period_s", snapshot_period_s,
            "time between state snapshots (also written on shutdown)", "s", 0.1, 86400.0);
    v.field("keep_generations", keep_generations,
            "snapshots kept; older ones are deleted once a new one is complete", "", 1, 100);
  }
};

struct LoggingConfig {
  std::string level = "info";  // lowest level logged
  std::string file;            // "" = no log file; otherwise a rotating file
  int file_max_mb = 10;        // MiB per log file before it rotates
  int file_count = 3;          // rotated files kept
  bool event_lines = true;     // one readable log line per change event

  template <class Visitor>
  void visit(Visitor& v) {
    v.choice("level", level, {"trace", "debug", "info", "warn", "error"}, "lowest level logged");
    v.field("file", file, "rotating log file, in addition to stderr; empty: none");
    v.field("file_max_mb", file_max_mb, "size of a log file before it rotates", "MiB", 1, 10000);
    v.field("file_count", file_count, "rotated log files kept", "files", 1, 100);
    v.field("event_lines", event_lines, "log one readable line per change event");
  }
};

}  // namespace changemon
