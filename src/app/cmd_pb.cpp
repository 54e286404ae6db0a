// `claydem pb`: one point, a CSV of points, a dimensionless z:z grid, a potential profile, or a
// check of a semi-empirical u-Kd law against the exact solution.
#include <omp.h>

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "app/commands.hpp"
#include "io/python.hpp"
#include "io/atomic_file.hpp"
#include "io/csv.hpp"
#include "pb/constants.hpp"
#include "core/error.hpp"
#include "dem/double_layer_pair.hpp"
#include "pb/finite_pair.hpp"
#include "pb/fit_check.hpp"
#include "pb/plate_pair.hpp"
#include "pb/pressure_law.hpp"
#include "pb/van_der_waals.hpp"
#include "pb/zz_exact.hpp"

namespace claydem::app {
namespace {

using pb::BoundaryKind;

struct FluidArgs {
  std::string electrolyte = "NaCl";
  double conc_mol_per_l = 1e-3;
  double eps_r = 78.54;
  double temperature_k = 298.15;
  double sigma_c_per_m2 = 0.0;
  double cec_meq_per_g = 1.0;
  double ssa_m2_per_g = 800.0;
  double psi_surface_mv = 0.0;
  double stern_thickness_nm = 0.0;
  double stern_eps_r = 0.0;
  double stern_sites_per_nm2 = 0.0;
  double stern_adsorption_kt = 0.0;
  std::string stern_ion;
  CLI::Option* stern_eps = nullptr;
  CLI::Option* stern_sites = nullptr;
  CLI::Option* sigma = nullptr;
  CLI::Option* psi = nullptr;
  CLI::Option* conc = nullptr;
  std::vector<CLI::Option*> all;  // every flag of the fluid and the surface

  // The first of these flags given on the command line ("" for none).
  std::string given() const {
    for (const auto* o : all) {
      if (o->count()) return o->get_name(false, true);
    }
    return "";
  }

  void add_to(CLI::App* cmd) {
    auto* salt =
        cmd->add_option(
               "--electrolyte,--salt", electrolyte,
               "salt name (NaCl KCl LiCl CaCl2 MgCl2 Na2SO4), mixture 'NaCl:1e-3+CaCl2:1e-4', "
               "or ions 'Na+:1e-3,Cl-:1e-3'")
            ->capture_default_str();
    conc = cmd->add_option("--conc", conc_mol_per_l, "concentration of a single named salt, mol/L")
               ->capture_default_str();
    cmd->add_option("--epsr", eps_r, "relative permittivity of the pore fluid (2..100)")
        ->capture_default_str();
    cmd->add_option("--T,--temperature", temperature_k, "temperature, K (273..373)")
        ->capture_default_str();
    sigma = cmd->add_option("--sigma", sigma_c_per_m2,
                            "constant surface charge, C/m^2 (signed; montmorillonite < 0)");
    auto* cec = cmd->add_option("--cec", cec_meq_per_g,
                                "cation exchange capacity, meq/g (charge = -CEC F / SSA)")
                    ->capture_default_str();
    auto* ssa =
        cmd->add_option("--ssa", ssa_m2_per_g, "specific surface, m^2/g")->capture_default_str();
    psi = cmd->add_option("--psi-mv", psi_surface_mv, "constant surface potential, mV (signed)");
    auto* stern = cmd->add_option("--stern-thickness-nm", stern_thickness_nm,
                                  "Stern layer thickness delta, nm (0..5; 0: none, Gouy-Chapman)")
                      ->capture_default_str();
    stern_eps = cmd->add_option("--stern-eps-r", stern_eps_r,
                                "relative permittivity eps_S of the Stern layer (1..100)");
    stern_sites = cmd->add_option("--stern-sites-per-nm2", stern_sites_per_nm2,
                                  "Stern adsorption: sites per nm^2 (0..20; 0: none)");
    auto* stern_energy = cmd->add_option("--stern-adsorption-kt", stern_adsorption_kt,
                                         "Stern adsorption energy Phi, in kT (> 0 binds)");
    auto* stern_ion_opt = cmd->add_option(
        "--stern-ion", stern_ion, "the adsorbing counter-ion (default: the one of largest |z|)");
    stern_energy->needs(stern_sites);
    stern_ion_opt->needs(stern_sites);
    all = {salt, conc, cmd->get_option("--epsr"), cmd->get_option("--T"), sigma, cec, ssa, psi,
           stern, stern_eps, stern_sites, stern_energy, stern_ion_opt};
    sigma->excludes(cec)->excludes(ssa);
    psi->excludes(sigma)->excludes(cec)->excludes(ssa);
  }

  pb::Fluid fluid() const {
    pb::Fluid f;
    f.temperature_k = temperature_k;
    f.eps_r = eps_r;
    const bool single_salt = electrolyte.find(':') == std::string::npos;
    if (!single_salt && conc->count()) {
      throw InputError(
          "--conc applies to a single named salt; the electrolyte already gives "
          "concentrations");
    }
    if (single_salt && !(conc_mol_per_l > 0.0 && std::isfinite(conc_mol_per_l))) {
      throw InputError(
          fmt::format("--conc: {} is not a positive concentration (mol/L)", conc_mol_per_l));
    }
    f.ions = pb::parse_electrolyte(electrolyte, conc_mol_per_l);
    pb::validate(f);
    return f;
  }

