// The file with the hooks off, linked first: the linker keeps its copy of odr_world::hit.
#define RAYPROBE_ENABLE 0
#include "world.hpp"

int odr_hit_hooks_off(int x) { return odr_world{}.hit(x); }
