#include <catch2/catch.hpp>
#include <rayprobe/scene/spd/spd.hpp>
#include <rayprobe/tp/work_units.hpp>
#include <rayprobe/tp/experiment.hpp>

#include <algorithm>
#include <mutex>
#include <thread>
#include <vector>

#include <rayprobe/method/ideal_pool.hpp>

#include "rsa_check.hpp"

namespace {
// Settings of a quick experiment: a 24² image, two repeats.
rayprobe::tp::experiment_settings small_settings() {
  rayprobe::tp::experiment_settings st;
  st.tp.resolution = 24;
  st.repeats = 2;
  return st;
}
}  // namespace

TEST_CASE("an SPD experiment gives every figure, replayed in lockstep") {
  const auto s = rayprobe::scene::spd::generate("balls", 1);
  const auto p = std::make_shared<const rayprobe::scene::prepared_scene>(s);
  auto st = small_settings();
  std::vector<std::string> phases;
  st.progress = [&](const char* phase, int, int) { phases.push_back(phase); };
  for (const char* est : {"per-call", "sampled:3", "batch", "difference"}) {
    st.estimator = rayprobe::tp::parse_spd_tmin_estimator(est);
    phases.clear();
    const auto out = rayprobe::tp::run_spd_experiment(s, p, "bvh", st);
    const auto& r = out.row;
    CAPTURE(est);
    CHECK(out.replays >= 4);  // two replays per repeat, each checked against the recorded image
    CHECK(phases.front() == std::string("build"));
    CHECK(r.NRAYS.value() == static_cast<double>(out.counted.counts.total()));
    CHECK(r.NRAYS.value() > 625);  // 25 x 25 primary rays and more
    for (const auto* f : {&r.N, &r.NG, &r.NE, &r.NEE, &r.NER, &r.rITM, &r.NTS, &r.NETS, &r.NEETS,
                          &r.TB, &r.TR, &r.rSI, &r.TMIN_RSA, &r.TAPP})
      CHECK(f->has_value());
    if (r.TMIN_RSA.value() > 0) {
      CHECK(r.YAPP.has_value());
      CHECK(r.YRUN.has_value());
      if (!r.YRAT.has_value()) {  // a whole-run difference may be noise in one repeat: the cost
                                  // model says so
        CHECK(std::string(est) == "difference");
        CHECK(r.YRAT.reason().find("needs TMIN_RSA > 0") != std::string::npos);
      }
    }
    CHECK(r.rITM.value() >= 1.0);
    if (std::string(est) != "difference")
      CHECK(r.TMIN_RSA.value() > 0);  // a difference may be noise
    // A whole-run difference on so small a run may be noise (TMIN_RSA <= 0: YRUN undefined, no
    // estimator).
    if (r.YRUN.has_value()) CHECK(r.YRUN.estimator() == est);
    if (r.YRAT.has_value()) CHECK(r.YRAT.estimator() == "per-call");
    CHECK(r.TMIN_RSA.estimator() == est);
    // The 4-wide BVH: each inner node adds one to three leaves beyond a binary tree's NG + 1.
    CHECK(r.NE.value() >= r.NG.value() + 1);
    CHECK(r.NE.value() <= 3 * r.NG.value() + 1);
    REQUIRE(r.invariants);
    CHECK(r.invariants->issued(rayprobe::query_kind::primary) == 25u * 25u);
    CHECK(r.events.at("tir") == out.counted.counts.tir);
  }
  CHECK_THROWS_AS(rayprobe::tp::parse_spd_tmin_estimator("skip"), rayprobe::usage_error);
}

namespace {
// An RSA that counts its tests only into a counting Counts (as an adapter whose tests run in a
// foreign library's callbacks does): naive, whose tests a timing Counts never sees.
struct silent_rsa {
  std::shared_ptr<const rayprobe::rsa::naive> n;
  template <class Counts>
  rayprobe::rsa::closest_hit closest(const rayprobe::scene::ray& r, Counts& c) const {
    if constexpr (Counts::counting) return n->closest(r, c);
    rayprobe::no_counts nc;
    return n->closest(r, nc);
  }
  template <class Counts>
  std::uint32_t occluded(const rayprobe::scene::ray& r, Counts& c) const {
    if constexpr (Counts::counting) return n->occluded(r, c);
    rayprobe::no_counts nc;
    return n->occluded(r, nc);
  }
  std::string name() const { return "silent"; }
  rayprobe::census census() const { return {}; }
};
}  // namespace