  pb::Surface surface() const {
    pb::Surface s = psi->count()     ? pb::Surface::potential(psi_surface_mv * 1e-3)
                    : sigma->count() ? pb::Surface::charge(sigma_c_per_m2)
                                     : pb::Surface::from_cec(cec_meq_per_g, ssa_m2_per_g);
    if (stern_thickness_nm != 0.0 && !stern_eps->count()) {  // (adsorption needs no layer)
      throw InputError("--stern-thickness-nm needs --stern-eps-r (the layer's permittivity, 1..100)");
    }
    if (stern_eps->count() && stern_thickness_nm == 0.0) {
      throw InputError("--stern-eps-r applies with --stern-thickness-nm > 0 only");
    }
    s.stern.thickness_m = stern_thickness_nm * 1e-9;
    s.stern.relative_permittivity = stern_eps_r;
    s.stern.site_density_per_m2 = stern_sites_per_nm2 * 1e18;
    s.stern.adsorption_energy_kt = stern_adsorption_kt;
    s.stern.adsorbing_ion = stern_ion;
    pb::validate(s);
    return s;
  }
};

std::string describe_fluid(const pb::Fluid& f) {
  std::string ions;
  for (const auto& i : f.ions)
    ions += fmt::format("{}{} {:.6g}", ions.empty() ? "" : ", ", i.name, i.conc_mol_per_l);
  return fmt::format("{} mol/L; eps_r {:.6g}; T {:.6g} K", ions, f.eps_r, f.temperature_k);
}

// The optional outputs of a point: the OHP potential with a Stern layer, and the van der Waals
// and total pressures with a Hamaker constant (D = 2h), as CSV header and values.
// A point's columns, and its optional ones (each with its leading comma).
const char* kPointColumns = "psi_mid_mV,psi_surf_mV,pressure_Pa,kappa_inv_nm";
const char* kSternColumns = ",psi_ohp_mV,sigma_diffuse_C_per_m2,sigma_adsorbed_C_per_m2";
const char* kVdwColumns = ",vdw_pressure_Pa,total_pressure_Pa";
struct ExtraColumns {
  std::string header, values;
};
ExtraColumns extra_columns(const pb::Surface& surface, const pb::VanDerWaals& vdw,
                           const pb::PlatePairSolution& s) {
  ExtraColumns x;
  if (surface.stern.active()) {
    x.header += kSternColumns;
    x.values += fmt::format(",{},{},{}", s.diffuse_potential_v * 1e3, s.diffuse_charge_c_per_m2,
                            s.adsorbed_charge_c_per_m2);
  }
  if (vdw.present()) {
    const double p = vdw.pressure_pa(2.0 * s.half_gap_m);
    x.header += kVdwColumns;
    x.values += fmt::format(",{},{}", p, s.pressure_pa + p);
  }
  return x;
}

void print_point(const std::string& format, const pb::Fluid& fluid, const pb::Surface& surface,
                 const pb::VanDerWaals& vdw, const pb::PlatePairSolution& s) {
  const double kd = s.half_gap_m / s.debye_length_m;
  const ExtraColumns extra = extra_columns(surface, vdw, s);
  if (format == "json") {
    std::string more;
    if (surface.stern.active()) {
      more += fmt::format(
          ", \"psi_ohp_mV\": {}, \"sigma_diffuse_C_per_m2\": {}, \"sigma_adsorbed_C_per_m2\": {}",
          s.diffuse_potential_v * 1e3, s.diffuse_charge_c_per_m2, s.adsorbed_charge_c_per_m2);
    }
    if (vdw.present()) {
      const double p = vdw.pressure_pa(2.0 * s.half_gap_m);
      more += fmt::format(", \"vdw_pressure_Pa\": {}, \"total_pressure_Pa\": {}", p, s.pressure_pa + p);
    }
    fmt::print(
        "{{\"half_spacing_nm\": {}, \"kappa_inv_nm\": {}, \"kd\": {}, \"psi_mid_mV\": {}, "
        "\"psi_surf_mV\": {}, \"pressure_Pa\": {}, \"dpressure_dh_Pa_per_m\": {}{}, "
        "\"newton_iterations\": {}, \"cvode_steps\": {}, \"cvode_rhs_evals\": {}}}\n",
        s.half_gap_m * 1e9, s.debye_length_m * 1e9, kd, s.midplane_potential_v * 1e3,
        s.surface_potential_v * 1e3, s.pressure_pa, s.dpressure_dhalf_gap_pa_per_m, more,
        s.newton_iterations, s.cvode.steps, s.cvode.rhs_evals);
  } else if (format == "csv") {
    fmt::print("half_spacing_nm,kappa_inv_nm,psi_mid_mV,psi_surf_mV,pressure_Pa{}\n{},{},{},{},{}{}\n",
               extra.header, s.half_gap_m * 1e9, s.debye_length_m * 1e9,
               s.midplane_potential_v * 1e3, s.surface_potential_v * 1e3, s.pressure_pa,
               extra.values);
  } else {
    fmt::print("fluid               {}\n", describe_fluid(fluid));
    fmt::print("surface             {}\n", surface.describe());
    fmt::print("Debye length        {:.10g} nm\n", s.debye_length_m * 1e9);
    fmt::print("half-spacing        {:.10g} nm (Kd = {:.10g})\n", s.half_gap_m * 1e9, kd);
    fmt::print("midplane potential  {:.10g} mV\n", s.midplane_potential_v * 1e3);
    fmt::print("surface potential   {:.10g} mV\n", s.surface_potential_v * 1e3);
    fmt::print("pressure            {:.10g} Pa ({:.6g} kPa)\n", s.pressure_pa,
               s.pressure_pa * 1e-3);
    fmt::print("dPi/d(half-spacing) {:.10g} Pa/m\n", s.dpressure_dhalf_gap_pa_per_m);
    if (surface.stern.active()) {
      fmt::print("OHP potential       {:.10g} mV (the diffuse layer starts {:.6g} nm from the surface)\n",
                 s.diffuse_potential_v * 1e3, surface.stern.thickness_m * 1e9);
      fmt::print("diffuse charge      {:.10g} C/m^2 (surface {:.10g}, adsorbed {:.10g})\n",
                 s.diffuse_charge_c_per_m2, s.surface_charge_c_per_m2, s.adsorbed_charge_c_per_m2);
    }
    if (vdw.present()) {
      const double p = vdw.pressure_pa(2.0 * s.half_gap_m);
      fmt::print("van der Waals       {:.10g} Pa (A_H {:.4g} J, slabs {:.6g} nm thick, D = 2h)\n", p,
                 vdw.hamaker_j, vdw.thickness_m * 1e9);
      fmt::print("total pressure      {:.10g} Pa\n", s.pressure_pa + p);
    }
    fmt::print(
        "solver              CVODE Adams: {} Newton iterations, {} steps, {} RHS evaluations\n",
        s.newton_iterations, s.cvode.steps, s.cvode.rhs_evals);
  }
}

// Runs body(i) for every row in parallel, rethrowing the error of the first failing row.
template <class Body>
void for_rows(size_t n, Body body) {
  std::vector<std::exception_ptr> errors(n);
#pragma omp parallel for schedule(dynamic, 1)
  for (long i = 0; i < static_cast<long>(n); ++i) {
    try {
      body(static_cast<size_t>(i));
    } catch (...) {
      errors[i] = std::current_exception();
    }
  }
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

// A batch may not write over its own input, nor be given a column of the name of one it
// writes (an earlier output fed back: the copy and the new value would share a name); and a
// column it does not read (a misspelt one, say) is named on stderr, since it only passes
// through to the output. written: the batch's output columns, comma-separated.
void check_batch(const io::CsvTable& table, const std::string& output,
                 const std::vector<std::string>& read, const std::string& written) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::weakly_canonical(fs::absolute(table.path), ec) ==
      fs::weakly_canonical(fs::absolute(output), ec)) {
    throw InputError(fmt::format("--output {} is the --input file; give another file", output));
  }
  std::string names;
  for (const auto& r : read) names += (names.empty() ? "" : ", ") + r;
  for (const auto& h : table.header) {
    if (("," + written + ",").find("," + h + ",") != std::string::npos) {
      throw InputError(fmt::format(
          "{}: column '{}' is one that this batch writes (its output columns: {}); remove "
          "the output columns from the input",
          table.path, h, written));
    }
    if (std::find(read.begin(), read.end(), h) == read.end()) {
      fmt::print(stderr,
                 "claydem pb: warning: {}: column '{}' is not one claydem reads (it reads {}); it "
                 "is copied to the output as it is\n",
                 table.path, h, names);
    }
  }
}

// The fluid and surface columns and those of one kind of batch.
std::vector<std::string> with_fluid_columns(std::vector<std::string> more) {
  more.insert(more.begin(), {"electrolyte", "conc_molL", "epsr", "T_K", "bc", "bc_value"});
  return more;
}

// The fluid and surface columns a batch row shares with `pb pair --input` (docs/pb.md).
struct FluidColumns {
  int electrolyte, conc, eps, temperature, bc, value;
  explicit FluidColumns(const io::CsvTable& t)
      : electrolyte(t.column("electrolyte")),
        conc(t.column("conc_molL")),
        eps(t.column("epsr")),
        temperature(t.column("T_K")),
        bc(t.column("bc")),
        value(t.column("bc_value")) {}
};

std::pair<pb::Fluid, pb::Surface> read_fluid_row(const io::CsvTable& table,
                                                 const io::CsvTable::Row& row,
                                                 const FluidColumns& c) {
  pb::Fluid fluid;
  pb::Surface surface;
  const auto& conc_text = table.text(row, c.conc);
  const std::string& el = table.text(row, c.electrolyte);
  const bool single = el.find(':') == std::string::npos;
  double conc = 0.0;
  if (single) {
    if (conc_text.empty())
      table.fail(row, c.conc, fmt::format("salt '{}' needs a concentration (mol/L)", el));
    conc = table.number(row, c.conc);
    if (!(conc > 0.0))
      table.fail(row, c.conc, fmt::format("'{}' is not a positive concentration (mol/L)", conc_text));
  } else if (!conc_text.empty()) {
    table.fail(row, c.conc, "must be empty when 'electrolyte' gives concentrations");
  }
  try {
    fluid.ions = pb::parse_electrolyte(el, conc);
  } catch (const InputError& e) {
    table.fail(row, c.electrolyte, e.what());
  }
  fluid.eps_r = table.number(row, c.eps);
  fluid.temperature_k = table.number(row, c.temperature);
  try {
    pb::validate(fluid);
  } catch (const InputError& e) {
    const std::string m = e.what();
    const int col = m.find("permittivity") != std::string::npos  ? c.eps
                    : m.find("temperature") != std::string::npos ? c.temperature
                                                                 : c.electrolyte;
    table.fail(row, col, m);
  }
  const std::string& bc = table.text(row, c.bc);
  const double value = table.number(row, c.value);
  if (bc == "charge") {
    surface = pb::Surface::charge(value);
  } else if (bc == "potential") {
    surface = pb::Surface::potential(value);
  } else {
    table.fail(row, c.bc,
               fmt::format("'{}' is not allowed; use 'charge' (C/m^2) or 'potential' (V)", bc));
  }
  try {
    pb::validate(surface);
  } catch (const InputError& e) {
    table.fail(row, c.value, e.what());
  }
  return {fluid, surface};
}

// The optional columns of a batch row: a Stern layer (stern_thickness_nm, stern_eps_r) and van
// der Waals (hamaker_j, thickness_nm). A column that is there must be filled in every row.
struct OptionalColumns {
  int stern = -1, stern_eps = -1, sites = -1, energy = -1, ion = -1, hamaker = -1, thickness = -1;
  explicit OptionalColumns(const io::CsvTable& t) {
    auto find = [&](const char* name) { return t.has_column(name) ? t.column(name) : -1; };
    stern = find("stern_thickness_nm");
    stern_eps = find("stern_eps_r");
    sites = find("stern_sites_per_nm2");
    energy = find("stern_adsorption_kt");
    ion = find("stern_ion");
    if ((sites >= 0 || energy >= 0 || ion >= 0) && (sites < 0 || energy < 0 || stern < 0)) {
      throw InputError(fmt::format(
          "{}: Stern adsorption needs the columns stern_thickness_nm, stern_eps_r, "
          "stern_sites_per_nm2 and stern_adsorption_kt (stern_ion optional)",
          t.path));
    }
    hamaker = find("hamaker_j");
    thickness = find("thickness_nm");
    auto pair = [&](int a, const char* na, int b, const char* nb) {
      if ((a < 0) != (b < 0)) {
        throw InputError(fmt::format("{}: column '{}' needs column '{}' beside it", t.path,
                                     a >= 0 ? na : nb, a >= 0 ? nb : na));
      }
    };
    pair(stern, "stern_thickness_nm", stern_eps, "stern_eps_r");
    pair(hamaker, "hamaker_j", thickness, "thickness_nm");
  }
  void read(const io::CsvTable& t, const io::CsvTable::Row& row, pb::Surface& surface,
            pb::VanDerWaals& vdw) const {
    if (stern >= 0) {
      surface.stern.thickness_m = t.number(row, stern) * 1e-9;
      surface.stern.relative_permittivity = t.number(row, stern_eps);
      if (sites >= 0) {
        surface.stern.site_density_per_m2 = t.number(row, sites) * 1e18;
        surface.stern.adsorption_energy_kt = t.number(row, energy);
        if (ion >= 0) surface.stern.adsorbing_ion = t.text(row, ion);
      }
      try {
        pb::validate(surface);
      } catch (const InputError& e) {
        const std::string m = e.what();
        t.fail(row,
               m.find("permittivity") != std::string::npos ? stern_eps
               : m.find("sites") != std::string::npos      ? sites
               : m.find("energy") != std::string::npos     ? energy
                                                           : stern,
               m);
      }
    }
    if (hamaker >= 0) {
      vdw = {t.number(row, hamaker), t.number(row, thickness) * 1e-9};
      try {
        pb::validate(vdw);
      } catch (const InputError& e) {
        t.fail(row, std::string(e.what()).find("thickness") != std::string::npos ? thickness : hamaker,
               e.what());
      }
    }
  }
};

void run_batch(const std::string& input, const std::string& output) {
  const auto table = io::read_csv(input);
  check_batch(table, output,
              with_fluid_columns({"half_spacing_nm", "stern_thickness_nm", "stern_eps_r",
                                  "stern_sites_per_nm2", "stern_adsorption_kt", "stern_ion",
                                  "hamaker_j", "thickness_nm"}),
              std::string(kPointColumns) + kSternColumns + kVdwColumns);
  const FluidColumns columns(table);
  const OptionalColumns optional(table);
  const int c_h = table.column("half_spacing_nm");
  struct Point {
    pb::Fluid fluid;
    pb::Surface surface;
    pb::VanDerWaals vdw;
    double half_gap_m;
    pb::PlatePairSolution result;
  };
  std::vector<Point> points;
  for (const auto& row : table.rows) {
    Point p;
    std::tie(p.fluid, p.surface) = read_fluid_row(table, row, columns);
    optional.read(table, row, p.surface, p.vdw);
    p.half_gap_m = table.number(row, c_h) * 1e-9;
    try {
      pb::check_half_gap(p.fluid, p.surface, p.half_gap_m);
    } catch (const InputError& e) {
      table.fail(row, c_h, e.what());
    }
    points.push_back(std::move(p));
  }
  for_rows(points.size(), [&](size_t i) {
    try {
      pb::PlatePairSolver solver(points[i].fluid, points[i].surface);
      points[i].result = solver.solve(points[i].half_gap_m);
    } catch (const InputError& e) {  // the adsorbing ion, checked against the fluid
      throw InputError(fmt::format("{}:{}: {}", input, table.rows[i].line, e.what()));
    } catch (const SolverError& e) {
      throw SolverError(fmt::format("{}:{}: {}", input, table.rows[i].line, e.what()));
    }
  });
  io::AtomicFile out(output);
  auto& os = out.stream();
  for (const auto& h : table.header) os << io::csv_field(h) << ',';
  // The optional outputs, where the optional columns are (every row has the same ones).
  os << kPointColumns;
  if (optional.stern >= 0) os << kSternColumns;
  if (optional.hamaker >= 0) os << kVdwColumns;
  os << '\n';
  for (size_t i = 0; i < points.size(); ++i) {
    for (const auto& f : table.rows[i].fields) os << io::csv_field(f) << ',';
    const auto& p = points[i];
    const auto& r = p.result;
    os << fmt::format("{},{},{},{}", r.midplane_potential_v * 1e3, r.surface_potential_v * 1e3,
                      r.pressure_pa, r.debye_length_m * 1e9);
    if (optional.stern >= 0) {
      os << fmt::format(",{},{},{}", r.diffuse_potential_v * 1e3, r.diffuse_charge_c_per_m2,
                        r.adsorbed_charge_c_per_m2);
    }
    if (optional.hamaker >= 0) {
      const double vdw = p.vdw.present() ? p.vdw.pressure_pa(2.0 * r.half_gap_m) : 0.0;
      os << fmt::format(",{},{}", vdw, r.pressure_pa + vdw);
    }
    os << '\n';
  }
  out.commit();
  fmt::print("claydem pb: {} point{} from {} written to {}\n", points.size(),
             points.size() == 1 ? "" : "s", input, output);
}

void run_dimensionless(const std::string& input, const std::string& output,
                       const std::string& solver) {
  const auto table = io::read_csv(input);
  const bool charge = table.has_column("s");
  const char* written = charge ? "u,z" : "u";
  check_batch(table, output, {charge ? "s" : "z", "kd"}, written);
  if (!charge && !table.has_column("z")) {
    throw InputError(
        fmt::format("{}: a dimensionless grid needs columns 'z,kd' (constant potential) "
                    "or 's,kd' (constant charge)",
                    input));
  }
  const int c_bc = table.column(charge ? "s" : "z"), c_kd = table.column("kd");
  std::vector<double> bc(table.rows.size()), kd(bc.size()), u(bc.size()), zs(bc.size());
  for (size_t i = 0; i < table.rows.size(); ++i) {
    const auto& row = table.rows[i];
    bc[i] = table.number(row, c_bc);
    kd[i] = table.number(row, c_kd);
    if (!(bc[i] > 0.0 && bc[i] <= 1e6)) table.fail(row, c_bc, "must be in (0, 1e6]");
    if (!(kd[i] >= 1e-4 && kd[i] <= 50.0)) table.fail(row, c_kd, "must be in [1e-4, 50]");
  }
  for_rows(bc.size(), [&](size_t i) {
    const auto kind = charge ? BoundaryKind::constant_charge : BoundaryKind::constant_potential;
    if (solver == "elliptic") {
      u[i] = charge ? pb::exact_zz::u_constant_charge(kd[i], bc[i])
                    : pb::exact_zz::u_constant_potential(kd[i], bc[i]);
      zs[i] = charge ? pb::exact_zz::surface_potential_constant_charge(u[i], bc[i]) : bc[i];
    } else {
      pb::ReducedPlatePair pair(pb::ReducedProblem::symmetric(kind, bc[i], 1));
      const auto r = pair.solve(kd[i]);
      u[i] = r.y_mid;
      zs[i] = r.y_surface;
    }
  });
  io::AtomicFile out(output);
  auto& os = out.stream();
  for (const auto& h : table.header) os << io::csv_field(h) << ',';
  os << written << '\n';
  for (size_t i = 0; i < bc.size(); ++i) {
    for (const auto& f : table.rows[i].fields) os << io::csv_field(f) << ',';
    os << (charge ? fmt::format("{},{}\n", u[i], zs[i]) : fmt::format("{}\n", u[i]));
  }
  out.commit();
  fmt::print("claydem pb: {} dimensionless point{} ({}) written to {}\n", bc.size(),
             bc.size() == 1 ? "" : "s", solver, output);
}

std::pair<double, double> parse_range(const std::string& text, const char* flag) {
  const auto colon = text.find(':');
  char* e1 = nullptr;
  char* e2 = nullptr;
  if (colon != std::string::npos) {
    const std::string a = text.substr(0, colon), b = text.substr(colon + 1);
    const double lo = std::strtod(a.c_str(), &e1), hi = std::strtod(b.c_str(), &e2);
    if (!a.empty() && !b.empty() && *e1 == '\0' && *e2 == '\0' && lo > 0.0 && hi >= lo)
      return {lo, hi};
  }
  throw InputError(fmt::format("{} '{}': expected a range a:b with 0 < a <= b", flag, text));
}

const char* kCheckFitPlot = R"PY(
import csv, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
rows = list(csv.DictReader(open(sys.argv[1])))
zs = sorted({float(r["z"]) for r in rows})
fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
cmap = plt.get_cmap("viridis")
for i, z in enumerate(zs):
    sel = [r for r in rows if float(r["z"]) == z and r["covered"] == "true"]
    kd = [float(r["kd"]) for r in sel]
    c = cmap(i / max(1, len(zs) - 1))
    ax[0].loglog(kd, [max(float(r["rel_err_u"]), 1e-17) for r in sel], color=c, label=f"z = {z:g}")
    ax[1].loglog(kd, [max(float(r["rel_err_pressure"]), 1e-17) for r in sel], color=c)
for a, t in zip(ax, ["relative error in u", "relative error in pressure"]):
    a.axhline(0.01, color="k", ls="--", lw=0.8)
    a.set_xlabel("Kd"); a.set_ylabel(t); a.grid(True, which="both", alpha=0.3)
ax[0].legend(fontsize=7, ncol=2)
fig.suptitle(sys.argv[3])
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=110)
)PY";

