// trisect_raygen co-simulation (docs/unit.md "Ray generation in hardware"). Frames one after
// the other, each started with start_i and run until done_o; every cycle every output of the
// RTL (ray_valid_o, busy_o, done_o, the pixel fields, zeros while invalid) is compared with
// the cycle model trisect::raygen::CycleModel (raygen_ref.hpp), and every ray taken (valid and
// ready) with the golden ray: render::primary_ray of the frame and the pixel, then
// bvh::setup_ray<fp::RefArith> (d, inv, par, free, bit for bit). The pixel sequence is also
// checked against a literal transcription of make_packets (raygen::packet_order).
//
// Frames: render::Camera with random eye, target, up and field of view; raw random bit
// patterns of the nine vectors (special values, subnormals, infinities, NaNs, huge and tiny
// exponents, directions around the 2^-64 clamp); sizes 1x1, 1xN, Nx1, odd, not multiples of
// the tile or packet, a few up to 65535 wide or high, and empty ones (width or height 0).
// Ready patterns per frame: always, random (10/50/90 % low), bursts, alternate, held low
// until the FIFO is full; --backpressure P instead: P % low in every frame. Spurious start
// pulses while busy (ignored). --resets P: P % of the frames get a reset (1-3 cycles) at a
// random cycle, then the same frame is started again and its stream compared with the rays
// taken before the reset. Idle cycles between frames drive random frame inputs.
//
//   raygen_cosim [--seed S] [--random RAYS] [--json PATH] [--backpressure P] [--resets P]
//                [--raw-pct P] [--bug]
// --bug: the model's latency is one cycle longer; the run must fail.
// The build fixes the parameters: -DRG_LANES, -DRG_PW, -DRG_TILE, -DRG_DEPTH and the stage
// macros of cosim_util.hpp, equal to the -G values of the Verilator build.
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "Vtrisect_raygen.h"
#include "bvh/traverse.hpp"
#include "cosim_util.hpp"
#include "harness.hpp"
#include "sim/raygen_ref.hpp"
#include "render/camera.hpp"
#include "verilated.h"

#ifndef RG_LANES
#define RG_LANES 3
#endif
#ifndef RG_PW
#define RG_PW 2
#endif
#ifndef RG_TILE
#define RG_TILE 8
#endif
#ifndef RG_DEPTH
#define RG_DEPTH 0
#endif

using namespace trisect;
using namespace trisect::verif;

