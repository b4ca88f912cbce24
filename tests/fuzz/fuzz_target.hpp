#pragma once
/// \file tests/fuzz/fuzz_target.hpp
/// What every fuzz target shares: the libFuzzer entry point, a scratch file per process for
/// readers that take a path, and the rule that a rayprobe::error is the expected answer to bad
/// input while anything else (another exception, a crash, a sanitizer report) is a finding.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include <rayprobe/probe/error.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace rayprobe::fuzz {

/// Runs body(); a rayprobe::error is the expected outcome for bad input and is swallowed.
/// Every other exception escapes, so libFuzzer (or the replay driver) reports it.
template <class F>
int guarded(F&& body) {
  try {
    body();
  } catch (const rayprobe::error&) {
  }
  return 0;
}

/// Stops the process with a message: an invariant that bad input must not break was broken.
[[noreturn]] inline void finding(const std::string& what) {
  std::fprintf(stderr, "fuzz finding: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

/// A scratch directory of this process (created once, empty but for the scratch files), so a
/// reader that resolves relative names (glTF buffer URIs) finds nothing else beside its input.
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() /
             ("rayprobe_fuzz_" + std::to_string(static_cast<long>(::getpid())));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

/// Writes the input to the scratch file `name` and returns its path.
inline std::string scratch_file(const std::string& name, const std::uint8_t* data,
                                std::size_t size) {
  const std::string path = (scratch_dir() / name).string();
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  f.close();
  if (!f) finding("cannot write the scratch file " + path);
  return path;
}

}  // namespace rayprobe::fuzz
