#include "sim/config.hpp"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <stdexcept>

namespace trisect::sim {
namespace {

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument(what); }

// Shortest round-trip text, fixed notation unless the magnitude makes it unreadable.
std::string fmt_real(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const double a = std::fabs(v);
  const auto fmt = (a != 0.0 && (a >= 1e15 || a < 1e-4)) ? std::chars_format::scientific : std::chars_format::fixed;
  const auto res = std::to_chars(buf, buf + sizeof buf, v, fmt);
  return std::string(buf, res.ptr);
}

std::string with_unit(const cfg::RunKey& k) { return *k.unit ? std::string(" ") + k.unit : std::string(); }

std::string allowed(const cfg::RunKey& k) {
  std::string s;
  switch (k.type) {
    case cfg::KeyType::kInt:
      if (!k.values.empty()) {
        s = "one of ";
        for (std::size_t i = 0; i < k.values.size(); ++i) s += (i ? ", " : "") + std::to_string(k.values[i]);
        return s;
      }
      s = std::to_string(k.imin) + ".." + std::to_string(k.imax) + with_unit(k);
      return k.pow2 ? "a power of two in " + s : s;
    case cfg::KeyType::kReal: return fmt_real(k.rmin) + ".." + fmt_real(k.rmax) + with_unit(k);
    case cfg::KeyType::kBool: return "true or false";
    case cfg::KeyType::kChoice:
      s = "one of ";
      for (std::size_t i = 0; i < k.names.size(); ++i) s += std::string(i ? ", " : "") + k.names[i];
      return s;
  }
  return s;
}

const char* type_name(cfg::KeyType t) {
  switch (t) {
    case cfg::KeyType::kInt: return "int (an integer)";
    case cfg::KeyType::kReal: return "float (a number)";
    case cfg::KeyType::kBool: return "bool (true or false)";
    case cfg::KeyType::kChoice: return "str (a name)";
  }
  return "?";
}

std::string shown(const RawValue& v) {
  switch (v.kind) {
    case RawValue::Kind::kInt: return std::to_string(v.i);
    case RawValue::Kind::kBigInt: return v.s;
    case RawValue::Kind::kReal: return fmt_real(v.r);
    case RawValue::Kind::kBool: return v.b ? "true" : "false";
    case RawValue::Kind::kString: return "'" + v.s + "'";
    case RawValue::Kind::kOther: return v.s;
  }
  return "?";
}

[[noreturn]] void out_of_range(const cfg::RunKey& k, const std::string& shown_value, bool negative) {
  const std::string head = std::string(k.name) + " = " + shown_value;
  if (negative) bad(head + " must not be negative (allowed: " + allowed(k) + ")");
  bad(head + " is out of range (allowed: " + allowed(k) + ")");
}

// Range of one stored value; the setters are only called with values that pass.
void check_value(const cfg::RunKey& k, cfg::KeyValue v) {
  switch (k.type) {
    case cfg::KeyType::kInt:
      if (!k.values.empty()) {
        if (std::find(k.values.begin(), k.values.end(), v.i) == k.values.end())
          bad(std::string(k.name) + " = " + std::to_string(v.i) + " is not " + allowed(k));
        return;
      }
      if (v.i < k.imin || v.i > k.imax) out_of_range(k, std::to_string(v.i), v.i < 0 && k.imin >= 0);
      if (k.pow2 && !std::has_single_bit(std::uint64_t(v.i)))
        bad(std::string(k.name) + " = " + std::to_string(v.i) + " must be a power of two (allowed: " + allowed(k) + ")");
      return;
    case cfg::KeyType::kReal:
      if (!std::isfinite(v.r)) bad(std::string(k.name) + " = " + fmt_real(v.r) + " is not a finite number");
      if (v.r < k.rmin || v.r > k.rmax) out_of_range(k, fmt_real(v.r), v.r < 0 && k.rmin >= 0);
      return;
    case cfg::KeyType::kBool: return;
    case cfg::KeyType::kChoice:
      if (v.i < 0 || std::size_t(v.i) >= k.names.size())
        bad(std::string(k.name) + " = choice #" + std::to_string(v.i) + " is not " + allowed(k));
      return;
  }
}

// The stored form of a raw value; a wrong type or a value that does not fit is an error
// before any narrowing conversion.
cfg::KeyValue convert(const cfg::RunKey& k, const RawValue& v) {
  using Kind = RawValue::Kind;
  const auto wrong_type = [&] { bad(std::string(k.name) + " must be " + type_name(k.type) + ", got " + shown(v)); };
  cfg::KeyValue out;
  switch (k.type) {
    case cfg::KeyType::kInt:
      if (v.kind == Kind::kBigInt) out_of_range(k, v.s, !v.s.empty() && v.s[0] == '-' && k.imin >= 0);
      if (v.kind != Kind::kInt) wrong_type();
      out.i = v.i;
      break;
    case cfg::KeyType::kReal:
      if (v.kind == Kind::kBigInt) out_of_range(k, v.s, !v.s.empty() && v.s[0] == '-' && k.rmin >= 0);
      if (v.kind == Kind::kInt) out.r = double(v.i);
      else if (v.kind == Kind::kReal) out.r = v.r;
      else wrong_type();
      break;
    case cfg::KeyType::kBool:
      if (v.kind != Kind::kBool) wrong_type();
      out.i = v.b ? 1 : 0;
      break;
    case cfg::KeyType::kChoice: {
      if (v.kind != Kind::kString) wrong_type();
      const auto it = std::find(k.names.begin(), k.names.end(), std::string_view(v.s));
      if (it == k.names.end()) bad(std::string(k.name) + " = '" + v.s + "' is not " + allowed(k));
      out.i = it - k.names.begin();
      break;
    }
  }
  check_value(k, out);
  return out;
}

std::string_view section_of(std::string_view name) { return name.substr(0, name.rfind('.')); }

[[noreturn]] void unknown_key(std::string_view key) {
  const std::string_view section = section_of(key);
  std::string known;
  bool section_known = false;
  for (const cfg::RunKey& k : cfg::kRunKeys)
    if (section_of(k.name) == section) {
      section_known = true;
      known += (known.empty() ? "" : ", ") + std::string(std::string_view(k.name).substr(section.size() + 1));
    }
  if (section_known)
    bad("unknown key '" + std::string(key) + "' (known keys of [" + std::string(section) + "]: " + known + ")");
  std::string sections;
  std::string_view last;
  for (const cfg::RunKey& k : cfg::kRunKeys)
    if (section_of(k.name) != last) {
      last = section_of(k.name);
      sections += (sections.empty() ? "" : ", ") + std::string(last);
    }
  bad("unknown section [" + std::string(section) + "] in key '" + std::string(key) + "' (known: " + sections + ")");
}

}  // namespace