namespace {

constexpr std::uint32_t kMaxCoord = 65535;  // 16-bit FRAME_WIDTH / FRAME_HEIGHT

struct Frame {
  render::RayFrame f;
  std::uint32_t w = 0, h = 0;
  std::string kind;
};

enum class Ready { kAlways, kRandom, kBursts, kAlternate, kFillFirst };
const char* kReadyName[] = {"always", "random", "bursts", "alternate", "fill_first"};

// A word for a raw frame vector: special values, any bits, extreme exponents, plain values.
bits raw_word(Rand& r) {
  const unsigned k = unsigned(r.u64() % 100);
  const bits sign = (r.u64() & 1) ? fp::kSignMask : 0u;
  if (k < 25) return r.special();
  if (k < 45) return bits(r.u64());
  if (k < 70) {
    static const unsigned kExps[] = {0, 1, 2, 3, 60, 61, 62, 63, 64, 65, 66, 100, 126, 127, 128, 150, 200, 252, 253, 254, 255};
    const unsigned e = kExps[r.u64() % (sizeof kExps / sizeof kExps[0])];
    return sign | (bits(e) << 23) | (bits(r.u64()) & 0x7fffffu);
  }
  if (k < 90) return Rand::b(r.f(-2.0, 2.0));
  return sign;  // +-0
}

std::uint32_t side(Rand& r, unsigned tile) {
  switch (r.u64() % 6) {
    case 0: return 1;
    case 1: return 1 + std::uint32_t(r.u64() % 4);
    case 2: return 1 + std::uint32_t(r.u64() % (3 * tile + 5));
    case 3: return tile * (1 + std::uint32_t(r.u64() % 3)) + (r.u64() % 3) - 1;  // around multiples
    case 4: return 1 + std::uint32_t(r.u64() % 64);
    default: return 1 + 2 * std::uint32_t(r.u64() % 20);                         // odd
  }
}

// huge_ok: frames of 65535 rays are allowed (the run's budget is large enough for them not
// to crowd out the others).
bool huge_ok = true;

void size_frame(Rand& r, Frame& fr, unsigned tile) {
  const unsigned k = unsigned(r.u64() % 1000);
  if (k < 6 && huge_ok) {  // the largest coordinates: one long row or column
    const std::uint32_t n = kMaxCoord - std::uint32_t(r.u64() % 3);
    if (r.u64() & 1) fr.w = n, fr.h = 1 + std::uint32_t(r.u64() % 2);
    else fr.w = 1 + std::uint32_t(r.u64() % 2), fr.h = n;
  } else if (k < 20) {
    fr.w = 0, fr.h = 1 + std::uint32_t(r.u64() % 5);
    if (r.u64() & 1) std::swap(fr.w, fr.h);
  } else if (k < 60) {  // wide / tall
    fr.w = 100 + std::uint32_t(r.u64() % 600), fr.h = 1 + std::uint32_t(r.u64() % 40);
    if (r.u64() & 1) std::swap(fr.w, fr.h);
  } else if (k < 140) {
    fr.w = 1, fr.h = side(r, tile);
    if (r.u64() & 1) std::swap(fr.w, fr.h);
  } else {
    fr.w = side(r, tile), fr.h = side(r, tile);
  }
}

Frame camera_frame(Rand& r, unsigned tile) {
  Frame fr;
  size_frame(r, fr, tile);
  fr.kind = "camera";
  if (fr.w == 0 || fr.h == 0) {  // no Camera of that size: any vectors
    for (int i = 0; i < 3; ++i) fr.f.origin[i] = fr.f.dir00[i] = fr.f.dx[i] = fr.f.dy[i] = raw_word(r);
    return fr;
  }
  for (;;) {
    const double scale = std::pow(10.0, double(int(r.u64() % 9)) - 4.0);
    render::Camera::D3 eye, target, up;
    for (int i = 0; i < 3; ++i) {
      eye[i] = (r.uni() * 2 - 1) * 100 * scale;
      target[i] = eye[i] + (r.uni() * 2 - 1) * scale;
      up[i] = r.uni() * 2 - 1;
    }
    if (r.u64() % 3 == 0) up = {0, 1, 0};
    const unsigned vk = unsigned(r.u64() % 10);
    const double vfov = vk == 0 ? 0.001 + r.uni() * 0.1 : vk == 1 ? 179.0 + r.uni() * 0.99 : 1 + r.uni() * 178;
    try {
      const render::Camera cam(eye, target, up, vfov, fr.w, fr.h);
      fr.f = cam.frame();
      return fr;
    } catch (const std::invalid_argument&) {
      // degenerate choice (up parallel to the view direction): draw again
    }
  }
}

Frame raw_frame(Rand& r, unsigned tile) {
  Frame fr;
  size_frame(r, fr, tile);
  fr.kind = "raw";
  for (int i = 0; i < 3; ++i) {
    fr.f.origin[i] = raw_word(r);
    fr.f.dir00[i] = raw_word(r);
    fr.f.dx[i] = raw_word(r);
    fr.f.dy[i] = raw_word(r);
  }
  if (r.u64() % 4 == 0) {  // directions around the clamp threshold: tiny dir00, tinier steps
    for (int i = 0; i < 3; ++i) {
      const bits s = (r.u64() & 1) ? fp::kSignMask : 0u;
      fr.f.dir00[i] = s | (bits(55 + r.u64() % 14) << 23) | (bits(r.u64()) & 0x7fffffu);
      fr.f.dx[i] = (r.u64() & 1) ? 0u : (bits(r.u64() & 1) << 31) | (bits(30 + r.u64() % 30) << 23) | (bits(r.u64()) & 0x7fffffu);
      fr.f.dy[i] = (r.u64() & 1) ? 0u : (bits(r.u64() & 1) << 31) | (bits(30 + r.u64() % 30) << 23) | (bits(r.u64()) & 0x7fffffu);
    }
    fr.kind = "raw_clamp";
  }
  return fr;
}

// The golden fields of a ray: primary_ray, then setup_ray on the reference arithmetic.
struct Golden {
  bits d[3], inv[3];
  unsigned par = 0, free = 0;
};
Golden golden(const render::RayFrame& f, std::uint32_t x, std::uint32_t y) {
  const model::Ray ray = render::primary_ray(f, x, y);
  const bvh::RayState<fp::RefArith> rs = bvh::setup_ray<fp::RefArith>(ray);
  Golden g;
  for (int i = 0; i < 3; ++i) {
    g.d[i] = ray.d[i];
    g.inv[i] = rs.inv[i];
    g.par |= unsigned(rs.par[i]) << i;
    g.free |= unsigned(rs.free[i]) << i;
  }
  return g;
}

void set3(VlWide<3>& sig, const model::Vec3& v) {
  for (int i = 0; i < 3; ++i) sig[i] = v[i];
}

}  // namespace

