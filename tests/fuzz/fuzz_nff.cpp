// Fuzz target: the NFF reader (scene/nff.hpp). Bytes are read as an NFF stream; a parse_error is
// the expected answer to bad input. A scene the reader accepts must be one the writer can print
// (every value finite, every polygon at least a triangle), so a write error after a successful
// read is a finding.

#include <sstream>
#include <string>

#include <rayprobe/scene/nff.hpp>

#include "fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return rayprobe::fuzz::guarded([&] {
    std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
    const rayprobe::scene::scene s = rayprobe::scene::read_nff(in, "fuzz.nff");
    std::ostringstream out;
    try {
      rayprobe::scene::write_nff(s, out);
    } catch (const rayprobe::error& e) {
      rayprobe::fuzz::finding(std::string("read_nff accepted a scene write_nff refuses: ") +
                              e.what());
    }
  });
}
