// The SPD testing procedure on small SPD scenes: invariants against committed vectors, the same
// query sequence run to run and for 1, 2 and 4 threads, errors in workers reaching the caller,
// progress, image and settings; and the committed reference table of the SPD Readme.

#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <rayprobe/rsa/registry.hpp>
#include <rayprobe/scene/prepared.hpp>
#include <rayprobe/scene/spd/spd.hpp>
#include <rayprobe/tp/spd_tracer.hpp>

#include "test_tp_helpers.hpp"

using namespace rayprobe;

namespace {

/// Invariants of one scene at resolution 64: issued and hit per kind (primary, shadow,
/// reflected, refracted) and TIR events. Made by this tracer with the BVH and the naive RSA
/// (which agree) and cross-checked against the SPD Readme's table at the paper sizes
/// (examples/spd_stats); a change here is a change of the testing procedure.
struct vector_row {
  const char* scene;
  int size;
  std::size_t objects;
  std::uint64_t counts[8];
  std::uint64_t tir;
};
const vector_row vectors[] = {
    {"balls", 1, 11, {4225, 4225, 13294, 2027, 1109, 565, 0, 0}, 0},
    {"gears", 1, 147, {4225, 3766, 62625, 30628, 13509, 8489, 8677, 6064}, 131},
    {"jacks", 1, 9, {4225, 246, 255, 1, 263, 17, 0, 0}, 0},
    {"lattice", 1, 20, {4225, 1045, 4719, 445, 791, 155, 0, 0}, 0},
    {"mount", 1, 12, {4225, 2576, 6562, 3357, 5341, 4160, 5341, 2895}, 0},
    {"rings", 1, 61, {4225, 3969, 12429, 1838, 765, 350, 0, 0}, 0},
    {"sombrero", 1, 1922, {4225, 1781, 1752, 36, 0, 0, 0, 0}, 0},
    {"teapot", 2, 244, {4225, 2472, 6504, 1018, 3603, 1239, 0, 0}, 0},
    {"tetra", 1, 4, {4225, 1152, 1152, 0, 0, 0, 0, 0}, 0},
    {"tree", 1, 7, {4225, 2470, 16896, 324, 0, 0, 0, 0}, 0},
};

tp::spd_settings small(unsigned threads = 1) {
  tp::spd_settings st;
  st.resolution = 64;
  st.threads = threads;
  st.make_image = false;
  return st;
}

}  // namespace

TEST_CASE("tp spd: small SPD scenes reproduce the committed invariants", "[tp][spd][threads]") {
  for (const vector_row& v : vectors) {
    const scene::scene s = scene::spd::generate(v.scene, v.size);
    CAPTURE(s.name);
    REQUIRE(s.objects.size() == v.objects);
    const rsa::built_rsa b = tp_check::build(s, "bvh");
    const tp::spd_result r = tp::trace_spd(s, *b.counted, small(2));
    const tp::ray_counts& c = r.counts;
    CHECK(c.issued_of(query_kind::primary) == v.counts[0]);
    CHECK(c.hits_of(query_kind::primary) == v.counts[1]);
    CHECK(c.issued_of(query_kind::shadow) == v.counts[2]);
    CHECK(c.hits_of(query_kind::shadow) == v.counts[3]);
    CHECK(c.issued_of(query_kind::reflected) == v.counts[4]);
    CHECK(c.hits_of(query_kind::reflected) == v.counts[5]);
    CHECK(c.issued_of(query_kind::refracted) == v.counts[6]);
    CHECK(c.hits_of(query_kind::refracted) == v.counts[7]);
    CHECK(c.tir == v.tir);
    CHECK(c.issued_of(query_kind::other) == 0);
    CHECK(r.units == 25);  // 65 x 65 corners in 16 x 16 tiles: 5 x 5
    CHECK(r.settings == "spd:res=64,depth=5");
  }
}

TEST_CASE("tp spd: tetra:2 at the full 512 x 512 corner rays", "[tp][spd][threads]") {
  const scene::scene s = scene::spd::generate("tetra", 2);
  tp::spd_settings st;
  st.threads = 2;
  st.make_image = false;
  const tp::spd_result r = tp::trace_spd(s, *tp_check::build(s, "bvh").counted, st);
  CHECK(r.settings == "spd:res=512,depth=5");
  CHECK(r.units == 33u * 33u);
  CHECK(r.counts.issued_of(query_kind::primary) == 513u * 513u);
  CHECK(r.counts.hits_of(query_kind::primary) == 68944);
  CHECK(r.counts.issued_of(query_kind::shadow) == 66383);
  CHECK(r.counts.hits_of(query_kind::shadow) == 0);
  CHECK(r.counts.total() == 513u * 513u + 66383);
  const rayprobe::counts inv = r.counts.invariants();
  CHECK(inv.queries() == r.counts.total());
  CHECK(inv.hits(query_kind::primary) == 68944);
  CHECK(inv.issued(query_kind::shadow) == 66383);
  CHECK(inv[rayprobe::counter::tests] == 0);
}

