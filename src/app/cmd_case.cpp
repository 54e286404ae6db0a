// `claydem run | theory | quadrature | validate CASE_DIR`: case folders (docs/user-guide.md).
#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <memory>
#include <thread>
#include <vector>

#include "app/commands.hpp"
#include "case/ensemble.hpp"
#include "case/runner.hpp"
#include "case/spec.hpp"
#include "io/atomic_file.hpp"
#include "core/error.hpp"

namespace claydem::app {

void add_case_commands(CLI::App& app) {
  {
    auto* run =
        app.add_subcommand("run", "Run a case folder: the oedometer stages, results, plots");
    auto dir = std::make_shared<std::string>();
    auto opt = std::make_shared<cases::RunOptions>();
    run->add_option("CASE_DIR", *dir, "folder holding case.toml")->required();
    run->add_option("--out", opt->out_dir, "result folder (default CASE_DIR/results)");
    run->add_option("--threads", opt->threads,
                    "threads (default: numerics.threads, else all cores)")
        ->check(CLI::Range(1, 1024));
    run->add_flag("--restart", opt->restart, "continue an interrupted run from its checkpoint");
    run->add_flag("--fresh", opt->fresh, "discard an unfinished run's checkpoint and start over");
    run->add_flag("-q,--quiet", opt->quiet, "no progress on the terminal (run.log has it)");
    run->add_option("--variant", opt->variants,
                    "run only this variant of a sweep (its folder name, key=value; repeatable); "
                    "the others' results are kept");
    run->callback([=] {
      if (opt->restart && opt->fresh) throw InputError("--restart and --fresh exclude each other");
      const auto variants = cases::load_case(*dir);
      const int status = cases::run_case(variants, *opt);
      if (status != 0) std::exit(status);
    });
  }
  {
    auto* theory = app.add_subcommand(
        "theory", "The parallel-plate (Gouy-Chapman) e-log p curve of a case, no DEM run");
    auto dir = std::make_shared<std::string>();
    auto output = std::make_shared<std::string>();
    theory->add_option("CASE_DIR", *dir, "folder holding case.toml")->required();
    theory->add_option("-o,--output", *output, "CSV file (default: standard output)");
    theory->callback([=] {
      const std::string csv = cases::theory_csv(cases::load_case(*dir));
      if (output->empty()) {
        fmt::print("{}", csv);
      } else {
        io::AtomicFile f(*output);
        f.stream() << csv;
        f.commit();
      }
    });
  }
  {
    auto* quad = app.add_subcommand(
        "quadrature",
        "The double layer's quadrature error, and its cutoff's cost, at a case's last checkpoint");
    auto dir = std::make_shared<std::string>();
    auto out = std::make_shared<std::string>();
    auto panels = std::make_shared<std::vector<int>>(std::vector<int>{0, 1, 2, 4, 8, 16, 32, 64});
    auto reference = std::make_shared<int>(1024);
    auto threads = std::make_shared<int>(0);
    quad->add_option("CASE_DIR", *dir, "folder holding case.toml")->required();
    quad->add_option("--out", *out, "result folder (default CASE_DIR/results)");
    quad->add_option("--panels", *panels, "panels per face to test (0: the exact pieces)")
        ->delimiter(',')
        ->check(CLI::Range(0, 65536));
    quad->add_option("--reference", *reference, "panels per face of the reference")
        ->check(CLI::Range(1, 65536));
    quad->add_option("--threads", *threads, "threads (default: all cores)")
        ->check(CLI::Range(1, 1024));
    quad->callback([=] {
      // A reference no finer than a tested rule would measure its own error, not the rule's.
      for (int n : *panels) {
        if (n >= *reference) {
          throw InputError(fmt::format(
              "--reference {}: must be finer than every --panels count (here {}); the exact "
              "pieces (0) want a fine one, such as the default 1024",
              *reference, n));
        }
      }
      const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
      fmt::print("{}", cases::quadrature_report(cases::load_case(*dir), *out, *panels, *reference,
                                                *threads > 0 ? *threads : cores));
    });
  }
  {
    auto* compare = app.add_subcommand(
        "compare",
        "Paired comparison of two seed ensembles (result folders of sweeps over sample.seed): "
        "per stage the mean relative difference of e with its 95 % interval");
    auto a = std::make_shared<std::string>(), b = std::make_shared<std::string>();
    auto select_a = std::make_shared<std::vector<std::string>>();
    auto select_b = std::make_shared<std::vector<std::string>>();
    auto output = std::make_shared<std::string>();
    compare->add_option("RUN_A", *a, "results folder of the reference ensemble (its sweep.csv)")
        ->required();
    compare->add_option("RUN_B", *b, "results folder compared with it (may be RUN_A again)")
        ->required();
    compare->add_option("--select-a", *select_a,
                        "KEY=VALUE: only RUN_A's variants where swept KEY has VALUE (repeatable)");
    compare->add_option("--select-b", *select_b, "KEY=VALUE: the same for RUN_B");
    compare->add_option("-o,--output", *output, "also write the table as CSV here");
    compare->callback([=] {
      const cases::Comparison c = cases::compare_runs(*a, *select_a, *b, *select_b, *output);
      fmt::print("{}", c.markdown);
      if (!c.warning.empty()) fmt::print(stderr, "claydem: warning: {}\n", c.warning);
    });
  }
  {
    auto* validate = app.add_subcommand("validate", "Check a case folder without running it");
    auto dir = std::make_shared<std::string>();
    auto keys = std::make_shared<bool>(false);
    validate->add_option("CASE_DIR", *dir, "folder holding case.toml");
    validate->add_flag("--keys", *keys, "print the reference of every case.toml key (Markdown)");
    validate->callback([=] {
      if (*keys) {
        fmt::print("{}", cases::key_reference_markdown());
        return;
      }
      if (dir->empty()) throw InputError("validate: give CASE_DIR (or --keys)");
      const auto variants = cases::load_case(*dir);
      std::vector<std::string> warnings;
      fmt::print("{}", cases::describe_case(variants, &warnings));
      for (const auto& w : warnings) {
        fmt::print(stderr, "claydem: warning: {}\n", w);
      }
      fmt::print("{}: valid ({} variant{})\n", variants.front().file, variants.size(),
                 variants.size() == 1 ? "" : "s");
    });
  }
}

}  // namespace claydem::app
