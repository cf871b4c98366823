// trisect_tu_ctrl co-simulation (docs/rtl.md "Traversal control"): the traversal control with
// its node step against the cycle model cpp/sim/tu_ctrl_ref.hpp, every output compared
// every cycle (req_ready_o; the ray-state read: valid, thread, ray; the visit result: valid
// and every field, all zero while invalid). The harness is the scheduler: Threads threads,
// each with P rays in a ray-state store (bvh::setup_ray on the reference arithmetic and a
// best t), which answers a read in the cycle after it with the contents at the read
// (read-first when the harness writes a best t in the same cycle).
//
// Random mode (default): random nodes (boxes around points of the packet's rays or anywhere,
// inverted, flat, infinite and NaN bounds; empty children with the empty box or any box;
// random inner / leaf / empty child references; random pad bytes), random masks (1 % zero),
// 10 % culled children, packets of coherent or random rays with clamped directions (zero:
// par, below 2^-64: free, subnormal, special), best t = tmax or random, rewritten at random
// while the thread's steps are in flight (--tbest-pct). One visit per thread outstanding
// (the scheduler's rule), or --flood: requests for any thread at any time, so the credits
// run out under backpressure. Random request gaps (--gap-pct), random output backpressure
// (--stall-pct), resets in the middle (--resets K: K resets of 1..4 cycles at random cycles).
//
// BVH mode (--bvh TRIS): a BVH built with bvh::build from a random mesh (a soup of TRIS
// small triangles and an axis-aligned floor), packets of P rays (coherent bundles, axis-
// parallel rays, random rays) traversed by the harness as cpp/sim does it, the RTL's visit
// results driving it: push the far entry, visit the near child, leaves tested with
// bvh::test_triangle, pops with bvh::pop_visit. Every finished ray's hit record must equal
// bvh::trace<RefArith> (and for P = 1 its node-step count too): an independent check of
// the results the RTL returned.
//
// Independent of the model, the harness also checks: results in acceptance order (thread
// id), no cycle without a ray-state read while an accepted visit has rays unread (no
// bubble), and every visit's latency against the documented timing (first read >= accept +
// 1; result valid >= last read + L + 3, equality measured on unobstructed visits).
//
//   tu_ctrl_cosim [--seed S] [--random N] [--gap-pct G] [--stall-pct S] [--flood]
//                 [--resets K] [--tbest-pct T] [--bvh TRIS] [--bug 1|2] [--json PATH]
// --random N: node steps to issue. --bug 1: model results one cycle late; --bug 2: model
// ties go to child 1 (both must fail).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "Vtrisect_tu_ctrl.h"
#include "bvh/bvh.hpp"
#include "bvh/traverse.hpp"
#include "cosim_util.hpp"
#include "harness.hpp"
#include "sim/tu_ctrl_ref.hpp"
#include "verilated.h"
#include "wide.hpp"

#ifndef TUC_P
#define TUC_P (trisect::cfg::kSimPacketWidth * trisect::cfg::kSimPacketWidth)
#endif
#ifndef TUC_THREADS
#define TUC_THREADS (trisect::cfg::kSimThreads)
#endif

using namespace trisect;
using namespace trisect::verif;
using tu_ctrl::A;
using tu_ctrl::Request;
using tu_ctrl::Result;
using tu_ctrl::RayIn;

