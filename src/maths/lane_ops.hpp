// The number types of the step's stages (step_kernel.hpp) and of the elementary functions written
// over them (msun_log.hpp, msun_sincos.hpp): T = double, or a GCC/Clang vector of doubles (Lane<W>,
// W lanes), on which a comparison gives a mask (all ones where it holds) and `m ? a : b` selects
// lane by lane. The few operations that are not operators are here once: lane_sqrt, lane_abs,
// any_lane, all_lanes, the masks' and, or and not, a lane's get and set, and a number's bits.
//
// Everything is in an unnamed namespace and calls only the compiler's builtins: the header is
// compiled for the build's baseline and, through lanes_avx2.cpp, with -mavx2, and each
// translation unit must keep its own code (an inline function with external linkage would be
// a weak symbol the linker may pick for the other instruction set's callers: ctest
// lanes_avx2_internal checks the AVX2 object's symbols).
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <utility>

// Lane vectors wider than the baseline's registers are passed between these functions by value
// (all internal and inlined: no call between two instruction sets sees them), which GCC warns
// changes the ABI.
#pragma GCC diagnostic ignored "-Wpsabi"
namespace {

template <int K>
struct LaneType {
  typedef double type __attribute__((vector_size(8 * K)));
};
/// K doubles, one a lane.
template <int K>
using Lane = typename LaneType<K>::type;

/// The masks of K lanes: what a comparison of Lane<K> gives (all ones where it holds), a vector
/// of long under GCC and of long long under Clang, so the type is taken from the comparison.
template <int K>
struct MaskType {
  using type = decltype(Lane<K>{} < Lane<K>{});
};
template <int K>
using MaskLane = typename MaskType<K>::type;

/// The number of lanes of a lane vector or mask.
template <class L>
constexpr int lanes_of() {
  return static_cast<int>(sizeof(L) / 8);
}

constexpr double kLaneInf = __builtin_inf();  // vsrobust::kInf, from a builtin (this header's rule)

/// r = the square root of x, lane by lane (an out-parameter: a vector returned by value from a
/// function that is not inlined would change the ABI between the two instruction sets).
template <class L>
inline void lane_sqrt(const L& x, L& r) {
  L y = x;  // (every lane written from a whole vector: no lane of r is read before it is set)
  for (int l = 0; l < lanes_of<L>(); ++l) y[l] = __builtin_sqrt(y[l]);
  r = y;
}

/// ra = sqrt(a), rb = sqrt(b) (for doubles in one two-lane instruction, each lane exactly the
/// square root).
template <class T>
inline void lane_sqrt_pair(const T& a, const T& b, T& ra, T& rb) {
  if constexpr (std::is_arithmetic_v<T>) {
    Lane<2> r;
    lane_sqrt(Lane<2>{a, b}, r);
    ra = r[0], rb = r[1];
  } else {
    lane_sqrt(a, ra);
    lane_sqrt(b, rb);
  }
}

/// Whether a mask holds in some lane, in every lane.
template <class M>
inline bool any_lane(const M& m) {
  for (int l = 0; l < lanes_of<M>(); ++l)
    if (m[l]) return true;
  return false;
}
template <class M>
inline bool all_lanes(const M& m) {
  return !any_lane(~m);
}

/// |x| lane by lane (std::abs: the sign bit cleared, NaN's too).
template <class L>
inline L lane_abs(const L& x) {
  using Bits = MaskLane<lanes_of<L>()>;
  return (L)((Bits)x & (Bits{} + 0x7fffffffffffffffl));  // (a vector cast keeps the bits)
}

/// a.min(b) of Eigen's arrays, lane by lane: b < a ? b : a.
template <class L>
inline L lane_min(const L& a, const L& b) {
  return b < a ? b : a;
}

// The scalar instances (T = double: a comparison gives a bool, and & and | of two give 0 or 1).
inline void lane_sqrt(double x, double& r) { r = __builtin_sqrt(x); }
inline bool any_lane(bool m) { return m; }
inline bool all_lanes(bool m) { return m; }
inline bool any_lane(int m) { return m != 0; }
inline bool all_lanes(int m) { return m != 0; }
inline double lane_abs(double x) { return __builtin_fabs(x); }

/// a and not b, for masks: a & ~b (lane masks are all ones or zeros, scalar ones bool or 0 and 1).
template <class M>
inline M and_not(const M& a, const M& b) {
  if constexpr (std::is_same_v<M, bool>)
    return a && !b;
  else
    return a & ~b;
}
inline int and_not(int a, int b) { return a & ~b; }
/// Neither a nor b, for masks.
template <class M>
inline M neither(const M& a, const M& b) {
  if constexpr (std::is_same_v<M, bool>)
    return !(a || b);
  else
    return ~(a | b);
}
inline int neither(int a, int b) { return !(a | b); }

/// Not m, for masks (lane masks all ones or zeros, scalar ones bool or 0 and 1).
template <class M>
inline M lane_not(const M& m) {
  return ~m;
}
inline bool lane_not(bool m) { return !m; }
inline bool lane_not(int m) { return !m; }
/// a and b, for masks (a bool's && where `&` would draw Clang's -Wbitwise-instead-of-logical).
template <class M>
inline M lane_and(const M& a, const M& b) {
  return a & b;
}
inline bool lane_and(bool a, bool b) { return a && b; }
/// a or b, for masks (as lane_and).
template <class M>
inline M lane_or(const M& a, const M& b) {
  return a | b;
}
inline bool lane_or(bool a, bool b) { return a || b; }
/// The mask of a number type: what a comparison of two gives.
template <class T>
using MaskOf = decltype(T{} < T{});

/// Lane l of a lane vector or mask, and the number itself for a double (or a scalar mask).
template <class L>
inline auto lane_get(const L& x, int l) {
  if constexpr (std::is_arithmetic_v<L>)
    return x;
  else
    return x[l];
}
template <class L>
inline void lane_set(L& x, int l, double v) {
  if constexpr (std::is_arithmetic_v<L>)
    x = v;
  else
    x[l] = v;
}

/// The number of type T whose lane l is f(l) (for a double, f(0)), built from the calls' results
/// in registers: lane_set into a vector in memory, each lane an 8-byte store, and the vector then
/// loaded whole, fails its store-to-load forwarding (a stall on the load, perf annotate).
template <class T, class F, std::size_t... I>
inline T lanes_from_(const F& f, std::index_sequence<I...>) {
  return T{f(static_cast<int>(I))...};
}
template <class T, class F>
inline T lanes_from(const F& f) {
  if constexpr (std::is_arithmetic_v<T>)
    return f(0);
  else
    return lanes_from_<T>(f, std::make_index_sequence<lanes_of<T>()>{});
}

/// The 64-bit integers of a number type's bits (a mask's type for a lane vector, long for a
/// double), and its bits reinterpreted either way.
template <class T>
struct BitsType {
  using type = MaskLane<lanes_of<T>()>;
};
template <>
struct BitsType<double> {
  using type = long;
};
template <class T>
using Bits = typename BitsType<T>::type;

/// Where an entry of x is not finite: 0 x is +-0 for a finite x and NaN otherwise, so the sum
/// is NaN exactly there (one vectorisable sum instead of a test per entry).
template <class T, int N>
inline auto not_finite(const T (&x)[N]) {
  T z = 0.0 * x[0];
  for (int i = 1; i < N; ++i) z = z + 0.0 * x[i];
  return z != z;
}

}  // namespace
