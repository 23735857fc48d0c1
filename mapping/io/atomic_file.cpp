#include "mapping/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace changemon {

FileError::FileError(const std::string& operation, const std::string& path, int error_number)
    : std::runtime_error(operation + " " + path + ": " + std::strerror(error_number)),
      path_(path),
      errno_(error_number) {}

std::string parentDirectory(const std::string& path) {
  size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

void writeAll(int fd, const char* data, size_t size, const std::string& path) {
  while (size > 0) {
    ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw FileError("write", path, errno);
    }
    if (n == 0) throw FileError("write", path, EIO);
    data += n;
    size -= static_cast<size_t>(n);
  }
}

void fsyncDirectory(const std::string& dir) {
  int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw FileError("open directory", dir, errno);
  if (::fsync(fd) != 0) {
    int e = errno;
    ::close(fd);
    // Some file systems cannot fsync a directory; they give EINVAL and need no directory sync.
    if (e == EINVAL) return;
    throw FileError("fsync directory", dir, e);
  }
  ::close(fd);
}

void writeFileAtomic(const std::string& path, const std::string& bytes) {
  writeFileAtomic(path, std::vector<std::string_view>{bytes});
}

void writeFileAtomic(const std::string& path, const std::vector<std::string_view>& pieces) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw FileError("create", tmp, errno);
  try {
    for (std::string_view piece : pieces) writeAll(fd, piece.data(), piece.size(), tmp);
    if (::fsync(fd) != 0) throw FileError("fsync", tmp, errno);
    if (::close(fd) != 0) {
      fd = -1;
      throw FileError("close", tmp, errno);
    }
    fd = -1;
    if (::rename(tmp.c_str(), path.c_str()) != 0) throw FileError("rename to", path, errno);
  } catch (...) {
    if (fd >= 0) ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  fsyncDirectory(parentDirectory(path));
}

void makeDirectories(const std::string& dir) {
  if (dir.empty()) return;
  struct stat st;
  if (::stat(dir.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) return;
    throw FileError("create directory", dir, ENOTDIR);
  }
  std::string parent = parentDirectory(dir);
  if (parent != dir && parent != "." && parent != "/") makeDirectories(parent);
  if (::mkdir(dir.c_str(), 0755) != 0 && errno != EEXIST) {
    throw FileError("create directory", dir, errno);
  }
}

std::string readFileBytes(const std::string& path) {
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw FileError("open", path, errno);
  std::string out;
  char buf[1 << 16];
  for (;;) {
    ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      int e = errno;
      ::close(fd);
      throw FileError("read", path, e);
    }
    if (n == 0) break;
    out.append(buf, static_cast<size_t>(n));
  }
  ::close(fd);
  return out;
}

}  // namespace changemon
