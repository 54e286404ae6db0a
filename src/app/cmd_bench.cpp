// `claydem bench contact` and `ddl`: the benchmark scenes of one step (bench/README.md), whose
// last line is platelet_steps_per_s=<value>; `claydem bench stage`: what a user waits for, the
// wall time and steps of one converged stage, whose last line is
// seconds_per_stage=<v> steps_per_stage=<v>.
#include <fmt/format.h>

#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "app/commands.hpp"
#include "case/model.hpp"
#include "case/spec.hpp"
#include "core/error.hpp"
#include "dem/scenes.hpp"

namespace claydem::app {

namespace {
void report(dem::World& world, const char* scene, int n, long steps, int threads, long warmup) {
  world.run(warmup);  // untimed: the lattice's initial tilts relax first
  const long builds0 = world.neighbors().builds;
  const long evaluations0 = world.double_layer_evaluations();
  const auto start = std::chrono::steady_clock::now();
  world.run(steps);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double rate = static_cast<double>(n) * static_cast<double>(steps) / seconds;
  fmt::print("scene: {}, {} platelets, {} steps, {} thread(s)\n", scene, n, steps, threads);
  fmt::print("dt {:.4g} s, sigma_yy {:.4g} Pa, coordination {:.3f}, list pairs {}, rebuilds {}\n",
             world.time_step_s(), world.stress().yy, world.coordination(),
             world.neighbors().pairs.size(), world.neighbors().builds - builds0);
  fmt::print("pair-loop candidates {}, double-layer candidate entries {}\n",
             world.contact_candidate_pairs(), world.double_layer_candidate_entries());
  if (world.double_layer() != nullptr) {
    // Evaluations count platelets: steps x platelets over them is the mean hold.
    fmt::print("double layer held {:.3g} steps on average, at most {} now\n",
               static_cast<double>(steps) * n /
                   static_cast<double>(world.double_layer_evaluations() - evaluations0),
               world.double_layer_interval());
  }
  fmt::print("wall {:.4f} s\n", seconds);
  fmt::print("platelet_steps_per_s={:.6g}\n", rate);
}
// The stage benchmark's sample: the quickstart's clay and fluid (10-20 nm platelets, 1 mM
// NaCl, exact PB law, the pieces rule), a random sample of n platelets made for the stage.
// What `claydem bench stage` was asked for (its flags, with their defaults).
struct StageBench {
  int platelets = 1000;
  double stage_kpa = 100.0;
  std::string solver = "fire";  // fire, dynamics or both
  unsigned seed = 1;
  int max_interval = 1;
  double hold_force_fraction = 0.3;
  double stiffness_to_stress = 1000.0;
  double then_stiffness_to_stress = 0.0;  // 0: no continuation
  long trace_every = 0;
  long max_steps = 400000;  // the stage's budget (a shorter one measures the cost of a step)
  int threads = 2;
};

std::string stage_case_text(const StageBench& b, const std::string& solver) {
  return fmt::format(
      R"(title = "bench stage"
[clay]
length_distribution = "uniform"
length_min_nm = 10
length_max_nm = 20
[fluid]
electrolyte = "NaCl"
concentration_mol_per_l = 1e-3
[double_layer]
law = "pb"
cutoff_pressure_fraction = 1e-2
[contact]
stiffness_to_stress = {}
[sample]
generation = "random"
platelets = {}
seed = {}
[loading]
stages_kpa = [{}]
[numerics]
solver = "{}"
double_layer_max_interval = {}
{}max_steps_per_stage = {}
min_steps_per_stage = {}
[output]
plots = false
)",
      b.stiffness_to_stress, b.platelets, b.seed, b.stage_kpa, solver, b.max_interval,
      solver == "fire"
          ? fmt::format("double_layer_hold_force_fraction = {}\n", b.hold_force_fraction)
          : std::string(),
      b.max_steps, std::min(2000L, b.max_steps));
}

struct StageTiming {
  double seconds = 0.0;
  dem::StageRecord record;
  // With a second stiffness: the same stage continued from that equilibrium at it.
  std::optional<dem::StageRecord> continued;
  double continued_seconds = 0.0;
};

StageTiming time_stage(const StageBench& b, const std::string& solver) {
  const long trace_every = b.trace_every;
  const auto specs = cases::parse_case(stage_case_text(b, solver), "bench-stage.toml", ".");
  const cases::CaseSpec& spec = specs.front();
  // The stage is seen every check interval: a trace between two checks would print nothing.
  const long check_every = spec.numerics.stage.check_every;
  if (trace_every % check_every != 0) {
    throw InputError(
        fmt::format("--trace {}: must be a multiple of the check interval, {} steps (0: no trace)",
                    trace_every, check_every));
  }
  const cases::Model model = cases::build_model(spec);
  auto world = cases::build_world(spec, model, b.threads);
  const auto start = std::chrono::steady_clock::now();
  StageTiming t;
  dem::StageMonitor monitor;
  if (trace_every > 0) {  // the stage so far, every trace_every steps
    monitor = [trace_every](const dem::World& w, const dem::StageRecord& r) {
      if (r.steps % trace_every == 0) {
        fmt::print(
            "  step {:>7}: sigma_v/target - 1 {:+.2e}, e {:.5f}, unbalanced force {:.2e}, "
            "torque {:.2e}, largest {:.2e}, drift {:.2e}, dt/dt0 {:.3g}\n",
            r.steps, r.sigma_v_pa / r.target_pa - 1.0, r.void_ratio, r.unbalanced_force_ratio,
            r.unbalanced_torque_ratio, r.max_force_ratio, r.void_ratio_drift,
            w.fire_state().dt_factor);
      }
      return false;
    };
  }
  dem::StageControl control = cases::stage_control(spec);
  t.record = dem::run_stage(*world, 0, spec.stages_pa.front(), control, monitor);
  t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (b.then_stiffness_to_stress > 0.0) {
    // The penalty's own effect on the equilibrium: no new sample, no new path, only the
    // contacts' stiffness changed and the stage settled again.
    control.contact_stiffness_to_stress = b.then_stiffness_to_stress;
    const auto again = std::chrono::steady_clock::now();
    t.continued = dem::run_stage(*world, 1, spec.stages_pa.front(), control, monitor);
    t.continued_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - again).count();
  }
  return t;
}

