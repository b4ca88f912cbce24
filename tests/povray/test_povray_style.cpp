// The POV-Ray adapter through the POV-Ray-style tracer, its probe driven in this process:
// deterministic counts, a sane census, replay in lockstep with identical images, divergence
// detection, a recording replayed as another process would, hooks compiled out.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <string>

#include "povray_style.hpp"
#include "rayprobe/method/recording_file.hpp"
#include "rayprobe/povray/povray.hpp"
#include "rayprobe/scene/spd/spd.hpp"
#include "tracer_off.hpp"

namespace {

using rayprobe::counter;
using rayprobe::query_kind;
namespace pov = rayprobe::povray;

struct run_result {
  rayprobe::tp::image image;
  rayprobe::counts counts;  ///< what the hooks counted
  rayprobe::probe_run run;  ///< what the probe saw
  rayprobe::census census;
  std::string rsa;
};

enum class phase { count, time, checked, plain };

/// One render of s through the probe in phase ph (a replay replays the last counted run).
run_result run(const rayprobe::scene::scene& s, phase ph, int res = 24,
               povray_style::Bounding bm = povray_style::Bounding::bbox) {
  auto& session = pov::session::instance();
  session.configure(s.name, "test " + std::to_string(res), "povray_style");
  povray_style::Options opt;
  opt.width = opt.height = res;
  opt.method = bm;
  povray_style::Scene scene(s, opt);
  povray_style::Tracer tracer(scene);
  auto& p = session.probe();
  if (ph == phase::count)
    p.begin_count(session.info());
  else if (ph == phase::time)
    p.begin_time();
  else
    p.begin_replay(ph == phase::checked ? rayprobe::replay_kind::checked
                                        : rayprobe::replay_kind::plain);
  const rayprobe::counts_since window;
  run_result r;
  r.image = tracer.render();
  r.run = p.end();
  r.counts = window.elapsed();
  r.census = session.census_of();
  r.rsa = session.rsa();
  return r;
}

std::string out(const std::string& name) { return std::string(RAYPROBE_TEST_OUT) + "/" + name; }

}  // namespace

TEST_CASE("povray_style: counts are deterministic and the invariants hold", "[povray]") {
  const auto s = rayprobe::scene::spd::generate("jacks", 1);
  const auto a = run(s, phase::count);
  const auto b = run(s, phase::count);
  CHECK(a.counts == b.counts);
  CHECK(a.counts.issued(query_kind::primary) == 24 * 24);
  CHECK(a.counts.issued(query_kind::shadow) > 0);
  CHECK(a.counts[counter::tests] >= a.counts.hits());
  CHECK(a.counts[counter::successes] >= a.counts.hits());
  CHECK(a.counts[counter::elementary_steps] <= a.counts[counter::steps]);
  CHECK(a.counts[counter::empty_steps] == 0);  // every leaf holds one object
  for (auto k : rayprobe::all_query_kinds) {   // the probe's view is the hooks'
    CHECK(a.run.invariants.issued(k) == a.counts.issued(k));
    CHECK(a.run.invariants.hits(k) == a.counts.hits(k));
  }
}

TEST_CASE("povray_style: census of the box hierarchy and of no hierarchy", "[povray]") {
  const auto s = rayprobe::scene::spd::generate("tetra", 2);
  const auto r = run(s, phase::count);
  const auto n = static_cast<std::uint64_t>(s.objects.size());
  CHECK(r.rsa == "povray_style-bbox");
  CHECK(r.census.NE == n);   // one leaf per object
  CHECK(r.census.NER == n);  // one reference per leaf
  CHECK(r.census.NEE == 0);
  CHECK(r.census.NG >= (n - 1 + 2) / 3);  // at most four children per node
  CHECK(r.census.NG < n);

  const auto none = run(s, phase::count, 16, povray_style::Bounding::none);
  CHECK(none.rsa == "povray_style-none");
  CHECK(none.census.NG == 0);
  CHECK(none.census.NE == 0);
  CHECK(none.counts[counter::steps] == 0);
  // Without a structure every tree query tests every object (cache tests come on top).
  CHECK(none.counts[counter::tests] >= none.counts.queries());
}

