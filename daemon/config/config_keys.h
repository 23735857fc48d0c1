#pragma once
// Key paths of a config struct, collected through its visit() list, and the nearest known key
// to a misspelt one (for "unknown key (did you mean ...?)").

#include <string>
#include <vector>

namespace changemon::config_detail {

// A visitor that records the path of every field and section it is shown.
class KeyCollector {
 public:
  explicit KeyCollector(std::vector<std::string>* paths, std::string prefix = "")
      : paths_(paths), prefix_(std::move(prefix)) {}

  template <class T>
  void field(const std::string& name, T&, const std::string&, const std::string&, double, double) {
    add(name);
  }
  template <class T>
  void field(const std::string& name, T&, const std::string&) {
    add(name);
  }
  void choice(const std::string& name, std::string&, const std::vector<std::string>&,
              const std::string&) {
    add(name);
  }
  template <class Sub>
  void section(const std::string& name, Sub& sub, const std::string& = "") {
    add(name);
    KeyCollector child(paths_, prefix_ + name + ".");
    sub.visit(child);
  }

 private:
  void add(const std::string& name) { paths_->push_back(prefix_ + name); }

  std::vector<std::string>* paths_;
  std::string prefix_;
};

// The known path whose last component is closest to the last component of `unknown` (edit
// distance, case-insensitive, adjacent transpositions count once), preferring the same parent
// section; "" when nothing is close enough to be a plausible typo.
std::string closestKey(const std::string& unknown, const std::vector<std::string>& known);

}  // namespace changemon::config_detail
