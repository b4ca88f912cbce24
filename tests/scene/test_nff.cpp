#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <optional>
#include <random>
#include <rayprobe/scene/nff.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace rs = rayprobe::scene;

namespace {

constexpr double pi = 3.14159265358979323846;

/// Phong power from a highlight angle, as lib_output_color computes it.
double spd_phong(double degrees) {
  return std::log(0.5) / std::log(std::cos(pi * degrees / 180.0));
}

/// The opening of `balls -s 1`, built the way a faithful generator would build it.
rs::scene balls_opening() {
  rs::scene s;
  rs::builder b(s);
  b.set_background({0.078, 0.361, 0.753});
  rs::view v;
  v.from = {2.1, 1.3, 1.7};
  v.at = {0, 0, 0};
  v.up = {0, 0, 1};
  v.angle = 45.0;
  v.hither = 0.01;
  v.width = v.height = 512;
  b.set_view(v);
  b.add_light({{4, 3, 2}});
  b.add_light({{1, -4, 4}});
  b.add_light({{-3, 1, 5}});
  // ang = 0 gives the "very very sharp" power 100000 in lib_output_color.
  b.set_material({{1, 0.75, 0.33}, 0.8, 0.0, 100000.0, 0.0, 1.0});
  b.add(rs::polygon{{{12, 12, -0.5}, {-12, 12, -0.5}, {-12, -12, -0.5}, {12, -12, -0.5}}});
  b.set_material({{1, 0.9, 0.7}, 0.5, 0.5, spd_phong(37.0), 0.0, 1.0});
  b.add(rs::sphere{{0, 0, 0}, 0.5});
  b.add(rs::sphere{{0.643951, 0.172546, 0.0}, 1.0 / 6.0});
  b.add(rs::sphere{{0.172546, 0.643951, 1.1102230246251565e-16}, 1.0 / 6.0});
  return s;
}

}  // namespace

TEST_CASE("write_nff prints the SPD library's NFF text", "[nff][write]") {
  const rs::scene s = balls_opening();
  std::ostringstream out;
  rs::write_nff(s, out);
  const std::string expected =
      "b 0.078 0.361 0.753\n"
      "v\n"
      "from 2.1 1.3 1.7\n"
      "at 0 0 0\n"
      "up 0 0 1\n"
      "angle 45\n"
      "hither 0.01\n"
      "resolution 512 512\n"
      "l 4 3 2\n"
      "l 1 -4 4\n"
      "l -3 1 5\n"
      "f 1 0.75 0.33 0.8 0 100000 0 1\n"
      "p 4\n"
      "12 12 -0.5\n"
      "-12 12 -0.5\n"
      "-12 -12 -0.5\n"
      "12 -12 -0.5\n"
      "f 1 0.9 0.7 0.5 0.5 3.0827 0 1\n"
      "s 0 0 0 0.5\n"
      "s 0.643951 0.172546 0 0.166667\n"
      "s 0.172546 0.643951 1.11022e-16 0.166667\n";
  CHECK(out.str() == expected);
}

TEST_CASE("write_nff prints cones on one line, patches with normals, light colours",
          "[nff][write]") {
  rs::scene s;
  rs::builder b(s);
  b.add_light({{1, 2, 3}, {0.5, 0.25, 1}, true});
  b.set_material({{1, 0, 0}, 0.7, 0.3, 20, 0, 1.5});
  b.add(rs::cone{{-0.704769, -0.128258, -0.222149}, 0.075, {0.704769, 0.128258, 0.222149}, 0.075});
  b.add(rs::patch{{{1.4, 0, 2.4}, {0, -1.4, 2.4}, {0, -1.5, 2.4}},
                  {{-0.902861, -0.0, -0.429934},
                   {7.30595e-17, 0.902861, -0.429934},
                   {-6.81889e-17, -0.902861, 0.429934}}});
  std::ostringstream out;
  rs::write_nff(s, out);
  const std::string text = out.str();
  CHECK(text.find("l 1 2 3 0.5 0.25 1\n") != std::string::npos);
  CHECK(text.find("f 1 0 0 0.7 0.3 20 0 1.5\n"
                  "c -0.704769 -0.128258 -0.222149 0.075 0.704769 0.128258 0.222149 0.075\n"
                  "pp 3\n"
                  "1.4 0 2.4 -0.902861 -0 -0.429934\n"
                  "0 -1.4 2.4 7.30595e-17 0.902861 -0.429934\n"
                  "0 -1.5 2.4 -6.81889e-17 -0.902861 0.429934\n") != std::string::npos);
}

