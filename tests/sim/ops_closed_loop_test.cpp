// The vehicle's modes, failsafes and guidance (issue #12) on real closed
// loops in one process (runClosedLoop: plant, sensors, filter, LBMPC,
// allocator, VehicleOps and the simulated operator of lockstep runs).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "common/config/overrides.h"
#include "common/sim/closed_loop.h"
#include "tests/support/runs.h"

namespace holdfast {
namespace {

using model::Vec6;

constexpr double kDt = 0.02;  // every shipped profile's control period

config::RunOverrides run(double duration, const std::string& initial = "", const std::string& setpoint = "") {
  config::RunOverrides o;
  o.duration_s = duration;
  if (!initial.empty()) o.initial = initial;
  if (!setpoint.empty()) o.setpoint = setpoint;
  return o;
}

void inject(sim::RunSetup* s, const std::string& text) {
  s->injections.push_back(sim::parseInjection(text, static_cast<int>(s->allocator.s.cols())));
}

bool startsWith(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

const ops::Event* findEvent(const sim::RunResult& r, const std::string& kind, const std::string& prefix) {
  for (const ops::Event& e : r.events) {
    if (e.kind == kind && startsWith(e.detail, prefix)) return &e;
  }
  return nullptr;
}

std::string dump(const sim::RunResult& r) {
  std::string s;
  for (const ops::Event& e : r.events) s += "  " + std::to_string(e.t_s) + " " + e.kind + ": " + e.detail + "\n";
  return s;
}

bool allZero(const control::ThrustVec& u) { return u.size() > 0 && (u.array() == 0.0).all(); }

// The step at or just after time t.
const sim::StepRecord& at(const sim::RunResult& r, double t) {
  const size_t k = std::min(r.steps.size() - 1, static_cast<size_t>(std::llround(std::ceil(t / kDt - 1e-9))));
  return r.steps[k];
}

TEST(OpsClosedLoop, AnEstopCutsEveryThrusterToZeroForGood) {
  sim::RunSetup setup = testing::setupFor(run(20.0));
  ASSERT_DOUBLE_EQ(setup.plant_options.sample_period_s, kDt);
  inject(&setup, "estop@10");
  const sim::RunResult r = sim::runClosedLoop(setup);
  ASSERT_FALSE(r.plant_failed) << r.plant_error;
  bool thrust_before = false;
  long long first_zero_after = -1;
  for (const sim::StepRecord& s : r.steps) {
    if (s.t < 10.0 - 1e-9) {
      thrust_before = thrust_before || !allZero(s.u_applied);
      continue;
    }
    if (s.t > 10.0 + 2 * kDt + 1e-9) {
      ASSERT_TRUE(allZero(s.u_applied)) << "thrust after the E-stop at t " << s.t << ": " << s.u_applied.transpose();
      ASSERT_FALSE(s.thrust_allowed) << s.t;
    }
    if (first_zero_after < 0 && allZero(s.u_applied)) first_zero_after = s.step;
  }
  EXPECT_TRUE(thrust_before) << "the vehicle never drove before the E-stop: the test proves nothing";
  ASSERT_GE(first_zero_after, 0);
  EXPECT_LE(first_zero_after * kDt, 10.0 + 2 * kDt + 1e-9);
  std::printf("estop@10: zero thrust from t %.2f s\n", first_zero_after * kDt);
  EXPECT_EQ(r.vehicle_mode_final, "ESTOP");
  const ops::Event* e = findEvent(r, "failsafe", "estop");
  ASSERT_NE(e, nullptr) << dump(r);
  EXPECT_NEAR(e->t_s, 10.0, 1e-9);
}

TEST(OpsClosedLoop, ALeakSurfacesAtTheRateAndFloatsAtZeroThrust) {
  config::RunOverrides o = run(60.0, "0,0,3,0,0,0", "0,0,3,0,0,0");
  sim::RunSetup setup = testing::setupFor(o, "vehicle");
  ASSERT_GT(setup.plant.free_surface_radius_m, 0.0) << "vehicle.pbtxt has the free surface";
  setup.vehicle_ops.auto_arm = true;
  inject(&setup, "leak@20");
  const double rate = setup.vehicle_ops.surface_rate_m_s;
  const sim::RunResult r = sim::runClosedLoop(setup);
  ASSERT_FALSE(r.plant_failed) << r.plant_error;
  EXPECT_EQ(r.vehicle_mode_final, "FAILSAFE(surface)");
  ASSERT_NE(findEvent(r, "failsafe", "leak: surface"), nullptr) << dump(r);
  const ops::Event* top = findEvent(r, "failsafe", "surface: at the surface: neutral thrust");
  ASSERT_NE(top, nullptr) << "never reached the surface; final z " << r.final_state(2) << "\n" << dump(r);
  // Held 3 m until the leak.
  EXPECT_NEAR(at(r, 19.9).x(2), 3.0, 0.1);
  // The climb: between leaving 3 m (after the leak) and reaching 0.5 m.
  double max_climb = 0.0, t_left = -1.0, t_half = -1.0;
  for (size_t k = 1; k < r.steps.size(); ++k) {
    const sim::StepRecord& s = r.steps[k];
    if (s.t < 20.0) continue;
    const double z = s.x(2), z_prev = r.steps[k - 1].x(2);
    if (t_left < 0.0 && z < 3.0 - 0.05) t_left = s.t;
    if (t_left >= 0.0 && t_half < 0.0) {
      max_climb = std::max(max_climb, (z_prev - z) / kDt);
      if (z <= 0.5) t_half = s.t;
    }
  }
  // From the surfaced event on: zero thrust to the end, at the surface.
  double z_min = 1e9, z_max = -1e9;
  for (const sim::StepRecord& s : r.steps) {
    if (s.t < top->t_s - 1e-9) continue;
    ASSERT_TRUE(allZero(s.u_applied)) << "thrust at the surface at t " << s.t << ": " << s.u_applied.transpose();
    if (s.t >= top->t_s + 10.0) {
      z_min = std::min(z_min, s.x(2));
      z_max = std::max(z_max, s.x(2));
    }
  }
  std::printf("leak@20: left 3 m at %.2f s, 0.5 m at %.2f s, max climb %.3f m/s (rate %.2f), neutral at %.2f s "
              "(z %.3f m), floats z %.3f..%.3f m, final z %.3f m\n",
              t_left, t_half, max_climb, rate, top->t_s, at(r, top->t_s).x(2), z_min, z_max, r.final_state(2));
  ASSERT_GT(t_half, 0.0) << "never climbed to 0.5 m";
  EXPECT_LE(max_climb, rate + 0.05);
  EXPECT_LT(t_half - 20.0, 2.5 / rate + 2.0) << "climbs much slower than the surface rate";
  EXPECT_GE(r.final_state(2), -0.1);
  EXPECT_LE(r.final_state(2), 0.15);
  EXPECT_GE(z_min, -0.1);
  EXPECT_LE(z_max, 0.15);
}

sim::RunSetup linkSetup(ops::FailsafeAction action, double duration) {
  sim::RunSetup setup = testing::setupFor(run(duration, "0,0,3,0,0,0", "0,0,3,0,0,0"));
  setup.vehicle_ops.failsafe.rules[static_cast<size_t>(ops::Trigger::kLink)].action = action;
  inject(&setup, "link@10+8");
  return setup;
}

TEST(OpsClosedLoop, LinkLossWithSurfaceClimbsThenHoldsWhereTheLinkReturns) {
  const sim::RunSetup setup = linkSetup(ops::FailsafeAction::kSurface, 30.0);
  ASSERT_EQ(setup.vehicle_ops.failsafe.rules[0].timeout_s, 5.0);
  const sim::RunResult r = sim::runClosedLoop(setup);
  ASSERT_FALSE(r.plant_failed) << r.plant_error;
  const ops::Event* fs = findEvent(r, "failsafe", "link: surface");
  ASSERT_NE(fs, nullptr) << dump(r);
  EXPECT_NEAR(fs->t_s, 15.0, 0.05) << "last heartbeat 9.98 s + 5 s";
  const ops::Event* cleared = findEvent(r, "failsafe", "link: cleared");
  ASSERT_NE(cleared, nullptr) << dump(r);
  EXPECT_NEAR(cleared->t_s, 18.0, 0.05);
  const double z15 = at(r, 15.0).x(2), z18 = at(r, 18.0).x(2), z21 = at(r, 21.0).x(2), z30 = r.final_state(2);
  std::printf("link@10+8 surface: failsafe at %.2f s, cleared at %.2f s; z %.3f (15 s) %.3f (18 s) %.3f (21 s) "
              "%.3f (30 s)\n", fs->t_s, cleared->t_s, z15, z18, z21, z30);
  EXPECT_LT(z18, z15 - 0.3) << "did not climb";
  for (const sim::StepRecord& s : r.steps) {
    if (s.t < 18.0 + 1e-9) continue;
    ASSERT_EQ(s.vehicle_mode, static_cast<int>(ops::VehicleMode::kArmed)) << "t " << s.t;
  }
  EXPECT_EQ(r.vehicle_mode_final, "ARMED");
  // Hold here: the depth stops decreasing within a few seconds, and it does not go back down to 3 m.
  EXPECT_LT(std::abs(z30 - z21), 0.1);
  EXPECT_LT(z30, 3.0 - 0.3) << "went back to the old setpoint";
  EXPECT_GT(z30, z18 - 0.3) << "kept climbing";
}

TEST(OpsClosedLoop, LinkLossWithHoldKeepsStation) {
  const sim::RunResult r = sim::runClosedLoop(linkSetup(ops::FailsafeAction::kHold, 30.0));
  ASSERT_FALSE(r.plant_failed) << r.plant_error;
  const ops::Event* fs = findEvent(r, "failsafe", "link: hold");
  ASSERT_NE(fs, nullptr) << dump(r);
  EXPECT_NEAR(fs->t_s, 15.0, 0.05);
  double max_h = 0.0, max_dz = 0.0;
  for (const sim::StepRecord& s : r.steps) {
    if (s.t < 10.0 || s.t > 30.0) continue;
    max_h = std::max(max_h, std::hypot(s.x(0), s.x(1)));
    max_dz = std::max(max_dz, std::abs(s.x(2) - 3.0));
  }
  std::printf("link@10+8 hold: max horizontal error %.3f m, max depth error %.3f m over 10..30 s\n", max_h, max_dz);
  EXPECT_LT(max_h, 0.5);
  EXPECT_LT(max_dz, 0.1);
  EXPECT_EQ(r.vehicle_mode_final, "ARMED");
}

TEST(OpsClosedLoop, LostNavigationGoesNeutral) {
  sim::RunSetup setup = testing::setupFor(run(40.0, "0,0,3,0,0,0", "0,0,3,0,0,0"));
  ASSERT_TRUE(setup.realistic_sensors);
  inject(&setup, "nav@15");
  const sim::RunResult r = sim::runClosedLoop(setup);
  ASSERT_FALSE(r.plant_failed) << r.plant_error;
  const ops::Event* fs = findEvent(r, "failsafe", "nav:");
  ASSERT_NE(fs, nullptr) << "no nav failsafe\n" << dump(r);
  EXPECT_EQ(findEvent(r, "failsafe", "nav: cleared"), nullptr) << "the outage is permanent\n" << dump(r);
  long long neutral = 0;
  for (const sim::StepRecord& s : r.steps) {
    if (s.t < fs->t_s - 1e-9) continue;
    ASSERT_TRUE(allZero(s.u_applied)) << "thrust on a lost estimate at t " << s.t << ": " << s.u_applied.transpose();
    ++neutral;
  }
  std::printf("nav@15: nav failsafe at %.2f s ('%s'), %lld neutral steps, mode %s, final z %.3f m\n", fs->t_s,
              fs->detail.c_str(), neutral, r.vehicle_mode_final.c_str(), r.final_state(2));
  EXPECT_GT(fs->t_s, 15.0);
  EXPECT_GT(neutral, 0);
  EXPECT_TRUE(startsWith(r.vehicle_mode_final, "FAILSAFE")) << r.vehicle_mode_final;
}

TEST(OpsClosedLoop, ARunWithALinkFailsafeIsDeterministic) {
  const sim::RunSetup setup = linkSetup(ops::FailsafeAction::kSurface, 25.0);
  const sim::RunResult a = sim::runClosedLoop(setup), b = sim::runClosedLoop(setup);
  ASSERT_EQ(a.steps.size(), b.steps.size());
  ASSERT_FALSE(a.steps.empty());
  for (size_t k = 0; k < a.steps.size(); ++k) {
    ASSERT_EQ(a.steps[k].x, b.steps[k].x) << "step " << k;
    ASSERT_EQ(a.steps[k].vehicle_mode, b.steps[k].vehicle_mode) << "step " << k;
  }
  ASSERT_EQ(a.events.size(), b.events.size());
  for (size_t i = 0; i < a.events.size(); ++i) {
    EXPECT_EQ(a.events[i].t_s, b.events[i].t_s);
    EXPECT_EQ(a.events[i].detail, b.events[i].detail);
  }
  EXPECT_NE(findEvent(a, "failsafe", "link: surface"), nullptr) << dump(a);
}

// A 20 m jump in x on the vehicle profile (guidance on), ideal sensors and
// thrusters. At 3 m depth: at z = 0 the free surface leaves the vehicle half
// out of the water, 23 N heavier than the 16 N its two vertical thrusters can
// lift, so it cannot hold z = 0 whatever guidance does (it sits at z = 0.02 m
// with both vertical thrusters at their limit).
struct Jump {
  sim::RunResult r;
  double u_sat = 0.0;        // a thruster at its limit (the MPC stops 0.01 N short of u_max)
  long long all_saturated = 0, any_saturated = 0;
  double tolerance_m = 0.0;
};
Jump jump(bool guidance, double duration) {
  config::RunOverrides o = run(duration, "0,0,3,0,0,0", "20,0,3,0,0,0");
  o.sensors = "ideal";
  o.thrusters = "ideal";
  sim::RunSetup setup = testing::setupFor(o, "vehicle");
  EXPECT_TRUE(setup.vehicle_ops.reference.enabled) << "vehicle.pbtxt enables guidance";
  setup.vehicle_ops.auto_arm = true;
  setup.vehicle_ops.reference.enabled = guidance;
  Jump j;
  j.tolerance_m = setup.tolerances.position_m;
  j.u_sat = setup.u_max - setup.controller.mpc.bound_backoff_n - 1e-6;
  j.r = sim::runClosedLoop(setup);
  for (const sim::StepRecord& s : j.r.steps) {
    const auto sat = s.u_applied.array().abs() >= j.u_sat;
    j.all_saturated += s.u_applied.size() > 0 && sat.all();
    j.any_saturated += sat.any();
  }
  return j;
}

TEST(OpsClosedLoop, GuidanceTurnsA20mJumpIntoAMoveWithoutSaturationOrOvershoot) {
  const Jump j = jump(true, 120.0);
  const sim::RunResult& r = j.r;
  ASSERT_FALSE(r.plant_failed) << r.plant_error;
  const double tol = j.tolerance_m;  // sensors "ideal": settling.position_tolerance_m
  const Vec6 sp = (Vec6() << 20, 0, 3, 0, 0, 0).finished();
  double max_x = -1e9, first_within = -1.0;
  for (const sim::StepRecord& s : r.steps) {
    max_x = std::max(max_x, s.x(0));
    if (first_within < 0.0 && (s.x.head<3>() - sp.head<3>()).norm() < tol) first_within = s.t;
  }
  const double final_err = (r.final_state.head<3>() - sp.head<3>()).norm();
  const double n = static_cast<double>(r.steps.size());
  // The same jump as a step (guidance off), to show the count can tell.
  const Jump step = jump(false, 30.0);
  std::printf("20 m jump with guidance: max overshoot %.4f m (tolerance %.3f m), all-saturated fraction %.4f, "
              "any-saturated fraction %.4f (as a step, guidance off: %lld of %zu steps any-saturated, %lld all), "
              "first within tolerance at %.2f s, final error %.4f m\n",
              max_x - 20.0, tol, j.all_saturated / n, j.any_saturated / n, step.any_saturated, step.r.steps.size(),
              step.all_saturated, first_within, final_err);
  EXPECT_EQ(j.all_saturated, 0);
  EXPECT_EQ(j.any_saturated, 0) << "guidance should keep every thruster off its limit on this move";
  EXPECT_GT(step.any_saturated, 0) << "the step does not saturate: the count proves nothing";
  EXPECT_LT(max_x - 20.0, tol);
  EXPECT_GT(first_within, 0.0) << "never within the position tolerance";
  EXPECT_LT(final_err, tol);
}

}  // namespace
}  // namespace holdfast