void run_check_fit(const std::string& fit, const std::string& z_range, const std::string& kd_range,
                   int nz, int nkd, const std::string& output, const std::string& plot,
                   double stern_kdelta, double stern_eps_ratio) {
  auto law = pb::make_ukd_law(fit);
  pb::FitCheckGrid grid;
  grid.stern_kdelta = stern_kdelta;
  grid.stern_eps_ratio = stern_eps_ratio;
  std::tie(grid.z_min, grid.z_max) = parse_range(z_range, "--z");
  std::tie(grid.kd_min, grid.kd_max) = parse_range(kd_range, "--kd");
  // 1000 x 1000 exact solves take some minutes; more is a mistake, not a study.
  if (nz < 1 || nkd < 1 || nz > 1000 || nkd > 1000) {
    throw InputError(fmt::format("--nz {} and --nkd {}: each must be 1..1000", nz, nkd));
  }
  grid.z_count = nz;
  grid.kd_count = nkd;
  const auto r = pb::check_fit(*law, grid);
  fmt::print("u-Kd law: {}\n", law->name());
  fmt::print(
      "grid: z {:g}..{:g} ({} values), Kd {:g}..{:g} ({} log-spaced); exact: {}, constant "
      "potential\n",
      grid.z_min, grid.z_max, nz, grid.kd_min, grid.kd_max, nkd,
      stern_kdelta > 0.0
          ? fmt::format("CVODE z:z with a Stern layer (K delta {:g}, eps_r / eps_S {:g})",
                        stern_kdelta, stern_eps_ratio)
          : std::string("elliptic z:z"));
  fmt::print("points covered by the law: {} of {}\n", r.covered, r.points.size());
  fmt::print("{:<22}{:>14}{:>14}\n", "relative error", "max", "median");
  fmt::print("{:<22}{:>14.4e}{:>14.4e}\n", "u (midplane)", r.u.max, r.u.median);
  fmt::print("{:<22}{:>14.4e}{:>14.4e}\n", "pressure", r.pressure.max, r.pressure.median);
  auto range = [](const pb::KdRange& k) {
    return k.found ? fmt::format("Kd {:.4g} .. {:.4g}", k.kd_min, k.kd_max) : std::string("none");
  };
  fmt::print("both errors < 1 % for every z: {}\n", range(r.all_z));
  fmt::print("{:>8}  {}\n", "z", "widest Kd range with both errors < 1 %");
  for (const auto& [z, k] : r.per_z) fmt::print("{:>8.4g}  {}\n", z, range(k));
  io::AtomicFile out(output);
  out.stream() << "z,kd,covered,u_exact,u_fit,rel_err_u,rel_err_pressure\n";
  for (const auto& p : r.points) {
    out.stream() << fmt::format("{},{},{},{},{},{},{}\n", p.z, p.kd, p.covered ? "true" : "false",
                                p.u_exact, p.u_fit, p.rel_err_u, p.rel_err_pressure);
  }
  out.commit();
  fmt::print("table: {}\n", output);
  if (!plot.empty() && io::run_python_plot(kCheckFitPlot, {output, plot, law->name()})) {
    fmt::print("plot: {}\n", plot);
  }
}

