// Fuzz target: the benchmark layer's reader of Google Benchmark's --benchmark_out files
// (benchmark/benchmark.hpp, nlohmann_json underneath). Bytes are read as such a file; a
// parse_error is the expected answer to malformed JSON or figures that cannot be read back. A
// conversion that succeeds must have one RSA spec per row and at least one row.

#include <string>
#include <string_view>

#include <rayprobe/benchmark/benchmark.hpp>

#include "fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return rayprobe::fuzz::guarded([&] {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    const rayprobe::gbench::conversion c = rayprobe::gbench::from_benchmark_json(text, "fuzz.json");
    if (c.table.rows.empty() || c.specs.size() != c.table.rows.size())
      rayprobe::fuzz::finding("from_benchmark_json accepted a file without one spec per row");
  });
}
