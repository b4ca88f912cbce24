#pragma once
/// \file benchmark/detail/json_reader.hpp
/// Reads Google Benchmark's `--benchmark_out` files with nlohmann_json (ordered_json: members in
/// file order, as the settings of the converted table list them). Google Benchmark writes a
/// non-finite counter as the bare word NaN, -NaN, Infinity or -Infinity, which JSON has not: those
/// words (outside strings) are read as null, which no figure accepts as a finite number. Malformed
/// input throws parse_error naming the file, the line and column of the byte nlohmann stopped at
/// (where it gives one: not for a number beyond double's range), and nlohmann's reason.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "../../probe/error.hpp"

namespace rayprobe::detail {

/// The place of byte `offset` (0-based) of `text`: 1-based line and column.
inline location json_place(std::string_view text, std::size_t offset, const std::string& file) {
  location at{file, 1, 1, 0, false};
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++at.line;
      at.column = 1;
    } else {
      ++at.column;
    }
  }
  return at;
}

/// Parses a JSON document of Google Benchmark (the non-finite words read as null); parse_error
/// from `id` at the place of the problem, or when arrays and objects nest deeper than 200 levels.
inline nlohmann::ordered_json parse_json(std::string_view text, const std::string& file,
                                         const std::string& id) {
  constexpr int max_depth = 200;
  // The text nlohmann reads, and where each non-finite word was replaced by "null": (offset in
  // the copy just after the replacement, bytes the copy is longer than the text up to there).
  std::string copy;
  copy.reserve(text.size());
  std::vector<std::pair<std::size_t, std::ptrdiff_t>> shifts;
  std::ptrdiff_t shift = 0;
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      copy += c;
      if (c == '\\' && i + 1 < text.size())
        copy += text[++i];
      else if (c == '"')
        in_string = false;
      continue;
    }
    if (c == '"') in_string = true;
    if (c == '[' || c == '{') {
      if (++depth > max_depth)
        RAYPROBE_THROW(parse_error(id, "arrays and objects nesting deeper than 200 levels",
                                   json_place(text, i, file)));
    }
    if (c == ']' || c == '}') --depth;
    bool replaced = false;
    for (std::string_view word : {"-Infinity", "Infinity", "-NaN", "NaN"})
      if (text.substr(i, word.size()) == word) {
        copy += "null";
        shift += 4 - static_cast<std::ptrdiff_t>(word.size());
        shifts.emplace_back(copy.size(), shift);
        i += word.size() - 1;
        replaced = true;
        break;
      }
    if (!replaced) copy += c;
  }
  try {
    return nlohmann::ordered_json::parse(copy);
  } catch (const nlohmann::ordered_json::parse_error& e) {
    // e.byte: 1-based, in the copy, of the byte the parser stopped at; back to the text's offset.
    const std::size_t in_copy = e.byte == 0 ? 0 : e.byte - 1;
    std::ptrdiff_t back = 0;
    for (const auto& [at, s] : shifts)
      if (at <= in_copy) back = s;
    const std::size_t offset =
        static_cast<std::size_t>(static_cast<std::ptrdiff_t>(in_copy) - back);
    // nlohmann's what(): "[json.exception.parse_error.101] parse error at line 1, column 17:
    // syntax error while parsing value - ..."; its reason is what follows the place.
    std::string why = e.what();
    const std::size_t place = why.find("parse error");
    const std::size_t colon = why.find(": ", place == std::string::npos ? 0 : place);
    if (colon != std::string::npos) why = why.substr(colon + 2);
    RAYPROBE_THROW(parse_error(id, "malformed JSON: " + why, json_place(text, offset, file)));
  } catch (const nlohmann::ordered_json::exception& e) {
    // Another refusal of the parser (a number beyond double's range): its reason, without
    // nlohmann's "[json.exception...] " tag; nlohmann gives no place.
    std::string why = e.what();
    if (const std::size_t tag = why.find("] ");
        why.rfind("[json.exception.", 0) == 0 && tag != std::string::npos)
      why = why.substr(tag + 2);
    RAYPROBE_THROW(parse_error(id, "malformed JSON: " + why, location{file, 0, 0, 0, false}));
  }
}

/// The kind of a JSON value, for messages: "null", "a boolean", "a number", ...
inline const char* describe(const nlohmann::ordered_json& v) {
  switch (v.type()) {
    case nlohmann::ordered_json::value_t::null:
      return "null";
    case nlohmann::ordered_json::value_t::boolean:
      return "a boolean";
    case nlohmann::ordered_json::value_t::number_integer:
    case nlohmann::ordered_json::value_t::number_unsigned:
    case nlohmann::ordered_json::value_t::number_float:
      return "a number";
    case nlohmann::ordered_json::value_t::string:
      return "a string";
    case nlohmann::ordered_json::value_t::array:
      return "an array";
    case nlohmann::ordered_json::value_t::object:
      return "an object";
    default:
      return "a binary value";
  }
}

/// The member `key` of the object `obj`, or nullptr (also when `obj` is no object).
inline const nlohmann::ordered_json* member_of(const nlohmann::ordered_json& obj,
                                               std::string_view key) {
  if (!obj.is_object()) return nullptr;
  const auto it = obj.find(std::string(key));
  return it == obj.end() ? nullptr : &*it;
}

}  // namespace rayprobe::detail
