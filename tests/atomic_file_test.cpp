// The durable file writer: content, replacement, and errors that name the path and the reason.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstring>
#include <filesystem>

#include "mapping/io/atomic_file.h"
#include "mapping/io/crc32c.h"
#include "tests/support/test_util.h"

namespace changemon {
namespace {

namespace fs = std::filesystem;

// Files in `dir` whose name contains ".tmp." (left-over temporaries).
int countTemporaries(const std::string& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) ++n;
  return n;
}

TEST(AtomicFile, WritesNewFileWithExactBytes) {
  test::TempDir dir;
  std::string bytes("a\0b\nc", 5);
  writeFileAtomic(dir / "out.bin", bytes);
  EXPECT_EQ(readFileBytes(dir / "out.bin"), bytes);
  EXPECT_EQ(countTemporaries(dir.path()), 0);
}

TEST(AtomicFile, PiecesAreWrittenInOrderAsOneFile) {
  test::TempDir dir;
  const std::string big(300000, 'q');  // more than one write() may take at once
  const std::string tail("\0end", 4);
  writeFileAtomic(dir / "pieces.bin", std::vector<std::string_view>{"head:", "", big, tail});
  EXPECT_EQ(readFileBytes(dir / "pieces.bin"), "head:" + big + tail);
  EXPECT_EQ(countTemporaries(dir.path()), 0);
}

TEST(AtomicFile, ReplacesExistingFile) {
  test::TempDir dir;
  writeFileAtomic(dir / "f", std::string(10000, 'x'));
  writeFileAtomic(dir / "f", "short");
  EXPECT_EQ(readFileBytes(dir / "f"), "short");
  EXPECT_EQ(fs::file_size(dir / "f"), 5u);
  EXPECT_EQ(countTemporaries(dir.path()), 0);
}

TEST(AtomicFile, ParentThatIsARegularFileIsReportedWithPathAndReason) {
  test::TempDir dir;
  writeFileAtomic(dir / "plain", "x");
  const std::string target = dir / "plain/sub.txt";
  try {
    writeFileAtomic(target, "data");
    FAIL() << "expected FileError";
  } catch (const FileError& e) {
    std::string what = e.what();
    EXPECT_NE(what.find(target), std::string::npos) << what;
    EXPECT_NE(what.find(std::strerror(ENOTDIR)), std::string::npos) << what;
    EXPECT_EQ(e.errorNumber(), ENOTDIR);
  }
}

TEST(AtomicFile, MissingParentIsReported) {
  test::TempDir dir;
  const std::string target = dir / "no/such/dir/f";
  try {
    writeFileAtomic(target, "data");
    FAIL() << "expected FileError";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find(target), std::string::npos) << e.what();
    EXPECT_EQ(e.errorNumber(), ENOENT);
  }
}

TEST(AtomicFile, TargetThatIsADirectoryFailsAndLeavesNoTemporary) {
  test::TempDir dir;
  fs::create_directories(dir / "target/inner");
  EXPECT_THROW(writeFileAtomic(dir / "target", "data"), FileError);
  EXPECT_TRUE(fs::is_directory(dir / "target/inner"));
  EXPECT_EQ(countTemporaries(dir.path()), 0);
}

// A file-size limit makes write() fail with EFBIG part-way, the way a full disk fails with
// ENOSPC: the old content must survive, no temporary may remain, and the error names the file.
TEST(AtomicFile, WriteFailurePartWayKeepsOldContent) {
  test::TempDir dir;
  const std::string target = dir / "state";
  writeFileAtomic(target, "old content");
  pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    rlimit lim{4096, RLIM_INFINITY};
    setrlimit(RLIMIT_FSIZE, &lim);
    int code = 0;
    try {
      writeFileAtomic(target, std::string(100000, 'n'));
      code = 1;  // must not succeed
    } catch (const FileError& e) {
      if (std::string(e.what()).find(target) == std::string::npos) code = 2;
      if (e.errorNumber() != EFBIG) code = 3;
    }
    _exit(code);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_EQ(readFileBytes(target), "old content");
  EXPECT_EQ(countTemporaries(dir.path()), 0);
}

TEST(AtomicFile, FsyncDirectoryOfMissingDirectoryNamesIt) {
  test::TempDir dir;
  fsyncDirectory(dir.path());  // an existing one works
  try {
    fsyncDirectory(dir / "missing");
    FAIL() << "expected FileError";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find(dir / "missing"), std::string::npos);
  }
}

TEST(AtomicFile, MakeDirectoriesCreatesNestedAndRejectsAFileInTheWay) {
  test::TempDir dir;
  makeDirectories(dir / "a/b/c");
  EXPECT_TRUE(fs::is_directory(dir / "a/b/c"));
  makeDirectories(dir / "a/b/c");  // exists: fine
  writeFileAtomic(dir / "a/file", "x");
  EXPECT_THROW(makeDirectories(dir / "a/file/d"), FileError);
}

TEST(AtomicFile, ReadOfMissingFileNamesIt) {
  test::TempDir dir;
  try {
    readFileBytes(dir / "nope");
    FAIL();
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find(dir / "nope"), std::string::npos);
    EXPECT_EQ(e.errorNumber(), ENOENT);
  }
}

TEST(Crc32c, MatchesTheStandardCheckValueAndChains) {
  EXPECT_EQ(crc32c(std::string("123456789")), 0xE3069283u);
  EXPECT_EQ(crc32c(std::string()), 0u);
  uint32_t part = crc32c("12345", 5);
  EXPECT_EQ(crc32c("6789", 4, part), 0xE3069283u);
}

}  // namespace
}  // namespace changemon