TEST_CASE("write_nff prints every material in order, unused ones too", "[nff][write]") {
  rs::scene s;
  rs::builder b(s);
  b.set_material({{1, 0, 0}, 1, 0, 0, 0, 1});
  b.set_material({{0, 1, 0}, 1, 0, 0, 0, 1});
  b.add(rs::sphere{{0, 0, 0}, 1});
  b.set_material({{0, 0, 1}, 1, 0, 0, 0, 1});
  std::ostringstream out;
  rs::write_nff(s, out);
  const std::string text = out.str();
  const auto red = text.find("f 1 0 0 ");
  const auto green = text.find("f 0 1 0 ");
  const auto sphere = text.find("s 0 0 0 1\n");
  const auto blue = text.find("f 0 0 1 ");
  REQUIRE(red != std::string::npos);
  REQUIRE(green != std::string::npos);
  REQUIRE(sphere != std::string::npos);
  REQUIRE(blue != std::string::npos);
  CHECK(red < green);
  CHECK(green < sphere);
  CHECK(sphere < blue);
}

TEST_CASE("write_nff refuses values it cannot print as NFF", "[nff][write]") {
  rs::scene s;
  rs::builder b(s);
  b.add(rs::sphere{{0, std::nan(""), 0}, 1});
  std::ostringstream out;
  CHECK_THROWS_AS(rs::write_nff(s, out), rayprobe::usage_error);
  rs::scene t;
  rs::builder(t).add(rs::polygon{{{0, 0, 0}, {1, 0, 0}}});
  CHECK_THROWS_WITH(rs::write_nff(t, out), Catch::Contains("fewer than 3"));
}

// ---- reading ------------------------------------------------------------------------------------

namespace {

const char* const view_block =
    "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 1\nresolution 8 8\n";  // lines 1-7

rs::scene parse(const std::string& text) {
  std::istringstream in(text);
  return rs::read_nff(in, "t.nff");
}

/// what() of the parse_error the text raises, or "no error".
std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const rayprobe::parse_error& e) {
    return e.what();
  }
  return "no error";
}

bool same_vecs(const std::vector<rs::vec3>& a, const std::vector<rs::vec3>& b) { return a == b; }

bool same_shape(const rs::shape& a, const rs::shape& b) {
  if (a.index() != b.index()) return false;
  if (auto* s = std::get_if<rs::sphere>(&a)) {
    const auto& t = std::get<rs::sphere>(b);
    return s->center == t.center && s->radius == t.radius;
  }
  if (auto* c = std::get_if<rs::cone>(&a)) {
    const auto& d = std::get<rs::cone>(b);
    return c->base == d.base && c->apex == d.apex && c->base_radius == d.base_radius &&
           c->apex_radius == d.apex_radius;
  }
  if (auto* p = std::get_if<rs::polygon>(&a))
    return same_vecs(p->vertices, std::get<rs::polygon>(b).vertices);
  const auto& p = std::get<rs::patch>(a);
  const auto& q = std::get<rs::patch>(b);
  return same_vecs(p.vertices, q.vertices) && same_vecs(p.normals, q.normals);
}

/// Exact equality of everything NFF carries (the name aside).
bool same_scene(const rs::scene& a, const rs::scene& b) {
  const rs::view &u = a.camera, &v = b.camera;
  if (!(u.from == v.from && u.at == v.at && u.up == v.up && u.angle == v.angle &&
        u.hither == v.hither && u.width == v.width && u.height == v.height))
    return false;
  if (a.background != b.background) return false;
  if (a.lights.size() != b.lights.size() || a.materials.size() != b.materials.size() ||
      a.objects.size() != b.objects.size())
    return false;
  for (std::size_t i = 0; i < a.lights.size(); ++i) {
    const auto &l = a.lights[i], &m = b.lights[i];
    if (l.position != m.position || l.has_color != m.has_color ||
        (l.has_color && l.color != m.color))
      return false;
  }
  for (std::size_t i = 0; i < a.materials.size(); ++i) {
    const auto &m = a.materials[i], &n = b.materials[i];
    if (m.color != n.color || m.kd != n.kd || m.ks != n.ks || m.shine != n.shine || m.t != n.t ||
        m.ior != n.ior)
      return false;
  }
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    if (a.objects[i].material != b.objects[i].material) return false;
    if (!same_shape(a.objects[i].geometry, b.objects[i].geometry)) return false;
  }
  return true;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE(in);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string to_nff(const rs::scene& s) {
  std::ostringstream out;
  rs::write_nff(s, out);
  return out.str();
}

}  // namespace

