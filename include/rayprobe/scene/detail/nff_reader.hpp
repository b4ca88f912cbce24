#pragma once
/// \file scene/detail/nff_reader.hpp
/// The NFF parser: entities of NFF.TXT over the token stream of nff_lexer, each value checked,
/// every problem a parse_error naming file, line, column and what was expected.

#include <algorithm>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "../../probe/error.hpp"
#include "../scene.hpp"
#include "nff_lexer.hpp"
#include "../../method/number.hpp"

namespace rayprobe::scene::detail {

/// What a run of numbers belongs to, spelled out only when a message needs it.
struct nff_context {
  const char* part = nullptr;  // e.g. " (base)"
  long long vertex = 0;        // 1-based vertex number, 0 for none
  long long of = 0;
  std::string str() const {
    std::string s = part != nullptr ? part : "";
    if (vertex > 0) s += " (vertex " + std::to_string(vertex) + " of " + std::to_string(of) + ")";
    return s;
  }
};

/// Parses one NFF stream into a scene; see read_nff for the rules.
class nff_parser {
 public:
  nff_parser(std::istream& in, const std::string& file) : lex_(in, file), b_(s_) {}

  scene run() {
    s_.name = lex_.file();
    bool any = false;
    while (lex_.peek()) {
      any = true;
      const std::string kw = lex_.tok().text;
      const location at = lex_.here();
      lex_.consume();
      if (kw == "v") {
        if (have_view_)
          lex_.fail(
              "second 'v' view block (the first is at line " + std::to_string(view_line_) + ")",
              at);
        view_line_ = at.line;
        read_view();
        have_view_ = true;
        continue;
      }
      if (kw == "b") {
        s_.background = numbers3("'b'");
        continue;
      }
      if (kw == "l") {
        read_light();
        continue;
      }
      if (kw == "f") {
        read_material();
        continue;
      }
      const bool is_object = kw == "s" || kw == "c" || kw == "p" || kw == "pp";
      if (!is_object) {
        if (is_keyword(kw))
          lex_.fail("'" + kw + "' outside a 'v' view block (it must follow 'v')", at);
        lex_.fail("unknown keyword " + nff_quote(kw) +
                      " (expected one of v, b, l, f, c, s, p, pp or a # comment)",
                  at);
      }
      if (!have_view_)
        lex_.fail("'" + kw + "' before the 'v' view block (NFF needs the view before any object)",
                  at);
      if (kw == "s")
        read_sphere();
      else if (kw == "c")
        read_cone(at);
      else if (kw == "p")
        read_polygon(false);
      else
        read_polygon(true);
    }
    if (!any)
      lex_.fail("empty file: expected an NFF scene starting with a 'v' view block",
                lex_.end_location());
    if (!have_view_) lex_.fail("no 'v' view block in the file", lex_.end_location());
    return std::move(s_);
  }

 private:
  // Reads `count` finite numbers after `what` into out.
  void numbers(double* out, std::size_t count, const char* what, const nff_context& ctx = {}) {
    for (std::size_t i = 0; i < count; ++i) {
      if (!lex_.peek())
        lex_.fail(expected(count, what, ctx, i) + " before the end of the file",
                  lex_.end_location());
      const nff_token& t = lex_.tok();
      double v = 0;
      switch (nff_parse_double(t.text, v)) {
        case nff_number_status::ok:
          break;
        case nff_number_status::not_a_number:
          lex_.fail(expected(count, what, ctx, i) +
                        (is_keyword(t.text) ? std::string() : ", then " + nff_quote(t.text)),
                    lex_.here());
        case nff_number_status::malformed:
          lex_.fail("malformed number " + nff_quote(t.text) + " after " + what + ctx.str(),
                    lex_.here());
        case nff_number_status::non_finite:
          lex_.fail("non-finite number " + nff_quote(t.text) + " after " + what + ctx.str() +
                        " (NaN and infinity are not accepted)",
                    lex_.here());
        case nff_number_status::out_of_range:
          lex_.fail("number " + nff_quote(t.text) + " after " + what + ctx.str() +
                        " is out of the range of a double",
                    lex_.here());
      }
      out[i] = v;
      lex_.consume();
    }
  }
  static bool is_keyword(const std::string& t) {
    static const char* const words[] = {"v",  "b",    "l",  "f",  "c",     "s",      "p",
                                        "pp", "from", "at", "up", "angle", "hither", "resolution"};
    for (const char* w : words)
      if (t == w) return true;
    return false;
  }
  static std::string expected(std::size_t count, const char* what, const nff_context& ctx,
                              std::size_t found) {
    return "expected " + std::to_string(count) + (count == 1 ? " number" : " numbers") + " after " +
           what + ctx.str() + ", found " + std::to_string(found);
  }
  vec3 numbers3(const char* what, const nff_context& ctx = {}) {
    double v[3];
    numbers(v, 3, what, ctx);
    return vec3{v[0], v[1], v[2]};
  }
  double number1(const char* what) {
    double v;
    numbers(&v, 1, what);
    return v;
  }
  // An integer token after `what`, in [lo, hi].
  long long integer(const char* what, const char* meaning, long long lo, long long hi) {
    if (!lex_.peek())
      lex_.fail(
          "expected " + std::string(meaning) + " after " + what + " before the end of the file",
          lex_.end_location());
    long long v = 0;
    if (!nff_parse_int(lex_.tok().text, v))
      lex_.fail("expected " + std::string(meaning) + " (an integer) after " + what + ", found " +
                    nff_quote(lex_.tok().text),
                lex_.here());
    if (v < lo || v > hi)
      lex_.fail(std::string(meaning) + " after " + what + " must be in [" + std::to_string(lo) +
                    ", " + std::to_string(hi) + "], found " + std::to_string(v),
                lex_.here());
    lex_.consume();
    return v;
  }
  bool next_is_number() {
    if (!lex_.peek()) return false;
    double v;
    return nff_parse_double(lex_.tok().text, v) != nff_number_status::not_a_number;
  }

