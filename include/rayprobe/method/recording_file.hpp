#pragma once
/// \file method/recording_file.hpp
/// Recordings on disk, streamed per unit so a recording larger than memory can be replayed.
///
/// Format, version 4 (versions 1 to 3 had other query fingerprints), little-endian:
///   header  "RPRBREC\0", u32 version, u32 payload_bytes, u64 scene_fingerprint, u32 units,
///           u64 queries, u32 len + scene name, u32 len + TP, u32 CRC-32 of the header so far
///   blocks  per unit in order: "UNIT", u32 unit, u32 count, u32 CRC-32 of the data, then count
///           records (i32 id, u32 fingerprint) and count × payload_bytes of payload
///   index   "INDX", units × u64 block offsets, u32 CRC-32 of the offsets
///   footer  u64 index offset, "RPRBEND\0"
/// A truncated, corrupted, older-version or other-scene file is refused with an error naming
/// what is wrong and where; nothing is replayed from it.

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "../probe/error.hpp"
#include "../probe/hash.hpp"
#include "../probe/recording.hpp"
#include "number.hpp"

namespace rayprobe {

/// The version this build writes and reads.
inline constexpr std::uint32_t recording_version = 4;

namespace detail {

inline constexpr char rec_magic[8] = {'R', 'P', 'R', 'B', 'R', 'E', 'C', '\0'};
inline constexpr char rec_end[8] = {'R', 'P', 'R', 'B', 'E', 'N', 'D', '\0'};

inline void put32(std::vector<unsigned char>& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<unsigned char>(v >> (8 * i)));
}
inline void put64(std::vector<unsigned char>& b, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<unsigned char>(v >> (8 * i)));
}
inline std::uint32_t get32(const unsigned char* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}
inline std::uint64_t get64(const unsigned char* p) {
  return static_cast<std::uint64_t>(get32(p)) | static_cast<std::uint64_t>(get32(p + 4)) << 32;
}

inline std::vector<unsigned char> encode_records(const std::vector<record>& r) {
  std::vector<unsigned char> b;
  b.reserve(r.size() * 8);
  for (const record& x : r) {
    put32(b, static_cast<std::uint32_t>(x.id));
    put32(b, x.fingerprint);
  }
  return b;
}

}  // namespace detail

namespace detail {

/// The exact size in bytes of rec's file: header, a 16-byte block header and the records (8 bytes
/// plus payload each) per unit, index and footer.
inline std::uint64_t recording_file_bytes(const recording& rec) {
  const recording_info& info = rec.info();
  const std::uint64_t header =
      8 + 4 + 4 + 8 + 4 + 8 + 4 + info.scene.size() + 4 + info.tp.size() + 4;
  return header + 16ull * rec.units() + rec.queries() * (8ull + info.payload_bytes) + 4 +
         8ull * rec.units() + 4 + 16;
}

/// Refuses to start writing `needed` bytes to `path` when the disk holds only `available`.
inline void check_disk_space(const std::string& path, std::uint64_t needed,
                             std::uint64_t available) {
  if (needed > available)
    RAYPROBE_THROW(
        resource_error("rayprobe.recording", "the recording needs " + std::to_string(needed) +
                                                 " bytes, the disk holding " + path + " has " +
                                                 std::to_string(available) + " bytes free"));
}

}  // namespace detail

