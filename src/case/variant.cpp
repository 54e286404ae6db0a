#include "case/variant.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <system_error>
#include <vector>

#include "case/plot_case_py.hpp"
#include "case/progress.hpp"
#include "case/ranks.hpp"
#include "case/report.hpp"
#include "case/results.hpp"
#include "core/error.hpp"
#include "io/python.hpp"

namespace claydem::cases {
namespace fs = std::filesystem;

namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};  // the signal that asked to stop: SIGINT (Ctrl-C) or SIGTERM
extern "C" void on_interrupt(int sig) {
  g_signal = sig;
  g_stop = true;
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C kills at once
  std::signal(SIGTERM, SIG_DFL);
}

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// run.log, and the terminal unless quiet (with the variant's label in front of each line).
class Log {
 public:
  Log(std::string path, bool quiet, std::string prefix, std::mutex& m)
      : file_(path, std::ios::app), quiet_(quiet), prefix_(std::move(prefix)), mutex_(m) {}
  void line(const std::string& s) {
    std::lock_guard lock(mutex_);
    file_ << s << '\n';
    file_.flush();
    if (!quiet_) fmt::print("{}{}\n", prefix_, s);
    std::fflush(stdout);
  }

 private:
  std::ofstream file_;
  bool quiet_;
  std::string prefix_;
  std::mutex& mutex_;
};

// The advice a divergence's log line gives: the case keys that act on its cause.
const char* divergence_advice(dem::DivergenceError::Cause cause) {
  switch (cause) {
    case dem::DivergenceError::Cause::runaway_overlap:
      return "in the case file: raise contact.stiffness_to_stress (or "
             "contact.normal_stiffness_pa), or lower numerics.time_step_factor";
    case dem::DivergenceError::Cause::cell_runaway:
      return "in the case file: lower numerics.mass_scale or numerics.inertial_number (the "
             "servo's rate)";
    default:
      return "in the case file: lower numerics.time_step_factor or raise "
             "numerics.damping_coefficient";
  }
}

// One variant's run: its world, its progress, and the phases of run_variant.
class VariantRunner {
 public:
  explicit VariantRunner(const VariantRun& v)
      : v_(v),
        spec_(v.spec),
        m_(v.model),
        log_(v.dir + "/run.log", v.quiet, spec_.variant.empty() ? "" : "[" + spec_.variant + "] ",
             v.print_mutex),
        control_(stage_control(spec_)),
        n_stages_(static_cast<int>(spec_.stages_pa.size())) {}

  Outcome run() {
    open();
    Outcome outcome = Outcome::done;
    try {
      for (int k = pr_.next_stage; k < n_stages_; ++k) {
        if (!run_stage(k)) return Outcome::interrupted;
      }
    } catch (const InputError& e) {
      // Found only mid-run (a cell too small for the next stage's reach, say): the completed
      // stages are kept, and so is the last checkpoint.
      write_tables();
      log_.line(fmt::format("stopped: {}; the completed stages are in {}", e.what(), v_.dir));
      throw;
    } catch (const dem::DivergenceError& e) {
      write_tables();
      log_diverged(e);
      outcome = Outcome::diverged;
    }
    pr_.wall_s = wall_before_ + seconds_since(t_start_);
    const std::vector<int> pictures = draw_figures();
    write_text(v_.dir + "/report.md", report_text(v_.dir, spec_, m_, pr_, w_.get(),
                                                  outcome == Outcome::done, pictures));
    if (outcome == Outcome::done) {
      log_.line(fmt::format("done in {:.1f} s: {}/report.md", pr_.wall_s, v_.dir));
    }
    return outcome;
  }

 private:
  // The world, new or from the checkpoint; the theory's table; the first checkpoint.
  void open() {
    w_ = build_world(spec_, m_, v_.threads);
    const std::uint64_t placed = sample_fingerprint(*w_);  // before the checkpoint replaces it
    pr_.sample_hash = placed;
    if (v_.restart) {
      pr_ = load_progress(v_.dir + "/checkpoint/progress.bin");  // of this case (run_case checked)
      if (pr_.sample_hash == 0) pr_.sample_hash = placed;  // a run begun before version 6
      const long budget = spec_.numerics.stage.max_steps;
      if (pr_.max_steps_per_stage != 0 && pr_.max_steps_per_stage != budget) {
        log_.line(fmt::format(
            "numerics.max_steps_per_stage is {} since the checkpoint (was {}): the stage in "
            "progress and those after it run to it; the stages ended keep their records",
            budget, pr_.max_steps_per_stage));
      }
      w_->load_checkpoint_bytes(bound_world_bytes(v_.dir, pr_.world_size, pr_.world_hash, true),
                                v_.dir + "/checkpoint/world.ckpt");
      log_.line((pr_.next_stage >= n_stages_
                     ? std::string("restarted after the last stage: writing its results")
                 : pr_.resume.steps > 0
                     ? fmt::format("restarting in stage {} of {}, at step {}", pr_.next_stage + 1,
                                   n_stages_, pr_.resume.steps)
                     : fmt::format("restarting at stage {} of {}", pr_.next_stage + 1, n_stages_)) +
                (v_.rank.empty() ? "" : " (" + v_.rank + ")"));
    } else {
      log_.line(fmt::format("{}: {} platelets, {} stages, {} thread(s){}; law: {}", spec_.title,
                            w_->platelets().size(), n_stages_, v_.threads,
                            v_.rank.empty() ? "" : ", " + v_.rank, m_.law_description));
    }
    stamp_case(pr_, spec_);  // after a restart too: the next one compares with this case.toml
    write_text(v_.dir + "/theory.csv", theory_text(m_, is_ukd(spec_.double_layer.law)));
    wall_before_ = pr_.wall_s;
    // The generated sample is the first good state: a run that diverges in its first stage
    // keeps it, and --restart starts from it.
    if (!v_.restart) checkpoint();
    // A restart after the last stage (killed before its tables and report were written).
    if (pr_.next_stage >= n_stages_) write_tables();
  }

