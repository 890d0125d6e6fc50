// The ceres::Problem back end, built as the module holdfast-ceres-problem.so
// (problem_backend.h): the only code that calls ceres::Solve.
#include <ceres/ceres.h>

#include <string>

#include "common/control/problem_backend.h"

namespace holdfast::control {
namespace {

class AbortCallback final : public ceres::IterationCallback {
 public:
  explicit AbortCallback(const std::atomic<bool>* flag) : flag_(flag) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    return (flag_ != nullptr && flag_->load(std::memory_order_relaxed)) ? ceres::SOLVER_ABORT
                                                                        : ceres::SOLVER_CONTINUE;
  }

 private:
  const std::atomic<bool>* flag_;
};

class CeresProblem final : public ProblemBackend {
 public:
  CeresProblem() {
    ceres::Problem::Options po;
    po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem_ = std::make_unique<ceres::Problem>(po);
  }

  void addResidualBlock(ceres::CostFunction* cost, const std::vector<double*>& blocks) override {
    problem_->AddResidualBlock(cost, nullptr, blocks);
  }

  void setBounds(double* block, int index, double lower, double upper) override {
    problem_->SetParameterLowerBound(block, index, lower);
    problem_->SetParameterUpperBound(block, index, upper);
  }

  MpcSummary solve(const ProblemSolveOptions& o, const std::atomic<bool>* abort) override {
    ceres::Solver::Options so;
    so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    so.linear_solver_type = o.normal_cholesky ? ceres::DENSE_NORMAL_CHOLESKY : ceres::DENSE_QR;
    so.initial_trust_region_radius = o.initial_trust_region_radius;
    so.max_num_iterations = o.max_iterations;
    so.max_solver_time_in_seconds = o.max_solver_time_s > 0.0 ? o.max_solver_time_s : 1e6;
    so.function_tolerance = o.function_tolerance;
    so.gradient_tolerance = 1e-12;
    so.parameter_tolerance = 1e-10;
    so.num_threads = 1;
    so.logging_type = o.progress_to_stdout ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
    so.minimizer_progress_to_stdout = o.progress_to_stdout;
    AbortCallback cb(abort);
    so.callbacks.push_back(&cb);

    ceres::Solver::Summary sum;
    ceres::Solve(so, problem_.get(), &sum);

    MpcSummary out;
    out.iterations = sum.num_successful_steps + sum.num_unsuccessful_steps;
    out.accepted_steps = sum.num_successful_steps;
    out.initial_cost = sum.initial_cost;
    out.cost = sum.final_cost;
    out.termination = ceres::TerminationTypeToString(sum.termination_type);  // static; the module stays loaded
    out.solve_time_s = sum.total_time_in_seconds;
    out.usable = sum.IsSolutionUsable();
    out.time_limit_hit = sum.message.find("Maximum solver time") != std::string::npos;
    out.aborted = sum.termination_type == ceres::USER_FAILURE;
    return out;
  }

 private:
  std::unique_ptr<ceres::Problem> problem_;
};

}  // namespace
}  // namespace holdfast::control

extern "C" __attribute__((visibility("default"))) holdfast::control::ProblemBackend* holdfast_make_problem_backend(
    int abi) {
  if (abi != holdfast::control::kProblemModuleAbi) return nullptr;
  return new holdfast::control::CeresProblem();
}