TEST_CASE("tp spd: the naive RSA gives the same invariants as the BVH", "[tp][spd]") {
  for (const char* name : {"balls", "tetra", "jacks", "mount"}) {
    const scene::scene s = scene::spd::generate(name, 1);
    CAPTURE(s.name);
    const tp::ray_counts a = tp::trace_spd(s, *tp_check::build(s, "bvh").counted, small()).counts;
    const tp::ray_counts n = tp::trace_spd(s, *tp_check::build(s, "naive").counted, small()).counts;
    CHECK(a == n);
  }
}

TEST_CASE("tp spd: every reference RSA gives the committed invariants on every SPD scene",
          "[tp][spd]") {
  // Each RSA as the experiments build it (with the source scene: exact grid overlap, kd-tree
  // perfect splits), the grid by each of its resolution rules.
  const char* specs[] = {"naive",
                         "grid:rule=regular,D=1",
                         "grid:rule=woo,D=1",
                         "grid:rule=klimaszewski,D=1",
                         "grid:rule=woo,D=1,mailbox=1",
                         "kdtree",
                         "bvh"};
  for (const vector_row& v : vectors) {
    const scene::scene s = scene::spd::generate(v.scene, v.size);
    const auto prepared = std::make_shared<const scene::prepared_scene>(s);
    for (const char* spec : specs) {
      CAPTURE(s.name, spec);
      const rsa::built_rsa b = rsa::build(spec, prepared, &s);
      const tp::ray_counts c = tp::trace_spd(s, *b.counted, small()).counts;
      const std::uint64_t got[8] = {
          c.issued_of(query_kind::primary),   c.hits_of(query_kind::primary),
          c.issued_of(query_kind::shadow),    c.hits_of(query_kind::shadow),
          c.issued_of(query_kind::reflected), c.hits_of(query_kind::reflected),
          c.issued_of(query_kind::refracted), c.hits_of(query_kind::refracted)};
      for (int k = 0; k < 8; ++k) {
        CAPTURE(k);
        CHECK(got[k] == v.counts[k]);
      }
      CHECK(c.tir == v.tir);
    }
  }
}

TEST_CASE("tp spd: the same query sequence run to run and on 1, 2 and 4 threads",
          "[tp][spd][threads]") {
  const scene::scene s = scene::spd::generate("gears", 1);  // reflection, refraction and TIR
  const rsa::built_rsa b = tp_check::build(s, "bvh");
  const std::uint32_t units = tp::spd_units(s, small());
  REQUIRE(units == 25);
  tp_check::logging_shooter first(*b.timed, units);
  const tp::spd_result r1 = tp::trace_spd(s, first, small(1));
  REQUIRE(first.bad_keys() == 0);
  std::uint64_t logged = 0;
  for (const auto& u : first.log()) logged += u.size();
  CHECK(logged == r1.counts.total());
  for (unsigned threads : {1u, 2u, 4u}) {
    CAPTURE(threads);
    tp_check::logging_shooter again(*b.timed, units);
    const tp::spd_result r = tp::trace_spd(s, again, small(threads));
    CHECK(again.bad_keys() == 0);
    CHECK(r.counts == r1.counts);
    CHECK(again.log() == first.log());
  }
}

TEST_CASE("tp spd: an error in a worker reaches the caller and stops the others",
          "[tp][spd][threads]") {
  const scene::scene s = scene::spd::generate("balls", 1);
  const rsa::built_rsa b = tp_check::build(s, "bvh");
  const std::uint64_t all = tp::trace_spd(s, *b.timed, small()).counts.total();
  for (unsigned threads : {1u, 4u}) {
    CAPTURE(threads);
    tp_check::throwing_shooter bad(*b.timed, query_key{3, 10});
    CHECK_THROWS_AS(tp::trace_spd(s, bad, small(threads)), rayprobe::divergence_error);
    CHECK(bad.asked() < all / 2);  // tiles 0..3 and what other threads had begun, not the rest
  }
}