  void checkpoint() {
    pr_.wall_s = wall_before_ + seconds_since(t_start_);
    pr_.threads = v_.threads;
    save_checkpoint_pair(v_.dir, w_->checkpoint_bytes(), pr_);
    checkpoint_step_ = w_->step_count();
  }

  void write_tables() {
    write_text(v_.dir + "/e_logp.csv", e_logp_text(pr_));
    write_text(v_.dir + "/stages.csv", stages_text(pr_, m_));
    write_results_h5(v_.dir, spec_, m_, pr_);
  }

  // Stage k, from its start or from where a restart's checkpoint stood in it; false when it
  // was interrupted (checkpoint and tables written).
  bool run_stage(int k) {
    const double target = spec_.stages_pa[k];
    const auto t_stage = Clock::now();
    const dem::StageResume resume = pr_.next_stage == k ? pr_.resume : dem::StageResume{};
    const double stage_wall_before = pr_.next_stage == k ? pr_.stage_wall_s : 0.0;
    auto t_print = Clock::now(), t_ckpt = Clock::now(), t_rate = Clock::now();
    long last_steps = resume.steps;
    auto save_inside = [&](const dem::StageRecord& r) {  // a restart goes on from here
      pr_.next_stage = k;
      pr_.resume = dem::resume_point(r);
      pr_.stage_wall_s = stage_wall_before + seconds_since(t_stage);
      checkpoint();
    };
    auto monitor = [&](const dem::World& world, const dem::StageRecord& r) {
      if (stop_requested()) return true;
      if (seconds_since(t_print) > 2.0) {
        const double rate = (r.steps - last_steps) / std::max(seconds_since(t_rate), 1e-9);
        last_steps = r.steps;
        t_rate = Clock::now();
        log_progress(k, target, world, r, rate);
        t_print = Clock::now();
      }
      if (seconds_since(t_ckpt) > spec_.numerics.checkpoint_every_s) {
        save_inside(r);
        t_ckpt = Clock::now();
      }
      return false;
    };
    const dem::StageRecord r = dem::run_stage(*w_, k, target, control_, monitor, resume);
    if (r.interrupted) {
      save_inside(r);
      write_tables();
      const std::string lost = Ranks::lost_peer();
      log_.line(fmt::format("interrupted in stage {}{}: checkpoint written to {}; continue with "
                            "{}",
                            k + 1, lost.empty() ? "" : " (" + lost + ")", v_.dir + "/checkpoint",
                            v_.restart_command));
      return false;
    }
    const StageResult sr{r, stage_wall_before + seconds_since(t_stage)};
    pr_.stages.push_back(sr);
    pr_.resume = {};
    pr_.stage_wall_s = 0.0;
    if (spec_.output.snapshots == Snapshots::all || spec_.output.pictures != Pictures::none ||
        !spec_.output.picture_stages.empty()) {
      pr_.snapshots.push_back(take_snapshot(*w_, k));
    }
    pr_.next_stage = k + 1;
    checkpoint();
    write_tables();
    log_stage_done(k, sr);
    return true;
  }

  void log_progress(int k, double target, const dem::World& world, const dem::StageRecord& r,
                    double rate) {
    const double eta = (control_.max_steps - r.steps) / std::max(rate, 1e-9);
    log_.line(fmt::format(
        "stage {}/{}  target {:.4g} kPa  sigma_v {:.4g} kPa  e {:.4g}  unbalanced {:.2g}  "
        "{:.0f} steps/s  step {} of at most {} (ETA <= {:.0f} s)",
        k + 1, n_stages_, target / 1e3, world.stress().yy / 1e3, r.void_ratio,
        r.unbalanced_force_ratio, rate, r.steps, control_.max_steps, eta));
  }

