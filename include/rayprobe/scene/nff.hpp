#pragma once
/// \file scene/nff.hpp
/// Neutral File Format (NFF, Eric Haines's NFF.TXT) reading and writing.
///
/// write_nff prints what the SPD library prints for NFF output (libpr1.c, libpr2.c, libply.c, NFF
/// branches, curved primitives): `b`, then the `v` block, the `l` lines, then each `f` followed by
/// the objects that use it; every real as printf `%g`, i.e. 6 significant digits; a cone on one
/// line. A generator that adds what the SPD program outputs, in its order, therefore reproduces
/// the program's text byte for byte (the SPD library splits patches into triangles before printing
/// them: add triangles). Materials are printed in list order, unused ones too, and an `f` again for
/// an object whose material was already passed; a light colour the scene carries is printed as
/// NFF.TXT's optional RGB (the SPD library never prints one). The 6 digits are all write_nff keeps:
/// read(write(s)) equals s rounded to 6 significant digits, and writing that again gives the same
/// text. A scene NFF cannot hold (non-finite values, a polygon of fewer than 3 vertices) is a
/// usage_error.
///
/// read_nff accepts NFF.TXT: tokens separated by any whitespace (an entity may span lines or share
/// one); `#` where a word could start begins a comment to the end of the line (inside a word, as
/// in MSVC's `1.#INF`, it is part of the word and so an error); the `v` sub-keywords in any order,
/// `hither` optional (files older than NFF 2.7 lack it; the view default is used); `l` with or
/// without a colour. It is strict where a lenient reading would be a silent wrong value: a file
/// without a `v` block, an object before it (NFF.TXT requires the view first, and the testing
/// procedure needs it), a second `v`, an unknown keyword, a count or number that is missing,
/// malformed, NaN, infinite or out of range, a polygon or patch of fewer than 3 vertices, a cone
/// whose base and apex coincide, `from` equal to `at`, a zero `up`, an angle outside (0, 180), a
/// resolution outside [1, 2^20], a word longer than 256 characters — each a parse_error
/// `[rayprobe.nff] file:line:col: what was expected` (columns count bytes from 1). Memory is one
/// 64 KiB block plus the scene.

#include <fstream>
#include <istream>
#include <ostream>
#include <string>

#include "../probe/error.hpp"
#include "detail/nff_reader.hpp"
#include "detail/nff_writer.hpp"
#include "scene.hpp"

namespace rayprobe::scene {

/// Reads an NFF scene from a stream; `filename` names it in errors and becomes scene::name.
inline scene read_nff(std::istream& in, const std::string& filename) {
  return detail::nff_parser(in, filename).run();
}

/// Reads an NFF file; io_error("rayprobe.nff", ...) if it cannot be opened.
inline scene read_nff_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) RAYPROBE_THROW(io_error("rayprobe.nff", "cannot open file", location{path, 0, 0}));
  return detail::nff_parser(in, path).run();
}

/// Writes s as NFF text in the SPD library's format; usage_error for non-finite values.
inline void write_nff(const scene& s, std::ostream& out) { detail::nff_write(s, out); }

/// Writes s as an NFF file; io_error("rayprobe.nff", ...) if it cannot be created or written.
inline void write_nff_file(const scene& s, const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) RAYPROBE_THROW(io_error("rayprobe.nff", "cannot create file", location{path, 0, 0}));
  detail::nff_write(s, out);
  out.close();
  if (!out) RAYPROBE_THROW(io_error("rayprobe.nff", "writing failed", location{path, 0, 0}));
}

}  // namespace rayprobe::scene
