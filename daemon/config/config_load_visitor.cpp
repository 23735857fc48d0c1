#include "daemon/config/config_load_visitor.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "daemon/config/config_keys.h"

namespace changemon::config_detail {
namespace {

std::string joinPath(const std::string& prefix, const std::string& name) {
  return prefix.empty() ? name : prefix + "." + name;
}

// A scalar the user wrote without quotes; quoted scalars are strings, never numbers or bools.
bool isPlainScalar(const YAML::Node& n) { return n.IsScalar() && n.Tag() != "!"; }

bool looksLikeInteger(const std::string& s) {
  size_t i = (!s.empty() && (s[0] == '+' || s[0] == '-')) ? 1 : 0;
  if (i == s.size()) return false;
  for (; i < s.size(); ++i)
    if (s[i] < '0' || s[i] > '9') return false;
  return true;
}

// YAML 1.2 core-schema float syntax, without .inf/.nan: [-+]?(.d+|d+(.d*)?)([eE][-+]?d+)?
bool looksLikeNumber(const std::string& s) {
  size_t i = 0, n = s.size();
  auto digits = [&] {
    size_t start = i;
    while (i < n && s[i] >= '0' && s[i] <= '9') ++i;
    return i - start;
  };
  if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
  size_t mantissa = digits();
  if (i < n && s[i] == '.') {
    ++i;
    mantissa += digits();
  }
  if (mantissa == 0) return false;
  if (i < n && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
    if (digits() == 0) return false;
  }
  return i == n;
}

std::string quoted(const std::string& s) {
  constexpr size_t kMax = 60;
  std::string out = "\"";
  for (size_t i = 0; i < s.size() && i < kMax; ++i) {
    unsigned char c = static_cast<unsigned char>(s[i]);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  if (s.size() > kMax) out += "...";
  return out + "\"";
}

}  // namespace

std::string formatNumber(double v, bool force_decimal_point) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[40];
  for (int precision = 15; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  std::string s = buf;
  if (force_decimal_point && s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

LoadVisitor::LoadVisitor(const YAML::Node& node, std::string prefix, const ConfigSource& source,
                         LoadReport* report)
    : prefix_(std::move(prefix)), source_(source), report_(report) {
  if (!node.IsMap()) return;
  for (const auto& pair : node) {
    // Copies: the iterator's pair is a temporary proxy.
    const YAML::Node key = pair.first;
    const YAML::Node value = pair.second;
    if (!key.IsScalar()) {
      problemAt(key, joinPath(prefix_, "?"), "expected a key name, got " + describe(key));
      continue;
    }
    Entry e{joinPath(prefix_, key.Scalar()), key, value};
    bool duplicate = false;
    for (const auto& other : entries_) {
      if (other.path != e.path) continue;
      problemAt(key, e.path, "duplicate key (first given at " + where(other.key) + ")");
      duplicate = true;
    }
    if (!duplicate) entries_.push_back(std::move(e));
  }
}

const LoadVisitor::Entry* LoadVisitor::take(const std::string& name) {
  for (auto& e : entries_) {
    if (e.path != joinPath(prefix_, name)) continue;
    e.used = true;
    return &e;
  }
  return nullptr;
}

std::string LoadVisitor::where(const YAML::Node& at) const {
  if (!source_.has_lines || at.Mark().is_null()) return source_.name;
  return source_.name + ":" + std::to_string(at.Mark().line + 1);
}

void LoadVisitor::problemAt(const YAML::Node& at, const std::string& path,
                            const std::string& what) {
  long line = source_.has_lines && !at.Mark().is_null() ? at.Mark().line + 1 : 0;
  // "changemond.yaml:12: mapping.resolution: ..." or "--set mapping.resolution: ..."
  report_->problems.push_back(
      {line, where(at) + (source_.has_lines ? ": " : " ") + path + ": " + what});
}

void LoadVisitor::problem(const Entry& e, const std::string& what) {
  problemAt(e.key, e.path, what);
}

void LoadVisitor::accepted(const Entry& e) { report_->origin[e.path] = where(e.key); }

std::string LoadVisitor::describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing (null)";
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a mapping";
  return (node.Tag() == "!" ? "the quoted string " : "") + quoted(node.Scalar());
}

bool LoadVisitor::readInteger(const Entry& e, long long* out) {
  if (!isPlainScalar(e.value) || !looksLikeInteger(e.value.Scalar())) {
    problem(e, "expected an integer, got " + describe(e.value));
    return false;
  }
  errno = 0;
  *out = std::strtoll(e.value.Scalar().c_str(), nullptr, 10);
  if (errno == ERANGE) *out = e.value.Scalar()[0] == '-' ? -(1LL << 62) : (1LL << 62);
  return true;
}

bool LoadVisitor::readNumber(const Entry& e, double* out) {
  if (!isPlainScalar(e.value) || !looksLikeNumber(e.value.Scalar())) {
    problem(e, "expected a number, got " + describe(e.value));
    return false;
  }
  *out = std::strtod(e.value.Scalar().c_str(), nullptr);  // overflow gives inf: out of range
  return true;
}

bool LoadVisitor::inRange(const Entry& e, double v, double lo, double hi, const std::string& unit) {
  if (v >= lo && v <= hi) return true;
  problem(e, e.value.Scalar() + " is out of range [" + formatNumber(lo, false) + ", " +
                 formatNumber(hi, false) + "]" + (unit.empty() ? "" : " (" + unit + ")"));
  return false;
}

void LoadVisitor::field(const std::string& name, bool& value, const std::string&) {
  const Entry* e = take(name);
  if (!e) return;
  static const char* const kTrue[] = {"true", "True", "TRUE", "yes", "Yes",
                                      "YES",  "on",   "On",   "ON"};
  static const char* const kFalse[] = {"false", "False", "FALSE", "no", "No",
                                       "NO",    "off",   "Off",   "OFF"};
  if (isPlainScalar(e->value)) {
    for (const char* t : kTrue)
      if (e->value.Scalar() == t) {
        value = true;
        return accepted(*e);
      }
    for (const char* f : kFalse)
      if (e->value.Scalar() == f) {
        value = false;
        return accepted(*e);
      }
  }
  problem(*e, "expected true or false, got " + describe(e->value));
}

void LoadVisitor::field(const std::string& name, std::string& value, const std::string&) {
  const Entry* e = take(name);
  if (!e) return;
  if (e->value.IsNull()) {
    value.clear();  // "file:" with nothing after it
  } else if (e->value.IsScalar()) {
    value = e->value.Scalar();
  } else {
    problem(*e, "expected a string, got " + describe(e->value));
    return;
  }
  accepted(*e);
}

void LoadVisitor::field(const std::string& name, std::vector<std::string>& value,
                        const std::string&) {
  const Entry* e = take(name);
  if (!e) return;
  if (e->value.IsNull()) {
    value.clear();
    return accepted(*e);
  }
  if (!e->value.IsSequence()) {
    problem(*e, "expected a list of strings (e.g. [book, cup]), got " + describe(e->value));
    return;
  }
  std::vector<std::string> items;
  bool ok = true;
  for (size_t i = 0; i < e->value.size(); ++i) {
    const YAML::Node item = e->value[i];
    if (item.IsScalar()) {
      items.push_back(item.Scalar());
      continue;
    }
    problemAt(item.Mark().is_null() ? e->key : item, e->path + "[" + std::to_string(i) + "]",
              "expected a string, got " + describe(item));
    ok = false;
  }
  if (!ok) return;
  value = std::move(items);
  accepted(*e);
}

void LoadVisitor::choice(const std::string& name, std::string& value,
                         const std::vector<std::string>& allowed, const std::string&) {
  const Entry* e = take(name);
  if (!e) return;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  if (e->value.IsScalar()) {
    for (const auto& a : allowed)
      if (e->value.Scalar() == a) {
        value = a;
        return accepted(*e);
      }
    problem(*e, quoted(e->value.Scalar()) + " is not one of " + list);
    return;
  }
  problem(*e, "expected one of " + list + ", got " + describe(e->value));
}

void LoadVisitor::finish() {
  for (const auto& e : entries_) {
    if (e.used) continue;
    std::string suggestion = closestKey(e.path, report_->known_paths);
    problem(e, "unknown key" + (suggestion.empty() ? "" : " (did you mean " + suggestion + "?)"));
  }
}

}  // namespace changemon::config_detail
