// Verilated signals of any width as vectors of 32-bit words (word 0 = bits 31:0): Verilator
// stores up to 64 bits in an integer and wider signals in a VlWide array.
#pragma once

#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "verilated.h"

namespace trisect::verif {

using Words32 = std::vector<std::uint32_t>;

template <class T>
void set_wide(T& sig, const Words32& w) {
  if constexpr (std::is_integral_v<T>) {
    std::uint64_t v = w.empty() ? 0 : w[0];
    if constexpr (sizeof(T) > 4) v |= w.size() > 1 ? std::uint64_t(w[1]) << 32 : 0;
    sig = static_cast<T>(v);
  } else {
    for (std::size_t i = 0; i < sizeof(sig) / 4; ++i) sig[i] = i < w.size() ? w[i] : 0;
  }
}

template <class T>
Words32 get_wide(const T& sig, unsigned bits) {
  Words32 w((bits + 31) / 32, 0);
  if constexpr (std::is_integral_v<T>) {
    const std::uint64_t v = sig;
    w[0] = std::uint32_t(v);
    if (w.size() > 1) w[1] = std::uint32_t(v >> 32);
  } else {
    for (std::size_t i = 0; i < w.size(); ++i) w[i] = sig[i];
  }
  if (bits % 32) w.back() &= (1u << (bits % 32)) - 1;
  return w;
}

inline std::string hex_words(const Words32& w) {
  std::string s;
  char buf[12];
  for (std::size_t i = w.size(); i-- > 0;) {
    std::snprintf(buf, sizeof buf, "%08x", w[i]);
    s += buf;
  }
  return s;
}

}  // namespace trisect::verif
