#pragma once
// Little-endian binary fields on std::ostream / std::istream, for the map's own state blobs
// (instance registry, view history). Readers throw std::runtime_error naming the field that was
// truncated or out of range, so a corrupt blob is reported instead of crashing.

#include <cstdint>
#include <cstring>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace changemon::binio {

// This code base targets little-endian hosts (x86-64, arm64); the format is little-endian.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "binary_stream assumes little-endian");

template <class T>
void put(std::ostream& os, const T& v) {
  static_assert(std::is_trivially_copyable<T>::value, "put() needs a trivially copyable type");
  os.write(reinterpret_cast<const char*>(&v), sizeof(T));
}

template <class T>
T get(std::istream& is, const char* what) {
  static_assert(std::is_trivially_copyable<T>::value, "get() needs a trivially copyable type");
  T v;
  if (!is.read(reinterpret_cast<char*>(&v), sizeof(T)))
    throw std::runtime_error(std::string("truncated data reading ") + what);
  return v;
}

// A count checked against a bound, so a corrupt one is an error naming it, not an allocation.
template <class T>
T getCount(std::istream& is, const char* what, T max) {
  static_assert(std::is_unsigned<T>::value, "getCount() reads an unsigned count");
  const T n = get<T>(is, what);
  if (n > max) throw std::runtime_error(std::string(what) + ": implausible " + std::to_string(n));
  return n;
}

inline void putString(std::ostream& os, const std::string& s) {
  put<uint32_t>(os, static_cast<uint32_t>(s.size()));
  os.write(s.data(), static_cast<std::streamsize>(s.size()));
}

inline std::string getString(std::istream& is, const char* what, uint32_t max_len = 1u << 20) {
  const uint32_t n = get<uint32_t>(is, what);
  if (n > max_len)
    throw std::runtime_error(std::string("implausible length ") + std::to_string(n) + " of " +
                             what);
  std::string s(n, '\0');
  if (n > 0 && !is.read(s.data(), n))
    throw std::runtime_error(std::string("truncated data reading ") + what);
  return s;
}

template <class T>
void putVector(std::ostream& os, const std::vector<T>& v) {
  static_assert(std::is_trivially_copyable<T>::value, "putVector() needs trivially copyable T");
  put<uint64_t>(os, v.size());
  if (!v.empty())
    os.write(reinterpret_cast<const char*>(v.data()),
             static_cast<std::streamsize>(v.size() * sizeof(T)));
}

template <class T>
std::vector<T> getVector(std::istream& is, const char* what, uint64_t max_count = 1ull << 32) {
  static_assert(std::is_trivially_copyable<T>::value, "getVector() needs trivially copyable T");
  const uint64_t n = get<uint64_t>(is, what);
  if (n > max_count)
    throw std::runtime_error(std::string("implausible element count ") + std::to_string(n) +
                             " of " + what);
  std::vector<T> v(n);
  if (n > 0 &&
      !is.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T))))
    throw std::runtime_error(std::string("truncated data reading ") + what);
  return v;
}

// A 4-byte tag and a version in front of each blob, checked on read.
inline void putHeader(std::ostream& os, const char tag[4], uint32_t version) {
  os.write(tag, 4);
  put<uint32_t>(os, version);
}

inline uint32_t getHeader(std::istream& is, const char tag[4], uint32_t max_version,
                          const char* what) {
  char got[4];
  if (!is.read(got, 4)) throw std::runtime_error(std::string("truncated header of ") + what);
  if (std::memcmp(got, tag, 4) != 0)
    throw std::runtime_error(std::string("not a ") + what + " (bad magic)");
  const uint32_t version = get<uint32_t>(is, what);
  if (version == 0 || version > max_version)
    throw std::runtime_error(std::string("unsupported ") + what + " version " +
                             std::to_string(version));
  return version;
}

}  // namespace changemon::binio
