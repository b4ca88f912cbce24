// Hostile recording files, systematically: truncation at every block boundary and inside records,
// bit flips in every header byte and in every bit of sampled records, files whose checksums are
// right but whose fields lie (counts, offsets, versions, payload sizes), and recordings of another
// scene, size factor or testing procedure. Each is refused with a format_error whose message names
// what is wrong; none is replayed. (test_recording.cpp checks that every truncation and bit flip of
// a small file is a format_error; this file checks which error, by region of the file.)

#include <unistd.h>
#include <catch2/catch.hpp>
#include <rayprobe/method/recording_file.hpp>
#include <rayprobe/probe/hash.hpp>
#include <rayprobe/probe/recording.hpp>

#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace {

using bytes = std::vector<unsigned char>;
using rayprobe::detail::get32;
using rayprobe::detail::get64;
using rayprobe::hash::crc32;

rayprobe::recording_info info(std::uint32_t payload = 0) {
  return {"balls:2", 0x0badc0ffee123456ull, "spd:64,depth=5,shadows=1", payload};
}

std::uint32_t queries_in(std::uint32_t u) { return 3 + 5 * u; }  // 3, 8, 13, 18

// Four units (a sequential TP would use one; a tiled TP one per tile), 42 queries.
rayprobe::recording make(std::uint32_t payload = 0) {
  const std::uint32_t units = 4;
  rayprobe::recording rec(info(payload), units);
  bytes p(payload);
  for (std::uint32_t u = 0; u < units; ++u)
    for (std::uint32_t i = 0; i < queries_in(u); ++i) {
      for (std::uint32_t k = 0; k < payload; ++k) p[k] = static_cast<unsigned char>(u + i * k);
      const std::int32_t id =
          (u + i) % 4 == 0 ? rayprobe::no_id : static_cast<std::int32_t>(u * 100 + i);
      rec.append({u, i}, {id, rayprobe::fingerprint().add(u * 1.5).add(i * 0.25).value()},
                 payload ? p.data() : nullptr);
    }
  return rec;
}

// Each test case runs as its own process, several at once: the process id keeps their files apart.
std::string out(const std::string& name) {
  return std::string(RAYPROBE_TEST_OUT) + "/hostile_" + std::to_string(::getpid()) + "_" + name +
         ".rec";
}

bytes slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}
void spit(const std::string& p, const bytes& b) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}
void put32_at(bytes& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<unsigned char>(v >> (8 * i));
}
void put64_at(bytes& b, std::size_t at, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b[at + i] = static_cast<unsigned char>(v >> (8 * i));
}

// Where the parts of a well-formed file are (recording_file.hpp's format, the current version).
struct layout {
  std::size_t scene_len_at = 36, tp_len_at = 0, header_crc_at = 0, header_end = 0;
  std::vector<std::size_t> blocks;  // offset of each unit's block
  std::size_t index_at = 0, index_crc_at = 0, footer_at = 0;
  std::uint32_t payload = 0;

  explicit layout(const bytes& b) {
    payload = get32(&b[12]);
    tp_len_at = scene_len_at + 4 + get32(&b[scene_len_at]);
    header_crc_at = tp_len_at + 4 + get32(&b[tp_len_at]);
    header_end = header_crc_at + 4;
    footer_at = b.size() - 16;
    index_at = static_cast<std::size_t>(get64(&b[footer_at]));
    const std::uint32_t units = get32(&b[24]);
    for (std::uint32_t u = 0; u < units; ++u)
      blocks.push_back(static_cast<std::size_t>(get64(&b[index_at + 4 + 8 * u])));
    index_crc_at = index_at + 4 + 8 * blocks.size();
  }
  std::size_t block_end(std::size_t u) const {
    return u + 1 < blocks.size() ? blocks[u + 1] : index_at;
  }
  std::size_t record_at(std::size_t u, std::size_t i) const { return blocks[u] + 16 + 8 * i; }
};

