// Benchmarks of src/pb (issue 2): one exact CVODE plate-pair solve, one evaluation of the
// tabulated DEM pressure law (with its verified error), one semi-empirical evaluation, and the
// per-step floor of CVODE (and of ARKODE) under any such solve.
// Run: build/bench/bench_pb --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <arkode/arkode_erkstep.h>
#include <benchmark/benchmark.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <array>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "pb/cvode_integrator.hpp"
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

// CVODE's own cost per step, with a right-hand side that costs almost nothing: the same
// integrator (Adams, fixed-point, 4-vector, a root function, user error weights, rtol 1e-12)
// on two harmonic oscillators y'' = -y, y(0) = 1, integrated to the root y = cos(x_end).
// Times the per-step floor under any PB solve with this method (bench/RESULTS.md).
namespace floor_problem {
struct Data {
  double y_end = 0.0;
};
int rhs(double, N_Vector y, N_Vector ydot, void*) {
  const double* s = N_VGetArrayPointer(y);
  double* d = N_VGetArrayPointer(ydot);
  d[0] = s[1];
  d[1] = -s[0];
  d[2] = s[3];
  d[3] = -s[2];
  return 0;
}
int roots(double, N_Vector y, double* g, void* user) {
  g[0] = N_VGetArrayPointer(y)[0] - static_cast<Data*>(user)->y_end;
  return 0;
}
int weights(N_Vector y, N_Vector w, void*) {
  const double* s = N_VGetArrayPointer(y);
  double* out = N_VGetArrayPointer(w);
  for (int i = 0; i < 4; ++i) out[i] = 1.0 / (1e-12 * std::max(1.0, std::abs(s[i])));
  return 0;
}
}  // namespace floor_problem

static void BM_CvodeFloor(benchmark::State& state) {
  const double x_end = 0.01 * state.range(0);
  floor_problem::Data data{std::cos(x_end)};
  CvodeIntegrator::Problem p;
  p.rhs = &floor_problem::rhs;
  p.roots = &floor_problem::roots;
  p.root_count = 1;
  p.weights = &floor_problem::weights;
  p.user = &data;
  CvodeIntegrator cvode(4, p);
  const std::array<double, 4> start{1.0, 0.0, 1.0, 0.0};
  std::array<double, 4> s{};
  long steps = 0;
  for (auto _ : state) {
    cvode.restart(0.0, start);
    double x = 0.0;
    cvode.advance(2.0 * x_end + 1.0, x, s);
    benchmark::DoNotOptimize(x);
    steps += cvode.stats().steps;
  }
  state.counters["x_end"] = x_end;
  state.counters["cvode_steps"] = benchmark::Counter(steps, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_CvodeFloor)->Arg(25)->Arg(50)->Arg(100)->Arg(150)->Unit(benchmark::kMicrosecond);

// The same problem with ARKODE's explicit 8th-order Fehlberg pair, which has no order ramp: is
// another SUNDIALS integrator cheaper per solve? (It is not; bench/RESULTS.md.)
static void BM_ArkodeErk8Floor(benchmark::State& state) {
  const double x_end = 0.01 * state.range(0);
  floor_problem::Data data{std::cos(x_end)};
  SUNContext context = nullptr;
  SUNContext_Create(nullptr, &context);
  N_Vector y = N_VNew_Serial(4, context);
  auto set_start = [&] {
    double* s = N_VGetArrayPointer(y);
    s[0] = 1.0, s[1] = 0.0, s[2] = 1.0, s[3] = 0.0;
  };
  set_start();
  void* memory = ERKStepCreate(&floor_problem::rhs, 0.0, y, context);
  ERKStepWFtolerances(memory, &floor_problem::weights);
  ERKStepSetTableNum(memory, ARKODE_FEHLBERG_13_7_8);
  ERKStepSetUserData(memory, &data);
  ERKStepSetMaxNumSteps(memory, 100000);
  long steps = 0;
  for (auto _ : state) {
    set_start();
    ERKStepReInit(memory, &floor_problem::rhs, 0.0, y);
    ERKStepRootInit(memory, 1, &floor_problem::roots);
    double x = 0.0;
    if (ERKStepEvolve(memory, 2.0 * x_end + 1.0, y, &x, ARK_NORMAL) != ARK_ROOT_RETURN)
      state.SkipWithError("no root");
    long n = 0;
    ERKStepGetNumSteps(memory, &n);
    steps += n;
  }
  ERKStepFree(&memory);
  N_VDestroy(y);
  SUNContext_Free(&context);
  state.counters["x_end"] = x_end;
  state.counters["steps"] = benchmark::Counter(steps, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_ArkodeErk8Floor)->Arg(25)->Arg(50)->Arg(100)->Arg(150)->Unit(benchmark::kMicrosecond);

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
