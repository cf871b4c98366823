// trisect_frustum co-simulation (docs/rtl.md "Frustum builder"). Packets one after the
// other: each one's planes and ok flag compared bit for bit with model::packet_frustum
// (fp::RefArith), its cycles from acceptance to out_valid_o with frustum::latency
// (cpp/sim/frustum_ref.hpp), in_ready_o with "no packet inside" in every cycle, and the tag.
//
// Packets: camera-like corners (a forward direction and a spread of 1e-7..1 around it, the
// origin and scene bound from 1e-6 to 1e12), raw random bit patterns of every input
// (special values, subnormals, huge and tiny exponents), and the corners that must give no
// frustum (parallel, a single row or column, a NaN or infinite corner, an infinite or zero
// bound). Handshakes: idle gaps with random inputs and in_valid_i low; the next packet
// presented while the builder is busy (held, as a valid/ready source must); out_ready_i low
// at random (--backpressure P % of the cycles, or mixed). --resets P: P % of the packets get
// a reset (1-3 cycles) at a random cycle inside, then the packet is sent again and must give
// the same result.
//
//   frustum_cosim [--seed S] [--random PACKETS] [--json PATH] [--backpressure P] [--resets P] [--bug]
// --bug: the model's latency is one cycle longer; the run must fail.
// The build fixes the stages (the stage macros of cosim_util.hpp, equal to the -G values)
// and FR_TAG_BITS (TagBits).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <string>

#include "Vtrisect_frustum.h"
#include "cosim_util.hpp"
#include "harness.hpp"
#include "model/frustum.hpp"
#include "sim/frustum_ref.hpp"
#include "verilated.h"

#ifndef FR_TAG_BITS
#define FR_TAG_BITS 1
#endif

using namespace trisect;
using namespace trisect::verif;

