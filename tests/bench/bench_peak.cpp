// The processor's floating-point peak with AVX2's four doubles, the bound docs/performance.md
// sets the lane step against ("The lane step against the AVX2 peak rates"): independent chains of
// one operation, enough of them to cover its latency, so that each measures the throughput of the
// execution units alone. Counters: element operations a second (a fused multiply-add counts
// two flops, each lane of a vector one element). Registered only where the processor has AVX2
// and FMA; compiled for them by target attributes, whatever the build's flags.
#include <benchmark/benchmark.h>
#include <immintrin.h>

#include "loop/simulate_lanes.hpp"

namespace {

constexpr int kChains = 12;  // independent chains (> latency x units for every operation here)
constexpr int kUnroll = 32;  // operations of each chain an iteration

template <class Op>
__attribute__((target("avx2,fma"))) inline void run_chains(benchmark::State& state, Op op,
                                                           double flops_per_lane) {
  __m256d x[kChains];
  for (int i = 0; i < kChains; ++i) x[i] = _mm256_set1_pd(1.0 + 0.01 * i);
  for (auto _ : state) {
    for (int r = 0; r < kUnroll; ++r)
      for (int i = 0; i < kChains; ++i) x[i] = op(x[i]);
    for (int i = 0; i < kChains; ++i) benchmark::DoNotOptimize(x[i]);
  }
  const double per_iteration = flops_per_lane * 4.0 * kChains * kUnroll;
  state.counters["element_ops"] = benchmark::Counter(
      per_iteration * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// x <- x a + b (a just above 1, b tiny: the values stay near 1 over any run).
__attribute__((target("avx2,fma"))) void BM_PeakFma(benchmark::State& state) {
  const __m256d a = _mm256_set1_pd(0.9999999), b = _mm256_set1_pd(1e-7);
  run_chains(
      state,
      [&](__m256d x) __attribute__((target("avx2,fma"))) { return _mm256_fmadd_pd(x, a, b); }, 2.0);
}
// x <- x a + b as a product and a sum (what the lane code, compiled without FMA contraction,
// issues): two element operations a lane.
__attribute__((target("avx2,fma"))) void BM_PeakMulAdd(benchmark::State& state) {
  const __m256d a = _mm256_set1_pd(0.9999999), b = _mm256_set1_pd(1e-7);
  run_chains(
      state,
      [&](__m256d x)
          __attribute__((target("avx2,fma"))) { return _mm256_add_pd(_mm256_mul_pd(x, a), b); },
      2.0);
}
// x <- c / x (alternates between two values near 1).
__attribute__((target("avx2,fma"))) void BM_PeakDivide(benchmark::State& state) {
  const __m256d c = _mm256_set1_pd(1.0000001);
  run_chains(
      state, [&](__m256d x) __attribute__((target("avx2,fma"))) { return _mm256_div_pd(c, x); },
      1.0);
}
// x <- sqrt(x) (tends to 1).
__attribute__((target("avx2,fma"))) void BM_PeakSqrt(benchmark::State& state) {
  run_chains(
      state, [](__m256d x) __attribute__((target("avx2,fma"))) { return _mm256_sqrt_pd(x); }, 1.0);
}

const bool kRegistered = [] {
  __builtin_cpu_init();
  if (vsrobust::detail::lanes_avx2() && __builtin_cpu_supports("fma")) {
    benchmark::RegisterBenchmark("BM_PeakFma/avx2", BM_PeakFma);
    benchmark::RegisterBenchmark("BM_PeakMulAdd/avx2", BM_PeakMulAdd);
    benchmark::RegisterBenchmark("BM_PeakDivide/avx2", BM_PeakDivide);
    benchmark::RegisterBenchmark("BM_PeakSqrt/avx2", BM_PeakSqrt);
  }
  return true;
}();

}  // namespace