void run_profile(const FluidArgs& args, double half_gap_nm, int points, const std::string& output) {
  const auto fluid = args.fluid();
  const auto surface = args.surface();
  pb::PlatePairSolver solver(fluid, surface);
  const auto profile = solver.profile(half_gap_nm * 1e-9, points);
  std::string text = "x_nm,psi_mV";
  for (const auto& ion : fluid.ions) text += fmt::format(",c_{}_molL", ion.name);
  text += '\n';
  const double beta_e = constants::elementary_charge_c / fluid.thermal_energy_j();
  const double delta = surface.stern.thickness_m, gap = 2.0 * half_gap_nm * 1e-9;
  for (const auto& [x, psi] : profile) {
    text += fmt::format("{},{}", x * 1e9, psi * 1e3);
    const bool in_stern = x < 0.5 * delta || x > gap - 0.5 * delta;  // no ions in a Stern layer
    for (const auto& ion : fluid.ions)
      text += fmt::format(
          ",{}", in_stern ? 0.0 : ion.conc_mol_per_l * std::exp(-ion.valence * beta_e * psi));
    text += '\n';
  }
  if (output.empty()) {
    fmt::print("{}", text);
    return;
  }
  io::AtomicFile out(output);
  out.stream() << text;
  out.commit();
  fmt::print("claydem pb profile: {} points across 2 x {} nm written to {}\n", profile.size(),
             half_gap_nm, output);
}

