#include "case/runner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <optional>
#include <system_error>
#include <thread>

#include "case/model.hpp"
#include "case/progress.hpp"
#include "case/ranks.hpp"
#include "case/report.hpp"
#include "case/result_folder.hpp"
#include "case/results.hpp"
#include "case/variant.hpp"
#include "core/error.hpp"

namespace claydem::cases {
namespace fs = std::filesystem;

namespace {

// The progress of the run (finished or not) in dir, if it is one of this variant of this very
// case (or of it under another step budget, which a restart accepts too).
std::optional<Progress> run_of_this_case(const CaseSpec& v, const std::string& dir) {
  const std::string prog = dir + "/checkpoint/progress.bin";
  if (!fs::exists(prog)) return std::nullopt;
  Progress pr = load_progress(prog);
  if (!restartable(pr, v)) return std::nullopt;
  return pr;
}

// Every variant its own result folder: values that differ only in characters a folder name
// does not keep would otherwise share one.
void check_distinct_folders(const std::vector<CaseSpec>& variants) {
  for (size_t k = 0; k < variants.size(); ++k) {
    for (size_t j = 0; j < k; ++j) {
      if (variant_dir("", variants[j]) == variant_dir("", variants[k])) {
        throw InputError(fmt::format(
            "{}: the variants {} and {} would share the result folder {}; make their values "
            "differ in more than the characters / : + , ' \" and space",
            variants[k].file, variants[j].variant, variants[k].variant,
            fs::path(variant_dir("", variants[k])).filename().string()));
      }
    }
  }
}

// A variant's label (key=value parts joined by "," as in CaseSpec::variant, or by "__" as in
// its folder name) with every number in its shortest exact form, as the reader names them: so
// --variant concentration_mol_per_l=1e-2 finds the variant named ...=0.01.
std::string normalized_label(const std::string& label) {
  std::string out, part;
  auto flush = [&] {
    const size_t eq = part.find('=');
    if (eq != std::string::npos && eq + 1 < part.size()) {
      const char* value = part.c_str() + eq + 1;
      char* stop = nullptr;
      const double d = std::strtod(value, &stop);
      if (*stop == '\0' && std::isfinite(d)) part = part.substr(0, eq + 1) + fmt::format("{}", d);
    }
    out += part;
    part.clear();
  };
  for (size_t k = 0; k < label.size(); ++k) {
    const bool folder_join = label.compare(k, 2, "__") == 0;
    if (label[k] == ',' || folder_join) {
      flush();
      out += ',';
      if (folder_join) ++k;
    } else {
      part += label[k];
    }
  }
  flush();
  return out;
}


// A case's run: the variants chosen, the result folder prepared, the variants run in parallel
// (as many at once as there are threads, each on its share), the exit status, and a sweep's
// combined outputs. Every check that can refuse the run comes before anything is written.
class CaseRun {
 public:
  CaseRun(const std::vector<CaseSpec>& variants, const RunOptions& o)
      : variants_(variants),
        o_(o),
        first_(variants.front()),
        out_(o.out_dir.empty() ? first_.directory + "/results" : o.out_dir),
        n_(variants.size()) {}

  int run() {
    checks_on_every_rank();
    choose_threads();
    request_stop_on_signals();
    prepare_folder_on_rank0();
    Ranks::start_heartbeat(heartbeat_dir());
    run_variants();
    restore_signals();
    if (const std::string lost = Ranks::lost_peer(); !lost.empty()) {
      // No collective can finish without the lost rank: this rank's variants are saved (each
      // stopped at its checkpoint); the job ends here, and --restart goes on.
      exit_status();
      fmt::print(stderr, "claydem: {}; this rank ({}) stopped with its checkpoints; continue "
                 "with: {}\n", lost, Ranks::describe(), restart_command());
      Ranks::abandon(130);
    }
    Ranks::stop_heartbeat();
    // Under MPI: every rank's status, once all have finished; rank 0 writes the sweep's outputs.
    const int status = Ranks::max_over_ranks(exit_status());
    if (Ranks::rank() != 0) return status;
    std::error_code ec;
    fs::remove_all(heartbeat_dir(), ec);
    if (n_ > 1) write_sweep();
    if (status == 130 || status == 143) {
      fmt::print(stderr, "claydem: {}; continue with: {}\n",
                 status == 143 ? "stopped by SIGTERM" : "interrupted", restart_command());
    }
    return status;
  }

