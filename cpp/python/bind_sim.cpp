// Python binding of the cycle-level simulator: trisect._core.simulate(...).
//
// The configuration arrives as a flat dict {"sim.threads": 32, "cache.node.size_bytes": ...}
// already overlaid and checked by trisect.sim; every key is applied to SimConfig::defaults()
// here and an unknown key or a wrong type is a ValueError, so C++ never runs with a value it
// did not understand.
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
#include "sim/units.hpp"

namespace nb = nanobind;
using namespace trisect;

namespace {

using F32 = nb::ndarray<const float, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using U32 = nb::ndarray<const std::uint32_t, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;

std::uint32_t as_u32(const std::string& key, nb::handle v) {
  if (nb::isinstance<nb::bool_>(v) || !nb::isinstance<nb::int_>(v)) throw std::invalid_argument("sim config: " + key + " must be an integer");
  const long long x = nb::cast<long long>(v);
  if (x < 0 || x > 0xffffffffll) throw std::invalid_argument("sim config: " + key + " must be a non-negative integer, got " + std::to_string(x));
  return std::uint32_t(x);
}

double as_real(const std::string& key, nb::handle v) {
  if (nb::isinstance<nb::bool_>(v) || !(nb::isinstance<nb::int_>(v) || nb::isinstance<nb::float_>(v)))
    throw std::invalid_argument("sim config: " + key + " must be a number");
  return nb::cast<double>(v);
}

bool as_bool(const std::string& key, nb::handle v) {
  if (!nb::isinstance<nb::bool_>(v)) throw std::invalid_argument("sim config: " + key + " must be true or false");
  return nb::cast<bool>(v);
}

void apply_cache(sim::CacheConfig& c, const std::string& key, const std::string& field, nb::handle v) {
  if (field == "size_bytes") c.size_bytes = as_u32(key, v);
  else if (field == "line_bytes") c.line_bytes = as_u32(key, v);
  else if (field == "ways") c.ways = as_u32(key, v);
  else if (field == "banks") c.banks = as_u32(key, v);
  else if (field == "hit_latency") c.hit_latency = as_u32(key, v);
  else if (field == "mshrs") c.mshrs = as_u32(key, v);
  else if (field == "replacement") {
    if (!nb::isinstance<nb::str>(v)) throw std::invalid_argument("sim config: " + key + " must be a string");
    c.replacement = sim::parse_replacement(nb::cast<std::string>(v));
  } else {
    throw std::invalid_argument("sim config: unknown key " + key);
  }
}

sim::SimConfig config_from_dict(const nb::dict& d) {
  sim::SimConfig c = sim::SimConfig::defaults();
  for (auto [k, v] : d) {
    const std::string key = nb::cast<std::string>(k);
    if (key == "sim.threads") c.threads = as_u32(key, v);
    else if (key == "sim.packet_width") c.packet_width = as_u32(key, v);
    else if (key == "sim.cull_min_rays") c.cull_min_rays = as_u32(key, v);
    else if (key == "sim.units") c.units = as_u32(key, v);
    else if (key == "sim.stack_entries") c.stack_entries = as_u32(key, v);
    else if (key == "sim.traversal_units") c.traversal_units = as_u32(key, v);
    else if (key == "sim.leaf_overlap") c.leaf_overlap = as_bool(key, v);
    else if (key == "sim.clock_mhz") c.clock_mhz = as_real(key, v);
    else if (key == "iu.fold") c.fold = as_u32(key, v);
    else if (key == "iu.cull") c.cull = as_bool(key, v);
    else if (key == "iu.add_stages") c.add_stages = as_u32(key, v);
    else if (key == "iu.mul_stages") c.mul_stages = as_u32(key, v);
    else if (key == "iu.rec_stages") c.rec_stages = as_u32(key, v);
    else if (key == "iu.cmp_stages") c.cmp_stages = as_u32(key, v);
    else if (key == "iu.tag_bits") c.tag_bits = as_u32(key, v);
    else if (key == "traversal.latency") c.tu_latency = as_u32(key, v);
    else if (key == "traversal.stack_depth") c.stack_depth = as_u32(key, v);
    else if (key == "render.tile") c.tile = as_u32(key, v);
    else if (key == "dram.latency_ns") c.dram_latency_ns = as_real(key, v);
    else if (key == "dram.bandwidth_gbps") c.dram_bandwidth_gbps = as_real(key, v);
    else if (key.rfind("cache.node.", 0) == 0) apply_cache(c.node, key, key.substr(11), v);
    else if (key.rfind("cache.index.", 0) == 0) apply_cache(c.index, key, key.substr(12), v);
    else if (key.rfind("cache.vertex.", 0) == 0) apply_cache(c.vertex, key, key.substr(13), v);
    else throw std::invalid_argument("sim config: unknown key " + key);
  }
  c.validate();
  return c;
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
    res = sim::simulate(b, cam, cfg, cb);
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
  out["cache_bits"] = nb::make_tuple(cfg.node.storage_bits(), cfg.index.storage_bits(), cfg.vertex.storage_bits());
  return out;
}

nb::dict iu_timing(const nb::dict& config) {
  const sim::SimConfig cfg = config_from_dict(config);
  nb::dict out;
  out["latency"] = cfg.iu_latency();
  out["cull_latency"] = cfg.cull_latency();
  out["test_occupancy"] = cfg.test_occupancy();
  out["cull_occupancy"] = cfg.cull_occupancy();
  out["tu_latency"] = cfg.tu_latency;
  out["dram_latency_cycles"] = cfg.dram_latency_cycles();
  out["dram_bytes_per_cycle"] = double(cfg.dram_millibytes_per_cycle()) / 1000.0;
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
  m.def("sim_iu_schedule", &iu_schedule, nb::arg("config"), nb::arg("requests"),
        "The simulator's intersection unit on a timed stream [(offer_cycle, is_cull)]: "
        "[(accept_cycle, result_cycle)].");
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
