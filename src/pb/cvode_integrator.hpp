#pragma once
// A small owner of one CVODE integrator (SUNDIALS 6): context, state vector, solver memory.
// The problem is a right-hand side, an optional root function and an error-weight function,
// all supplied through `Problem`; statistics are reported, never hidden.
#include <sundials/sundials_context.h>
#include <sundials/sundials_nvector.h>

#include <span>

namespace claydem::pb {

struct CvodeStats {
  long steps = 0;
  long rhs_evals = 0;
  long error_test_failures = 0;
  long root_evals = 0;
  CvodeStats& operator+=(const CvodeStats& o) {
    steps += o.steps;
    rhs_evals += o.rhs_evals;
    error_test_failures += o.error_test_failures;
    root_evals += o.root_evals;
    return *this;
  }
};

class CvodeIntegrator {
 public:
  struct Problem {
    // dy/dt = f(t, y); returns 0 on success.
    int (*rhs)(double t, N_Vector y, N_Vector ydot, void* user) = nullptr;
    // Root functions g_k(t, y), k < root_count (may be zero).
    int (*roots)(double t, N_Vector y, double* g, void* user) = nullptr;
    int root_count = 0;
    // Error weights w_i = 1 / (rtol_i |y_i| + atol_i); a zero weight leaves a component out of the
    // local error test.
    int (*weights)(N_Vector y, N_Vector w, void* user) = nullptr;
    void* user = nullptr;
  };

  CvodeIntegrator(int size, const Problem& problem, int max_order = 12);
  ~CvodeIntegrator();
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  // Restarts from (t0, y0) keeping the configuration.
  void restart(double t0, std::span<const double> y0);
  void enable_roots(bool on);

  enum class Stop { reached_output_time, found_root };
  // Advances to t_out or to the first root before it; returns where it stopped in t and state.
  Stop advance(double t_out, double& t, std::span<double> state);

  CvodeStats stats() const;  // since the last restart

 private:
  SUNContext context_ = nullptr;
  N_Vector state_ = nullptr;
  void* memory_ = nullptr;
  void* nls_ = nullptr;  // SUNNonlinearSolver
  Problem problem_;
  int size_;
  bool roots_on_ = false;
};

}  // namespace claydem::pb
