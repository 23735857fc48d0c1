#pragma once
// Minimal streaming JSON writer: the one way the project writes JSON (events.jsonl, ground truth,
// instance tables, --json outputs). JSON is read with yaml-cpp (JSON is valid YAML 1.2 flow), see
// json_reader.h. Numbers are written with enough digits to round-trip.

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace changemon {

class JsonWriter {
 public:
  // pretty: newlines and two-space indent; otherwise one line (for JSON lines).
  explicit JsonWriter(bool pretty = false) : pretty_(pretty) {}

  JsonWriter& beginObject() { return open('{'); }
  JsonWriter& endObject() { return close('}'); }
  JsonWriter& beginArray() { return open('['); }
  JsonWriter& endArray() { return close(']'); }
  JsonWriter& key(const std::string& k);

  JsonWriter& value(const std::string& s);
  JsonWriter& value(const char* s) { return value(std::string(s)); }
  JsonWriter& value(bool b);
  JsonWriter& value(double d);
  JsonWriter& value(float f) { return value(static_cast<double>(f)); }
  JsonWriter& value(int64_t i);
  JsonWriter& value(int32_t i) { return value(static_cast<int64_t>(i)); }
  JsonWriter& value(uint64_t i) { return value(static_cast<int64_t>(i)); }
  JsonWriter& null();
  template <class T>
  JsonWriter& array(const std::vector<T>& xs) {
    beginArray();
    for (const auto& x : xs) value(x);
    return endArray();
  }
  template <class T, size_t N>
  JsonWriter& array(const T (&xs)[N]) {
    beginArray();
    for (const auto& x : xs) value(x);
    return endArray();
  }
  // key + value in one call.
  template <class T>
  JsonWriter& field(const std::string& k, const T& v) {
    key(k);
    return value(v);
  }

  const std::string& str() const { return out_; }

 private:
  JsonWriter& open(char c);
  JsonWriter& close(char c);
  void beforeValue();
  void newline();

  bool pretty_;
  std::string out_;
  std::vector<bool> first_;  // per open container: no element written yet
  bool after_key_ = false;
};

std::string jsonEscape(const std::string& s);

}  // namespace changemon
