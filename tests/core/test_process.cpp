// process.hpp: the phase from the environment, a renderer's run driven through it, the report
// written whole, a replay of another process's recording, errors kept for the report.
#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <rayprobe/method/process.hpp>
#include <rayprobe/probe/hooks.hpp>

namespace {

struct query {
  int i;
};
struct hit {
  int id = -1;
};

/// A toy renderer: 100 queries, query i hits object i % 7 unless i % 3 == 0; `shift` changes the
/// queries (a divergent run).
auto make() {
  return rayprobe::make_probe<query, hit>(
      [](const hit& h) { return h.id; },
      [](int id, const query& q, hit& h) {
        if (id != q.i % 7) return false;
        h.id = id;
        return true;
      },
      [](const query& q) { return rayprobe::fingerprint_of(q.i); });
}
template <class Probe>
std::uint64_t render(Probe& p, int shift = 0) {
  std::uint64_t h = 0;
  for (int i = 0; i < 100; ++i) {
    hit x;
    const bool found =
        p.shoot(rayprobe::query_kind::primary, query{i + shift}, x, [](const query& q, hit& r) {
          RAYPROBE_STEP_GENERIC();
          RAYPROBE_TEST(q.i % 3 != 0);
          if (q.i % 3 == 0) return false;
          r.id = q.i % 7;
          return true;
        });
    h = h * 31 + (found ? static_cast<std::uint64_t>(x.id) + 1 : 0);
  }
  return h;
}

std::string out(const std::string& name) { return std::string(RAYPROBE_TEST_OUT) + "/" + name; }

std::map<std::string, std::string> read(const std::string& path) {
  std::ifstream f(path);
  std::map<std::string, std::string> kv;
  std::string line;
  while (std::getline(f, line)) {
    const auto sp = line.find(' ');
    if (sp == std::string::npos)
      kv[line] = "";
    else if (line.rfind("count ", 0) == 0 || line.rfind("query ", 0) == 0) {
      const auto sp2 = line.find(' ', sp + 1);
      kv[line.substr(0, sp2)] = line.substr(sp2 + 1);
    } else
      kv[line.substr(0, sp)] = line.substr(sp + 1);
  }
  return kv;
}

// Each test case names its own recording: ctest runs the cases at once.
rayprobe::process_settings settings(rayprobe::process_phase ph, const std::string& stem,
                                    const std::string& recording = "process.rprec") {
  rayprobe::process_settings s;
  s.phase = ph;
  s.report = out(stem + ".report");
  s.recording = out(recording);
  s.run = stem;
  std::remove(s.report.c_str());
  return s;
}

const rayprobe::recording_info info{"toy", 7, "100 queries", 0};

}  // namespace

TEST_CASE("process: the phase from the environment, a wrong one named", "[process]") {
  ::unsetenv("RAYPROBE_PHASE");
  CHECK(rayprobe::process_settings_from_env().phase == rayprobe::process_phase::none);
  ::setenv("RAYPROBE_PHASE", "counted", 1);
  CHECK_THROWS_WITH(rayprobe::process_settings_from_env(),
                    Catch::Contains("RAYPROBE_PHASE is 'counted'"));
  ::setenv("RAYPROBE_PHASE", "replay", 1);
  ::unsetenv("RAYPROBE_REPORT");
  CHECK_THROWS_WITH(rayprobe::process_settings_from_env(),
                    Catch::Contains("needs RAYPROBE_REPORT"));
  ::setenv("RAYPROBE_REPORT", "r", 1);
  ::setenv("RAYPROBE_RECORDING", "x.rprec", 1);
  ::setenv("RAYPROBE_THREADS", "0", 1);
  CHECK_THROWS_WITH(rayprobe::process_settings_from_env(),
                    Catch::Contains("RAYPROBE_THREADS is '0'"));
  ::setenv("RAYPROBE_THREADS", "2", 1);
  const auto s = rayprobe::process_settings_from_env();
  CHECK(s.phase == rayprobe::process_phase::replay);
  CHECK(s.threads == 2);
  CHECK(s.run == "replay run");
  for (const char* k :
       {"RAYPROBE_PHASE", "RAYPROBE_REPORT", "RAYPROBE_RECORDING", "RAYPROBE_THREADS"})
    ::unsetenv(k);
}

