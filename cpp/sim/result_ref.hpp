// Cycle models of the result writer (rtl/trisect_result_wr.sv, docs/memory.md "Result
// writer"), header-only and free of Verilator, so that cpp/sim can reuse them:
//
//  * WriterRef: the block itself, cycle by cycle. outputs() are its outputs in the current
//    cycle (they depend on its registers only; inc() adds the one combinational output, the
//    counter increments of a beat taken this cycle); step(in) is the clock edge with this
//    cycle's inputs.
//  * PortWriterModel: trisect_mem_port's write path for this one writer (no other writer
//    competing for AW) in front of a memory that is always ready on AW and W and answers
//    each burst's B `latency` cycles after its last W beat.
//  * ResultPath: the two together, what the simulator follows: offer a record each cycle,
//    see whether it was taken, when each B arrives and when the frame is done.
//
// Usage (one iteration per clock cycle `now`):
//   ResultPath p(params, latency);
//   const ResultPath::Out o = p.outputs();     // rec_ready, done, ...
//   p.step(in);                                // in.rec_valid / in.rec, start, clear
#pragma once

#include <cstdint>
#include <deque>
#include <vector>

namespace trisect::result {

constexpr std::uint32_t kNoPrim = 0xffffffffu;
constexpr unsigned kRecordBytes = 16;

struct Params {
  unsigned data_width = 256;  // DataWidth: 128..1024, a power of two
  unsigned addr_width = 32;   // AddrWidth
  unsigned max_bursts = 8;    // MaxBursts: commanded bursts without their B
  unsigned queue_depth = 4;   // QueueDepth: beats pushed, data not yet taken
  unsigned wr_order_depth = 4;  // the port's WrOrderDepth (PortWriterModel only)
  unsigned beat_bytes() const { return data_width / 8; }
  unsigned slots() const { return data_width / 128; }  // records per beat
};

struct Record {
  std::uint32_t pixel = 0, t = 0, u = 0, v = 0, prim = kNoPrim;
};

// One beat of the queue: its address / beat bytes, data (32-bit words, word 0 = bits 31:0),
// the records it carries (one bit per 16-byte slot) and which of them are hits.
struct Beat {
  std::uint64_t beat = 0;
  std::vector<std::uint32_t> data;
  std::uint32_t mask = 0, hits = 0;
};

inline unsigned popcount32(std::uint32_t x) {
  unsigned n = 0;
  for (; x; x &= x - 1) ++n;
  return n;
}

class WriterRef {
 public:
  struct In {
    bool start = false, clear = false;
    std::uint64_t base = 0, frame_records = 0;
    bool rec_valid = false;
    Record rec;
    bool req_ready = false, data_ready = false, done = false;  // the port's wr_* to the writer
  };
  struct Out {
    bool rec_ready = false;
    bool req_valid = false;
    std::uint64_t req_addr = 0;
    bool data_valid = false;
    const Beat* data = nullptr;  // the head beat when data_valid
    bool busy = false, done = false, error = false, idle = true;
    std::uint64_t records = 0, hits = 0, beats = 0, bytes = 0;  // counters
  };
  struct Inc {
    unsigned records = 0, hits = 0, bytes = 0;
  };

  explicit WriterRef(const Params& p) : p_(p) {}

  void reset() { *this = WriterRef(p_); }

  const Params& params() const { return p_; }

  Out outputs() const {
    Out o;
    o.rec_ready = error_ || (active_ && taken_ != expect_ && q_.size() < p_.queue_depth);
    o.req_valid = q_.size() != cmd_ && out_ < p_.max_bursts;
    if (o.req_valid) o.req_addr = q_[cmd_].beat * p_.beat_bytes();
    o.data_valid = cmd_ != 0;
    if (o.data_valid) o.data = &q_.front();
    o.busy = active_;
    o.done = done_;
    o.error = error_;
    o.idle = !pend_valid_ && q_.empty() && out_ == 0;
    o.records = cnt_rec_;
    o.hits = cnt_hit_;
    o.beats = cnt_beat_;
    o.bytes = cnt_byte_;
    return o;
  }