struct PairPoint {
  pb::Fluid fluid;
  pb::Surface surface;
  pb::PairGeometry geometry;
  pb::PairSolution result;
  dem::DoubleLayerPairForces dem;
  // With --kernel-model: the pair-kernel model's forces, its end terms calibrated for this
  // fluid, surface and thickness.
  std::shared_ptr<const dem::KernelEnds> ends;
  dem::DoubleLayerPairForces kernel;
  // With --third: platelet C beside the pair. Both models' forces on every platelet (A, B, C).
  std::vector<pb::Placement> more;
  std::vector<dem::DoubleLayerPairForces> dem_all, kernel_all;
};

void solve_pair_point(PairPoint& p, const pb::PairSolveOptions& options, bool models_only = false) {
  const pb::FinitePairProblem problem(p.fluid, p.surface, p.geometry, p.more);
  if (models_only) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    p.result.on_b = {nan, nan, nan};
    p.result.error_estimate = nan;
  } else {
    p.result = pb::solve_pair(problem, options);
  }
  p.dem_all = dem::double_layer_assembly(p.fluid, p.surface, p.geometry, p.more);
  p.dem = p.dem_all[1];
  if (p.ends) {
    p.kernel_all = dem::kernel_assembly(p.fluid, p.surface, p.geometry, p.more, *p.ends);
    p.kernel = p.kernel_all[1];
  }
}

// The end terms of each distinct fluid, surface and thickness of the points, calibrated once.
void calibrate_pair_points(std::vector<PairPoint>& points) {
  std::map<std::string, std::shared_ptr<const dem::KernelEnds>> done;
  for (auto& p : points) {
    const std::string key = fmt::format("{}|{}|{:.17g}", describe_fluid(p.fluid),
                                        p.surface.describe(), p.geometry.thickness_m);
    auto& ends = done[key];
    if (!ends) {
      fmt::print(stderr, "claydem pb pair: calibrating the kernel model's end terms for {}, {} "
                         "(2D solves of stacked pairs)\n", describe_fluid(p.fluid), p.surface.describe());
      ends = std::make_shared<dem::KernelEnds>(dem::calibrate_kernel_ends(
          p.fluid, p.surface, p.geometry.thickness_m, omp_get_max_threads()));
      for (size_t l = 0; l < ends->calibration_length_m.size(); ++l) {
        std::string nodes;
        for (size_t i = 0; i < ends->separation_m.size(); ++i) {
          nodes += fmt::format("{}{:.4g} nm at h = {:.4g} nm", i ? ", " : "",
                               ends->ratio_m[l][i] * 1e9, ends->half_gap_m[i] * 1e9);
        }
        fmt::print(stderr, "claydem pb pair: end terms at L = {:.4g} nm: rho / Pi = {}\n",
                   ends->calibration_length_m[l] * 1e9, nodes);
      }
    }
    p.ends = ends;
  }
}

const char* kPairColumns =
    "normal_force_N_per_m,lateral_force_N_per_m,torque_N,error_estimate,"
    "dem_normal_force_N_per_m,dem_lateral_force_N_per_m,dem_torque_N,converged,levels,nodes";
const char* kKernelColumns =
    ",kernel_normal_force_N_per_m,kernel_lateral_force_N_per_m,kernel_torque_N";
// With --third, on C and on A (after the pair's columns, which are B's).
const char* kThirdColumns =
    ",c_normal_force_N_per_m,c_lateral_force_N_per_m,c_torque_N,dem_c_normal_force_N_per_m,"
    "dem_c_lateral_force_N_per_m,dem_c_torque_N,a_normal_force_N_per_m,a_lateral_force_N_per_m,"
    "a_torque_N,dem_a_normal_force_N_per_m,dem_a_lateral_force_N_per_m,dem_a_torque_N";
const char* kThirdKernelColumns =
    ",kernel_c_normal_force_N_per_m,kernel_c_lateral_force_N_per_m,kernel_c_torque_N,"
    "kernel_a_normal_force_N_per_m,kernel_a_lateral_force_N_per_m,kernel_a_torque_N";

std::string pair_values(const PairPoint& p) {
  const auto& r = p.result;
  std::string line = fmt::format("{},{},{},{},{},{},{},{},{},{}", r.on_b.fy_n_per_m,
                                 r.on_b.fx_n_per_m, r.on_b.torque_n, r.error_estimate,
                                 p.dem.fy_n_per_m, p.dem.fx_n_per_m, p.dem.torque_n,
                                 r.converged ? "true" : "false", r.levels, r.nodes);
  if (p.ends) {
    line += fmt::format(",{},{},{}", p.kernel.fy_n_per_m, p.kernel.fx_n_per_m, p.kernel.torque_n);
  }
  if (!p.more.empty()) {
    auto three = [](const auto& f) {
      return fmt::format(",{},{},{}", f.fy_n_per_m, f.fx_n_per_m, f.torque_n);
    };
    line += three(r.on[2]) + three(p.dem_all[2]) + three(r.on[0]) + three(p.dem_all[0]);
    if (p.ends) line += three(p.kernel_all[2]) + three(p.kernel_all[0]);
  }
  return line;
}

