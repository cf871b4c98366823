// The trisect._core extension module: one NB_MODULE, each part registered by its own file.
#include "bindings.hpp"

NB_MODULE(_core, m) {
  m.doc() = "trisect C++ core: bit-accurate arithmetic, BVH, functional renderer, simulator";
  bind_fp(m);
  bind_scene(m);
  bind_sim(m);
}
