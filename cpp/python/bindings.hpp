// Registration functions of the trisect._core extension, one per binding file.
#pragma once

#include <nanobind/nanobind.h>

void bind_fp(nanobind::module_& m);     // bind_fp.cpp: arithmetic model, verification kernels
void bind_scene(nanobind::module_& m);  // bind_scene.cpp: CoreScene (BVH, traversal, renderer)
void bind_sim(nanobind::module_& m);    // bind_sim.cpp: cycle-level simulator