void print_pair(const std::string& format, const PairPoint& p, double seconds) {
  const auto& r = p.result;
  const bool third = !p.more.empty();
  if (format == "csv") {
    fmt::print("{}{}{}{}\n{}\n", kPairColumns, p.ends ? kKernelColumns : "",
               third ? kThirdColumns : "", third && p.ends ? kThirdKernelColumns : "",
               pair_values(p));
    return;
  }
  if (format == "json") {
    fmt::print(
        "{{\"normal_force_N_per_m\": {}, \"lateral_force_N_per_m\": {}, \"torque_N\": {}, "
        "\"error_estimate\": {}, \"mesh_error\": {}, \"contour_error\": {}, \"converged\": {}, "
        "\"dem_normal_force_N_per_m\": {}, \"dem_lateral_force_N_per_m\": {}, "
        "\"dem_torque_N\": {}, \"on_a\": {{\"normal_force_N_per_m\": {}, "
        "\"lateral_force_N_per_m\": {}, \"torque_N\": {}}}, \"levels\": {}, \"nodes\": {}, "
        "\"newton_iterations\": {}, \"seconds\": {}{}}}\n",
        r.on_b.fy_n_per_m, r.on_b.fx_n_per_m, r.on_b.torque_n, r.error_estimate, r.mesh_error,
        r.contour_error, r.converged, p.dem.fy_n_per_m, p.dem.fx_n_per_m, p.dem.torque_n,
        r.on_a.fy_n_per_m, r.on_a.fx_n_per_m, r.on_a.torque_n, r.levels, r.nodes,
        r.newton_iterations, seconds,
        third ? fmt::format(", \"on_c\": {{\"normal_force_N_per_m\": {}, "
                            "\"lateral_force_N_per_m\": {}, \"torque_N\": {}}}, \"dem_on_c\": "
                            "{{\"normal_force_N_per_m\": {}, \"lateral_force_N_per_m\": {}, "
                            "\"torque_N\": {}}}",
                            r.on[2].fy_n_per_m, r.on[2].fx_n_per_m, r.on[2].torque_n,
                            p.dem_all[2].fy_n_per_m, p.dem_all[2].fx_n_per_m,
                            p.dem_all[2].torque_n)
              : std::string());
    return;
  }
  const auto& g = p.geometry;
  const double debye = p.fluid.debye_length_m();
  fmt::print("fluid               {}\n", describe_fluid(p.fluid));
  fmt::print("surface             {}\n", p.surface.describe());
  fmt::print("Debye length        {:.6g} nm\n", debye * 1e9);
  fmt::print(
      "platelets           length {:.6g} nm ({:.4g} Debye lengths), thickness {:.6g} nm; B at "
      "({:.6g}, {:.6g}) nm, turned {:.6g} deg\n",
      g.length_m * 1e9, g.length_m / debye, g.thickness_m * 1e9, g.offset_m * 1e9,
      g.center_distance_m * 1e9, g.angle_rad * 180.0 / constants::pi);
  auto ratio = [](double dem, double pb) {
    return pb != 0.0 ? fmt::format("{:>10.4f}", dem / pb) : fmt::format("{:>10}", "-");
  };
  fmt::print("on platelet B       {:>16} {:>16} {:>10}\n", "2D PB", "DEM model", "DEM/PB");
  fmt::print("normal force (y)    {:>16.6e} {:>16.6e} {}  N/m\n", r.on_b.fy_n_per_m,
             p.dem.fy_n_per_m, ratio(p.dem.fy_n_per_m, r.on_b.fy_n_per_m));
  fmt::print("lateral force (x)   {:>16.6e} {:>16.6e} {}  N/m\n", r.on_b.fx_n_per_m,
             p.dem.fx_n_per_m, ratio(p.dem.fx_n_per_m, r.on_b.fx_n_per_m));
  fmt::print("torque              {:>16.6e} {:>16.6e} {}  N (anticlockwise, about B's centre)\n",
             r.on_b.torque_n, p.dem.torque_n, ratio(p.dem.torque_n, r.on_b.torque_n));
  if (p.ends) {
    fmt::print("kernel model        Fy {:.6e} ({}), Fx {:.6e} ({}) N/m, torque {:.6e} N ({}); "
               "(its / 2D PB)\n",
               p.kernel.fy_n_per_m, ratio(p.kernel.fy_n_per_m, r.on_b.fy_n_per_m),
               p.kernel.fx_n_per_m, ratio(p.kernel.fx_n_per_m, r.on_b.fx_n_per_m),
               p.kernel.torque_n, ratio(p.kernel.torque_n, r.on_b.torque_n));
  }
  fmt::print("on platelet A       fx {:.6e}  fy {:.6e} N/m, torque {:.6e} N (2D PB)\n",
             r.on_a.fx_n_per_m, r.on_a.fy_n_per_m, r.on_a.torque_n);
  if (third) {
    const auto& c = p.more[0];
    fmt::print("platelet C          at ({:.6g}, {:.6g}) nm, turned {:.6g} deg\n", c.x_m * 1e9,
               c.y_m * 1e9, c.angle_rad * 180.0 / constants::pi);
    fmt::print("{:<10}{:<11}{:>14}{:>14}{:>14}  (N/m, N/m, N; torque about its centre)\n",
               "platelet", "model", "Fx", "Fy", "torque");
    double sum[3] = {0.0, 0.0, 0.0};
    for (int k = 0; k < 3; ++k) {
      const char name[2] = {static_cast<char>('A' + k), 0};
      const auto& f = r.on[k];
      sum[0] += f.fx_n_per_m;
      sum[1] += f.fy_n_per_m;
      fmt::print("{:<10}{:<11}{:>14.5e}{:>14.5e}{:>14.5e}\n", name, "2D PB", f.fx_n_per_m,
                 f.fy_n_per_m, f.torque_n);
      const auto& d = p.dem_all[k];
      fmt::print("{:<10}{:<11}{:>14.5e}{:>14.5e}{:>14.5e}\n", "", "local gap", d.fx_n_per_m,
                 d.fy_n_per_m, d.torque_n);
      if (p.ends) {
        const auto& q = p.kernel_all[k];
        fmt::print("{:<10}{:<11}{:>14.5e}{:>14.5e}{:>14.5e}\n", "", "kernel", q.fx_n_per_m,
                   q.fy_n_per_m, q.torque_n);
      }
    }
    fmt::print("2D PB sum of forces  Fx {:.3e}, Fy {:.3e} N/m (zero for an isolated assembly)\n",
               sum[0], sum[1]);
  }
  fmt::print("error estimate      {:.3g} % (mesh {:.3g} %, contours {:.3g} %){}\n",
             100 * r.error_estimate, 100 * r.mesh_error, 100 * r.contour_error,
             r.converged ? "" : "  NOT within the tolerance: raise --max-levels");
  fmt::print("solve               {} levels, finest {} nodes, {} Newton iterations, {:.3g} s\n",
             r.levels, r.nodes, r.newton_iterations, seconds);
}

