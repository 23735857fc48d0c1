#include "detection/core/change_event.h"

namespace changemon {

const char* changeKindName(ChangeKind kind) {
  switch (kind) {
    case ChangeKind::kRemoved:
      return "removed";
    case ChangeKind::kAdded:
      return "added";
    case ChangeKind::kReturned:
      return "returned";
  }
  return "unknown";  // only for a value cast from a bad integer
}

std::optional<ChangeKind> parseChangeKind(const std::string& name) {
  if (name == "removed") return ChangeKind::kRemoved;
  if (name == "added") return ChangeKind::kAdded;
  if (name == "returned") return ChangeKind::kReturned;
  return std::nullopt;
}

}  // namespace changemon
