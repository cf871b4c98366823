// Statistics registry: every component registers its counters once (name -> address) and the
// simulator dumps them all as one flat JSON object at the end of a frame.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace trisect::sim {

class StatRegistry {
 public:
  // Names are unique; registering one twice is a programming error (std::logic_error).
  void add(const std::string& name, const std::uint64_t* counter);
  void add_real(const std::string& name, double value);  // a value fixed at registration
  std::string json() const;
  std::uint64_t get(const std::string& name) const;  // std::out_of_range if unknown

 private:
  std::vector<std::pair<std::string, const std::uint64_t*>> counters_;
  std::vector<std::pair<std::string, double>> reals_;
  bool has(const std::string& name) const;
};

}  // namespace trisect::sim