TEST_CASE("read_nff reads every NFF entity", "[nff][read]") {
  const rs::scene s = parse(
      "# a comment line\n"
      "v\n"
      "from 1 2 3   # trailing comment\n"
      "at 4 5 6\n"
      "up 0 0 1\n"
      "angle 30\n"
      "hither 0.5\n"
      "resolution 640 480\n"
      "b 0.1 0.2 0.3\n"
      "l 1 1 1\n"
      "l 2 2 2 0.5 0.6 0.7\n"
      "f 1 0.5 0.25 0.8 0.2 3.0827 0.1 1.5\n"
      "s 0 0 0 1\n"
      "c\n1 2 3 0.5\n4 5 6 0.25\n"
      "p 3\n0 0 0\n1 0 0\n0 1 0\n"
      "pp 3 0 0 0 0 0 1  1 0 0 0 0 1  0 1 0 0 0 1\n");
  CHECK(s.name == "t.nff");
  CHECK(s.camera.from == rs::vec3(1, 2, 3));
  CHECK(s.camera.at == rs::vec3(4, 5, 6));
  CHECK(s.camera.up == rs::vec3(0, 0, 1));
  CHECK(s.camera.angle == 30.0);
  CHECK(s.camera.hither == 0.5);
  CHECK(s.camera.width == 640);
  CHECK(s.camera.height == 480);
  CHECK(s.background == rs::vec3(0.1, 0.2, 0.3));
  REQUIRE(s.lights.size() == 2);
  CHECK_FALSE(s.lights[0].has_color);
  CHECK(s.lights[1].has_color);
  CHECK(s.lights[1].color == rs::vec3(0.5, 0.6, 0.7));
  REQUIRE(s.materials.size() == 1);
  CHECK(s.materials[0].color == rs::vec3(1, 0.5, 0.25));
  CHECK(s.materials[0].kd == 0.8);
  CHECK(s.materials[0].ks == 0.2);
  CHECK(s.materials[0].shine == 3.0827);
  CHECK(s.materials[0].t == 0.1);
  CHECK(s.materials[0].ior == 1.5);
  REQUIRE(s.objects.size() == 4);
  CHECK(s.objects[0].kind() == rs::shape_kind::sphere);
  const auto& c = std::get<rs::cone>(s.objects[1].geometry);
  CHECK(c.base == rs::vec3(1, 2, 3));
  CHECK(c.base_radius == 0.5);
  CHECK(c.apex == rs::vec3(4, 5, 6));
  CHECK(c.apex_radius == 0.25);
  CHECK(std::get<rs::polygon>(s.objects[2].geometry).vertices.size() == 3);
  const auto& pp = std::get<rs::patch>(s.objects[3].geometry);
  CHECK(pp.vertices[1] == rs::vec3(1, 0, 0));
  CHECK(pp.normals[2] == rs::vec3(0, 0, 1));
}

TEST_CASE("read_nff: a cone on one line and on three lines read the same", "[nff][read]") {
  const std::string head = view_block;
  const rs::scene one = parse(head + "c 0 0 0 1 0 0 2 0.5\n");
  const rs::scene three = parse(head + "c\n0 0 0 1\n0 0 2 0.5\n");
  const rs::scene spread = parse(head + "c\n\n 0\t0 0\r\n1 # base\n0 0 2 0.5");
  REQUIRE(one.objects.size() == 1);
  CHECK(same_scene(one, three));
  CHECK(same_scene(one, spread));
  CHECK(std::get<rs::cone>(one.objects[0].geometry).apex == rs::vec3(0, 0, 2));
}

TEST_CASE("read_nff accepts the number forms SPD programs print", "[nff][read]") {
  const rs::scene s =
      parse(std::string(view_block) + "s 1e-05 -0 .5 +2\ns 5. 1E+02 -1.5e-3 0.166667\n");
  const auto& a = std::get<rs::sphere>(s.objects[0].geometry);
  CHECK(a.center == rs::vec3(1e-05, 0, 0.5));
  CHECK(std::signbit(a.center.y));
  CHECK(a.radius == 2.0);
  const auto& b = std::get<rs::sphere>(s.objects[1].geometry);
  CHECK(b.center == rs::vec3(5, 100, -1.5e-3));
  CHECK(b.radius == 0.166667);
}

