// The generational state store: round trips, generations kept, every kind of damage detected and
// the previous generation loaded instead, and a writer killed with SIGKILL in the middle of saves.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <functional>
#include <random>
#include <thread>

#include "mapping/io/atomic_file.h"
#include "mapping/io/crc32c.h"
#include "mapping/io/state_store.h"
#include "tests/support/test_util.h"

namespace changemon {
namespace {

namespace fs = std::filesystem;

// Deterministic section bytes for a tag, so a loaded snapshot can be checked for consistency.
std::string patternBytes(int64_t tag, size_t size) {
  std::mt19937_64 rng(static_cast<uint64_t>(tag) * 7919 + 1);
  std::string s(size, '\0');
  for (size_t i = 0; i < size; i += 8) {
    uint64_t r = rng();
    for (size_t k = 0; k < 8 && i + k < size; ++k) s[i + k] = static_cast<char>(r >> (8 * k));
  }
  return s;
}

StateSnapshot makeSnapshot(int64_t tag, size_t tree_size = 1000) {
  StateSnapshot s;
  s.meta.next_instance_id = 100 + tag;
  s.meta.last_event_seq = tag;
  s.meta.last_frame_utime = 1'700'000'000'000'000 + tag;
  s.meta.config_fingerprint = "fp-" + std::to_string(tag);
  s.sections["tree"] = patternBytes(tag, tree_size);
  s.sections["registry"] = patternBytes(-tag, 333);
  return s;
}

// True when `snap` is exactly what makeSnapshot(tag, size) produced, tag read from its meta.
bool isConsistent(const StateSnapshot& snap, size_t tree_size) {
  int64_t tag = snap.meta.last_event_seq;
  StateSnapshot want = makeSnapshot(tag, tree_size);
  return snap.meta.next_instance_id == want.meta.next_instance_id &&
         snap.meta.last_frame_utime == want.meta.last_frame_utime &&
         snap.meta.config_fingerprint == want.meta.config_fingerprint &&
         snap.sections == want.sections;
}

TEST(StateStore, RoundTripsSectionsAndMeta) {
  test::TempDir dir;
  StateStore store(dir / "state");  // created on first save
  StateSnapshot s = makeSnapshot(7);
  s.sections["empty"] = "";
  s.sections["view_history"] = std::string("\0\0\xff\n", 4);
  SaveResult saved = store.save(s);
  ASSERT_TRUE(saved.ok) << saved.error;
  EXPECT_EQ(saved.generation, 1);
  EXPECT_EQ(saved.path, dir / "state/state-1.chm");
  EXPECT_EQ(saved.bytes, fs::file_size(saved.path));

  LoadResult loaded = store.loadNewestValid();
  ASSERT_TRUE(loaded.loaded);
  EXPECT_TRUE(loaded.problems.empty());
  EXPECT_EQ(loaded.generation, 1);
  EXPECT_EQ(loaded.snapshot.meta.generation, 1);
  EXPECT_EQ(loaded.snapshot.meta.next_instance_id, 107);
  EXPECT_EQ(loaded.snapshot.meta.last_event_seq, 7);
  EXPECT_EQ(loaded.snapshot.meta.last_frame_utime, 1'700'000'000'000'007);
  EXPECT_EQ(loaded.snapshot.meta.config_fingerprint, "fp-7");
  EXPECT_EQ(loaded.snapshot.sections, s.sections);
  // save() writes the file piece by piece; encode() assembles the same bytes in memory.
  s.meta.generation = 1;
  EXPECT_EQ(readFileBytes(saved.path), StateStore::encode(s));
}

TEST(StateStore, KeepsTheNewestTwoGenerationsAndDeletesOlderOnes) {
  test::TempDir dir;
  StateStore store(dir.path());
  for (int i = 1; i <= 5; ++i) {
    SaveResult r = store.save(makeSnapshot(i));
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_EQ(r.generation, i);
    if (i >= 3) {
      ASSERT_EQ(r.removed.size(), 1u);
      EXPECT_EQ(r.removed[0], store.pathFor(i - 2));
    }
  }
  EXPECT_EQ(store.generations(), (std::vector<int64_t>{5, 4}));
  EXPECT_EQ(store.loadNewestValid().snapshot.meta.last_event_seq, 5);
}

TEST(StateStore, KeepCountIsConfigurable) {
  test::TempDir dir;
  StateStore store(dir.path(), 3);
  for (int i = 1; i <= 6; ++i) ASSERT_TRUE(store.save(makeSnapshot(i)).ok);
  EXPECT_EQ(store.generations(), (std::vector<int64_t>{6, 5, 4}));
}

TEST(StateStore, GenerationsContinueInANewStoreObject) {
  test::TempDir dir;
  ASSERT_TRUE(StateStore(dir.path()).save(makeSnapshot(1)).ok);
  ASSERT_TRUE(StateStore(dir.path()).save(makeSnapshot(2)).ok);
  SaveResult r = StateStore(dir.path()).save(makeSnapshot(3));
  EXPECT_EQ(r.generation, 3);
}

TEST(StateStore, EmptyOrMissingDirectoryLoadsNothingWithoutProblems) {
  test::TempDir dir;
  LoadResult empty = StateStore(dir.path()).loadNewestValid();
  EXPECT_FALSE(empty.loaded);
  EXPECT_TRUE(empty.problems.empty());
  LoadResult missing = StateStore(dir / "nope").loadNewestValid();
  EXPECT_FALSE(missing.loaded);
  EXPECT_TRUE(missing.problems.empty());
}

// Saves generations 1 (tag 1) and 2 (tag 2), lets `damage` spoil generation 2 and expects the
// load to fall back to generation 1 with a problem naming state-2.chm and `reason`.
void expectFallbackAfter(const std::function<void(std::string&)>& damage, const std::string& reason,
                         const std::string& label) {
  test::TempDir dir;
  StateStore store(dir.path());
  ASSERT_TRUE(store.save(makeSnapshot(1)).ok);
  ASSERT_TRUE(store.save(makeSnapshot(2)).ok);
  std::string bytes = readFileBytes(store.pathFor(2));
  damage(bytes);
  writeFileAtomic(store.pathFor(2), bytes);
  LoadResult r = store.loadNewestValid();
  ASSERT_TRUE(r.loaded) << label;
  EXPECT_EQ(r.generation, 1) << label;
  EXPECT_TRUE(isConsistent(r.snapshot, 1000)) << label;
  ASSERT_EQ(r.problems.size(), 1u) << label;
  EXPECT_NE(r.problems[0].find(store.pathFor(2)), std::string::npos) << r.problems[0];
  EXPECT_NE(r.problems[0].find(reason), std::string::npos)
      << label << ": " << r.problems[0] << " (wanted '" << reason << "')";
}

TEST(StateStore, TruncationAtEveryRegionFallsBackToThePreviousGeneration) {
  const size_t full = StateStore::encode(makeSnapshot(2)).size();
  const size_t h = StateStore::kHeaderSize;
  // Inside the magic, the rest of the header, the first byte of the payload, the section table,
  // the middle and the very last byte.
  for (size_t keep : {size_t(0), size_t(1), size_t(7), size_t(8), size_t(20), h - 1, h, h + 1,
                      h + 3, h + 10, full / 2, full - 1}) {
    const std::string reason = "truncated";
    expectFallbackAfter([&](std::string& b) { b.resize(keep); }, reason,
                        "kept " + std::to_string(keep) + " of " + std::to_string(full));
  }
}

TEST(StateStore, FlippedBytesAreDetectedWithTheRightReason) {
  const size_t full = StateStore::encode(makeSnapshot(2)).size();
  struct Case {
    size_t at;
    const char* reason;
  };
  const size_t h = StateStore::kHeaderSize;
  for (const Case& c :
       {Case{0, "wrong magic"}, Case{7, "wrong magic"}, Case{9, "header checksum"},  // version byte
        Case{17, "header checksum"},  // payload length
        Case{25, "header checksum"},  // stored payload checksum
        Case{30, "header checksum"},  // header checksum itself
        Case{h, "payload checksum"}, Case{h + 5, "payload checksum"},
        Case{full / 2, "payload checksum"}, Case{full - 1, "payload checksum"}}) {
    expectFallbackAfter([&](std::string& b) { b[c.at] = static_cast<char>(b[c.at] ^ 0x40); },
                        c.reason, "flipped byte " + std::to_string(c.at));
  }
}

TEST(StateStore, TrailingGarbageIsRejected) {
  expectFallbackAfter([](std::string& b) { b += "xyz"; }, "unexpected bytes", "appended");
}

TEST(StateStore, ForeignFormatVersionIsRejectedByName) {
  // A well-formed header of a future version 2.
  expectFallbackAfter(
      [](std::string& b) {
        b[8] = 2;
        uint32_t crc = crc32c(b.data(), 28);
        for (int i = 0; i < 4; ++i) b[28 + i] = static_cast<char>((crc >> (8 * i)) & 0xFF);
      },
      "format version 2", "version 2");
}

TEST(StateStore, AllGenerationsCorruptLoadsNothingAndReportsEach) {
  test::TempDir dir;
  StateStore store(dir.path());
  ASSERT_TRUE(store.save(makeSnapshot(1)).ok);
  ASSERT_TRUE(store.save(makeSnapshot(2)).ok);
  writeFileAtomic(store.pathFor(1), "garbage that is long enough to hold a header......");
  writeFileAtomic(store.pathFor(2), "");
  LoadResult r = store.loadNewestValid();
  EXPECT_FALSE(r.loaded);
  ASSERT_EQ(r.problems.size(), 2u);
  EXPECT_NE(r.problems[0].find("state-2.chm: truncated"), std::string::npos) << r.problems[0];
  EXPECT_NE(r.problems[1].find("state-1.chm: wrong magic"), std::string::npos) << r.problems[1];
}

TEST(StateStore, ReservedMetaSectionNameIsRefused) {
  test::TempDir dir;
  StateSnapshot s = makeSnapshot(1);
  s.sections["meta"] = "x";
  SaveResult r = StateStore(dir.path()).save(s);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("reserved"), std::string::npos) << r.error;
}

TEST(StateStore, UnwritableDirectoryIsReportedNotThrown) {
  test::TempDir dir;
  writeFileAtomic(dir / "file", "x");
  StateStore store(dir / "file/state");
  SaveResult r = store.save(makeSnapshot(1));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find(dir / "file"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find(std::strerror(ENOTDIR)), std::string::npos) << r.error;
}

// A full disk (simulated by a file-size limit: EFBIG instead of ENOSPC) fails the save, keeps
// the existing generations, and the next save after space came back succeeds without reusing the
// failed generation's number for different content than a reader may have seen.
TEST(StateStore, FullDiskFailsTheSaveAndKeepsOldGenerations) {
  test::TempDir dir;
  StateStore store(dir.path());
  ASSERT_TRUE(store.save(makeSnapshot(1)).ok);
  ASSERT_TRUE(store.save(makeSnapshot(2)).ok);
  pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    rlimit lim{20000, RLIM_INFINITY};
    setrlimit(RLIMIT_FSIZE, &lim);
    SaveResult r = store.save(makeSnapshot(3, 100000));
    int code = r.ok ? 1 : (r.error.find("state-3.chm") == std::string::npos ? 2 : 0);
    lim.rlim_cur = RLIM_INFINITY;
    setrlimit(RLIMIT_FSIZE, &lim);
    SaveResult again = store.save(makeSnapshot(4, 100000));  // the retry, space is back
    if (code == 0 && (!again.ok || again.generation != 3)) code = 3;
    _exit(code);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  LoadResult r = store.loadNewestValid();
  ASSERT_TRUE(r.loaded);
  EXPECT_TRUE(r.problems.empty());
  EXPECT_EQ(r.generation, 3);
  EXPECT_EQ(r.snapshot.meta.last_event_seq, 4);
  EXPECT_EQ(store.generations(), (std::vector<int64_t>{3, 2}));
}

TEST(StateStore, TemporaryOfAKilledWriterIsIgnoredAndCleanedUp) {
  test::TempDir dir;
  StateStore store(dir.path());
  ASSERT_TRUE(store.save(makeSnapshot(1)).ok);
  std::string partial = StateStore::encode(makeSnapshot(2)).substr(0, 50);
  writeFileAtomic(dir / "state-2.chm.tmp.99999", partial);
  LoadResult r = store.loadNewestValid();
  EXPECT_EQ(r.generation, 1);
  EXPECT_TRUE(r.problems.empty());
  ASSERT_TRUE(store.save(makeSnapshot(2)).ok);
  EXPECT_FALSE(fs::exists(dir / "state-2.chm.tmp.99999"));
}

// A child saves 256 KB snapshots in a loop; the parent kills it with SIGKILL after a random delay
// (seeded), then checks that a consistent snapshot always loads and that generations only grow.
TEST(StateStore, SigkillDuringSavesAlwaysLeavesALoadableState) {
  test::TempDir dir;
  constexpr size_t kTreeSize = 256 << 10;
  {
    StateStore store(dir.path());
    ASSERT_TRUE(store.save(makeSnapshot(1, kTreeSize)).ok);
  }
  std::mt19937_64 rng(20261213);
  int64_t last_generation = 1, last_tag = 1;
  int killed_mid_write = 0;
  constexpr int kRounds = 30;
  for (int round = 0; round < kRounds; ++round) {
    pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      StateStore store(dir.path());
      LoadResult start = store.loadNewestValid();
      int64_t tag = start.loaded ? start.snapshot.meta.last_event_seq : 0;
      for (;;) {
        SaveResult r = store.save(makeSnapshot(++tag, kTreeSize));
        if (!r.ok) _exit(3);
      }
    }
    std::this_thread::sleep_for(std::chrono::microseconds(5000 + rng() % 200000));
    for (const auto& e : fs::directory_iterator(dir.path()))
      if (e.path().string().find(".tmp.") != std::string::npos) ++killed_mid_write;
    kill(pid, SIGKILL);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFSIGNALED(status)) << "child exited by itself, status " << status;

