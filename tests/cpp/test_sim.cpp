// Cycle-level simulator: same per-ray results as the functional renderer (bit for bit) on
// generated meshes under many configurations, and the timing-model validations of issue 4 §7
// (IU throughput 1/Fold, DRAM cap, hand-computed cache hit/miss counts, hand-computed cycle
// count of one thread on a known path). Seeds are printed.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "bvh/bvh.hpp"
#include "render/camera.hpp"
#include "render/render.hpp"
#include "sim/cache.hpp"
#include "sim/config.hpp"
#include "sim/dram.hpp"
#include "sim/sim.hpp"
#include "sim/units.hpp"
#include "trisect_config.hpp"

#include "test_mesh.hpp"

using namespace trisect;
using test_util::Mesh;
using fp::bits;

namespace {

// A terrain (height field) with random blocks on it: depth, occlusion, shared vertices. The
// seed is printed.
Mesh scene_mesh(std::uint32_t seed, int n) {
  std::printf("scene_mesh seed=%u\n", seed);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> h(0.0f, 0.3f), pos(-4.0f, 4.0f), sz(0.2f, 0.8f);
  Mesh m;
  const std::uint32_t base = 0;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.add_vertex(-5.0f + 10.0f * i / n, h(rng), -5.0f + 10.0f * j / n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const std::uint32_t a = base + j * (n + 1) + i, b = a + 1, c = a + (n + 1), d = c + 1;
      m.add_tri(a, c, b);
      m.add_tri(b, c, d);
    }
  for (int k = 0; k < 40; ++k) {
    const float x = pos(rng), z = pos(rng), s = sz(rng), y1 = 0.3f + 2.0f * s;
    std::uint32_t q[8];
    for (int c = 0; c < 8; ++c) q[c] = m.add_vertex(x + ((c & 1) ? s : -s), (c & 2) ? y1 : 0.0f, z + ((c & 4) ? s : -s));
    const int faces[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
    for (const auto& fc : faces) {
      m.add_tri(q[fc[0]], q[fc[1]], q[fc[2]]);
      m.add_tri(q[fc[0]], q[fc[2]], q[fc[3]]);
    }
  }
  return m;
}

render::Camera scene_camera(std::uint32_t w, std::uint32_t h) {
  return render::Camera({0.0, 3.0, -9.0}, {0.0, 0.5, 0.0}, {0.0, 1.0, 0.0}, 50.0, w, h);
}

// The generated scene of `seed` (an n x n terrain) as a BVH, seen by a w x h camera.
struct Scene {
  bvh::Bvh b;
  render::Camera cam;
  Scene(std::uint32_t seed, int n, std::uint32_t w, std::uint32_t h) : b(build(scene_mesh(seed, n))), cam(scene_camera(w, h)) {}
  static bvh::Bvh build(const Mesh& m) { return bvh::build(m.v, m.f); }
  render::Frame reference() const { return render::render_frame(b, cam); }
};

void expect_same(const render::Frame& ref, const sim::SimResult& s, const bvh::Bvh& b, const std::string& what) {
  ASSERT_EQ(s.hits.size(), ref.hit.size());
  std::size_t bad = 0, hits = 0;
  for (std::size_t i = 0; i < s.hits.size(); ++i) {
    const bvh::HitRecord& h = s.hits[i];
    hits += h.hit;
    bool same = bool(ref.hit[i]) == h.hit;
    if (same && h.hit)
      same = ref.t[i] == h.t && ref.u[i] == h.u && ref.v[i] == h.v && ref.tri_id[i] == std::int64_t(b.tri_id[h.prim]);
    if (!same && ++bad <= 3)
      ADD_FAILURE() << what << ": pixel " << i << " differs (ref hit " << int(ref.hit[i]) << ", sim hit " << h.hit << ")";
  }
  EXPECT_EQ(bad, 0u) << what;
  EXPECT_GT(hits, s.hits.size() / 4) << what << ": the scene should cover the image";
}

sim::SimConfig small_config() {
  sim::SimConfig c = sim::SimConfig::defaults();
  return c;
}

}  // namespace

TEST(SimEquivalence, GeneratedSceneManyConfigs) {
  const Scene sc(20261214, 40, 67, 45);  // not a multiple of the tile: edge packets
  const render::Frame ref = sc.reference();
  struct Variant {
    const char* name;
    std::uint32_t threads, packet, fold, units;
    bool cull;
  };
  const Variant variants[] = {
      {"default", 32, 1, 2, 1, true}, {"1 thread", 1, 1, 2, 1, true},  {"fold 1", 8, 1, 1, 1, true},
      {"packet 2", 16, 2, 2, 1, true}, {"packet 4", 8, 4, 2, 1, true}, {"packet 8 no cull", 4, 8, 1, 1, false},
      {"packet 8", 4, 8, 2, 1, true},  {"3 units", 16, 2, 2, 3, true},
  };
  for (const Variant& v : variants) {
    sim::SimConfig c = small_config();
    c.sim.threads = v.threads;
    c.sim.packet_width = v.packet;
    c.iu.fold = v.fold;
    c.sim.units = v.units;
    c.iu.cull = v.cull;
    c.cache.node.size_bytes = 512;  // small caches: many misses, merges and evictions
    c.cache.vertex.replacement = sim::Replacement::kRandom;
    const sim::SimResult s = sim::simulate(sc.b, sc.cam, c);
    expect_same(ref, s, sc.b, v.name);
    EXPECT_GT(s.cycles, 0u);
  }
}

TEST(SimEquivalence, CullingHappensAndIsExact) {
  const Scene sc(7, 30, 64, 48);
  sim::SimConfig c = sim::SimConfig::defaults();
  c.sim.packet_width = 4;
  c.sim.cull_min_rays = 1;
  const sim::SimResult s = sim::simulate(sc.b, sc.cam, c);
  expect_same(sc.reference(), s, sc.b, "packet 4, cull always");
  EXPECT_NE(s.stats_json.find("\"iu.culls\": "), std::string::npos);
  EXPECT_EQ(s.stats_json.find("\"iu.culls\": 0,"), std::string::npos) << "culling never ran";
  EXPECT_EQ(s.stats_json.find("\"sched.culled_children\": 0,"), std::string::npos) << "culling never culled";
}

TEST(SimEquivalence, ShortStackSpillsAndRefills) {
  const Scene sc(11, 30, 48, 40);
  const render::Frame ref = sc.reference();
  for (std::uint32_t entries : {1u, 2u}) {
    for (std::uint32_t packet : {1u, 2u}) {
      sim::SimConfig c = sim::SimConfig::defaults();
      c.sim.stack_entries = entries;
      c.sim.packet_width = packet;
      const sim::SimResult s = sim::simulate(sc.b, sc.cam, c);
      expect_same(ref, s, sc.b, "stack_entries " + std::to_string(entries));
      EXPECT_EQ(s.stats_json.find("\"sched.stack_spills\": 0,"), std::string::npos) << "no spill";
      EXPECT_EQ(s.stats_json.find("\"sched.stack_refills\": 0,"), std::string::npos) << "no refill";
    }
  }
}

TEST(SimEquivalence, LeafOverlapSameResults) {
  const Scene sc(13, 30, 56, 40);
  const render::Frame ref = sc.reference();
  for (std::uint32_t packet : {1u, 2u, 4u}) {
    sim::SimConfig c = sim::SimConfig::defaults();
    c.sim.leaf_overlap = true;
    c.sim.packet_width = packet;
    c.sim.cull_min_rays = 9;
    c.sim.stack_entries = 2;
    expect_same(ref, sim::simulate(sc.b, sc.cam, c), sc.b, "leaf overlap, packet " + std::to_string(packet));
  }
}

TEST(SimEquivalence, Deterministic) {
  const Scene sc(3, 20, 40, 32);
  sim::SimConfig c = sim::SimConfig::defaults();
  c.sim.packet_width = 2;
  c.cache.vertex.replacement = sim::Replacement::kRandom;
  const sim::SimResult a = sim::simulate(sc.b, sc.cam, c), d = sim::simulate(sc.b, sc.cam, c);
  EXPECT_EQ(a.cycles, d.cycles);
  EXPECT_EQ(a.stats_json, d.stats_json);
}

// ---- timing model validation -----------------------------------------------------------

// An LRU cache configuration for the hand-computed cache tests.
static sim::CacheConfig lru_cache(std::uint32_t size, std::uint32_t line, std::uint32_t ways, std::uint32_t banks,
                                  std::uint32_t hit_latency, std::uint32_t mshrs) {
  sim::CacheConfig cc;
  cc.size_bytes = size;
  cc.line_bytes = line;
  cc.ways = ways;
  cc.banks = banks;
  cc.replacement = sim::Replacement::kLru;
  cc.hit_latency = hit_latency;
  cc.mshrs = mshrs;
  return cc;
}

TEST(SimTiming, IntersectionUnitThroughputIsOneOverFold) {
  for (std::uint32_t fold : {1u, 2u}) {
    sim::SimConfig c = sim::SimConfig::defaults();
    c.iu.fold = fold;
    sim::IntersectionUnit iu(c);
    // Offer a test every cycle for 1000 cycles: exactly 1000 / Fold are accepted, results
    // come out exactly iu_latency() cycles after their issue.
    std::uint64_t accepted = 0, last_ready = 0;
    for (std::uint64_t now = 0; now < 1000; ++now) {
      if (iu.can_accept(now)) {
        const std::uint64_t ready = iu.send_test(now);
        EXPECT_EQ(ready, now + c.iu_latency());
        if (accepted > 0) {
          EXPECT_EQ(ready - last_ready, fold);
        }
        last_ready = ready;
        ++accepted;
      }
    }
    EXPECT_EQ(accepted, 1000u / fold) << "fold " << fold;
    EXPECT_EQ(iu.busy_cycles, 1000u);
    // Culling requests share the issue port at the same rate, interleaved with tests.
    sim::IntersectionUnit iu2(c);
    std::uint64_t reqs = 0;
    for (std::uint64_t now = 0; now < 100; ++now)
      if (iu2.can_accept(now)) {
        const std::uint64_t r = (now % 3 == 0) ? iu2.send_cull(now) : iu2.send_test(now);
        EXPECT_EQ(r, now + c.iu_latency());
        ++reqs;
      }
    EXPECT_EQ(reqs, 100u / fold);
  }
}

TEST(SimTiming, TraversalUnitStepsPerCycle) {
  for (std::uint32_t width : {1u, 2u}) {
    sim::TraversalUnit tu(8, width);
    std::uint64_t issued = 0;
    for (std::uint64_t now = 0; now < 100; ++now)
      while (tu.can_accept(now)) {
        EXPECT_EQ(tu.send(now), now + 8);
        ++issued;
      }
    EXPECT_EQ(issued, 100u * width);
  }
}

TEST(SimTiming, IuLatencyIsSumOfStages) {
  sim::SimConfig c = sim::SimConfig::defaults();
  c.iu.add_stages = 2;
  c.iu.mul_stages = 3;
  c.iu.rec_stages = 4;
  c.iu.cmp_stages = 1;
  c.iu.fold = 2;
  // pre 2 + cross (3 + 2) + dot (3 + 2 + 2) + rec 4 + mul 3 + add 2 + cmp 1 = 24, + 1 FIFO
  EXPECT_EQ(c.iu_latency(), 25u);
  EXPECT_EQ(c.cull_latency(), 25u);
  // Fold 2 with a combinational REC still waits one cycle for phase B.
  c.iu.rec_stages = 0;
  EXPECT_EQ(c.iu_latency(), 22u);
  c.iu.fold = 1;
  EXPECT_EQ(c.iu_latency(), 21u);
}

TEST(SimTiming, DramCapNeverExceeded) {
  const std::uint32_t seed = 99;
  std::printf("seed %u\n", seed);
  std::mt19937 rng(seed);
  for (std::uint64_t cap : {1000ull, 2500ull, 8000ull, 64000ull, 333ull}) {
    sim::Dram d(17, cap);
    d.enable_trace();
    std::uniform_int_distribution<int> gap(0, 6), sz(1, 4);
    std::uint64_t now = 0, bytes = 0, last = 0;
    for (int i = 0; i < 3000; ++i) {
      now += gap(rng);
      const std::uint32_t b = 16u * sz(rng);
      const std::uint64_t ready = d.read(now, b);
      EXPECT_GE(ready, now + 17 + 1);
      EXPECT_GE(ready, last);  // in-order service
      last = ready;
      bytes += b;
    }
    EXPECT_EQ(d.bytes(), bytes);
    std::uint64_t total = 0;
    for (std::uint64_t mb : d.trace_millibytes()) {
      EXPECT_LE(mb, cap);
      total += mb;
    }
    EXPECT_EQ(total, bytes * 1000);
  }
}

TEST(SimTiming, DramBackToBackHandComputed) {
  // 8 bytes/cycle, latency 10: a 64-byte read at 0 moves in cycles 10..17, ready at 18; a
  // second one issued at 1 queues behind it: cycles 18..25, ready at 26.
  sim::Dram d(10, 8000);
  EXPECT_EQ(d.read(0, 64), 18u);
  EXPECT_EQ(d.read(1, 64), 26u);
  // Issued long after: no queueing.
  EXPECT_EQ(d.read(100, 4), 111u);
  // Shares cycle 110's leftover? No: starts at 110*8 bytes >= previous end; 4 bytes in 110.
  EXPECT_EQ(d.bytes(), 132u);
}

TEST(SimTiming, CacheHitMissCountsHandComputed) {
  // 4 sets x 2 ways x 32-byte lines = 256 bytes, LRU, 1 bank. Lines a, b, c map to set 0
  // (line numbers 0, 4, 8). Pattern (one access per cycle, each after the previous fill):
  // a b a c b a  ->  miss miss hit miss(evicts b, LRU) miss(evicts a) miss(evicts c)
  sim::CacheConfig cc = lru_cache(256, 32, 2, 1, 1, 4);
  {
    sim::Dram d(5, 32000);  // 32 B/cycle: a line in one cycle, ready 6 cycles after issue
    sim::Cache c(cc, d);
    const std::uint64_t a = 0, b = 4 * 32, cl = 8 * 32;
    std::uint64_t now = 0;
    using O = sim::Cache::Outcome;
    const std::pair<std::uint64_t, O> seq[] = {{a, O::kMiss}, {b, O::kMiss}, {a, O::kHit},
                                               {cl, O::kMiss}, {b, O::kMiss}, {a, O::kMiss}};
    for (const auto& [addr, want] : seq) {
      const auto r = c.access(now, addr);
      EXPECT_EQ(int(r.outcome), int(want)) << "at cycle " << now;
      if (want == O::kMiss) {
        EXPECT_EQ(r.ready, now + 6);
      }
      if (want == O::kHit) {
        EXPECT_EQ(r.ready, now + 1);
      }
      now = r.ready + 1;
    }
    EXPECT_EQ(c.hits, 1u);
    EXPECT_EQ(c.misses, 5u);
    EXPECT_EQ(d.bytes(), 5u * 32);
  }
  {
    // FIFO on the same pattern: a b a(hit) c(evicts a, first in) b(hit) a(miss, evicts b).
    cc.replacement = sim::Replacement::kFifo;
    sim::Dram d(5, 32000);
    sim::Cache c(cc, d);
    std::uint64_t now = 0;
    for (std::uint64_t addr : {0ull, 128ull, 0ull, 256ull, 128ull, 0ull}) now = c.access(now, addr).ready + 1;
    EXPECT_EQ(c.hits, 2u);
    EXPECT_EQ(c.misses, 4u);
  }
  {
    // Streaming 1 KiB twice through the 256-byte cache: every access misses (capacity).
    cc.replacement = sim::Replacement::kLru;
    sim::Dram d(5, 32000);
    sim::Cache c(cc, d);
    std::uint64_t now = 0;
    for (int rep = 0; rep < 2; ++rep)
      for (std::uint64_t addr = 0; addr < 1024; addr += 32) now = c.access(now, addr).ready + 1;
    EXPECT_EQ(c.misses, 64u);
    EXPECT_EQ(c.hits, 0u);
    // A working set of 256 bytes accessed 3 times: 8 cold misses, then 16 hits.
    sim::Cache c2(cc, d);
    for (int rep = 0; rep < 3; ++rep)
      for (std::uint64_t addr = 0; addr < 256; addr += 32) now = c2.access(now, addr).ready + 1;
    EXPECT_EQ(c2.misses, 8u);
    EXPECT_EQ(c2.hits, 16u);
  }
}

// c.access(now, addr) has outcome `want` and, when `ready` is given, that ready cycle.
static void expect_access(sim::Cache& c, std::uint64_t now, std::uint64_t addr, sim::Cache::Outcome want,
                          std::uint64_t ready = 0) {
  const sim::Cache::Access r = c.access(now, addr);
  EXPECT_EQ(int(r.outcome), int(want)) << "cycle " << now << ", address " << addr;
  if (ready != 0) {
    EXPECT_EQ(r.ready, ready) << "cycle " << now << ", address " << addr;
  }
}

TEST(SimTiming, CacheMergesBanksAndMshrs) {
  sim::Dram d(10, 32000);
  sim::Cache c(lru_cache(1024, 32, 4, 2, 2, 2), d);
  using O = sim::Cache::Outcome;
  // Cycle 0: line 0 (bank 0) misses, ready 11; line 2 (bank 0 again) conflicts; line 1
  // (bank 1) misses, queued behind on the bus: ready 12.
  expect_access(c, 0, 0, O::kMiss, 11);
  expect_access(c, 0, 64, O::kBankConflict);
  expect_access(c, 0, 32, O::kMiss, 12);
  // Cycle 1: line 0 again merges with its pending fill; line 3 (bank 1) finds both MSHRs busy.
  expect_access(c, 1, 0, O::kMerged, 11);
  expect_access(c, 1, 96, O::kMshrFull);
  // Cycle 11: line 0 arrives and is written into bank 0, whose single port then has no room
  // for a read; bank 1 is free, and an MSHR is free again for line 3.
  expect_access(c, 11, 0, O::kBankConflict);
  expect_access(c, 11, 96, O::kMiss);
  // Cycle 12: line 0 hits with latency 2; line 1 arrives and takes bank 1.
  expect_access(c, 12, 0, O::kHit, 14);
  expect_access(c, 12, 32, O::kBankConflict);
  EXPECT_EQ(c.misses, 3u);
  EXPECT_EQ(c.merged, 1u);
  EXPECT_EQ(c.hits, 1u);
  EXPECT_EQ(c.bank_conflicts, 3u);
  EXPECT_EQ(c.fill_conflicts, 2u);
  EXPECT_EQ(c.mshr_stalls, 1u);
}

TEST(SimTiming, CacheFillWritesShareTheBankPort) {
  // One bank: each arriving line takes the port in exactly its arrival cycle; a read of
  // another (resident) line conflicts then and only then.
  sim::Dram d(10, 32000);
  sim::Cache c(lru_cache(1024, 32, 4, 1, 1, 4), d);
  using O = sim::Cache::Outcome;
  expect_access(c, 0, 64, O::kMiss);  // line 2, resident from cycle 11
  // Lines 0 and 1 arrive in cycles 31 and 32.
  expect_access(c, 20, 0, O::kMiss, 31);
  expect_access(c, 21, 32, O::kMiss, 32);
  for (std::uint64_t t = 22; t < 35; ++t) expect_access(c, t, 64, t == 31 || t == 32 ? O::kBankConflict : O::kHit);
  EXPECT_EQ(c.fill_conflicts, 2u);
}

TEST(SimTiming, SingleRayPathFollowsItsMemoryRoundTrips) {
  // Two triangles far apart on x; the BVH is a root with two leaves (max_leaf_size 1). The
  // ray hits the left triangle only, so its path is: root node step -> left leaf (the right
  // child's box is missed) -> stack empty.
  Mesh m;
  m.add_tri(m.add_vertex(-3, -1, 5), m.add_vertex(-1, -1, 5), m.add_vertex(-2, 1, 5));
  m.add_tri(m.add_vertex(1, -1, 5), m.add_vertex(3, -1, 5), m.add_vertex(2, 1, 5));
  bvh::BuildParams bp;
  bp.max_leaf_size = 1;
  const bvh::Bvh b = bvh::build(m.v, m.f, bp);
  ASSERT_EQ(b.nodes.size(), 1u);
  model::Ray ray;
  ray.o = {fp::from_float(-2.0f), fp::from_float(0.0f), fp::from_float(0.0f)};
  ray.d = {0u, 0u, fp::kOne};
  ray.tmin = 0u;
  ray.tmax = fp::kPosInf;
  sim::SimConfig c = sim::SimConfig::defaults();
  c.sim.threads = 1;
  c.sim.packet_width = 1;
  c.sim.clock_mhz = 100.0;
  c.dram.latency_ns = 100.0;      // 10 cycles
  c.dram.bandwidth_gbps = 3.2;    // 32 bytes per cycle
  c.cache.node.line_bytes = 64;
  c.cache.index.line_bytes = 32;
  c.cache.vertex.line_bytes = 32;
  c.cache.node.hit_latency = c.cache.index.hit_latency = c.cache.vertex.hit_latency = 1;
  c.cache.vertex.banks = 1;
  const sim::SimResult s = sim::simulate_rays(b, {ray}, 1, 1, c);
  ASSERT_TRUE(s.hits[0].hit);
  // The timing is the RTL's (cpp/sim/unit.cpp follows rtl/trisect_rtu.sv cycle for cycle;
  // tests/test_sim_rtl.py compares whole frames with the Verilator unit). The path's dependent
  // memory round trips: the root node's line, the leaf's index line, its two vertex lines and
  // the result record's write response that ends the frame. With one MSHR in the vertex cache
  // the second vertex line waits for the first (five round trips); with two they are requested
  // back to back (four). So every extra cycle of DRAM latency adds exactly five or four cycles.
  for (const auto& [mshrs, trips] : {std::pair{1u, 5u}, std::pair{2u, 4u}}) {
    sim::SimConfig fast = c, slow = c;
    fast.cache.vertex.mshrs = slow.cache.vertex.mshrs = mshrs;
    slow.dram.latency_ns = 200.0;   // 20 cycles
    const sim::SimResult f = sim::simulate_rays(b, {ray}, 1, 1, fast);
    const sim::SimResult s2 = sim::simulate_rays(b, {ray}, 1, 1, slow);
    ASSERT_TRUE(f.hits[0].hit);
    ASSERT_TRUE(s2.hits[0].hit);
    EXPECT_EQ(s2.cycles - f.cycles, trips * 10u) << mshrs << " MSHRs\n" << f.stats_json << s2.stats_json;
  }
  // and the one TU step and the one IU test lie on the path: deeper pipelines add their
  // latency once each.
  sim::SimConfig deep = c;
  deep.iu.add_stages = c.iu.add_stages + 1;
  const sim::SimResult s3 = sim::simulate_rays(b, {ray}, 1, 1, deep);
  const std::uint64_t extra = (deep.tu_latency() - c.tu_latency()) + (deep.iu_latency() - c.iu_latency());
  EXPECT_GE(s3.cycles - s.cycles, extra) << s3.stats_json;
  EXPECT_EQ(s.cycles, sim::simulate_rays(b, {ray}, 1, 1, c).cycles);  // deterministic
}

// ---- configuration: the one validator ---------------------------------------------------

namespace {

// set(key, v) must throw one line naming the key and containing `what`.
void expect_rejected(const std::string& key, const sim::RawValue& v, const std::string& what) {
  sim::SimConfig c;
  try {
    c.set(key, v);
    ADD_FAILURE() << key << ": accepted a bad value (expected '" << what << "')";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(key), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << key << ": " << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
}

void expect_accepted(const std::string& key, const sim::RawValue& v) {
  sim::SimConfig c;
  EXPECT_NO_THROW(c.set(key, v)) << key;
}

void expect_invalid(const sim::SimConfig& c, const std::string& what) {
  try {
    c.validate();
    ADD_FAILURE() << "validate() accepted a configuration breaking: " << what;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(SimConfig, DefaultsValidate) { EXPECT_NO_THROW(sim::SimConfig::defaults().validate()); }

// Every key of the generated table: each bound, each wrong type, huge and non-finite values.
TEST(SimConfig, EveryKeyRangeEnforced) {
  using R = sim::RawValue;
  for (const cfg::RunKey& k : cfg::kRunKeys) {
    const std::string key = k.name;
    SCOPED_TRACE(key);
    switch (k.type) {
      case cfg::KeyType::kInt:
        if (!k.values.empty()) {
          for (std::int64_t v : k.values) expect_accepted(key, R::integer(v));
          const std::int64_t above = *std::max_element(k.values.begin(), k.values.end()) + 1;
          expect_rejected(key, R::integer(above), "is not one of");
        } else {
          expect_accepted(key, R::integer(k.imin));
          expect_accepted(key, R::integer(k.imax));
          expect_rejected(key, R::integer(k.imax + 1), "out of range");
          expect_rejected(key, R::integer(k.imin - 1), k.imin == 0 ? "must not be negative" : "out of range");
          expect_rejected(key, R::integer(4294967295), "out of range");
          expect_rejected(key, R::integer(-4294967296), "must not be negative");
          if (k.pow2) {
            std::int64_t odd = k.imin + 1;
            while (std::has_single_bit(std::uint64_t(odd))) ++odd;
            if (odd <= k.imax) expect_rejected(key, R::integer(odd), "power of two");
          }
        }
        expect_rejected(key, R::big_integer("100000000000000000000000"), "out of range");
        expect_rejected(key, R::real(1.5), "must be int");
        expect_rejected(key, R::real(2.0), "must be int");
        expect_rejected(key, R::boolean(true), "must be int");
        expect_rejected(key, R::string("8"), "must be int");
        break;
      case cfg::KeyType::kReal:
        expect_accepted(key, R::real(k.rmin));
        expect_accepted(key, R::real(k.rmax));
        expect_rejected(key, R::real(k.rmax * 2 + 1), "out of range");
        expect_rejected(key, R::real(1e300), "out of range");
        expect_rejected(key, R::real(k.rmin - 0.5 - std::fabs(k.rmin)),
                        k.rmin >= 0 ? "must not be negative" : "out of range");
        expect_rejected(key, R::real(std::nan("")), "not a finite number");
        expect_rejected(key, R::real(INFINITY), "not a finite number");
        expect_rejected(key, R::real(-INFINITY), "not a finite number");
        expect_rejected(key, R::big_integer("100000000000000000000000"), "out of range");
        expect_rejected(key, R::boolean(false), "must be float");
        expect_rejected(key, R::string("1.0"), "must be float");
        break;
      case cfg::KeyType::kBool:
        expect_accepted(key, R::boolean(true));
        expect_rejected(key, R::integer(1), "must be bool");
        expect_rejected(key, R::string("true"), "must be bool");
        break;
      case cfg::KeyType::kChoice:
        for (const char* n : k.names) expect_accepted(key, R::string(n));
        expect_rejected(key, R::string("plru"), "is not one of");
        expect_rejected(key, R::integer(0), "must be str");
        break;
    }
    expect_rejected(key, R::other("[1, 2] (list)"), "must be");
  }
}

// The same ranges hold for a configuration built field by field in C++.
TEST(SimConfig, ValidateChecksEveryKeyRange) {
  for (const cfg::RunKey& k : cfg::kRunKeys) {
    sim::SimConfig c;
    cfg::KeyValue v = k.get(c);
    if (k.type == cfg::KeyType::kInt) v.i = k.values.empty() ? k.imax + 1 : 0;
    else if (k.type == cfg::KeyType::kReal) v.r = k.rmax * 2 + 1;
    else if (k.type == cfg::KeyType::kChoice) v.i = std::int64_t(k.names.size());
    else continue;  // every bool is valid
    k.set(c, v);
    expect_invalid(c, k.name);
  }
}

// The values the issue reported overflowing into the timing: rejected, the range named.
TEST(SimConfig, OverflowingValuesRejected) {
  expect_rejected("dram.latency_ns", sim::RawValue::real(1e300), "allowed: 0..1000000 ns");
  expect_rejected("iu.add_stages", sim::RawValue::integer(4294967295), "allowed: 0..8 cycles");
  expect_rejected("iu.tag_bits", sim::RawValue::integer(40), "allowed: 1..16 bits");
}

TEST(SimConfig, UnknownKeysNamed) {
  expect_rejected("sim.nope", sim::RawValue::integer(1), "unknown key 'sim.nope' (known keys of [sim]: threads,");
  expect_rejected("cash.node.size_bytes", sim::RawValue::integer(1), "unknown section [cash.node]");
  expect_rejected("traversal.latency", sim::RawValue::integer(9), "unknown key 'traversal.latency'");
}

TEST(SimConfig, CrossKeyRules) {
  struct Case {
    const char* what;
    void (*mutate)(sim::SimConfig&);
  };
  const Case cases[] = {
      {"2^iu.tag_bits = 64 thread tags", [](sim::SimConfig& c) { c.sim.threads = 65; }},
      {"2^iu.tag_bits = 2 thread tags", [](sim::SimConfig& c) { c.iu.tag_bits = 1; c.sim.threads = 3; }},
      {"must divide render.tile", [](sim::SimConfig& c) { c.render.tile = 6; c.sim.packet_width = 4; }},
      {"must be >= bvh.max_depth", [](sim::SimConfig& c) { c.traversal.stack_depth = cfg::kBvhMaxDepth - 1; }},
      {"must not exceed traversal.stack_depth",
       [](sim::SimConfig& c) { c.traversal.stack_depth = 64; c.sim.stack_entries = 65; }},
      {"at least one set", [](sim::SimConfig& c) { c.cache.node.size_bytes = 256; c.cache.node.ways = 8; }},
      {"must not exceed the 4 lines",
       [](sim::SimConfig& c) { c.cache.vertex.size_bytes = 128; c.cache.vertex.ways = 1; c.cache.vertex.banks = 8; }},
      {"below 0.001 bytes per cycle",
       [](sim::SimConfig& c) { c.dram.bandwidth_gbps = 0.001; c.sim.clock_mhz = 10000.0; }},
  };
  for (const Case& k : cases) {
    sim::SimConfig c;
    k.mutate(c);
    expect_invalid(c, k.what);
  }
  // Edges that are allowed.
  sim::SimConfig c;
  c.iu.tag_bits = 1;
  c.sim.threads = 2;
  EXPECT_NO_THROW(c.validate());
  c = {};
  c.traversal.stack_depth = cfg::kBvhMaxDepth;
  c.sim.stack_entries = cfg::kBvhMaxDepth;
  EXPECT_NO_THROW(c.validate());
}

TEST(SimConfig, DerivedQuantities) {
  // The generated constexpr functions, hand-summed (the Python test compares them with the
  // generated Python, the RTL harness measures the SV one).
  static_assert(cfg::iu_pipeline_latency(2, 2, 2, 3, 0) + 1 == 20);
  static_assert(cfg::tu_latency(2, 2) == 9 && cfg::kTraversalLatency == cfg::tu_latency(cfg::kIuAddStages, cfg::kIuMulStages));
  static_assert(cfg::tag_count(6) == 64 && cfg::kIuTags == cfg::tag_count(cfg::kIuTagBits));
  sim::SimConfig c;
  c.iu.add_stages = 1;
  c.iu.mul_stages = 3;
  EXPECT_EQ(c.tu_latency(), 1u + 6u + 3u);
}

TEST(SimConfig, SimulateRejectsBadInput) {
  Mesh m;
  m.add_tri(m.add_vertex(0, 0, 1), m.add_vertex(1, 0, 1), m.add_vertex(0, 1, 1));
  m.add_tri(m.add_vertex(0, 0, 2), m.add_vertex(1, 0, 2), m.add_vertex(0, 1, 2));
  const bvh::Bvh b = bvh::build(m.v, m.f);
  const render::Camera cam({0.2, 0.2, 0.0}, {0.2, 0.2, 1.0}, {0.0, 1.0, 0.0}, 40.0, 4, 4);
  sim::SimConfig c = sim::SimConfig::defaults();
  c.dram.bandwidth_gbps = 0.0;
  EXPECT_THROW(sim::simulate(b, cam, c), std::invalid_argument);
  c = sim::SimConfig::defaults();
  c.traversal.stack_depth = 0;
  EXPECT_THROW(sim::simulate(b, cam, c), std::invalid_argument);
  c = sim::SimConfig::defaults();
  EXPECT_THROW(sim::simulate_rays(b, std::vector<model::Ray>(3), 2, 2, c), std::invalid_argument);
}

// The interrupt hook runs every kInterruptPeriodMs however few rays finish, and an exception
// thrown from it ends the run (the binding raises KeyboardInterrupt this way).
TEST(SimInterrupt, HookRunsOftenAndAborts) {
  // Enough rays on one thread that the run outlasts the four polls several times over (a smaller
  // frame could finish first on a fast machine).
  const Scene sc(11, 40, 640, 480);
  sim::SimConfig c;
  c.sim.threads = 1;
  c.sim.packet_width = 1;
  using Clock = std::chrono::steady_clock;
  struct Stop {};
  std::vector<Clock::time_point> calls;
  const auto t0 = Clock::now();
  EXPECT_THROW(sim::simulate(sc.b, sc.cam, c, {},
                             [&] {
                               calls.push_back(Clock::now());
                               if (calls.size() == 4) throw Stop{};
                             }),
               Stop);
  ASSERT_EQ(calls.size(), 4u);
  double worst_ms = std::chrono::duration<double, std::milli>(calls[0] - t0).count();
  for (std::size_t i = 1; i < calls.size(); ++i)
    worst_ms = std::max(worst_ms, std::chrono::duration<double, std::milli>(calls[i] - calls[i - 1]).count());
  std::printf("longest gap between interrupt polls: %.1f ms\n", worst_ms);
  // Ctrl-C must stop a run within a second; the margin is for a loaded machine.
  EXPECT_LT(worst_ms, 500.0);
  // Aborted after the 4th poll: well before the frame could have finished.
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 1.0);
}
