// The unit engine (sim/unit.hpp): one iteration of the loop is one clock cycle of
// rtl/trisect_rtu.sv. Cycle 0 is FStart (the generator's and the result writer's start_i).
// Inside a cycle every decision is taken from the registers at its start, as the RTL's
// combinational logic does; the memory port sees the reads in its arbitration order (stack
// refill, node, index, vertex cache), then every block is clocked and the threads move to
// their next state, entering the queues in thread order.
#include "sim/unit.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <deque>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "sim/cache.hpp"
#include "sim/dram.hpp"
#include "sim/frustum_ref.hpp"
#include "sim/leaf_ref.hpp"
#include "sim/raygen_ref.hpp"
#include "sim/result_ref.hpp"
#include "sim/stack_ref.hpp"
#include "sim/stats.hpp"
#include "sim/tu_ctrl_ref.hpp"
#include "trisect_unit_config.hpp"

namespace trisect::sim {

namespace {
constexpr unsigned kBeatBytes = 32;  // MemDataWidth 256 of trisect_rtu
}  // namespace

std::string unit_engine_unsupported(const SimConfig& cfg) {
  if (cfg.sim.units != 1) return "sim.units > 1";
  if (cfg.sim.traversal_units != 1) return "sim.traversal_units > 1";
  if (cfg.sim.leaf_overlap) return "sim.leaf_overlap";
  if (cfg.sim.threads < 1 || cfg.sim.threads > 64) return "sim.threads outside 1..64";
  // The geometry limits of the RTL's blocks beyond what the simulator validates (each is an
  // elaboration error there: trisect_cache, trisect_sched, trisect_stack).
  for (const auto& [name, c] : {std::pair<const char*, const CacheConfig&>{"cache.node", cfg.cache.node},
                                {"cache.index", cfg.cache.index}, {"cache.vertex", cfg.cache.vertex}}) {
    if (c.line_bytes < kBeatBytes)
      return std::string(name) + ".line_bytes < " + std::to_string(kBeatBytes) + " (a line is whole memory beats)";
    if (c.banks > cache_sets(c))
      return std::string(name) + ".banks > its " + std::to_string(cache_sets(c)) + " sets (a bank holds whole sets)";
  }
  if (cfg.cache.node.line_bytes < 64) return "cache.node.line_bytes < 64 (a BVH node is one line)";
  if (!std::has_single_bit(cfg.sim.stack_entries)) return "sim.stack_entries not a power of two";
  return "";
}

std::string rtl_unsupported(const SimConfig& cfg) {
  std::string why = unit_engine_unsupported(cfg);
  // The unit engine models it; trisect_sched stops at elaboration (trisect_sram's Words >= 2).
  if (why.empty() && cfg.sim.threads * cfg.packet_rays() < 2)
    why = "one ray in flight in all (sim.threads x rays per packet = 1; the scheduler's ray-state stores "
          "have a word per ray and need two)";
  return why;
}

namespace {

using bits = fp::bits;
using R = fp::RefArith;
using H = fp::HostArith;

constexpr std::uint64_t kImageBase = 0x10000;  // trisect.hw.frame IMAGE_BASE
constexpr std::uint64_t kPage = 4096;
constexpr unsigned kWrOrderDepth = 4;          // trisect_mem_port WrOrderDepth (default)
constexpr bits kPosInf = 0x7f800000u;

std::uint64_t up(std::uint64_t x, std::uint64_t a) { return (x + a - 1) / a * a; }

// The DRAM latency in cycles, at least one: the unit's memory port (and the frame harness's
// AXI memory) answers a request in a later cycle than the one that issued it.
std::uint32_t port_latency(const SimConfig& cfg) {
  const std::uint32_t lat = cfg.dram_latency_cycles();
  if (lat < 1) {
    std::ostringstream m;
    m << "dram.latency_ns = " << cfg.dram.latency_ns << " is no cycle at " << cfg.sim.clock_mhz
      << " MHz; the unit's memory port answers a cycle later at the earliest: give dram.latency_ns > 0 (up to "
      << 1000.0 / cfg.sim.clock_mhz << " ns is one cycle)";
    throw std::invalid_argument(m.str());
  }
  return lat;
}

// trisect_mem_port in front of the frame harness's memory (verif/axi_mem.hpp, no jitter).
// Reads: AR in cycle a_i = max(n_i, a_{i-1} + 1) in request order (cycle, then reader
// index), the Dram read at a_i, beats on the one R channel in AR order (docs/memory.md
// "Timing against the simulator's Dram", rule 2), usable the cycle after the last beat.
// Writes: the lowest-index writer's command when the order queue has room, beats of the
// order queue's head writer, each burst committed the cycle after its last beat is taken,
// B `latency` cycles after the commit, one B per cycle in commit order.
class MemPort {
 public:
  MemPort(std::uint32_t latency, std::uint64_t cap_mb) : dram_(latency, cap_mb), lat_(latency) {}

  struct RBeat {
    std::uint64_t cycle, addr;
    bool last;
  };
  // A read of `bytes` (whole beats) requested in cycle `now`; returns the usable cycle. The
  // beats' cycles are appended to *beats when given (the stack's refills need their data).
  std::uint64_t read(std::uint64_t now, std::uint32_t bytes, std::uint64_t addr = 0,
                     std::deque<RBeat>* beats = nullptr) {
    const std::uint64_t a = std::max(now, next_ar_);
    next_ar_ = a + 1;
    const std::uint64_t d = dram_.read(a, bytes);
    const unsigned n = bytes / kBeatBytes;
    std::uint64_t s = 0;
    for (unsigned j = 0; j < n; ++j) {
      const std::uint64_t bt = std::max(d + j, a + lat_ + j + n) - n;
      s = std::max(bt, j ? s + 1 : r_free_);
      if (beats) beats->push_back({s, addr + std::uint64_t(j) * kBeatBytes, j + 1 == n});
    }
    r_free_ = s + 1;
    read_bytes += bytes;
    ++reads;
    return s + 1;
  }

