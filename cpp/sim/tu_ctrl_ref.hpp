// Cycle model of the traversal control around the node step (rtl/trisect_tu_ctrl.sv,
// docs/rtl.md "Traversal control"), header-only and free of Verilator so that cpp/sim can
// reuse it. Results on the reference arithmetic: per ray the two slab tests of
// bvh::slab_test<fp::RefArith> (for P = 1 also checked against bvh::node_step), folded as
// cpp/sim/sim.cpp Phase::kStepped does.
//
// Usage, one iteration per clock cycle:
//   TuCtrlRef m(params);
//   const TuCtrlRef::Out o = m.outputs();   // req_ready, the ray-state read, the result
//   in.rs = <ray state of the read m requested in the previous cycle>;
//   m.step(in);                             // the clock edge with this cycle's inputs
//
// Timing (docs/rtl.md): a visit accepted in cycle a is read from a + kReadAfterAccept at the
// earliest, one ray per cycle, visits in acceptance order; a ray's step enters the node step
// kStepAfterRead cycle after its read; the result is valid result_after_last_step() cycles
// after the visit's last step entered (L + 2), unless earlier results still wait.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <stdexcept>

#include "bvh/bvh.hpp"
#include "bvh/traverse.hpp"
#include "model/fp32.hpp"
#include "trisect_config.hpp"

namespace trisect::tu_ctrl {

using bits = fp::bits;
using A = fp::RefArith;

inline constexpr unsigned kMaxRays = 64;
inline constexpr unsigned kReadAfterAccept = 1;  // request in the visit store
inline constexpr unsigned kStepAfterRead = 1;    // the ray-state port's read cycle

struct Params {
  unsigned threads = cfg::kSimThreads;                          // Threads
  unsigned p = cfg::kSimPacketWidth * cfg::kSimPacketWidth;     // P, 1..64
  unsigned latency = cfg::kTraversalLatency;                    // trisect_tu_step
  // Deliberately wrong models (the harness's --bug): results one cycle late; ties to child 1.
  unsigned extra_delay = 0;
  bool tie_to_child1 = false;
};

// Cycles from the visit's last step entering the node step to its result valid: the node
// step, its registered outputs (collected there), the result store.
inline unsigned result_after_last_step(const Params& p) { return p.latency + 2; }

// One ray's constants and current best t, as the ray-state port delivers them.
struct RayIn {
  bits o[3] = {0, 0, 0}, inv[3] = {0, 0, 0};
  unsigned par = 0, free = 0;  // bit i = axis i
  bits tmin = 0, tbest = 0;
};

inline RayIn ray_in(const bvh::RayState<A>& rs, bits tbest) {
  RayIn r;
  for (int i = 0; i < 3; ++i) {
    r.o[i] = rs.o[i];
    r.inv[i] = rs.inv[i];
    r.par |= unsigned(rs.par[i]) << i;
    r.free |= unsigned(rs.free[i]) << i;
  }
  r.tmin = rs.tmin;
  r.tbest = tbest;
  return r;
}

inline bvh::RayState<A> ray_state(const RayIn& r) {
  bvh::RayState<A> rs{};
  rs.any_par = false;
  for (int i = 0; i < 3; ++i) {
    rs.o[i] = r.o[i];
    rs.inv[i] = r.inv[i];
    rs.par[i] = r.par >> i & 1u;
    rs.free[i] = r.free >> i & 1u;
    rs.any_par = rs.any_par || rs.par[i] || rs.free[i];
  }
  rs.tmin = r.tmin;
  rs.tmax = r.tbest;
  return rs;
}

struct Request {
  std::uint32_t tid = 0;
  bvh::Node node{};        // the 64-byte line (pad bytes are ignored)
  std::uint64_t mask = 0;  // bit r = ray r of the packet
  unsigned culled = 0;     // bit c = child c outside the packet frustum
};

struct Result {
  std::uint32_t tid = 0;
  bool near_valid = false;  // false: nothing visited, the thread pops
  std::uint32_t near_ref = 0;
  std::uint64_t near_mask = 0;
  bool push_valid = false;
  std::uint32_t push_ref = 0;
  std::uint64_t push_mask = 0;
  std::array<bits, kMaxRays> tnear{};  // ray r of push_mask: tnear of the far child; else 0
  bool operator==(const Result&) const = default;
};

constexpr bool empty_child(std::uint32_t ref) { return bvh::is_leaf(ref) && bvh::leaf_count(ref) == 0; }

// The node step of one ray (trisect_tu_step): visit bits, tnear of both children (of a
// skipped child: not used), near1.
struct StepOut {
  unsigned visit = 0;
  bits tnear[2] = {0, 0};
  bool near1 = false;
};

inline StepOut step_ray(const RayIn& r, const bvh::Node& node, unsigned skip, bool tie_to_child1 = false) {
  const bvh::RayState<A> rs = ray_state(r);
  StepOut s;
  for (int c = 0; c < 2; ++c) {
    if (skip >> c & 1u) continue;
    if (bvh::slab_test<A>(rs, node.box[c], r.tbest, s.tnear[c])) s.visit |= 1u << c;
  }
  s.near1 = s.visit == 3u && (tie_to_child1 ? fp::le(s.tnear[1], s.tnear[0]) : fp::lt(s.tnear[1], s.tnear[0]));
  return s;
}

class TuCtrlRef {
 public:
  struct In {
    bool req_valid = false;
    Request req;
    RayIn rs;  // data of the read requested in the previous cycle
    bool res_ready = false;
  };
  struct Out {
    bool req_ready = false;
    bool rs_req = false;
    std::uint32_t rs_tid = 0, rs_ray = 0;
    bool res_valid = false;
    Result res;  // all zero unless res_valid
  };

