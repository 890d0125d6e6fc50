// Names shared by the controllers, the services and the telemetry.
#pragma once

#include <string>

namespace holdfast::control {

// The configured controller (paper 4.2 compares these five).
enum class ControllerKind { kPd, kPid, kMpc, kLmpc, kLbmpc };

// The law whose command was applied at a step.
enum class ActiveLaw { kOptimizer, kSecondary, kHold };

// Why a step applied what it applied (issue #3): OK means the configured law
// ran normally; every other value means the PID secondary law was applied.
enum class StepStatus {
  kOk,
  kDeadlineMissed,
  kBoundViolated,
  kContractionViolated,
  kSolverFailed,
  kNonFiniteState,
  kNoNavigation,  // the navigation filter has no estimate yet (or lost it): zero thrust
  kNeutral,       // the vehicle mode allows no thrust (DISARMED, ESTOP, a neutral failsafe): zero thrust
};

enum class Feedforward { kNone, kTruth, kObserver };

const char* toString(ControllerKind k);
const char* toString(ActiveLaw a);
const char* toString(StepStatus s);
const char* toString(Feedforward f);
// Parse from the config's words; return false when unknown.
bool parseControllerKind(const std::string& s, ControllerKind* out);
bool parseFeedforward(const std::string& s, Feedforward* out);

inline bool usesOptimizer(ControllerKind k) {
  return k == ControllerKind::kMpc || k == ControllerKind::kLmpc || k == ControllerKind::kLbmpc;
}

}  // namespace holdfast::control
