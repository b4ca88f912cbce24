#include "rsa_build.hpp"

#include <rayprobe/rsa/registry.hpp>
#include <rayprobe/rsa/settings.hpp>

#if RAYPROBE_HAVE_EMBREE
#include <rayprobe/embree/embree.hpp>
#endif

namespace rayprobe::cli {

tp::rsa_under_test build_rsa(const std::string& spec, const scene::scene& s,
                             const std::shared_ptr<const scene::prepared_scene>& prepared,
                             unsigned threads) {
  tp::rsa_under_test u;
#if RAYPROBE_HAVE_EMBREE
  const std::string name = rsa::settings(spec).name();
  if (name.rfind("embree", 0) == 0) {
    const embree::built b = embree::build(
        spec, s, prepared, threads ? "threads=" + std::to_string(threads) : std::string());
    u.built = b.rsa;
    u.census = b.census;
    if (!b.census) u.census_reason = b.census_reason;
    u.tests_observable = b.tests_observable;
    if (!b.tests_observable) u.tests_reason = b.tests_reason;
    u.steps_observable = b.steps_observable;
    if (!b.steps_observable) u.steps_reason = b.steps_reason;
    u.exact_tests = b.tests_observable;  // native Embree tests in float: replay returns its hits
    return u;
  }
#else
  (void)threads;
#endif
  u.built = rsa::build(spec, prepared, &s);
  u.census = u.built.census;
  return u;
}

std::vector<std::string> known_rsas() {
  std::vector<std::string> k = rsa::known();
#if RAYPROBE_HAVE_EMBREE
  for (const std::string& m : embree::modes()) k.push_back(m);
#endif
  return k;
}

}  // namespace rayprobe::cli
