#pragma once
// The append-only event journal `events.jsonl` of a state directory: the durable record of every
// change the daemon announced. An event is assigned the next event_seq, written as one JSON line
// (detection/io/event_json.h) and fsynced before append() reports it durable; only then may it be
// published. Opening recovers after a crash: a torn last line (a kill or power loss in the middle
// of an append) is truncated away and reported, and the last event_seq and, per instance, the
// last change kind are remembered, so sequence numbers continue and the caller can avoid
// announcing the same change of the same instance twice.
//
// A write failure (full disk, file system gone read-only) does not lose the event: it keeps its
// event_seq, stays pending in memory and is written, in order, by the next append() or flush().
// One writer per journal file.

#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "detection/core/change_event.h"

namespace changemon {

struct JournalOpenReport {
  std::string path;
  int64_t events = 0;          // events read back
  int64_t last_event_seq = 0;  // highest event_seq read back
  size_t torn_bytes = 0;       // length of the torn last line that was cut off (0: none)
  // "<path>:<line>: <what>" for every line that could not be used, and the torn tail.
  std::vector<std::string> problems;
};

struct AppendResult {
  bool durable = false;  // this event and every earlier one are on disk
  int64_t event_seq = 0;
  size_t pending = 0;  // events assigned a sequence number but not yet on disk
  std::string error;   // when !durable: the I/O error, naming the file
};

class EventJournal {
 public:
  static constexpr const char* kFileName = "events.jsonl";

  EventJournal() = default;
  ~EventJournal();
  EventJournal(const EventJournal&) = delete;
  EventJournal& operator=(const EventJournal&) = delete;

  // Opens `dir`/events.jsonl (creating the directory and the file as needed) and recovers it.
  // Throws FileError when it can be neither read nor created: the sequence state is then unknown
  // and no event may be numbered; the caller reports it and retries later.
  JournalOpenReport open(const std::string& dir);
  bool isOpen() const { return fd_ >= 0; }
  const std::string& path() const { return path_; }

  // Makes the next event_seq at least last_seq + 1, e.g. from a snapshot's last_event_seq when
  // the journal file was lost or replaced.
  void raiseSequenceFloor(int64_t last_seq);

  // Assigns event.event_seq = last + 1 and writes it with every still-pending event, then fsyncs.
  // Throws std::logic_error when the journal is not open.
  AppendResult append(ChangeEvent& event);
  // Retries writing the pending events (e.g. on a timer while the disk is full).
  AppendResult flush();

  int64_t lastEventSeq() const { return last_seq_; }
  size_t pendingCount() const { return pending_.size(); }
  // The kind of the last event recorded (durable or pending) for an instance.
  std::optional<ChangeKind> lastKind(int64_t instance_id) const;
  // True when the instance's last recorded event has the same kind: announcing `event` would
  // repeat a change already announced (e.g. a removal decided again after a restart).
  bool isDuplicate(const ChangeEvent& event) const;

  void close();

 private:
  void remember(const ChangeEvent& event);

  std::string path_;
  int fd_ = -1;
  int64_t last_seq_ = 0;
  uint64_t durable_size_ = 0;         // file length covered by fsynced, complete lines
  bool dirty_ = false;                // a failed write may have left bytes past durable_size_
  std::vector<std::string> pending_;  // lines (with '\n') not yet durable, in sequence order
  std::unordered_map<int64_t, ChangeKind> last_kind_;
};

}  // namespace changemon
