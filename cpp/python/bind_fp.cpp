// Python view of the bit-accurate arithmetic: element-wise operations on uint32 bit
// patterns, the batch intersection/culling datapath, and the verification kernels behind
// `trisect bench fp`.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <stdexcept>

#include "bindings.hpp"
#include "model/fp32.hpp"
#include "model/fp32_verify.hpp"
#include "model/intersect.hpp"

namespace nb = nanobind;
using namespace trisect;

namespace {

using U32In = nb::ndarray<const std::uint32_t, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using U32Rows = nb::ndarray<const std::uint32_t, nb::ndim<2>, nb::c_contig, nb::device::cpu>;

// Element-wise a[i] op b[i]; R is the result type (uint32 bits or bool).
template <class R, class F>
nb::object elementwise(U32In a, U32In b, F f) {
  if (a.shape(0) != b.shape(0)) throw std::invalid_argument("operands must have the same length");
  const std::size_t n = a.shape(0);
  OwnedArray<R> out(n);
  for (std::size_t i = 0; i < n; ++i) out.data[i] = f(a(i), b(i));
  return out.to_numpy({n});
}

void check_rows(const U32Rows& a, std::size_t n, std::size_t cols, const char* name) {
  if (a.shape(0) != n || a.shape(1) != cols)
    throw std::invalid_argument(std::string(name) + " must have shape (n, " + std::to_string(cols) + ")");
}

}  // namespace

void bind_fp(nb::module_& m) {
  m.def("fp_add", [](U32In a, U32In b) { return elementwise<std::uint32_t>(a, b, fp::add); }, "binary32 a + b on bit patterns");
  m.def("fp_sub", [](U32In a, U32In b) { return elementwise<std::uint32_t>(a, b, fp::sub); }, "binary32 a - b on bit patterns");
  m.def("fp_mul", [](U32In a, U32In b) { return elementwise<std::uint32_t>(a, b, fp::mul); }, "binary32 a * b on bit patterns");
  m.def("fp_min", [](U32In a, U32In b) { return elementwise<std::uint32_t>(a, b, fp::min); });
  m.def("fp_max", [](U32In a, U32In b) { return elementwise<std::uint32_t>(a, b, fp::max); });
  m.def("fp_lt", [](U32In a, U32In b) { return elementwise<bool>(a, b, fp::lt); });
  m.def("fp_le", [](U32In a, U32In b) { return elementwise<bool>(a, b, fp::le); });
  m.def("fp_rec", [](U32In a) {
    OwnedArray<std::uint32_t> out(a.shape(0));
    for (std::size_t i = 0; i < a.shape(0); ++i) out.data[i] = fp::rec(a(i));
    return out.to_numpy({a.shape(0)});
  }, "reciprocal (table + Taylor) on bit patterns");

  // Batch datapath on bit patterns: rays (n, 8) = o.xyz d.xyz tmin tmax; tris (n, 9).
  m.def("iu_intersect", [](U32Rows rays, U32Rows tris, bool folded) {
    const std::size_t n = rays.shape(0);
    check_rows(rays, n, 8, "rays");
    check_rows(tris, n, 9, "tris");
    OwnedArray<bool> hit(n);
    OwnedArray<std::uint32_t> t(n), u(n), v(n), det(n);
    for (std::size_t i = 0; i < n; ++i) {
      model::Ray r{{rays(i, 0), rays(i, 1), rays(i, 2)}, {rays(i, 3), rays(i, 4), rays(i, 5)}, rays(i, 6), rays(i, 7)};
      model::Tri tr{{tris(i, 0), tris(i, 1), tris(i, 2)}, {tris(i, 3), tris(i, 4), tris(i, 5)},
                    {tris(i, 6), tris(i, 7), tris(i, 8)}};
      const auto res = folded ? model::intersect_folded_ref(r, tr) : model::intersect_ref(r, tr);
      hit.data[i] = res.hit;
      t.data[i] = res.t;
      u.data[i] = res.u;
      v.data[i] = res.v;
      det.data[i] = res.det;
    }
    nb::dict d;
    d["hit"] = hit.to_numpy({n});
    d["t"] = t.to_numpy({n});
    d["u"] = u.to_numpy({n});
    d["v"] = v.to_numpy({n});
    d["det"] = det.to_numpy({n});
    return d;
  }, nb::arg("rays"), nb::arg("tris"), nb::arg("folded") = false,
     "Reference intersection unit on bit patterns: rays (n, 8), tris (n, 9) uint32.");

  // planes (n, 16) = 4 x (n.xyz, d); boxes (n, 6) = lo.xyz hi.xyz.
  m.def("iu_cull", [](U32Rows planes, U32Rows boxes) {
    const std::size_t n = planes.shape(0);
    check_rows(planes, n, 16, "planes");
    check_rows(boxes, n, 6, "boxes");
    OwnedArray<bool> out(n);
    for (std::size_t i = 0; i < n; ++i) {
      model::Frustum f;
      for (int k = 0; k < 4; ++k)
        f.planes[k] = {{planes(i, 4 * k), planes(i, 4 * k + 1), planes(i, 4 * k + 2)}, planes(i, 4 * k + 3)};
      model::Box b{{boxes(i, 0), boxes(i, 1), boxes(i, 2)}, {boxes(i, 3), boxes(i, 4), boxes(i, 5)}};
      out.data[i] = model::cull_ref(f, b).outside;
    }
    return out.to_numpy({n});
  }, "Reference frustum-vs-box culling: planes (n, 16), boxes (n, 6) uint32; True = outside.");

  m.def("check_host_equivalence", [](std::uint64_t pairs, std::uint64_t seed, unsigned threads) {
    fp::EquivReport r;
    {
      nb::gil_scoped_release release;
      r = fp::check_host_equivalence(pairs, seed, threads);
    }
    nb::dict d, mism;
    for (int k = 0; k < fp::kNumOps; ++k) mism[fp::op_name(static_cast<fp::Op>(k))] = r.mismatches[k];
    d["special_pairs"] = r.special_pairs;
    d["random_pairs"] = r.random_pairs;
    d["seed"] = r.seed;
    d["mismatches"] = mism;
    d["first_mismatch"] = r.first_mismatch;
    return d;
  }, nb::arg("pairs"), nb::arg("seed"), nb::arg("threads") = 0,
     "Host SSE path vs integer reference on the special cross product plus random pairs.");

  m.def("check_rec", [](const std::vector<int>& exponents) {
    for (int e : exponents)
      if (e < 1 || e > 254) throw std::invalid_argument("exponents must be biased normal exponents 1..254");
    fp::RecReport r;
    {
      nb::gil_scoped_release release;
      r = fp::check_rec(exponents);
    }
    nb::dict d;
    d["inputs"] = r.inputs;
    d["not_correctly_rounded"] = r.not_correctly_rounded;
    d["max_ulp"] = r.max_ulp;
    d["max_error_ulp"] = r.max_error_ulp;
    d["special_mismatches"] = r.special_mismatches;
    d["table_bits"] = r.table_bits;
    d["worst"] = r.worst;
    return d;
  }, "Exhaustive reciprocal check over all significands of the given biased exponents.");
}
