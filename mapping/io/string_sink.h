#pragma once
// An output stream that writes into a std::string and hands it over by move (take()), so a
// snapshot section exists once while it is built: std::ostringstream::str() returns a copy in
// C++17, and with the sections handed on by copy a state of tens of MB briefly cost two to
// three times its size beside the running map (the daemon saves while it integrates).

#include <ostream>
#include <streambuf>
#include <string>

namespace changemon {

namespace detail {
// The buffer, a base of StringSink so that it is constructed before the std::ostream using it.
struct StringSinkBuffer {
  struct Buffer : std::streambuf {
    std::string bytes;
    int_type overflow(int_type c) override {
      if (!traits_type::eq_int_type(c, traits_type::eof())) bytes.push_back(char(c));
      return traits_type::not_eof(c);
    }
    std::streamsize xsputn(const char* s, std::streamsize n) override {
      bytes.append(s, static_cast<size_t>(n));
      return n;
    }
  } buffer;
};
}  // namespace detail

class StringSink : private detail::StringSinkBuffer, public std::ostream {
 public:
  StringSink() : std::ostream(&buffer) {}
  // The bytes written so far; the sink is empty afterwards.
  std::string take() {
    std::string out = std::move(buffer.bytes);
    buffer.bytes.clear();
    return out;
  }
};

}  // namespace changemon