 private:
  std::string dir(size_t k) const { return variant_dir(out_, variants_[k]); }
  // The ranks' heartbeat files under MPI (Ranks::start_heartbeat).
  std::string heartbeat_dir() const { return out_ + "/.claydem-ranks"; }
  std::string progress_file(size_t k) const { return dir(k) + "/checkpoint/progress.bin"; }
  bool unfinished(size_t k, const Progress& pr) const {
    return pr.next_stage < static_cast<int>(variants_[k].stages_pa.size());
  }

  // Everything that can refuse the run, before anything is written. Under MPI every rank
  // checks, and all have checked before rank 0 writes (a rank still checking would otherwise
  // find the first variants' checkpoints as an unfinished run); a rank's error stops them all.
  void checks_on_every_rank() {
    std::string error;
    try {
      for (const auto& v : variants_) models_.push_back(build_model(v));
      select_variants();
      check_distinct_folders(variants_);
      // Every chosen variant's sample too: a case whose cell or placement cannot be made (too
      // few platelets for the double layer's reach, say) is bad input, found by `validate` and
      // here alike.
      for (size_t k = 0; k < n_; ++k) {
        if (selected_[k]) build_world(variants_[k], models_[k], 1, false);
      }
      default_folder_ = o_.out_dir.empty() || fs::weakly_canonical(fs::absolute(out_)) ==
                                                  fs::weakly_canonical(fs::absolute(
                                                      first_.directory + "/results"));
      check_result_folder(out_, first_.file, default_folder_);
      check_checkpoints();
    } catch (const InputError& e) {
      if (!Ranks::distributed()) throw;
      error = e.what();
      if (Ranks::rank() != 0) {
        fmt::print(stderr, "claydem: error ({}): {}\n", Ranks::describe(), error);
      }
    }
    if (Ranks::max_over_ranks(error.empty() ? 0 : 1) != 0) {
      throw InputError(error.empty() ? "another rank found the case or its folder bad (its "
                                       "message is above)"
                                     : error);
    }
  }

  // --variant: which variants run (a name is a variant folder's or a variant's label).
  void select_variants() {
    selected_.assign(n_, o_.variants.empty());
    for (const auto& name : o_.variants) {
      std::string names;
      bool found = false;
      for (size_t k = 0; k < n_; ++k) {
        const std::string folder = fs::path(dir(k)).filename().string();
        const std::string& label = variants_[k].variant;
        if (!label.empty() && (name == folder || name == label ||
                               normalized_label(name) == normalized_label(label))) {
          selected_[k] = found = true;
        }
        names += (k ? ", " : "") + folder;
      }
      if (!found) {
        throw InputError(
            n_ > 1 ? fmt::format("--variant {}: {} has no such variant; its variants are {}",
                                 name, first_.file, names)
                   : fmt::format("--variant {}: {} is not a sweep (it has one variant)", name,
                                 first_.file));
      }
    }
  }