  void read_view() {
    view v;
    bool from = false, at = false, up = false, angle = false, hither = false, res = false;
    location angle_at, from_at;
    for (;;) {
      if (!lex_.peek()) break;
      const std::string kw = lex_.tok().text;
      bool* seen = kw == "from"         ? &from
                   : kw == "at"         ? &at
                   : kw == "up"         ? &up
                   : kw == "angle"      ? &angle
                   : kw == "hither"     ? &hither
                   : kw == "resolution" ? &res
                                        : nullptr;
      if (seen == nullptr) break;
      if (*seen) lex_.fail("'" + kw + "' given twice in the 'v' block", lex_.here());
      *seen = true;
      const location where = lex_.here();
      lex_.consume();
      const std::string quoted = "'" + kw + "'";
      const char* what = quoted.c_str();
      if (kw == "from") {
        v.from = numbers3(what);
        from_at = where;
      } else if (kw == "at") {
        v.at = numbers3(what);
      } else if (kw == "up") {
        v.up = numbers3(what);
      } else if (kw == "angle") {
        angle_at = where;
        v.angle = number1(what);
        if (!(v.angle > 0 && v.angle < 180))
          lex_.fail("view angle must be between 0 and 180 degrees, found " + num(v.angle), where);
      } else if (kw == "hither") {
        v.hither = number1(what);
        if (v.hither < 0) lex_.fail("hither must not be negative, found " + num(v.hither), where);
      } else {
        v.width = static_cast<int>(integer(what, "a horizontal resolution", 1, 1 << 20));
        v.height = static_cast<int>(integer(what, "a vertical resolution", 1, 1 << 20));
      }
    }
    const location end = lex_.peek() ? lex_.here() : lex_.end_location();
    const char* missing = !from    ? "from"
                          : !at    ? "at"
                          : !up    ? "up"
                          : !angle ? "angle"
                          : !res   ? "resolution"
                                   : nullptr;
    if (missing != nullptr)
      lex_.fail(std::string("expected '") + missing + "' in the 'v' block" +
                    (lex_.peek() ? ", found " + nff_quote(lex_.tok().text)
                                 : std::string(" before the end of the file")),
                end);
    if (v.from == v.at) lex_.fail("view 'from' and 'at' are the same point", from_at);
    if (v.up == vec3(0, 0, 0)) lex_.fail("view 'up' is the zero vector", from_at);
    b_.set_view(v);  // hither absent (NFF before version 2.7): view's default
  }

  void read_light() {
    light l;
    l.position = numbers3("'l'");
    if (next_is_number()) {
      l.color = numbers3("'l'", nff_context{" colour"});
      l.has_color = true;
    }
    b_.add_light(l);
  }

  void read_material() {
    double v[8];
    numbers(v, 8, "'f'");
    material m;
    m.color = vec3{v[0], v[1], v[2]};
    m.kd = v[3];
    m.ks = v[4];
    m.shine = v[5];
    m.t = v[6];
    m.ior = v[7];
    b_.set_material(m);
  }

  void read_sphere() {
    double v[4];
    numbers(v, 4, "'s'");
    b_.add(sphere{vec3{v[0], v[1], v[2]}, v[3]});
  }

  void read_cone(const location& at) {
    double v[8];
    numbers(v, 4, "'c'", nff_context{" (base)"});
    numbers(v + 4, 4, "'c'", nff_context{" (apex)"});
    cone c{vec3{v[0], v[1], v[2]}, v[3], vec3{v[4], v[5], v[6]}, v[7]};
    if (c.base == c.apex) lex_.fail("cone base and apex are the same point", at);
    b_.add(c);
  }

  void read_polygon(bool with_normals) {
    const char* what = with_normals ? "'pp'" : "'p'";
    if (!lex_.peek())
      lex_.fail(
          std::string("expected a vertex count after ") + what + " before the end of the file",
          lex_.end_location());
    const location count_at = lex_.here();
    long long n = integer(what, "a vertex count", 0, 1LL << 31);
    if (n < 3)
      lex_.fail(std::string(with_normals ? "patch" : "polygon") +
                    " needs at least 3 vertices, found " + std::to_string(n),
                count_at);
    std::vector<vec3> verts, norms;
    // Grow with the data actually read: a huge count in a short file allocates nothing large.
    const auto reserve = static_cast<std::size_t>(std::min<long long>(n, 64));
    verts.reserve(reserve);
    if (with_normals) norms.reserve(reserve);
    for (long long i = 0; i < n; ++i) {
      const nff_context ctx{nullptr, i + 1, n};
      if (with_normals) {
        double v[6];
        numbers(v, 6, what, ctx);
        verts.emplace_back(v[0], v[1], v[2]);
        norms.emplace_back(v[3], v[4], v[5]);
      } else {
        verts.push_back(numbers3(what, ctx));
      }
    }
    if (with_normals)
      b_.add(patch{std::move(verts), std::move(norms)});
    else
      b_.add(polygon{std::move(verts)});
  }

  static std::string num(double x) { return number::general(x, 6); }

  nff_lexer lex_;
  scene s_;
  builder b_;
  bool have_view_ = false;
  std::uint64_t view_line_ = 0;
};

}  // namespace rayprobe::scene::detail
