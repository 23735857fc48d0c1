// The event journal: sequence numbers across reopen, torn-line recovery at every cut, durability
// before append() returns (also under SIGKILL), a full disk without lost or reused sequence
// numbers, and the duplicate-change guard.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <random>
#include <thread>

#include "detection/io/event_journal.h"
#include "detection/io/event_json.h"
#include "mapping/io/atomic_file.h"
#include "tests/support/test_util.h"

namespace changemon {
namespace {

namespace fs = std::filesystem;

ChangeEvent makeEvent(int64_t instance_id, ChangeKind kind, int64_t utime = 1000) {
  ChangeEvent e;
  e.utime = utime;
  e.rig_id = "rig-a";
  e.session_id = "t2";
  e.instance_id = instance_id;
  e.category = "book";
  e.kind = kind;
  e.confidence = 0.875f;
  e.observed_fraction = 0.5f;
  e.contradicted_fraction = 0.25f;
  e.evidence_frames = 12;
  e.voxel_count = 340;
  e.bbox_min = {0.5, 1.0, 0.25};
  e.bbox_max = {0.75, 1.25, 0.5};
  e.last_seen_utime = utime - 500;
  e.first_evidence_utime = utime - 100;
  return e;
}

std::vector<int64_t> seqsOnDisk(const std::string& path) {
  std::vector<int64_t> seqs;
  for (const auto& e : readEventsJsonl(path)) seqs.push_back(e.event_seq);
  return seqs;
}

TEST(EventJournal, SequenceContinuesAfterReopen) {
  test::TempDir dir;
  {
    EventJournal j;
    JournalOpenReport r = j.open(dir / "state");  // directory created
    EXPECT_EQ(r.events, 0);
    EXPECT_EQ(r.last_event_seq, 0);
    for (int i = 0; i < 3; ++i) {
      ChangeEvent e = makeEvent(10 + i, ChangeKind::kRemoved);
      AppendResult a = j.append(e);
      ASSERT_TRUE(a.durable) << a.error;
      EXPECT_EQ(e.event_seq, i + 1);
      EXPECT_EQ(a.event_seq, i + 1);
    }
  }
  EventJournal j;
  JournalOpenReport r = j.open(dir / "state");
  EXPECT_EQ(r.events, 3);
  EXPECT_EQ(r.last_event_seq, 3);
  EXPECT_TRUE(r.problems.empty());
  ChangeEvent e = makeEvent(20, ChangeKind::kAdded);
  ASSERT_TRUE(j.append(e).durable);
  EXPECT_EQ(e.event_seq, 4);
  EXPECT_EQ(seqsOnDisk(j.path()), (std::vector<int64_t>{1, 2, 3, 4}));
  // The line on disk is the event itself.
  std::vector<ChangeEvent> back = readEventsJsonl(j.path());
  EXPECT_EQ(back.back().instance_id, 20);
  EXPECT_EQ(back.back().kind, ChangeKind::kAdded);
  EXPECT_FLOAT_EQ(back.back().confidence, 0.875f);
}

// Cuts the last line at every byte: recovery must keep the complete lines, remove the torn one,
// report it, and number the next event where the torn one would have been.
TEST(EventJournal, TornLastLineIsRemovedAtEveryCut) {
  test::TempDir dir;
  std::string two_lines, third;
  {
    EventJournal j;
    j.open(dir.path());
    ChangeEvent a = makeEvent(1, ChangeKind::kRemoved), b = makeEvent(2, ChangeKind::kRemoved);
    j.append(a);
    j.append(b);
    two_lines = readFileBytes(j.path());
    ChangeEvent c = makeEvent(3, ChangeKind::kAdded);
    c.event_seq = 3;
    third = eventToJsonLine(c) + "\n";
  }
  const std::string path = dir / EventJournal::kFileName;
  for (size_t cut = 1; cut < third.size(); ++cut) {
    writeFileAtomic(path, two_lines + third.substr(0, cut));
    EventJournal j;
    JournalOpenReport r = j.open(dir.path());
    ASSERT_EQ(r.events, 2) << "cut " << cut;
    EXPECT_EQ(r.last_event_seq, 2);
    EXPECT_EQ(r.torn_bytes, cut);
    ASSERT_EQ(r.problems.size(), 1u);
    EXPECT_NE(r.problems[0].find("torn last line"), std::string::npos) << r.problems[0];
    EXPECT_NE(r.problems[0].find(path + ":3"), std::string::npos) << r.problems[0];
    EXPECT_EQ(fs::file_size(path), two_lines.size());
    EXPECT_FALSE(j.lastKind(3).has_value());  // the torn event was never recorded
    ChangeEvent next = makeEvent(4, ChangeKind::kAdded);
    ASSERT_TRUE(j.append(next).durable);
    EXPECT_EQ(next.event_seq, 3);
    ASSERT_EQ(seqsOnDisk(path), (std::vector<int64_t>{1, 2, 3})) << "cut " << cut;
  }
}

TEST(EventJournal, UnreadableMiddleLineIsReportedAndSkipped) {
  test::TempDir dir;
  const std::string path = dir / EventJournal::kFileName;
  ChangeEvent a = makeEvent(1, ChangeKind::kRemoved), b = makeEvent(2, ChangeKind::kRemoved);
  a.event_seq = 1;
  b.event_seq = 5;
  writeFileAtomic(path, eventToJsonLine(a) + "\n{\"utime\": oops}\n\n" + eventToJsonLine(b) + "\n");
  EventJournal j;
  JournalOpenReport r = j.open(dir.path());
  EXPECT_EQ(r.events, 2);
  EXPECT_EQ(r.last_event_seq, 5);
  EXPECT_EQ(r.torn_bytes, 0u);
  ASSERT_EQ(r.problems.size(), 1u);
  EXPECT_NE(r.problems[0].find(path + ":2: unreadable event"), std::string::npos) << r.problems[0];
  ChangeEvent c = makeEvent(3, ChangeKind::kAdded);
  j.append(c);
  EXPECT_EQ(c.event_seq, 6);
}

TEST(EventJournal, UnwritableDirectoryThrowsNamingThePath) {
  test::TempDir dir;
  writeFileAtomic(dir / "file", "x");
  EventJournal j;
  try {
    j.open(dir / "file/state");
    FAIL() << "expected FileError";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find(dir / "file"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(j.isOpen());
  ChangeEvent e = makeEvent(1, ChangeKind::kRemoved);
  EXPECT_THROW(j.append(e), std::logic_error);
}

TEST(EventJournal, SequenceFloorFromASnapshot) {
  test::TempDir dir;
  EventJournal j;
  j.open(dir.path());
  j.raiseSequenceFloor(41);
  j.raiseSequenceFloor(7);  // never lowers
  ChangeEvent e = makeEvent(1, ChangeKind::kRemoved);
  j.append(e);
  EXPECT_EQ(e.event_seq, 42);
}

TEST(EventJournal, DuplicateChangeGuardSurvivesReopen) {
  test::TempDir dir;
  {
    EventJournal j;
    j.open(dir.path());
    ChangeEvent removed = makeEvent(7, ChangeKind::kRemoved);
    EXPECT_FALSE(j.isDuplicate(removed));
    j.append(removed);
    EXPECT_TRUE(j.isDuplicate(makeEvent(7, ChangeKind::kRemoved)));
    EXPECT_FALSE(j.isDuplicate(makeEvent(7, ChangeKind::kReturned)));
    EXPECT_FALSE(j.isDuplicate(makeEvent(8, ChangeKind::kRemoved)));
  }
  EventJournal j;
  j.open(dir.path());
  EXPECT_EQ(j.lastKind(7), ChangeKind::kRemoved);
  EXPECT_TRUE(j.isDuplicate(makeEvent(7, ChangeKind::kRemoved)));
  ChangeEvent back = makeEvent(7, ChangeKind::kReturned);
  j.append(back);
  // Removed again after it came back is a new change, not a repeat.
  EXPECT_FALSE(j.isDuplicate(makeEvent(7, ChangeKind::kRemoved)));
  EXPECT_TRUE(j.isDuplicate(makeEvent(7, ChangeKind::kReturned)));
}

// Full disk, simulated by a file-size limit (EFBIG, the same path as ENOSPC) that lets the first
// failing line be written in part: the events keep their sequence numbers while pending, the
// partial bytes are cut off on the retry, and once space is back everything lands in order.
TEST(EventJournal, FullDiskKeepsEventsPendingAndWritesThemInOrderLater) {
  test::TempDir dir;
  const std::string path = dir / EventJournal::kFileName;
  pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    EventJournal j;
    j.open(dir.path());
    ChangeEvent a = makeEvent(1, ChangeKind::kRemoved), b = makeEvent(2, ChangeKind::kRemoved);
    if (!j.append(a).durable || !j.append(b).durable) _exit(10);
    const off_t size = static_cast<off_t>(fs::file_size(path));
    rlimit lim{static_cast<rlim_t>(size + 40), RLIM_INFINITY};
    setrlimit(RLIMIT_FSIZE, &lim);
    ChangeEvent c = makeEvent(3, ChangeKind::kAdded), d = makeEvent(4, ChangeKind::kAdded);
    AppendResult rc = j.append(c);
    if (rc.durable || rc.event_seq != 3 || rc.pending != 1) _exit(11);
    if (rc.error.find(path) == std::string::npos) _exit(12);
    AppendResult rd = j.append(d);
    if (rd.durable || rd.event_seq != 4 || rd.pending != 2) _exit(13);
    if (!j.isDuplicate(makeEvent(4, ChangeKind::kAdded))) _exit(14);  // pending counts
    lim.rlim_cur = RLIM_INFINITY;
    setrlimit(RLIMIT_FSIZE, &lim);
    AppendResult rf = j.flush();
    if (!rf.durable || rf.pending != 0) _exit(15);
    ChangeEvent e = makeEvent(5, ChangeKind::kRemoved);
    if (!j.append(e).durable || e.event_seq != 5) _exit(16);
    _exit(0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0);
  EXPECT_EQ(seqsOnDisk(path), (std::vector<int64_t>{1, 2, 3, 4, 5}));
  EventJournal j;
  JournalOpenReport r = j.open(dir.path());
  EXPECT_TRUE(r.problems.empty());
  EXPECT_EQ(r.last_event_seq, 5);
}

// A child appends in a loop and reports each durable seq through a pipe; SIGKILL at random
// moments. Every seq reported durable must be on disk, the file must reopen cleanly (a torn tail
// at most), and numbering must continue without gaps.
TEST(EventJournal, SigkillDuringAppendsLosesNothingDurableAndReusesNoSeq) {
  test::TempDir dir;
  std::mt19937_64 rng(6);
  int64_t expected_next = 1;
  int torn = 0;
  for (int round = 0; round < 20; ++round) {
    int fds[2];
    ASSERT_EQ(pipe(fds), 0);
    pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::close(fds[0]);
      EventJournal j;
      j.open(dir.path());
      for (int64_t i = 0;; ++i) {
        ChangeEvent e = makeEvent(i % 50, i % 2 ? ChangeKind::kAdded : ChangeKind::kRemoved);
        if (!j.append(e).durable) _exit(3);
        if (::write(fds[1], &e.event_seq, sizeof e.event_seq) != sizeof e.event_seq) _exit(4);
      }
    }
    ::close(fds[1]);
    // Wait for the first durable append (however slow the disk is), then kill at random.
    int64_t seq = 0, last_reported = expected_next - 1;
    ASSERT_EQ(::read(fds[0], &seq, sizeof seq), static_cast<ssize_t>(sizeof seq));
    last_reported = seq;
    std::this_thread::sleep_for(std::chrono::microseconds(rng() % 20000));
    kill(pid, SIGKILL);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    while (::read(fds[0], &seq, sizeof seq) == sizeof seq) last_reported = seq;
    ::close(fds[0]);

    EventJournal j;
    JournalOpenReport r = j.open(dir.path());
    if (r.torn_bytes > 0) ++torn;
    EXPECT_EQ(r.problems.size(), r.torn_bytes > 0 ? 1u : 0u);
    EXPECT_GE(r.last_event_seq, last_reported) << "a durable event was lost";
    std::vector<int64_t> seqs = seqsOnDisk(j.path());
    for (size_t i = 0; i < seqs.size(); ++i) ASSERT_EQ(seqs[i], int64_t(i + 1));
    expected_next = r.last_event_seq + 1;
  }
  EXPECT_GT(expected_next, 20);  // every round made at least one event durable
  std::printf("SIGKILL rounds: 20, torn tails recovered: %d, events: %lld\n", torn,
              static_cast<long long>(expected_next - 1));
}

}  // namespace
}  // namespace changemon