void run_pair_batch(const std::string& input, const std::string& output,
                    const pb::PairSolveOptions& options, bool kernel_model, bool models_only) {
  const auto table = io::read_csv(input);
  check_batch(table, output,
              with_fluid_columns({"length_nm", "thickness_nm", "offset_nm",
                                  "center_distance_nm", "angle_deg"}),
              std::string(kPairColumns) + kKernelColumns);
  const FluidColumns columns(table);
  const int c_len = table.column("length_nm"), c_t = table.column("thickness_nm"),
            c_off = table.column("offset_nm"), c_cd = table.column("center_distance_nm"),
            c_ang = table.column("angle_deg");
  std::vector<PairPoint> points;
  for (const auto& row : table.rows) {
    PairPoint p;
    std::tie(p.fluid, p.surface) = read_fluid_row(table, row, columns);
    p.geometry.length_m = table.number(row, c_len) * 1e-9;
    p.geometry.thickness_m = table.number(row, c_t) * 1e-9;
    p.geometry.offset_m = table.number(row, c_off) * 1e-9;
    p.geometry.center_distance_m = table.number(row, c_cd) * 1e-9;
    p.geometry.angle_rad = table.number(row, c_ang) * constants::pi / 180.0;
    try {
      const pb::FinitePairProblem check(p.fluid, p.surface, p.geometry);
    } catch (const InputError& e) {
      table.fail(row, c_cd, e.what());
    }
    points.push_back(std::move(p));
  }
  if (kernel_model) calibrate_pair_points(points);
  for_rows(points.size(), [&](size_t i) {
    try {
      solve_pair_point(points[i], options, models_only);
    } catch (const SolverError& e) {
      throw SolverError(fmt::format("{}:{}: {}", input, table.rows[i].line, e.what()));
    }
  });
  io::AtomicFile out(output);
  auto& os = out.stream();
  for (const auto& h : table.header) os << io::csv_field(h) << ',';
  os << kPairColumns << (kernel_model ? kKernelColumns : "") << '\n';
  for (size_t i = 0; i < points.size(); ++i) {
    for (const auto& f : table.rows[i].fields) os << io::csv_field(f) << ',';
    os << pair_values(points[i]) << '\n';
  }
  out.commit();
  fmt::print("claydem pb pair: {} pair{} from {} written to {}\n", points.size(),
             points.size() == 1 ? "" : "s", input, output);
}

void add_pair_command(CLI::App* pb) {
  auto* pair = pb->add_subcommand(
      "pair", "2D Poisson-Boltzmann: force and torque between two finite platelets");
  auto args = std::make_shared<FluidArgs>();
  args->add_to(pair);
  auto geometry = std::make_shared<std::array<double, 5>>(std::array<double, 5>{0, 1.0, 0, 0, 0});
  auto* len = pair->add_option("--length-nm", (*geometry)[0], "platelet length, nm");
  pair->add_option("--thickness-nm", (*geometry)[1], "platelet thickness, nm")->capture_default_str();
  pair->add_option("--offset-nm", (*geometry)[2], "x of B's centre (A is at the origin, along x), nm")
      ->capture_default_str();
  auto* cd = pair->add_option("--center-distance-nm", (*geometry)[3], "y of B's centre, nm");
  pair->add_option("--angle-deg", (*geometry)[4], "B turned anticlockwise about its centre, degrees")
      ->capture_default_str();
  auto options = std::make_shared<pb::PairSolveOptions>();
  pair->add_option("--tolerance", options->tolerance,
                   "relative error estimate to reach (mesh refinement and contours), 1e-4..0.5")
      ->check(CLI::Range(1e-4, 0.5))
      ->capture_default_str();
  pair->add_option("--max-levels", options->max_levels,
                   "meshes to try, each sqrt(2) finer than the last, 2..10")
      ->check(CLI::Range(2, 10))
      ->capture_default_str();
  auto kernel_model = std::make_shared<bool>(false);
  pair->add_flag("--kernel-model", *kernel_model,
                 "also the pair-kernel model's forces (kernel_* columns), its end terms "
                 "calibrated first on 2D solves of stacked pairs (docs/validation.md)");
  auto models_only = std::make_shared<bool>(false);
  auto* models_flag = pair->add_flag(
      "--models-only", *models_only,
      "with --input: the DEM's models alone, no 2D solve (its columns are nan), to score a model "
      "on a map already solved");
  auto third = std::make_shared<std::vector<double>>();
  auto* third_opt =
      pair->add_option("--third", *third,
                       "X_NM,Y_NM,ANGLE_DEG: a third platelet C beside the pair, its centre and "
                       "angle in A's frame as B's; the 2D solve and the models include it, and "
                       "the forces on A, B and C are reported")
          ->expected(3)
          ->delimiter(',');
  auto format = std::make_shared<std::string>("text");
  auto* fmt_opt = pair->add_option("--format", *format, "output format for one pair")
                      ->check(CLI::IsMember({"text", "json", "csv"}))
                      ->capture_default_str();
  auto input = std::make_shared<std::string>(), output = std::make_shared<std::string>();
  auto* in = pair->add_option("--input", *input, "CSV of pairs (docs/pb.md, \"Finite platelets\")");
  auto* out = pair->add_option("--output", *output, "CSV to write the results of --input to");
  len->excludes(in);
  cd->excludes(in);
  pair->callback([=] {
    if (!input->empty()) {
      if (fmt_opt->count()) throw InputError("--format applies to one pair; --input writes CSV to --output");
      if (const std::string flag = args->given(); !flag.empty())
        throw InputError(fmt::format("{}: with --input the fluid and the surface come from the file's columns; leave the flag out", flag));
      for (const char* f : {"--thickness-nm", "--offset-nm", "--angle-deg"})
        if (pair->get_option(f)->count())
          throw InputError(fmt::format("{}: with --input the geometry comes from the file's columns; leave the flag out", f));
      if (third_opt->count()) throw InputError("--third applies to one configuration, not to --input");
      if (output->empty()) throw InputError("--input needs --output FILE");
      run_pair_batch(*input, *output, *options, *kernel_model, *models_only);
      return;
    }
    if (models_flag->count()) throw InputError("--models-only applies to --input FILE.csv");
    if (out->count()) throw InputError("--output writes the results of --input FILE.csv; for one pair use --format csv");
    if (!len->count() || !cd->count())
      throw InputError("give --length-nm and --center-distance-nm for one pair, or --input FILE.csv");
    PairPoint p;
    p.fluid = args->fluid();
    p.surface = args->surface();
    const auto& g = *geometry;
    p.geometry = {g[0] * 1e-9, g[1] * 1e-9, g[2] * 1e-9, g[3] * 1e-9, g[4] * constants::pi / 180.0};
    if (!third->empty()) {
      p.more.push_back({(*third)[0] * 1e-9, (*third)[1] * 1e-9, (*third)[2] * constants::pi / 180.0});
    }
    const auto start = std::chrono::steady_clock::now();
    if (*kernel_model) {
      std::vector<PairPoint> one{p};
      calibrate_pair_points(one);
      p.ends = one[0].ends;
    }
    solve_pair_point(p, *options);
    print_pair(*format, p, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  });
}

}  // namespace

