#include "detection/io/event_journal.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <stdexcept>

#include "detection/io/event_json.h"
#include "mapping/io/atomic_file.h"

namespace changemon {

EventJournal::~EventJournal() { close(); }

void EventJournal::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void EventJournal::remember(const ChangeEvent& event) {
  last_kind_[event.instance_id] = event.kind;
}

JournalOpenReport EventJournal::open(const std::string& dir) {
  close();
  pending_.clear();
  last_kind_.clear();
  last_seq_ = 0;
  dirty_ = false;
  path_ = dir + "/" + kFileName;

  JournalOpenReport report;
  report.path = path_;
  makeDirectories(dir);
  int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw FileError("open", path_, errno);
  std::string bytes;
  try {
    bytes = readFileBytes(path_);
  } catch (...) {
    ::close(fd);
    throw;
  }

  size_t at = 0, line_no = 0;
  while (at < bytes.size()) {
    size_t nl = bytes.find('\n', at);
    if (nl == std::string::npos) break;  // the unterminated tail, handled below
    ++line_no;
    std::string line = bytes.substr(at, nl - at);
    at = nl + 1;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    try {
      ChangeEvent e = eventFromJsonLine(line);
      if (e.event_seq <= last_seq_) {
        report.problems.push_back(path_ + ":" + std::to_string(line_no) + ": event_seq " +
                                  std::to_string(e.event_seq) + " does not follow " +
                                  std::to_string(last_seq_));
      }
      last_seq_ = std::max(last_seq_, e.event_seq);
      remember(e);
      ++report.events;
    } catch (const std::exception& err) {
      report.problems.push_back(path_ + ":" + std::to_string(line_no) +
                                ": unreadable event, skipped: " + err.what());
    }
  }
  if (at < bytes.size()) {
    // A crash in the middle of an append: that event never became durable, so it was never
    // published; cut it off so the next line starts on a line boundary.
    report.torn_bytes = bytes.size() - at;
    if (::ftruncate(fd, static_cast<off_t>(at)) != 0 || ::fsync(fd) != 0) {
      int e = errno;
      ::close(fd);
      throw FileError("truncate torn last line of", path_, e);
    }
    report.problems.push_back(path_ + ":" + std::to_string(line_no + 1) + ": torn last line (" +
                              std::to_string(report.torn_bytes) +
                              " bytes, a crash mid-append) removed");
  }
  durable_size_ = at;
  fd_ = fd;
  try {
    fsyncDirectory(dir);  // the file's directory entry, if it was just created
  } catch (...) {
    close();
    throw;
  }
  report.last_event_seq = last_seq_;
  return report;
}

void EventJournal::raiseSequenceFloor(int64_t last_seq) {
  last_seq_ = std::max(last_seq_, last_seq);
}

AppendResult EventJournal::append(ChangeEvent& event) {
  if (fd_ < 0) throw std::logic_error("EventJournal::append before a successful open()");
  event.event_seq = last_seq_ + 1;
  pending_.push_back(eventToJsonLine(event) + "\n");
  last_seq_ = event.event_seq;
  remember(event);
  AppendResult r = flush();
  r.event_seq = event.event_seq;
  return r;
}

AppendResult EventJournal::flush() {
  AppendResult r;
  r.event_seq = last_seq_;
  if (fd_ < 0) {
    r.pending = pending_.size();
    r.error = "journal " + path_ + " is not open";
    return r;
  }
  if (pending_.empty()) {
    r.durable = true;
    return r;
  }
  std::string buf;
  for (const auto& line : pending_) buf += line;
  try {
    // Drop whatever a failed attempt left past the last complete line.
    if (dirty_ && ::ftruncate(fd_, static_cast<off_t>(durable_size_)) != 0) {
      throw FileError("truncate", path_, errno);
    }
    dirty_ = true;
    const char* p = buf.data();
    size_t left = buf.size();
    off_t offset = static_cast<off_t>(durable_size_);
    while (left > 0) {
      ssize_t n = ::pwrite(fd_, p, left, offset);
      if (n < 0) {
        if (errno == EINTR) continue;
        throw FileError("append to", path_, errno);
      }
      if (n == 0) throw FileError("append to", path_, EIO);
      p += n;
      left -= static_cast<size_t>(n);
      offset += n;
    }
    if (::fsync(fd_) != 0) throw FileError("fsync", path_, errno);
  } catch (const FileError& e) {
    r.pending = pending_.size();
    r.error = e.what();
    return r;
  }
  durable_size_ += buf.size();
  dirty_ = false;
  pending_.clear();
  r.durable = true;
  return r;
}

std::optional<ChangeKind> EventJournal::lastKind(int64_t instance_id) const {
  auto it = last_kind_.find(instance_id);
  if (it == last_kind_.end()) return std::nullopt;
  return it->second;
}

bool EventJournal::isDuplicate(const ChangeEvent& event) const {
  auto kind = lastKind(event.instance_id);
  return kind && *kind == event.kind;
}

}  // namespace changemon
