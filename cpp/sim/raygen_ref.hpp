// Cycle model of the ray generator rtl/trisect_raygen.sv (docs/unit.md "Ray generation in
// hardware"), header-only so that cpp/sim can reuse it: which pixel comes out in which cycle,
// under any ready pattern. The rays' bits are not modelled here: they are
// render::primary_ray + bvh::setup_ray of the pixel (the harness checks the RTL against them).
//
// Timing (Beats = 3 / lanes, Tp = 1 + mul + 2 add + rec):
//   * start in cycle s while idle: busy from s + 1; a frame with no pixel: done in s + 1.
//   * the ray generator issues a ray's first component in a cycle when it is active, between
//     rays (its components are issued in Beats consecutive cycles) and the credit counter
//     (rays issued, not yet popped, as registered at the start of the cycle) is below depth;
//     ray k of the frame (make_packets order) is the k-th issue; the first issue is in s + 1.
//   * a ray issued in cycle a is valid on the output from cycle a + Beats + Tp, in issue
//     order; it is popped in a cycle where it is the head, valid and ready is high.
//   * done pulses the cycle after the last ray is popped; busy = active or credit != 0.
// With ready held high and depth >= default_depth(): ray k is valid in cycle
// s + 1 + Beats + Tp + k * Beats (unstalled_cycle), done in s + 2 + Beats + Tp + (n - 1) * Beats.
#pragma once

#include <algorithm>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "trisect_config.hpp"

namespace trisect::raygen {

struct Params {
  unsigned lanes = 3;                          // 3: a ray per cycle; 1: a component per cycle
  unsigned packet_width = cfg::kSimPacketWidth;
  unsigned tile = cfg::kRenderTile;
  unsigned add_stages = cfg::kIuAddStages, mul_stages = cfg::kIuMulStages, rec_stages = cfg::kIuRecStages;
  unsigned out_depth = 0;                      // 0: default_depth()
  unsigned coord_bits = 16;                    // FRAME_WIDTH / FRAME_HEIGHT

  unsigned beats() const { return 3 / lanes; }
  // Issue of a component to its reciprocal's result.
  unsigned pipeline() const { return 1 + mul_stages + 2 * add_stages + rec_stages; }
  // Issue of a ray's first component to the cycle it is valid on the output.
  unsigned latency() const { return beats() + pipeline(); }
  unsigned default_depth() const { return (latency() + beats() - 1) / beats() + 1; }
  unsigned depth() const { return out_depth ? out_depth : default_depth(); }
  // Rays per cycle with ready held high (the RTL's issue rate).
  double rays_per_cycle() const { return 1.0 / beats(); }
  // "" when the RTL elaborates with these parameters, else why not.
  std::string check() const {
    if (lanes != 1 && lanes != 3) return "lanes must be 1 or 3";
    if (packet_width < 1 || packet_width > 8) return "packet width must be 1..8";
    if (tile < 1 || tile % packet_width != 0) return "packet width must divide the tile";
    if (coord_bits < 1 || coord_bits > 24) return "coordinates must have 1..24 bits";
    return "";
  }
  // Output cycle of ray k when nothing stalls (ready high, depth >= default_depth()).
  std::uint64_t unstalled_cycle(std::uint64_t start, std::uint64_t k) const {
    return start + 1 + latency() + k * beats();
  }
};

struct PixelRay {
  std::uint32_t x = 0, y = 0;
  bool first = false, last = false;  // of its packet
  std::uint32_t count = 0;           // rays of its packet
  bool operator==(const PixelRay&) const = default;
};

// The pixels of a frame in cpp/sim/sim.cpp make_packets order, one at a time (nested loops
// unrolled: tile row, tile, packet row, packet, row, ray).
class PixelOrder {
 public:
  PixelOrder() = default;
  PixelOrder(unsigned tile, unsigned pw, std::uint32_t w, std::uint32_t h) : t_(tile), pw_(pw), w_(w), h_(h) {
    done_ = w == 0 || h == 0;
  }
  bool done() const { return done_; }
  PixelRay current() const {
    const std::uint32_t cw = std::min(px_ + pw_, w_) - px_, ch = std::min(py_ + pw_, h_) - py_;
    const bool last = x_ + 1 == std::min(px_ + pw_, w_) && y_ + 1 == std::min(py_ + pw_, h_);
    return {x_, y_, x_ == px_ && y_ == py_, last, cw * ch};
  }
  void next() {
    if (++x_ < std::min(px_ + pw_, w_)) return;
    x_ = px_;
    if (++y_ < std::min(py_ + pw_, h_)) return;
    px_ += pw_;  // next packet of the packet row
    if (px_ < std::min(tx_ + t_, w_)) return start_packet();
    px_ = tx_;
    py_ += pw_;  // next packet row of the tile
    if (py_ < std::min(ty_ + t_, h_)) return start_packet();
    tx_ += t_;   // next tile
    if (tx_ < w_) {
      px_ = tx_;
      py_ = ty_;
      return start_packet();
    }
    tx_ = 0;
    ty_ += t_;   // next tile row
    if (ty_ < h_) {
      px_ = 0;
      py_ = ty_;
      return start_packet();
    }
    done_ = true;
  }

