// SPD generators balls, gears, jacks, lattice, mount, the SPD library port they share, and the
// registry: each scene is regenerated and compared with test vectors taken from the original SPD
// programs' NFF output (tests/data/spd/<scene>.txt; see the header of those files).

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <rayprobe/scene/nff.hpp>
#include <rayprobe/scene/spd/spd.hpp>

namespace {

using namespace rayprobe::scene;

std::string g(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string g3(const vec3& v) { return g(v.x) + " " + g(v.y) + " " + g(v.z); }

std::uint64_t fnv1a64(const std::string& s) {
  std::uint64_t h = 0xCBF29CE484222325ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001B3ull;
  }
  return h;
}

/// One block of a vector file: the scene and size, and its lines keyed by their first word
/// ("light" lines are numbered: light0, light1, ...).
struct vector_block {
  std::string name;
  int size = 0;
  std::map<std::string, std::string> lines;
};

std::vector<vector_block> read_vectors(const std::string& scene_name) {
  const std::string path = std::string(RAYPROBE_TEST_DATA) + "/spd/" + scene_name + ".txt";
  std::ifstream in(path);
  REQUIRE(in.good());
  std::vector<vector_block> blocks;
  std::string line;
  int lights = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "scene") {
      blocks.emplace_back();
      ls >> blocks.back().name >> blocks.back().size;
      lights = 0;
      continue;
    }
    REQUIRE(!blocks.empty());
    if (key == "end") continue;
    std::string rest;
    std::getline(ls, rest);
    if (!rest.empty() && rest[0] == ' ') rest.erase(0, 1);
    if (key == "light") key += std::to_string(lights++);
    blocks.back().lines[key] = rest;
  }
  REQUIRE(!blocks.empty());
  return blocks;
}

/// The lines of a vector block, computed from our scene and its write_nff text.
std::map<std::string, std::string> summarize(const scene& s) {
  std::map<std::string, std::string> out;
  std::size_t count[4] = {0, 0, 0, 0};
  const double inf = std::numeric_limits<double>::infinity();
  vec3 lo(inf, inf, inf), hi(-inf, -inf, -inf);
  auto point = [&](const vec3& p) {
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], p[k]);
      hi[k] = std::max(hi[k], p[k]);
    }
  };
  for (const object& o : s.objects) {
    ++count[static_cast<int>(o.kind())];
    switch (o.kind()) {
      case shape_kind::sphere:
        point(std::get<sphere>(o.geometry).center);
        break;
      case shape_kind::cone:
        point(std::get<cone>(o.geometry).base);
        point(std::get<cone>(o.geometry).apex);
        break;
      case shape_kind::polygon:
        for (const vec3& v : std::get<polygon>(o.geometry).vertices) point(v);
        break;
      case shape_kind::patch:
        for (const vec3& v : std::get<patch>(o.geometry).vertices) point(v);
        break;
    }
  }
  // %g rounds monotonically, so the box of the printed numbers is the printed box of ours.
  out["objects"] = std::to_string(s.objects.size()) + " sphere " + std::to_string(count[0]) +
                   " cone " + std::to_string(count[1]) + " polygon " + std::to_string(count[2]) +
                   " patch " + std::to_string(count[3]);
  out["materials"] = std::to_string(s.materials.size());
  out["bbox"] = g3(lo) + " " + g3(hi);
  out["background"] = g3(s.background);
  out["from"] = g3(s.camera.from);
  out["at"] = g3(s.camera.at);
  out["up"] = g3(s.camera.up);
  out["angle"] = g(s.camera.angle) + " hither " + g(s.camera.hither) + " resolution " +
                 std::to_string(s.camera.width) + " " + std::to_string(s.camera.height);
  for (std::size_t i = 0; i < s.lights.size(); ++i)
    out["light" + std::to_string(i)] = g3(s.lights[i].position);
  std::ostringstream text;
  write_nff(s, text);
  const std::string t = text.str();
  out["bytes"] = std::to_string(t.size());
  char hash[20];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(fnv1a64(t)));
  out["fnv1a64"] = hash;
  return out;
}