TEST_CASE("T_IT by per-call timers of the RSA's own tests, or by the cost model") {
  const auto tc = rsa_check::spd_case("balls", 1);
  const auto& s = tc.source;
  const auto& p = tc.prepared;
  auto st = small_settings();
  for (const char* tit : {"per-call", "cost-model"}) {
    st.t_it = rayprobe::parse_t_it_estimator(tit);
    const auto out = rayprobe::tp::run_spd_experiment(s, p, "kdtree", st);
    CAPTURE(tit);
    REQUIRE(out.row.YRAT.has_value());
    CHECK(out.row.YRAT.estimator() == tit);
    CHECK(out.row.YRAT.value() > 0);
  }
  CHECK_THROWS_AS(rayprobe::parse_t_it_estimator("guess"), rayprobe::usage_error);
  // Tests the timers never see: T_IT falls back to the cost model, and the row says so.
  st.t_it = rayprobe::t_it_estimator::per_call;
  const auto out = rayprobe::tp::run_spd_experiment(
      s, p,
      [&] {
        rayprobe::tp::rsa_under_test u;
        auto rsa = std::make_shared<const silent_rsa>(
            silent_rsa{std::make_shared<const rayprobe::rsa::naive>(p)});
        u.built = rayprobe::rsa::make_built(rsa, 0.0);
        return u;
      },
      st);
  bool noted = false;
  for (const auto& n : out.row.notes)
    noted = noted || n.find("T_IT by the cost model") != std::string::npos;
  CHECK(noted);
  if (out.row.YRAT.has_value()) CHECK(out.row.YRAT.estimator() == "cost-model");
}

TEST_CASE("experiments of two RSAs on one scene agree on the invariants and the TP's counts") {
  const auto s = rayprobe::scene::spd::generate("tetra", 2);
  const auto p = std::make_shared<const rayprobe::scene::prepared_scene>(s);
  rayprobe::tp::experiment_settings st;
  st.tp.resolution = 20;
  st.repeats = 1;
  const auto a = rayprobe::tp::run_spd_experiment(s, p, "bvh", st);
  const auto b = rayprobe::tp::run_spd_experiment(s, p, "naive", st);
  CHECK(a.counted.counts == b.counted.counts);
  CHECK(a.counted.picture.rgb == b.counted.picture.rgb);
  CHECK(a.row.rSI.value() == b.row.rSI.value());
  CHECK(b.row.rITM.value() > a.row.rITM.value());  // naive tests everything
}

TEST_CASE("shadow replays of the nearest occluder leave the counted run's counts alone") {
  // The nearest object of each occluded shadow ray is found by the uncounted shooter: the D subset
  // and the TP's invariants are the counted RSA's own either way, and the replays stay in lockstep.
  const auto s = rayprobe::scene::spd::generate("gears", 1);
  const auto p = std::make_shared<const rayprobe::scene::prepared_scene>(s);
  auto st = small_settings();
  st.repeats = 1;
  const auto nearest = rayprobe::tp::run_spd_experiment(s, p, "kdtree", st);
  st.nearest_occluder = false;
  const auto found = rayprobe::tp::run_spd_experiment(s, p, "kdtree", st);
  CHECK(nearest.counted.counts == found.counted.counts);
  CHECK(nearest.counted.picture.rgb == found.counted.picture.rgb);
  CHECK(nearest.row.rITM.value() == found.row.rITM.value());
  CHECK(nearest.row.NTS.value() == found.row.NTS.value());
  CHECK(nearest.row.NEETS.value() == found.row.NEETS.value());
  CHECK(nearest.replays == found.replays);
  auto has_note = [](const rayprobe::tp::experiment_result& r, const std::string& what) {
    for (const auto& n : r.row.notes)
      if (n.find(what) != std::string::npos) return true;
    return false;
  };
  CHECK_FALSE(has_note(nearest, "met first"));
  CHECK(has_note(found, "met first"));
  // With the nearest occluder another RSA records the very same answers (equal digests); with the
  // occluders each RSA meets first, the grid's and the kd-tree's recordings of gears differ.
  st.nearest_occluder = true;
  const auto grid_nearest = rayprobe::tp::run_spd_experiment(s, p, "grid", st);
  CHECK(grid_nearest.recording_digest == nearest.recording_digest);
  st.nearest_occluder = false;
  const auto grid_found = rayprobe::tp::run_spd_experiment(s, p, "grid", st);
  CHECK(grid_found.recording_digest != found.recording_digest);
  CHECK(found.recording_digest != nearest.recording_digest);
}

