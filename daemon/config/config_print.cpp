// printConfig(): the configuration as commented YAML, generated from the visit() lists.
#include <algorithm>
#include <cstdio>

#include "daemon/config/app_config.h"
#include "daemon/config/config_load_visitor.h"

namespace changemon {
namespace {

constexpr size_t kWidth = 100;

constexpr const char* kHeader =
    "# changemond configuration (YAML); the documented default is config/changemond.yaml.\n"
    "# Every key is optional: a key left out keeps the default shown here. Override any key\n"
    "# on the command line with --set key.path=value (e.g. --set mapping.resolution=0.05);\n"
    "# `changemond --print-config` prints the effective configuration in this form.\n";

bool isReservedWord(const std::string& s) {
  static const char* const kWords[] = {"true", "false", "yes", "no",   "on",
                                       "off",  "y",     "n",   "null", "~"};
  std::string lower;
  for (char c : s) lower += static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  for (const char* w : kWords)
    if (lower == w) return true;
  return false;
}

// Plain (unquoted) when that can only read back as the same string, in block and flow context.
bool canBePlain(const std::string& s) {
  if (s.empty() || isReservedWord(s) || s.back() == ' ') return false;
  char first = s[0];
  if (!((first >= 'a' && first <= 'z') || (first >= 'A' && first <= 'Z') || first == '_' ||
        first == '/'))
    return false;
  for (char c : s) {
    bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
              c == '_' || c == ' ' || c == '.' || c == '/' || c == '-';
    if (!ok) return false;
  }
  return true;
}

std::string yamlString(const std::string& s) {
  if (canBePlain(s)) return s;
  std::string out = "\"";
  for (size_t i = 0; i < s.size(); ++i) {
    const char ch = s[i];
    unsigned char c = static_cast<unsigned char>(ch);
    // Unicode characters a YAML reader may take as line breaks (NEL, LS, PS) or a byte-order
    // mark: escaped, or they would not read back as themselves.
    if (s.compare(i, 2, "\xc2\x85") == 0) {
      out += "\\u0085";
      ++i;
      continue;
    }
    if (s.compare(i, 3, "\xe2\x80\xa8") == 0 || s.compare(i, 3, "\xe2\x80\xa9") == 0) {
      out += s[i + 2] == '\xa8' ? "\\u2028" : "\\u2029";
      i += 2;
      continue;
    }
    if (s.compare(i, 3, "\xef\xbb\xbf") == 0) {
      out += "\\ufeff";
      i += 2;
      continue;
    }
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (c < 0x20 || c == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\x%02x", c);
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

class PrintVisitor {
 public:
  PrintVisitor(std::string* out, std::string indent) : out_(out), indent_(std::move(indent)) {}

  template <class T>
  std::enable_if_t<std::is_arithmetic_v<T> && !std::is_same_v<T, bool>> field(
      const std::string& name, T& value, const std::string& doc, const std::string& unit, double lo,
      double hi) {
    const bool integral = std::is_integral_v<T>;
    std::string range =
        config_detail::formatNumber(lo, false) + " .. " + config_detail::formatNumber(hi, false);
    comment(doc, (unit.empty() ? "" : unit + ", ") + range);
    entry(name, integral ? std::to_string(static_cast<long long>(value))
                         : config_detail::formatNumber(static_cast<double>(value), true));
  }
  void field(const std::string& name, bool& value, const std::string& doc) {
    comment(doc, "true or false");
    entry(name, value ? "true" : "false");
  }
  void field(const std::string& name, std::string& value, const std::string& doc) {
    comment(doc);
    entry(name, yamlString(value));
  }
  void field(const std::string& name, std::vector<std::string>& value, const std::string& doc) {
    comment(doc, "list");
    std::string list = "[";
    for (size_t i = 0; i < value.size(); ++i) list += (i ? ", " : "") + yamlString(value[i]);
    entry(name, list + "]");
  }
  void choice(const std::string& name, std::string& value, const std::vector<std::string>& allowed,
              const std::string& doc) {
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    comment(doc, "one of: " + list);
    entry(name, yamlString(value));
  }
  template <class Sub>
  void section(const std::string& name, Sub& sub, const std::string& doc = "") {
    if (indent_.empty()) *out_ += "\n";  // top-level sections are set apart
    if (!doc.empty()) comment(doc);
    *out_ += indent_ + name + ":\n";
    PrintVisitor child(out_, indent_ + "  ");
    sub.visit(child);
  }

 private:
  // "# doc (note)", wrapped at word boundaries to the page width; the note (unit and range,
  // allowed values) is kept in one piece.
  void comment(const std::string& doc, const std::string& note = "") {
    std::vector<std::string> words;
    for (size_t pos = 0; pos < doc.size();) {
      size_t end = std::min(doc.find(' ', pos), doc.size());
      if (end > pos) words.push_back(doc.substr(pos, end - pos));
      pos = end + 1;
    }
    if (!note.empty()) words.push_back("(" + note + ")");
    const std::string lead = indent_ + "# ";
    std::string line = lead;
    for (const auto& word : words) {
      if (line.size() > lead.size() && line.size() + 1 + word.size() > kWidth) {
        *out_ += line + "\n";
        line = lead;
      }
      line += (line.size() > lead.size() ? " " : "") + word;
    }
    *out_ += line + "\n";
  }
  void entry(const std::string& name, const std::string& value) {
    *out_ += indent_ + name + ": " + value + "\n";
  }

  std::string* out_;
  std::string indent_;
};

}  // namespace

std::string printConfig(const AppConfig& config) {
  std::string out = kHeader;
  AppConfig copy = config;  // visit() takes fields by reference; printing does not change them
  PrintVisitor printer(&out, "");
  copy.visit(printer);
  return out;
}

}  // namespace changemon
