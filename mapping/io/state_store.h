#pragma once
// The durable snapshot of the map and the instance registry in a state directory.
//
// A snapshot is a set of named byte sections ("tree": the .ot bytes, "registry", optional
// "view_history" ...) plus StateMeta; the store knows nothing of the tree or registry types
// (the daemon and `changemon map --state` assemble the sections). Each save writes a new
// generation `state-<generation>.chm` atomically (mapping/io/atomic_file.h) and, once it is
// durable, removes all but the newest `keep_generations`. Loading tries the newest file first and
// falls back generation by generation past truncated, corrupt or foreign files, reporting each.
//
// File layout (all integers little-endian):
//   header (32 bytes): "CHMSTATE" | u32 format version | u32 reserved (0) | u64 payload length |
//                      u32 CRC-32C of the payload | u32 CRC-32C of the preceding 28 header bytes
//   payload: sections, each  u32 name length | name | u64 data length | data.
//            The first section is "meta" (a JSON object, see StateMeta).
// One writer per directory at a time (the daemon, or `changemon map --state`).

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace changemon {

struct StateMeta {
  int64_t next_instance_id = 1;    // ids are never reused, also across restarts
  int64_t last_event_seq = 0;      // the journal's last event_seq when the snapshot was taken
  int64_t last_frame_utime = 0;    // sensor time of the last integrated frame
  int64_t generation = 0;          // assigned by StateStore::save, read back by load
  std::string config_fingerprint;  // of the mapping configuration the map was built with
};

struct StateSnapshot {
  StateMeta meta;
  std::map<std::string, std::string> sections;  // name -> bytes; "meta" is reserved
};

struct SaveResult {
  bool ok = false;
  int64_t generation = 0;
  std::string path;
  size_t bytes = 0;                  // file size written
  std::vector<std::string> removed;  // older generations deleted after the new one was durable
  std::string error;                 // when !ok: what failed, naming the path and the reason
};

struct LoadResult {
  bool loaded = false;  // false: no valid generation (an empty directory, or all rejected)
  StateSnapshot snapshot;
  std::string path;
  int64_t generation = 0;
  // One line per rejected file, newest first: "<path>: <what was wrong>". Non-empty with
  // loaded == true means an older generation was loaded instead of the newest.
  std::vector<std::string> problems;
};

// Thrown by StateStore::decode; what() says what was wrong (without the path).
class StateFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class StateStore {
 public:
  static constexpr uint32_t kFormatVersion = 1;
  static constexpr size_t kHeaderSize = 32;

  explicit StateStore(std::string dir, int keep_generations = 2);

  // Writes the next generation (snapshot.meta.generation is ignored and replaced). Never throws
  // for I/O problems (full disk, unwritable directory): they come back in SaveResult::error and
  // the existing generations stay untouched, so the caller can report and retry.
  SaveResult save(const StateSnapshot& snapshot);

  // The newest generation that reads back intact; see LoadResult.
  LoadResult loadNewestValid() const;

  // Generations present in the directory (valid or not), newest first.
  std::vector<int64_t> generations() const;
  std::string pathFor(int64_t generation) const;
  const std::string& dir() const { return dir_; }

  // The file bytes of a snapshot, and back (throws StateFormatError saying what is wrong).
  static std::string encode(const StateSnapshot& snapshot);
  static StateSnapshot decode(const std::string& bytes);

 private:
  void removeStaleTemporaries() const;

  std::string dir_;
  int keep_generations_;
  int64_t last_generation_ = 0;  // highest generation this store has written or seen
};

}  // namespace changemon
