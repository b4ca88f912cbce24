// The smallest RSA measured by rayprobe: implement the query interface (rsa::shooter) — closest
// hit and any hit — and hand it to the SPD testing procedure. Here the "structure" is one bounding
// box around the scene and a list of every object, counted with the core hooks.
//
//   minimal_rsa [scene[:size]]      e.g. minimal_rsa tetra:3 (default tetra:2)

#include <cstdio>
#include <memory>
#include <string>

#include <rayprobe/probe/counters.hpp>
#include <rayprobe/probe/hooks.hpp>
#include <rayprobe/rsa/shooter.hpp>
#include <rayprobe/scene/prepared.hpp>
#include <rayprobe/scene/spd/spd.hpp>
#include <rayprobe/tp/spd_tracer.hpp>

#include "common/spd_options.hpp"

namespace {

class box_and_list final : public rayprobe::rsa::shooter {
 public:
  explicit box_and_list(const rayprobe::scene::prepared_scene& s) : s_(s) {}

  rayprobe::rsa::closest_hit closest(const rayprobe::scene::ray& r, rayprobe::query_kind kind,
                                     const rayprobe::query_key&) const override {
    RAYPROBE_QUERY_BEGIN(kind);
    rayprobe::rsa::closest_hit best;
    double t0 = r.tmin, t1 = r.tmax;
    if (rayprobe::scene::clip(s_.scene_bounds(), r, t0, t1)) {
      RAYPROBE_STEP_LEAF(s_.size());  // the one elementary node
      rayprobe::scene::ray q = r;
      for (std::uint32_t id = 0; id < s_.size(); ++id) {
        rayprobe::scene::hit h;
        const bool ok = s_.intersect(id, q, h);
        RAYPROBE_TEST(ok);
        if (ok && (h.t < q.tmax || !best.found())) {
          q.tmax = h.t;
          best = {id, h};
        }
      }
    }
    RAYPROBE_QUERY_END(best.found());
    return best;
  }

  std::uint32_t occluded(const rayprobe::scene::ray& r, rayprobe::query_kind kind,
                         const rayprobe::query_key&) const override {
    RAYPROBE_QUERY_BEGIN(kind);
    std::uint32_t found = rayprobe::rsa::no_object;
    double t0 = r.tmin, t1 = r.tmax;
    if (rayprobe::scene::clip(s_.scene_bounds(), r, t0, t1)) {
      RAYPROBE_STEP_LEAF(s_.size());
      for (std::uint32_t id = 0; id < s_.size() && found == rayprobe::rsa::no_object; ++id) {
        const bool ok = s_.occludes(id, r);
        RAYPROBE_TEST(ok);
        if (ok) found = id;
      }
    }
    RAYPROBE_QUERY_END(found != rayprobe::rsa::no_object);
    return found;
  }

  std::string name() const override { return "box-and-list"; }

 private:
  const rayprobe::scene::prepared_scene& s_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app(
      "The smallest RSA (one bounding box and a list of every object, counted with the\n"
      "core hooks) run under the SPD testing procedure at 128 x 128 pixels.\n",
      "minimal_rsa");
  std::string spec = "tetra:2";
  app.add_option("scene", spec,
                 "an SPD scene name[:size], e.g. tetra:3 (a bare name: the paper's size)")
      ->check(rayprobe::options::sized_scene_name())
      ->capture_default_str();
  rayprobe::options::parse(app, argc, argv);
  try {
    const auto s = rayprobe::scene::spd::generate(rayprobe::scene::spd::parse_sized_name(spec));
    const rayprobe::scene::prepared_scene prepared(s);
    const box_and_list rsa(prepared);
    rayprobe::tp::spd_settings st;
    st.resolution = 128;
    rayprobe::counts_since window;
    const auto result = rayprobe::tp::trace_spd(s, rsa, st);
    const rayprobe::counts c = window.elapsed();
    std::printf("%s with %s: %s\n", s.name.c_str(), rsa.name().c_str(),
                result.counts.str().c_str());
    std::printf("NRAYS %llu, rITM %.2f, steps per query %.2f, %.3f s\n",
                static_cast<unsigned long long>(c.queries()),
                c.hits() ? double(c[rayprobe::counter::tests]) / double(c.hits()) : 0.0,
                c.queries() ? double(c[rayprobe::counter::steps]) / double(c.queries()) : 0.0,
                result.seconds);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