TEST_CASE("an SPD experiment with its recording on disk streams the replays from the file",
          "[threads]") {
  const auto s = rayprobe::scene::spd::generate("tetra", 2);
  const auto p = std::make_shared<const rayprobe::scene::prepared_scene>(s);
  rayprobe::tp::experiment_settings st;
  st.tp.resolution = 20;
  st.repeats = 2;
  const auto mem = rayprobe::tp::run_spd_experiment(s, p, "kdtree", st);
  for (unsigned threads : {1u, 2u}) {
    st.tp.threads = threads;
    st.recording_file = std::string(RAYPROBE_TEST_OUT) + "/experiment_stream.rec";
    const auto disk = rayprobe::tp::run_spd_experiment(s, p, "kdtree", st);
    CAPTURE(threads);
    CHECK(disk.counted.counts == mem.counted.counts);
    CHECK(disk.counted.picture.rgb == mem.counted.picture.rgb);
    CHECK(disk.replays >= 4);
    CHECK(disk.recorded_queries == mem.counted.counts.total());
    // 8 bytes per query, plus a 16-byte block header and an 8-byte index entry per unit, plus the
    // header
    CHECK(disk.recording_bytes >= 8 * disk.recorded_queries);
    CHECK(disk.recording_bytes <= 8 * disk.recorded_queries + 24 * 64 + 256);
    CHECK(disk.load_seconds > 0);
    CHECK(disk.row.TMIN_RSA.has_value());
    bool noted = false;
    for (const auto& n : disk.row.notes) noted |= n.find("streamed from") != std::string::npos;
    CHECK(noted);
    // the file is a recording of this scene and TP: it reads back and matches what the run saw
    rayprobe::recording_reader f(st.recording_file);
    CHECK(f.queries() == disk.recorded_queries);
    CHECK(f.info().scene == s.name);
  }
}

TEST_CASE(
    "an SPD experiment on one time base: CPU time summed over the threads, at any thread count",
    "[threads]") {
  const auto s = rayprobe::scene::spd::generate("tetra", 1);
  const auto p = std::make_shared<const rayprobe::scene::prepared_scene>(s);
  rayprobe::tp::experiment_settings st = small_settings();
  CHECK(st.clock == rayprobe::tp::run_clock::thread_cpu);  // the default
  for (unsigned threads : {1u, 2u}) {
    CAPTURE(threads);
    st.tp.threads = threads;
    const auto r = rayprobe::tp::run_spd_experiment(s, p, "bvh", st).row;
    CHECK(r.TR.estimator() == "thread-cpu");
    CHECK(r.TB.estimator() == "process-cpu");
    CHECK(r.TR.value() > 0);
    CHECK(r.TAPP.has_value());
    REQUIRE(r.TR_wall.has_value());  // the parallel speed, kept beside the ratios
    CHECK(r.TR_wall.estimator() == "wall");
    CHECK(r.TR_wall.samples().size() == 2);
  }
  st.clock = rayprobe::tp::parse_run_clock("wall");
  st.tp.threads = 1;
  CHECK(rayprobe::tp::run_spd_experiment(s, p, "bvh", st).row.TR.estimator() == "wall");
  st.tp.threads = 2;  // a parallel run's wall time and its tests' summed time are two bases
  CHECK_THROWS_WITH(rayprobe::tp::run_spd_experiment(s, p, "bvh", st),
                    Catch::Contains("one thread only"));
  st.tp.threads = 1;
  CHECK_THROWS_AS(rayprobe::tp::parse_run_clock("sundial"), rayprobe::usage_error);
}