TEST_CASE("povray_style: timed runs and replays run in lockstep with identical images",
          "[povray]") {
  const auto s = rayprobe::scene::spd::generate("balls", 1);
  const auto counted = run(s, phase::count);
  REQUIRE(counted.counts.queries() > 0);
  const auto timed = run(s, phase::time);
  CHECK(timed.counts == rayprobe::counts{});  // a timed run counts nothing
  CHECK(timed.image.rgb == counted.image.rgb);
  for (phase ph : {phase::checked, phase::plain}) {
    const auto replayed = run(s, ph);
    CHECK(replayed.image.rgb == counted.image.rgb);
    CHECK(replayed.counts == rayprobe::counts{});
    for (auto k : rayprobe::all_query_kinds) {  // the same queries by kind
      CHECK(replayed.run.invariants.issued(k) == counted.counts.issued(k));
      CHECK(replayed.run.invariants.hits(k) == counted.counts.hits(k));
    }
    CHECK(replayed.run.replayed == counted.counts.hits());  // one test per query that hit
  }
}

TEST_CASE("povray_style: the shadow cache's answers are queries with one test each", "[povray]") {
  auto s = rayprobe::scene::spd::generate("balls", 1);
  auto with = [&](bool cache) {
    auto& session = pov::session::instance();
    session.configure(s.name, "cache test", "povray_style");
    povray_style::Options opt;
    opt.width = opt.height = 24;
    opt.shadow_cache = cache;
    povray_style::Scene scene(s, opt);
    povray_style::Tracer tracer(scene);
    session.probe().begin_count(session.info());
    const rayprobe::counts_since w;
    (void)tracer.render();
    (void)session.probe().end();
    return w.elapsed();
  };
  const rayprobe::counts on = with(true), off = with(false);
  // The same shadow queries and answers, whoever answers them.
  CHECK(on.issued(query_kind::shadow) == off.issued(query_kind::shadow));
  CHECK(on.hits(query_kind::shadow) == off.hits(query_kind::shadow));
  CHECK(on[counter::steps] < off[counter::steps]);
}

TEST_CASE("povray_style: a replay that diverges is refused, naming the query", "[povray]") {
  auto s = rayprobe::scene::spd::generate("balls", 1);
  (void)run(s, phase::count);
  s.lights.at(0).position += rayprobe::scene::vec3(0.5, 0.25, 0.0);  // other shadow rays
  CHECK_THROWS_WITH(run(s, phase::checked),
                    Catch::Contains("recorded fingerprint") && Catch::Contains("unit 0, query"));
  CHECK(pov::session::instance().probe().phase() == rayprobe::probe_phase::off);
}

TEST_CASE("povray_style: a recording from a file replays as in another process", "[povray]") {
  const auto s = rayprobe::scene::spd::generate("tetra", 1);
  const auto counted = run(s, phase::count);
  auto& session = pov::session::instance();
  const std::string path = out("tetra1.rprec");
  rayprobe::write_recording(*session.probe().recorded(), path);
  // Read back as a replay process reads it: ids are the objects' indices, valid in any process.
  povray_style::Options opt;
  opt.width = opt.height = 24;
  povray_style::Scene scene(s, opt);
  povray_style::Tracer tracer(scene);
  session.probe().begin_replay(rayprobe::replay_kind::per_call,
                               rayprobe::read_recording(path, session.info()));
  const auto img = tracer.render();
  const auto r = session.probe().end();
  CHECK(img.rgb == counted.image.rgb);
  CHECK(r.replayed == counted.counts.hits());
  CHECK(session.probe().per_call_ticks() > 0);
  // A recording of another scene is refused before anything is replayed.
  rayprobe::recording_info other = session.info();
  other.scene = "tetra:2";
  CHECK_THROWS_WITH(rayprobe::read_recording(path, other), Catch::Contains("tetra"));
}

TEST_CASE("povray_style: the adapter's hooks compile out with RAYPROBE_ENABLE=0", "[povray]") {
  const auto s = rayprobe::scene::spd::generate("jacks", 1);
  const auto on = run(s, phase::count, 16);
  // The probe counts; the hooks-off copy of the tracer never reaches it.
  auto& p = pov::session::instance().probe();
  p.begin_count(pov::session::instance().info());
  const rayprobe::counts_since window;
  int evaluated = -1;
  const auto img = render_hooks_off(s, 16, &evaluated);
  const auto r = p.end();
  CHECK(evaluated == 0);
  CHECK(window.elapsed() == rayprobe::counts{});
  CHECK(r.invariants == rayprobe::counts{});
  CHECK(img.rgb == on.image.rgb);
}