  // Write side, one cycle: the writers' command / data valid (from their registers) give the
  // readies of this cycle; done[w] is a B of writer w in this cycle.
  struct WrOut {
    bool req_ready[2] = {false, false}, data_ready[2] = {false, false}, done[2] = {false, false};
  };
  WrOut write_outputs(std::uint64_t now, const bool req_valid[2]) const {
    WrOut o;
    if (wo_.size() < kWrOrderDepth) {
      for (unsigned w = 0; w < 2; ++w)
        if (req_valid[w]) {
          o.req_ready[w] = true;
          break;
        }
    }
    if (!wo_.empty()) o.data_ready[wo_.front().w] = true;
    if (!b_.empty() && b_.front().first == now) o.done[b_.front().second] = true;
    return o;
  }
  // The edge: a command of writer cmd_w (len + 1 beats), a beat of the head writer.
  void write_clock(std::uint64_t now, const WrOut& o, const bool req_valid[2], const unsigned len[2],
                   const bool data_valid[2]) {
    if (!b_.empty() && b_.front().first == now) b_.pop_front();
    bool take = false;
    unsigned owner = 0;
    if (!wo_.empty()) {
      owner = wo_.front().w;
      take = data_valid[owner];
    }
    if (take) {
      if (++wo_.front().taken == wo_.front().len + 1) {
        const std::uint64_t due = now + 1 + lat_;
        b_.push_back({b_.empty() ? due : std::max(due, last_b_ + 1), owner});
        last_b_ = b_.back().first;
        wo_.pop_front();
      }
    }
    for (unsigned w = 0; w < 2; ++w)
      if (o.req_ready[w] && req_valid[w]) wo_.push_back({w, len[w], 0});
  }
  bool write_idle() const { return wo_.empty() && b_.empty(); }

  std::uint64_t read_bytes = 0, reads = 0;
  Dram& dram() { return dram_; }

 private:
  struct Burst {
    unsigned w, len, taken;
  };
  Dram dram_;
  std::uint64_t lat_;
  std::uint64_t next_ar_ = 0, r_free_ = 0;
  std::deque<Burst> wo_;
  std::deque<std::pair<std::uint64_t, unsigned>> b_;
  std::uint64_t last_b_ = 0;
};

// Sparse memory of beats (the stack's spill area).
class BeatMem {
 public:
  void write(std::uint64_t addr, const std::vector<std::uint32_t>& data, const std::vector<std::uint32_t>& strb) {
    auto& b = m_[addr / kBeatBytes];
    for (unsigned k = 0; k < kBeatBytes; ++k)
      if (strb[k / 32] >> (k % 32) & 1u) b[k] = std::uint8_t(data[k / 4] >> (8 * (k % 4)));
  }
  std::vector<std::uint32_t> read(std::uint64_t addr) const {
    std::vector<std::uint32_t> w(kBeatBytes / 4, 0);
    auto it = m_.find(addr / kBeatBytes);
    if (it != m_.end())
      for (unsigned k = 0; k < kBeatBytes; ++k) w[k / 4] |= std::uint32_t(it->second[k]) << (8 * (k % 4));
    return w;
  }

 private:
  std::unordered_map<std::uint64_t, std::array<std::uint8_t, kBeatBytes>> m_;
};

enum St : std::uint8_t {
  TFree, TLoad, TNodeQ, TNodeWait, TTuQ, TStep, TCullQ, TCullWait, TLeafQ, TLeafWait, TIuQ, TTest, TPopQ,
  TPopWait, TFinQ, TFin
};
// The queue of a state (-1: none).
constexpr int queue_of(St s) {
  switch (s) {
    case TNodeQ: return 0;
    case TTuQ: return 1;
    case TLeafQ: return 2;
    case TIuQ: return 3;
    case TPopQ: return 4;
    case TFinQ: return 5;
    case TCullQ: return 6;
    default: return -1;
  }
}
constexpr int kQNode = 0, kQTu = 1, kQLeaf = 2, kQIu = 3, kQPop = 4, kQFin = 5, kQCull = 6;

struct Thread {
  St st = TFree;
  std::uint32_t ref = 0;
  std::uint64_t mask = 0;
  std::uint32_t ray0 = 0, nrays = 0;  // into packet_rays_
  std::uint32_t wp = 0;               // rays per packet row
  std::uint64_t arrive = 0;           // TNodeWait: the cycle the line arrives
  std::uint64_t start = 0;
  // frustum culling (trisect_sched's fr_q, fok_q, fbusy_q, probed_q, inprobe_q, culled_q)
  model::Frustum fr{};
  bool fok = false, fbusy = false, probed = false, inprobe = false;
  unsigned culled = 0;
};

struct IuReq {
  std::uint32_t tid, ray, prim;
  bool last;
  bool cull = false;  // a culling request of child `ray`
};

class Unit {
 public:
  Unit(const bvh::Bvh& bvh, const std::vector<model::Ray>& rays, std::uint32_t w, std::uint32_t h, const SimConfig& cfg)
      : bvh_(bvh), rays_(rays), w_(w), h_(h), cfg_(cfg), T_(cfg.sim.threads), P_(cfg.packet_rays()),
        layout_(make_layout(bvh, cfg, w, h)), mem_(port_latency(cfg), cfg.dram_millibytes_per_cycle()),
        node_(cfg.cache.node, mem_.dram()), index_(cfg.cache.index, mem_.dram()), vertex_(cfg.cache.vertex, mem_.dram()),
        raygen_(raygen_params(cfg)), tu_(tu_params(cfg)), stack_(stack_geometry(cfg)),
        writer_(result::Params{}),
        leaf_(leaf_params(cfg, bvh, layout_), [this](unsigned which, std::uint64_t now, std::uint64_t addr) {
          return (which == 0 ? index_ : vertex_).access(now, addr);
        }, [this](std::uint64_t tri, unsigned k) { return bvh_.tri_indices[3 * tri + k]; }) {
    node_.set_reader([this](std::uint64_t now, std::uint32_t bytes) { return mem_.read(now, bytes); });
    index_.set_reader([this](std::uint64_t now, std::uint32_t bytes) { return mem_.read(now, bytes); });
    vertex_.set_reader([this](std::uint64_t now, std::uint32_t bytes) { return mem_.read(now, bytes); });
    th_.resize(T_);
    state_.resize(rays.size());
    hits_.assign(rays.size(), bvh::HitRecord{});
    make_packets();
  }

