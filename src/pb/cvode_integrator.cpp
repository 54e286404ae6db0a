#include "pb/cvode_integrator.hpp"

#include <cvode/cvode.h>
#include <fmt/format.h>
#include <nvector/nvector_serial.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cstdlib>
#include <string>

#include "core/error.hpp"

namespace claydem::pb {
namespace {
void check(int flag, const char* what) {
  if (flag < 0) throw SolverError(fmt::format("CVODE: {} failed (flag {})", what, flag));
}
// CVODE prints its own messages to stderr by default; the caller reports failures instead.
void silent(int, const char*, const char*, char*, void*) {}
}  // namespace

CvodeIntegrator::CvodeIntegrator(int size, const Problem& problem, int max_order)
    : problem_(problem), size_(size) {
  check(SUNContext_Create(nullptr, &context_), "SUNContext_Create");
  state_ = N_VNew_Serial(size, context_);
  N_VConst(0.0, state_);
  // The PB trajectory is smooth and non-stiff in its own variables: a high-order Adams method
  // with fixed-point iteration takes the fewest steps (docs/pb.md, "Numerical method").
  memory_ = CVodeCreate(CV_ADAMS, context_);
  if (!memory_ || !state_) throw SolverError("CVODE: out of memory");
  check(CVodeInit(memory_, problem_.rhs, 0.0, state_), "CVodeInit");
  check(CVodeWFtolerances(memory_, problem_.weights), "CVodeWFtolerances");
  check(CVodeSetUserData(memory_, problem_.user), "CVodeSetUserData");
  check(CVodeSetMaxOrd(memory_, std::min(max_order, 12)), "CVodeSetMaxOrd");
  check(CVodeSetMaxNumSteps(memory_, 100000), "CVodeSetMaxNumSteps");
  check(CVodeSetErrHandlerFn(memory_, silent, nullptr), "CVodeSetErrHandlerFn");
  SUNNonlinearSolver nls = SUNNonlinSol_FixedPoint(state_, 0, context_);
  check(CVodeSetNonlinearSolver(memory_, nls), "CVodeSetNonlinearSolver");
  // CVODE keeps using the solver; it is freed with the memory below via SUNNonlinSolFree.
  nls_ = nls;
  enable_roots(problem_.root_count > 0);
}

CvodeIntegrator::~CvodeIntegrator() {
  if (memory_) CVodeFree(&memory_);
  if (nls_) SUNNonlinSolFree(static_cast<SUNNonlinearSolver>(nls_));
  if (state_) N_VDestroy(state_);
  if (context_) SUNContext_Free(&context_);
}

void CvodeIntegrator::enable_roots(bool on) {
  if (on == roots_on_) return;
  if (on) {
    check(CVodeRootInit(memory_, problem_.root_count, problem_.roots), "CVodeRootInit");
    CVodeSetNoInactiveRootWarn(memory_);
  } else {
    check(CVodeRootInit(memory_, 0, nullptr), "CVodeRootInit");
  }
  roots_on_ = on;
}

void CvodeIntegrator::restart(double t0, std::span<const double> y0) {
  std::copy(y0.begin(), y0.end(), N_VGetArrayPointer(state_));
  check(CVodeReInit(memory_, t0, state_), "CVodeReInit");
}

CvodeIntegrator::Stop CvodeIntegrator::advance(double t_out, double& t, std::span<double> state) {
  const int flag = CVode(memory_, t_out, state_, &t, CV_NORMAL);
  if (flag < 0) {
    char* name = CVodeGetReturnFlagName(flag);  // allocated by CVODE
    const std::string message = fmt::format("CVODE stopped at t = {:.6g} before t = {:.6g} ({})", t,
                                            t_out, name ? name : "unknown flag");
    std::free(name);
    throw SolverError(message);
  }
  const double* y = N_VGetArrayPointer(state_);
  std::copy(y, y + size_, state.begin());
  return flag == CV_ROOT_RETURN ? Stop::found_root : Stop::reached_output_time;
}

CvodeStats CvodeIntegrator::stats() const {
  CvodeStats s;
  CVodeGetNumSteps(memory_, &s.steps);
  CVodeGetNumRhsEvals(memory_, &s.rhs_evals);
  CVodeGetNumErrTestFails(memory_, &s.error_test_failures);
  CVodeGetNumGEvals(memory_, &s.root_evals);
  return s;
}

}  // namespace claydem::pb