TEST_CASE("an SPD experiment's warm build: TB from the second of two builds") {
  const auto s = rayprobe::scene::spd::generate("tetra", 1);
  const auto p = std::make_shared<const rayprobe::scene::prepared_scene>(s);
  rayprobe::tp::experiment_settings st = small_settings();
  st.clock = rayprobe::tp::parse_run_clock("wall");  // TB is then the build's own seconds
  st.tp.threads = 1;
  int calls = 0;
  const auto build = [&] {
    rayprobe::tp::rsa_under_test u = rayprobe::tp::registry_rsa(s, p, "bvh");
    u.built.build_seconds = ++calls == 1 ? 7.0 : 123.0;  // which build TB is
    return u;
  };
  CHECK_FALSE(st.warm_build);  // the default: the caller's build once
  CHECK(rayprobe::tp::run_spd_experiment(s, p, build, st).row.TB.value() == 7.0);
  CHECK(calls == 1);
  calls = 0;
  st.warm_build = true;
  CHECK(rayprobe::tp::run_spd_experiment(s, p, build, st).row.TB.value() == 123.0);
  CHECK(calls == 2);
}

TEST_CASE("an SPD run's work is its CPU time summed over the threads that did it", "[threads]") {
  // Each unit measures its own thread's CPU time; the run's CPU time must hold all of them, and
  // little besides (thread start-up, the image), however many threads shared the units.
  std::vector<double> unit_cpu(64, 0.0);
  for (unsigned threads : {1u, 2u}) {
    CAPTURE(threads);
    const std::uint64_t c0 = rayprobe::thread_cpu_clock::now();
    const double pool = rayprobe::tp::run_units(
        unit_cpu.size(), threads, nullptr, [&](std::size_t u, const std::atomic<bool>&) {
          const std::uint64_t t0 = rayprobe::thread_cpu_clock::now();
          volatile std::uint64_t x = u;
          for (int i = 0; i < 200000; ++i) x = x * 6364136223846793005ull + 1;
          unit_cpu[u] = static_cast<double>(rayprobe::thread_cpu_clock::now() - t0) * 1e-9;
        });
    const double caller = static_cast<double>(rayprobe::thread_cpu_clock::now() - c0) * 1e-9;
    double units = 0;
    for (double c : unit_cpu) units += c;
    if (threads == 1) CHECK(pool == 0);  // no thread started: all of it is the caller's
    CHECK(caller + pool >= units);
    CHECK(caller + pool <= units * 1.5 + 2e-3);
  }
}

TEST_CASE(
    "the shared ideal RSA runs every replay on one thread of its own and passes its errors on",
    "[threads]") {
  const auto s = rayprobe::scene::spd::generate("tetra", 1);
  const auto p = std::make_shared<const rayprobe::scene::prepared_scene>(s);
  rayprobe::tp::shared_ideal ideal(p);
  std::vector<std::thread::id> ran;
  std::vector<std::thread> callers;
  std::mutex m;
  for (int i = 0; i < 4; ++i)
    callers.emplace_back([&] {
      for (int k = 0; k < 25; ++k)
        ideal.run([&] {
          std::lock_guard<std::mutex> lock(m);
          ran.push_back(std::this_thread::get_id());
        });
    });
  for (auto& t : callers) t.join();
  REQUIRE(ran.size() == 100);
  for (const auto& id : ran) CHECK(id == ran.front());
  CHECK(ran.front() != std::this_thread::get_id());
  CHECK_THROWS_WITH(ideal.run([] { throw rayprobe::usage_error("rayprobe.test", "boom"); }),
                    Catch::Contains("boom"));
  bool after = false;
  ideal.run([&] { after = true; });  // still serving after an error
  CHECK(after);
  rayprobe::tp::shared_ideal inline_ideal(p, false);  // a lone experiment's: the caller's thread
  std::thread::id where;
  inline_ideal.run([&] { where = std::this_thread::get_id(); });
  CHECK(where == std::this_thread::get_id());
}