  explicit TuCtrlRef(const Params& p) : p_(p) {
    if (p.p < 1 || p.p > kMaxRays) throw std::invalid_argument("TuCtrlRef: P must be 1..64");
    if (p.threads < 1) throw std::invalid_argument("TuCtrlRef: Threads must be >= 1");
  }

  // Synchronous reset: every visit, step and result is dropped.
  void reset() {
    store_.clear();
    issued_ = 0;
    started_ = false;
    rem_ = 0;
    s_ = {};
    pipe_.clear();
    cm_[0] = cm_[1] = 0;
    lead_ = false;
    f_ = 0;
    seen_ = 0;
    out_.clear();
    credits_ = 0;
  }

  Out outputs() const {
    Out o;
    o.req_ready = credits_ < p_.threads;
    o.rs_req = issued_ < store_.size();
    if (o.rs_req) {
      o.rs_tid = store_[issued_].tid;
      o.rs_ray = unsigned(__builtin_ctzll(rem()));
    }
    o.res_valid = !out_.empty() && out_.front().visible <= cycle_;
    if (o.res_valid) o.res = out_.front().res;
    return o;
  }

  void step(const In& in) {
    const Out o = outputs();
    // The result taken this cycle.
    if (o.res_valid && in.res_ready) out_.pop_front();
    // Collect: the step that entered the node step L + 1 cycles ago.
    if (!pipe_.empty() && pipe_.front().at == cycle_) {
      collect(pipe_.front());
      pipe_.pop_front();
    }
    // Step stage: the ray read last cycle enters the node step with its data.
    if (s_.valid) {
      const Visit& v = store_.at(s_.visit - front_seq_);
      Flight fl;
      fl.at = cycle_ + p_.latency + 1;
      fl.ray = s_.ray;
      fl.last = s_.last;
      fl.out = step_ray(in.rs, v.node, v.skip, p_.tie_to_child1);
      if (p_.p == 1 && v.mask != 0) check_node_step(in.rs, v, fl.out);
      pipe_.push_back(fl);
      ++steps;
    }
    // Read stage.
    SStage next{};
    if (o.rs_req) {
      const std::uint64_t r = rem(), r_next = r & (r - 1);
      next = {true, front_seq_ + issued_, o.rs_ray, r_next == 0};
      if (r_next == 0) {
        ++issued_;
        started_ = false;
      } else {
        started_ = true;
        rem_ = r_next;
      }
    }
    s_ = next;
    // Acceptance.
    const bool accept = in.req_valid && o.req_ready;
    if (accept) {
      Visit v;
      v.tid = in.req.tid;
      v.node = in.req.node;
      v.mask = in.req.mask & ray_mask();
      v.culled = in.req.culled & 3u;
      v.steps = v.mask ? v.mask : 1;
      v.skip = (v.culled | (empty_child(v.node.child[0]) ? 1u : 0u) | (empty_child(v.node.child[1]) ? 2u : 0u) |
                (v.mask ? 0u : 3u));
      store_.push_back(v);
      ++accepted;
    }
    credits_ += unsigned(accept) - unsigned(o.res_valid && in.res_ready);
    ++cycle_;
  }

  std::uint64_t cycle() const { return cycle_; }
  unsigned visits_in_flight() const { return credits_; }  // accepted, result not yet taken
  // Rays of accepted visits not yet read (a visit accepted this cycle counts from the next).
  std::uint64_t reads_pending() const {
    std::uint64_t n = 0;
    for (std::size_t i = issued_; i < store_.size(); ++i)
      n += __builtin_popcountll(i == issued_ ? rem() : store_[i].steps);
    return n;
  }

