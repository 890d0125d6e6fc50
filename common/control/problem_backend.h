#pragma once
// The ceres::Problem back end (`solver: "problem"`, and `bound_handling:
// "ceres_bounds"`, which needs it) as a module loaded when an Mpc first
// uses it (issue #14).
//
// Only this back end calls ceres::Solve, and ceres::Solve brings Ceres's
// sparse linear solvers and what they link: CHOLMOD, CXSparse, LAPACK,
// BLAS, ATLAS, gfortran, OpenMP, METIS (15 shared libraries). Loading them
// took about 3 ms of every process start, the replay's and the services'
// included, where the default back ends (riccati_qp, riccati, tiny) use none
// of them. So the back end is built as holdfast-ceres-problem.so, beside the
// executables (build/bin in the source tree, PREFIX/lib/holdfast installed),
// and the executables link with --as-needed.
//
// The module is built from the same sources as the executables that load
// it, with the same compiler, so the interface is C++; kProblemModuleAbi
// refuses a module from a build with another interface.
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "common/control/mpc.h"

namespace ceres {
class CostFunction;
}

namespace holdfast::control {

inline constexpr int kProblemModuleAbi = 1;
inline constexpr const char* kProblemModuleFile = "holdfast-ceres-problem.so";
inline constexpr const char* kProblemModuleEntry = "holdfast_make_problem_backend";

// The ceres::Solver options Mpc::solveProblem sets from MpcOptions (the
// same names there).
struct ProblemSolveOptions {
  bool normal_cholesky = false;  // DENSE_NORMAL_CHOLESKY, else DENSE_QR
  double initial_trust_region_radius = 0.0;
  int max_iterations = 0;
  double max_solver_time_s = 0.0;   // <= 0: no limit
  double function_tolerance = 0.0;
  bool progress_to_stdout = false;  // HOLDFAST_MPC_DEBUG
};

// A ceres::Problem over parameter blocks the caller owns, holding cost
// functions the caller owns (DO_NOT_TAKE_OWNERSHIP).
class ProblemBackend {
 public:
  virtual ~ProblemBackend() = default;
  virtual void addResidualBlock(ceres::CostFunction* cost, const std::vector<double*>& blocks) = 0;
  virtual void setBounds(double* block, int index, double lower, double upper) = 0;
  // `abort` (may be null) is polled after every iteration.
  virtual MpcSummary solve(const ProblemSolveOptions& options, const std::atomic<bool>* abort) = 0;
};

// The module's entry point: a new back end, or null when `abi` is not its own.
using MakeProblemBackend = ProblemBackend* (*)(int abi);

// The module's path: `executable_dir`/holdfast-ceres-problem.so.
std::string problemModulePath(const std::string& executable_dir);

// A back end from the module beside this executable, loaded once and never
// unloaded. Throws std::runtime_error naming the file and why it did not
// load (dlerror) when it is missing, damaged or from another build.
std::unique_ptr<ProblemBackend> makeProblemBackend();

}  // namespace holdfast::control