 private:
  void start_packet() {
    x_ = px_;
    y_ = py_;
  }
  std::uint32_t t_ = 1, pw_ = 1, w_ = 0, h_ = 0;
  std::uint32_t tx_ = 0, ty_ = 0, px_ = 0, py_ = 0, x_ = 0, y_ = 0;
  bool done_ = true;
};

// The same order written as make_packets writes it (a second, independent transcription:
// the harness checks PixelOrder and the RTL against it).
inline std::vector<PixelRay> packet_order(unsigned T, unsigned pw, std::uint32_t w, std::uint32_t h) {
  std::vector<PixelRay> out;
  for (std::uint32_t ty = 0; ty < h; ty += T)
    for (std::uint32_t tx = 0; tx < w; tx += T)
      for (std::uint32_t py = ty; py < std::min(ty + T, h); py += pw)
        for (std::uint32_t px = tx; px < std::min(tx + T, w); px += pw) {
          const std::size_t first = out.size();
          for (std::uint32_t y = py; y < std::min(py + pw, h); ++y)
            for (std::uint32_t x = px; x < std::min(px + pw, w); ++x) out.push_back({x, y, false, false, 0});
          const std::uint32_t count = std::uint32_t(out.size() - first);
          for (std::size_t i = first; i < out.size(); ++i) out[i].count = count;
          out[first].first = true;
          out.back().last = true;
        }
  return out;
}

// The block cycle by cycle: outputs() are the outputs of the current cycle (they depend only
// on the state), clock() is the rising edge that ends it, with that cycle's inputs.
class CycleModel {
 public:
  struct Outputs {
    bool valid = false, busy = false, done = false;
    PixelRay ray{};  // meaningful when valid (the RTL drives zeros otherwise)
  };

  explicit CycleModel(const Params& p) : p_(p) {}
  const Params& params() const { return p_; }

  // rst_ni low at an edge: every register of the block back to its reset value.
  void reset() {
    active_ = done_ = false;
    beat_ = 0;
    credit_ = 0;
    fifo_.clear();
    order_ = PixelOrder();
  }

  Outputs outputs() const {
    Outputs o;
    o.busy = busy();
    o.done = done_;
    if (!fifo_.empty() && fifo_.front().visible <= now_) {
      o.valid = true;
      o.ray = fifo_.front().ray;
    }
    return o;
  }

  // The edge at the end of the current cycle. Returns whether a ray was popped.
  bool clock(bool start, std::uint32_t w, std::uint32_t h, bool ready) {
    const Outputs o = outputs();
    const bool pop = o.valid && ready;
    const bool fire = active_ && (beat_ != 0 || credit_ < p_.depth());
    const bool alloc = fire && beat_ == 0, step = fire && beat_ == p_.beats() - 1;
    const bool accept = start && !busy();
    const bool empty = w == 0 || h == 0;
    const bool done_next = (pop && !active_ && credit_ == 1) || (accept && empty);
    if (alloc) {
      fifo_.push_back({order_.current(), now_ + p_.latency()});
      ++issued_;
    }
    if (pop) {
      fifo_.pop_front();
      ++popped_;
    }
    credit_ = credit_ + (alloc ? 1 : 0) - (pop ? 1 : 0);
    if (fire) beat_ = beat_ + 1 == p_.beats() ? 0 : beat_ + 1;
    if (accept) {
      active_ = !empty;
      order_ = PixelOrder(p_.tile, p_.packet_width, w, h);
    } else if (step) {
      order_.next();
      if (order_.done()) active_ = false;
    }
    done_ = done_next;
    ++now_;
    return pop;
  }

  bool busy() const { return active_ || credit_ != 0; }
  std::uint64_t cycle() const { return now_; }  // clock() calls so far
  std::uint64_t issued() const { return issued_; }
  std::uint64_t popped() const { return popped_; }
  unsigned credit() const { return credit_; }

 private:
  struct Entry {
    PixelRay ray;
    std::uint64_t visible;
  };
  Params p_;
  bool active_ = false, done_ = false;
  unsigned beat_ = 0, credit_ = 0;
  std::deque<Entry> fifo_;
  PixelOrder order_;
  std::uint64_t now_ = 0, issued_ = 0, popped_ = 0;
};

}  // namespace trisect::raygen