void check_against_vectors(const std::string& scene_name) {
  for (const vector_block& b : read_vectors(scene_name)) {
    INFO(b.name << " " << b.size);
    REQUIRE(b.name == scene_name);
    const scene s = spd::generate(b.name, b.size);
    CHECK(s.name == b.name + ":" + std::to_string(b.size));
    const auto ours = summarize(s);
    for (const auto& [key, expected] : b.lines) {
      INFO(key);
      const auto it = ours.find(key);
      REQUIRE(it != ours.end());
      CHECK(it->second == expected);
    }
    // no extra lights either
    CHECK(ours.size() == b.lines.size());
  }
}

}  // namespace

TEST_CASE("spd balls matches the original program's output", "[spd][balls]") {
  check_against_vectors("balls");
}

TEST_CASE("spd gears matches the original program's output", "[spd][gears]") {
  check_against_vectors("gears");
}

TEST_CASE("spd jacks matches the original program's output", "[spd][jacks]") {
  check_against_vectors("jacks");
}

TEST_CASE("spd lattice matches the original program's output", "[spd][lattice]") {
  check_against_vectors("lattice");
}

TEST_CASE("spd mount matches the original program's output, old hash included", "[spd][mount]") {
  // size 8 is the first where mount.c's hash shifts by a negative count (see mount_shift)
  check_against_vectors("mount");
}

TEST_CASE("spd catalogue lists the scenes in order with the paper's sizes and counts", "[spd]") {
  const auto& cat = spd::catalogue();
  const char* order[] = {"balls", "gears",    "jacks",  "lattice", "mount",
                         "rings", "sombrero", "teapot", "tetra",   "tree"};
  REQUIRE(cat.size() >= 5);
  REQUIRE(cat.size() <= 10);
  for (std::size_t i = 0; i < cat.size(); ++i) CHECK(std::string(cat[i].name) == order[i]);
  const std::map<std::string, std::pair<int, std::size_t>> paper = {{"balls", {4, 7382}},
                                                                    {"gears", {4, 9345}},
                                                                    {"jacks", {4, 5265}},
                                                                    {"lattice", {12, 8281}},
                                                                    {"mount", {6, 8196}}};
  for (const auto& e : cat) {
    const auto it = paper.find(e.name);
    if (it == paper.end()) continue;  // the other generators are tested with their own files
    INFO(e.name);
    CHECK(e.paper_size == it->second.first);
    CHECK(e.paper_objects == it->second.second);
    CHECK(e.make(e.paper_size).objects.size() == e.paper_objects);
  }
}

TEST_CASE("spd generate refuses unknown names and bad sizes, naming the valid ones", "[spd]") {
  try {
    spd::generate("sphereflake", 4);
    FAIL("no error");
  } catch (const rayprobe::usage_error& e) {
    CHECK(e.id() == "rayprobe.spd");
    const std::string m = e.what();
    CHECK(m.find("sphereflake") != std::string::npos);
    for (const char* n : {"balls", "gears", "jacks", "lattice", "mount"})
      CHECK(m.find(n) != std::string::npos);
  }
  for (const char* n : {"balls", "gears", "jacks", "lattice", "mount"}) {
    INFO(n);
    CHECK_THROWS_AS(spd::generate(n, 0), rayprobe::usage_error);
    CHECK_THROWS_AS(spd::generate(n, -3), rayprobe::usage_error);
    CHECK_THROWS_AS(spd::generate(n, 100000), rayprobe::usage_error);
  }
  try {
    spd::balls(8);
    FAIL("no error");
  } catch (const rayprobe::usage_error& e) {
    CHECK(std::string(e.what()).find("valid sizes are 1 to 7") != std::string::npos);
  }
  // the largest accepted sizes stay within the object limit
  CHECK(spd::detail::balls_count(7) <= spd::detail::lib::max_objects);
  CHECK(spd::detail::balls_count(8) > spd::detail::lib::max_objects);
}

