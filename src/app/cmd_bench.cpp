// `claydem bench contact`: the contact-only benchmark scene (bench/README.md). Its last line is
// platelet_steps_per_s=<value>.
#include <fmt/format.h>

#include <chrono>
#include <memory>
#include <string>

#include "app/commands.hpp"
#include "dem/scenes.hpp"
#include "pb/error.hpp"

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
  auto interval = std::make_shared<int>(1);  // as a case's numerics.double_layer_max_interval
  auto* interval_opt =
      ddl->add_option("--max-interval", *interval,
                      "multiple time steps: hold the double layer for up to this many steps "
                      "(within its stability limit; 1: every step)")
          ->capture_default_str();
  ddl->callback([=] {
    if (*with == "off") {  // the double layer's own settings would do nothing
      for (const auto* o : {rule_opt, interval_opt}) {
        if (o->count()) throw InputError(o->get_name() + " applies with --double-layer on only");
      }
    }
    if (*interval < 1) throw InputError("--max-interval must be at least 1");
    check_scene(*dn, *dsteps, *dwarm);
    auto world = dem::ddl_benchmark_scene(*dn, *dthreads, *with == "on", 1,
                                          *rule == "pieces" ? dem::DoubleLayer::Quadrature::pieces
                                                            : dem::DoubleLayer::Quadrature::panels,
                                          *interval);
    report(*world, *with == "on" ? "ddl" : "ddl scene, contact only", *dn, *dsteps, *dthreads,
           *dwarm);
  });
}

}  // namespace claydem::app