TEST_CASE("read_nff: hither is optional, sub-keywords in any order", "[nff][read]") {
  const rs::scene s = parse("v resolution 4 2 angle 60 up 0 1 0 at 0 0 0 from 1 1 1\ns 0 0 0 1");
  CHECK(s.camera.width == 4);
  CHECK(s.camera.height == 2);
  CHECK(s.camera.angle == 60);
  CHECK(s.camera.hither == rs::view{}.hither);
}

TEST_CASE("read_nff error messages name file, line, column and what", "[nff][read][errors]") {
  const std::string v = view_block;
  SECTION("truncated mid-object") {
    CHECK(error_of(v + "s 1 2") ==
          "[rayprobe.nff] t.nff:8:6: expected 4 numbers after 's', found 2 before the end of the "
          "file");
    CHECK(error_of(v + "p 4\n0 0 0\n1 0 0\n") ==
          "[rayprobe.nff] t.nff:11:1: expected 3 numbers after 'p' (vertex 3 of 4), found 0 before "
          "the end of the file");
    CHECK(
        error_of(v + "c 0 0 0 1\n0 0") ==
        "[rayprobe.nff] t.nff:9:4: expected 4 numbers after 'c' (apex), found 2 before the end of "
        "the file");
    CHECK(
        error_of(v + "pp") ==
        "[rayprobe.nff] t.nff:8:3: expected a vertex count after 'pp' before the end of the file");
    CHECK(error_of("v\nfrom 0 0 5\nat 0 0") ==
          "[rayprobe.nff] t.nff:3:7: expected 3 numbers after 'at', found 2 before the end of the "
          "file");
  }
  SECTION("wrong token") {
    CHECK(error_of("v\nfrom 0 0\nat 0 0 0\nup 0 1 0\nangle 45\nresolution 8 8\n") ==
          "[rayprobe.nff] t.nff:3:1: expected 3 numbers after 'from', found 2");
    CHECK(error_of(v + "s 1 2 x 4\n") ==
          "[rayprobe.nff] t.nff:8:7: expected 4 numbers after 's', found 2, then 'x'");
    CHECK(error_of(v + "s 1 2 1.2.3 4\n") ==
          "[rayprobe.nff] t.nff:8:7: malformed number '1.2.3' after 's'");
    CHECK(error_of(v + "p 3.5\n") ==
          "[rayprobe.nff] t.nff:8:3: expected a vertex count (an integer) after 'p', found '3.5'");
    CHECK(error_of("v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nresolution 8 x\n") ==
          "[rayprobe.nff] t.nff:6:14: expected a vertical resolution (an integer) after "
          "'resolution', found 'x'");
    CHECK(error_of("v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\ns 0 0 0 1\n") ==
          "[rayprobe.nff] t.nff:6:1: expected 'resolution' in the 'v' block, found 's'");
    CHECK(error_of("v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 200\nresolution 8 8\n") ==
          "[rayprobe.nff] t.nff:5:1: view angle must be between 0 and 180 degrees, found 200");
    CHECK(error_of(v + "c 0 0 0 1 0 0 0 1\n") ==
          "[rayprobe.nff] t.nff:8:1: cone base and apex are the same point");
    CHECK(error_of(v + v) ==
          "[rayprobe.nff] t.nff:8:1: second 'v' view block (the first is at line 1)");
  }
  SECTION("NaN and infinity") {
    CHECK(error_of(v + "s 0 nan 0 1\n") ==
          "[rayprobe.nff] t.nff:8:5: non-finite number 'nan' after 's' (NaN and infinity are not "
          "accepted)");
    CHECK(error_of(v + "f 1 1 1 1 0 0 0 INF\n") ==
          "[rayprobe.nff] t.nff:8:17: non-finite number 'INF' after 'f' (NaN and infinity are not "
          "accepted)");
    CHECK(error_of(v + "p 3\n0 0 0\n1 0 0\n0 -infinity 0\n") ==
          "[rayprobe.nff] t.nff:11:3: non-finite number '-infinity' after 'p' (vertex 3 of 3) (NaN "
          "and infinity are not accepted)");
    CHECK(
        error_of("v\nfrom 0 0 NaN(1)\n") ==
        "[rayprobe.nff] t.nff:2:10: non-finite number 'NaN(1)' after 'from' (NaN and infinity are "
        "not accepted)");
    CHECK(error_of(v + "s 0 0 0 1.#INF\n") ==
          "[rayprobe.nff] t.nff:8:9: malformed number '1.#INF' after 's'");
    CHECK(error_of(v + "s 0 0 0 1e999\n") ==
          "[rayprobe.nff] t.nff:8:9: number '1e999' after 's' is out of the range of a double");
  }
  SECTION("polygon with fewer than 3 vertices") {
    CHECK(error_of(v + "p 2\n0 0 0\n1 0 0\n") ==
          "[rayprobe.nff] t.nff:8:3: polygon needs at least 3 vertices, found 2");
    CHECK(error_of(v + "pp 0\n") ==
          "[rayprobe.nff] t.nff:8:4: patch needs at least 3 vertices, found 0");
    CHECK(
        error_of(v + "p -3\n") ==
        "[rayprobe.nff] t.nff:8:3: a vertex count after 'p' must be in [0, 2147483648], found -3");
  }
  SECTION("missing view") {
    CHECK(error_of("b 0 0 0\ns 0 0 0 1\n") ==
          "[rayprobe.nff] t.nff:2:1: 's' before the 'v' view block (NFF needs the view before any "
          "object)");
    CHECK(error_of("b 0 0 0\nl 1 1 1\n") ==
          "[rayprobe.nff] t.nff:3:1: no 'v' view block in the file");
  }
  SECTION("unknown keyword") {
    CHECK(
        error_of(v + "\n  sphere 0 0 0 1\n") ==
        "[rayprobe.nff] t.nff:9:3: unknown keyword 'sphere' (expected one of v, b, l, f, c, s, p, "
        "pp or a # comment)");
    CHECK(error_of(v + "from 1 2 3\n") ==
          "[rayprobe.nff] t.nff:8:1: 'from' given twice in the 'v' block");
    CHECK(error_of(v + "s 0 0 0 1\nfrom 1 2 3\n") ==
          "[rayprobe.nff] t.nff:9:1: 'from' outside a 'v' view block (it must follow 'v')");
    CHECK(
        error_of(std::string("\x01\xff", 2)) ==
        "[rayprobe.nff] t.nff:1:1: unknown keyword '\\x01\\xff' (expected one of v, b, l, f, c, s, "
        "p, pp or a # comment)");
  }
  SECTION("empty file") {
    CHECK(error_of("") ==
          "[rayprobe.nff] t.nff:1:1: empty file: expected an NFF scene starting with a 'v' view "
          "block");
    CHECK(error_of("# only\n  # comments\n\n") ==
          "[rayprobe.nff] t.nff:4:1: empty file: expected an NFF scene starting with a 'v' view "
          "block");
  }
}

