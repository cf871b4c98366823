// Registration functions of the trisect._core extension, one per binding file.
#pragma once

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <initializer_list>
#include <memory>

void bind_fp(nanobind::module_& m);     // bind_fp.cpp: arithmetic model, verification kernels
void bind_scene(nanobind::module_& m);  // bind_scene.cpp: CoreScene (BVH, traversal, renderer)
void bind_sim(nanobind::module_& m);    // bind_sim.cpp: cycle-level simulator

// A fresh numpy array owning `n` elements of storage type S, exposed with dtype T.
template <class T, class S = T>
struct OwnedArray {
  S* data;
  std::unique_ptr<S[]> owner;
  explicit OwnedArray(std::size_t n) : data(new S[n ? n : 1]), owner(data) {}
  nanobind::object to_numpy(std::initializer_list<std::size_t> shape) {
    S* p = owner.release();
    nanobind::capsule del(p, [](void* q) noexcept { delete[] static_cast<S*>(q); });
    return nanobind::cast(nanobind::ndarray<nanobind::numpy, T>(reinterpret_cast<T*>(p), shape, del));
  }
};