namespace {

constexpr unsigned P = TUC_P, kThreads = TUC_THREADS;
static_assert(P >= 1 && P <= 64, "TUC_P must be 1..64");
constexpr unsigned kRayBits = P > 1 ? std::bit_width(P - 1) : 1;
constexpr unsigned kTagBits = kRayBits + 1;  // the RTL's default
constexpr std::uint64_t kAll = P == 64 ? ~0ull : (1ull << P) - 1;

// ---------------------------------------------------------------- stimulus
struct Gen : Rand {
  bits value(double scale) {
    const unsigned c = u64() % 100;
    if (c < 85) return b(f(-scale, scale));
    if (c < 91) return b(std::ldexp(f(-1, 1), static_cast<int>(u64() % 121) - 60));
    if (c < 96) return special();
    return static_cast<bits>(u64());
  }
  bits dir() {
    const unsigned c = u64() % 100;
    if (c < 80) return b(f(-1, 1));
    if (c < 86) return (u64() & 1) ? 0x80000000u : 0u;                                 // par
    if (c < 90) return b(std::ldexp(f(-1, 1), -70 - static_cast<int>(u64() % 50)));    // free
    if (c < 93) return static_cast<bits>(u64() & 0x807fffffu);                         // subnormal
    if (c < 97) return special();
    return static_cast<bits>(u64());
  }
  // A packet: a base ray and P rays near it (coherent) or P independent rays.
  std::vector<model::Ray> packet(double& scale) {
    scale = std::ldexp(1.0, static_cast<int>(u64() % 11) - 5);
    std::vector<model::Ray> rays(P);
    const bool coherent = u64() % 4 != 0;
    model::Ray base{};
    for (unsigned r = 0; r < P; ++r) {
      model::Ray& ray = rays[r];
      if (r == 0 || !coherent) {
        for (int i = 0; i < 3; ++i) ray.o[i] = value(4 * scale);
        for (int i = 0; i < 3; ++i) ray.d[i] = dir();
        ray.tmin = (u64() % 4) ? 0u : value(scale);
        ray.tmax = (u64() % 3) ? fp::kPosInf : value(8 * scale);
        base = ray;
      } else {
        ray = base;
        for (int i = 0; i < 3; ++i) {
          const float d = fp::to_float(base.d[i]);
          if (std::isfinite(d) && u64() % 8) ray.d[i] = b(d + f(-0.05, 0.05));
          else if (u64() % 2) ray.d[i] = dir();
        }
        if (u64() % 8 == 0) ray.o[u64() % 3] = value(4 * scale);
      }
    }
    return rays;
  }
  bits tbest(const bvh::RayState<A>& rs, double scale) {
    const unsigned c = u64() % 10;
    if (c < 5) return rs.tmax;
    if (c < 9) return b(f(0, 8 * scale));
    return value(8 * scale);
  }
  std::uint32_t child_ref() {
    const unsigned c = u64() % 100;
    if (c < 45) return static_cast<std::uint32_t>(u64()) & 0x7fffffffu;                        // inner
    if (c < 85) return bvh::make_leaf(static_cast<std::uint32_t>(u64()) & 0x7ffffff, 1 + u64() % 15);
    return bvh::make_leaf(static_cast<std::uint32_t>(u64()) & 0x7ffffff, 0);                  // empty
  }
  // A node whose boxes lie around points on the rays of `rays` (so that several rays enter
  // them) or anywhere, with inverted, flat and special bounds now and then.
  bvh::Node node(const std::vector<model::Ray>& rays, double scale) {
    bvh::Node n{};
    for (int c = 0; c < 2; ++c) {
      n.child[c] = child_ref();
      bits* box = n.box[c];
      const model::Ray& ray = rays[u64() % rays.size()];
      const double t = f(-2 * scale, 8 * scale);
      const double h0 = u64() % 3 ? f(0, scale) : f(0, 8 * scale);
      for (int i = 0; i < 3; ++i) {
        const float o = fp::to_float(ray.o[i]), d = fp::to_float(ray.d[i]);
        const float p = std::isfinite(o) && std::isfinite(d) ? o + static_cast<float>(t) * d : f(-scale, scale);
        const float h = static_cast<float>(h0 * (0.5 + uni()));
        box[i] = b(p - h);
        box[3 + i] = b(p + h);
        const unsigned k = u64() % 100;
        if (k < 4) std::swap(box[i], box[3 + i]);
        else if (k < 7) box[3 + i] = box[i];
        else if (k < 10) box[i] = value(4 * scale);
        else if (k < 13) box[3 + i] = value(4 * scale);
      }
      if (tu_ctrl::empty_child(n.child[c]) ? u64() % 2 == 0 : u64() % 40 == 0) {
        for (int i = 0; i < 3; ++i) {  // the empty box (lo = +inf, hi = -inf)
          box[i] = fp::kPosInf;
          box[3 + i] = fp::kPosInf | fp::kSignMask;
        }
      }
    }
    if (u64() % 50 == 0) n.child[1] = n.child[0];
    n.pad[0] = u64() % 4 ? 0u : static_cast<std::uint32_t>(u64());  // the RTL ignores them
    n.pad[1] = u64() % 4 ? 0u : static_cast<std::uint32_t>(u64());
    return n;
  }
  std::uint64_t mask() {
    const unsigned c = u64() % 100;
    if (c < 1) return 0;
    if (c < 40) return kAll;
    std::uint64_t m = u64() & kAll;
    if (u64() % 2) m &= u64();
    return m ? m : 1ull << (u64() % P);
  }
};

// ---------------------------------------------------------------- BVH scene
struct Scene {
  bvh::Bvh bvh;
};

Scene make_scene(Gen& g, unsigned tris) {
  std::vector<bits> v;
  std::vector<std::uint32_t> ix;
  auto vert = [&](float x, float y, float z) {
    v.push_back(fp::from_float(x));
    v.push_back(fp::from_float(y));
    v.push_back(fp::from_float(z));
    return static_cast<std::uint32_t>(v.size() / 3 - 1);
  };
  for (unsigned t = 0; t < tris; ++t) {
    const float cx = g.f(-1, 1), cy = g.f(-1, 1), cz = g.f(-1, 1), s = g.f(0.02, 0.2);
    for (int k = 0; k < 3; ++k) ix.push_back(vert(cx + g.f(-s, s), cy + g.f(-s, s), cz + g.f(-s, s)));
  }
  // An axis-aligned floor (z = -1.25) and wall (x = 1.25): rays in and along their planes.
  const std::uint32_t a = vert(-2, -2, -1.25f), b = vert(2, -2, -1.25f), c = vert(2, 2, -1.25f), d = vert(-2, 2, -1.25f);
  ix.insert(ix.end(), {a, b, c, a, c, d});
  const std::uint32_t e = vert(1.25f, -2, -2), f2 = vert(1.25f, 2, -2), h = vert(1.25f, 2, 2), k = vert(1.25f, -2, 2);
  ix.insert(ix.end(), {e, f2, h, e, h, k});
  return {bvh::build(v, ix)};
}

std::vector<model::Ray> scene_packet(Gen& g) {
  std::vector<model::Ray> rays(P);
  const unsigned kind = g.u64() % 10;
  const unsigned w = static_cast<unsigned>(std::lround(std::sqrt(double(P))));
  if (kind < 7) {  // a bundle through a small window, like a tile of primary rays
    const double th = g.uni() * 6.283, ph = g.f(-1.2, 1.2), rad = g.f(2.5, 4);
    const float ex = float(rad * std::cos(ph) * std::cos(th)), ey = float(rad * std::cos(ph) * std::sin(th)),
                ez = float(rad * std::sin(ph));
    const float tx = g.f(-0.6, 0.6), ty = g.f(-0.6, 0.6), tz = g.f(-0.6, 0.6), step = g.f(0.002, 0.06);
    for (unsigned r = 0; r < P; ++r) {
      const float dx = tx - ex + step * float(r % w) - step * w / 2, dy = ty - ey + step * float(r / w),
                  dz = tz - ez + step * float((r * 7) % w);
      rays[r] = {{Rand::b(ex), Rand::b(ey), Rand::b(ez)}, {Rand::b(dx), Rand::b(dy), Rand::b(dz)}, 0, fp::kPosInf};
    }
  } else if (kind < 9) {  // axis-parallel rays (d components exactly 0 or tiny), some in the floor plane
    const int axis = static_cast<int>(g.u64() % 3);
    const float sgn = g.u64() % 2 ? 1.f : -1.f;
    for (unsigned r = 0; r < P; ++r) {
      float o[3] = {g.f(-1.5, 1.5), g.f(-1.5, 1.5), g.f(-1.5, 1.5)};
      o[axis] = -3 * sgn;
      if (g.u64() % 4 == 0) o[2] = -1.25f;
      float d[3] = {0, 0, 0};
      d[axis] = sgn;
      bits db[3] = {Rand::b(d[0]), Rand::b(d[1]), Rand::b(d[2])};
      if (g.u64() % 3 == 0) db[(axis + 1) % 3] = Rand::b(std::ldexp(g.f(-1, 1), -80));  // free axis
      rays[r] = {{Rand::b(o[0]), Rand::b(o[1]), Rand::b(o[2])}, {db[0], db[1], db[2]}, 0, fp::kPosInf};
    }
  } else {  // incoherent rays
    for (unsigned r = 0; r < P; ++r) {
      rays[r] = {{Rand::b(g.f(-2, 2)), Rand::b(g.f(-2, 2)), Rand::b(g.f(-2, 2))},
                 {Rand::b(g.f(-1, 1)), Rand::b(g.f(-1, 1)), Rand::b(g.f(-1, 1))},
                 g.u64() % 4 ? 0u : Rand::b(g.f(0, 0.5)), g.u64() % 3 ? fp::kPosInf : Rand::b(g.f(0.5, 5))};
    }
  }
  return rays;
}

struct StackEntry {
  std::uint32_t ref;
  std::uint64_t mask;
  std::array<bits, 64> tnear;
};

struct Thread {
  std::vector<model::Ray> rays;
  std::vector<bvh::RayState<A>> rs;
  std::vector<bits> tbest;  // the ray-state store's best t
  double scale = 1;
  unsigned outstanding = 0;     // visits requested (queued or accepted), result not taken
  std::uint64_t ready_at = 0;   // the next request may be queued from this cycle
  bool want = false;            // a request waits for ready_at
  Request next;
  // BVH mode: the packet's traversal.
  bool active = false;
  std::vector<bvh::HitRecord> hits;
  std::vector<StackEntry> stack;
  std::uint64_t visits = 0;
};

struct Accepted {
  std::uint32_t tid;
  std::uint64_t cycle, steps, reads = 0, first_read = 0, last_read = 0, valid_at = 0;
  bool valid_seen = false;
};

// ---------------------------------------------------------------- the DUT's ports
template <class T>
std::uint64_t narrow(const T& sig, unsigned nbits) {
  const Words32 w = get_wide(sig, nbits);
  return w.size() > 1 ? (std::uint64_t(w[1]) << 32 | w[0]) : w[0];
}

Words32 node_words(const bvh::Node& n) {
  Words32 w(16);
  std::memcpy(w.data(), &n, 64);
  return w;
}

Result rtl_result(const Vtrisect_tu_ctrl* top) {
  Result r;
  r.tid = top->res_tid_o;
  r.near_valid = top->res_near_valid_o;
  r.near_ref = top->res_near_ref_o;
  r.near_mask = narrow(top->res_near_mask_o, P);
  r.push_valid = top->res_push_valid_o;
  r.push_ref = top->res_push_ref_o;
  r.push_mask = narrow(top->res_push_mask_o, P);
  const Words32 tn = get_wide(top->res_push_tnear_o, 32 * P);
  for (unsigned i = 0; i < P; ++i) r.tnear[i] = tn[i];
  return r;
}

std::string show(const Result& r) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "tid %u near %d %08x/%016llx push %d %08x/%016llx tnear", r.tid, r.near_valid,
                r.near_ref, (unsigned long long)r.near_mask, r.push_valid, r.push_ref,
                (unsigned long long)r.push_mask);
  std::string s = buf;
  for (unsigned i = 0; i < P && i < 8; ++i) {
    std::snprintf(buf, sizeof buf, " %08x", r.tnear[i]);
    s += buf;
  }
  return s + (P > 8 ? " ..." : "");
}

}  // namespace