  SimResult run(const Progress& progress, const Interrupt& interrupt);

 private:
  struct Layout {
    std::uint64_t node_base = 0, index_base = 0, vertex_base = 0, stack_base = 0, result_base = 0;
  };
  static Layout make_layout(const bvh::Bvh& b, const SimConfig& cfg, std::uint32_t w, std::uint32_t h);
  static raygen::Params raygen_params(const SimConfig& cfg) {
    raygen::Params p;
    p.lanes = cfg::kRaygenLanes;
    p.packet_width = cfg.sim.packet_width;
    p.tile = cfg.render.tile;
    p.add_stages = cfg.iu.add_stages;
    p.mul_stages = cfg.iu.mul_stages;
    p.rec_stages = cfg.iu.rec_stages;
    return p;
  }
  static tu_ctrl::Params tu_params(const SimConfig& cfg) {
    tu_ctrl::Params p;
    p.threads = cfg.sim.threads;
    p.p = cfg.packet_rays();
    p.latency = cfg.tu_latency();
    return p;
  }
  static verif::stack::Geometry stack_geometry(const SimConfig& cfg) {
    verif::stack::Geometry g;
    g.threads = cfg.sim.threads;
    g.p = cfg.packet_rays();
    g.on_chip = cfg.sim.stack_entries;
    g.depth = cfg.traversal.stack_depth;
    g.data_width = kBeatBytes * 8;
    g.tag_bits = 1;
    g.refills_out = 4;
    return g;
  }
  static verif::leaf::LeafParams leaf_params(const SimConfig& cfg, const bvh::Bvh& b, const Layout& l) {
    verif::leaf::LeafParams p;
    p.threads = cfg.sim.threads;
    p.max_leaf = cfg::kBvhMaxLeafSize;
    p.slots = cfg::kLeafSlots;
    p.index_line = cfg.cache.index.line_bytes;
    p.vertex_line = cfg.cache.vertex.line_bytes;
    p.index_base = l.index_base;
    p.vertex_base = l.vertex_base;
    p.vertex_count = std::uint32_t(b.vertices.size() / 3);
    return p;
  }

  void make_packets();
  tu_ctrl::RayIn ray_in(std::uint32_t tid, std::uint32_t r) const {
    const std::uint32_t id = packet_rays_[th_[tid].ray0 + r];
    return tu_ctrl::ray_in(state_[id], tbest(id));
  }
  bits tbest(std::uint32_t id) const { return hits_[id].hit ? hits_[id].t : state_[id].tmax; }
  St visit(std::uint32_t ref) const {
    if (!bvh::is_leaf(ref)) {
      if (ref >= bvh_.nodes.size()) throw std::logic_error("unit engine: node reference beyond the scene");
      return TNodeQ;
    }
    const std::uint32_t n = bvh::leaf_count(ref);
    if (n == 0 || n > cfg::kBvhMaxLeafSize || bvh::leaf_first(ref) + n > bvh_.tri_indices.size() / 3)
      throw std::logic_error("unit engine: bad leaf reference");
    return TLeafQ;
  }

  const bvh::Bvh& bvh_;
  const std::vector<model::Ray>& rays_;
  std::uint32_t w_, h_;
  SimConfig cfg_;
  std::uint32_t T_, P_;

 public:
  Layout layout_;

 private:
  MemPort mem_;
  Cache node_, index_, vertex_;
  raygen::CycleModel raygen_;
  tu_ctrl::TuCtrlRef tu_;
  verif::stack::StackRef stack_;
  result::WriterRef writer_;
  verif::leaf::LeafFetchRef leaf_;
  BeatMem spill_mem_;
  std::deque<MemPort::RBeat> refill_beats_;
  std::deque<std::uint64_t> spill_cmds_;  // spill bursts commanded, their beats not all taken
  unsigned spill_beat_ = 0;