TEST_CASE(
    "the shared ideal RSA adopts one recording of identical ones, never one with recorded hits") {
  const auto s = rayprobe::scene::spd::generate("tetra", 1);
  const auto p = std::make_shared<const rayprobe::scene::prepared_scene>(s);
  rayprobe::tp::shared_ideal ideal(p, false);
  auto make = [](std::int32_t id, std::uint32_t payload = 0) {
    auto r =
        std::make_shared<rayprobe::recording>(rayprobe::recording_info{"x", 1, "tp", payload}, 2);
    const unsigned char bytes[56] = {};
    r->append({0, 0}, {id, 7}, payload ? bytes : nullptr);
    r->append({1, 0}, {3, 9}, payload ? bytes : nullptr);
    return r;
  };
  bool shared = true;
  const auto a = make(1);
  CHECK(ideal.adopt(a, &shared) == a);
  CHECK_FALSE(shared);
  CHECK(ideal.adopt(make(1), &shared) == a);  // identical: the first is replayed
  CHECK(shared);
  const auto b = make(2);  // one id differs
  CHECK(ideal.adopt(b, &shared) == b);
  CHECK_FALSE(shared);
  const auto c = make(1, 56);  // recorded hits are the RSA's own
  CHECK(ideal.adopt(c, &shared) == c);
  CHECK_FALSE(shared);
}

TEST_CASE(
    "one ideal RSA per scene: identical recordings replayed from one copy and pooled into one "
    "TMIN_RSA and TAPP",
    "[threads]") {
  const auto s = rayprobe::scene::spd::generate("tetra", 2);
  const auto p = std::make_shared<const rayprobe::scene::prepared_scene>(s);
  rayprobe::tp::experiment_settings st = small_settings();
  st.repeats = 3;
  st.ideal = std::make_shared<rayprobe::tp::shared_ideal>(p);
  auto kd = rayprobe::tp::run_spd_experiment(s, p, "kdtree", st);
  auto bvh = rayprobe::tp::run_spd_experiment(s, p, "bvh", st);
  REQUIRE(kd.recording_digest == bvh.recording_digest);
  CHECK_FALSE(kd.recording_shared);
  CHECK(bvh.recording_shared);  // replayed the kd-tree's copy
  const std::vector<double> own_kd = kd.observed.TMIN_RSA, own_bvh = bvh.observed.TMIN_RSA;
  rayprobe::pool_ideal({&kd.observed, &bvh.observed});
  const auto rk = rayprobe::compute(kd.observed), rb = rayprobe::compute(bvh.observed);
  CHECK(rk.TMIN_RSA.value() == rb.TMIN_RSA.value());
  CHECK(rk.TAPP.value() == rb.TAPP.value());
  CHECK(rk.YAPP.value() == rb.YAPP.value());
  CHECK(rk.TMIN_RSA.samples().size() == 3);
  for (std::size_t i = 0; i < 3; ++i)
    CHECK(rk.TMIN_RSA.samples()[i] == Approx(0.5 * (own_kd[i] + own_bvh[i])));
  CHECK(rk.own_samples.at("TMIN_RSA") == own_kd);
  CHECK(rb.own_samples.at("TMIN_RSA") == own_bvh);
  // each RSA's YRUN: its own TR against the scene's ideal RSA, repeat by repeat
  std::vector<double> yrun;
  for (std::size_t i = 0; i < 3; ++i)
    yrun.push_back((bvh.observed.TR[i] - (bvh.observed.TR_MIN[i] - bvh.observed.TMIN_RSA[i])) /
                   bvh.observed.TMIN_RSA[i]);
  CHECK(rb.YRUN.value() == Approx(rayprobe::figure::median_of(yrun)));
  CHECK(std::find_if(rb.notes.begin(), rb.notes.end(), [](const std::string& n) {
          return n.find("pooled over the identical replays of 2 RSAs") != std::string::npos;
        }) != rb.notes.end());
  // a shared ideal RSA belongs to its prepared objects
  st.ideal = std::make_shared<rayprobe::tp::shared_ideal>(
      std::make_shared<const rayprobe::scene::prepared_scene>(s));
  CHECK_THROWS_WITH(rayprobe::tp::run_spd_experiment(s, p, "bvh", st),
                    Catch::Contains("other prepared objects"));
}