TEST_CASE("read_nff_file reports a file it cannot open", "[nff][read][errors]") {
  CHECK_THROWS_AS(rs::read_nff_file(RAYPROBE_TEST_DATA "/nff/does_not_exist.nff"),
                  rayprobe::io_error);
  CHECK_THROWS_WITH(rs::read_nff_file(RAYPROBE_TEST_DATA "/nff/does_not_exist.nff"),
                    Catch::Contains("[rayprobe.nff]") && Catch::Contains("does_not_exist.nff"));
  // A directory opens on some systems but cannot be read.
  CHECK_THROWS_AS(rs::read_nff_file(RAYPROBE_TEST_DATA "/nff"), rayprobe::io_error);
}

TEST_CASE("read_nff never crashes on truncated or garbage input", "[nff][read][errors]") {
  // Every prefix of an SPD file is read or refused with a parse_error. A prefix that ends after a
  // complete object line is the scene of the lines so far: it is read, with those objects. One
  // that ends inside a line is read only when that line still has all its numbers (the last one
  // shortened); missing numbers are refused, never filled in.
  const std::string text = slurp(RAYPROBE_TEST_DATA "/nff/spd_jacks_1.nff");
  const rs::scene whole = parse(text);
  const std::size_t body = text.find("\nc ") + 1;  // the first object line
  REQUIRE(body > 1);
  auto words = [](const std::string& line) {
    std::istringstream in(line);
    std::size_t n = 0;
    for (std::string w; in >> w;) ++n;
    return n;
  };
  std::size_t rejected = 0, complete = 0, shortened = 0;
  for (std::size_t n = 0; n <= text.size(); ++n) {
    const std::string prefix = text.substr(0, n);
    std::optional<rs::scene> read;
    try {
      read = parse(prefix);
    } catch (const rayprobe::parse_error&) {
      ++rejected;
    }
    if (n <= body) continue;
    const std::size_t line = prefix.rfind('\n') + 1;
    std::size_t objects = 0;  // object lines that end within the prefix
    for (std::size_t at = body; at < line; at = text.find('\n', at) + 1) ++objects;
    INFO("prefix of " << n << " characters, " << objects << " complete object lines");
    if (line == n) {
      ++complete;
      REQUIRE(read);
      rs::scene want = whole;
      want.objects.resize(objects);
      CHECK(same_scene(*read, want));
    } else if (read) {
      ++shortened;
      const std::string full_line = text.substr(line, text.find('\n', line) - line);
      CHECK(words(prefix.substr(line)) == words(full_line));
      CHECK(read->objects.size() == objects + 1);
    }
  }
  CHECK(complete == whole.objects.size());
  CHECK(shortened > 0);
  CHECK(rejected > 0);
  std::mt19937 rng(12345);
  std::size_t garbage_rejected = 0;
  for (int round = 0; round < 200; ++round) {
    std::string g = text;
    for (int k = 0; k < 4; ++k) g[rng() % g.size()] = static_cast<char>(rng() % 256);
    try {
      parse(g);
    } catch (const rayprobe::parse_error&) {
      ++garbage_rejected;
    }
  }
  CHECK(garbage_rejected > 0);
}

