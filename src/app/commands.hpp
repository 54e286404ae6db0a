#pragma once
#include <CLI/CLI.hpp>

namespace claydem::app {
// `claydem pb ...`: the Poisson-Boltzmann module. Subcommands run from CLI11 callbacks, so
// exceptions reach main().
void add_pb_command(CLI::App& app);
// `claydem bench ...`: timed benchmark scenes.
void add_bench_command(CLI::App& app);
// `claydem run | theory | validate CASE_DIR`: case folders.
void add_case_commands(CLI::App& app);
}  // namespace claydem::app
