// Benchmarks of src/pb (issue 2): one exact CVODE plate-pair solve, one evaluation of the
// tabulated DEM pressure law (with its verified error), one semi-empirical evaluation.
// Run: build/bench/bench_pb --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <memory>
#include <random>
#include <vector>

#include "pb/pressure_law.hpp"

using namespace claydem::pb;

namespace {
Fluid fluid_of(const char* spec) {
  Fluid f;
  f.ions = parse_electrolyte(spec, 0.0);
  return f;
}
const Surface kMontmorillonite = Surface::from_cec(1.0, 800.0);  // -0.1206 C/m^2
// Half-spacings of an oedometer path, 10 kPa .. 10 MPa in 1 mM NaCl (shared/physics.md).
const double kHalfGapsNm[] = {0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 12.0};
}  // namespace

// One solve: Newton in ln|y_m| from the elliptic z:z starting value, CVODE integrations.
static void BM_ExactSolve(benchmark::State& state, const char* spec) {
  PlatePairSolver solver(fluid_of(spec), kMontmorillonite);
  const double h = kHalfGapsNm[state.range(0)] * 1e-9;
  long steps = 0, newton = 0;
  for (auto _ : state) {
    const auto r = solver.solve(h);
    benchmark::DoNotOptimize(r.pressure_pa);
    steps += r.cvode.steps;
    newton += r.newton_iterations;
  }
  state.counters["half_gap_nm"] = kHalfGapsNm[state.range(0)];
  state.counters["cvode_steps"] = benchmark::Counter(steps, benchmark::Counter::kAvgIterations);
  state.counters["newton"] = benchmark::Counter(newton, benchmark::Counter::kAvgIterations);
}
BENCHMARK_CAPTURE(BM_ExactSolve, NaCl_1mM, "NaCl:1e-3")
    ->DenseRange(0, 6)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ExactSolve, NaCl_CaCl2_mix, "NaCl:1e-3+CaCl2:1e-4")
    ->DenseRange(0, 6)
    ->Unit(benchmark::kMicrosecond);

// Random half-gaps over the whole table, precomputed so the loop times the lookup alone.
static void BM_TabulatedLaw(benchmark::State& state) {
  const Fluid fluid = fluid_of("NaCl:1e-3");
  static const auto table = TabulatedPressureLaw::exact(fluid, kMontmorillonite);
  static const auto error =
      table.verify([&] { return std::make_unique<ExactPressureLaw>(fluid, kMontmorillonite); }, 3);
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(std::log(table.min_half_gap_m()),
                                           std::log(table.max_half_gap_m()));
  std::vector<double> h(4096);
  for (auto& x : h) x = std::exp(u(rng));
  size_t i = 0;
  for (auto _ : state) {
    const auto s = table.evaluate(h[i++ & 4095]);
    benchmark::DoNotOptimize(s);
  }
  state.counters["cells"] = table.cell_count();
  state.counters["max_rel_err_pressure"] = error.max_rel_pressure;
  state.counters["max_rel_err_slope"] = error.max_rel_slope;
}
BENCHMARK(BM_TabulatedLaw);

static void BM_SemiEmpiricalLaw(benchmark::State& state, const char* law_spec) {
  const Fluid fluid = fluid_of("NaCl:1e-3");
  SemiEmpiricalPressureLaw law(make_ukd_law(law_spec), fluid, Surface::potential(-0.2));
  std::vector<double> h(1024);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(std::log(0.5e-9), std::log(50e-9));
  for (auto& x : h) x = std::exp(u(rng));
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(law.evaluate(h[i++ & 1023]));
}
BENCHMARK_CAPTURE(BM_SemiEmpiricalLaw, builtin_weak_overlap, "weak-overlap");
BENCHMARK_CAPTURE(BM_SemiEmpiricalLaw, muparser_formula, "u = 8*tanh(z/4)*exp(-kd)");

BENCHMARK_MAIN();