int main(int argc, char** argv) {
  std::int64_t bp_pct = -1, reset_pct = 10, raw_pct = 40;
  bool bug = false;
  const RunArgs args = parse_args(argc, argv, [&](ArgWalk& a) {
    if (a.is("--backpressure")) bp_pct = std::int64_t(a.u64());
    else if (a.is("--resets")) reset_pct = std::int64_t(a.u64());
    else if (a.is("--raw-pct")) raw_pct = std::int64_t(a.u64());
    else if (a.is("--bug")) bug = true;
    else return false;
    return true;
  });
  if (bp_pct > 100 || reset_pct > 100 || raw_pct > 100) {
    std::fprintf(stderr, "--backpressure, --resets and --raw-pct are percentages (0..100)\n");
    return 2;
  }
  if (bp_pct == 100) {
    std::fprintf(stderr, "--backpressure 100 would never take a ray\n");
    return 2;
  }
  raygen::Params p;
  p.lanes = RG_LANES;
  p.packet_width = RG_PW;
  p.tile = RG_TILE;
  p.out_depth = RG_DEPTH;
  const StageParams st;
  p.add_stages = st.add;
  p.mul_stages = st.mul;
  p.rec_stages = st.rec;
  if (const std::string why = p.check(); !why.empty()) {
    std::fprintf(stderr, "raygen_cosim: bad build parameters: %s\n", why.c_str());
    return 2;
  }
  raygen::Params mp = p;  // the model's: --bug lengthens the pipeline by one cycle
  if (bug) mp.rec_stages += 1, mp.out_depth = p.depth();
  const std::uint64_t seed = args.seed, n = args.random;
  std::printf("raygen_cosim: Lanes %u, PacketWidth %u, Tile %u, stages add/mul/rec %u/%u/%u, depth %u (latency %u, %g rays/cycle); backpressure %s, resets %lld%%, raw %lld%%; seed %llu, %llu rays%s\n",
              p.lanes, p.packet_width, p.tile, p.add_stages, p.mul_stages, p.rec_stages, p.depth(), p.latency(),
              p.rays_per_cycle(), bp_pct < 0 ? "mixed" : (std::to_string(bp_pct) + "%").c_str(),
              (long long)reset_pct, (long long)raw_pct, (unsigned long long)seed, (unsigned long long)n,
              bug ? " (model bug injected)" : "");
  const auto t0 = std::chrono::steady_clock::now();

  const std::uint64_t xrand = seed * 31 + 13;
  const auto sim = make_top<Vtrisect_raygen>(argc, argv, xrand);
  Vtrisect_raygen* top = sim.top.get();
  Rand r{fp::SplitMix64(seed)};
  Failures fail;
  std::string replay = replay_command(argv[0], args) + " --resets " + std::to_string(reset_pct) + " --raw-pct " +
                       std::to_string(raw_pct) + (bp_pct >= 0 ? " --backpressure " + std::to_string(bp_pct) : "") +
                       (bug ? " --bug" : "");
  std::map<std::string, std::uint64_t> op_vec, op_mm;
  auto mism = [&](const std::string& op, const std::string& d) {
    ++op_mm[op];
    fail.mismatch(op, d, replay);
  };

  raygen::CycleModel model(mp);
  std::uint64_t cycle = 0, rays = 0, frames = 0, resets = 0, restarts_checked = 0, spurious_starts = 0,
                stall_cycles = 0, credit_full_cycles = 0, empty_frames = 0, order_checked = 0;
  std::map<std::string, std::uint64_t> kind_frames, ready_frames;
  std::uint64_t sum_par = 0, sum_free = 0, nan_d = 0, inf_d = 0;
  // Timing on frames with ready held high: first-ray latency and the cycles per ray.
  long long lat_measured = -1;
  std::uint64_t rate_rays = 0, rate_cycles = 0;
  bool lat_bad = false;

  bool compare = true;
  // Inputs of the current cycle.
  struct In {
    bool rst = false, start = false, ready = false;
    Frame fr;
  };
  // One cycle: drive, compare every output with the model, then the edge. Returns the ray
  // taken in it (if any) as the model sees it.
  auto step = [&](const In& in, const Frame* frame, raygen::PixelRay* taken) -> bool {
    top->rst_ni = !in.rst;
    top->start_i = in.start;
    top->width_i = in.fr.w;
    top->height_i = in.fr.h;
    set3(top->dir00_i, in.fr.f.dir00);
    set3(top->dx_i, in.fr.f.dx);
    set3(top->dy_i, in.fr.f.dy);
    top->ray_ready_i = in.ready;
    top->eval();
    if (!compare) {  // before the first reset edge the registers hold random values
      model.reset();
      clock_edge(top);
      ++cycle;
      return false;
    }
    const raygen::CycleModel::Outputs o = model.outputs();
    ++op_vec["cycle"];
    char buf[400];
    if (bool(top->ray_valid_o) != o.valid || bool(top->busy_o) != o.busy || bool(top->done_o) != o.done) {
      std::snprintf(buf, sizeof buf, "cycle %llu: RTL valid/busy/done %d/%d/%d, model %d/%d/%d",
                    (unsigned long long)cycle, int(top->ray_valid_o), int(top->busy_o), int(top->done_o),
                    int(o.valid), int(o.busy), int(o.done));
      mism("cycle", buf);
    }
    const bool rtl_pop = top->ray_valid_o && in.ready && !in.rst;  // a reset edge takes nothing
    if (top->ray_valid_o && in.ready == 0) ++stall_cycles;
    if (model.busy() && model.credit() >= mp.depth()) ++credit_full_cycles;
    if (!top->ray_valid_o) {
      bool zero = top->ray_x_o == 0 && top->ray_y_o == 0 && !top->ray_first_o && !top->ray_last_o &&
                  top->ray_count_o == 0 && top->ray_par_o == 0 && top->ray_free_o == 0;
      for (int i = 0; i < 3; ++i) zero = zero && top->ray_d_o[i] == 0 && top->ray_inv_o[i] == 0;
      if (!zero) fail.protocol_error("outputs not zero while ray_valid_o is low (cycle " + std::to_string(cycle) + ")");
    } else if (o.valid) {
      const raygen::PixelRay got{top->ray_x_o, top->ray_y_o, bool(top->ray_first_o), bool(top->ray_last_o),
                                 top->ray_count_o};
      if (!(got == o.ray)) {
        std::snprintf(buf, sizeof buf, "cycle %llu: RTL pixel (%u, %u) first %d last %d count %u, model (%u, %u) %d %d %u",
                      (unsigned long long)cycle, got.x, got.y, got.first, got.last, got.count, o.ray.x, o.ray.y,
                      o.ray.first, o.ray.last, o.ray.count);
        mism("pixel", buf);
      }
      if (rtl_pop && frame) {
        ++op_vec["ray"];
        const Golden g = golden(frame->f, got.x, got.y);
        bool ok = unsigned(top->ray_par_o) == g.par && unsigned(top->ray_free_o) == g.free;
        for (int i = 0; i < 3; ++i) ok = ok && top->ray_d_o[i] == g.d[i] && top->ray_inv_o[i] == g.inv[i];
        sum_par += std::popcount(g.par);
        sum_free += std::popcount(g.free);
        for (int i = 0; i < 3; ++i) nan_d += fp::is_nan(g.d[i]), inf_d += fp::is_inf(g.d[i]);
        if (!ok) {
          std::snprintf(buf, sizeof buf,
                        "cycle %llu pixel (%u, %u) of a %ux%u %s frame: RTL d %08x %08x %08x inv %08x %08x %08x par %x free %x; "
                        "golden d %08x %08x %08x inv %08x %08x %08x par %x free %x",
                        (unsigned long long)cycle, got.x, got.y, frame->w, frame->h, frame->kind.c_str(),
                        top->ray_d_o[0], top->ray_d_o[1], top->ray_d_o[2], top->ray_inv_o[0], top->ray_inv_o[1],
                        top->ray_inv_o[2], unsigned(top->ray_par_o), unsigned(top->ray_free_o), g.d[0], g.d[1], g.d[2],
                        g.inv[0], g.inv[1], g.inv[2], g.par, g.free);
          mism("ray", buf);
        }
      }
    }
    if (taken && rtl_pop) *taken = {top->ray_x_o, top->ray_y_o, bool(top->ray_first_o), bool(top->ray_last_o), top->ray_count_o};
    if (in.rst) model.reset();
    else model.clock(in.start, in.fr.w, in.fr.h, in.ready);
    clock_edge(top);
    ++cycle;
    return rtl_pop;
  };

  // Idle inputs: random frame vectors and sizes (the block must not look at them).
  auto idle_in = [&]() {
    In in;
    in.fr.w = std::uint32_t(r.u64() & 0xffff);
    in.fr.h = std::uint32_t(r.u64() & 0xffff);
    for (int i = 0; i < 3; ++i) in.fr.f.dir00[i] = bits(r.u64()), in.fr.f.dx[i] = bits(r.u64()), in.fr.f.dy[i] = bits(r.u64());
    in.ready = r.u64() & 1;
    return in;
  };

  // Reset at the start (with random inputs), as a top would.
  {
    In in = idle_in();
    in.rst = true;
    compare = false;
    step(in, nullptr, nullptr);
    compare = true;
    for (int i = 0; i < 3; ++i) step(in, nullptr, nullptr);
  }

  // Runs frame `fr` from its start pulse to done_o. reset_at >= 0: a reset in that cycle of
  // the frame instead (returns false, with the rays taken so far in *prefix).
  auto run_frame = [&](const Frame& fr, Ready ready_mode, unsigned pct, long long reset_at,
                       std::vector<raygen::PixelRay>* prefix) -> bool {
    const std::vector<raygen::PixelRay> want = raygen::packet_order(p.tile, p.packet_width, fr.w, fr.h);
    std::size_t k = 0;
    const bool timing = ready_mode == Ready::kAlways && p.depth() >= p.default_depth() && !bug;
    std::uint64_t burst_left = 0;
    bool burst_ready = true;
    long long fill_wait = (long long)p.depth() * p.beats() + p.latency() + 2;
    In in;
    in.fr = fr;
    in.start = true;
    const std::uint64_t start_cycle = cycle;
    const std::uint64_t limit = (std::uint64_t(want.size()) * p.beats() + p.latency() + 64) * 200 + 10000;
    bool done = false;
    for (std::uint64_t c = 0; !done; ++c) {
      switch (ready_mode) {
        case Ready::kAlways: in.ready = true; break;
        case Ready::kRandom: in.ready = r.u64() % 100 >= pct; break;
        case Ready::kBursts:
          if (burst_left == 0) burst_ready = !burst_ready, burst_left = 1 + r.u64() % 40;
          --burst_left;
          in.ready = burst_ready;
          break;
        case Ready::kAlternate: in.ready = (c & 1) != 0; break;
        case Ready::kFillFirst: in.ready = fill_wait-- <= 0; break;
      }
      if (c > 0) {
        in.start = model.busy() && r.u64() % 50 == 0;  // spurious start pulses while busy: ignored
        if (in.start) ++spurious_starts;
      }
      if ((long long)c == reset_at) {
        const unsigned cycles = 1 + unsigned(r.u64() % 3);
        In rin = in;
        rin.rst = true;
        rin.start = r.u64() & 1;
        for (unsigned i = 0; i < cycles; ++i) step(rin, &fr, nullptr);
        ++resets;
        return false;
      }
      const bool model_done = model.outputs().done;
      raygen::PixelRay got;
      const bool popped = step(in, &fr, &got);
      if (model_done && c > 0) done = true;
      if (popped) {
        if (k < want.size() && !(got == want[k]))
          mism("order", "ray " + std::to_string(k) + " of a " + std::to_string(fr.w) + "x" + std::to_string(fr.h) +
                            " frame: RTL (" + std::to_string(got.x) + ", " + std::to_string(got.y) + "), make_packets (" +
                            std::to_string(want[k].x) + ", " + std::to_string(want[k].y) + ")");
        else if (k >= want.size())
          fail.protocol_error("more rays than pixels in a " + std::to_string(fr.w) + "x" + std::to_string(fr.h) + " frame");
        ++order_checked;
        if (prefix) prefix->push_back(got);
        if (timing) {
          const std::uint64_t expect = p.unstalled_cycle(start_cycle, k);
          if (cycle - 1 != expect) lat_bad = true;
          if (k == 0) lat_measured = (long long)(cycle - 1 - start_cycle);
        }
        ++k;
        ++rays;
      }
      if (c > limit) {
        fail.protocol_error("frame did not finish (" + std::to_string(k) + " of " + std::to_string(want.size()) + " rays)");
        return true;
      }
    }
    if (k != want.size())
      fail.protocol_error("frame " + std::to_string(fr.w) + "x" + std::to_string(fr.h) + " ended after " +
                          std::to_string(k) + " of " + std::to_string(want.size()) + " rays");
    if (timing && want.size() > 1) rate_rays += want.size() - 1, rate_cycles += (want.size() - 1) * p.beats();
    if (fr.w == 0 || fr.h == 0) ++empty_frames;
    return true;
  };

  // A check of PixelOrder (the model's iterator) against packet_order on its own.
  auto check_iterator = [&](const Frame& fr) {
    const std::vector<raygen::PixelRay> want = raygen::packet_order(p.tile, p.packet_width, fr.w, fr.h);
    raygen::PixelOrder it(p.tile, p.packet_width, fr.w, fr.h);
    std::size_t k = 0;
    for (; !it.done(); it.next(), ++k)
      if (k >= want.size() || !(it.current() == want[k])) break;
    if (k != want.size() || !it.done()) mism("order", "PixelOrder differs from make_packets on " + std::to_string(fr.w) + "x" + std::to_string(fr.h));
  };

  while (rays < n && fail.mismatches < 1000) {
    huge_ok = n - rays > 8 * 65536;
    const Frame fr = (std::int64_t(r.u64() % 100) < raw_pct) ? raw_frame(r, p.tile) : camera_frame(r, p.tile);
    Ready mode = Ready::kAlways;
    unsigned pct = 0;
    if (bp_pct >= 0) {
      mode = bp_pct == 0 ? Ready::kAlways : Ready::kRandom;
      pct = unsigned(bp_pct);
    } else {
      mode = Ready(r.u64() % 5);
      static const unsigned kPct[] = {10, 50, 90};
      pct = kPct[r.u64() % 3];
    }
    ++kind_frames[fr.kind];
    ++ready_frames[kReadyName[int(mode)]];
    if (fr.w * std::uint64_t(fr.h) < 5000) check_iterator(fr);
    // idle cycles (random inputs) before the start
    for (unsigned i = unsigned(r.u64() % 4); i > 0; --i) step(idle_in(), nullptr, nullptr);
    if (std::int64_t(r.u64() % 100) < reset_pct) {
      const std::uint64_t len = fr.w * std::uint64_t(fr.h) * p.beats() + p.latency() + 4;
      std::vector<raygen::PixelRay> before, after;
      run_frame(fr, mode, pct, (long long)(r.u64() % (len * (mode == Ready::kAlways ? 1 : 3))), &before);
      for (unsigned i = unsigned(r.u64() % 3); i > 0; --i) step(idle_in(), nullptr, nullptr);
      run_frame(fr, mode, pct, -1, &after);
      bool same = after.size() >= before.size();
      for (std::size_t i = 0; same && i < before.size(); ++i) same = before[i] == after[i];
      if (!same) mism("restart", "the stream after a reset and restart differs from the one before the reset");
      ++restarts_checked;
    } else {
      run_frame(fr, mode, pct, -1, nullptr);
    }
    ++frames;
  }
  top->final();

  if (lat_bad) mism("timing", "a ray of a frame with ready held high left at another cycle than unstalled_cycle()");
  if (lat_measured >= 0 && lat_measured != (long long)(1 + p.latency()))
    mism("timing", "first ray " + std::to_string(lat_measured) + " cycles after start, the formula gives " +
                       std::to_string(1 + p.latency()));
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const bool pass = fail.mismatches == 0 && rays >= n;
  std::printf("raygen_cosim: %llu frames (%llu camera, %llu raw, %llu raw clamp; %llu empty), %llu rays compared, %llu cycles, "
              "%llu resets, %llu stalled cycles, %llu credit-full cycles, %llu spurious starts; par %llu free %llu NaN %llu inf %llu components; "
              "first ray %lld cycles after start, %.3f rays/cycle unstalled: %llu mismatches, %.1f s: %s\n",
              (unsigned long long)frames, (unsigned long long)kind_frames["camera"], (unsigned long long)kind_frames["raw"],
              (unsigned long long)kind_frames["raw_clamp"], (unsigned long long)empty_frames, (unsigned long long)rays,
              (unsigned long long)cycle, (unsigned long long)resets, (unsigned long long)stall_cycles,
              (unsigned long long)credit_full_cycles, (unsigned long long)spurious_starts, (unsigned long long)sum_par,
              (unsigned long long)sum_free, (unsigned long long)nan_d, (unsigned long long)inf_d, lat_measured,
              rate_cycles ? double(rate_rays) / double(rate_cycles) : 0.0, (unsigned long long)fail.mismatches, secs,
              pass ? "PASS" : "FAIL");
  if (!args.json.empty()) {
    JsonObject params, opts, ops, frames_j, ready_j, timing;
    params.u64("Lanes", p.lanes).u64("PacketWidth", p.packet_width).u64("Tile", p.tile).u64("AddStages", p.add_stages)
        .u64("MulStages", p.mul_stages).u64("RecStages", p.rec_stages).u64("OutDepth", RG_DEPTH).u64("Depth", p.depth());
    opts.u64("random", n).i64("backpressure", bp_pct).u64("resets_pct", std::uint64_t(reset_pct))
        .u64("raw_pct", std::uint64_t(raw_pct)).boolean("bug", bug);
    for (const char* op : {"ray", "cycle", "pixel", "order", "restart", "timing"})
      ops.obj(op, op_result(op_vec[op], op_mm[op]));
    for (const auto& [k, v] : kind_frames) frames_j.u64(k, v);
    for (const auto& [k, v] : ready_frames) ready_j.u64(k, v);
    timing.obj("first_ray_cycles", measured(double(lat_measured), double(1 + p.latency())))
        .obj("rays_per_cycle", measured(rate_cycles ? double(rate_rays) / double(rate_cycles) : -1.0, p.rays_per_cycle()))
        .u64("latency", p.latency()).u64("pipeline", p.pipeline()).u64("beats", p.beats());
    JsonObject o = result_head("raygen_cosim", "trisect_raygen", argc, argv, seed, xrand, params, opts, ops);
    result_failures(o, fail, rays);
    o.u64("rays", rays).u64("frames", frames).obj("frame_kinds", frames_j).obj("ready_modes", ready_j)
        .u64("empty_frames", empty_frames).u64("resets", resets).u64("restarts_checked", restarts_checked)
        .u64("spurious_starts", spurious_starts).u64("stall_cycles", stall_cycles)
        .u64("credit_full_cycles", credit_full_cycles).u64("order_checked", order_checked)
        .u64("par_components", sum_par).u64("free_components", sum_free).u64("nan_components", nan_d)
        .u64("inf_components", inf_d).obj("timing", timing).u64("cycles", cycle).num("seconds", secs)
        .boolean("pass", pass);
    if (!write_json(args.json, o)) return 2;
  }
  return pass ? 0 : 1;
}
