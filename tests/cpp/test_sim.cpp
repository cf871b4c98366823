// Cycle-level simulator: same per-ray results as the functional renderer (bit for bit) on
// generated meshes under many configurations, and the timing-model validations of issue 4 §7
// (IU throughput 1/Fold, DRAM cap, hand-computed cache hit/miss counts, hand-computed cycle
// count of one thread on a known path). Seeds are printed.
#include <gtest/gtest.h>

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

#include "test_mesh.hpp"

using namespace trisect;
using test_util::Mesh;
using fp::bits;

namespace {

// A terrain (height field) with random blocks on it: depth, occlusion, shared vertices.
Mesh scene_mesh(std::uint32_t seed, int n) {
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
  const std::uint32_t seed = 20261214;
  std::printf("seed %u\n", seed);
  const Mesh m = scene_mesh(seed, 40);
  const bvh::Bvh b = bvh::build(m.v, m.f);
  const render::Camera cam = scene_camera(67, 45);  // not a multiple of the tile: edge packets
  const render::Frame ref = render::render_frame(b, cam);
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
    c.threads = v.threads;
    c.packet_width = v.packet;
    c.fold = v.fold;
    c.units = v.units;
    c.cull = v.cull;
    c.node.size_bytes = 512;  // small caches: many misses, merges and evictions
    c.vertex.replacement = sim::Replacement::kRandom;
    const sim::SimResult s = sim::simulate(b, cam, c);
    expect_same(ref, s, b, v.name);
    EXPECT_GT(s.cycles, 0u);
  }
}

TEST(SimEquivalence, CullingHappensAndIsExact) {
  const std::uint32_t seed = 7;
  std::printf("seed %u\n", seed);
  const Mesh m = scene_mesh(seed, 30);
  const bvh::Bvh b = bvh::build(m.v, m.f);
  const render::Camera cam = scene_camera(64, 48);
  const render::Frame ref = render::render_frame(b, cam);
  sim::SimConfig c = sim::SimConfig::defaults();
  c.packet_width = 4;
  c.cull_min_rays = 1;
  const sim::SimResult s = sim::simulate(b, cam, c);
  expect_same(ref, s, b, "packet 4, cull always");
  EXPECT_NE(s.stats_json.find("\"iu.culls\": "), std::string::npos);
  EXPECT_EQ(s.stats_json.find("\"iu.culls\": 0,"), std::string::npos) << "culling never ran";
  EXPECT_EQ(s.stats_json.find("\"sched.culled_children\": 0,"), std::string::npos) << "culling never culled";
}

TEST(SimEquivalence, ShortStackSpillsAndRefills) {
  const std::uint32_t seed = 11;
  std::printf("seed %u\n", seed);
  const Mesh m = scene_mesh(seed, 30);
  const bvh::Bvh b = bvh::build(m.v, m.f);
  const render::Camera cam = scene_camera(48, 40);
  const render::Frame ref = render::render_frame(b, cam);
  for (std::uint32_t entries : {1u, 2u}) {
    for (std::uint32_t packet : {1u, 2u}) {
      sim::SimConfig c = sim::SimConfig::defaults();
      c.stack_entries = entries;
      c.packet_width = packet;
      const sim::SimResult s = sim::simulate(b, cam, c);
      std::string what = "stack_entries ";
      what += std::to_string(entries);
      expect_same(ref, s, b, what);
      EXPECT_EQ(s.stats_json.find("\"sched.stack_spills\": 0,"), std::string::npos) << "no spill";
      EXPECT_EQ(s.stats_json.find("\"sched.stack_refills\": 0,"), std::string::npos) << "no refill";
    }
  }
}

TEST(SimEquivalence, LeafOverlapSameResults) {
  const std::uint32_t seed = 13;
  std::printf("seed %u\n", seed);
  const Mesh m = scene_mesh(seed, 30);
  const bvh::Bvh b = bvh::build(m.v, m.f);
  const render::Camera cam = scene_camera(56, 40);
  const render::Frame ref = render::render_frame(b, cam);
  for (std::uint32_t packet : {1u, 2u, 4u}) {
    sim::SimConfig c = sim::SimConfig::defaults();
    c.leaf_overlap = true;
    c.packet_width = packet;
    c.cull_min_rays = 9;
    c.stack_entries = 2;
    std::string what = "leaf overlap, packet ";
    what += std::to_string(packet);
    expect_same(ref, sim::simulate(b, cam, c), b, what);
  }
}

