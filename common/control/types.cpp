#include "common/control/types.h"

namespace holdfast::control {

const char* toString(ControllerKind k) {
  switch (k) {
    case ControllerKind::kPd: return "pd";
    case ControllerKind::kPid: return "pid";
    case ControllerKind::kMpc: return "mpc";
    case ControllerKind::kLmpc: return "lmpc";
    case ControllerKind::kLbmpc: return "lbmpc";
  }
  return "?";
}

const char* toString(ActiveLaw a) {
  switch (a) {
    case ActiveLaw::kOptimizer: return "OPTIMIZER";
    case ActiveLaw::kSecondary: return "SECONDARY";
    case ActiveLaw::kHold: return "HOLD";
  }
  return "?";
}

const char* toString(StepStatus s) {
  switch (s) {
    case StepStatus::kOk: return "OK";
    case StepStatus::kDeadlineMissed: return "DEADLINE_MISSED";
    case StepStatus::kBoundViolated: return "BOUND_VIOLATED";
    case StepStatus::kContractionViolated: return "CONTRACTION_VIOLATED";
    case StepStatus::kSolverFailed: return "SOLVER_FAILED";
    case StepStatus::kNonFiniteState: return "NON_FINITE_STATE";
    case StepStatus::kNoNavigation: return "NO_NAVIGATION";
    case StepStatus::kNeutral: return "NEUTRAL";
  }
  return "?";
}

const char* toString(Feedforward f) {
  switch (f) {
    case Feedforward::kNone: return "none";
    case Feedforward::kTruth: return "truth";
    case Feedforward::kObserver: return "observer";
  }
  return "?";
}

bool parseControllerKind(const std::string& s, ControllerKind* out) {
  for (ControllerKind k : {ControllerKind::kPd, ControllerKind::kPid, ControllerKind::kMpc,
                           ControllerKind::kLmpc, ControllerKind::kLbmpc}) {
    if (s == toString(k)) {
      *out = k;
      return true;
    }
  }
  return false;
}

bool parseFeedforward(const std::string& s, Feedforward* out) {
  for (Feedforward f : {Feedforward::kNone, Feedforward::kTruth, Feedforward::kObserver}) {
    if (s == toString(f)) {
      *out = f;
      return true;
    }
  }
  return false;
}

}  // namespace holdfast::control
