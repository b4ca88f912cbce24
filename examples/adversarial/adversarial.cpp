// adversarial: hard queries (tp/adversarial.hpp) against every RSA, compared with naive; prints
// per scene and RSA the queries, agreements, ties, invalid queries and disagreements.
//
//   adversarial [--queries N] [--seed S] [--threads T] [--rsa SPEC]... [--by-class]
//               [--examples K] [--format markdown|text|csv] [--quiet] [scene[:size]]...
//
// Scenes are SPD names with an optional size factor (default: the ten SPD scenes at size 2).
// --rsa replaces the default list (the reference RSAs in several settings, and the Embree modes
// when the adapter is built; "embree..." specs name Embree modes). N defaults to 1000000 per
// scene, T to the hardware's thread count, K (disagreements and ties shown per RSA) to 3.
// Exit status 1 when any RSA disagrees with naive.

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <rayprobe/rsa/registry.hpp>
#include <rayprobe/scene/prepared.hpp>
#include <rayprobe/scene/spd/spd.hpp>
#include <rayprobe/tp/adversarial.hpp>

#include "common/options.hpp"

#if RAYPROBE_ADVERSARIAL_EMBREE
#include <rayprobe/embree/embree.hpp>
#endif

namespace {

std::vector<std::string> default_rsas() {
  std::vector<std::string> v = rayprobe::tp::adversarial_reference_specs();
#if RAYPROBE_ADVERSARIAL_EMBREE
  for (const std::string& m : rayprobe::embree::modes()) v.push_back(m);
#endif
  return v;
}

// A scene "name[:size]", where a bare name means size 2 (not the paper's size).
rayprobe::scene::spd::sized_name scene_at_size_2(const std::string& text) {
  return rayprobe::scene::spd::parse_sized_name(
      text.find(':') == std::string::npos ? text + ":2" : text, "adversarial");
}

}  // namespace

int main(int argc, char** argv) {
  namespace tp = rayprobe::tp;
  CLI::App app(
      "Hard queries against every RSA, compared with naive; prints per scene and RSA the queries,\n"
      "agreements, ties, invalid queries and disagreements. Exit status 1 when any RSA disagrees\n"
      "with naive.\n",
      "adversarial");
  tp::adversarial_settings st;
  st.count = 1000000;  // 10^6 per scene
  st.threads = 0;
  st.examples = 3;
  std::uint64_t seed = 1;
  std::vector<std::string> specs, scenes;
  bool by_class = false, quiet = false;
  std::string format = "markdown";
  app.add_option("--queries", st.count, "queries per scene")->capture_default_str();
  app.add_option("--seed", seed, "the seed of the queries")->capture_default_str();
  rayprobe::options::add_threads(app, st.threads, "worker threads (default: the hardware's count)");
  app.add_option(
         "--rsa", specs,
         "an RSA spec (repeatable; replaces the default list: the reference RSAs in several\n"
         "settings, and the Embree modes when the adapter is built; \"embree...\" specs name\n"
         "Embree modes)")
      ->allow_extra_args(false);
  app.add_flag("--by-class", by_class, "under each RSA's total, a row per class of hard query");
  app.add_option("--examples", st.examples, "disagreements and ties shown per RSA")
      ->capture_default_str();
  app.add_option("--format", format, "how the table is printed")
      ->check(CLI::IsMember({"markdown", "text", "csv"}))
      ->capture_default_str();
  app.add_flag("--quiet", quiet, "no progress and no examples on standard error");
  app.add_option(
         "scene", scenes,
         "SPD scenes name[:size], a bare name at size 2 (default: the ten SPD scenes at size 2)")
      ->check([](const std::string& text) -> std::string {
        try {
          (void)scene_at_size_2(text);
          return {};
        } catch (const rayprobe::error& e) {
          return e.what();
        }
      });
  rayprobe::options::parse(app, argc, argv);
  if (specs.empty()) specs = default_rsas();
  if (scenes.empty())
    for (const auto& e : rayprobe::scene::spd::catalogue())
      scenes.push_back(std::string(e.name) + ":2");

  std::vector<tp::adversarial_report> reports;
  bool disagreed = false;
  try {
    for (const std::string& sc : scenes) {
      const rayprobe::scene::scene source = rayprobe::scene::spd::generate(scene_at_size_2(sc));
      auto prepared = std::make_shared<const rayprobe::scene::prepared_scene>(source);
      std::vector<tp::adversarial_rsa> rsas;
      std::vector<std::shared_ptr<const void>> keep;  // Embree builds own their devices
      for (const std::string& spec : specs) {
#if RAYPROBE_ADVERSARIAL_EMBREE
        if (spec.rfind("embree", 0) == 0) {
          auto b = std::make_shared<rayprobe::embree::built>(
              rayprobe::embree::build(spec, source, prepared, "threads=1"));
          // Native Embree answers in float precision.
          const double tol = rayprobe::rsa::settings(spec).name() == "embree" ? 1e-4 : 1e-9;
          rsas.push_back({b->rsa.name, b->rsa.timed, tol, {}});
          keep.push_back(b);
          continue;
        }
#endif
        const rayprobe::rsa::built_rsa b = rayprobe::rsa::build(spec, prepared, &source);
        rsas.push_back({b.name, b.timed, 1e-9, {}});
      }
      const tp::adversarial_generator gen(source, *prepared, seed);
      tp::adversarial_report rep = tp::check_adversarial(*prepared, gen, rsas, st, sc);
      if (!quiet)
        std::fprintf(stderr, "%s: %zu objects, %llu queries x %zu RSAs in %.1f s\n", sc.c_str(),
                     rep.objects, static_cast<unsigned long long>(rep.queries), rsas.size(),
                     rep.seconds);
      for (const auto& r : rep.rsas) {
        if (r.total.disagreements) disagreed = true;
        if (!quiet)
          for (const auto& e : r.examples)
            std::fprintf(stderr, "  %s %s: %s\n", r.name.c_str(),
                         e.disagreement ? "DISAGREES" : "tie", e.text.c_str());
      }
      reports.push_back(std::move(rep));
    }
  } catch (const rayprobe::error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  std::cout << tp::adversarial_table(reports, by_class, format);
  return disagreed ? 1 : 0;
}
