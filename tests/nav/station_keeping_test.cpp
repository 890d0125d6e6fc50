// Station keeping on the realistic sensors and T200 thrusters (issue #11),
// in one process: the targets the issue sets, and faults that must degrade
// gracefully. Each is a real closed loop (plant, sensors, filter, LBMPC,
// allocator) of the default profile.
#include <gtest/gtest.h>

#include "common/config/overrides.h"
#include "common/sim/closed_loop.h"
#include "tests/support/process.h"

namespace holdfast {
namespace {

sim::RunResult run(const std::string& controller, double duration, const std::vector<std::string>& inject = {},
                   const std::string& sensors = "", const std::string& thrusters = "") {
  config::RunOverrides o;
  o.controller = controller;
  o.duration_s = duration;
  if (!sensors.empty()) o.sensors = sensors;
  if (!thrusters.empty()) o.thrusters = thrusters;
  const config::LoadedConfig lc = config::loadForRun(testing::sourcePath("deploy/config/sasuv6.pbtxt"), "", o);
  sim::RunSetup setup = sim::makeRunSetup(lc.merged);
  for (const auto& i : inject) setup.injections.push_back(sim::parseInjection(i, static_cast<int>(setup.allocator.s.cols())));
  return sim::runClosedLoop(setup);
}

TEST(StationKeeping, RealisticSensorsAndT200MeetTheTargets) {
  const sim::RunResult r = run("lbmpc", 120.0), pid = run("pid", 120.0);
  const sim::Metrics& m = r.metrics;
  ASSERT_TRUE(m.hold_err_h_p95_m && m.nav_err_h_p95_m && m.nav_nees_mean && m.thrust_tv_per_s && pid.metrics.thrust_tv_per_s);
  std::printf("hold p95 %.3f m (nav %.3f), depth %.4f m, heading %.4f rad; NEES %.2f (dim %d), within 3 sigma %.3f; "
              "thrust variation %.1f N/s (PID %.1f)\n", *m.hold_err_h_p95_m, *m.nav_err_h_p95_m, *m.hold_err_depth_p95_m,
              *m.hold_err_heading_p95_rad, *m.nav_nees_mean, m.nav_nees_dim, *m.nav_within_3sigma_frac,
              *m.thrust_tv_per_s, *pid.metrics.thrust_tv_per_s);
  EXPECT_LE(*m.hold_err_h_p95_m, 0.5);
  EXPECT_LE(*m.hold_err_h_p95_m, *m.nav_err_h_p95_m + 0.05) << "the controller loses more than the navigation does";
  EXPECT_LE(*m.hold_err_depth_p95_m, 0.03);
  EXPECT_LE(*m.hold_err_heading_p95_rad, 0.05);
  EXPECT_GE(*m.nav_nees_mean, m.nav_nees_dim / 2.0);
  EXPECT_LE(*m.nav_nees_mean, 2.0 * m.nav_nees_dim);
  EXPECT_GE(*m.nav_within_3sigma_frac, 0.95);
  EXPECT_LE(*m.thrust_tv_per_s, 3.0 * *pid.metrics.thrust_tv_per_s) << "LBMPC chatters";
  EXPECT_LE(m.max_abs_u, 8.0 + 1e-9);
  EXPECT_EQ(m.no_navigation_steps, 75) << "zero thrust until the first fix (1 s) has arrived (0.5 s later)";
}

TEST(StationKeeping, InACurrentTheFilterStartsFromTheDvlVelocityAndKeepsItsHeadingHonest) {
  // Regression: in the moderate current the vehicle drifts at 0.5 m/s
  // before the filter starts. Started from v = 0, the first DVL update was
  // linearised at the wrong velocity and the filter came out 3 degrees off
  // in heading and sure of it (NEES 28 over 300 s, seed 1).
  config::RunOverrides o;
  o.controller = "lbmpc";
  o.scenario = "moderate";
  o.duration_s = 60.0;
  o.seed = 1;
  const config::LoadedConfig lc = config::loadForRun(testing::sourcePath("deploy/config/sasuv6.pbtxt"), "", o);
  const sim::RunResult r = sim::runClosedLoop(sim::makeRunSetup(lc.merged));
  ASSERT_TRUE(r.metrics.nav_err_heading_p95_rad && r.metrics.nav_nees_mean && r.metrics.nav_within_3sigma_frac);
  std::printf("moderate seed 1: heading error p95 %.4f rad, NEES %.2f, within 3 sigma %.3f\n",
              *r.metrics.nav_err_heading_p95_rad, *r.metrics.nav_nees_mean, *r.metrics.nav_within_3sigma_frac);
  EXPECT_LE(*r.metrics.nav_err_heading_p95_rad, 0.04);
  EXPECT_LE(*r.metrics.nav_nees_mean, 8.0);
  EXPECT_GE(*r.metrics.nav_within_3sigma_frac, 0.95);
}

TEST(StationKeeping, ADvlOutageDegradesAndRecovers) {
  const sim::RunResult r = run("lbmpc", 60.0, {"dvl@20+10"});
  ASSERT_TRUE(r.metrics.inject_max_err_h_m.has_value());
  EXPECT_LE(*r.metrics.inject_max_err_h_m, 1.0);
  ASSERT_TRUE(r.metrics.inject_recovery_s.has_value());
  EXPECT_LE(*r.metrics.inject_recovery_s, 10.0);
  // The filter says so while the DVL is silent, and is OK again after.
  long long degraded = 0, ok_after = 0;
  for (const auto& s : r.steps) {
    if (s.t > 23.0 && s.t < 30.0) degraded += s.nav_health == 2 ? 1 : 0;
    if (s.t > 33.0) ok_after += s.nav_health == 1 ? 1 : 0;
  }
  EXPECT_GT(degraded, 300) << "stale DVL not reported";
  EXPECT_GT(ok_after, 1300);
}

TEST(StationKeeping, AFixOutlierBurstIsRejectedByTheGate) {
  const sim::RunResult base = run("lbmpc", 60.0), r = run("lbmpc", 60.0, {"fix_outliers@20+10"});
  EXPECT_GE(r.metrics.nav_outliers_rejected - base.metrics.nav_outliers_rejected, 8) << "the burst's fixes were used";
  ASSERT_TRUE(r.metrics.inject_max_err_h_m.has_value());
  EXPECT_LE(*r.metrics.inject_max_err_h_m, 0.6);
}

TEST(StationKeeping, ADepthSensorThatDiesLeavesDepthBoundedAndSaysSo) {
  const sim::RunResult r = run("lbmpc", 60.0, {"depth@20"});
  ASSERT_TRUE(r.metrics.hold_err_depth_p95_m.has_value());
  EXPECT_LE(*r.metrics.hold_err_depth_p95_m, 0.05);  // the DVL's vertical velocity and the IMU carry it
  EXPECT_EQ(r.steps.back().nav_health, 2) << "a dead depth sensor must show as stale";
  for (const auto& s : r.steps) ASSERT_TRUE(s.est.allFinite()) << s.step;
}

TEST(StationKeeping, IdealSensorsAndThrustersReproduceTheFiguresOfBefore) {
  // The figures `sim` printed before issue #11 (settle 4.92 s, IAE 19.850).
  // To the last digits: 19.84981079673903 with Eigen vectorised (until issue
  // #15); 19.849679596947222 with scalar Eigen, on amd64 and arm64 alike
  // (deploy/debian/arm64-compare.py), until issue #14; 19.849755147427494
  // with the Riccati step (the same iterates as TinySolver's, other
  // rounding) and the rollout's unrolled 12 x 12 products; 19.84349233697696
  // since solve() hands its solution out feasible (the one first move the
  // exact check refused in this run is now blended toward u_omega, not
  // replaced by it): 0.03 % lower; 19.843124156701453 since the Riccati
  // sweeps skip the position's unit columns and exploit symmetry and the
  // stage solve is a fixed-size Cholesky (the same iterates, other
  // rounding): 0.002 % lower.
  const sim::RunResult r = run("lbmpc", 60.0, {}, "ideal", "ideal");
  ASSERT_TRUE(r.metrics.settle_time_s.has_value());
  EXPECT_DOUBLE_EQ(*r.metrics.settle_time_s, 4.92);
  EXPECT_NEAR(r.metrics.iae, 19.850, 0.01);  // within 0.05 %
  EXPECT_NEAR(r.metrics.iae, 19.843124156701453, 1e-9);
  EXPECT_EQ(r.metrics.fallback_count, 0);
  EXPECT_FALSE(r.metrics.nav_nees_mean.has_value());
  ASSERT_TRUE(r.metrics.nav_err_h_p95_m.has_value());
  EXPECT_EQ(*r.metrics.nav_err_h_p95_m, 0.0);
}

TEST(Inject, KindsTimesAndBadInput) {
  const sim::Injection a = sim::parseInjection("dvl@20+10", 6);
  EXPECT_FALSE(a.thruster);
  EXPECT_EQ(a.sensor, nav::SensorKind::kDvl);
  EXPECT_EQ(a.start_s, 20.0);
  EXPECT_EQ(a.end_s(), 30.0);
  EXPECT_TRUE(a.activeAt(29.99));
  EXPECT_FALSE(a.activeAt(30.0));
  const sim::Injection b = sim::parseInjection("thruster:3@5", 6);
  EXPECT_TRUE(b.thruster && b.permanent());
  EXPECT_EQ(b.thruster_index, 3);
  EXPECT_TRUE(sim::parseInjection("fix_outliers@1+2", 6).fix_outliers);
  for (const char* bad : {"dvl", "sonar@1", "dvl@x", "dvl@-1", "dvl@1+0", "dvl@1+", "thruster:6@1", "thruster:@1", "@1"}) {
    try {
      sim::parseInjection(bad, 6);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const config::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("'") + bad + "'"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(sim::parseThrusterFailureFlag("@1", 6), config::ConfigError);
  EXPECT_THROW(sim::parseThrusterFailureFlag("0@", 6), config::ConfigError);
  EXPECT_EQ(sim::parseThrusterFailureFlag("2@3.5", 6).text, "thruster:2@3.5");
}

}  // namespace
}  // namespace holdfast