namespace {

struct Packet {
  std::array<model::Vec3, 4> c;
  model::Vec3 o;
  bits mag;
  std::uint32_t tag;
  std::string kind;
};

bits f32(double x) { return fp::from_float(static_cast<float>(x)); }

bits raw_word(Rand& r) {
  switch (r.u64() % 4) {
    case 0: return r.special();
    case 1: return bits(r.u64());
    default: return f32((r.uni() * 2 - 1) * std::ldexp(1.0, int(r.u64() % 180) - 90));
  }
}

Packet make_packet(Rand& r) {
  Packet p;
  p.tag = std::uint32_t(r.u64()) & ((1u << FR_TAG_BITS) - 1);
  const unsigned what = unsigned(r.u64() % 100);
  if (what < 60) {
    p.kind = "camera";
    const double spread = std::pow(10.0, -7 * r.uni());
    const double f[3] = {r.uni() * 2 - 1, r.uni() * 2 - 1, r.uni() * 2 - 1};
    const double ax = r.uni() * 2 - 1, ay = r.uni() * 2 - 1;  // a skewed packet
    const double sx[4] = {-1, 1, 1, -1}, sy[4] = {-1, -1, 1, 1};
    for (int k = 0; k < 4; ++k)
      p.c[k] = {f32(f[0] + spread * (sx[k] + ax * sy[k])), f32(f[1] + spread * sy[k]),
                f32(f[2] + spread * (ay * sx[k]))};
    const double scene = std::pow(10.0, r.uni() * 18 - 6);
    p.o = {f32((r.uni() * 2 - 1) * scene), f32((r.uni() * 2 - 1) * scene), f32((r.uni() * 2 - 1) * scene)};
    const model::Box b{{f32(-scene), f32(-scene), f32(-scene)}, {f32(scene), f32(scene), f32(scene)}};
    p.mag = model::frustum_magnitude(p.o, b);
  } else if (what < 85) {
    p.kind = "raw";
    for (auto& v : p.c)
      for (auto& x : v) x = raw_word(r);
    for (auto& x : p.o) x = raw_word(r);
    p.mag = raw_word(r);
  } else {
    p.kind = "degenerate";
    const model::Vec3 d = {f32(r.uni() - 0.5), f32(r.uni() - 0.5), f32(1.0)};
    const model::Vec3 e = {f32(r.uni() - 0.5), f32(r.uni() - 0.5), f32(1.0)};
    switch (r.u64() % 5) {
      case 0: p.c = {d, d, d, d}; break;           // parallel corners
      case 1: p.c = {d, e, e, d}; break;           // a single row
      case 2: p.c = {d, e, d, e}; p.c[2][0] = r.special(); break;
      case 3: p.c = {d, e, model::Vec3{e[0], d[1], e[2]}, model::Vec3{d[0], e[1], d[2]}}; break;
      default: p.c = {d, e, model::Vec3{e[0], d[1], e[2]}, model::Vec3{d[0], e[1], d[2]}}; break;
    }
    p.o = {f32(r.uni()), f32(r.uni()), f32(r.uni())};
    const bits bounds[] = {fp::kPosInf, 0u, 0x7fc00000u, f32(1.0), 0x00000001u};
    p.mag = bounds[r.u64() % 5];
  }
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  std::int64_t bp_pct = -1, reset_pct = 5;
  bool bug = false;
  const RunArgs args = parse_args(argc, argv, [&](ArgWalk& a) {
    if (a.is("--backpressure")) bp_pct = std::int64_t(a.u64());
    else if (a.is("--resets")) reset_pct = std::int64_t(a.u64());
    else if (a.is("--bug")) bug = true;
    else return false;
    return true;
  });
  if (bp_pct >= 100 || reset_pct > 100) {
    std::fprintf(stderr, "--backpressure is a percentage below 100 (100 would never take a result), --resets 0..100\n");
    return 2;
  }
  const StageParams st;
  const unsigned lat = frustum::latency(st.add, st.mul) + (bug ? 1 : 0);
  const std::uint64_t seed = args.seed, n = args.random;
  std::printf("frustum_cosim: stages add/mul %u/%u, latency %u, TagBits %u; backpressure %s, resets %lld%%; seed %llu, "
              "%llu packets%s\n",
              st.add, st.mul, frustum::latency(st.add, st.mul), unsigned(FR_TAG_BITS),
              bp_pct < 0 ? "mixed" : (std::to_string(bp_pct) + "%").c_str(), (long long)reset_pct,
              (unsigned long long)seed, (unsigned long long)n, bug ? " (model bug injected)" : "");
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint64_t xrand = seed * 31 + 17;
  const auto sim = make_top<Vtrisect_frustum>(argc, argv, xrand);
  Vtrisect_frustum* top = sim.top.get();
  Rand r{fp::SplitMix64(seed)};
  Failures fail;
  const std::string replay = replay_command(argv[0], args) + " --resets " + std::to_string(reset_pct) +
                             (bp_pct >= 0 ? " --backpressure " + std::to_string(bp_pct) : "") + (bug ? " --bug" : "");
  std::map<std::string, std::uint64_t> op_vec, op_mm, kinds;
  auto mism = [&](const std::string& op, const std::string& d) {
    ++op_mm[op];
    fail.mismatch(op, d, replay);
  };

  std::uint64_t cycle = 0, packets = 0, with_frustum = 0, resets = 0, stall_cycles = 0, early_presented = 0;
  auto drive = [&](const Packet& p, bool valid) {
    top->in_valid_i = valid;
    top->in_tag_i = p.tag;
    for (int k = 0; k < 4; ++k)
      for (int i = 0; i < 3; ++i) top->corner_i[3 * k + i] = p.c[k][i];
    for (int i = 0; i < 3; ++i) top->origin_i[i] = p.o[i];
    top->mag_i = p.mag;
  };
  auto edge = [&]() {
    clock_edge(top);
    ++cycle;
  };
  // reset with random inputs, as a top would
  drive(make_packet(r), r.u64() & 1);
  top->out_ready_i = r.u64() & 1;
  reset_and_start(top, 3);

  bool inside = false;  // the harness's view: a packet accepted and its result not yet taken
  // The next packet, when it was presented while the builder was busy: a valid/ready source
  // must keep it (and its payload) until it is taken.
  std::optional<Packet> held;
  // One packet from its presentation to the result taken; reset_at >= 0: a reset in that
  // cycle after acceptance instead (returns false).
  auto run_packet = [&](const Packet& p, long long reset_at, std::array<bits, 16>* planes, bool* ok) -> bool {
    held.reset();
    drive(p, true);
    top->eval();
    // accept
    for (std::uint64_t w = 0; !top->in_ready_o; ++w) {
      if (w > 4 * lat + 100) {
        fail.protocol_error("in_ready_o never rose");
        return true;
      }
      top->out_ready_i = 1;
      edge();
      top->eval();
    }
    if (inside) fail.protocol_error("in_ready_o high with a packet inside (cycle " + std::to_string(cycle) + ")");
    top->out_ready_i = r.u64() & 1;
    top->eval();
    edge();  // the acceptance edge
    inside = true;
    const std::uint64_t accepted = cycle - 1;
    // while busy: random inputs with in_valid_i low, or the next packet held
    const bool hold_next = reset_at < 0 && r.u64() % 4 == 0;
    bool seen = false;  // out_valid_o has been high
    Packet idle = make_packet(r);
    if (hold_next) ++early_presented;
    for (std::uint64_t c = 1;; ++c) {
      if (!hold_next) idle = make_packet(r);
      drive(idle, hold_next);
      const bool ready = bp_pct >= 0 ? std::int64_t(r.u64() % 100) >= bp_pct : (r.u64() % 100) >= (c % 7) * 12;
      top->out_ready_i = ready;
      top->eval();
      if ((long long)c == reset_at) {
        top->rst_ni = 0;
        for (unsigned i = 1 + unsigned(r.u64() % 3); i > 0; --i) edge();
        top->rst_ni = 1;
        inside = false;
        ++resets;
        return false;
      }
      if (top->in_ready_o) fail.protocol_error("in_ready_o high while busy (cycle " + std::to_string(cycle) + ")");
      if (top->out_valid_o) {
        if (!seen) {
          seen = true;
          ++op_vec["timing"];
          if (cycle - accepted != lat)
            mism("timing", "packet " + std::to_string(packets) + ": out_valid_o " + std::to_string(cycle - accepted) +
                               " cycles after acceptance, frustum::latency gives " + std::to_string(lat));
          for (int w = 0; w < 16; ++w) planes->at(w) = top->plane_o[w];
          *ok = top->out_ok_o;
          if (std::uint32_t(top->out_tag_o) != p.tag) mism("tag", "packet " + std::to_string(packets) + ": tag differs");
          ++op_vec["tag"];
        } else {
          bool same = *ok == bool(top->out_ok_o);
          for (int w = 0; w < 16; ++w) same = same && planes->at(w) == top->plane_o[w];
          if (!same) fail.protocol_error("outputs changed while out_ready_i was low");
        }
        if (ready) {
          edge();
          inside = false;
          if (hold_next) held = idle;
          return true;
        }
        ++stall_cycles;
      } else if (c > 4 * lat + 100) {
        fail.protocol_error("no result (out_valid_o) " + std::to_string(c) + " cycles after acceptance");
        return true;
      }
      edge();
    }
  };

  while (packets < n && fail.mismatches < 1000) {
    const bool was_held = held.has_value();
    const Packet p = was_held ? *held : make_packet(r);
    ++kinds[p.kind];
    for (unsigned i = was_held ? 0 : unsigned(r.u64() % 3); i > 0; --i) {  // idle cycles, random inputs
      drive(make_packet(r), false);
      top->out_ready_i = r.u64() & 1;
      top->eval();
      if (top->out_valid_o) fail.protocol_error("out_valid_o while idle");
      edge();
    }
    std::array<bits, 16> got{};
    bool ok = false;
    if (!was_held && std::int64_t(r.u64() % 100) < reset_pct) run_packet(p, (long long)(1 + r.u64() % (lat + 8)), &got, &ok);
    run_packet(p, -1, &got, &ok);
    model::Frustum want{};
    const bool want_ok = model::packet_frustum<fp::RefArith>(p.c, p.o, p.mag, want);
    ++op_vec["ok"];
    if (ok != want_ok) mism("ok", "packet " + std::to_string(packets) + " (" + p.kind + "): RTL ok " +
                                      std::to_string(ok) + ", packet_frustum " + std::to_string(want_ok));
    if (want_ok && ok) {
      ++with_frustum;
      ++op_vec["plane"];
      for (int k = 0; k < 4; ++k) {
        const bits w[4] = {want.planes[k].n[0], want.planes[k].n[1], want.planes[k].n[2], want.planes[k].d};
        for (int j = 0; j < 4; ++j)
          if (got[4 * k + j] != w[j]) {
            char buf[200];
            std::snprintf(buf, sizeof buf, "packet %llu (%s) plane %d word %d: RTL %08x, packet_frustum %08x",
                          (unsigned long long)packets, p.kind.c_str(), k, j, got[4 * k + j], w[j]);
            mism("plane", buf);
            k = 4;
            break;
          }
      }
    }
    ++packets;
  }
  top->final();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const bool pass = fail.mismatches == 0 && packets >= n;
  std::printf("frustum_cosim: %llu packets (%llu camera, %llu raw, %llu degenerate), %llu with a frustum, %llu cycles, "
              "%llu resets, %llu stalled output cycles, %llu presented early: %llu mismatches, %.1f s: %s\n",
              (unsigned long long)packets, (unsigned long long)kinds["camera"], (unsigned long long)kinds["raw"],
              (unsigned long long)kinds["degenerate"], (unsigned long long)with_frustum, (unsigned long long)cycle,
              (unsigned long long)resets, (unsigned long long)stall_cycles, (unsigned long long)early_presented,
              (unsigned long long)fail.mismatches, secs, pass ? "PASS" : "FAIL");
  if (!args.json.empty()) {
    JsonObject params, opts, ops, kinds_j;
    params.u64("AddStages", st.add).u64("MulStages", st.mul).u64("TagBits", FR_TAG_BITS).u64("latency", lat);
    opts.u64("random", n).i64("backpressure", bp_pct).u64("resets_pct", std::uint64_t(reset_pct)).boolean("bug", bug);
    for (const char* op : {"ok", "plane", "timing", "tag"}) ops.obj(op, op_result(op_vec[op], op_mm[op]));
    for (const auto& [k, v] : kinds) kinds_j.u64(k, v);
    JsonObject o = result_head("frustum_cosim", "trisect_frustum", argc, argv, seed, xrand, params, opts, ops);
    result_failures(o, fail, packets);
    o.u64("packets", packets).u64("with_frustum", with_frustum).obj("packet_kinds", kinds_j).u64("resets", resets)
        .u64("stall_cycles", stall_cycles).u64("presented_early", early_presented).u64("cycles", cycle)
        .num("seconds", secs).boolean("pass", pass);
    if (!write_json(args.json, o)) return 2;
  }
  return pass ? 0 : 1;
}
