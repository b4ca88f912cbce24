// Fuzz target: the recording reader (recording_file.hpp). The bytes are read as a recording file
// twice: as they are, and with every CRC-32 the framing lets us locate recomputed, so mutations
// get past the checksums to the checks behind them (lengths, offsets, counts). A format_error
// (or another rayprobe::error) is the expected answer; a recording that is accepted must replay
// completely, every query in order, with the payload inside the recording, both from memory and
// streamed from the file unit by unit.

#include <cstring>
#include <string>
#include <vector>

#include <rayprobe/method/recording_file.hpp>
#include <rayprobe/probe/recording.hpp>

#include "fuzz_target.hpp"

namespace {

using rayprobe::detail::get32;
using rayprobe::detail::get64;
using rayprobe::hash::crc32;

void put32_at(std::vector<unsigned char>& b, std::uint64_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<unsigned char>(v >> (8 * i));
}
bool fits(std::uint64_t at, std::uint64_t n, std::uint64_t size) {
  return at <= size && n <= size - at;
}

// Recomputes the block, index and header checksums where the (possibly corrupt) framing says
// they are; returns whether anything changed.
bool repair_checksums(std::vector<unsigned char>& b) {
  const std::vector<unsigned char> before = b;
  const std::uint64_t size = b.size();
  if (size < 36) return false;
  const std::uint32_t payload = get32(&b[12]);
  const std::uint64_t units = get32(&b[24]);
  if (size >= 16) {
    const std::uint64_t index_at = get64(&b[size - 16]);
    if (fits(index_at, 4 + 8 * units + 4, size)) {
      for (std::uint64_t u = 0; u < units; ++u) {
        const std::uint64_t off = get64(&b[index_at + 4 + 8 * u]);
        if (!fits(off, 16, size)) continue;
        const std::uint64_t bytes = get32(&b[off + 8]) * (8ull + payload);
        if (fits(off + 16, bytes, size)) put32_at(b, off + 12, crc32(&b[off + 16], bytes));
      }
      put32_at(b, index_at + 4 + 8 * units, crc32(&b[index_at + 4], 8 * units));
    }
  }
  std::uint64_t at = 36;
  for (int s = 0; s < 2; ++s) {
    if (!fits(at, 4, size)) return b != before;
    at += 4 + std::uint64_t{get32(&b[at])};
  }
  if (fits(at, 4, size)) put32_at(b, at, crc32(b.data(), at));
  return b != before;
}

void read_and_replay(const std::string& path) {
  rayprobe::fuzz::guarded([&] {
    rayprobe::recording_reader r(path);
    try {
      r.expect({"tetra:2", 0x1234abcdull, "spd:64,depth=5", 0});
    } catch (const rayprobe::format_error&) {
    }
    const rayprobe::recording rec = r.load_all();
    if (rec.queries() != r.queries())
      rayprobe::fuzz::finding("load_all returned another query count");
    rayprobe::replayer rp(rec, rayprobe::replay_mode::checking);
    for (std::uint32_t u = 0; u < rec.units(); ++u) {
      const auto& recs = rec.unit(u);
      if (rec.unit_payload(u).size() != recs.size() * rec.info().payload_bytes)
        rayprobe::fuzz::finding("unit " + std::to_string(u) +
                                ": payload size does not match its records");
      for (std::uint32_t i = 0; i < recs.size(); ++i) {
        if (rp.next({u, i}, recs[i].fingerprint) != recs[i].id)
          rayprobe::fuzz::finding("replay returned another id");
        if (const unsigned char* p = rp.payload({u, i})) {
          volatile unsigned char sink =
              p[rec.info().payload_bytes - 1];  // inside the unit's payload
          (void)sink;
        }
      }
    }
    if (rp.mismatches() != 0)
      rayprobe::fuzz::finding("replay of the recorded fingerprints mismatched");
    rp.finish();
    // the same file streamed unit by unit must replay the same answers
    rayprobe::recording_reader streamed(path);
    rayprobe::replayer sp(streamed, rayprobe::replay_mode::checking);
    for (std::uint32_t u = rec.units(); u-- > 0;)  // another unit order than the file's
      for (std::uint32_t i = 0; i < rec.unit(u).size(); ++i)
        if (sp.next({u, i}, rec.unit(u)[i].fingerprint) != rec.unit(u)[i].id)
          rayprobe::fuzz::finding("streamed replay returned another id");
    if (sp.mismatches() != 0) rayprobe::fuzz::finding("streamed replay mismatched");
    sp.finish();
  });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  read_and_replay(rayprobe::fuzz::scratch_file("input.rec", data, size));
  std::vector<unsigned char> b(data, data + size);
  if (repair_checksums(b))
    read_and_replay(rayprobe::fuzz::scratch_file("input.rec", b.data(), b.size()));
  return 0;
}
