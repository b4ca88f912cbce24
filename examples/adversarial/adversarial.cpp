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
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <rayprobe/rsa/registry.hpp>
#include <rayprobe/scene/prepared.hpp>
#include <rayprobe/scene/spd/spd.hpp>
#include <rayprobe/tp/adversarial.hpp>

#if RAYPROBE_ADVERSARIAL_EMBREE
#include <rayprobe/embree/embree.hpp>
#endif

namespace {

const char* usage =
    "usage: adversarial [--queries N] [--seed S] [--threads T] [--rsa SPEC]... [--by-class]\n"
    "                   [--examples K] [--format markdown|text|csv] [--quiet] [scene[:size]]...\n";

std::vector<std::string> default_rsas() {
  std::vector<std::string> v = rayprobe::tp::adversarial_reference_specs();
#if RAYPROBE_ADVERSARIAL_EMBREE
  for (const std::string& m : rayprobe::embree::modes()) v.push_back(m);
#endif
  return v;
}

std::uint64_t number(const char* s, const char* what) {
  char* end = nullptr;
  const unsigned long long v = std::strtoull(s, &end, 10);
  if (!*s || *end) {
    std::fprintf(stderr, "adversarial: %s expects a number, got '%s'\n%s", what, s, usage);
    std::exit(2);
  }
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  namespace tp = rayprobe::tp;
  tp::adversarial_settings st;
  st.count = 1000000;  // 10^6 per scene
  st.threads = 0;
  st.examples = 3;
  std::uint64_t seed = 1;
  std::vector<std::string> specs, scenes;
  bool by_class = false, quiet = false;
  std::string format = "markdown";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "adversarial: %s needs a value\n%s", a.c_str(), usage);
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--queries") st.count = number(value(), "--queries");
    else if (a == "--seed") seed = number(value(), "--seed");
    else if (a == "--threads") st.threads = static_cast<unsigned>(number(value(), "--threads"));
    else if (a == "--examples") st.examples = number(value(), "--examples");
    else if (a == "--rsa") specs.push_back(value());
    else if (a == "--by-class") by_class = true;
    else if (a == "--quiet") quiet = true;
    else if (a == "--format") format = value();
    else if (a == "--help" || a == "-h") {
      std::fputs(usage, stdout);
      return 0;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "adversarial: unknown option %s\n%s", a.c_str(), usage);
      return 2;
    } else {
      scenes.push_back(a);
    }
  }
  if (format != "markdown" && format != "text" && format != "csv") {
    std::fprintf(stderr, "adversarial: unknown format '%s'\n%s", format.c_str(), usage);
    return 2;
  }
  if (specs.empty()) specs = default_rsas();
  if (scenes.empty())
    for (const auto& e : rayprobe::scene::spd::catalogue()) scenes.push_back(std::string(e.name) + ":2");

  std::vector<tp::adversarial_report> reports;
  bool disagreed = false;
  try {
    for (const std::string& sc : scenes) {
      const std::size_t colon = sc.find(':');
      const std::string name = sc.substr(0, colon);
      const int size =
          colon == std::string::npos ? 2 : static_cast<int>(number(sc.c_str() + colon + 1, "size"));
      const rayprobe::scene::scene source = rayprobe::scene::spd::generate(name, size);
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