/// Writes a recording to `path`, through a temporary file renamed at the end, so an interrupted
/// write leaves no file that looks complete. A recording larger than the free space of the disk
/// is a resource_error before anything is written.
inline void write_recording(const recording& rec, const std::string& path) {
  using namespace detail;
  const std::string tmp = path + ".part";
  {
    std::error_code ec;
    const std::filesystem::path dir = std::filesystem::absolute(path, ec).parent_path();
    const std::filesystem::space_info sp = std::filesystem::space(dir, ec);
    if (!ec)
      check_disk_space(path, recording_file_bytes(rec), sp.available);  // unknown: try, and see
  }
  std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
  if (!f) RAYPROBE_THROW(io_error("rayprobe.recording", "cannot create " + tmp));
  const recording_info& info = rec.info();
  std::vector<unsigned char> h(rec_magic, rec_magic + 8);
  put32(h, recording_version);
  put32(h, info.payload_bytes);
  put64(h, info.scene_fingerprint);
  put32(h, rec.units());
  put64(h, rec.queries());
  put32(h, static_cast<std::uint32_t>(info.scene.size()));
  h.insert(h.end(), info.scene.begin(), info.scene.end());
  put32(h, static_cast<std::uint32_t>(info.tp.size()));
  h.insert(h.end(), info.tp.begin(), info.tp.end());
  put32(h, hash::crc32(h.data(), h.size()));
  f.write(reinterpret_cast<const char*>(h.data()), static_cast<std::streamsize>(h.size()));
  std::uint64_t offset = h.size();
  std::vector<std::uint64_t> offsets;
  for (std::uint32_t u = 0; u < rec.units(); ++u) {
    offsets.push_back(offset);
    std::vector<unsigned char> data = encode_records(rec.unit(u));
    const auto& pay = rec.unit_payload(u);
    data.insert(data.end(), pay.begin(), pay.end());
    std::vector<unsigned char> bh{'U', 'N', 'I', 'T'};
    put32(bh, u);
    put32(bh, static_cast<std::uint32_t>(rec.unit(u).size()));
    put32(bh, hash::crc32(data.data(), data.size()));
    f.write(reinterpret_cast<const char*>(bh.data()), static_cast<std::streamsize>(bh.size()));
    f.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
    offset += bh.size() + data.size();
  }
  std::vector<unsigned char> idx{'I', 'N', 'D', 'X'}, offs;
  for (auto o : offsets) put64(offs, o);
  idx.insert(idx.end(), offs.begin(), offs.end());
  put32(idx, hash::crc32(offs.data(), offs.size()));
  put64(idx, offset);
  idx.insert(idx.end(), rec_end, rec_end + 8);
  f.write(reinterpret_cast<const char*>(idx.data()), static_cast<std::streamsize>(idx.size()));
  f.close();
  if (!f) RAYPROBE_THROW(io_error("rayprobe.recording", "cannot write " + tmp + " (disk full?)"));
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    RAYPROBE_THROW(io_error("rayprobe.recording", "cannot rename " + tmp + " to " + path));
}

