#pragma once
// The one way the project writes a file durably: the bytes go to `<path>.tmp.<pid>`, that file
// is fsynced, renamed over `path`, and the directory is fsynced, so after a crash at any moment
// the target holds either the complete old or the complete new content, never a mix.
// Failures (ENOSPC, EACCES, EROFS, a parent that is not a directory ...) throw FileError naming
// the path and the system's reason; the temporary file is removed on failure.

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace changemon {

// An I/O failure on a named path; what() reads "<operation> <path>: <strerror>".
class FileError : public std::runtime_error {
 public:
  FileError(const std::string& operation, const std::string& path, int error_number);
  const std::string& path() const { return path_; }
  int errorNumber() const { return errno_; }

 private:
  std::string path_;
  int errno_;
};

// Replaces `path` with `bytes` atomically and durably (see above). Throws FileError.
void writeFileAtomic(const std::string& path, const std::string& bytes);
// The same with the content given as pieces written one after the other, so that a file
// assembled from large buffers (the state snapshot's sections) needs no copy of them all.
void writeFileAtomic(const std::string& path, const std::vector<std::string_view>& pieces);

// fsyncs a directory so that renames, creations and removals inside it survive a crash.
// Throws FileError.
void fsyncDirectory(const std::string& dir);

// Writes all of `size` bytes to `fd`, retrying on EINTR and short writes. Throws FileError
// (naming `path`) on failure. Shared by the atomic writer and the append-only event journal.
void writeAll(int fd, const char* data, size_t size, const std::string& path);

// Reads a whole file; throws FileError if it cannot be opened or read.
std::string readFileBytes(const std::string& path);

// Creates `dir` and its missing parents (mode 0755); throws FileError naming the path that
// could not be created (e.g. a parent that is a regular file).
void makeDirectories(const std::string& dir);

// The directory part of a path ("." when there is none).
std::string parentDirectory(const std::string& path);

}  // namespace changemon