  void log_stage_done(int k, const StageResult& sr) {
    const dem::StageRecord& r = sr.record;
    log_.line(fmt::format(
        "stage {}/{} {}: sigma_v {:.4g} kPa, e {:.4g} (theory {:.4g}), K0 {:.3f}, Z {:.2f}, "
        "contact share {:.3f}, {} steps, {:.1f} s{}{}",
        k + 1, n_stages_, r.converged ? "converged" : "NOT converged (budget spent)",
        r.sigma_v_pa / 1e3, r.void_ratio, m_.theory[k].void_ratio, r.k0(),
        r.coordination, r.contact_share, r.steps, sr.wall_s,
        spec_.numerics.double_layer_max_interval > 1 && r.double_layer_evaluations > 0
            ? fmt::format("; double layer held {:.3g} steps on average",
                          static_cast<double>(r.steps) *
                              static_cast<double>(w_->platelets().size()) /
                              static_cast<double>(r.double_layer_evaluations))
            : "",
        r.quadrature_reference_panels > 0
            ? fmt::format("; double-layer quadrature error {:.2g} of sigma_v, forces {:.2g}",
                          r.quadrature_stress_error, r.quadrature_force_error)
            : ""));
  }

  void log_diverged(const dem::DivergenceError& e) {
    log_.line(fmt::format(
        "the run diverged and was stopped: {} ({}), then run it again with --fresh; the last "
        "good checkpoint (step {}, stage {}) is kept in {} (--restart goes on only with the case "
        "unchanged but for its step budget, and would diverge again)",
        e.what(), divergence_advice(e.cause), checkpoint_step_, pr_.next_stage + 1,
        v_.dir + "/checkpoint"));
  }

  // The stages whose configuration is drawn: first and last, every one, none, or those chosen.
  std::vector<int> picture_stages() const {
    std::vector<int> pictures;
    const auto& out = spec_.output;
    if (!out.plots || (out.pictures == Pictures::none && out.picture_stages.empty())) {
      return pictures;
    }
    for (const auto& s : pr_.snapshots) {
      const bool end = &s == &pr_.snapshots.front() || &s == &pr_.snapshots.back();
      const auto& chosen = out.picture_stages;
      const bool pick = chosen.empty()
                            ? out.pictures == Pictures::all || end
                            : std::find(chosen.begin(), chosen.end(), s.stage + 1) != chosen.end();
      if (pick) pictures.push_back(s.stage + 1);
    }
    return pictures;
  }

  // The figures of this run only: earlier ones go first, and the stages returned are those
  // whose picture was drawn (a failed plot leaves no link to a file that is not there).
  std::vector<int> draw_figures() {
    std::vector<int> pictures = picture_stages();
    std::error_code ec;
    fs::remove(v_.dir + "/e_logp.png", ec);
    for (const auto& e : fs::directory_iterator(v_.dir, ec)) {
      const std::string name = e.path().filename().string();
      if (name.rfind("config_stage_", 0) == 0 && e.path().extension() == ".png") {
        fs::remove(e.path(), ec);
      }
    }
    if (spec_.output.plots) {
      std::string list;
      for (int k : pictures) {
        if (!list.empty()) list += ',';
        list += std::to_string(k);
      }
      if (!io::run_python_plot(
              kPlotCaseScript,
              {"variant", v_.dir, spec_.title, spec_.output.experimental_csv, list},
              "matplotlib, h5py")) {
        log_.line("the plots failed (see the message above); report.md links none of them");
      }
    }
    std::erase_if(pictures, [&](int k) {
      return !fs::exists(fmt::format("{}/config_stage_{:03d}.png", v_.dir, k));
    });
    return pictures;
  }

  const VariantRun& v_;
  const CaseSpec& spec_;
  const Model& m_;
  Log log_;
  const dem::StageControl control_;
  const int n_stages_;
  const Clock::time_point t_start_ = Clock::now();
  std::unique_ptr<dem::World> w_;
  Progress pr_;
  double wall_before_ = 0.0;
  long checkpoint_step_ = -1;  // the world's step at the last checkpoint written
};

}  // namespace

Outcome run_variant(const VariantRun& v) {
  fs::create_directories(v.dir + "/checkpoint");
  return VariantRunner(v).run();
}

void request_stop_on_signals() {
  g_stop = false;
  g_signal = 0;
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
}

void restore_signals() {
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

bool stop_requested() { return g_stop || !Ranks::lost_peer().empty(); }
int stop_signal() { return g_signal; }

std::string variant_dir(const std::string& out, const CaseSpec& s) {
  if (s.variant.empty()) return out;
  std::string name;
  for (const auto& [key, value] : s.swept) {
    std::string part = key.substr(key.rfind('.') + 1) + "=" + value;
    for (char& c : part) {
      if (c == '/' || c == ' ' || c == ':' || c == '+' || c == ',' || c == '\'' || c == '"')
        c = '_';
    }
    name += (name.empty() ? "" : "__") + part;
  }
  return out + "/" + name;
}

}  // namespace claydem::cases