/// Reads a recording file unit by unit; the header and index are checked on open. A replayer
/// constructed on it streams the units (recording.hpp).
class recording_reader final : public unit_source {
 public:
  explicit recording_reader(std::string path)
      : path_(std::move(path)), f_(path_, std::ios::binary) {
    using namespace detail;
    if (!f_) RAYPROBE_THROW(io_error("rayprobe.recording", "cannot open " + path_));
    f_.seekg(0, std::ios::end);
    size_ = static_cast<std::uint64_t>(f_.tellg());
    f_.seekg(0);
    unsigned char fixed[36];
    if (size_ < 8 || !read_at(0, fixed, 8) || std::memcmp(fixed, rec_magic, 8) != 0)
      fail(0, "not a rayprobe recording (bad magic)");
    if (!read_at(0, fixed, sizeof fixed)) fail(size_, "truncated header");
    const std::uint32_t version = get32(fixed + 8);
    if (version != recording_version)
      fail(8, "format version " + std::to_string(version) + ", this build reads version " +
                  std::to_string(recording_version));
    info_.payload_bytes = get32(fixed + 12);
    info_.scene_fingerprint = get64(fixed + 16);
    units_ = get32(fixed + 24);
    queries_ = get64(fixed + 28);
    std::uint64_t at = sizeof fixed;
    info_.scene = read_string(at, "scene name");
    info_.tp = read_string(at, "testing procedure");
    std::vector<unsigned char> head(at);
    read_at(0, head.data(), head.size());
    unsigned char crc[4];
    if (!read_at(at, crc, 4)) fail(at, "truncated header");
    if (hash::crc32(head.data(), head.size()) != get32(crc)) fail(at, "header checksum mismatch");
    header_end_ = at + 4;
    if (info_.payload_bytes > 4096)
      fail(12,
           "payload of " + std::to_string(info_.payload_bytes) + " bytes per query is implausible");

    // footer and index
    unsigned char foot[16];
    if (size_ < header_end_ + 16 || !read_at(size_ - 16, foot, 16) ||
        std::memcmp(foot + 8, rec_end, 8) != 0)
      fail(size_, "truncated: the end marker is missing (an interrupted write?)");
    const std::uint64_t index_at = get64(foot);
    const std::uint64_t index_len = 4 + 8ull * units_ + 4;
    if (index_at < header_end_ || index_at > size_ ||
        size_ - index_at != index_len + 16)  // no wrap-around
      fail(size_ - 16, "index offset " + std::to_string(index_at) + " does not fit the file of " +
                           std::to_string(size_) + " bytes with " + std::to_string(units_) +
                           " units");
    std::vector<unsigned char> idx(index_len);
    read_at(index_at, idx.data(), idx.size());
    if (std::memcmp(idx.data(), "INDX", 4) != 0) fail(index_at, "index marker missing");
    if (hash::crc32(idx.data() + 4, 8ull * units_) != get32(idx.data() + 4 + 8ull * units_))
      fail(index_at, "index checksum mismatch");
    offsets_.resize(units_);
    std::uint64_t prev = header_end_;
    for (std::uint32_t u = 0; u < units_; ++u) {
      offsets_[u] = get64(idx.data() + 4 + 8ull * u);
      if (offsets_[u] < prev || offsets_[u] > index_at || index_at - offsets_[u] < 16)
        fail(index_at, "block offset of unit " + std::to_string(u) + " out of place");
      prev = offsets_[u] + 16;
    }
    index_at_ = index_at;
  }

  const recording_info& info() const override { return info_; }
  std::uint32_t units() const override { return units_; }
  std::uint64_t queries() const { return queries_; }
  const std::string& path() const { return path_; }

  /// Refuses a recording of another scene or testing procedure.
  void expect(const recording_info& want) const {
    if (want.scene_fingerprint != info_.scene_fingerprint || want.scene != info_.scene)
      fail(16, "recorded on scene '" + info_.scene + "' (fingerprint " +
                   rayprobe::number::hex64(info_.scene_fingerprint) + "), this run is on scene '" +
                   want.scene + "' (fingerprint " +
                   rayprobe::number::hex64(want.scene_fingerprint) + ")");
    if (want.tp != info_.tp)
      fail(36,
           "recorded with testing procedure '" + info_.tp + "', this run uses '" + want.tp + "'");
    if (want.payload_bytes != info_.payload_bytes)
      fail(12, "recorded with " + std::to_string(info_.payload_bytes) +
                   " payload bytes per query, this run needs " +
                   std::to_string(want.payload_bytes));
  }

  /// Queries in unit u's block (its header read and checked, its data not).
  std::uint32_t unit_size(std::uint32_t u) override {
    if (u >= units_)
      RAYPROBE_THROW(
          usage_error("rayprobe.recording", "unit " + std::to_string(u) + " out of range"));
    unsigned char bh[16];
    if (!read_at(offsets_[u], bh, 16) || std::memcmp(bh, "UNIT", 4) != 0)
      fail(offsets_[u], "block marker of unit " + std::to_string(u) + " missing");
    return detail::get32(bh + 8);
  }