  // The increments of this cycle (inc_*_o): the head beat's records when the port takes it.
  Inc inc(bool data_ready) const {
    Inc i;
    if (cmd_ != 0 && data_ready) {
      i.records = popcount32(q_.front().mask);
      i.hits = popcount32(q_.front().hits);
      i.bytes = kRecordBytes * i.records;
    }
    return i;
  }

  // WSTRB of a beat: 16 strobes per record slot, as 32-bit words.
  std::vector<std::uint32_t> strobes(const Beat& b) const {
    std::vector<std::uint32_t> s((p_.beat_bytes() + 31) / 32, 0);
    for (unsigned k = 0; k < p_.slots(); ++k)
      if ((b.mask >> k) & 1)
        for (unsigned j = 0; j < 16; ++j) s[(16 * k + j) / 32] |= 1u << ((16 * k + j) % 32);
    return s;
  }

  // The clock edge.
  void step(const In& in) {
    const Out o = outputs();
    const bool drop = error_;
    const bool rec_fire = in.rec_valid && o.rec_ready;
    const bool all_taken = taken_ == expect_;
    const std::uint64_t amask = p_.addr_width >= 64 ? ~0ull : (1ull << p_.addr_width) - 1;
    const std::uint64_t addr = (base_ + std::uint64_t(in.rec.pixel) * kRecordBytes) & amask;
    const unsigned off = log2(p_.beat_bytes());
    const std::uint64_t beat = addr >> off;
    const unsigned slot = unsigned(addr >> 4) & (p_.slots() - 1);

    // merge (trisect_result_wr "input and merging")
    const bool same = pend_valid_ && pend_.beat == beat;
    Beat merged = same ? pend_ : Beat{beat, std::vector<std::uint32_t>(p_.data_width / 32, 0), 0, 0};
    merged.data[4 * slot + 0] = in.rec.t;
    merged.data[4 * slot + 1] = in.rec.u;
    merged.data[4 * slot + 2] = in.rec.v;
    merged.data[4 * slot + 3] = in.rec.prim;
    merged.mask |= 1u << slot;
    if (in.rec.prim != kNoPrim) merged.hits |= 1u << slot;
    else merged.hits &= ~(1u << slot);
    const std::uint32_t full = p_.slots() >= 32 ? ~0u : (1u << p_.slots()) - 1;

    bool push = false, pend_valid_d = pend_valid_;
    Beat push_beat = pend_, pend_d = pend_;
    const bool flush_end = pend_valid_ && active_ && all_taken && q_.size() < p_.queue_depth;
    if (rec_fire && !drop) {
      if (pend_valid_ && !same) {
        push = true;
        pend_d = merged;
      } else if (merged.mask == full) {
        push = true;
        push_beat = merged;
        pend_valid_d = false;
      } else {
        pend_valid_d = true;
        pend_d = merged;
      }
    } else if (flush_end) {
      push = true;
      pend_valid_d = false;
    }
    if (in.clear) pend_valid_d = false;

    const bool cmd_fire = o.req_valid && in.req_ready;
    const bool data_fire = o.data_valid && in.data_ready;
    const Inc i = inc(in.data_ready);
    if (data_fire) q_.pop_front();
    if (push) q_.push_back(push_beat);
    std::size_t cmd_d = cmd_ + (cmd_fire ? 1 : 0) - (data_fire ? 1 : 0);
    if (in.clear) q_.resize(cmd_d);  // beats not yet commanded are dropped
    const unsigned out_d = out_ + (cmd_fire ? 1 : 0) - ((in.done && out_ != 0) ? 1 : 0);
    const std::uint64_t taken_d = taken_ + ((rec_fire && !drop) ? 1 : 0);
    const bool frame_end = active_ && taken_d == expect_ && !pend_valid_d && q_.empty() && out_d == 0;
    const bool start = in.start && !active_ && !in.clear;

    pend_valid_ = pend_valid_d;
    pend_ = pend_d;
    cmd_ = cmd_d;
    out_ = out_d;
    if (in.clear || start) {
      cnt_rec_ = cnt_hit_ = cnt_beat_ = cnt_byte_ = 0;
    } else if (data_fire) {
      cnt_rec_ += i.records;
      cnt_hit_ += i.hits;
      cnt_beat_ += 1;
      cnt_byte_ += i.bytes;
    }
    if (in.clear) {
      active_ = done_ = error_ = false;
    } else if (start) {
      const bool bad = (in.base & 15) != 0;
      active_ = !bad;
      done_ = false;
      error_ = bad;
      base_ = in.base & amask;
      expect_ = in.frame_records;
      taken_ = 0;
    } else {
      taken_ = taken_d;
      if (frame_end) {
        active_ = false;
        done_ = true;
      }
    }
  }