// Recomputes every checksum of b from its layout: the file stays consistent after an edit of a
// field, so the reader's checks behind the checksums are reached.
void fix_checksums(bytes& b) {
  const layout l(b);
  for (std::size_t u = 0; u < l.blocks.size(); ++u) {
    const std::size_t data = l.blocks[u] + 16, end = l.block_end(u);
    if (l.blocks[u] < b.size() && end <= b.size() &&
        data <= end)  // an edited offset may point anywhere
      put32_at(b, l.blocks[u] + 12, crc32(&b[data], end - data));
  }
  put32_at(b, l.index_crc_at, crc32(&b[l.index_at + 4], 8 * l.blocks.size()));
  put32_at(b, l.header_crc_at, crc32(b.data(), l.header_crc_at));
}

// The message of the error read_recording gives for b; FAILs when it is not a format_error or
// when the file is accepted (replayed).
std::string refusal(const bytes& b, const rayprobe::recording_info& want = info()) {
  const std::string path = out("bad");
  spit(path, b);
  try {
    const rayprobe::recording r = rayprobe::read_recording(path, want);
    FAIL_CHECK("accepted: " << r.queries() << " queries would be replayed");
  } catch (const rayprobe::format_error& e) {
    CHECK(e.id() == "rayprobe.recording");
    CHECK(e.where().file == path);
    CHECK(e.where().has_offset);
    return e.message();
  }
  return {};
}

