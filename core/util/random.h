// Counter-based random numbers: a value depends only on the counters it is drawn from (seed,
// frame, pixel; seed, trajectory, kick), never on the order in which threads draw, so results do
// not depend on scheduling. SplitMix64 (Steele, Lea and Flood, "Fast splittable pseudorandom
// number generators", OOPSLA 2014) is the mixing function.
#pragma once

#include <cstdint>

namespace de {

// The odd constant 2⁶⁴/φ that SplitMix64 adds per step; also a good multiplier to spread keys.
inline constexpr std::uint64_t kGoldenGamma = 0x9E3779B97F4A7C15ull;

// One SplitMix64 step: a bijection of 64 bits with good avalanche.
constexpr std::uint64_t splitmix64(std::uint64_t x) {
  x += kGoldenGamma;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// The top 24 bits of x as a float in [0, 1); the top 53 bits as a double in [0, 1).
constexpr float unit_float(std::uint64_t x) { return float(x >> 40) * (1.0f / 16777216.0f); }
constexpr double unit_double(std::uint64_t x) { return double(x >> 11) * (1.0 / 9007199254740992.0); }

// A stream of uniform numbers keyed by three counters.
class CounterRandom {
 public:
  CounterRandom() = default;
  CounterRandom(std::uint64_t seed, std::uint64_t a, std::uint64_t b)
      : state_(splitmix64(seed ^ splitmix64(a ^ splitmix64(b)))) {}
  float next_float() {  // uniform in [0, 1)
    state_ = splitmix64(state_);
    return unit_float(state_);
  }

 private:
  std::uint64_t state_ = 0;
};

}  // namespace de