int main(int argc, char** argv) {
  unsigned gap_pct = 20, stall_pct = 20, tbest_pct = 2, bug = 0, bvh_tris = 0, resets = 0;
  bool flood = false;
  const RunArgs args = parse_args(argc, argv, [&](ArgWalk& a) {
    if (a.is("--gap-pct")) gap_pct = a.u32();
    else if (a.is("--stall-pct")) stall_pct = a.u32();
    else if (a.is("--tbest-pct")) tbest_pct = a.u32();
    else if (a.is("--flood")) flood = true;
    else if (a.is("--resets")) resets = a.u32();
    else if (a.is("--bvh")) bvh_tris = a.u32();
    else if (a.is("--bug")) bug = a.u32();
    else return false;
    return true;
  });
  if (gap_pct > 99 || stall_pct > 99 || tbest_pct > 100) {
    std::fprintf(stderr, "--gap-pct and --stall-pct must be 0..99, --tbest-pct 0..100\n");
    return 2;
  }
  if (bug > 2) {
    std::fprintf(stderr, "--bug must be 1 (results one cycle late) or 2 (ties to child 1)\n");
    return 2;
  }
  const bool bvh_mode = bvh_tris > 0;
  if (bvh_mode && flood) {
    std::fprintf(stderr, "--flood needs random nodes (the BVH mode has one visit per thread)\n");
    return 2;
  }
  if (args.random == 0) {
    std::fprintf(stderr, "--random must be >= 1 (node steps)\n");
    return 2;
  }
  const std::uint64_t seed = args.seed, n_steps = args.random, xrand = seed * 131 + 17;
  const unsigned L = cfg::kTraversalLatency;
  std::printf("tu_ctrl_cosim: Threads %u, P %u, latency %u; seed %llu, %llu node steps, %s%s, gaps %u%%, stalls %u%%, "
              "tbest writes %u%%, %u resets%s\n",
              kThreads, P, L, (unsigned long long)seed, (unsigned long long)n_steps,
              bvh_mode ? ("BVH of " + std::to_string(bvh_tris) + " random triangles").c_str() : "random nodes",
              flood ? ", flood" : "", gap_pct, stall_pct, tbest_pct, resets, bug ? " (model bug injected)" : "");
  const auto t0 = std::chrono::steady_clock::now();

  tu_ctrl::Params params;
  params.threads = kThreads;
  params.p = P;
  params.latency = L;
  params.extra_delay = bug == 1;
  params.tie_to_child1 = bug == 2;
  tu_ctrl::TuCtrlRef ref(params);

  const auto sim = make_top<Vtrisect_tu_ctrl>(argc, argv, xrand);
  Vtrisect_tu_ctrl* top = sim.top.get();
  Gen g{{fp::SplitMix64(seed)}};
  Gen noise{{fp::SplitMix64(seed ^ 0x5eed5eedull)}};  // values on inputs that must not matter
  Failures fail;
  std::string replay = replay_command(argv[0], args) + " --gap-pct " + std::to_string(gap_pct) + " --stall-pct " +
                       std::to_string(stall_pct) + " --tbest-pct " + std::to_string(tbest_pct) + " --resets " +
                       std::to_string(resets) + (flood ? " --flood" : "") +
                       (bvh_mode ? " --bvh " + std::to_string(bvh_tris) : "") +
                       (bug ? " --bug " + std::to_string(bug) : "");

  Scene scene;
  if (bvh_mode) scene = make_scene(g, bvh_tris);
  std::vector<Thread> th(kThreads);
  std::uint64_t packets_done = 0, rays_checked = 0, record_diffs = 0, step_count_diffs = 0, leaf_visits = 0;

  auto new_packet = [&](std::uint32_t t) {
    Thread& x = th[t];
    x.rays = bvh_mode ? scene_packet(g) : g.packet(x.scale);
    x.rs.resize(P);
    x.tbest.resize(P);
    for (unsigned r = 0; r < P; ++r) {
      x.rs[r] = bvh::setup_ray<A>(x.rays[r]);
      x.tbest[r] = bvh_mode ? x.rs[r].tmax : g.tbest(x.rs[r], x.scale);
    }
    x.hits.assign(P, bvh::HitRecord{});
    x.stack.clear();
    x.visits = 0;
  };
  // BVH mode: (re)start the traversal of thread t's packet at the root.
  auto start_traversal = [&](std::uint32_t t, std::uint64_t now) {
    Thread& x = th[t];
    x.active = true;
    x.hits.assign(P, bvh::HitRecord{});
    for (unsigned r = 0; r < P; ++r) x.tbest[r] = x.rs[r].tmax;
    x.stack.clear();
    x.visits = 0;
    x.next = {t, scene.bvh.nodes[0], kAll, 0};
    x.want = true;
    x.ready_at = now + 1 + g.u64() % 4;
  };
  std::uint64_t steps_queued = 0;
  bool stop_new = false;  // the step budget is used up: no new packets / requests

  // BVH mode: the packet finished; check its records.
  auto finish_packet = [&](std::uint32_t t) {
    Thread& x = th[t];
    x.active = false;
    ++packets_done;
    for (unsigned r = 0; r < P; ++r) {
      bvh::TraceStats st;
      const bvh::HitRecord want = bvh::trace<A>(scene.bvh, x.rays[r], st);
      const bvh::HitRecord& got = x.hits[r];
      ++rays_checked;
      if (want.hit != got.hit || want.t != got.t || want.u != got.u || want.v != got.v || want.prim != got.prim) {
        ++record_diffs;
        char d[200];
        std::snprintf(d, sizeof d, "thread %u ray %u: record hit %d t %08x prim %u, bvh::trace hit %d t %08x prim %u", t, r,
                      got.hit, got.t, got.prim, want.hit, want.t, want.prim);
        fail.mismatch("record", d, replay);
      }
      if (P == 1 && st.node_steps != x.visits) {
        ++step_count_diffs;
        fail.mismatch("record", "thread " + std::to_string(t) + ": " + std::to_string(x.visits) +
                                    " node steps, bvh::trace " + std::to_string(st.node_steps), replay);
      }
    }
  };
  // BVH mode: after a visit result (or a pop), find the next inner node or finish.
  auto continue_traversal = [&](std::uint32_t t, std::uint32_t ref_, std::uint64_t mask, std::uint64_t now) {
    Thread& x = th[t];
    for (;;) {
      if (mask != 0 && !bvh::is_leaf(ref_)) {
        x.next = {t, scene.bvh.nodes[ref_], mask, 0};
        x.want = true;
        x.ready_at = now + 1 + (g.u64() % 3 ? 0 : g.u64() % 6);  // node fetch: hit or miss
        return;
      }
      if (mask != 0) {  // a leaf: every ray of the mask tests its triangles
        ++leaf_visits;
        for (std::uint64_t m = mask; m; m &= m - 1) {
          const unsigned r = __builtin_ctzll(m);
          const std::uint32_t first = bvh::leaf_first(ref_), n = bvh::leaf_count(ref_);
          for (std::uint32_t i = 0; i < n; ++i) bvh::test_triangle<A>(scene.bvh, x.rays[r], first + i, x.hits[r]);
          x.tbest[r] = bvh::current_tbest<A>(x.rs[r], x.hits[r]);
        }
      }
      mask = 0;
      while (!x.stack.empty()) {
        const StackEntry e = x.stack.back();
        x.stack.pop_back();
        std::uint64_t m = 0;
        for (std::uint64_t em = e.mask; em; em &= em - 1) {
          const unsigned r = __builtin_ctzll(em);
          if (bvh::pop_visit<A>(e.tnear[r], x.tbest[r])) m |= 1ull << r;
        }
        if (m) {
          ref_ = e.ref;
          mask = m;
          break;
        }
      }
      if (mask == 0) {
        finish_packet(t);
        if (!stop_new) {
          new_packet(t);
          start_traversal(t, now);
        }
        return;
      }
    }
  };

  for (std::uint32_t t = 0; t < kThreads; ++t) {
    new_packet(t);
    if (bvh_mode) start_traversal(t, 0);
  }

  // Reset cycles: `resets` of them at random cycles of the expected run length.
  std::vector<std::uint64_t> reset_at;
  for (unsigned i = 0; i < resets; ++i) reset_at.push_back(10 + g.u64() % (n_steps + 10));
  std::sort(reset_at.begin(), reset_at.end());

  top->req_valid_i = 0;
  top->res_ready_i = 0;
  reset_and_start(top, 3);

  std::deque<Request> queue;           // requests waiting to be offered, in order
  std::deque<Accepted> accepted;       // accepted visits, result not taken
  bool offering = false;
  Request offer;
  RayIn rs_next;                       // data for the read of the previous cycle
  bool rs_pending = false;
  std::uint64_t now = 0, reads = 0, results = 0, steps_done = 0, bubbles = 0, ready_low = 0, reset_count = 0;
  std::uint64_t read_mm = 0, result_mm = 0, ready_mm = 0, zero_mm = 0, order_errors = 0;
  std::uint64_t min_first = ~0ull, min_lat = ~0ull, exact_lat = 0, max_credit = 0;
  std::uint64_t reads_owed = 0;        // rays of visits accepted before this cycle, not yet read
  std::size_t reset_i = 0;
  const std::uint64_t limit = n_steps * 60 + 200000;

  auto do_reset = [&]() {
    const int k = 1 + static_cast<int>(g.u64() % 4);
    top->req_valid_i = 0;
    top->res_ready_i = 0;
    reset_and_start(top, k);
    ref.reset();
    ++reset_count;
    queue.clear();
    accepted.clear();
    offering = false;
    rs_pending = false;
    reads_owed = 0;
    for (std::uint32_t t = 0; t < kThreads; ++t) {
      Thread& x = th[t];
      x.outstanding = 0;
      x.want = false;
      if (bvh_mode && x.active) start_traversal(t, now);  // the packet restarts from the root
    }
  };

  while (now < limit) {
    if (reset_i < reset_at.size() && reset_at[reset_i] == now) {
      ++reset_i;
      do_reset();
    }
    // ---- the scheduler: requests that become due, in thread order ----
    if (!bvh_mode && !stop_new) {
      for (std::uint32_t t = 0; t < kThreads; ++t) {
        Thread& x = th[t];
        if (x.outstanding == 0 && !x.want && x.ready_at <= now && g.u64() % 4 == 0) {
          if (g.u64() % 8 == 0) new_packet(t);
          x.next = {t, g.node(x.rays, x.scale), g.mask(), g.u64() % 10 ? 0u : unsigned(1 + g.u64() % 3)};
          x.want = true;
        }
      }
      if (flood && queue.size() < 3 * kThreads && g.u64() % 3 == 0) {
        const std::uint32_t t = static_cast<std::uint32_t>(g.u64() % kThreads);
        Request q{t, g.node(th[t].rays, th[t].scale), g.mask(), g.u64() % 10 ? 0u : unsigned(1 + g.u64() % 3)};
        queue.push_back(q);
        ++th[t].outstanding;
        steps_queued += q.mask ? __builtin_popcountll(q.mask) : 1;
      }
    }
    for (std::uint32_t t = 0; t < kThreads; ++t) {
      Thread& x = th[t];
      if (x.want && x.ready_at <= now && !(stop_new && !bvh_mode)) {
        queue.push_back(x.next);
        x.want = false;
        ++x.outstanding;
        steps_queued += x.next.mask ? __builtin_popcountll(x.next.mask) : 1;
      }
    }
    if (steps_queued >= n_steps) stop_new = true;

    // ---- inputs of cycle `now` ----
    if (!offering && !queue.empty() && g.u64() % 100 >= gap_pct) {
      offering = true;
      offer = queue.front();
    }
    tu_ctrl::TuCtrlRef::In in;
    in.req_valid = offering;
    if (offering) in.req = offer;
    in.res_ready = g.u64() % 100 >= stall_pct;
    top->req_valid_i = offering;
    {
      const Request& q = offering ? offer : Request{static_cast<std::uint32_t>(noise.u64() % kThreads),
                                                    noise.node(th[0].rays, 1.0), noise.u64() & kAll, unsigned(noise.u64() & 3)};
      top->req_tid_i = q.tid;
      set_wide(top->req_node_i, node_words(q.node));
      set_wide(top->req_mask_i, Words32{std::uint32_t(q.mask), std::uint32_t(q.mask >> 32)});
      top->req_culled_i = q.culled;
    }
    top->res_ready_i = in.res_ready;
    RayIn rsd = rs_next;
    if (!rs_pending) {  // no read last cycle: anything
      for (int i = 0; i < 3; ++i) {
        rsd.o[i] = static_cast<bits>(noise.u64());
        rsd.inv[i] = static_cast<bits>(noise.u64());
      }
      rsd.par = noise.u64() & 7;
      rsd.free = noise.u64() & 7;
      rsd.tmin = static_cast<bits>(noise.u64());
      rsd.tbest = static_cast<bits>(noise.u64());
    }
    in.rs = rsd;
    set_wide(top->rs_o_i, Words32{rsd.o[0], rsd.o[1], rsd.o[2]});
    set_wide(top->rs_inv_i, Words32{rsd.inv[0], rsd.inv[1], rsd.inv[2]});
    top->rs_par_i = rsd.par;
    top->rs_free_i = rsd.free;
    top->rs_tmin_i = rsd.tmin;
    top->rs_tbest_i = rsd.tbest;
    top->eval();

    // ---- outputs of cycle `now`: RTL against the model ----
    const tu_ctrl::TuCtrlRef::Out o = ref.outputs();
    char d[400];
    if (bool(top->req_ready_o) != o.req_ready) {
      ++ready_mm;
      std::snprintf(d, sizeof d, "cycle %llu: req_ready_o %d, model %d", (unsigned long long)now, int(top->req_ready_o),
                    int(o.req_ready));
      fail.mismatch("ready", d, replay);
    }
    const bool rtl_rd = top->rs_req_o;
    if (rtl_rd != o.rs_req || (rtl_rd && (top->rs_tid_o != o.rs_tid || top->rs_ray_o != o.rs_ray))) {
      ++read_mm;
      std::snprintf(d, sizeof d, "cycle %llu: read %d thread %u ray %u, model %d thread %u ray %u",
                    (unsigned long long)now, int(rtl_rd), unsigned(top->rs_tid_o), unsigned(top->rs_ray_o),
                    int(o.rs_req), o.rs_tid, o.rs_ray);
      fail.mismatch("read", d, replay);
    }
    if (!rtl_rd && (top->rs_tid_o || top->rs_ray_o)) {
      ++zero_mm;
      fail.protocol_error("cycle " + std::to_string(now) + ": read address not zero without rs_req_o");
    }
    const Result got = rtl_result(top);
    const bool rtl_valid = top->res_valid_o;
    if (rtl_valid != o.res_valid || (rtl_valid && !(got == o.res))) {
      ++result_mm;
      std::snprintf(d, sizeof d, "cycle %llu: result valid %d %s; model valid %d %s", (unsigned long long)now,
                    int(rtl_valid), show(got).c_str(), int(o.res_valid), show(o.res).c_str());
      fail.mismatch("visit", d, replay);
    }
    if (!rtl_valid && !(got == Result{})) {
      ++zero_mm;
      fail.protocol_error("cycle " + std::to_string(now) + ": result fields not zero while res_valid_o is low");
    }
    if (!top->req_ready_o) ++ready_low;

    // ---- the harness's own bookkeeping ----
    if (reads_owed > 0 && !rtl_rd) ++bubbles;
    if (rtl_rd) {
      ++reads;
      // attribute the read to the oldest accepted visit with rays unread
      for (Accepted& a : accepted) {
        if (a.reads < a.steps) {
          if (a.reads == 0) a.first_read = now;
          a.last_read = now;
          ++a.reads;
          break;
        }
      }
      if (reads_owed) --reads_owed;
      const std::uint32_t t = std::min<std::uint32_t>(top->rs_tid_o, kThreads - 1);
      const unsigned r = std::min<unsigned>(top->rs_ray_o, P - 1);
      rs_next = tu_ctrl::ray_in(th[t].rs[r], th[t].tbest[r]);  // read at this edge
    }
    rs_pending = rtl_rd;
    if (rtl_valid && !accepted.empty() && !accepted.front().valid_seen) {
      Accepted& a = accepted.front();
      a.valid_seen = true;
      a.valid_at = now;
    }
    const bool accept = offering && top->req_ready_o;
    const bool take = rtl_valid && in.res_ready;
    if (take) {
      ++results;
      if (accepted.empty() || accepted.front().tid != got.tid || accepted.front().reads != accepted.front().steps) {
        ++order_errors;
        fail.protocol_error("cycle " + std::to_string(now) + ": result for thread " + std::to_string(got.tid) +
                            (accepted.empty() ? " with no visit accepted" : " out of order or before its reads"));
      }
      if (!accepted.empty()) {
        const Accepted a = accepted.front();
        accepted.pop_front();
        steps_done += a.steps;
        min_first = std::min(min_first, a.first_read - a.cycle);
        const std::uint64_t lat = a.valid_at - a.last_read;
        min_lat = std::min(min_lat, lat);
        exact_lat += lat == L + 3;
        if (lat < L + 3 || a.first_read < a.cycle + 1) {
          char e[160];
          std::snprintf(e, sizeof e, "visit accepted in %llu: first read %llu, last read %llu, valid %llu (L %u)",
                        (unsigned long long)a.cycle, (unsigned long long)a.first_read,
                        (unsigned long long)a.last_read, (unsigned long long)a.valid_at, L);
          fail.protocol_error(std::string("too early: ") + e);
        }
      }
      const std::uint32_t t = std::min<std::uint32_t>(got.tid, kThreads - 1);
      Thread& x = th[t];
      if (x.outstanding) --x.outstanding;
      if (bvh_mode && x.active) {
        ++x.visits;
        if (got.push_valid) x.stack.push_back({got.push_ref, got.push_mask, got.tnear});
        continue_traversal(t, got.near_valid ? got.near_ref : 0, got.near_valid ? got.near_mask : 0, now);
      } else if (!bvh_mode) {
        x.ready_at = now + 1 + (g.u64() % 3 ? 0 : g.u64() % 8);
      }
    }
    if (accept) {
      const std::uint64_t steps = offer.mask ? __builtin_popcountll(offer.mask) : 1;
      accepted.push_back({offer.tid, now, steps});
      queue.pop_front();
      offering = false;
    }
    max_credit = std::max<std::uint64_t>(max_credit, ref.visits_in_flight());
    ref.step(in);
    if (accept) reads_owed += accepted.back().steps;
    // Best-t writes while visits are in flight (random mode: leaf results arriving).
    if (!bvh_mode && tbest_pct && g.u64() % 100 < tbest_pct) {
      Thread& x = th[g.u64() % kThreads];
      const unsigned r = static_cast<unsigned>(g.u64() % P);
      x.tbest[r] = g.tbest(x.rs[r], x.scale);
    }

    clock_edge(top);
    ++now;
    if (fail.mismatches > 1000) break;
    const bool busy = !queue.empty() || !accepted.empty() || offering ||
                      std::any_of(th.begin(), th.end(), [](const Thread& x) { return x.want || x.active; });
    if (stop_new && !busy) break;
  }
  if (now >= limit) fail.protocol_error("run did not finish in " + std::to_string(limit) + " cycles (stuck?)");
  if (bubbles) fail.protocol_error("cycles without a read while rays were owed: " + std::to_string(bubbles), bubbles);
  if (ref.node_step_disagreements)
    fail.mismatch("visit", "P = 1: the fold disagrees with bvh::node_step " + std::to_string(ref.node_step_disagreements) +
                               " times", replay);
  top->final();

  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const bool latency_ok = results == 0 || (min_lat == L + 3 && min_first == 1);
  const bool pass = fail.mismatches == 0 && results > 0 && latency_ok;
  std::printf("tu_ctrl_cosim: %llu visits, %llu node steps (%llu reads), %llu cycles, %llu resets; read mismatches %llu, "
              "result mismatches %llu, ready mismatches %llu; first read >= accept + %llu, result - last read >= %llu "
              "(exactly %u in %llu visits), bubbles %llu, cycles with req_ready_o low %llu, max visits in flight %llu",
              (unsigned long long)results, (unsigned long long)steps_done, (unsigned long long)reads,
              (unsigned long long)now, (unsigned long long)reset_count, (unsigned long long)read_mm,
              (unsigned long long)result_mm, (unsigned long long)ready_mm, (unsigned long long)min_first,
              (unsigned long long)min_lat, L + 3, (unsigned long long)exact_lat, (unsigned long long)bubbles,
              (unsigned long long)ready_low, (unsigned long long)max_credit);
  if (bvh_mode)
    std::printf("; BVH %zu nodes depth %u: %llu packets, %llu rays checked against bvh::trace, %llu leaf visits, "
                "%llu record differences",
                scene.bvh.nodes.size(), scene.bvh.depth, (unsigned long long)packets_done,
                (unsigned long long)rays_checked, (unsigned long long)leaf_visits, (unsigned long long)record_diffs);
  std::printf("; results: %llu pops, %llu pushes, %llu near child 1, %llu leaders after the first ray",
              (unsigned long long)ref.pops, (unsigned long long)ref.pushes, (unsigned long long)ref.near_child1,
              (unsigned long long)ref.late_leaders);
  std::printf("; %llu mismatches, %.1f s: %s\n", (unsigned long long)fail.mismatches, secs, pass ? "PASS" : "FAIL");

  if (!args.json.empty()) {
    JsonObject prm, opts, ops, units, tuc;
    prm.u64("Threads", kThreads).u64("P", P).u64("AddStages", cfg::kIuAddStages).u64("MulStages", cfg::kIuMulStages)
        .u64("TagBits", kTagBits).u64("Latency", L);
    opts.u64("random", n_steps).u64("gap_pct", gap_pct).u64("stall_pct", stall_pct).u64("tbest_pct", tbest_pct)
        .boolean("flood", flood).u64("resets", resets).u64("bvh_triangles", bvh_tris).u64("bug", bug);
    ops.obj("step", op_result(reads, read_mm)).obj("visit", op_result(results, result_mm + ready_mm));
    if (bvh_mode) ops.obj("record", op_result(rays_checked, record_diffs + step_count_diffs));
    tuc.obj("latency", measured(results ? double(min_lat) : -1.0, L + 3))
        .obj("first_read", measured(results ? double(min_first) : -1.0, 1))
        .obj("cycles_per_request", measured(bubbles == 0 && reads ? 1.0 : (reads ? double(reads + bubbles) / reads : -1.0), 1));
    units.obj("tu_ctrl", tuc);
    JsonObject out = result_head("tu_ctrl_cosim", "trisect_tu_ctrl", argc, argv, seed, xrand, prm, opts, ops);
    result_failures(out, fail, reads + results + (bvh_mode ? rays_checked : 0), &units);
    out.u64("node_steps", steps_done).u64("visits", results).u64("cycles", now).u64("resets_done", reset_count)
        .u64("bubbles", bubbles).u64("ready_low_cycles", ready_low).u64("max_visits_in_flight", max_credit)
        .u64("exact_latency_visits", exact_lat).u64("order_errors", order_errors)
        .u64("packets", packets_done).u64("rays_checked", rays_checked).u64("leaf_visits", leaf_visits)
        .u64("record_differences", record_diffs).u64("node_steps_model", ref.steps)
        .obj("coverage", JsonObject().u64("pops", ref.pops).u64("pushes", ref.pushes)
                             .u64("near_child_1", ref.near_child1).u64("late_leaders", ref.late_leaders))
        .num("seconds", secs).boolean("pass", pass);
    if (!write_json(args.json, out)) return 2;
  }
  return pass ? 0 : 1;
}