// ---- round trips ------------------------------------------------------------------------------

TEST_CASE("read then write reproduces SPD output byte for byte", "[nff][roundtrip]") {
  for (const char* name :
       {"balls", "jacks", "lattice", "mount", "rings", "teapot", "tetra", "tree"}) {
    INFO(name);
    const std::string path = std::string(RAYPROBE_TEST_DATA "/nff/spd_") + name + "_1.nff";
    const std::string original = slurp(path);
    const rs::scene s = rs::read_nff_file(path);
    CHECK(!s.objects.empty());
    CHECK(to_nff(s) == original);
  }
}

TEST_CASE("read, write, read gives the same scene, and a second write the same text",
          "[nff][roundtrip]") {
  const rs::scene a = rs::read_nff_file(RAYPROBE_TEST_DATA "/nff/spd_teapot_1.nff");
  const std::string text = to_nff(a);
  const rs::scene b = parse(text);
  CHECK(same_scene(a, b));
  CHECK(to_nff(b) == text);
}

TEST_CASE("write_nff keeps 6 significant digits, and the second write is exact",
          "[nff][roundtrip]") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1000.0, 1000.0);
  rs::scene s;
  rs::builder b(s);
  rs::view v;
  v.from = {u(rng), u(rng), u(rng)};
  b.set_view(v);
  b.add_light({{u(rng), u(rng), u(rng)}, {0.3, 0.6, 0.9}, true});
  b.set_material({{0.1, 0.2, 0.3}, 0.7, 0.3, 12.3456789, 0.1, 1.33});
  for (int i = 0; i < 50; ++i) {
    b.add(rs::sphere{{u(rng), u(rng), u(rng)}, std::abs(u(rng)) + 1});
    b.add(rs::cone{{u(rng), u(rng), u(rng)}, 1.0 / 3.0, {u(rng), u(rng), u(rng)}, 2.0 / 3.0});
    b.add(rs::polygon{{{u(rng), u(rng), u(rng)},
                       {u(rng), u(rng), u(rng)},
                       {u(rng), u(rng), u(rng)},
                       {u(rng), u(rng), u(rng)}}});
  }
  const std::string first = to_nff(s);
  const rs::scene r = parse(first);
  REQUIRE(r.objects.size() == s.objects.size());
  auto close = [](double x, double y) { return std::abs(x - y) <= 5e-6 * std::abs(y); };
  for (std::size_t i = 0; i < s.objects.size(); i += 3) {
    const auto& p = std::get<rs::sphere>(s.objects[i].geometry);
    const auto& q = std::get<rs::sphere>(r.objects[i].geometry);
    CHECK(close(q.center.x, p.center.x));
    CHECK(close(q.center.z, p.center.z));
    CHECK(close(q.radius, p.radius));
    const auto& c = std::get<rs::cone>(r.objects[i + 1].geometry);
    CHECK(c.base_radius == 0.333333);
    CHECK(close(c.apex.y, std::get<rs::cone>(s.objects[i + 1].geometry).apex.y));
  }
  CHECK(r.materials[0].shine == 12.3457);
  const std::string second = to_nff(r);
  CHECK(second == first);
  CHECK(same_scene(parse(second), r));
}