    StateStore store(dir.path());
    LoadResult r = store.loadNewestValid();
    ASSERT_TRUE(r.loaded) << "round " << round;
    EXPECT_TRUE(r.problems.empty()) << r.problems[0];
    EXPECT_TRUE(isConsistent(r.snapshot, kTreeSize)) << "round " << round;
    EXPECT_GE(r.generation, last_generation);
    EXPECT_GE(r.snapshot.meta.last_event_seq, last_tag);
    last_generation = r.generation;
    last_tag = r.snapshot.meta.last_event_seq;
    // A kill between the rename and the removal of the oldest generation leaves one extra file;
    // the restarted writer's next save trims back to two.
    SaveResult resumed = store.save(makeSnapshot(++last_tag, kTreeSize));
    ASSERT_TRUE(resumed.ok) << resumed.error;
    EXPECT_GT(resumed.generation, last_generation);
    EXPECT_EQ(store.generations().size(), 2u);
    last_generation = resumed.generation;
  }
  // The kills really hit saves in progress (a temporary existed just before the kill).
  EXPECT_GT(killed_mid_write, 0);
  std::printf("SIGKILL rounds: %d, with a save in progress: %d, last generation %lld\n", kRounds,
              killed_mid_write, static_cast<long long>(last_generation));
}

}  // namespace
}  // namespace changemon
