// Deterministic randomness for the generator. std::mt19937 and std::seed_seq
// are specified exactly by the standard, but the std:: distributions are not
// (libstdc++ and libc++ differ), so uniform and normal draws are derived here
// from the raw engine output: the same seed gives the same scene everywhere.
// Callers draw at most once per function argument list or operator: the
// order in which arguments and operands are evaluated is unspecified (GCC
// and Clang differ), so two draws there made scenes depend on the compiler.
// Draws go into named locals, one declarator or statement each, instead.
#pragma once
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <random>

namespace cutpoint::synth {

class Rng {
 public:
  // One independent stream per (seed, scene index, purpose).
  Rng(std::uint64_t seed, std::uint64_t index, std::uint32_t stream = 0) {
    std::seed_seq seq{std::uint32_t(seed), std::uint32_t(seed >> 32), std::uint32_t(index), std::uint32_t(index >> 32),
                      stream};
    engine_.seed(seq);
  }

  // Uniform in [0, 1) with 53 random bits.
  double uniform() {
    const std::uint64_t a = engine_() >> 5, b = engine_() >> 6;
    return (double(a) * 67108864.0 + double(b)) * (1.0 / 9007199254740992.0);
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [lo, hi].
  int integer(int lo, int hi) {
    const int v = lo + static_cast<int>(uniform() * double(hi - lo + 1));
    return v > hi ? hi : v;
  }
  bool chance(double p) { return uniform() < p; }
  double sign() { return chance(0.5) ? 1.0 : -1.0; }
  // Standard normal (Box-Muller, both values used).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    // 32 bits per uniform are plenty for noise and halve the engine calls.
    const double u1 = (double(engine_()) + 0.5) * (1.0 / 4294967296.0);
    const double u2 = double(engine_()) * (1.0 / 4294967296.0);
    const double r = std::sqrt(-2.0 * std::log(u1)), a = 6.283185307179586 * u2;
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
  }
  double normal(double mean, double sigma) { return mean + sigma * normal(); }
  // mt19937 gives 32-bit values in a wider type.
  std::uint32_t bits() { return static_cast<std::uint32_t>(engine_()); }

 private:
  std::mt19937 engine_;
  double spare_ = 0;
  bool has_spare_ = false;
};

inline double degToRad(double deg) { return deg * 0.017453292519943295; }

}  // namespace cutpoint::synth