// The flags both scenes share.
void check_scene(int platelets, long steps, long warmup) {
  if (platelets < 32 || platelets > 1000000) throw InputError("--platelets must be 32..1000000");
  if (steps < 1) throw InputError("--steps must be at least 1");
  if (warmup < 0) throw InputError("--warmup must be at least 0");
}

}  // namespace

void add_bench_command(CLI::App& app) {
  auto* bench = app.add_subcommand("bench", "timed benchmark scenes");
  bench->require_subcommand(1);
  auto* contact = bench->add_subcommand("contact", "platelets on a lattice, contact forces only");
  auto n = std::make_shared<int>(2048), threads = std::make_shared<int>(1);
  auto steps = std::make_shared<long>(2000);
  contact->add_option("--platelets", *n, "number of platelets")->capture_default_str();
  contact->add_option("--steps", *steps, "time steps to time")->capture_default_str();
  contact->add_option("--threads", *threads, "OpenMP threads")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  auto warmup = std::make_shared<long>(300);
  contact->add_option("--warmup", *warmup, "untimed steps before timing")->capture_default_str();
  contact->callback([=] {
    check_scene(*n, *steps, *warmup);
    auto world = dem::contact_benchmark_scene(*n, *threads);
    report(*world, "contact", *n, *steps, *threads, *warmup);
  });

  auto* ddl =
      bench->add_subcommand("ddl", "the lattice at a mid-stage density with the double layer");
  auto dn = std::make_shared<int>(1000), dthreads = std::make_shared<int>(1);
  auto dsteps = std::make_shared<long>(500), dwarm = std::make_shared<long>(100);
  auto with = std::make_shared<std::string>("on");
  ddl->add_option("--platelets", *dn, "number of platelets")->capture_default_str();
  ddl->add_option("--steps", *dsteps, "time steps to time")->capture_default_str();
  ddl->add_option("--threads", *dthreads, "OpenMP threads")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  ddl->add_option("--warmup", *dwarm, "untimed steps before timing")->capture_default_str();
  ddl->add_option("--double-layer", *with, "on, or off for the contact-only cost of the same scene")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  auto rule = std::make_shared<std::string>("panels");
  auto* rule_opt =
      ddl->add_option("--quadrature", *rule, "the double layer's quadrature: panels or pieces")
          ->check(CLI::IsMember({"panels", "pieces"}))
          ->capture_default_str();
  auto pair = std::make_shared<std::string>("local-gap");
  auto* pair_opt =
      ddl->add_option("--pair", *pair,
                      "the pair model: local-gap, or kernel (the pair kernel's face kernel, "
                      "without end terms)")
          ->check(CLI::IsMember({"local-gap", "kernel"}))
          ->capture_default_str();
  auto interval = std::make_shared<int>(1);  // as a case's numerics.double_layer_max_interval
  auto* interval_opt =
      ddl->add_option("--max-interval", *interval,
                      "multiple time steps: hold the double layer for up to this many steps "
                      "(within its stability limit; 1: every step)")
          ->capture_default_str();
  ddl->callback([=] {
    if (*with == "off") {  // the double layer's own settings would do nothing
      for (const auto* o : {rule_opt, interval_opt, pair_opt}) {
        if (o->count()) throw InputError(o->get_name() + " applies with --double-layer on only");
      }
    }
    if (*interval < 1) throw InputError("--max-interval must be at least 1");
    check_scene(*dn, *dsteps, *dwarm);
    auto world = dem::ddl_benchmark_scene(*dn, *dthreads, *with == "on", 1,
                                          *rule == "pieces" ? dem::DoubleLayer::Quadrature::pieces
                                                            : dem::DoubleLayer::Quadrature::panels,
                                          *interval,
                                          *pair == "kernel" ? dem::DoubleLayer::Pair::kernel
                                                            : dem::DoubleLayer::Pair::local_gap);
    report(*world, *with == "on" ? "ddl" : "ddl scene, contact only", *dn, *dsteps, *dthreads,
           *dwarm);
  });

  auto* stage = bench->add_subcommand(
      "stage", "one oedometer stage of a random sample, to convergence: wall time and steps");
  auto sb = std::make_shared<StageBench>();
  stage->add_option("--platelets", sb->platelets, "number of platelets")->capture_default_str();
  stage->add_option("--stage-kpa", sb->stage_kpa, "the stage's vertical stress (kPa)")
      ->check(CLI::Range(1.0, 1e5))
      ->capture_default_str();
  stage
      ->add_option("--solver", sb->solver,
                   "fire, dynamics, or both (the same sample with each; the last line is fire's)")
      ->check(CLI::IsMember({"fire", "dynamics", "both"}))
      ->capture_default_str();
  stage->add_option("--seed", sb->seed, "the sample's seed")->capture_default_str();
  stage
      ->add_option("--max-interval", sb->max_interval,
                   "hold each platelet's double layer for up to this many steps, as "
                   "numerics.double_layer_max_interval (1: every step)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  stage
      ->add_option("--hold-force-fraction", sb->hold_force_fraction,
                   "fire, with holds: as numerics.double_layer_hold_force_fraction (0: the "
                   "time rule)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  stage
      ->add_option("--trace", sb->trace_every,
                   "print the stage's convergence measures every this many steps (0: none; a "
                   "multiple of the check interval, 200)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  stage
      ->add_option("--stiffness-to-stress", sb->stiffness_to_stress,
                   "the contacts' kn / sigma_v, as contact.stiffness_to_stress")
      ->check(CLI::Range(1.0, 1e7))
      ->capture_default_str();
  stage
      ->add_option("--then-stiffness-to-stress", sb->then_stiffness_to_stress,
                   "then continue the converged stage at this kn / sigma_v and report the "
                   "change of e (0: not)")
      ->check(CLI::Range(0.0, 1e7))
      ->capture_default_str();
  stage
      ->add_option("--max-steps", sb->max_steps,
                   "the stage's step budget; a short one measures the cost of a step where a "
                   "converged stage would take hours (the last line then has the steps run)")
      ->check(CLI::Range(200L, 100000000L))
      ->capture_default_str();
  stage->add_option("--threads", sb->threads, "OpenMP threads")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  stage->callback([=] {
    if (sb->platelets < 32 || sb->platelets > 1000000)
      throw InputError("--platelets must be 32..1000000");
    std::vector<std::string> solvers;
    if (sb->solver == "both") {
      solvers = {"dynamics", "fire"};
    } else {
      solvers = {sb->solver};
    }
    StageTiming last;
    for (const auto& solver : solvers) {
      last = time_stage(*sb, solver);
      const auto& r = last.record;
      fmt::print(
          "solver {}: {} platelets, stage {} kPa, {} thread(s): {}, {} steps, {:.3f} s, "
          "{:.4g} platelet-steps/s; e {:.5g}, sigma_v {:.5g} kPa, unbalanced force {:.2g}, "
          "torque {:.2g}, largest force {:.2g}, drift {:.2g}, kinetic {:.2g}, K0 {:.3f}, Z {:.3f}; "
          "double layer evaluated {:.3g} times per platelet-step\n",
          solver, sb->platelets, sb->stage_kpa, sb->threads,
          r.converged ? "converged" : "NOT converged", r.steps, last.seconds,
          static_cast<double>(sb->platelets) * static_cast<double>(r.steps) / last.seconds,
          r.void_ratio, r.sigma_v_pa / 1e3, r.unbalanced_force_ratio, r.unbalanced_torque_ratio,
          r.max_force_ratio, r.void_ratio_drift, r.kinetic_energy_ratio,
          r.k0(), r.coordination,
          static_cast<double>(r.double_layer_evaluations) /
              (static_cast<double>(sb->platelets) * static_cast<double>(std::max(1L, r.steps))));
      if (last.continued) {
        const auto& c = *last.continued;
        fmt::print(
            "  continued at kn = {:g} sigma_v: {}, {} more steps, {:.3f} s; e {:.5g} ({:+.3f} %), "
            "K0 {:.3f}, Z {:.3f}\n",
            sb->then_stiffness_to_stress, c.converged ? "converged" : "NOT converged", c.steps,
            last.continued_seconds, c.void_ratio, 100.0 * (c.void_ratio / r.void_ratio - 1.0),
            c.k0(), c.coordination);
      }
    }
    fmt::print("seconds_per_stage={:.6g} steps_per_stage={}\n", last.seconds, last.record.steps);
  });
}

}  // namespace claydem::app
