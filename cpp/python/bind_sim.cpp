// Python binding of the cycle-level simulator: trisect._core.simulate(...), the configuration
// validator (sim_validate, sim_keys) and the derived quantities of config/trisect.toml.
//
// The configuration arrives as a flat dict {"sim.threads": 32, "cache.node.size_bytes": ...};
// each value is classified by its Python type before any conversion (an int beyond 64 bits is
// kept as text and rejected as out of range) and handed to SimConfig::set, which type- and
// range-checks it against the generated key table; SimConfig::validate then checks the rules
// that relate keys. Errors are ValueError with one line naming the key.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/array.h>
#include <nanobind/stl/function.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <chrono>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <string>

#include "bindings.hpp"
#include "bvh/bvh.hpp"
#include "render/camera.hpp"
#include "sim/config.hpp"
#include "sim/sim.hpp"
#include "sim/unit.hpp"
#include "sim/units.hpp"
#include "trisect_config.hpp"
#include "trisect_unit_config.hpp"

namespace nb = nanobind;
using namespace trisect;

namespace {

using F32 = nb::ndarray<const float, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using U32 = nb::ndarray<const std::uint32_t, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;

// How a Python value is shown in a message: repr (cut short) and type; Python itself refuses
// str() of an int with thousands of digits.
std::string shown(nb::handle v) {
  if (nb::isinstance<nb::int_>(v) && !nb::isinstance<nb::bool_>(v)) {
    const auto bits = nb::cast<std::size_t>(v.attr("bit_length")());
    if (bits > 256) return std::string(PyObject_RichCompareBool(v.ptr(), nb::int_(0).ptr(), Py_LT) == 1 ? "-" : "") +
                           "<" + std::to_string(bits) + "-bit integer>";
    return nb::cast<std::string>(nb::repr(v));
  }
  std::string r = nb::cast<std::string>(nb::repr(v));
  if (r.size() > 60) r = r.substr(0, 57) + "...";
  return r + " (" + nb::cast<std::string>(nb::handle(reinterpret_cast<PyObject*>(Py_TYPE(v.ptr()))).attr("__name__")) + ")";
}

sim::RawValue raw_value(nb::handle v) {
  if (nb::isinstance<nb::bool_>(v)) return sim::RawValue::boolean(nb::cast<bool>(v));
  if (nb::isinstance<nb::int_>(v)) {
    int overflow = 0;
    const long long x = PyLong_AsLongLongAndOverflow(v.ptr(), &overflow);
    if (overflow != 0) return sim::RawValue::big_integer(shown(v));
    if (x == -1 && PyErr_Occurred()) throw nb::python_error();
    return sim::RawValue::integer(x);
  }
  if (nb::isinstance<nb::float_>(v)) return sim::RawValue::real(nb::cast<double>(v));
  if (nb::isinstance<nb::str>(v)) return sim::RawValue::string(nb::cast<std::string>(v));
  return sim::RawValue::other(shown(v));
}

sim::SimConfig config_from_dict(const nb::dict& d) {
  sim::SimConfig c = sim::SimConfig::defaults();
  for (auto [k, v] : d) {
    if (!nb::isinstance<nb::str>(k)) throw std::invalid_argument("configuration keys must be strings, got " + shown(k));
    c.set(nb::cast<std::string>(k), raw_value(v));
  }
  c.validate();
  return c;
}

nb::list run_keys() {
  const sim::SimConfig d = sim::SimConfig::defaults();
  nb::list out;
  for (const cfg::RunKey& k : cfg::kRunKeys) {
    nb::dict e;
    e["name"] = k.name;
    e["unit"] = k.unit;
    e["doc"] = k.doc;
    e["pow2"] = k.pow2;
    const cfg::KeyValue v = k.get(d);
    nb::list choices;
    switch (k.type) {
      case cfg::KeyType::kInt:
        e["type"] = "int";
        e["default"] = v.i;
        if (k.values.empty()) {
          e["min"] = k.imin;
          e["max"] = k.imax;
        }
        for (std::int64_t x : k.values) choices.append(x);
        break;
      case cfg::KeyType::kReal:
        e["type"] = "real";
        e["default"] = v.r;
        e["min"] = k.rmin;
        e["max"] = k.rmax;
        break;
      case cfg::KeyType::kBool:
        e["type"] = "bool";
        e["default"] = v.i != 0;
        break;
      case cfg::KeyType::kChoice:
        e["type"] = "choice";
        e["default"] = k.names[std::size_t(v.i)];
        for (const char* n : k.names) choices.append(n);
        break;
    }
    e["choices"] = choices;
    out.append(e);
  }
  return out;
}

template <class T>
nb::ndarray<nb::numpy, T> to_numpy(std::vector<T>&& v) {
  auto* heap = new std::vector<T>(std::move(v));
  nb::capsule owner(heap, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
  return nb::ndarray<nb::numpy, T>(heap->data(), {heap->size()}, owner);
}

nb::dict simulate(F32 vertices, U32 faces, std::array<double, 3> eye, std::array<double, 3> target,
                  std::array<double, 3> up, double vfov, std::uint32_t width, std::uint32_t height,
                  const nb::dict& config, std::uint32_t max_leaf_size, std::uint32_t sah_bins,
                  nb::object progress) {
  const sim::SimConfig cfg = config_from_dict(config);
  std::vector<fp::bits> verts(vertices.shape(0) * 3);
  std::memcpy(verts.data(), vertices.data(), verts.size() * 4);
  std::vector<std::uint32_t> idx(faces.data(), faces.data() + faces.shape(0) * 3);
  const render::Camera cam(eye, target, up, vfov, width, height);
  bvh::BuildParams bp;
  bp.max_leaf_size = max_leaf_size;
  bp.sah_bins = sah_bins;
  sim::SimResult res;
  bvh::Bvh b;
  double build_s = 0, sim_s = 0;
  {
    nb::gil_scoped_release release;
    const auto t0 = std::chrono::steady_clock::now();
    b = bvh::build(verts, idx, bp);
    const auto t1 = std::chrono::steady_clock::now();
    build_s = std::chrono::duration<double>(t1 - t0).count();
    sim::Progress cb;
    if (!progress.is_none()) {
      cb = [&progress](std::uint64_t done, std::uint64_t total) {
        nb::gil_scoped_acquire acquire;
        progress(done, total);  // a Python exception propagates and aborts the run
      };
    }
    // Ctrl-C: Python only records the signal while C++ runs; run its handler now and then so
    // KeyboardInterrupt (or any handler's exception) ends the run.
    const sim::Interrupt interrupt = [] {
      nb::gil_scoped_acquire acquire;
      if (PyErr_CheckSignals() != 0) throw nb::python_error();
    };
    res = sim::simulate(b, cam, cfg, cb, interrupt);
    sim_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  }
  const std::size_t n = res.hits.size();
  std::vector<std::uint8_t> hit(n);
  std::vector<float> t(n), u(n), v(n);
  std::vector<std::int64_t> tri(n);
  for (std::size_t i = 0; i < n; ++i) {
    const bvh::HitRecord& h = res.hits[i];
    hit[i] = h.hit;
    t[i] = h.hit ? fp::to_float(h.t) : fp::to_float(fp::kPosInf);
    u[i] = h.hit ? fp::to_float(h.u) : 0.0f;
    v[i] = h.hit ? fp::to_float(h.v) : 0.0f;
    tri[i] = h.hit ? std::int64_t(b.tri_id[h.prim]) : -1;
  }
  nb::dict out;
  out["hit"] = to_numpy(std::move(hit));
  out["t"] = to_numpy(std::move(t));
  out["u"] = to_numpy(std::move(u));
  out["v"] = to_numpy(std::move(v));
  out["triangle_id"] = to_numpy(std::move(tri));
  out["cycles"] = res.cycles;
  out["build_seconds"] = build_s;
  out["sim_seconds"] = sim_s;
  out["stats_json"] = res.stats_json;
  out["bvh_nodes"] = b.nodes.size();
  out["bvh_depth"] = b.depth;
  out["iu_latency"] = cfg.iu_latency();
  out["cull_latency"] = cfg.cull_latency();
  out["cache_bits"] = nb::make_tuple(sim::cache_storage_bits(cfg.cache.node), sim::cache_storage_bits(cfg.cache.index),
                                     sim::cache_storage_bits(cfg.cache.vertex));
  return out;
}

nb::dict iu_timing(const nb::dict& config) {
  const sim::SimConfig cfg = config_from_dict(config);
  nb::dict out;
  out["latency"] = cfg.iu_latency();
  out["cull_latency"] = cfg.cull_latency();
  out["test_occupancy"] = cfg.test_occupancy();
  out["cull_occupancy"] = cfg.cull_occupancy();
  out["tu_latency"] = cfg.tu_latency();
  out["dram_latency_cycles"] = cfg.dram_latency_cycles();
  out["dram_bytes_per_cycle"] = double(cfg.dram_millibytes_per_cycle()) / 1000.0;
  out["dram_millibytes_per_cycle"] = cfg.dram_millibytes_per_cycle();
  return out;
}

// The simulator's IU component on a timed request stream: each request (offer cycle, is_cull)
// is offered from its cycle on, in order, and accepted when the unit can accept; returns
// (accept cycle, result cycle) per request. Used to compare with the RTL cycle for cycle.
std::vector<std::pair<std::uint64_t, std::uint64_t>> iu_schedule(const nb::dict& config,
                                                                 const std::vector<std::pair<std::uint64_t, bool>>& reqs) {
  const sim::SimConfig cfg = config_from_dict(config);
  sim::IntersectionUnit iu(cfg);
  std::vector<std::pair<std::uint64_t, std::uint64_t>> out;
  out.reserve(reqs.size());
  std::uint64_t now = 0;
  for (const auto& [offer, cull] : reqs) {
    now = std::max(now, offer);
    while (!iu.can_accept(now)) ++now;
    out.emplace_back(now, cull ? iu.send_cull(now) : iu.send_test(now));
  }
  return out;
}

}  // namespace

void bind_sim(nb::module_& m) {
  m.def("sim_validate", [](const nb::dict& config) { config_from_dict(config); }, nb::arg("config"),
        "Check a flat configuration dict {\"section.key\": value} the way simulate does: ValueError "
        "naming the key for an unknown key, a wrong type, a value out of its range or a broken "
        "cross-key rule.");
  m.def("sim_keys", &run_keys,
        "The simulator's key table (generated from config/trisect.toml): one dict per key with name, "
        "type, default, min, max, choices, pow2, unit, doc.");
  m.def("cfg_iu_pipeline_latency", &cfg::iu_pipeline_latency, nb::arg("fold"), nb::arg("add_stages"),
        nb::arg("mul_stages"), nb::arg("rec_stages"), nb::arg("cmp_stages"),
        "trisect::cfg::iu_pipeline_latency (the generated C++ of the derived quantity).");
  m.def("cfg_tu_latency", &cfg::tu_latency, nb::arg("add_stages"), nb::arg("mul_stages"),
        "trisect::cfg::tu_latency (the generated C++ of the derived quantity).");
  m.def("cfg_tag_count", &cfg::tag_count, nb::arg("tag_bits"),
        "trisect::cfg::tag_count (the generated C++ of the derived quantity).");
  m.def("cfg_probe_min", &cfg::probe_min, nb::arg("cull_min_rays"), nb::arg("tu_latency"),
        "trisect::cfg::probe_min (the generated C++ of the unit's derived quantity).");
  m.def("cfg_culling_built", &cfg::culling_built, nb::arg("iu_cull"), nb::arg("probe_rays"),
        nb::arg("packet_width"), "trisect::cfg::culling_built (the generated C++ of the unit's derived quantity).");
  m.def("sim_iu_schedule", &iu_schedule, nb::arg("config"), nb::arg("requests"),
        "The simulator's intersection unit on a timed stream [(offer_cycle, is_cull)]: "
        "[(accept_cycle, result_cycle)].");
  m.def("sim_rtl_unsupported",
        [](const nb::dict& config) { return sim::rtl_unsupported(config_from_dict(config)); },
        nb::arg("config"),
        "Why the RTL unit (and so the simulator's unit engine, which follows it cycle for cycle) does not "
        "implement this configuration, or '' when it does: such a configuration is simulator only.");
  m.def("sim_timing", &iu_timing, nb::arg("config"),
        "Timing the simulator derives from a configuration dict: IU latency (accept to result "
        "valid) and issue occupancy per test / cull, TU latency, DRAM latency and bytes per cycle.");
  m.def("simulate", &simulate, nb::arg("vertices"), nb::arg("faces"), nb::arg("eye"), nb::arg("target"),
        nb::arg("up"), nb::arg("vfov"), nb::arg("width"), nb::arg("height"), nb::arg("config"),
        nb::arg("max_leaf_size"), nb::arg("sah_bins"), nb::arg("progress") = nb::none(),
        "Cycle-level simulation of one frame of primary rays (see trisect.sim). Returns a dict: hit, t, u, "
        "v, triangle_id (numpy, row-major), cycles, stats_json, bvh_nodes, bvh_depth, iu_latency, "
        "cull_latency, cache_bits (node, index, vertex).");
}
