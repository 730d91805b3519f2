#pragma once

// Deterministic pseudo-random numbers keyed by integers (counter-based), so a
// render gives the same bytes whatever the thread count or pixel order; and the
// ray caster's fast, exact-enough maths (atan2, tan, floors) that keep libm calls
// off its per-pixel path.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

// For the ray caster's loops over a row (selects, no branches): an AVX2 copy beside the
// default one, chosen when the program starts by what the CPU has (GCC's and Clang's function
// multiversioning, x86-64 only). Twice the lanes of SSE; the same IEEE operations in the same
// order (AVX2 brings no FMA), so the images are the same bytes either way.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define FLUE_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define FLUE_VECTOR_CLONES
#endif

namespace flue::sim {

// atan2 to 4e-11 rad (0.1 nm on the wall) without a libm call: the ratio of the smaller to the
// larger coordinate, atan(a) = a P(a^2) on [0, 1] with P a Chebyshev fit of 12 terms (mpmath's
// chebyfit of atan(sqrt(s)) / sqrt(s)), evaluated by Estrin's scheme for a short dependency
// chain; then the octant. atan2(0, 0) is 0.
inline double FastAtan2(double y, double x) {
  constexpr double c[12] = {0.9999999999293037,    -0.3333333129088999,  0.19999901102171555,
                            -0.14283813255743194,  0.11091922963683302,  -0.08974171958363882,
                            0.07228278345377252,   -0.05395668057137172, 0.033826218952786875,
                            -0.015828322749149415, 0.00473248419342192,  -0.0006633954571104787};
  const double ax = std::abs(x), ay = std::abs(y);
  const double hi = ax > ay ? ax : ay, lo = ax > ay ? ay : ax;
  const double a = lo / (hi > 0 ? hi : 1);  // a select, not a branch: it vectorises
  const double s = a * a, s2 = s * s, s4 = s2 * s2, s8 = s4 * s4;
  const double r0 = (c[0] + c[1] * s) + (c[2] + c[3] * s) * s2;
  const double r1 = (c[4] + c[5] * s) + (c[6] + c[7] * s) * s2;
  const double r2 = (c[8] + c[9] * s) + (c[10] + c[11] * s) * s2;
  const double r = a * ((r0 + r1 * s4) + r2 * s8);
  const double octant = ay > ax ? M_PI_2 - r : r;
  const double half = x < 0 ? M_PI - octant : octant;
  return y < 0 ? -half : half;
}

// tan(x) for |x| <= pi/8 + 0.01 (an octagon's panel), to 1.2e-14 relative: x P(x^2), P a
// Chebyshev fit of 8 terms (mpmath's chebyfit of tan(sqrt(s)) / sqrt(s)). Outside that range
// it is not tan.
inline double TanNearZero(double x) {
  constexpr double c[8] = {0.9999999999999887,   0.33333333334223014,  0.1333333321842446,
                           0.05396831036726745,  0.021868133815515754, 0.008880808799743511,
                           0.003467180535652043, 0.0019063690096856926};
  const double s = x * x, s2 = s * s, s4 = s2 * s2;
  const double r0 = (c[0] + c[1] * s) + (c[2] + c[3] * s) * s2;
  const double r1 = (c[4] + c[5] * s) + (c[6] + c[7] * s) * s2;
  return x * (r0 + r1 * s4);
}

// splitmix64 finaliser.
inline std::uint64_t Mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

inline std::uint64_t Hash(std::uint64_t a, std::uint64_t b, std::uint64_t c = 0) {
  return Mix(Mix(Mix(a) ^ b) ^ c);
}

// Uniform in [0, 1).
// (h >> 11 < 2^53 converts from a signed integer exactly: one instruction, where an unsigned
// 64-bit conversion is several on x86-64.)
inline double Uniform(std::uint64_t h) {
  return static_cast<double>(static_cast<std::int64_t>(h >> 11)) * 0x1.0p-53;
}

// Uniform in [0, 1) for a lattice cell: one mixing round (texture lookups are
// the ray caster's hot path; Hash() is for keys that need full avalanche).
inline double UniformAt(std::int64_t i, std::int64_t j, std::uint64_t salt) {
  const std::uint64_t key =
      static_cast<std::uint64_t>(i) * 0x9e3779b97f4a7c15ULL ^
      (static_cast<std::uint64_t>(j) + salt * 0xd1b54a32d192ed03ULL) * 0xc2b2ae3d27d4eb4fULL;
  return Uniform(Mix(key));
}

// Standard normal from one hash (Box-Muller on its two halves).
inline double Gaussian(std::uint64_t h) {
  const double u1 = (static_cast<double>(h >> 40) + 0.5) * 0x1.0p-24;
  const double u2 = static_cast<double>(h & 0xffffffULL) * 0x1.0p-24;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

// lowbias32 (C. Wellons, hash-prospector): a 32-bit bijection with good avalanche, in 32-bit
// multiplies a compiler vectorises (splitmix64's 64-bit ones it cannot on x86-64).
inline std::uint32_t Hash32(std::uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return x;
}

// Close to a standard normal (Irwin-Hall sum of the four 16-bit halves of two 32-bit hashes,
// |x| < 3.5), without transcendental functions: for sensor noise on every value, in float and
// 32-bit integers so that a row of it vectorises.
inline float ApproxGaussian(std::uint32_t a, std::uint32_t b) {
  const auto sum = static_cast<float>(
      static_cast<std::int32_t>((a & 0xffffU) + (a >> 16) + (b & 0xffffU) + (b >> 16)));
  return (sum * (1.0f / 65536.0f) - 2.0f) * 1.7320508f;
}

// std::floor and std::round for the ray caster, several a pixel: one SSE4.1 instruction where
// this file is compiled for it (CMake builds the simulation library so when this machine has
// it), else an exact floating-point trick (baseline x86-64 has no rounding instruction and the
// library's floor is a call). Both are exact, so the images do not depend on the choice; each
// lives in its own inline namespace, so the two are never one function to the linker.
#ifdef __SSE4_1__
inline namespace sse41 {
inline double FastFloor(double x) { return std::floor(x); }
#else
inline namespace portable {
// Adding and removing 1.5 * 2^52 rounds to an integer (|x| < 2^51; coordinates and lattice
// indices here are far below).
inline double FastFloor(double x) {
  const double nearest = (x + 0x1.8p52) - 0x1.8p52;
  return nearest > x ? nearest - 1 : nearest;
}
#endif
inline std::int64_t FloorToInt(double x) { return static_cast<std::int64_t>(FastFloor(x)); }
// Halfway cases away from zero, as std::round.
inline double FastRound(double x) { return x < 0 ? -FastFloor(-x + 0.5) : FastFloor(x + 0.5); }

// Smooth value noise in [0, 1] on a unit lattice, its cell values from lattice(i, j).
template <typename Lattice>
double ValueNoiseOf(double x, double y, const Lattice& lattice) {
  const std::int64_t ix = FloorToInt(x), iy = FloorToInt(y);
  const auto fx = static_cast<double>(ix), fy = static_cast<double>(iy);
  const double tx = x - fx, ty = y - fy;
  const double sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty);
  double corners[4];  // (ix, iy), (ix + 1, iy), (ix, iy + 1), (ix + 1, iy + 1)
  if constexpr (requires { lattice.Corners(ix, iy, corners); }) {
    lattice.Corners(ix, iy, corners);
  } else {
    corners[0] = lattice(ix, iy);
    corners[1] = lattice(ix + 1, iy);
    corners[2] = lattice(ix, iy + 1);
    corners[3] = lattice(ix + 1, iy + 1);
  }
  const double a = corners[0], b = corners[1], c = corners[2], d = corners[3];
  return (a + (b - a) * sx) * (1 - sy) + (c + (d - c) * sx) * sy;
}

inline double ValueNoise(double x, double y, std::uint64_t salt) {
  return ValueNoiseOf(x, y,
                      [salt](std::int64_t i, std::int64_t j) { return UniformAt(i, j, salt); });
}
}  // namespace sse41 or portable

// UniformAt(i, j, salt) over a rectangle of the lattice, computed once: the ray caster reads a
// coarse noise field (soot, stains) at every pixel, a few cells an image. Outside the
// rectangle it is computed, so a table changes no value.
class LatticeTable {
 public:
  LatticeTable() = default;
  LatticeTable(std::int64_t i0, std::int64_t j0, std::int64_t ni, std::int64_t nj,
               std::uint64_t salt)
      : i0_(i0),
        j0_(j0),
        ni_(std::max<std::int64_t>(0, ni)),
        nj_(std::max<std::int64_t>(0, nj)),
        salt_(salt),
        values_(static_cast<std::size_t>(ni_ * nj_)) {
    for (std::int64_t j = 0; j < nj_; ++j) {
      for (std::int64_t i = 0; i < ni_; ++i) {
        values_[static_cast<std::size_t>(j * ni_ + i)] = UniformAt(i0 + i, j0 + j, salt);
      }
    }
  }
  double operator()(std::int64_t i, std::int64_t j) const {
    const std::int64_t di = i - i0_, dj = j - j0_;
    if (di >= 0 && di < ni_ && dj >= 0 && dj < nj_) {
      return values_[static_cast<std::size_t>(dj * ni_ + di)];
    }
    return UniformAt(i, j, salt_);
  }
  // The values at (i, j), (i + 1, j), (i, j + 1), (i + 1, j + 1), with one range check.
  void Corners(std::int64_t i, std::int64_t j, double* out) const {
    const std::int64_t di = i - i0_, dj = j - j0_;
    if (di >= 0 && di + 1 < ni_ && dj >= 0 && dj + 1 < nj_) {
      const double* v = values_.data() + dj * ni_ + di;
      out[0] = v[0];
      out[1] = v[1];
      out[2] = v[ni_];
      out[3] = v[ni_ + 1];
      return;
    }
    out[0] = (*this)(i, j);
    out[1] = (*this)(i + 1, j);
    out[2] = (*this)(i, j + 1);
    out[3] = (*this)(i + 1, j + 1);
  }

 private:
  std::int64_t i0_ = 0, j0_ = 0, ni_ = 0, nj_ = 0;
  std::uint64_t salt_ = 0;
  std::vector<double> values_;
};

}  // namespace flue::sim
