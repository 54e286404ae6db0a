// claydem: the command line. Parses, calls the library, reports. Errors are caught here once:
// bad input exits 2, a solver failure exits 3.
#include <fmt/core.h>

#include <CLI/CLI.hpp>

#include "app/commands.hpp"
#include "case/ranks.hpp"
#include "dem/world.hpp"
#include "core/error.hpp"

namespace {
// MPI, when claydem was started by mpirun: initialised first, finalised last.
struct RankSession {
  RankSession(int& argc, char**& argv) { claydem::cases::Ranks::init(argc, argv); }
  ~RankSession() { claydem::cases::Ranks::finalize(); }
};
// An error every rank meets alike (bad input found before the run) is said once, by rank 0.
bool speaks() { return claydem::cases::Ranks::rank() == 0; }
}  // namespace

int main(int argc, char** argv) {
  const RankSession ranks(argc, argv);
  CLI::App app{"claydem: double-layer pressures and DEM of montmorillonite platelets"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "claydem 0.1.0");
  claydem::app::add_pb_command(app);
  claydem::app::add_bench_command(app);
  claydem::app::add_case_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const claydem::InputError& e) {
    if (speaks()) fmt::print(stderr, "claydem: error: {}\n", e.what());
    return 2;
  } catch (const claydem::dem::DivergenceError& e) {
    fmt::print(stderr, "claydem: the run diverged and was stopped: {}\n", e.what());
    return 3;
  } catch (const claydem::SolverError& e) {
    fmt::print(stderr, "claydem: solver failure: {}\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    fmt::print(stderr, "claydem: internal error: {}\n", e.what());
    return 4;
  }
  return 0;
}
