// Uses the installed Embree adapter: one sphere, Embree's native mode, one ray that hits it.
#include <rayprobe/embree/embree.hpp>

#include <cstdio>
#include <memory>

int main() {
  rayprobe::scene::scene s;
  rayprobe::scene::builder b(s);
  b.add(rayprobe::scene::sphere{{0, 0, -5}, 1.0});
  const auto p = std::make_shared<const rayprobe::scene::prepared_scene>(s);
  const rayprobe::embree::built e = rayprobe::embree::build("embree", s, p, "threads=1");
  rayprobe::scene::ray r;  // from the origin along -z
  const auto h = e.rsa.timed->closest(r, rayprobe::query_kind::primary, {});
  std::printf("embree: %zu object, hit %d\n", s.objects.size(),
              h.found() ? static_cast<int>(h.id) : -1);
  return h.found() && h.id == 0 ? 0 : 1;
}