std::uint32_t cache_sets(const CacheConfig& c) { return c.size_bytes / (c.line_bytes * c.ways); }

std::uint64_t cache_storage_bits(const CacheConfig& c) {
  const std::uint64_t lines = c.size_bytes / c.line_bytes;
  const unsigned offset_bits = std::countr_zero(c.line_bytes);
  const unsigned index_bits = std::countr_zero(cache_sets(c));
  const std::uint64_t tag_bits = 32 - offset_bits - index_bits + 1;  // + valid
  return lines * (std::uint64_t(c.line_bytes) * 8 + tag_bits);
}

void check_cache_geometry(const CacheConfig& c, const std::string& name) {
  for (const auto& [field, v] : {std::pair{"size_bytes", c.size_bytes}, std::pair{"line_bytes", c.line_bytes},
                                 std::pair{"ways", c.ways}, std::pair{"banks", c.banks}})
    if (!std::has_single_bit(v)) bad(name + "." + field + " = " + std::to_string(v) + " must be a power of two");
  if (std::uint64_t(c.line_bytes) * c.ways > c.size_bytes)
    bad(name + ": size_bytes = " + std::to_string(c.size_bytes) + " must be >= line_bytes * ways = " +
        std::to_string(std::uint64_t(c.line_bytes) * c.ways) + " (at least one set)");
  if (c.banks > c.size_bytes / c.line_bytes)
    bad(name + ".banks = " + std::to_string(c.banks) + " must not exceed the " +
        std::to_string(c.size_bytes / c.line_bytes) + " lines");
  if (c.hit_latency < 1) bad(name + ".hit_latency must be >= 1");
  if (c.mshrs < 1) bad(name + ".mshrs must be >= 1");
}

const cfg::RunKey* find_key(std::string_view name) {
  for (const cfg::RunKey& k : cfg::kRunKeys)
    if (name == k.name) return &k;
  return nullptr;
}

void SimConfig::set(std::string_view key, const RawValue& v) {
  const cfg::RunKey* k = find_key(key);
  if (!k) unknown_key(key);
  k->set(*this, convert(*k, v));
}

void SimConfig::validate() const {
  for (const cfg::RunKey& k : cfg::kRunKeys) check_value(k, k.get(*this));
  // Rules that relate keys (each key's own range is in config/trisect.toml).
  if (sim.threads > cfg::tag_count(iu.tag_bits))
    bad("sim.threads = " + std::to_string(sim.threads) + " exceeds the 2^iu.tag_bits = " +
        std::to_string(cfg::tag_count(iu.tag_bits)) + " thread tags");
  if (render.tile % sim.packet_width != 0)
    bad("sim.packet_width = " + std::to_string(sim.packet_width) + " must divide render.tile = " +
        std::to_string(render.tile));
  if (traversal.stack_depth < cfg::kBvhMaxDepth)
    bad("traversal.stack_depth = " + std::to_string(traversal.stack_depth) + " must be >= bvh.max_depth = " +
        std::to_string(cfg::kBvhMaxDepth) + " (the deepest tree the builder makes)");
  if (sim.stack_entries > traversal.stack_depth)
    bad("sim.stack_entries = " + std::to_string(sim.stack_entries) + " must not exceed traversal.stack_depth = " +
        std::to_string(traversal.stack_depth));
  check_cache_geometry(cache.node, "cache.node");
  check_cache_geometry(cache.index, "cache.index");
  check_cache_geometry(cache.vertex, "cache.vertex");
  if (dram_millibytes_per_cycle() < 1)
    bad("dram.bandwidth_gbps = " + fmt_real(dram.bandwidth_gbps) + " is below 0.001 bytes per cycle at sim.clock_mhz = " +
        fmt_real(sim.clock_mhz));
}

std::uint32_t SimConfig::dram_latency_cycles() const {
  // Both factors are range-checked: at most 10^6 ns x 10^4 MHz / 1000 = 10^7 cycles.
  return std::uint32_t(std::ceil(dram.latency_ns * sim.clock_mhz / 1000.0 - 1e-9));
}

std::uint64_t SimConfig::dram_millibytes_per_cycle() const {
  // bytes/cycle = GB/s * 1e9 / (MHz * 1e6); at most 10^5 * 10^6 / 1 = 10^11.
  return std::uint64_t(std::llround(dram.bandwidth_gbps * 1e6 / sim.clock_mhz));
}

}  // namespace trisect::sim