  std::vector<Thread> th_;
  std::vector<std::uint32_t> packet_rays_, packet_first_, packet_count_;
  std::vector<bvh::RayState<R>> state_;
  std::vector<bvh::HitRecord> hits_;
};

Unit::Layout Unit::make_layout(const bvh::Bvh& b, const SimConfig& cfg, std::uint32_t w, std::uint32_t h) {
  // trisect.hw.frame.layout: the three arrays, the stack spill area and the result buffer,
  // each on its own 4 KB pages from IMAGE_BASE.
  Layout l;
  std::uint64_t a = kImageBase;
  const std::uint64_t sizes[3] = {b.nodes.size() * cfg::kBvhNodeBytes, (b.tri_indices.size() / 3) * cfg::kBvhIndexBytes,
                                  (b.vertices.size() / 3) * cfg::kBvhVertexBytes};
  std::uint64_t* bases[3] = {&l.node_base, &l.index_base, &l.vertex_base};
  for (int k = 0; k < 3; ++k) {
    *bases[k] = a;
    a = up(a + std::max<std::uint64_t>(1, sizes[k]), kPage);
  }
  l.stack_base = a;
  const unsigned p = cfg.packet_rays(), used = 4 + 4 * p + (p + 7) / 8;
  const std::uint64_t eb = std::bit_ceil(used);
  a = up(a + std::max<std::uint64_t>(1, std::uint64_t(cfg.sim.threads) * cfg.traversal.stack_depth * eb), kPage);
  l.result_base = a;
  (void)w;
  (void)h;
  return l;
}

void Unit::make_packets() {
  const std::uint32_t T = cfg_.render.tile, pw = cfg_.sim.packet_width;
  packet_rays_.reserve(rays_.size());
  for (std::uint32_t ty = 0; ty < h_; ty += T)
    for (std::uint32_t tx = 0; tx < w_; tx += T)
      for (std::uint32_t py = ty; py < std::min(ty + T, h_); py += pw)
        for (std::uint32_t px = tx; px < std::min(tx + T, w_); px += pw) {
          packet_first_.push_back(std::uint32_t(packet_rays_.size()));
          for (std::uint32_t y = py; y < std::min(py + pw, h_); ++y)
            for (std::uint32_t x = px; x < std::min(px + pw, w_); ++x) packet_rays_.push_back(y * w_ + x);
          packet_count_.push_back(std::uint32_t(packet_rays_.size()) - packet_first_.back());
        }
}

SimResult Unit::run(const Progress& progress, const Interrupt& interrupt) {
  const std::uint32_t T = T_, P = P_;
  const std::uint64_t total = rays_.size();
  std::array<std::deque<std::uint32_t>, 7> q;
  std::vector<St> st_d(T);

  // Frustum culling (trisect_rtu's Culling): a probe needs probe_min rays.
  const std::uint32_t probe_min = cfg::probe_min(cfg_.sim.cull_min_rays, cfg_.tu_latency());
  const bool culling = cfg::culling_built(cfg_.iu.cull, probe_min, cfg_.sim.packet_width) != 0;
  // SCENE_BOUND as the frame harness writes it (trisect.hw.frame): 0 would mean no culling.
  const model::Vec3 zero{0, 0, 0};
  const bool bound_ok = model::frustum_magnitude(zero, bvh_.bounds) != 0;
  const unsigned fb_latency = frustum::latency(cfg_.iu.add_stages, cfg_.iu.mul_stages);
  std::deque<std::uint32_t> fq;  // the builder's queue of threads
  bool fb_busy = false, fb_ok = false;
  std::uint64_t fb_done = 0;
  std::uint32_t fb_tid = 0;
  model::Frustum fb_planes{};
  std::uint64_t culls = 0, probes = 0, cull_skips = 0, culled_children = 0;

  // loader
  bool ld_active = false;
  std::uint32_t ld_tid_q = 0, ld_ray_q = 0;
  std::size_t next_packet = 0;
  // ray-state port: the read of the previous cycle
  bool rs_prev = false;
  std::uint32_t rs_prev_tid = 0, rs_prev_ray = 0;
  // stack port lock: 0 none, 1 push held, 2 pop held
  unsigned lock = 0;
  // IU feeder
  bool f_busy = false, f_s1 = false, f_hv = false, f_cull = false;
  std::uint32_t f_tid = 0, f_tri = 0;
  std::uint64_t f_rem = 0;
  IuReq f_s1_req{}, f_hold_req{};
  bool iu_phase = false;  // Fold 2: the cycle after an acceptance
  std::deque<std::pair<std::uint64_t, IuReq>> iu_pipe;          // results due
  std::deque<std::pair<std::uint64_t, std::uint32_t>> sc_pipe;  // leaf ends (scaled t written)
  const std::uint32_t iu_lat = cfg_.iu_latency(), mul_stages = cfg_.iu.mul_stages;
  // record sender
  bool s_busy = false, s_s1 = false, s_hv = false;
  std::uint32_t s_tid = 0, s_r = 0;
  struct SRec {
    std::uint32_t tid;
    bool last;
    result::Record rec;
  } s1_rec{}, hold_rec{};

  std::uint64_t steps = 0, iu_tests = 0, rays_in = 0, write_bytes = 0, result_hits = 0, pops = 0, pop_skips = 0,
                node_visits = 0, leaf_visits = 0, pushes = 0, thread_busy = 0, packets = 0;
  std::uint64_t rays_done = 0, next_report = total / 100 + 1;
  std::uint64_t end = 0;
  bool done = false;

  using Clock = std::chrono::steady_clock;
  const auto period = std::chrono::milliseconds(kInterruptPeriodMs);
  auto next_poll = Clock::now() + period;
  // A frame that runs past this is stuck: 20,000 cycles per ray at the fastest memory, plus
  // 400 slow-memory accesses (latency + one node line on the bus) per ray.
  const std::uint64_t access = cfg_.dram_latency_cycles() + 64000ull / cfg_.dram_millibytes_per_cycle() + 1;
  const std::uint64_t guard = (20000ull + 400ull * access) * total + 2000000ull + 1000ull * access;

  for (std::uint64_t now = 0; !done; ++now) {
    if (interrupt && (now & 255u) == 0 && Clock::now() >= next_poll) {
      interrupt();
      next_poll = Clock::now() + period;
    }
    if (now > guard) throw std::logic_error("unit engine: the frame does not end (hang guard)");
    for (std::uint32_t t = 0; t < T; ++t) st_d[t] = th_[t].st;

    // ---- outputs from registers ----
    const raygen::CycleModel::Outputs rg = raygen_.outputs();
    const tu_ctrl::TuCtrlRef::Out tuo = tu_.outputs();
    const result::WriterRef::Out wro = writer_.outputs();

    // ---- ray loader ----
    int free_tid = -1;
    int fq_push = -1;
    for (std::uint32_t t = 0; t < T; ++t)
      if (th_[t].st == TFree && !th_[t].fbusy) {
        free_tid = int(t);
        break;
      }
    const bool ray_ready = ld_active || free_tid >= 0;
    const bool ld_into = rg.valid && ray_ready;
    raygen_.clock(now == 0, w_, h_, ray_ready);
    if (ld_into) {
      const std::uint32_t tid = ld_active ? ld_tid_q : std::uint32_t(free_tid);
      Thread& t = th_[tid];
      const std::uint32_t r = ld_active ? ld_ray_q : 0;
      if (!ld_active) {
        if (next_packet >= packet_first_.size()) throw std::logic_error("unit engine: more packets than the frame has");
        t.ray0 = packet_first_[next_packet];
        t.nrays = packet_count_[next_packet];
        ++next_packet;
        ++packets;
        t.ref = 0;
        t.mask = rg.ray.count >= 64 ? ~0ull : (1ull << rg.ray.count) - 1;
        t.start = now;
        t.wp = std::min<std::uint32_t>(w_ - rg.ray.x, cfg_.sim.packet_width);
        t.fok = false;
        t.probed = false;
        t.culled = 0;
        if (rg.ray.count != t.nrays) throw std::logic_error("unit engine: packet size differs from the generator's");
      }
      const std::uint32_t id = packet_rays_[t.ray0 + r];
      if (id != rg.ray.y * w_ + rg.ray.x) throw std::logic_error("unit engine: ray order differs from the generator's");
      state_[id] = bvh::setup_ray<R>(rays_[id]);
      hits_[id] = bvh::HitRecord{};
      ++rays_in;
      if (rg.ray.last) st_d[tid] = visit(0);
      else st_d[tid] = TLoad;
      if (rg.ray.last && culling && t.wp >= 2 && t.nrays > t.wp && bound_ok) {
        t.fbusy = true;
        fq_push = int(tid);
      }
      ld_active = !rg.ray.last;
      ld_tid_q = tid;
      ld_ray_q = r + 1;
    }

    // ---- stack port (request: the visit result's push, or the pop queue's head) ----
    const bool res_probe = culling && tuo.res_valid && th_[tuo.res.tid].inprobe;
    const bool push_want = tuo.res_valid && tuo.res.push_valid && !res_probe;
    const bool sel_push = lock == 1 || (lock == 0 && push_want);
    verif::stack::In sin;
    sin.base = layout_.stack_base;
    sin.req_valid = sel_push ? push_want : !q[kQPop].empty();
    sin.op = sel_push ? verif::stack::kPush : verif::stack::kPop;
    sin.tid = !sin.req_valid ? 0 : (sel_push ? tuo.res.tid : q[kQPop].front());
    const unsigned ewords = (32 + 33 * P + 31) / 32;
    sin.entry.assign(ewords, 0);
    if (sin.req_valid && sel_push) {
      auto set_bits = [&](unsigned pos, std::uint64_t v, unsigned n) {
        for (unsigned k = 0; k < n; ++k)
          if (v >> k & 1u) sin.entry[(pos + k) / 32] |= 1u << ((pos + k) % 32);
      };
      set_bits(0, tuo.res.push_ref, 32);
      for (unsigned r = 0; r < P; ++r) set_bits(32 + 32 * r, tuo.res.tnear[r], 32);
      set_bits(32 + 32 * P, tuo.res.push_mask, P);
    }
    sin.rd_req_ready = true;
    if (!refill_beats_.empty() && refill_beats_.front().cycle == now) {
      sin.rd_valid = true;
      sin.rd_done = refill_beats_.front().last;
      sin.rd_data = spill_mem_.read(refill_beats_.front().addr);
      refill_beats_.pop_front();
    } else {
      sin.rd_data.assign(kBeatBytes / 4, 0);
    }
    const verif::stack::Out so = stack_.outputs(sin);
    const bool st_fire = sin.req_valid && so.req_ready;
    const bool push_fire = st_fire && sel_push;
    if (st_fire && !sel_push) {
      const std::uint32_t tid = q[kQPop].front();
      q[kQPop].pop_front();
      st_d[tid] = TPopWait;
      ++pops;
    }
    if (push_fire) ++pushes;
    lock = (sin.req_valid && !so.req_ready) ? (sel_push ? 1 : 2) : 0;
    // reader 0: the refill burst
    if (so.rd_req_valid) {
      const std::uint32_t rb = stack_.geometry().refill_bytes();
      mem_.read(now, rb, so.rd_req_addr * rb, &refill_beats_);
    }
    // the pop response (registered in the stack)
    if (so.rsp_valid) {
      const std::uint32_t tid = so.rsp_tid;
      Thread& t = th_[tid];
      if (t.st != TPopWait) throw std::logic_error("unit engine: pop response for a thread not waiting");
      if (so.rsp_empty) {
        st_d[tid] = TFinQ;
      } else {
        auto get_bits = [&](unsigned pos, unsigned n) {
          std::uint64_t v = 0;
          for (unsigned k = 0; k < n; ++k) v |= std::uint64_t(so.rsp_entry[(pos + k) / 32] >> ((pos + k) % 32) & 1u) << k;
          return v;
        };
        const std::uint32_t ref = std::uint32_t(get_bits(0, 32));
        const std::uint64_t emask = get_bits(32 + 32 * P, P);
        std::uint64_t vis = 0;
        for (std::uint64_t m = emask; m; m &= m - 1) {
          const unsigned r = std::countr_zero(m);
          const bits tn = bits(get_bits(32 + 32 * r, 32));
          if (bvh::pop_visit<R>(tn, tbest(packet_rays_[t.ray0 + r]))) vis |= 1ull << r;
        }
        if (vis) {
          t.ref = ref;
          t.mask = vis;
          t.probed = false;
          t.culled = 0;
          st_d[tid] = visit(ref);
        } else {
          st_d[tid] = TPopQ;
          ++pop_skips;
        }
      }
    }

    // ---- node fetch (reader 1) ----
    if (!q[kQNode].empty()) {
      const std::uint32_t tid = q[kQNode].front();
      const Cache::Access a = node_.access(now, layout_.node_base + std::uint64_t(th_[tid].ref) * cfg::kBvhNodeBytes);
      if (a.accepted()) {
        q[kQNode].pop_front();
        th_[tid].arrive = a.ready;
        st_d[tid] = TNodeWait;
      }
    }

    // ---- leaf fetch (readers 2, 3) ----
    {
      const bool lreq = !q[kQLeaf].empty();
      const bool lready = leaf_.ready();
      const std::uint32_t lt = lreq ? q[kQLeaf].front() : 0;
      leaf_.step(now, lreq, lt, lreq ? bvh::leaf_first(th_[lt].ref) : 0, lreq ? bvh::leaf_count(th_[lt].ref) : 0);
      if (lreq && lready) {
        q[kQLeaf].pop_front();
        st_d[lt] = TLeafWait;
        ++leaf_visits;
      }
      if (leaf_.done_valid) {
        const std::uint32_t tid = leaf_.done.thread;
        if (th_[tid].st != TLeafWait || leaf_.done.err) throw std::logic_error("unit engine: unexpected leaf done");
        st_d[tid] = TIuQ;
      }
    }

    // ---- into trisect_tu_ctrl ----
    {
      int arr_tid = -1;
      for (std::uint32_t t = 0; t < T; ++t)
        if (th_[t].st == TNodeWait && th_[t].arrive == now) {
          if (arr_tid < 0) arr_tid = int(t);
          st_d[t] = TTuQ;
        }
      const bool tq_valid = !q[kQTu].empty();
      tu_ctrl::TuCtrlRef::In tin;
      tin.req_valid = tq_valid || arr_tid >= 0;
      if (tin.req_valid) {
        const std::uint32_t tid = tq_valid ? q[kQTu].front() : std::uint32_t(arr_tid);
        Thread& t = th_[tid];
        // A leader probe: the lowest ray alone (trisect_sched tu_probe).
        const bool probe = culling && t.fok && std::uint32_t(std::popcount(t.mask)) >= probe_min && !t.probed;
        tin.req.tid = tid;
        tin.req.node = bvh_.nodes[t.ref];
        tin.req.mask = probe ? t.mask & (~t.mask + 1) : t.mask;
        tin.req.culled = t.culled;
        if (tuo.req_ready) {
          st_d[tid] = TStep;
          if (tq_valid) q[kQTu].pop_front();
          ++node_visits;
          t.inprobe = probe;
          if (probe) {
            t.probed = true;
            ++probes;
          }
        }
      }
      if (rs_prev) tin.rs = ray_in(rs_prev_tid, rs_prev_ray);
      tin.res_ready = tuo.res_valid && (!tuo.res.push_valid || res_probe || push_fire);
      if (tin.res_ready && res_probe) {
        // the leader visits a child: the whole visit; none: the IU culls both children
        if (th_[tuo.res.tid].st != TStep) throw std::logic_error("unit engine: probe result for a thread not stepping");
        st_d[tuo.res.tid] = tuo.res.near_valid ? TTuQ : TCullQ;
      } else if (tin.res_ready) {
        Thread& t = th_[tuo.res.tid];
        if (t.st != TStep) throw std::logic_error("unit engine: visit result for a thread not stepping");
        if (tuo.res.near_valid) {
          t.ref = tuo.res.near_ref;
          t.mask = tuo.res.near_mask;
          t.probed = false;
          t.culled = 0;
          st_d[tuo.res.tid] = visit(t.ref);
        } else {
          st_d[tuo.res.tid] = TPopQ;
        }
      }
      tu_.step(tin);
      rs_prev = tuo.rs_req;
      rs_prev_tid = tuo.rs_tid;
      rs_prev_ray = tuo.rs_ray;
      steps += tuo.rs_req;
    }

    // ---- IU feeder, IU, results, scaled t ----
    {
      const bool iu_valid = f_hv || f_s1;
      const bool iu_ready = !iu_phase;
      const bool iu_acc = iu_valid && iu_ready;
      const IuReq cur = f_hv ? f_hold_req : f_s1_req;
      if (iu_acc) {
        iu_pipe.push_back({now + iu_lat, cur});
        if (cur.cull) ++culls;
        else ++iu_tests;
      }
      const bool f_issue = f_busy && (!iu_valid || iu_acc);
      // a culling job: child 0, then child 1
      const std::uint32_t n = !f_busy ? 0 : f_cull ? 2 : bvh::leaf_count(th_[f_tid].ref);
      const bool f_last_issue = f_issue && f_tri + 1 == n && (f_cull || (f_rem & (f_rem - 1)) == 0);
      const bool cq_pop = !q[kQCull].empty() && !f_busy;
      const bool iq_pop = !q[kQIu].empty() && !f_busy && q[kQCull].empty();
      IuReq issued{};
      if (f_issue && f_cull) {
        issued = IuReq{f_tid, f_tri, 0, f_last_issue, true};
      } else if (f_issue) {
        const unsigned r = std::countr_zero(f_rem);
        issued = IuReq{f_tid, r, bvh::leaf_first(th_[f_tid].ref) + f_tri, f_last_issue};
      }
      if (iu_valid && !iu_acc) f_hold_req = cur;
      f_hv = iu_valid && !iu_acc;
      f_s1 = f_issue;
      if (f_issue) f_s1_req = issued;
      iu_phase = cfg_.iu.fold == 2 && iu_acc;
      if (cq_pop || iq_pop) {  // a culling job (ahead) or a leaf's tests
        auto& fq_in = q[cq_pop ? kQCull : kQIu];
        const std::uint32_t tid = fq_in.front();
        fq_in.pop_front();
        st_d[tid] = cq_pop ? TCullWait : TTest;
        f_busy = true;
        f_cull = cq_pop;
        f_tid = tid;
        f_rem = cq_pop ? 0 : th_[tid].mask;
        f_tri = 0;
      } else if (f_issue) {
        if (f_tri + 1 == n) {
          f_tri = 0;
          f_rem &= f_rem - 1;
        } else {
          ++f_tri;
        }
        if (f_last_issue) f_busy = false;
      }
      // results of this cycle (in request order)
      if (!iu_pipe.empty() && iu_pipe.front().first == now && iu_pipe.front().second.cull) {
        // a child box against the thread's planes; after child 1 the decision (r_out)
        const IuReq& rq = iu_pipe.front().second;
        Thread& t = th_[rq.tid];
        if (t.st != TCullWait) throw std::logic_error("unit engine: culling result for a thread not culling");
        const bvh::Node& node = bvh_.nodes[t.ref];
        if (model::cull_ref(t.fr, child_box(node, static_cast<int>(rq.ray))).outside) t.culled |= 1u << rq.ray;
        if (rq.ray == 1) {
          const unsigned out = t.culled | (~bvh::live_children(node) & 3u);  // culled or empty
          culled_children += std::popcount(t.culled);
          if (out == 3u) ++cull_skips;
          st_d[rq.tid] = out == 3u ? TPopQ : TTuQ;
        }
        iu_pipe.pop_front();
      } else if (!iu_pipe.empty() && iu_pipe.front().first == now) {
        const IuReq& rq = iu_pipe.front().second;
        const std::uint32_t id = packet_rays_[th_[rq.tid].ray0 + rq.ray];
        bvh::test_triangle<H>(bvh_, rays_[id], rq.prim, hits_[id]);
        sc_pipe.push_back({now + mul_stages, rq.last ? rq.tid : ~0u});
        iu_pipe.pop_front();
      }
      if (!sc_pipe.empty() && sc_pipe.front().first == now) {
        const std::uint32_t tid = sc_pipe.front().second;
        sc_pipe.pop_front();
        if (tid != ~0u) {
          if (th_[tid].st != TTest) throw std::logic_error("unit engine: leaf end for a thread not testing");
          st_d[tid] = TPopQ;
        }
      }
    }

    // ---- record sender, result writer, write port ----
    {
      const bool rec_valid = s_hv || s_s1;
      const SRec cur = s_hv ? hold_rec : s1_rec;
      const bool rec_fire = rec_valid && wro.rec_ready;
      const bool s_issue = s_busy && (!rec_valid || rec_fire);
      const bool s_last_issue = s_issue && s_r + 1 == th_[s_tid].nrays;
      const bool fq_pop = !q[kQFin].empty() && !s_busy;
      SRec issued{};
      if (s_issue) {
        const std::uint32_t id = packet_rays_[th_[s_tid].ray0 + s_r];
        const bvh::HitRecord& hr = hits_[id];
        issued.tid = s_tid;
        issued.last = s_last_issue;
        issued.rec.pixel = id;
        issued.rec.t = hr.hit ? hr.t : kPosInf;
        issued.rec.u = hr.hit ? hr.u : 0;
        issued.rec.v = hr.hit ? hr.v : 0;
        issued.rec.prim = hr.hit ? hr.prim : result::kNoPrim;
      }
      if (rec_fire && cur.last) {
        Thread& t = th_[cur.tid];
        if (t.st != TFin) throw std::logic_error("unit engine: last record of a thread not finishing");
        st_d[cur.tid] = TFree;
        rays_done += t.nrays;
        thread_busy += now - t.start;
      }
      if (rec_valid && !rec_fire) hold_rec = cur;
      s_hv = rec_valid && !rec_fire;
      s_s1 = s_issue;
      if (s_issue) s1_rec = issued;
      if (fq_pop) {
        const std::uint32_t tid = q[kQFin].front();
        q[kQFin].pop_front();
        st_d[tid] = TFin;
        s_busy = true;
        s_tid = tid;
        s_r = 0;
      } else if (s_issue) {
        ++s_r;
        if (s_last_issue) s_busy = false;
      }

      const bool req_valid[2] = {so.wr_req_valid, wro.req_valid};
      const MemPort::WrOut wo = mem_.write_outputs(now, req_valid);
      const unsigned len[2] = {so.wr_req_len, 0};
      const bool data_valid[2] = {so.wr_data_valid, wro.data_valid};
      // spill beat taken: into the memory (read back by refills only after its B)
      if (so.wr_data_valid && wo.data_ready[0]) {
        if (spill_cmds_.empty()) throw std::logic_error("unit engine: spill beat without its command");
        spill_mem_.write(spill_cmds_.front() + std::uint64_t(spill_beat_) * kBeatBytes, so.wr_data, so.wr_strb);
        for (std::uint32_t x : so.wr_strb) write_bytes += std::popcount(x);
        if (spill_beat_++ == so.wr_req_len) {
          spill_beat_ = 0;
          spill_cmds_.pop_front();
        }
      }
      if (so.wr_req_valid && wo.req_ready[0]) spill_cmds_.push_back(so.wr_req_addr);
      const result::WriterRef::Inc inc = writer_.inc(wo.data_ready[1]);
      write_bytes += inc.bytes;
      result_hits += inc.hits;
      result::WriterRef::In win;
      win.start = now == 0;
      win.base = layout_.result_base;
      win.frame_records = total;
      win.rec_valid = rec_valid;
      win.rec = cur.rec;
      win.req_ready = wo.req_ready[1];
      win.data_ready = wo.data_ready[1];
      win.done = wo.done[1];
      if (wro.done) {
        done = true;
        end = now;
      }
      writer_.step(win);
      sin.wr_req_ready = wo.req_ready[0];
      sin.wr_data_ready = wo.data_ready[0];
      sin.wr_done = wo.done[0];
      stack_.clock(sin);
      mem_.write_clock(now, wo, req_valid, len, data_valid);
    }

    // ---- frustum builder (its output always taken; in_ready the cycle after) ----
    if (culling) {
      const bool fb_ready = !fb_busy;
      if (fb_busy && now == fb_done) {
        Thread& t = th_[fb_tid];
        t.fr = fb_planes;
        t.fok = fb_ok;
        t.fbusy = false;
        fb_busy = false;
      }
      if (fb_ready && !fq.empty()) {
        fb_tid = fq.front();
        fq.pop_front();
        const Thread& t = th_[fb_tid];
        auto dir = [&](std::uint32_t r) { return rays_[packet_rays_[t.ray0 + r]].d; };
        const std::array<model::Vec3, 4> c = {dir(0), dir(t.wp - 1), dir(t.nrays - 1), dir(t.nrays - t.wp)};
        const model::Vec3& o = rays_[packet_rays_[t.ray0]].o;
        fb_ok = model::packet_frustum<R>(c, o, model::frustum_magnitude(o, bvh_.bounds), fb_planes);
        fb_busy = true;
        fb_done = now + fb_latency;
      }
      if (fq_push >= 0) fq.push_back(std::uint32_t(fq_push));
    }

    // ---- next states; queue entries in thread order ----
    for (std::uint32_t t = 0; t < T; ++t) {
      if (st_d[t] != th_[t].st) {
        const int qi = queue_of(st_d[t]);
        if (qi >= 0) q[qi].push_back(t);
        th_[t].st = st_d[t];
      }
    }
    if (progress && rays_done >= next_report) {
      progress(rays_done, total);
      next_report = rays_done + total / 100 + 1;
    }
  }
  if (progress) progress(rays_done, total);

  SimResult res;
  res.cycles = end + kFrameStartCycles;
  std::vector<std::pair<std::string, std::uint64_t>> tot;
  for (const auto& [cname, cc] : {std::pair<const char*, const Cache*>{"node_cache", &node_},
                                  {"index_cache", &index_}, {"vertex_cache", &vertex_}}) {
    const std::string p = cname;
    tot.emplace_back(p + ".accesses", cc->accesses);
    tot.emplace_back(p + ".hits", cc->hits);
    tot.emplace_back(p + ".misses", cc->misses);
    tot.emplace_back(p + ".merged", cc->merged);
    tot.emplace_back(p + ".bank_conflicts", cc->bank_conflicts);
    tot.emplace_back(p + ".mshr_stalls", cc->mshr_stalls);
    tot.emplace_back(p + ".fill_bytes", cc->fill_bytes);
    tot.emplace_back(p + ".fill_conflicts", cc->fill_conflicts);
  }
  tot.emplace_back("tu.steps", steps);
  tot.emplace_back("iu.tests", iu_tests);
  tot.emplace_back("iu.culls", culls);
  tot.emplace_back("iu.busy_cycles", (iu_tests + culls) * cfg_.iu.fold);
  tot.emplace_back("sched.probes", probes);
  tot.emplace_back("sched.cull_skips", cull_skips);
  tot.emplace_back("sched.culled_children", culled_children);
  tot.emplace_back("sched.node_visits", node_visits);
  tot.emplace_back("sched.leaf_visits", leaf_visits);
  tot.emplace_back("sched.pushes", pushes);
  tot.emplace_back("sched.pops", pops);
  tot.emplace_back("sched.pop_skips", pop_skips);
  tot.emplace_back("sched.thread_busy_cycles", thread_busy);
  tot.emplace_back("raygen.packets", packets);
  tot.emplace_back("raygen.rays", rays_in);
  tot.emplace_back("result.hits", result_hits);
  // External traffic: line and refill reads, record and spill writes (the unit's
  // DRAM_READ_BYTES + DRAM_WRITE_BYTES counters).
  tot.emplace_back("dram.bytes", mem_.read_bytes + write_bytes);
  tot.emplace_back("dram.read_bytes", mem_.read_bytes);
  tot.emplace_back("dram.write_bytes", write_bytes);
  tot.emplace_back("dram.reads", mem_.reads);
  tot.emplace_back("dram.busy_cycles", mem_.dram().busy_cycles());
  tot.emplace_back("raygen.busy_cycles", rays_in * raygen_.params().beats());
  tot.emplace_back("cycles", res.cycles);
  tot.emplace_back("units", 1);
  StatRegistry reg;
  for (const auto& [n, v] : tot) reg.add(n, &v);
  register_config_stats(reg, cfg_);
  reg.add_real("config.unit_engine", 1);
  res.stats_json = reg.json();
  res.hits = std::move(hits_);
  return res;
}

}  // namespace

SimResult simulate_unit(const bvh::Bvh& bvh, const std::vector<model::Ray>& rays, std::uint32_t width,
                        std::uint32_t height, const SimConfig& cfg, const Progress& progress,
                        const Interrupt& interrupt) {
  fp::FpEnvGuard guard;
  Unit u(bvh, rays, width, height, cfg);
  return u.run(progress, interrupt);
}

}  // namespace trisect::sim