TEST_CASE("process: not under rayprobe measure, a run is inert", "[process]") {
  auto p = make();
  rayprobe::process_run<decltype(p)> run(p, info, rayprobe::process_settings{});
  CHECK_FALSE(run.active());
  const rayprobe::counts_since w;
  (void)run.render([&] { return render(p); });
  CHECK(p.phase() == rayprobe::probe_phase::off);
  CHECK(w.elapsed().queries() == 0);  // the probe counted no query
  CHECK(run.finish());
}

TEST_CASE("process: counted run, timed run and replays of the recording, each reported",
          "[process]") {
  std::uint64_t counted_hash = 0;
  {
    auto p = make();
    rayprobe::process_run<decltype(p)> run(p, info,
                                           settings(rayprobe::process_phase::count, "count"));
    run.set_objects(7);
    run.build([] {});
    counted_hash = run.render([&] { return render(p); });
    REQUIRE(run.finish());
  }
  auto c = read(out("count.report"));
  CHECK(c["rayprobe-process-report"] == "1");  // the first line
  CHECK(c.count("end") == 1);
  CHECK(c["phase"] == "count");
  CHECK(c["query primary"] == "100 66");  // 34 of the 100 are multiples of 3
  CHECK(c["count steps"] == "100");
  CHECK(c["count tests"] == "100");
  CHECK(c["recorded"] == "100");
  CHECK(c.count("TB") == 1);
  CHECK(c.count("error") == 0);
  CHECK_FALSE(std::ifstream(out("count.report.part")).good());  // written whole, renamed

  {  // a timed run counts nothing, its queries are counted by the probe
    auto p = make();
    rayprobe::process_run<decltype(p)> run(p, info,
                                           settings(rayprobe::process_phase::time, "time"));
    CHECK(run.render([&] { return render(p); }) == counted_hash);
    REQUIRE(run.finish());
    auto t = read(out("time.report"));
    CHECK(t["query primary"] == "100 66");
    CHECK(t["count steps"] == "0");
    CHECK(t["count tests"] == "0");
  }
  for (auto ph :
       {rayprobe::process_phase::replay, rayprobe::process_phase::replay_plain,
        rayprobe::process_phase::replay_per_call}) {  // a fresh probe: as in another process
    auto p = make();
    rayprobe::process_run<decltype(p)> run(p, info, settings(ph, "replay"));
    CHECK(run.render([&] { return render(p); }) == counted_hash);
    REQUIRE(run.finish());
    auto r = read(out("replay.report"));
    CHECK(r["replayed"] == "66");
    CHECK(r["query primary"] == "100 66");
    CHECK(r["count tests"] == "0");
    CHECK(r.count("tmin_batch") == (ph == rayprobe::process_phase::replay ? 1u : 0u));
    CHECK(r.count("tmin_per_call") == (ph == rayprobe::process_phase::replay_per_call ? 1u : 0u));
  }
}

TEST_CASE("process: a divergent replay and another scene's recording go into the report",
          "[process]") {
  {
    auto p = make();
    rayprobe::process_run<decltype(p)> run(
        p, info, settings(rayprobe::process_phase::count, "count2", "process_divergent.rprec"));
    (void)run.render([&] { return render(p); });
    REQUIRE(run.finish());
  }
  {
    auto p = make();
    rayprobe::process_run<decltype(p)> run(
        p, info, settings(rayprobe::process_phase::replay, "diverged", "process_divergent.rprec"));
    (void)run.render([&] { return render(p, 1); });
    CHECK_FALSE(run.finish());
    auto r = read(out("diverged.report"));
    CHECK_THAT(r["error"], Catch::Contains("unit 0, query 0: recorded fingerprint"));
    CHECK(r.count("tmin_batch") == 0);
    CHECK(p.phase() == rayprobe::probe_phase::off);
  }
  {
    auto p = make();
    rayprobe::recording_info other = info;
    other.scene = "another";
    rayprobe::process_run<decltype(p)> run(
        p, other, settings(rayprobe::process_phase::replay, "other", "process_divergent.rprec"));
    const rayprobe::counts_since w;
    (void)run.render([&] { return render(p); });
    CHECK_FALSE(run.finish());
    CHECK_THAT(read(out("other.report"))["error"], Catch::Contains("toy"));
    CHECK(w.elapsed().queries() == 0);  // nothing replayed: the probe stayed off
  }
}