// True when `what` contains any of the phrases.
bool names(const std::string& what, std::initializer_list<const char*> phrases) {
  for (const char* p : phrases)
    if (what.find(p) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST_CASE(
    "hostile recordings: the file is laid out as documented, so the edits below hit their field") {
  for (std::uint32_t payload : {0u, 5u}) {
    rayprobe::write_recording(make(payload), out("good"));
    const bytes good = slurp(out("good"));
    const layout l(good);
    REQUIRE(l.blocks.size() == 4);
    CHECK(l.blocks[0] == l.header_end);
    for (std::size_t u = 0; u < 4; ++u) {
      CHECK(std::string(good.begin() + static_cast<std::ptrdiff_t>(l.blocks[u]),
                        good.begin() + static_cast<std::ptrdiff_t>(l.blocks[u]) + 4) == "UNIT");
      CHECK(l.block_end(u) - l.blocks[u] ==
            16 + queries_in(static_cast<std::uint32_t>(u)) * (8 + payload));
    }
    CHECK(l.footer_at == l.index_crc_at + 4);
    bytes same = good;
    fix_checksums(same);
    CHECK(same == good);
    CHECK(rayprobe::read_recording(out("good"), info(payload)).queries() == 42);
  }
}

TEST_CASE("hostile recordings: truncated at every block boundary and inside records") {
  rayprobe::write_recording(make(3), out("good"));
  const bytes good = slurp(out("good"));
  const layout l(good);
  std::vector<std::size_t> cuts = {0,
                                   4,
                                   8,
                                   12,
                                   35,
                                   36,
                                   l.tp_len_at,
                                   l.header_crc_at,
                                   l.header_end,
                                   l.index_at,
                                   l.index_at + 4,
                                   l.index_crc_at,
                                   l.footer_at,
                                   l.footer_at + 8,
                                   good.size() - 1};
  for (std::size_t u = 0; u < l.blocks.size(); ++u) {
    cuts.push_back(l.blocks[u]);            // at the block boundary
    cuts.push_back(l.blocks[u] + 4);        // after the marker
    cuts.push_back(l.blocks[u] + 16);       // after the block header
    cuts.push_back(l.record_at(u, 1) + 3);  // in the middle of a record's id
    cuts.push_back(l.record_at(u, 1) + 6);  // in the middle of its fingerprint
    cuts.push_back(l.block_end(u) - 1);     // inside the last payload
  }
  for (std::size_t n : cuts) {
    CAPTURE(n);
    const std::string what =
        refusal(bytes(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n)));
    CAPTURE(what);
    if (n < 8)
      CHECK(names(what, {"not a rayprobe recording (bad magic)"}));
    else if (n < l.header_end)
      CHECK(names(what, {"truncated header", "implausible length of the scene name",
                         "implausible length of the testing procedure"}));
    else
      CHECK(names(what, {"truncated: the end marker is missing (an interrupted write?)"}));
  }
}

TEST_CASE("hostile recordings: a record cut out of a file that is otherwise consistent") {
  rayprobe::write_recording(make(), out("good"));
  const bytes good = slurp(out("good"));
  const layout l(good);
  for (std::size_t u = 0; u < l.blocks.size(); ++u)
    for (std::size_t cut :
         {std::size_t{4}, std::size_t{8}, std::size_t{12}}) {  // half, one, one and a half records
      CAPTURE(u, cut);
      bytes b(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(l.block_end(u) - cut));
      b.insert(b.end(), good.begin() + static_cast<std::ptrdiff_t>(l.block_end(u)), good.end());
      // move the later blocks, the index and the footer back by `cut`
      const std::size_t index_at = l.index_at - cut;
      for (std::size_t v = u + 1; v < l.blocks.size(); ++v)
        put64_at(b, index_at + 4 + 8 * v, l.blocks[v] - cut);
      put64_at(b, b.size() - 16, index_at);
      fix_checksums(b);
      const std::string what = refusal(b);
      CHECK(what == "unit " + std::to_string(u) + " claims " +
                        std::to_string(queries_in(static_cast<std::uint32_t>(u))) +
                        " queries, which do not fit its block");
    }
}

TEST_CASE("hostile recordings: every bit of the header flipped, each named by its field") {
  rayprobe::write_recording(make(), out("good"));
  const bytes good = slurp(out("good"));
  const layout l(good);
  for (std::size_t i = 0; i < l.header_end; ++i)
    for (int bit = 0; bit < 8; ++bit) {
      CAPTURE(i, bit);
      bytes b = good;
      b[i] ^= static_cast<unsigned char>(1u << bit);
      const std::string what = refusal(b);
      CAPTURE(what);
      if (i < 8)
        CHECK(names(what, {"not a rayprobe recording (bad magic)"}));
      else if (i < 12)
        CHECK(names(what, {"format version"}));
      else if ((i >= l.scene_len_at && i < l.scene_len_at + 4) ||
               (i >= l.tp_len_at && i < l.tp_len_at + 4))
        CHECK(names(what, {"header checksum mismatch", "implausible length", "truncated header"}));
      else
        CHECK(names(what, {"header checksum mismatch"}));
    }
}

TEST_CASE("hostile recordings: every bit of sampled records, block headers and the index flipped") {
  rayprobe::write_recording(make(2), out("good"));
  const bytes good = slurp(out("good"));
  const layout l(good);
  const auto flips = [&](std::size_t from, std::size_t to,
                         std::initializer_list<const char*> expected) {
    for (std::size_t i = from; i < to; ++i)
      for (int bit = 0; bit < 8; ++bit) {
        CAPTURE(i, bit);
        bytes b = good;
        b[i] ^= static_cast<unsigned char>(1u << bit);
        const std::string what = refusal(b, info(2));
        CAPTURE(what);
        CHECK(names(what, expected));
      }
  };
  for (std::size_t u : {std::size_t{0}, std::size_t{2}, std::size_t{3}}) {
    const std::string unit = std::to_string(u);
    const std::string crc = "checksum mismatch in the block of unit " + unit;
    flips(l.record_at(u, 0), l.record_at(u, 1), {crc.c_str()});  // first record
    flips(l.record_at(u, 2), l.record_at(u, 3), {crc.c_str()});  // a middle one
    const std::size_t last = l.record_at(u, queries_in(static_cast<std::uint32_t>(u)) - 1);
    flips(last, last + 8, {crc.c_str()});                      // the last record
    flips(l.block_end(u) - 2, l.block_end(u), {crc.c_str()});  // its last payload
    const std::string marker = "block marker of unit " + unit + " missing";
    flips(l.blocks[u], l.blocks[u] + 4, {marker.c_str()});
    flips(l.blocks[u] + 4, l.blocks[u] + 8, {"block holds unit"});
    flips(l.blocks[u] + 8, l.blocks[u] + 12, {"which do not fit its block"});
    flips(l.blocks[u] + 12, l.blocks[u] + 16, {crc.c_str()});
  }
  flips(l.index_at, l.index_at + 4, {"index marker missing"});
  flips(l.index_at + 4, l.index_crc_at + 4, {"index checksum mismatch"});
  flips(l.footer_at, l.footer_at + 8, {"does not fit the file"});
  flips(l.footer_at + 8, good.size(), {"truncated: the end marker is missing"});
}

TEST_CASE("hostile recordings: fields that lie under correct checksums") {
  rayprobe::write_recording(make(), out("good"));
  const bytes good = slurp(out("good"));
  const layout l(good);
  const auto edited = [&](auto edit) {
    bytes b = good;
    edit(b);
    fix_checksums(b);
    return refusal(b);
  };
  SECTION("versions other than the current one") {
    for (std::uint32_t v :
         {0u, rayprobe::recording_version - 1, rayprobe::recording_version + 1, 0xFFFFFFFFu}) {
      CAPTURE(v);
      const std::string what = edited([&](bytes& b) { put32_at(b, 8, v); });
      CHECK(what == "format version " + std::to_string(v) + ", this build reads version " +
                        std::to_string(rayprobe::recording_version));
    }
  }
  SECTION("a total of queries the blocks do not hold") {
    CHECK(edited([](bytes& b) { put64_at(b, 28, 41); }) ==
          "header says 41 queries, the blocks hold 42");
    CHECK(edited([](bytes& b) { put64_at(b, 28, ~0ull); }).find("the blocks hold 42") !=
          std::string::npos);
  }
  SECTION("more or fewer units than the index holds") {
    for (std::uint32_t units : {0u, 3u, 5u, 0xFFFFFFFFu}) {
      CAPTURE(units);
      // only the header changes: the index keeps its 4 entries
      bytes b = good;
      put32_at(b, 24, units);
      put32_at(b, l.header_crc_at, crc32(b.data(), l.header_crc_at));
      CHECK(names(refusal(b), {"does not fit the file"}));
    }
  }
  SECTION("an index offset chosen so that offset + length wraps around to the file size") {
    // (this once made the reader allocate 32 GiB for the index: tests/data/fuzz/recording/crashes)
    bytes b = good;
    const std::uint64_t units = 0xFFFFFFFFull, index_len = 4 + 8 * units + 4;
    put32_at(b, 24, static_cast<std::uint32_t>(units));
    put32_at(b, l.header_crc_at, crc32(b.data(), l.header_crc_at));
    put64_at(b, l.footer_at, static_cast<std::uint64_t>(b.size()) - 16 - index_len);  // modulo 2^64
    CHECK(names(refusal(b), {"does not fit the file"}));
  }
  SECTION("block offsets out of order, overlapping, beyond the index, or wrapping around") {
    CHECK(edited([&](bytes& b) {
            put64_at(b, l.index_at + 4 + 8, l.blocks[2]);
            put64_at(b, l.index_at + 4 + 16, l.blocks[1]);
          }) == "block offset of unit 2 out of place");
    CHECK(edited([&](bytes& b) { put64_at(b, l.index_at + 4 + 8, l.blocks[0] + 8); }) ==
          "block offset of unit 1 out of place");
    CHECK(edited([&](bytes& b) { put64_at(b, l.index_at + 4 + 24, l.index_at - 8); }) ==
          "block offset of unit 3 out of place");
    CHECK(edited([&](bytes& b) { put64_at(b, l.index_at + 4 + 24, ~0ull - 8); }) ==
          "block offset of unit 3 out of place");
    CHECK(edited([&](bytes& b) { put64_at(b, l.index_at + 4 + 0, l.header_end - 1); }) ==
          "block offset of unit 0 out of place");
  }
  SECTION("a block that holds another unit, or claims more queries than it has") {
    CHECK(edited([&](bytes& b) { put32_at(b, l.blocks[1] + 4, 2); }) ==
          "block holds unit 2, expected 1");
    CHECK(edited([&](bytes& b) { put32_at(b, l.blocks[3] + 8, 0xFFFFFFFFu); }) ==
          "unit 3 claims 4294967295 queries, which do not fit its block");
    CHECK(edited([&](bytes& b) { put32_at(b, l.blocks[0] + 8, 0); }) ==
          "unit 0 claims 0 queries, which do not fit its block");
  }
  SECTION("an implausible payload size, or one the run does not use") {
    CHECK(edited([](bytes& b) { put32_at(b, 12, 5000); }) ==
          "payload of 5000 bytes per query is implausible");
    // 1 payload byte per query: the blocks no longer add up
    CHECK(names(edited([](bytes& b) { put32_at(b, 12, 1); }),
                {"recorded with 1 payload bytes per query, this run needs 0"}));
  }
  SECTION("a scene name or TP string whose length runs past the file") {
    bytes b =
        good;  // (the layout cannot be read back from these, so the checksums stay as they are)
    put32_at(b, l.scene_len_at, 1u << 20);
    CHECK(refusal(b) == "implausible length of the scene name");
    b = good;
    put32_at(b, l.tp_len_at, static_cast<std::uint32_t>(good.size()));
    CHECK(refusal(b) == "implausible length of the testing procedure");
  }
}

TEST_CASE("hostile recordings: another scene, size factor, scene data or testing procedure") {
  rayprobe::write_recording(make(), out("good"));
  const auto refused = [](const rayprobe::recording_info& want) {
    return refusal(slurp(out("good")), want);
  };
  auto want = info();
  SECTION("another scene") {
    want.scene = "gears:2";
    want.scene_fingerprint = 0x1111;
    CHECK(refused(want) ==
          "recorded on scene 'balls:2' (fingerprint 0badc0ffee123456), this run is on scene "
          "'gears:2' (fingerprint "
          "0000000000001111)");
  }
  SECTION("the same scene at another size factor") {
    want.scene = "balls:3";
    want.scene_fingerprint = 0x2222;
    CHECK(names(refused(want), {"recorded on scene 'balls:2'"}));
    CHECK(names(refused(want), {"this run is on scene 'balls:3'"}));
  }
  SECTION("the same name, other scene data (an edited file)") {
    want.scene_fingerprint ^= 0x8000000000000000ull;
    CHECK(refused(want) ==
          "recorded on scene 'balls:2' (fingerprint 0badc0ffee123456), this run is on scene "
          "'balls:2' (fingerprint "
          "8badc0ffee123456)");
  }
  SECTION("another testing procedure, or the same one with one setting changed") {
    for (const char* tp : {"primary:64", "spd:64,depth=4,shadows=1", "spd:64,depth=5",
                           "spd:128,depth=5,shadows=1", ""}) {
      CAPTURE(tp);
      want.tp = tp;
      CHECK(refused(want) ==
            "recorded with testing procedure 'spd:64,depth=5,shadows=1', this run uses '" +
                std::string(tp) + "'");
    }
  }
  SECTION("the right scene and TP, without the payload the run needs") {
    want.payload_bytes = 12;
    CHECK(refused(want) == "recorded with 0 payload bytes per query, this run needs 12");
  }
  SECTION("a recording that matches is still accepted and replays in full") {
    const rayprobe::recording rec = rayprobe::read_recording(out("good"), want);
    rayprobe::replayer rp(rec);
    for (std::uint32_t u = 0; u < rec.units(); ++u)
      for (std::uint32_t i = 0; i < queries_in(u); ++i)
        CHECK(rp.next({u, i}, rayprobe::fingerprint().add(u * 1.5).add(i * 0.25).value()) ==
              ((u + i) % 4 == 0 ? rayprobe::no_id : static_cast<std::int32_t>(u * 100 + i)));
    CHECK_NOTHROW(rp.finish());
  }
}

TEST_CASE(
    "hostile recordings: a recording larger than the free disk space is refused before writing") {
  for (std::uint32_t payload : {0u, 7u}) {
    const rayprobe::recording rec = make(payload);
    rayprobe::write_recording(rec, out("good"));
    const std::uint64_t size = slurp(out("good")).size();
    CHECK(rayprobe::detail::recording_file_bytes(rec) == size);  // the estimate is exact
    CHECK_NOTHROW(rayprobe::detail::check_disk_space(out("good"), size, size));
    CHECK_THROWS_AS(rayprobe::detail::check_disk_space(out("good"), size, size - 1),
                    rayprobe::resource_error);
    CHECK_THROWS_WITH(rayprobe::detail::check_disk_space(out("x"), size, 100),
                      "[rayprobe.recording] the recording needs " + std::to_string(size) +
                          " bytes, the disk holding " + out("x") + " has 100 bytes free");
  }
}
