#pragma once
#include <CLI/CLI.hpp>

namespace claydem::app {
// `claydem pb ...`: the Poisson-Boltzmann module. Subcommands run from CLI11 callbacks, so
// exceptions reach main().
void add_pb_command(CLI::App& app);
// `claydem bench ...`: timed benchmark scenes.
void add_bench_command(CLI::App& app);
// Runs a plotting script with a Python that has matplotlib; returns false (after a warning) when
// there is none.
bool run_python_plot(const char* script, const std::vector<std::string>& args);
}  // namespace claydem::app