TEST_CASE("tp spd: progress once per tile, in order, to the total", "[tp][spd][threads]") {
  const scene::scene s = scene::spd::generate("tetra", 1);
  const rsa::built_rsa b = tp_check::build(s, "bvh");
  std::vector<std::size_t> seen;
  std::size_t total = 0;
  tp::spd_settings st = small(2);
  st.progress = [&](std::size_t done, std::size_t n) {
    seen.push_back(done);
    total = n;
  };
  const tp::spd_result r = tp::trace_spd(s, *b.timed, st);
  REQUIRE(seen.size() == r.units);
  for (std::size_t i = 0; i < seen.size(); ++i) CHECK(seen[i] == i + 1);
  CHECK(total == r.units);
  // A callback that throws (e.g. a user's cancel) ends the run with its exception.
  st.progress = [](std::size_t done, std::size_t) {
    if (done == 3) throw std::runtime_error("cancelled");
  };
  CHECK_THROWS_WITH(tp::trace_spd(s, *b.timed, st), "cancelled");
  // Without a terminal (as in CI) the terminal progress is no callback at all.
  if (!tp::stderr_is_terminal()) CHECK_FALSE(static_cast<bool>(tp::terminal_progress("x")));
}

TEST_CASE("tp spd: the image averages corner colours and is written as PNG or PPM",
          "[tp][spd][threads]") {
  const scene::scene s = scene::spd::generate("balls", 1);
  const rsa::built_rsa b = tp_check::build(s, "bvh");
  tp::spd_settings st = small(2);
  st.resolution = 32;
  st.make_image = true;
  const tp::spd_result r = tp::trace_spd(s, *b.timed, st);
  REQUIRE(r.picture.width == 32);
  REQUIRE(r.picture.height == 32);
  REQUIRE(r.picture.rgb.size() == 32u * 32u * 3u);
  double sum = 0;
  for (float v : r.picture.rgb) {
    CHECK(std::isfinite(v));
    CHECK(v >= 0);
    sum += v;
  }
  CHECK(sum > 0);  // something is lit
  const std::string ppm = std::string(RAYPROBE_TEST_OUT) + "/tp_balls.ppm";
  tp::write_image(r.picture, ppm);
  std::ifstream in(ppm, std::ios::binary);
  std::string magic;
  int w = 0, h = 0, maxval = 0;
  in >> magic >> w >> h >> maxval;
  CHECK(magic == "P6");
  CHECK(w == 32);
  CHECK(h == 32);
  CHECK(maxval == 255);
  const std::string png = std::string(RAYPROBE_TEST_OUT) + "/tp_balls.png";
  if (tp::have_png) {
    tp::write_image(r.picture, png);
    std::ifstream pin(png, std::ios::binary);
    char sig[8] = {};
    pin.read(sig, 8);
    CHECK(std::string(sig + 1, 3) == "PNG");
  } else {
    CHECK_THROWS_AS(tp::write_image(r.picture, png), rayprobe::usage_error);
  }
  CHECK_THROWS_AS(tp::write_image(r.picture, ppm + ".bmp"), rayprobe::usage_error);
  CHECK_THROWS_AS(tp::write_image(r.picture, std::string(RAYPROBE_TEST_OUT) + "/no/such/dir/x.ppm"),
                  rayprobe::io_error);
}

TEST_CASE("tp spd: settings strings name every non-default choice", "[tp][spd]") {
  tp::spd_settings st;
  CHECK(tp::spd_settings_string(st, 512) == "spd:res=512,depth=5");
  st.max_depth = 3;
  st.two_sided_patches = false;
  st.tile = 8;
  CHECK(tp::spd_settings_string(st, 128) == "spd:res=128,depth=3,patches=one-sided,tile=8");
  st = tp::spd_settings{};
  st.offset = 1e-4;
  CHECK(tp::spd_settings_string(st, 512).find(",offset=0.0001") != std::string::npos);
}

TEST_CASE("tp spd: the committed SPD Readme table is complete and well formed", "[tp][spd]") {
  std::ifstream in(std::string(RAYPROBE_TEST_DATA) + "/spd_readme_stats.txt");
  REQUIRE(in);
  std::string line;
  std::vector<std::string> names;
  bool names_source = false;
  while (std::getline(in, line)) {
    if (line.find("erich666/StandardProceduralDatabases") != std::string::npos) names_source = true;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string name;
    int size = 0;
    double eye = 0, refl = 0, refr = 0, shadow = 0;
    REQUIRE(static_cast<bool>(ls >> name >> size >> eye >> refl >> refr >> shadow));
    names.push_back(name);
    bool known = false;
    for (const scene::spd::entry& e : scene::spd::catalogue())
      if (name == e.name) {
        known = true;
        CHECK(size == e.paper_size);
      }
    CHECK(known);
    CHECK(eye <= 513.0 * 513.0);
  }
  CHECK(names_source);
  CHECK(names ==
        std::vector<std::string>{"balls", "gears", "mount", "rings", "teapot", "tetra", "tree"});
}
