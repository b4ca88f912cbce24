// SPD generators rings, sombrero, teapot, tetra, tree against vectors taken from the original
// programs (tests/data/spd/<scene>.txt; the files' headers say how they were made).

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <rayprobe/probe/error.hpp>
#include <rayprobe/scene/nff.hpp>
#include <rayprobe/scene/spd/rings.hpp>
#include <rayprobe/scene/spd/sombrero.hpp>
#include <rayprobe/scene/spd/spd.hpp>
#include <rayprobe/scene/spd/teapot.hpp>
#include <rayprobe/scene/spd/tetra.hpp>
#include <rayprobe/scene/spd/tree.hpp>

namespace rs = rayprobe::scene;

namespace {

// One record of a vector file.
struct spd_vector {
  int size = 0;
  std::array<std::size_t, 5> objects{};  // total, sphere, cone, polygon, patch
  std::size_t materials = 0;
  std::array<double, 3> background{};
  std::array<double, 6> bbox{};   // min x y z, max x y z
  std::array<double, 13> view{};  // from at up angle hither width height
  std::vector<std::array<double, 3>> lights;
  std::size_t nff_bytes = 0;
  std::uint64_t nff_hash = 0;
};

template <std::size_t N>
void read_numbers(std::istringstream& in, std::array<double, N>& a) {
  for (double& x : a) in >> x;
}

std::vector<spd_vector> load_vectors(const std::string& scene_name) {
  const std::string path = std::string(RAYPROBE_TEST_DATA) + "/spd/" + scene_name + ".txt";
  std::ifstream f(path);
  REQUIRE(f.good());
  std::vector<spd_vector> out;
  spd_vector cur;
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    std::string key;
    in >> key;
    if (key == "size") {
      cur = spd_vector{};
      in >> cur.size;
    } else if (key == "objects") {
      std::string word;
      in >> cur.objects[0];
      for (int k = 1; k < 5; ++k) in >> word >> cur.objects[k];
    } else if (key == "materials") {
      in >> cur.materials;
    } else if (key == "background") {
      read_numbers(in, cur.background);
    } else if (key == "bbox") {
      read_numbers(in, cur.bbox);
    } else if (key == "view") {
      read_numbers(in, cur.view);
    } else if (key == "lights") {
      std::size_t n = 0;
      in >> n;
      cur.lights.reserve(n);
    } else if (key == "light") {
      std::array<double, 3> l{};
      read_numbers(in, l);
      cur.lights.push_back(l);
    } else if (key == "nff") {
      std::string hex;
      in >> cur.nff_bytes >> hex;
      cur.nff_hash = std::stoull(hex, nullptr, 16);
    } else if (key == "end") {
      out.push_back(cur);
    } else {
      FAIL("unknown key '" << key << "' in " << path);
    }
    REQUIRE_FALSE(in.fail());
  }
  REQUIRE_FALSE(out.empty());
  return out;
}

std::uint64_t fnv1a64(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

// Equal to the 6 significant digits the original printed.
bool same_printed(double ours, double printed) {
  return std::fabs(ours - printed) <= 5.0e-6 * std::fabs(printed) + 1e-12;
}

std::array<double, 6> vertex_bbox(const rs::scene& s) {
  const double inf = std::numeric_limits<double>::infinity();
  std::array<double, 6> b = {inf, inf, inf, -inf, -inf, -inf};
  auto add = [&b](const rs::vec3& p) {
    for (int a = 0; a < 3; ++a) {
      b[a] = std::min(b[a], p[a]);
      b[3 + a] = std::max(b[3 + a], p[a]);
    }
  };
  for (const rs::object& o : s.objects) {
    if (const auto* sp = std::get_if<rs::sphere>(&o.geometry)) {
      add(sp->center);
    } else if (const auto* c = std::get_if<rs::cone>(&o.geometry)) {
      add(c->base);
      add(c->apex);
    } else if (const auto* p = std::get_if<rs::polygon>(&o.geometry)) {
      for (const rs::vec3& v : p->vertices) add(v);
    } else if (const auto* q = std::get_if<rs::patch>(&o.geometry)) {
      for (const rs::vec3& v : q->vertices) add(v);
    }
  }
  return b;
}

void check_against_vectors(const char* scene_name, rs::scene (*make)(int)) {
  for (const spd_vector& v : load_vectors(scene_name)) {
    INFO(scene_name << " size " << v.size);
    const rs::scene s = make(v.size);
    CHECK(s.name == std::string(scene_name) + ":" + std::to_string(v.size));

    std::array<std::size_t, 5> counts{};
    counts[0] = s.objects.size();
    for (const rs::object& o : s.objects) ++counts[1 + static_cast<int>(o.kind())];
    CHECK(counts == v.objects);
    CHECK(s.materials.size() == v.materials);

    for (int a = 0; a < 3; ++a) CHECK(same_printed(s.background[a], v.background[a]));
    const std::array<double, 6> b = vertex_bbox(s);
    for (int k = 0; k < 6; ++k) CHECK(same_printed(b[k], v.bbox[k]));

    const rs::view& cam = s.camera;
    const double view[11] = {cam.from.x, cam.from.y, cam.from.z, cam.at.x,  cam.at.y,  cam.at.z,
                             cam.up.x,   cam.up.y,   cam.up.z,   cam.angle, cam.hither};
    for (int k = 0; k < 11; ++k) CHECK(same_printed(view[k], v.view[k]));
    CHECK(cam.width == static_cast<int>(v.view[11]));
    CHECK(cam.height == static_cast<int>(v.view[12]));

    REQUIRE(s.lights.size() == v.lights.size());
    for (std::size_t i = 0; i < s.lights.size(); ++i) {
      CHECK_FALSE(s.lights[i].has_color);
      for (int a = 0; a < 3; ++a) CHECK(same_printed(s.lights[i].position[a], v.lights[i][a]));
    }

    // the original program's whole NFF text, byte for byte
    std::ostringstream nff;
    rs::write_nff(s, nff);
    const std::string text = nff.str();
    CHECK(text.size() == v.nff_bytes);
    CHECK(fnv1a64(text) == v.nff_hash);
  }
}

}  // namespace