TEST(SimEquivalence, Deterministic) {
  const Mesh m = scene_mesh(3, 20);
  const bvh::Bvh b = bvh::build(m.v, m.f);
  const render::Camera cam = scene_camera(40, 32);
  sim::SimConfig c = sim::SimConfig::defaults();
  c.packet_width = 2;
  c.vertex.replacement = sim::Replacement::kRandom;
  const sim::SimResult a = sim::simulate(b, cam, c), d = sim::simulate(b, cam, c);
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
    c.fold = fold;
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
  c.add_stages = 2;
  c.mul_stages = 3;
  c.rec_stages = 4;
  c.cmp_stages = 1;
  c.fold = 2;
  // pre 2 + cross (3 + 2) + dot (3 + 2 + 2) + rec 4 + mul 3 + add 2 + cmp 1 = 24, + 1 FIFO
  EXPECT_EQ(c.iu_latency(), 25u);
  EXPECT_EQ(c.cull_latency(), 25u);
  // Fold 2 with a combinational REC still waits one cycle for phase B.
  c.rec_stages = 0;
  EXPECT_EQ(c.iu_latency(), 22u);
  c.fold = 1;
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

TEST(SimTiming, CacheMergesBanksAndMshrs) {
  sim::CacheConfig cc = lru_cache(1024, 32, 4, 2, 2, 2);
  sim::Dram d(10, 32000);
  sim::Cache c(cc, d);
  using O = sim::Cache::Outcome;
  // Cycle 0: line 0 (bank 0) misses, ready 11; line 2 (bank 0 again) conflicts; line 1
  // (bank 1) misses, queued behind on the bus: ready 12.
  auto r0 = c.access(0, 0);
  EXPECT_EQ(int(r0.outcome), int(O::kMiss));
  EXPECT_EQ(r0.ready, 11u);
  EXPECT_EQ(int(c.access(0, 64).outcome), int(O::kBankConflict));
  auto r1 = c.access(0, 32);
  EXPECT_EQ(int(r1.outcome), int(O::kMiss));
  EXPECT_EQ(r1.ready, 12u);
  // Cycle 1: line 0 again merges with its pending fill; line 3 (bank 1) finds both MSHRs busy.
  auto r2 = c.access(1, 0);
  EXPECT_EQ(int(r2.outcome), int(O::kMerged));
  EXPECT_EQ(r2.ready, 11u);
  EXPECT_EQ(int(c.access(1, 96).outcome), int(O::kMshrFull));
  // Cycle 11: line 0 arrives and is written into bank 0, whose single port then has no room
  // for a read; bank 1 is free, and an MSHR is free again for line 3.
  EXPECT_EQ(int(c.access(11, 0).outcome), int(O::kBankConflict));
  EXPECT_EQ(int(c.access(11, 96).outcome), int(O::kMiss));
  // Cycle 12: line 0 hits with latency 2; line 1 arrives and takes bank 1.
  auto r3 = c.access(12, 0);
  EXPECT_EQ(int(r3.outcome), int(O::kHit));
  EXPECT_EQ(r3.ready, 14u);
  EXPECT_EQ(int(c.access(12, 32).outcome), int(O::kBankConflict));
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
  sim::CacheConfig cc = lru_cache(1024, 32, 4, 1, 1, 4);
  sim::Dram d(10, 32000);
  sim::Cache c(cc, d);
  using O = sim::Cache::Outcome;
  ASSERT_EQ(int(c.access(0, 64).outcome), int(O::kMiss));  // line 2, resident from cycle 11
  auto a = c.access(20, 0);
  auto b = c.access(21, 32);
  ASSERT_EQ(int(a.outcome), int(O::kMiss));
  ASSERT_EQ(int(b.outcome), int(O::kMiss));
  EXPECT_EQ(a.ready, 31u);
  EXPECT_EQ(b.ready, 32u);
  for (std::uint64_t t = 22; t < 35; ++t) {
    const bool fill = t == a.ready || t == b.ready;
    EXPECT_EQ(int(c.access(t, 64).outcome), int(fill ? O::kBankConflict : O::kHit)) << "cycle " << t;
  }
  EXPECT_EQ(c.fill_conflicts, 2u);
}

TEST(SimTiming, SingleThreadKnownPathHandComputed) {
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
  c.threads = 1;
  c.packet_width = 1;
  c.clock_mhz = 100.0;
  c.dram_latency_ns = 100.0;      // 10 cycles
  c.dram_bandwidth_gbps = 3.2;    // 32 bytes per cycle
  c.node.line_bytes = 64;
  c.index.line_bytes = 32;
  c.vertex.line_bytes = 32;
  c.node.hit_latency = c.index.hit_latency = c.vertex.hit_latency = 1;
  c.vertex.banks = 1;
  const sim::SimResult s = sim::simulate_rays(b, {ray}, 1, 1, c);
  ASSERT_TRUE(s.hits[0].hit);
  // Hand-computed timeline (docs/simulator.md "A single ray"):
  //  cycle 0      ray generator starts the packet (1 ray: 1 cycle of ray setup)
  //  cycle 1      node fetch: miss; 64 B at 32 B/cycle move in cycles 11, 12: ready 13
  //  cycle 13     one TU step; result at 13 + tu_latency
  const std::uint64_t t_step = 13 + c.tu_latency;
  //  t_step       index fetch of the leaf (12 B in one 32 B line): miss, moves in cycle
  //               t_step + 10, ready t_step + 11
  const std::uint64_t t_idx = t_step + 11;
  //  t_idx        vertex fetch: the left triangle's 3 vertices, bytes 0..35 -> lines 0 and 1;
  //               one bank: line 0 at t_idx (moves t_idx+10, ready t_idx+11), line 1 at
  //               t_idx+1 (moves t_idx+11, ready t_idx+12)
  const std::uint64_t t_vtx = t_idx + 12;
  //  t_vtx        one IU test, result at t_vtx + iu_latency; stack empty: done.
  const std::uint64_t expect = t_vtx + c.iu_latency();
  EXPECT_EQ(s.cycles, expect) << s.stats_json;
}

TEST(SimConfig, ValidationRejectsBadValues) {
  auto bad = [](auto mutate) {
    sim::SimConfig c = sim::SimConfig::defaults();
    mutate(c);
    EXPECT_THROW(c.validate(), std::invalid_argument);
  };
  sim::SimConfig::defaults().validate();
  bad([](sim::SimConfig& c) { c.threads = 0; });
  bad([](sim::SimConfig& c) { c.threads = 65; });
  bad([](sim::SimConfig& c) { c.packet_width = 3; });
  bad([](sim::SimConfig& c) { c.fold = 3; });
  bad([](sim::SimConfig& c) { c.node.size_bytes = 1000; });
  bad([](sim::SimConfig& c) { c.vertex.ways = 3; });
  bad([](sim::SimConfig& c) { c.index.line_bytes = 0; });
  bad([](sim::SimConfig& c) { c.dram_bandwidth_gbps = -1; });
  bad([](sim::SimConfig& c) { c.clock_mhz = 0; });
  EXPECT_THROW(sim::parse_replacement("plru"), std::invalid_argument);
}

TEST(SimConfig, SimulateRejectsBadInput) {
  Mesh m;
  m.add_tri(m.add_vertex(0, 0, 1), m.add_vertex(1, 0, 1), m.add_vertex(0, 1, 1));
  m.add_tri(m.add_vertex(0, 0, 2), m.add_vertex(1, 0, 2), m.add_vertex(0, 1, 2));
  const bvh::Bvh b = bvh::build(m.v, m.f);
  const render::Camera cam({0.2, 0.2, 0.0}, {0.2, 0.2, 1.0}, {0.0, 1.0, 0.0}, 40.0, 4, 4);
  sim::SimConfig c = sim::SimConfig::defaults();
  c.dram_bandwidth_gbps = 0.0;
  EXPECT_THROW(sim::simulate(b, cam, c), std::invalid_argument);
  c = sim::SimConfig::defaults();
  c.stack_depth = 0;
  EXPECT_THROW(sim::simulate(b, cam, c), std::invalid_argument);
  c = sim::SimConfig::defaults();
  EXPECT_THROW(sim::simulate_rays(b, std::vector<model::Ray>(3), 2, 2, c), std::invalid_argument);
  // A stack shallower than the tree: rejected up front, never overflowed.
  const Mesh big = scene_mesh(5, 12);
  const bvh::Bvh deep = bvh::build(big.v, big.f);
  ASSERT_GE(deep.depth, 3u);
  c = sim::SimConfig::defaults();
  c.stack_depth = deep.depth - 1;
  c.stack_entries = 2;
  EXPECT_THROW(sim::simulate(deep, cam, c), std::invalid_argument);
  c.stack_depth = deep.depth;
  EXPECT_NO_THROW(sim::simulate(deep, cam, c));
}
