// Reproducible random streams implemented here (not <random>'s distributions, whose output
// differs between standard libraries). A stream is identified by a seed derived from a parent
// seed and a name, so adding a stream never shifts another's numbers.
#pragma once

#include <cstdint>
#include <string_view>

namespace grasplab {

// 64-bit seed for a named child stream of `parent` (SplitMix64 of parent ^ FNV-1a(name)).
std::uint64_t deriveSeed(std::uint64_t parent, std::string_view name);
std::uint64_t deriveSeed(std::uint64_t parent, std::uint64_t index);

// xoshiro256++ with Box-Muller normals.
class RandomStream {
 public:
  explicit RandomStream(std::uint64_t seed = 0);
  std::uint64_t nextU64();
  double uniform();                              // [0, 1)
  double uniform(double lo, double hi);          // [lo, hi)
  double normal();                               // mean 0, standard deviation 1
  double normal(double mean, double sigma) { return mean + sigma * normal(); }

 private:
  std::uint64_t s_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace grasplab
