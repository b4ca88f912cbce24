// Writes the recording seeds of the fuzz corpus (tests/data/fuzz/recording/) with rayprobe's own
// writer: `fuzz_make_recording_seeds <dir>`. Small on purpose: a few units of a few queries.

#include <cstdio>
#include <string>

#include <rayprobe/method/recording_file.hpp>
#include <rayprobe/probe/recording.hpp>

namespace {

rayprobe::recording make(std::uint32_t payload, const std::vector<std::uint32_t>& counts) {
  rayprobe::recording rec({"tetra:2", 0x1234abcdull, "spd:64,depth=5", payload},
                          static_cast<std::uint32_t>(counts.size()));
  std::vector<unsigned char> p(payload);
  for (std::uint32_t u = 0; u < counts.size(); ++u)
    for (std::uint32_t i = 0; i < counts[u]; ++i) {
      for (std::uint32_t k = 0; k < payload; ++k) p[k] = static_cast<unsigned char>(u * 16 + i + k);
      const std::int32_t id =
          (u + i) % 3 == 0 ? rayprobe::no_id : static_cast<std::int32_t>(u * 7 + i);
      rec.append({u, i}, {id, rayprobe::fingerprint().add(u).add(i * 0.5).value()},
                 payload ? p.data() : nullptr);
    }
  return rec;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s <dir>\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  rayprobe::write_recording(make(0, {3, 2, 4}), dir + "/three_units.rec");
  rayprobe::write_recording(make(3, {2, 1}), dir + "/payload.rec");
  rayprobe::write_recording(make(0, {}), dir + "/no_units.rec");
  rayprobe::write_recording(make(0, {2, 0, 1}), dir + "/empty_unit.rec");
  rayprobe::write_recording(make(8, {1}), dir + "/one_query.rec");
  return 0;
}
