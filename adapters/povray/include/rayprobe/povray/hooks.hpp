#pragma once
/// \file povray/hooks.hpp
/// The hook macros a POV-Ray-style tracer's source carries, one line each at the places
/// query.hpp describes; with RAYPROBE_ENABLE=0 each is ((void)0) and its arguments are not
/// evaluated.
///
///     bool Scene::closest(Hit& best, const Ray& ray) {           // the traversal entry
///       RAYPROBE_POV_SHOOT(ray.origin, ray.dir, closest(best, ray),
///                          [&](const Object* o) { ... one test of o, into best if closer ... });
///       ... while (queue not empty) { pop; RAYPROBE_POV_STEP_LEAF(1) or _GENERIC(); ... }
///     }
///     bool Object::find(Hit& h, const Ray& ray) {                // a per-object routine
///       RAYPROBE_POV_TEST(t, this);
///       ... if (accepted) { h = ...; RAYPROBE_POV_MET(t, h.depth); } ...
///     }

#include "query.hpp"
#include "rayprobe/probe/config.hpp"
#include "rayprobe/probe/counters.hpp"

#if RAYPROBE_ENABLE
/// The query site, first in the scene's closest-hit routine: while a phase is open the probe
/// answers the query — by `call` (the routine called again, which then skips this line) or by
/// the last argument, `test(object)`: one test of a top-level object that updates the routine's
/// hit when closer.
#define RAYPROBE_POV_SHOOT(origin, direction, call, ...)                                           \
  if (::rayprobe::povray::site_open())                                                             \
  return ::rayprobe::povray::shoot((origin), (direction), [&] { return static_cast<bool>(call); }, \
                                   __VA_ARGS__)
/// Opens the per-object test `name` (a local) of `object`; see test_scope.
#define RAYPROBE_POV_TEST(name, object) \
  ::rayprobe::povray::test_scope name(static_cast<const void*>(object))
/// The test `name` accepted an intersection at `depth`.
#define RAYPROBE_POV_MET(name, depth) name.met(depth)
/// A traversal step into a generic node of the open query.
#define RAYPROBE_POV_STEP_GENERIC() ::rayprobe::povray::step_generic()
/// A traversal step into an elementary node of the open query holding `refs` references.
#define RAYPROBE_POV_STEP_LEAF(refs) ::rayprobe::povray::step_leaf(static_cast<std::size_t>(refs))
/// A spawn site: the next query is of rayprobe::query_kind::<kind>.
#define RAYPROBE_POV_SPAWN(kind) ::rayprobe::povray::next_query(::rayprobe::query_kind::kind)
/// Takes the kind a spawn site named into the local `name` (at the start of a ray's trace).
#define RAYPROBE_POV_TAKE_SPAWN(name) \
  const ::rayprobe::query_kind name = ::rayprobe::povray::take_spawn_kind()
/// The next query is of the rayprobe::query_kind `kind_value` at ray-tree depth `depth`.
#define RAYPROBE_POV_NEXT_QUERY(kind_value, depth) \
  ::rayprobe::povray::next_query((kind_value), static_cast<std::uint32_t>(depth))
/// The next per-object test counts though no query is open (a cache tested first).
#define RAYPROBE_POV_ARM_TEST() ::rayprobe::povray::arm_test()
/// The armed test of the cached object `object` answered a shadow query of ray (origin,
/// direction) at ray-tree depth `depth` without the structure; the last argument,
/// `test(object)`, repeats it.
#define RAYPROBE_POV_CACHE_HIT(object, origin, direction, depth, ...) \
  ::rayprobe::povray::cache_answered((object), (origin), (direction), \
                                     static_cast<std::uint32_t>(depth), __VA_ARGS__)
/// Times the build (a local `name`) over `objects`; opens the render window when it ends.
#define RAYPROBE_POV_BUILD(name, objects, method) \
  ::rayprobe::povray::build_scope name((objects), (method))
/// The census of the structure just built (a rayprobe::census).
#define RAYPROBE_POV_CENSUS(c) ::rayprobe::povray::set_census(c)
/// The render has ended (TR).
#define RAYPROBE_POV_RENDER_DONE() ::rayprobe::povray::session::instance().render_done()
/// The image at path `image` is written: the run's report (and recording) with its pixels' hash.
#define RAYPROBE_POV_WRITE_OUTPUT(image) \
  ((void)::rayprobe::povray::session::instance().finish_with_image(image))
#else
#define RAYPROBE_POV_SHOOT(origin, direction, call, ...) ((void)0)
#define RAYPROBE_POV_TEST(name, object) ((void)0)
#define RAYPROBE_POV_MET(name, depth) ((void)0)
#define RAYPROBE_POV_STEP_GENERIC() ((void)0)
#define RAYPROBE_POV_STEP_LEAF(refs) ((void)0)
#define RAYPROBE_POV_SPAWN(kind) ((void)0)
#define RAYPROBE_POV_TAKE_SPAWN(name) ((void)0)
#define RAYPROBE_POV_NEXT_QUERY(kind_value, depth) ((void)0)
#define RAYPROBE_POV_ARM_TEST() ((void)0)
#define RAYPROBE_POV_CACHE_HIT(object, origin, direction, depth, ...) ((void)0)
#define RAYPROBE_POV_BUILD(name, objects, method) ((void)0)
#define RAYPROBE_POV_CENSUS(c) ((void)0)
#define RAYPROBE_POV_RENDER_DONE() ((void)0)
#define RAYPROBE_POV_WRITE_OUTPUT(image) ((void)0)
#endif