void add_pb_command(CLI::App& app) {
  auto* pb = app.add_subcommand("pb", "Poisson-Boltzmann: pressure between two parallel plates");
  auto args = std::make_shared<FluidArgs>();
  args->add_to(pb);
  auto half_gap_nm = std::make_shared<double>(0.0);
  auto format = std::make_shared<std::string>("text");
  auto input = std::make_shared<std::string>();
  auto output = std::make_shared<std::string>();
  auto solver = std::make_shared<std::string>("cvode");
  auto dimensionless = std::make_shared<bool>(false);
  auto* h = pb->add_option("--half-spacing-nm,--half-gap-nm", *half_gap_nm,
                           "half of the distance between the plate surfaces, nm");
  auto pressure_pa = std::make_shared<double>(0.0);
  auto* pr = pb->add_option("--pressure-pa", *pressure_pa,
                            "find the half-spacing at which the pressure is this (Pa)");
  pr->excludes(h);
  auto* fmt_opt = pb->add_option("--format", *format, "output format for one point")
                      ->check(CLI::IsMember({"text", "json", "csv"}))
                      ->capture_default_str();
  auto* in = pb->add_option("--input", *input, "CSV of points (see docs/pb.md)");
  auto* out = pb->add_option("--output", *output, "CSV to write the results of --input to");
  pb->add_flag("--dimensionless", *dimensionless,
               "symmetric z:z grid: columns z,kd (constant potential) or s,kd (constant charge)");
  auto* solver_opt =
      pb->add_option("--solver", *solver, "for --dimensionless: cvode (SUNDIALS) or elliptic (GSL)")
          ->check(CLI::IsMember({"cvode", "elliptic"}))
          ->capture_default_str();
  h->excludes(in);
  auto vdw = std::make_shared<pb::VanDerWaals>();
  auto thickness_nm = std::make_shared<double>(0.0);
  auto* hamaker_opt = pb->add_option(
      "--hamaker-j", vdw->hamaker_j,
      "Hamaker constant A_H, J: adds the van der Waals pressure between slabs (docs/pb.md)");
  auto* thickness_opt = pb->add_option("--thickness-nm", *thickness_nm,
                                       "platelet (slab) thickness for van der Waals, nm");
  hamaker_opt->excludes(in);
  thickness_opt->excludes(in);
  pb->callback([=] {
    if (!pb->get_subcommands().empty()) return;
    // A flag that would do nothing is refused, not ignored.
    if (solver_opt->count() && !*dimensionless) {
      throw InputError("--solver applies to --dimensionless grids only");
    }
    if (fmt_opt->count() && !input->empty()) {
      throw InputError("--format applies to one point; --input writes CSV to --output");
    }
    if (const std::string flag = args->given(); !flag.empty() && !input->empty()) {
      throw InputError(fmt::format(
          "{}: with --input the fluid and the surface come from the file's columns{}; leave "
          "the flag out",
          flag, *dimensionless ? " (z, kd or s)" : " (docs/pb.md)"));
    }
    if (out->count() && input->empty()) {
      throw InputError(
          "--output writes the results of --input FILE.csv; for one point use --format csv "
          "(or json) and redirect the standard output");
    }
    if (!input->empty()) {
      if (output->empty()) throw InputError("--input needs --output FILE");
      if (*dimensionless) {
        run_dimensionless(*input, *output, *solver);
      } else {
        run_batch(*input, *output);
      }
      return;
    }
    if (*dimensionless) throw InputError("--dimensionless needs --input GRID.csv --output FILE");
    if (!h->count() && !pr->count()) {
      throw InputError("give --half-spacing-nm or --pressure-pa for one point, or --input FILE.csv");
    }
    const auto fluid = args->fluid();
    const auto surface = args->surface();
    if (hamaker_opt->count() != thickness_opt->count()) {
      throw InputError(hamaker_opt->count() ? "--hamaker-j needs --thickness-nm (the slabs' thickness)"
                                            : "--thickness-nm applies with --hamaker-j only");
    }
    vdw->thickness_m = *thickness_nm * 1e-9;
    pb::validate(*vdw);
    pb::PlatePairSolver s(fluid, surface);
    double half_gap_m = *half_gap_nm * 1e-9;
    if (pr->count()) {
      if (vdw->present()) {
        throw InputError(
            "--pressure-pa finds the half-spacing of the double layer's pressure alone (with "
            "attraction the total need not be monotonic); leave --hamaker-j out");
      }
      if (!(*pressure_pa > 0.0)) throw InputError("--pressure-pa must be positive");
      const pb::ExactPressureLaw law(fluid, surface);
      half_gap_m = pb::half_gap_for_pressure(law, *pressure_pa, law.min_half_gap_m(),
                                             law.max_half_gap_m());
    }
    print_point(*format, fluid, surface, *vdw, s.solve(half_gap_m));
  });

  auto* profile = pb->add_subcommand("profile", "potential and ion concentrations across the gap");
  auto pargs = std::make_shared<FluidArgs>();
  pargs->add_to(profile);
  auto p_h = std::make_shared<double>(0.0);
  auto p_points = std::make_shared<int>(101);
  auto p_out = std::make_shared<std::string>();
  profile->add_option("--half-spacing-nm,--half-gap-nm", *p_h, "half-spacing, nm")->required();
  profile
      ->add_option("--points", *p_points,
                   "samples across the gap, 3..100001 (odd, so the midplane is one; an even "
                   "count gets one more)")
      ->check(CLI::Range(3, 100001))
      ->capture_default_str();
  profile->add_option("--output", *p_out, "CSV file (standard output when absent)");
  profile->callback([=] { run_profile(*pargs, *p_h, *p_points, *p_out); });

  add_pair_command(pb);

  auto* fit = pb->add_subcommand("check-fit", "check a u-Kd law against the exact z:z solution");
  auto f_fit = std::make_shared<std::string>();
  auto f_z = std::make_shared<std::string>("4:16");
  auto f_kd = std::make_shared<std::string>("0.05:10");
  auto f_nz = std::make_shared<int>(13), f_nkd = std::make_shared<int>(60);
  auto f_out = std::make_shared<std::string>("check_fit.csv");
  auto f_plot = std::make_shared<std::string>("check_fit.png");
  fit->add_option("--fit", *f_fit,
                  "weak-overlap, strong-overlap, or a formula: 'u = EXPR' / 'log10u = EXPR' "
                  "[for kd in [a, b]]; pieces joined by ';'; variables kd, z, log10kd")
      ->required();
  fit->add_option("--z", *f_z, "surface potential range a:b (dimensionless, z-folded)")
      ->capture_default_str();
  fit->add_option("--kd", *f_kd, "Kd range a:b (log-spaced)")->capture_default_str();
  fit->add_option("--nz", *f_nz, "number of z values")->capture_default_str();
  fit->add_option("--nkd", *f_nkd, "number of Kd values")->capture_default_str();
  fit->add_option("--output", *f_out, "CSV of every grid point")->capture_default_str();
  fit->add_option("--plot", *f_plot, "PNG plot ('' for none)")->capture_default_str();
  auto f_kdelta = std::make_shared<double>(0.0), f_ratio = std::make_shared<double>(1.0);
  auto* kdelta_opt = fit->add_option("--stern-kdelta", *f_kdelta,
                                     "check against the exact solution with a Stern layer of this "
                                     "thickness in Debye lengths, K delta (docs/pb.md, 5a)");
  fit->add_option("--stern-eps-ratio", *f_ratio, "with --stern-kdelta: eps_r / eps_S")
      ->needs(kdelta_opt)
      ->capture_default_str();
  fit->callback([=] {
    run_check_fit(*f_fit, *f_z, *f_kd, *f_nz, *f_nkd, *f_out, *f_plot, *f_kdelta, *f_ratio);
  });
}

}  // namespace claydem::app