TEST_CASE("SPD rings matches the original program", "[spd][rings]") {
  check_against_vectors("rings", &rs::spd::rings);
}

TEST_CASE("SPD sombrero matches the original program", "[spd][sombrero]") {
  check_against_vectors("sombrero", &rs::spd::sombrero);
}

TEST_CASE("SPD teapot matches the original program", "[spd][teapot]") {
  check_against_vectors("teapot", &rs::spd::teapot);
}

TEST_CASE("SPD tetra matches the original program", "[spd][tetra]") {
  check_against_vectors("tetra", &rs::spd::tetra);
}

TEST_CASE("SPD tree matches the original program", "[spd][tree]") {
  check_against_vectors("tree", &rs::spd::tree);
}

TEST_CASE("SPD rings, sombrero, teapot, tetra, tree have the paper's object counts", "[spd]") {
  CHECK(rs::spd::rings(7).objects.size() == 8401);
  CHECK(rs::spd::sombrero(2).objects.size() == 7938);
  CHECK(rs::spd::teapot(12).objects.size() == 9264);
  CHECK(rs::spd::tetra(6).objects.size() == 4096);
  CHECK(rs::spd::tree(11).objects.size() == 8191);
}

TEST_CASE("SPD registry lists rings, sombrero, teapot, tetra, tree with the paper's sizes",
          "[spd]") {
  struct paper_scene {
    const char* name;
    int size;
    std::size_t objects;
  };
  const paper_scene expected[] = {{"rings", 7, 8401},
                                  {"sombrero", 2, 7938},
                                  {"teapot", 12, 9264},
                                  {"tetra", 6, 4096},
                                  {"tree", 11, 8191}};
  for (const paper_scene& p : expected) {
    INFO(p.name);
    const rs::spd::entry* found = nullptr;
    for (const rs::spd::entry& e : rs::spd::catalogue())
      if (std::string(e.name) == p.name) found = &e;
    REQUIRE(found != nullptr);
    CHECK(found->paper_size == p.size);
    CHECK(found->paper_objects == p.objects);
    const rs::scene s = rs::spd::generate(p.name, p.size);
    CHECK(s.objects.size() == p.objects);
    CHECK(s.name == std::string(p.name) + ":" + std::to_string(p.size));
  }
  CHECK_THROWS_AS(rs::spd::generate("tetra", 0), rayprobe::usage_error);
}

TEST_CASE("SPD teapot output is well formed", "[spd][teapot]") {
  const rs::scene s = rs::spd::teapot(4);
  // 64 n^2 - 8 n triangles: the cusp triangles at the lid and bottom centres are left out
  std::size_t patches = 0;
  for (const rs::object& o : s.objects) {
    if (o.kind() != rs::shape_kind::patch) continue;
    ++patches;
    const auto& p = std::get<rs::patch>(o.geometry);
    REQUIRE(p.vertices.size() == 3);
    REQUIRE(p.normals.size() == 3);
    for (const rs::vec3& n : p.normals) {
      REQUIRE(std::isfinite(n.x));
      REQUIRE(std::isfinite(n.y));
      REQUIRE(std::isfinite(n.z));
    }
  }
  CHECK(patches == 64 * 16 - 8 * 4);
  // checkerboard: white squares, then grey, then the teapot's material
  REQUIRE(s.materials.size() == 3);
  CHECK(s.materials[0].color == rs::vec3(1.0, 1.0, 1.0));
  CHECK(s.materials[1].color == rs::vec3(0.5, 0.5, 0.5));
  CHECK(s.objects.back().material == 2);
}

TEST_CASE("SPD rings, sombrero, teapot, tetra, tree refuse sizes out of range", "[spd]") {
  CHECK_THROWS_AS(rs::spd::rings(0), rayprobe::usage_error);
  CHECK_THROWS_AS(rs::spd::sombrero(-1), rayprobe::usage_error);
  CHECK_THROWS_AS(rs::spd::teapot(0), rayprobe::usage_error);
  CHECK_THROWS_AS(rs::spd::tetra(0), rayprobe::usage_error);
  CHECK_THROWS_AS(rs::spd::tree(0), rayprobe::usage_error);
  // beyond 2^25 objects: refused before anything is allocated
  CHECK_THROWS_AS(rs::spd::rings(119), rayprobe::usage_error);
  CHECK_THROWS_AS(rs::spd::sombrero(9), rayprobe::usage_error);
  CHECK_THROWS_AS(rs::spd::teapot(719), rayprobe::usage_error);
  CHECK_THROWS_AS(rs::spd::tetra(13), rayprobe::usage_error);
  CHECK_THROWS_AS(rs::spd::tree(24), rayprobe::usage_error);
  CHECK_THROWS_WITH(rs::spd::tetra(13), Catch::Contains("tetra") && Catch::Contains("13"));
}