  // Which chosen variants have begun (hold a checkpoint). A restart goes on with the case its
  // checkpoints were written for, and needs at least one; a plain run does not replace an
  // unfinished one.
  void check_checkpoints() {
    begun_.assign(n_, 0);
    std::string first_missing;
    for (size_t k = 0; k < n_; ++k) {
      if (!selected_[k]) continue;
      begun_[k] = fs::exists(progress_file(k));
      if (!begun_[k]) {
        if (first_missing.empty()) first_missing = dir(k) + "/checkpoint";
        continue;
      }
      if (o_.restart && !restartable(load_progress(progress_file(k)), variants_[k])) {
        throw InputError(fmt::format(
            "{}: the case changed since the checkpoint in {} (a restart allows another "
            "numerics.max_steps_per_stage, comments and layout, nothing else); run without "
            "--restart (and with --fresh) to start over",
            variants_[k].file, dir(k)));
      }
      if (!o_.restart && !o_.fresh && unfinished(k, load_progress(progress_file(k)))) {
        throw InputError(fmt::format(
            "{} holds an unfinished run; continue it with --restart, or start over with --fresh",
            dir(k)));
      }
    }
    if (o_.restart && std::none_of(begun_.begin(), begun_.end(), [](char b) { return b != 0; })) {
      throw InputError(fmt::format("--restart: no checkpoint in {}", first_missing));
    }
  }

  // One process: as many variants at once as there are threads, each on its share. Under MPI
  // each rank runs one variant at a time, on its share of the node's cores.
  void choose_threads() {
    const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
    threads_ = o_.threads > 0                ? o_.threads
               : first_.numerics.threads > 0 ? first_.numerics.threads
               : Ranks::distributed()        ? Ranks::threads_per_rank(cores)
                                             : cores;
    const int chosen = static_cast<int>(std::count(selected_.begin(), selected_.end(), 1));
    workers_ = Ranks::distributed() ? 1 : std::min<int>(threads_, chosen);
    each_ = std::max(1, threads_ / workers_);
  }

  // The folder is rank 0's to prepare (and to lock); its error, if any, is every rank's.
  void prepare_folder_on_rank0() {
    std::string error;
    if (Ranks::rank() == 0) {
      try {
        prepare_folder();
      } catch (const InputError& e) {
        error = e.what();
      }
    }
    error = Ranks::from_rank0(error);
    if (!error.empty()) throw InputError(error);
  }

  // The folder made and locked (one claydem at a time in it), its manifest written. A new run
  // replaces the variant folders an earlier run of this case made (the manifest lists them), so
  // no stale variant of an earlier sweep is left beside the new ones; with --variant only the
  // chosen ones start over.
  void prepare_folder() {
    if (std::error_code ec; !fs::create_directories(out_, ec) && ec) {
      throw InputError(fmt::format("{}: cannot create the result folder ({}); {}", out_,
                                   ec.message(),
                                   o_.out_dir.empty() ? "give a writable one with --out"
                                                      : "--out must name a writable folder"));
    }
    lock_.emplace(out_);
    fs::remove_all(heartbeat_dir());  // a killed job's heartbeats
    ResultManifest manifest{fs::weakly_canonical(fs::absolute(first_.file)).string(),
                            owned_folders(out_, default_folder_)};
    if (!o_.restart && o_.variants.empty()) {
      for (const auto& name : manifest.folders) fs::remove_all(out_ + "/" + name);
      manifest.folders.clear();
      fs::remove_all(out_ + "/checkpoint");
      fs::remove(out_ + "/run.log");
    } else if (!o_.restart) {
      for (size_t k = 0; k < n_; ++k) {
        if (selected_[k]) fs::remove_all(dir(k));
      }
    }
    for (size_t k = 0; k < n_; ++k) {
      const std::string name = fs::path(dir(k)).filename().string();
      if (!variants_[k].variant.empty() && std::find(manifest.folders.begin(),
                                                     manifest.folders.end(),
                                                     name) == manifest.folders.end()) {
        manifest.folders.push_back(name);
      }
    }
    write_manifest(out_, manifest);
  }