 private:
  static unsigned log2(unsigned x) {
    unsigned n = 0;
    while ((1u << n) < x) ++n;
    return n;
  }

  Params p_;
  bool active_ = false, done_ = false, error_ = false;
  std::uint64_t base_ = 0, expect_ = 0, taken_ = 0;
  bool pend_valid_ = false;
  Beat pend_;
  std::deque<Beat> q_;   // the beat queue, head first
  std::size_t cmd_ = 0;  // commanded beats from the head
  unsigned out_ = 0;     // commanded bursts without their B
  std::uint64_t cnt_rec_ = 0, cnt_hit_ = 0, cnt_beat_ = 0, cnt_byte_ = 0;
};

// trisect_mem_port's path for one writer (single-beat bursts, no other writer) in front of a
// memory that takes every AW and W at once and answers B `latency` cycles after the W beat:
// a command is taken while fewer than WrOrderDepth bursts wait for their data (the AW
// register is free every cycle); a beat is taken in any cycle with a burst waiting (the W
// register is free every cycle); the beat is on W in the next cycle, its B `latency` later.
class PortWriterModel {
 public:
  PortWriterModel(unsigned wr_order_depth, std::uint64_t latency) : wod_(wr_order_depth), lat_(latency) {}
  void reset() {
    wo_ = 0;
    b_.clear();
  }
  bool req_ready() const { return wo_ < wod_; }
  bool data_ready() const { return wo_ != 0; }
  bool done(std::uint64_t now) const { return !b_.empty() && b_.front() == now; }
  // The clock edge of cycle `now`, with this cycle's handshakes.
  void step(std::uint64_t now, bool cmd_fire, bool data_fire) {
    if (done(now)) b_.pop_front();
    wo_ = wo_ + (cmd_fire ? 1 : 0) - (data_fire ? 1 : 0);
    if (data_fire) {
      // W at now + 1; one B per cycle, in order
      const std::uint64_t due = now + 1 + lat_;
      b_.push_back(b_.empty() ? due : std::max(due, b_.back() + 1));
    }
  }

 private:
  unsigned wod_, wo_ = 0;
  std::uint64_t lat_;
  std::deque<std::uint64_t> b_;
};

// The writer behind the port model: the timing the simulator reproduces.
class ResultPath {
 public:
  struct In {
    bool start = false, clear = false;
    std::uint64_t base = 0, frame_records = 0;
    bool rec_valid = false;
    Record rec;
  };
  struct Out {
    WriterRef::Out w;
    bool wr_done = false;  // a B response this cycle
  };
  ResultPath(const Params& p, std::uint64_t latency) : w_(p), port_(p.wr_order_depth, latency) {}
  void reset() {
    w_.reset();
    port_.reset();
  }
  std::uint64_t now() const { return now_; }
  Out outputs() const { return {w_.outputs(), port_.done(now_)}; }
  void step(const In& in) {
    const WriterRef::Out o = w_.outputs();
    WriterRef::In wi;
    wi.start = in.start;
    wi.clear = in.clear;
    wi.base = in.base;
    wi.frame_records = in.frame_records;
    wi.rec_valid = in.rec_valid;
    wi.rec = in.rec;
    wi.req_ready = port_.req_ready();
    wi.data_ready = port_.data_ready();
    wi.done = port_.done(now_);
    const bool cmd_fire = o.req_valid && wi.req_ready, data_fire = o.data_valid && wi.data_ready;
    w_.step(wi);
    port_.step(now_, cmd_fire, data_fire);
    ++now_;
  }
  const WriterRef& writer() const { return w_; }

 private:
  WriterRef w_;
  PortWriterModel port_;
  std::uint64_t now_ = 0;
};

}  // namespace trisect::result