TEST_CASE("read_nff: tokens and positions across the reader's 64 KiB blocks", "[nff][read]") {
  const std::string v = view_block;  // 7 lines
  for (std::size_t shift = 0; shift < 24; ++shift) {
    // A comment line that ends a few bytes before offset 65536, so the sphere straddles it.
    const std::size_t pad = 65536 - v.size() - 12 + shift;
    const std::string text =
        v + "#" + std::string(pad - 2, 'x') + "\n" + "s 1.23456789 -2.5e-3 3 0.25\n";
    const rs::scene s = parse(text);
    REQUIRE(s.objects.size() == 1);
    const auto& sp = std::get<rs::sphere>(s.objects[0].geometry);
    CHECK(sp.center == rs::vec3(1.23456789, -2.5e-3, 3));
    CHECK(sp.radius == 0.25);
  }
  std::string text = v;
  for (int i = 0; i < 2000; ++i) text += "# " + std::string(60, 'c') + "\n";  // past 128 KiB
  text += "s 0 0 0 1\n   bogus\n";
  CHECK(
      error_of(text) ==
      "[rayprobe.nff] t.nff:2009:4: unknown keyword 'bogus' (expected one of v, b, l, f, c, s, p, "
      "pp or a # comment)");
  CHECK(error_of(v + "s 1 2 3\r\n  @\r\n") ==
        "[rayprobe.nff] t.nff:9:3: expected 4 numbers after 's', found 3, then '@'");
  CHECK(error_of(v + "s " + std::string(300, '9')) ==
        "[rayprobe.nff] t.nff:8:3: token longer than 256 characters");
}

TEST_CASE("write_nff's %g agrees with printf's for values of every magnitude", "[nff][write]") {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> mant(-10.0, 10.0);
  std::uniform_int_distribution<int> expo(-12, 12);
  std::string mismatch;
  for (int i = 0; i < 20000; ++i) {
    const double x = mant(rng) * std::pow(10.0, expo(rng));
    std::ostringstream out;
    {
      rs::detail::nff_printer p(out, "test");
      p.g(x);
      p.flush();
    }
    char want[40];
    std::snprintf(want, sizeof want, "%g", x);
    if (out.str() != want && mismatch.empty()) mismatch = out.str() + " vs " + want;
  }
  for (const double x :
       {0.0, -0.0, 1e-5, 100000.0, 1e6, 123456.5, 0.0001, 9.9999995e-5, 1e300, 5e-324}) {
    std::ostringstream out;
    {
      rs::detail::nff_printer p(out, "test");
      p.g(x);
      p.flush();
    }
    char want[40];
    std::snprintf(want, sizeof want, "%g", x);
    if (out.str() != want && mismatch.empty()) mismatch = out.str() + " vs " + want;
  }
  CHECK(mismatch.empty());
}

// Hidden (run with `scene_tests "[.nff-load]"` in a Release build): writes a million triangles as
// NFF and reports how long read_nff_file takes. Prints the time; asserts only the content.
TEST_CASE("read_nff_file loads a million-object file", "[.nff-load]") {
  constexpr std::size_t n = 1000000;
  rs::scene s;
  rs::builder b(s);
  b.set_material({{1, 1, 1}, 1, 0, 0, 0, 1});
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-100.0, 100.0);
  for (std::size_t i = 0; i < n; ++i) {
    const rs::vec3 a{u(rng), u(rng), u(rng)};
    b.add(rs::polygon{{a, a + rs::vec3(1, 0, 0), a + rs::vec3(0, 1, 0)}});
  }
  const std::string path = RAYPROBE_TEST_OUT "/million.nff";
  rs::write_nff_file(s, path);
  const auto t0 = std::chrono::steady_clock::now();
  const rs::scene r = rs::read_nff_file(path);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("read_nff_file: %zu objects from %s in %.3f s (wall)\n", r.objects.size(),
              path.c_str(), seconds);
  CHECK(r.objects.size() == n);
  std::remove(path.c_str());
}