TEST_CASE("spd library polygon output drops near-duplicate vertices in place", "[spd][lib]") {
  using spd::detail::lib::output;
  scene s;
  output out(s, "t");
  vec3 quad[5] = {vec3(0, 0, 0), vec3(1, 0, 0), vec3(1, 0, 1e-7), vec3(1, 1, 0), vec3(0, 0, 5e-7)};
  CHECK(out.polygon(5, quad) == 3);
  REQUIRE(s.objects.size() == 1);
  const auto& p = std::get<polygon>(s.objects[0].geometry);
  REQUIRE(p.vertices.size() == 3);
  CHECK(p.vertices[1] == vec3(1, 0, 1e-7));  // the first of a close pair is the one dropped
  CHECK(p.vertices[2] == vec3(1, 1, 0));     // and the last, too close to the first, is dropped
  CHECK(quad[1] == vec3(1, 0, 1e-7));        // the caller's array holds the collapsed polygon
  vec3 sliver[3] = {vec3(0, 0, 0), vec3(0, 0, 1e-9), vec3(2, 0, 0)};
  CHECK(out.polygon(3, sliver) == 0);
  CHECK(s.objects.size() == 1);
}

TEST_CASE("spd library transform stack moves spheres, cones and polygons", "[spd][lib]") {
  using spd::detail::lib::output;
  using spd::detail::lib::vec4;
  scene s;
  output out(s, "t");
  CHECK_FALSE(out.tx_active());
  out.tx_push();
  out.tx_translate(vec3(1, 2, 3));
  out.tx_scale(vec3(2, 2, 2));  // applies before the translation
  CHECK(out.tx_active());
  out.sphere(vec4(1, 0, 0, 0.5));
  out.cylcone(vec4(0, 0, 0, 1), vec4(0, 1, 0, 0.5));
  vec3 tri[3] = {vec3(0, 0, 0), vec3(1, 0, 0), vec3(0, 1, 0)};
  out.polygon(3, tri);
  out.tx_pop();
  CHECK_FALSE(out.tx_active());
  out.sphere(vec4(1, 0, 0, 0.5));
  REQUIRE(s.objects.size() == 4);
  const auto& a = std::get<sphere>(s.objects[0].geometry);
  CHECK(a.center == vec3(3, 2, 3));
  CHECK(a.radius == 1.0);
  const auto& c = std::get<cone>(s.objects[1].geometry);
  CHECK(c.base == vec3(1, 2, 3));
  CHECK(c.apex == vec3(1, 4, 3));
  CHECK(c.base_radius == 2.0);
  CHECK(c.apex_radius == 1.0);
  CHECK(std::get<polygon>(s.objects[2].geometry).vertices[1] == vec3(3, 2, 3));
  CHECK(std::get<sphere>(s.objects[3].geometry).center == vec3(1, 0, 0));
}

TEST_CASE("spd library Phong power and Gaussian deviates follow the SPD library", "[spd][lib]") {
  using spd::detail::lib::output;
  scene s;
  output out(s, "t");
  out.color(vec3(1, 1, 1), 0, 0.5, 0.5, 0.5, 37.0, 0, 1);
  out.color(vec3(1, 1, 1), 0, 0.5, 0.5, 0.5, 0.0, 0, 1);
  out.color(vec3(1, 1, 1), 0, 0.5, 0.5, 0.5, 90.0, 0, 1);
  REQUIRE(s.materials.size() == 3);
  CHECK(g(s.materials[0].shine) == "3.0827");  // as balls.c prints it
  CHECK(s.materials[1].shine == 100000.0);
  CHECK(s.materials[2].shine == 1.0);
  // lib_gauss_rand is deterministic, and a deviate of unit variance
  double sum = 0, sum2 = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double x = spd::detail::lib::gauss_rand(21 + i);
    sum += x;
    sum2 += x * x;
  }
  CHECK(std::abs(sum / n) < 0.05);
  CHECK(std::abs(sum2 / n - 1.0) < 0.1);
  CHECK(spd::detail::lib::gauss_rand(12345) == spd::detail::lib::gauss_rand(12345));
}
