#include "sim/stats.hpp"

#include <cstdio>
#include <stdexcept>

namespace trisect::sim {

bool StatRegistry::has(const std::string& name) const {
  for (const auto& [n, _] : counters_)
    if (n == name) return true;
  for (const auto& [n, _] : reals_)
    if (n == name) return true;
  return false;
}

void StatRegistry::add(const std::string& name, const std::uint64_t* counter) {
  if (has(name)) throw std::logic_error("statistic registered twice: " + name);
  counters_.emplace_back(name, counter);
}

void StatRegistry::add_real(const std::string& name, double value) {
  if (has(name)) throw std::logic_error("statistic registered twice: " + name);
  reals_.emplace_back(name, value);
}

std::uint64_t StatRegistry::get(const std::string& name) const {
  for (const auto& [n, p] : counters_)
    if (n == name) return *p;
  throw std::out_of_range("unknown statistic: " + name);
}

std::string StatRegistry::json() const {
  std::string s = "{";
  bool first = true;
  char buf[64];
  for (const auto& [n, p] : counters_) {
    s += first ? "\n  \"" : ",\n  \"";
    first = false;
    s += n + "\": " + std::to_string(*p);
  }
  for (const auto& [n, v] : reals_) {
    s += first ? "\n  \"" : ",\n  \"";
    first = false;
    std::snprintf(buf, sizeof buf, "%.17g", v);
    s += n + "\": " + buf;
  }
  s += "\n}\n";
  return s;
}

}  // namespace trisect::sim