  // Variant k, unless it is finished (a restart of a run killed after its last checkpoint but
  // before its tables and report redoes those).
  void run_one(size_t k, std::mutex& print_mutex) {
    if (stop_requested()) {
      outcomes_[k] = Outcome::interrupted;
      return;
    }
    const bool resume = o_.restart && begun_[k] && unfinished(k, load_progress(progress_file(k)));
    if (o_.restart && begun_[k] && !resume && !outputs_behind(dir(k))) return;
    try {
      // Under MPI only rank 0 holds the folder's lock: each variant is locked by the rank that
      // runs it, so a restarted job cannot run one that a rank of the killed job is still
      // writing (it exits 2, "another claydem (pid N) is running in DIR").
      std::optional<ResultFolderLock> variant_lock;
      if (Ranks::distributed() && dir(k) != out_) {
        fs::create_directories(dir(k));
        variant_lock.emplace(dir(k));
      }
      outcomes_[k] = run_variant({variants_[k], models_[k], dir(k), each_,
                                  o_.restart && begun_[k] != 0, o_.quiet, print_mutex,
                                  Ranks::describe(), restart_command()});
    } catch (const InputError& e) {
      errors_[k] = e.what();
      outcomes_[k] = Outcome::bad_input;
    } catch (const std::exception& e) {
      errors_[k] = e.what();
      outcomes_[k] = Outcome::diverged;
    }
  }

  void run_variants() {
    outcomes_.assign(n_, Outcome::done);
    errors_.assign(n_, "");
    std::mutex print_mutex;
    if (Ranks::distributed()) {  // rank 0 hands out the variants as ranks become free
      Ranks::share(static_cast<long>(n_), [&](long k) {
        if (selected_[k]) run_one(static_cast<size_t>(k), print_mutex);
      });
      return;
    }
    std::atomic<size_t> next{0};
    auto work = [&] {
      for (size_t k; (k = next++) < n_;) {
        if (selected_[k]) run_one(k, print_mutex);
      }
    };
    std::vector<std::thread> pool;
    for (int k = 1; k < workers_; ++k) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
  }

  // 0 done, 2 bad input, 3 diverged, 130 / 143 interrupted (SIGINT / SIGTERM); each failure
  // said on the terminal, also with -q (run.log has the diagnostic and the advice).
  int exit_status() const {
    int status = 0;
    for (size_t k = 0; k < n_; ++k) {
      const std::string label = variants_[k].variant.empty() ? "" : "[" + variants_[k].variant + "] ";
      if (!errors_[k].empty()) {
        fmt::print(stderr, "claydem: {}{}{}\n",
                   outcomes_[k] == Outcome::bad_input ? "error: " : "", label, errors_[k]);
        status = std::max(status, 2);
      }
      if (outcomes_[k] == Outcome::diverged) {
        status = std::max(status, 3);
        if (errors_[k].empty()) {
          fmt::print(stderr, "claydem: {}the run diverged and was stopped; {}/run.log says why\n",
                     label, dir(k));
        }
      }
    }
    for (auto oc : outcomes_) {
      if (oc == Outcome::interrupted) status = stop_signal() == SIGTERM ? 143 : 130;
    }
    return status;
  }

  // The command that continues this run (the same folder; under MPI, the same ranks).
  std::string restart_command() const {
    return fmt::format("{}claydem run {} --restart{}",
                       Ranks::distributed() ? fmt::format("mpirun -n {} ", Ranks::size()) : "",
                       first_.directory, o_.out_dir.empty() ? "" : " --out " + o_.out_dir);
  }

  // The sweep's combined table, plot and report, of every variant whose folder holds a run of
  // this case (all of them, but for those that --variant left out and that never ran).
  void write_sweep() const {
    std::vector<std::string> names;
    std::vector<std::optional<Progress>> runs;
    for (size_t k = 0; k < n_; ++k) {
      names.push_back(fs::path(dir(k)).filename().string());
      runs.push_back(run_of_this_case(variants_[k], dir(k)));
    }
    write_sweep_outputs(out_, variants_, models_, names, runs);
  }

