#include "mapping/io/state_store.h"

#include <dirent.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <string_view>

#include "mapping/io/atomic_file.h"
#include "mapping/io/crc32c.h"
#include "mapping/io/json_fields.h"
#include "mapping/io/json_reader.h"
#include "mapping/io/json_writer.h"

namespace changemon {
namespace {

constexpr char kMagic[8] = {'C', 'H', 'M', 'S', 'T', 'A', 'T', 'E'};
constexpr const char* kFilePrefix = "state-";
constexpr const char* kFileSuffix = ".chm";
constexpr const char* kMetaSection = "meta";

void putU32(std::string& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out += static_cast<char>((v >> (8 * i)) & 0xFF);
}
void putU64(std::string& out, uint64_t v) {
  for (int i = 0; i < 8; ++i) out += static_cast<char>((v >> (8 * i)) & 0xFF);
}
uint32_t getU32(const std::string& in, size_t at) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= uint32_t(static_cast<unsigned char>(in[at + i])) << (8 * i);
  return v;
}
uint64_t getU64(const std::string& in, size_t at) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= uint64_t(static_cast<unsigned char>(in[at + i])) << (8 * i);
  return v;
}

std::string encodeMeta(const StateMeta& m) {
  JsonWriter w;
  w.beginObject()
      .field("next_instance_id", m.next_instance_id)
      .field("last_event_seq", m.last_event_seq)
      .field("last_frame_utime", m.last_frame_utime)
      .field("generation", m.generation)
      .field("config_fingerprint", m.config_fingerprint)
      .endObject();
  return w.str();
}

// The file as pieces: the header, then per section its framing (name length, name, data
// length) and a view of its data, which stays where the snapshot holds it. A snapshot of the map
// is tens of MB; writing the pieces one after the other keeps no second copy of it resident
// while the daemon saves (the payload's CRC runs over the pieces in order).
class EncodedState {
 public:
  EncodedState(const StateSnapshot& snapshot, int64_t generation) {
    StateMeta meta = snapshot.meta;
    meta.generation = generation;
    meta_text_ = encodeMeta(meta);
    framing_.reserve(snapshot.sections.size() + 1);
    pieces_.reserve(2 * snapshot.sections.size() + 3);
    pieces_.emplace_back();  // the header, once the payload's CRC is known
    addSection(kMetaSection, meta_text_);
    for (const auto& [name, data] : snapshot.sections) {
      if (name == kMetaSection)
        throw std::invalid_argument("state section name 'meta' is reserved");
      addSection(name, data);
    }
    uint32_t payload_crc = 0;
    for (size_t i = 1; i < pieces_.size(); ++i)
      payload_crc = crc32c(pieces_[i].data(), pieces_[i].size(), payload_crc);
    header_.assign(kMagic, sizeof kMagic);
    putU32(header_, StateStore::kFormatVersion);
    putU32(header_, 0);
    putU64(header_, payload_size_);
    putU32(header_, payload_crc);
    putU32(header_, crc32c(header_.data(), header_.size()));
    pieces_[0] = header_;
  }
  EncodedState(const EncodedState&) = delete;  // pieces_ points into framing_ and header_
  EncodedState& operator=(const EncodedState&) = delete;

  const std::vector<std::string_view>& pieces() const { return pieces_; }
  size_t size() const { return header_.size() + payload_size_; }

 private:
  void addSection(const std::string& name, const std::string& data) {
    std::string& framing = framing_.emplace_back();
    putU32(framing, static_cast<uint32_t>(name.size()));
    framing += name;
    putU64(framing, data.size());
    pieces_.emplace_back(framing);
    pieces_.emplace_back(data);
    payload_size_ += framing.size() + data.size();
  }

  std::string header_, meta_text_;
  std::vector<std::string> framing_;  // reserved up front: pieces_ holds views of its strings
  std::vector<std::string_view> pieces_;
  uint64_t payload_size_ = 0;
};

StateMeta decodeMeta(const std::string& text) {
  StateMeta m;
  try {
    YAML::Node n = parseJson(text);
    json::expectObject(n, "meta");
    m.next_instance_id =
        json::asInt64(json::member(n, "meta", "next_instance_id"), "meta.next_instance_id");
    m.last_event_seq =
        json::asInt64(json::member(n, "meta", "last_event_seq"), "meta.last_event_seq");
    m.last_frame_utime =
        json::asInt64(json::member(n, "meta", "last_frame_utime"), "meta.last_frame_utime");
    m.generation = json::asInt64(json::member(n, "meta", "generation"), "meta.generation");
    m.config_fingerprint =
        json::asString(json::member(n, "meta", "config_fingerprint"), "meta.config_fingerprint");
  } catch (const std::exception& e) {
    throw StateFormatError(std::string("bad meta section: ") + e.what());
  }
  return m;
}

// "state-17.chm" -> 17; -1 for any other name (temporaries included).
int64_t generationOfName(const std::string& name) {
  const size_t prefix = std::strlen(kFilePrefix), suffix = std::strlen(kFileSuffix);
  if (name.size() <= prefix + suffix || name.compare(0, prefix, kFilePrefix) != 0 ||
      name.compare(name.size() - suffix, suffix, kFileSuffix) != 0) {
    return -1;
  }
  std::string digits = name.substr(prefix, name.size() - prefix - suffix);
  if (digits.empty() || digits.size() > 18 ||
      !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return -1;
  }
  return std::stoll(digits);
}

// Names in `dir`; an empty list when the directory does not exist.
std::vector<std::string> listDirectory(const std::string& dir) {
  std::vector<std::string> names;
  DIR* d = ::opendir(dir.c_str());
  if (!d) return names;
  while (dirent* e = ::readdir(d)) names.emplace_back(e->d_name);
  ::closedir(d);
  return names;
}

}  // namespace