  std::uint64_t steps = 0, visits = 0, accepted = 0;
  std::uint64_t node_step_disagreements = 0;  // P = 1: the fold against bvh::node_step
  // Coverage: results that pop, that push, whose near child is child 1, whose leader is not
  // the visit's first ray.
  std::uint64_t pops = 0, pushes = 0, near_child1 = 0, late_leaders = 0;

 private:
  struct Visit {
    std::uint32_t tid = 0;
    bvh::Node node{};
    std::uint64_t mask = 0, steps = 0;  // steps: the rays read (ray 0 for a mask of 0)
    unsigned culled = 0, skip = 0;
  };
  struct SStage {
    bool valid = false;
    std::uint64_t visit = 0;  // sequence number
    unsigned ray = 0;
    bool last = false;
  };
  struct Flight {
    std::uint64_t at = 0;  // cycle of collection
    unsigned ray = 0;
    bool last = false;
    StepOut out;
  };
  struct Pending {
    std::uint64_t visible = 0;
    Result res;
  };

  std::uint64_t ray_mask() const { return p_.p == 64 ? ~0ull : (1ull << p_.p) - 1; }
  std::uint64_t rem() const { return started_ ? rem_ : store_[issued_].steps; }

  void collect(const Flight& fl) {
    const StepOut& s = fl.out;
    if (!lead_ && s.visit) {
      lead_ = true;
      f_ = s.visit == 3u ? (s.near1 ? 1 : 0) : (s.visit & 1u ? 0 : 1);
      late_leaders += seen_ > 0;
    }
    ++seen_;
    for (int c = 0; c < 2; ++c)
      if (s.visit >> c & 1u) cm_[c] |= 1ull << fl.ray;
    if (lead_) tn_[fl.ray] = s.tnear[1 - f_];
    if (!fl.last) return;
    if (store_.empty() || issued_ == 0) throw std::logic_error("TuCtrlRef: a result with no visit issued");
    const Visit& v = store_.front();
    Result r;
    r.tid = v.tid;
    if (lead_) {
      const int f = f_, sc = 1 - f_;
      r.near_valid = true;
      r.near_ref = v.node.child[f];
      r.near_mask = cm_[f];
      if (cm_[sc]) {
        r.push_valid = true;
        r.push_ref = v.node.child[sc];
        r.push_mask = cm_[sc];
        for (std::uint64_t m = cm_[sc]; m; m &= m - 1) r.tnear[__builtin_ctzll(m)] = tn_[__builtin_ctzll(m)];
      }
    }
    out_.push_back({cycle_ + 1 + p_.extra_delay, r});
    pops += !r.near_valid;
    pushes += r.push_valid;
    near_child1 += r.near_valid && f_ == 1;
    seen_ = 0;
    store_.pop_front();
    ++front_seq_;
    --issued_;
    cm_[0] = cm_[1] = 0;
    lead_ = false;
    f_ = 0;
    ++visits;
  }

  // P = 1: the functional renderer's node step must make the same decision.
  void check_node_step(const RayIn& in, const Visit& v, const StepOut& s) {
    const bvh::NodeStep<A> ns = bvh::node_step<A>(ray_state(in), v.node, in.tbest, v.culled);
    const int count = __builtin_popcount(s.visit);
    bool ok = ns.count == count;
    if (ok && count >= 1) {
      const int f = count == 2 ? (s.near1 ? 1 : 0) : (s.visit & 1u ? 0 : 1);
      ok = ns.first == v.node.child[f];
      if (count == 2) ok = ok && ns.second == v.node.child[1 - f] && ns.tnear_second == s.tnear[1 - f];
    }
    node_step_disagreements += !ok;
  }

  Params p_;
  std::uint64_t cycle_ = 0;
  std::deque<Visit> store_;
  std::uint64_t front_seq_ = 0;  // sequence number of store_.front()
  std::size_t issued_ = 0;       // visits of store_ whose rays are all read
  bool started_ = false;
  std::uint64_t rem_ = 0;
  SStage s_;
  std::deque<Flight> pipe_;
  std::uint64_t cm_[2] = {0, 0};
  bool lead_ = false;
  int f_ = 0;
  unsigned seen_ = 0;  // results of the visit collected so far
  std::array<bits, kMaxRays> tn_{};
  std::deque<Pending> out_;
  unsigned credits_ = 0;
};

}  // namespace trisect::tu_ctrl
