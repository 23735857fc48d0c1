#pragma once
// Applies one YAML mapping to a config struct through its visit() list. Every problem (unknown
// key, wrong type, out of range, value not allowed) is recorded with where it is (file:line or
// --set) and its key path, and the default is kept, so one load reports all problems at once.

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <limits>
#include <map>
#include <string>
#include <type_traits>
#include <vector>

namespace changemon::config_detail {

// Where the YAML being applied came from.
struct ConfigSource {
  std::string name;       // the file path as given, or "--set"
  bool has_lines = true;  // false for --set values: the name alone says where
};

struct ConfigProblem {
  long line;         // 1-based line in the file; 0 when there is none
  std::string text;  // "where: key.path: what is wrong"
};

// State shared by all visitors of one load.
struct LoadReport {
  std::vector<std::string> known_paths;       // for "did you mean"
  std::vector<ConfigProblem> problems;        // in the order found
  std::map<std::string, std::string> origin;  // key path -> where its value was set
};

class LoadVisitor {
 public:
  // `node` must be a mapping or null (null: nothing to apply).
  LoadVisitor(const YAML::Node& node, std::string prefix, const ConfigSource& source,
              LoadReport* report);

  template <class T>
  std::enable_if_t<std::is_arithmetic_v<T> && !std::is_same_v<T, bool>> field(
      const std::string& name, T& value, const std::string& doc, const std::string& unit, double lo,
      double hi) {
    (void)doc;
    const Entry* e = take(name);
    if (!e) return;
    if constexpr (std::is_integral_v<T>) {
      long long parsed;
      if (!readInteger(*e, &parsed)) return;
      // A bound beyond what T holds would let the cast below wrap.
      lo = std::max(lo, static_cast<double>(std::numeric_limits<T>::lowest()));
      hi = std::min(hi, static_cast<double>(std::numeric_limits<T>::max()));
      if (!inRange(*e, static_cast<double>(parsed), lo, hi, unit)) return;
      value = static_cast<T>(parsed);
    } else {
      double parsed;
      if (!readNumber(*e, &parsed)) return;
      if (!inRange(*e, parsed, lo, hi, unit)) return;
      value = static_cast<T>(parsed);
    }
    accepted(*e);
  }
  void field(const std::string& name, bool& value, const std::string& doc);
  void field(const std::string& name, std::string& value, const std::string& doc);
  void field(const std::string& name, std::vector<std::string>& value, const std::string& doc);
  void choice(const std::string& name, std::string& value, const std::vector<std::string>& allowed,
              const std::string& doc);

  template <class Sub>
  void section(const std::string& name, Sub& sub, const std::string& doc = "") {
    (void)doc;
    const Entry* e = take(name);
    if (!e) return;
    if (e->value.IsNull()) return;  // "mapping:" with every key commented out keeps defaults
    if (!e->value.IsMap()) {
      problem(*e, "expected a section (a mapping of keys), got " + describe(e->value));
      return;
    }
    LoadVisitor child(e->value, e->path, source_, report_);
    sub.visit(child);
    child.finish();
  }

  // Records every key of the mapping that no visit() call asked for.
  void finish();

  // A short description of a value for "expected X, got Y".
  static std::string describe(const YAML::Node& node);

 private:
  struct Entry {
    std::string path;
    YAML::Node key, value;
    bool used = false;
  };

  const Entry* take(const std::string& name);
  void problem(const Entry& e, const std::string& what);
  void problemAt(const YAML::Node& at, const std::string& path, const std::string& what);
  void accepted(const Entry& e);
  std::string where(const YAML::Node& at) const;
  bool readInteger(const Entry& e, long long* out);
  bool readNumber(const Entry& e, double* out);
  bool inRange(const Entry& e, double v, double lo, double hi, const std::string& unit);

  std::string prefix_;
  ConfigSource source_;
  LoadReport* report_;
  std::vector<Entry> entries_;
};

// Formats a double so that it reads back to the same value ("0.02", "5.0", "1e-06").
std::string formatNumber(double v, bool force_decimal_point);

}  // namespace changemon::config_detail