StateStore::StateStore(std::string dir, int keep_generations)
    : dir_(std::move(dir)), keep_generations_(std::max(1, keep_generations)) {}

std::string StateStore::pathFor(int64_t generation) const {
  return dir_ + "/" + kFilePrefix + std::to_string(generation) + kFileSuffix;
}

std::vector<int64_t> StateStore::generations() const {
  std::vector<int64_t> gens;
  for (const auto& name : listDirectory(dir_)) {
    int64_t g = generationOfName(name);
    if (g >= 0) gens.push_back(g);
  }
  std::sort(gens.rbegin(), gens.rend());
  return gens;
}

std::string StateStore::encode(const StateSnapshot& snapshot) {
  const EncodedState encoded(snapshot, snapshot.meta.generation);
  std::string out;
  out.reserve(encoded.size());
  for (std::string_view piece : encoded.pieces()) out.append(piece);
  return out;
}

StateSnapshot StateStore::decode(const std::string& bytes) {
  if (bytes.size() < kHeaderSize) {
    throw StateFormatError("truncated: " + std::to_string(bytes.size()) +
                           " bytes, shorter than the " + std::to_string(kHeaderSize) +
                           "-byte header");
  }
  if (bytes.compare(0, sizeof kMagic, kMagic, sizeof kMagic) != 0) {
    throw StateFormatError("wrong magic: not a changemon state file");
  }
  if (getU32(bytes, 28) != crc32c(bytes.data(), 28)) {
    throw StateFormatError("header checksum mismatch: corrupt header");
  }
  const uint32_t version = getU32(bytes, 8);
  if (version != kFormatVersion) {
    throw StateFormatError("format version " + std::to_string(version) +
                           ", this build reads version " + std::to_string(kFormatVersion));
  }
  const uint64_t payload_size = getU64(bytes, 16);
  const uint64_t have = bytes.size() - kHeaderSize;
  if (have < payload_size) {
    throw StateFormatError("truncated: header announces " + std::to_string(payload_size) +
                           " payload bytes, the file has " + std::to_string(have));
  }
  if (have > payload_size) {
    throw StateFormatError(std::to_string(have - payload_size) +
                           " unexpected bytes after the payload");
  }
  const uint32_t stored = getU32(bytes, 24);
  const uint32_t computed = crc32c(bytes.data() + kHeaderSize, payload_size);
  if (stored != computed) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "payload checksum mismatch (stored %08x, computed %08x)", stored,
                  computed);
    throw StateFormatError(buf);
  }

  StateSnapshot snap;
  bool have_meta = false;
  size_t at = kHeaderSize;
  auto need = [&](uint64_t n, const char* what) {
    if (bytes.size() - at < n) {
      throw StateFormatError(std::string("section table corrupt: ") + what + " at offset " +
                             std::to_string(at) + " runs past the end");
    }
  };
  while (at < bytes.size()) {
    need(4, "name length");
    uint32_t name_len = getU32(bytes, at);
    at += 4;
    need(name_len, "name");
    std::string name = bytes.substr(at, name_len);
    at += name_len;
    need(8, "data length");
    uint64_t data_len = getU64(bytes, at);
    at += 8;
    need(data_len, "data");
    std::string data = bytes.substr(at, data_len);
    at += data_len;
    if (name == kMetaSection) {
      snap.meta = decodeMeta(data);
      have_meta = true;
    } else if (!snap.sections.emplace(name, std::move(data)).second) {
      throw StateFormatError("section '" + name + "' appears twice");
    }
  }
  if (!have_meta) throw StateFormatError("no meta section");
  return snap;
}

void StateStore::removeStaleTemporaries() const {
  // Left behind by a writer killed mid-save; never loaded, safe to drop.
  for (const auto& name : listDirectory(dir_)) {
    if (name.compare(0, std::strlen(kFilePrefix), kFilePrefix) == 0 &&
        name.find(std::string(kFileSuffix) + ".tmp.") != std::string::npos) {
      ::unlink((dir_ + "/" + name).c_str());
    }
  }
}

SaveResult StateStore::save(const StateSnapshot& snapshot) {
  SaveResult result;
  try {
    makeDirectories(dir_);
    removeStaleTemporaries();
    std::vector<int64_t> existing = generations();
    int64_t newest_on_disk = existing.empty() ? 0 : existing.front();
    result.generation = std::max(newest_on_disk, last_generation_) + 1;
    result.path = pathFor(result.generation);

    const EncodedState encoded(snapshot, result.generation);
    writeFileAtomic(result.path, encoded.pieces());
    last_generation_ = result.generation;
    result.bytes = encoded.size();

    // Only now that the new generation is durable may the oldest ones go.
    existing.insert(existing.begin(), result.generation);
    for (size_t i = static_cast<size_t>(keep_generations_); i < existing.size(); ++i) {
      std::string old = pathFor(existing[i]);
      if (::unlink(old.c_str()) == 0) result.removed.push_back(old);
    }
    if (!result.removed.empty()) fsyncDirectory(dir_);
    result.ok = true;
  } catch (const std::exception& e) {
    result.ok = false;
    result.error = e.what();
  }
  return result;
}

LoadResult StateStore::loadNewestValid() const {
  LoadResult result;
  for (int64_t g : generations()) {
    const std::string path = pathFor(g);
    try {
      result.snapshot = decode(readFileBytes(path));
      result.path = path;
      result.generation = g;
      result.loaded = true;
      return result;
    } catch (const FileError& e) {
      result.problems.push_back(e.what());
    } catch (const std::exception& e) {
      result.problems.push_back(path + ": " + e.what());
    }
  }
  return result;
}

}  // namespace changemon