  const std::vector<CaseSpec>& variants_;
  const RunOptions& o_;
  const CaseSpec& first_;
  const std::string out_;
  const size_t n_;
  std::vector<Model> models_;
  std::vector<char> selected_, begun_;
  bool default_folder_ = false;
  int threads_ = 1, workers_ = 1, each_ = 1;
  std::optional<ResultFolderLock> lock_;
  std::vector<Outcome> outcomes_;
  std::vector<std::string> errors_;
};

}  // namespace

int run_case(const std::vector<CaseSpec>& variants, const RunOptions& o) {
  return CaseRun(variants, o).run();
}

std::string theory_csv(const std::vector<CaseSpec>& variants) {
  std::string t;
  for (const auto& v : variants) {
    const Model m = build_model(v);
    std::string part = theory_text(m, false);
    if (variants.size() > 1) {
      // A variant column in front of every row.
      std::string out;
      size_t pos = 0;
      bool header = true;
      while (pos < part.size()) {
        const size_t end = part.find('\n', pos);
        const std::string line = part.substr(pos, end - pos);
        if (header) {
          if (t.empty()) out += "variant," + line + "\n";
        } else {
          out += csv_field(v.variant) + "," + line + "\n";
        }
        header = false;
        pos = end + 1;
      }
      part = out;
    } else if (!t.empty()) {
      part = part.substr(part.find('\n') + 1);
    }
    t += part;
  }
  return t;
}

namespace {
// From the map of the DEM pair force against the 2D PB (docs/validation.md, "The DEM pair
// force against the 2D PB solve", scripts/pair_map.py): the length, in Debye lengths, from which
// on the normal force of every stacked pair measured is within 5 % of the 2D PB's, in all three
// fluids (1 mM and 100 mM NaCl, 1 mM CaCl2) at half-gaps of 0.1-3 Debye lengths: at 20 and 30
// (worst 0.958), not at 10 (0.927).
constexpr double kFivePercentLengthDebye = 20.0;

// What makes a variant's platelets short for the map: none (shortest = 0), or its shortest
// platelet, its Debye length and its pair model.
struct ShortPlatelets {
  double shortest_m = 0.0, debye_m = 0.0;
  bool kernel = false;
  bool same_kind(const ShortPlatelets& o) const {
    return debye_m == o.debye_m && kernel == o.kernel;
  }
};

ShortPlatelets short_platelets(const CaseSpec& v, const Model& m, const dem::World& w) {
  if (v.double_layer.law == Law::none) return {};
  const auto& lengths = w.platelets().length_m;
  const double shortest = *std::min_element(lengths.begin(), lengths.end());
  const double debye = m.fluid.debye_length_m();
  if (shortest >= kFivePercentLengthDebye * debye) return {};
  return {shortest, debye, v.double_layer.pair == dem::DoubleLayer::Pair::kernel};
}

std::string short_platelet_text(const ShortPlatelets& s) {
  const std::string lead = fmt::format(
      "platelets as short as {:.3g} nm are {:.2g} Debye lengths ({:.3g} nm) long; below "
      "{:g} Debye lengths ({:.3g} nm here) ",
      s.shortest_m * 1e9, s.shortest_m / s.debye_m, s.debye_m * 1e9, kFivePercentLengthDebye,
      kFivePercentLengthDebye * s.debye_m * 1e9);
  if (s.kernel) {
    // The pair kernel has the 2D PB's signs on the whole map, but not item 4's accuracy: 35
    // of the 312 pairs of 2-20 Debye lengths miss a magnitude target, all but one tilted
    // (docs/validation.md).
    return lead + fmt::format(
                      "the pair kernel's force has the 2D Poisson-Boltzmann signs, but in pairs "
                      "tilted by 30-60 degrees its normal force can be 5-26 % off and its "
                      "lateral force and torque 20-75 % off{} "
                      "(docs/validation.md, \"Other pair energies, and the pair kernel with "
                      "end terms\")",
                      s.shortest_m < 2.0 * s.debye_m
                          ? "; below 2 Debye lengths the map does not score it"
                          : "");
  }
  return lead +
         "the DEM's double-layer force between two platelets is more than 5 % off the 2D "
         "Poisson-Boltzmann force, and in tilted pairs its lateral force and torque can point "
         "the wrong way (docs/validation.md, \"The DEM pair force against the 2D PB solve\")";
}

// One warning per fluid and pair model, in the order first met, naming the variants it is
// for and the shortest platelet among them: a sweep over seeds or rates warns once, not once
// a variant.
void add_grouped_warnings(const std::vector<CaseSpec>& variants,
                          const std::vector<ShortPlatelets>& found,
                          std::vector<std::string>& out) {
  std::vector<bool> done(found.size(), false);
  for (size_t k = 0; k < found.size(); ++k) {
    if (done[k] || found[k].shortest_m == 0.0) continue;
    ShortPlatelets group = found[k];
    size_t with = 0;
    for (size_t j = k; j < found.size(); ++j) {
      if (done[j] || found[j].shortest_m == 0.0 || !found[j].same_kind(found[k])) continue;
      done[j] = true;
      ++with;
      group.shortest_m = std::min(group.shortest_m, found[j].shortest_m);
    }
    const CaseSpec& first = variants[k];
    std::string which;
    if (variants.size() > 1 && with == variants.size()) {
      which = fmt::format(" [all {} variants]", variants.size());
    } else if (with > 1) {
      which = fmt::format(" [{} and {} other variant{}]", first.variant, with - 1,
                          with == 2 ? "" : "s");
    } else if (!first.variant.empty()) {
      which = " [" + first.variant + "]";
    }
    out.push_back(fmt::format("{}{}: {}", first.file, which, short_platelet_text(group)));
  }
}
}  // namespace

std::string describe_case(const std::vector<CaseSpec>& variants,
                          std::vector<std::string>* warnings) {
  check_distinct_folders(variants);
  std::string out;
  std::vector<ShortPlatelets> found;
  for (const auto& v : variants) {
    const Model m = build_model(v);
    auto w = build_world(v, m, 1, false);
    found.push_back(short_platelets(v, m, *w));
    out += fmt::format(
        "{}{}: {} platelets ({}), t = {:.4g} nm, cell {:.4g} x {:.4g} nm, {} stage{} "
        "from {:g} kPa (peak {:g}, last {:g}), law {}, Debye length {:.4g} nm\n",
        v.title, v.variant.empty() ? "" : " [" + v.variant + "]", w->platelets().size(),
        name(v.sample.generation), v.clay.thickness_m * 1e9, w->cell().width_m * 1e9,
        w->cell().height_m * 1e9, v.stages_pa.size(), v.stages_pa.size() == 1 ? "" : "s",
        v.stages_pa.front() / 1e3, *std::max_element(v.stages_pa.begin(), v.stages_pa.end()) / 1e3,
        v.stages_pa.back() / 1e3, m.law_description, m.fluid.debye_length_m() * 1e9);
  }
  if (warnings) add_grouped_warnings(variants, found, *warnings);
  return out;
}

std::string quadrature_report(const std::vector<CaseSpec>& variants, const std::string& out_dir,
                              const std::vector<int>& panels, int reference_panels, int threads) {
  const std::string out = out_dir.empty() ? variants.front().directory + "/results" : out_dir;
  std::string r;
  // Every variant that has a checkpoint (of a sweep, those that ran); none at all is an error.
  std::string missing;
  for (const auto& v : variants) {
    const std::string ckpt = variant_dir(out, v) + "/checkpoint/world.ckpt";
    if (!fs::exists(ckpt)) {
      if (missing.empty()) missing = ckpt;
      continue;
    }
    const Model m = build_model(v);
    auto w = build_world(v, m, threads);
    const Progress pr = load_progress(variant_dir(out, v) + "/checkpoint/progress.bin");
    w->load_checkpoint_bytes(
        bound_world_bytes(variant_dir(out, v), pr.world_size, pr.world_hash, false), ckpt);
    const dem::DoubleLayer* ddl = w->double_layer();
    if (!ddl) throw InputError(fmt::format("{}: the case has no double layer", v.file));
    // The world holds the first stage's cutoff; the checkpoint's stage had its own: the last
    // completed one, or the one it was taken in (an interrupted run).
    const bool inside = pr.resume.steps > 0;
    const int stage = std::clamp(inside ? pr.next_stage : pr.next_stage - 1, 0,
                                 static_cast<int>(v.stages_pa.size()) - 1);
    dem::DoubleLayer d = *ddl;
    d.cutoff_half_gap_m = cutoff_half_gap_m(v, m, v.stages_pa[stage]);
    const int ddl_panels = ddl->panels;
    const auto ddl_quadrature = ddl->quadrature;
    const double sigma = w->stress().yy;
    r += fmt::format(
        "## {}{}\n\nAt the last checkpoint ({}, {} platelets, sigma_yy {:.4g} kPa, cutoff "
        "half-gap {:.4g} nm), against {} panels per face:\n\n| panels | double-layer sigma_yy "
        "error / sigma_yy | force error, rms / (sigma_yy L) | torque error, rms / (sigma_yy L^2) "
        "|\n|---|---|---|---|\n",
        v.title, v.variant.empty() ? "" : " (" + v.variant + ")",
        inside ? fmt::format("stage {}, unfinished, at step {}", stage + 1, pr.resume.steps)
        : pr.next_stage == 0 ? std::string("the generated sample, before stage 1")
                             : fmt::format("end of stage {}", stage + 1),
        w->platelets().size(), sigma / 1e3, d.cutoff_half_gap_m * 1e9, reference_panels);
    for (int p : panels) {
      d.panels = p > 0 ? p : ddl_panels;  // 0: the pieces
      d.quadrature =
          p > 0 ? dem::DoubleLayer::Quadrature::panels : dem::DoubleLayer::Quadrature::pieces;
      w->set_double_layer(d);
      const auto q = dem::scaled_quadrature_error(*w, reference_panels, sigma);
      r += fmt::format("| {} | {:.2e} | {:.2e} | {:.2e} |\n",
                       p > 0 ? std::to_string(p)
                       : d.kernel_pieces()
                           ? fmt::format("pieces (the kernel's, against itself at {} points "
                                         "a piece)",
                                         d.kernel_reference_points())
                           : "pieces",
                       q.stress, q.force, q.torque);
    }
    // And what the stage's cutoff cost there, with the case's own quadrature (as each stage
    // records it).
    d.panels = ddl_panels;
    d.quadrature = ddl_quadrature;
    w->set_double_layer(d);
    const double p_cut = v.double_layer.cutoff_pressure_fraction * v.stages_pa[stage];
    const dem::CutoffCost cost = dem::cutoff_stress_error(*w, 0.1 * p_cut, sigma);
    r += std::isfinite(cost.stress_error)
             ? fmt::format(
                   "\nCutoff (where Pi falls to {:.3g} kPa): cutting instead where it "
                   "falls to {:.3g} kPa changes the double layer's sigma_yy by {:.2e} of "
                   "sigma_yy.\n",
                   p_cut / 1e3, cost.reference_pressure_pa / 1e3, cost.stress_error)
             : fmt::format(
                   "\nCutoff (where Pi falls to {:.3g} kPa): the periodic cell allows no "
                   "wider one, so its cost is not measured.\n",
                   p_cut / 1e3);
    r += "\n";
  }
  if (r.empty()) {
    throw InputError(
        fmt::format("{}: no checkpoint ({}); run the case first", variants.front().file, missing));
  }
  if (!missing.empty()) {
    r += fmt::format("(Variants without a checkpoint, such as {}, are left out.)\n", missing);
  }
  return r;
}

}  // namespace claydem::cases