  /// Reads and checks one unit's block.
  void load_unit(std::uint32_t u, std::vector<record>& records,
                 std::vector<unsigned char>& payload) override {
    using namespace detail;
    if (u >= units_)
      RAYPROBE_THROW(
          usage_error("rayprobe.recording", "unit " + std::to_string(u) + " out of range"));
    const std::uint64_t at = offsets_[u];
    const std::uint64_t end = u + 1 < units_ ? offsets_[u + 1] : index_at_;
    unsigned char bh[16];
    if (!read_at(at, bh, 16) || std::memcmp(bh, "UNIT", 4) != 0)
      fail(at, "block marker of unit " + std::to_string(u) + " missing");
    if (get32(bh + 4) != u)
      fail(at + 4,
           "block holds unit " + std::to_string(get32(bh + 4)) + ", expected " + std::to_string(u));
    const std::uint64_t count = get32(bh + 8);
    const std::uint64_t bytes = count * (8 + info_.payload_bytes);
    if (at + 16 + bytes != end)  // checked before allocating
      fail(at + 8, "unit " + std::to_string(u) + " claims " + std::to_string(count) +
                       " queries, which do not fit its block");
    std::vector<unsigned char> data(bytes);
    if (!read_at(at + 16, data.data(), data.size()))
      fail(at + 16, "truncated block of unit " + std::to_string(u));
    if (hash::crc32(data.data(), data.size()) != get32(bh + 12))
      fail(at + 12, "checksum mismatch in the block of unit " + std::to_string(u));
    records.resize(count);
    for (std::uint64_t i = 0; i < count; ++i)
      records[i] = record{static_cast<std::int32_t>(get32(&data[8 * i])), get32(&data[8 * i + 4])};
    payload.assign(data.begin() + static_cast<std::ptrdiff_t>(8 * count), data.end());
  }

  /// Reads every unit into memory, checking that the unit counts add up to the header's total.
  recording load_all() {
    recording rec(info_, units_);
    std::uint64_t total = 0;
    for (std::uint32_t u = 0; u < units_; ++u) {
      std::vector<record> r;
      std::vector<unsigned char> p;
      load_unit(u, r, p);
      total += r.size();
      rec.set_unit(u, std::move(r), std::move(p));
    }
    if (total != queries_)
      fail(28, "header says " + std::to_string(queries_) + " queries, the blocks hold " +
                   std::to_string(total));
    return rec;
  }

 private:
  bool read_at(std::uint64_t at, unsigned char* out, std::uint64_t n) {
    if (at > size_ || n > size_ - at) return false;
    f_.clear();
    f_.seekg(static_cast<std::streamoff>(at));
    f_.read(reinterpret_cast<char*>(out), static_cast<std::streamsize>(n));
    return static_cast<std::uint64_t>(f_.gcount()) == n;
  }
  std::string read_string(std::uint64_t& at, const char* what) {
    unsigned char len[4];
    if (!read_at(at, len, 4)) fail(at, std::string("truncated header (") + what + ")");
    const std::uint32_t n = detail::get32(len);
    if (n > 65536 || at + 4 + n > size_) fail(at, std::string("implausible length of the ") + what);
    std::string s(n, '\0');
    read_at(at + 4, reinterpret_cast<unsigned char*>(s.data()), n);
    at += 4 + n;
    return s;
  }
  [[noreturn]] void fail(std::uint64_t at, const std::string& what) const {
    RAYPROBE_THROW(format_error("rayprobe.recording", what, location::at_offset(path_, at)));
  }

  std::string path_;
  std::ifstream f_;
  std::uint64_t size_ = 0, header_end_ = 0, index_at_ = 0, queries_ = 0;
  std::uint32_t units_ = 0;
  recording_info info_;
  std::vector<std::uint64_t> offsets_;
};

/// Reads a whole recording, refusing one of another scene or testing procedure.
inline recording read_recording(const std::string& path, const recording_info& expect) {
  recording_reader r(path);
  r.expect(expect);
  return r.load_all();
}

}  // namespace rayprobe
