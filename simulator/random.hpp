#pragma once
// Deterministic randomness: the same seed gives the same bytes on every run and thread count.
// Sequential draws (world building) use Rng; per-ray draws hash (seed, frame, ray, k) statelessly so that
// ray order and thread count cannot change the result.
#include <cmath>
#include <cstdint>

namespace sp {

constexpr std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

inline double to_unit(std::uint64_t x) { return double(x >> 11) * 0x1.0p-53; }  // [0, 1)

inline std::uint64_t hash_combine(std::uint64_t a, std::uint64_t b) { return splitmix64(a ^ splitmix64(b)); }

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(splitmix64(seed)) {}
  std::uint64_t next() { return splitmix64(state_++); }
  double uniform() { return to_unit(next()); }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  int uniform_int(int a, int b) { return a + int(uniform() * double(b - a + 1)); }  // inclusive
  bool chance(double p) { return uniform() < p; }
  double normal() {  // Box-Muller, implementation-independent (unlike std::normal_distribution)
    const double u1 = 1.0 - uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
  // Poisson-process gap with `rate` events per unit length.
  double exponential(double rate) { return -std::log(1.0 - uniform()) / rate; }

 private:
  std::uint64_t state_;
};

// Stateless per-ray stream: draw k of ray `key`.
inline double ray_uniform(std::uint64_t key, std::uint64_t k) { return to_unit(hash_combine(key, k)); }
inline double ray_normal(std::uint64_t key, std::uint64_t k) {
  const double u1 = 1.0 - ray_uniform(key, 2 * k), u2 = ray_uniform(key, 2 * k + 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

}  // namespace sp
