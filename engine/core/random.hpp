// A small deterministic random number generator: xoshiro256** seeded through splitmix64.
//
// Every draw is built from integer operations and IEEE-754 +, −, ×, ÷ and sqrt only (all
// correctly rounded), never from <random>'s distributions or the C library's log/sin/cos, whose
// results differ between standard libraries. So a seed gives the same sequence, bit for bit, on
// any platform with IEEE doubles and no floating-point contraction into FMA (GCC's default in
// ISO mode, -std=c++20, which this project uses).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

namespace pingpong {

// splitmix64 (Steele, Lea & Flood; Vigna's reference code): advances `state` and returns the
// next output. Used to expand one 64-bit seed into a full generator state.
constexpr std::uint64_t splitmix64(std::uint64_t& state) noexcept {
  state += 0x9E3779B97F4A7C15ULL;
  std::uint64_t z = state;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

namespace detail {

// Natural logarithm of a positive, finite, normal x to within a couple of ulp, from exact
// operations only (frexp, +, −, ×, ÷), so that it is the same everywhere.
// x = m·2^e with m in [√½, √2); log m = 2·atanh(s), s = (m − 1)/(m + 1), |s| ≤ 0.1716.
inline double portable_log(double x) noexcept {
  int e = 0;
  double m = std::frexp(x, &e);  // m in [0.5, 1)
  if (m < 0.70710678118654752440) {
    m *= 2.0;
    --e;
  }
  const double s = (m - 1.0) / (m + 1.0);
  const double s2 = s * s;  // ≤ 0.0295: s2^10 / 21 < 2^-55, so ten terms are enough
  double p = 1.0 / 21.0;
  p = p * s2 + 1.0 / 19.0;
  p = p * s2 + 1.0 / 17.0;
  p = p * s2 + 1.0 / 15.0;
  p = p * s2 + 1.0 / 13.0;
  p = p * s2 + 1.0 / 11.0;
  p = p * s2 + 1.0 / 9.0;
  p = p * s2 + 1.0 / 7.0;
  p = p * s2 + 1.0 / 5.0;
  p = p * s2 + 1.0 / 3.0;
  const double log_m = 2.0 * s + 2.0 * s * s2 * p;
  // ln 2 split so that e·kLn2Hi is exact for |e| < 2^11 (fdlibm's constants).
  constexpr double kLn2Hi = 6.93147180369123816490e-01;
  constexpr double kLn2Lo = 1.90821492927058770002e-10;
  const double de = static_cast<double>(e);
  return de * kLn2Hi + (log_m + de * kLn2Lo);
}

}  // namespace detail

// xoshiro256** 1.0 (Blackman & Vigna). Copyable value type: a copy continues the same sequence.
// Satisfies UniformRandomBitGenerator, but prefer the members below to <random>'s distributions,
// which are not reproducible across standard libraries.
class Rng {
 public:
  using result_type = std::uint64_t;

  explicit Rng(std::uint64_t seed = 1) noexcept {
    std::uint64_t sm = seed;
    for (auto& word : s_) word = splitmix64(sm);  // never all zero: splitmix64 is a bijection
  }

  // A generator in the given raw state (must not be all zero), e.g. for the reference vectors.
  static Rng from_state(const std::array<std::uint64_t, 4>& state) noexcept {
    Rng rng;
    rng.s_ = state;
    return rng;
  }

  static constexpr result_type min() noexcept { return 0; }
  static constexpr result_type max() noexcept { return ~result_type{0}; }
  result_type operator()() noexcept { return next_u64(); }

  std::uint64_t next_u64() noexcept {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  // Uniform in [0, 1): the top 53 bits of one draw, times 2^-53 (exact).
  double uniform01() noexcept { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }

  // lo + (hi − lo)·uniform01(): in [lo, hi), except that rounding may give hi itself.
  double uniform(double lo, double hi) noexcept { return lo + (hi - lo) * uniform01(); }

  // Standard normal by Marsaglia's polar method. Draws come in pairs; the second of a pair is
  // kept for the next call (it is part of the state a copy carries).
  double normal() noexcept {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u = 0.0;
    double v = 0.0;
    double s = 0.0;
    do {
      u = 2.0 * uniform01() - 1.0;
      v = 2.0 * uniform01() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double factor = std::sqrt(-2.0 * detail::portable_log(s) / s);
    spare_ = v * factor;
    has_spare_ = true;
    return u * factor;
  }

  // Normal with the given mean and standard deviation.
  double normal(double mean, double stddev) noexcept { return mean + stddev * normal(); }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) noexcept {
    return (x << k) | (x >> (64 - k));
  }

  std::array<std::uint64_t, 4> s_{};
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace pingpong
