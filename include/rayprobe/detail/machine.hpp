#pragma once
/// \file detail/machine.hpp
/// What a report says about the machine it was measured on.

#include <fstream>
#include <string>
#include <thread>

namespace rayprobe::detail {

/// The CPU's model name from /proc/cpuinfo ("unknown CPU" where there is none).
inline std::string cpu_model() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("model name", 0) == 0) {
      const auto c = line.find(':');
      if (c != std::string::npos) return line.substr(c + 2);
    }
  return "unknown CPU";
}

/// The machine line of a report's settings: "AMD EPYC, 2 hardware threads".
inline std::string machine_text() {
  return cpu_model() + ", " + std::to_string(std::thread::hardware_concurrency()) + " hardware threads";
}

}  // namespace rayprobe::detail
