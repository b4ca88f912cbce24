#pragma once
/// \file examples/cli/result_json.hpp
/// Reads the JSON that `rayprobe run --json` writes back into rows of the minimum test output.

#include <string>
#include <vector>

#include <rayprobe/method/minimum_test_output.hpp>

namespace rayprobe::cli {

/// The rows of a `run --json` file; parse_error naming the file and what is wrong.
std::vector<minimum_test_output> read_result_json(const std::string& path);

}  // namespace rayprobe::cli
