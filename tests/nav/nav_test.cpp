// Thrusters, simulated sensors and the navigation filter, against a real
// plant rollout (no middleware).
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "common/model/plant.h"
#include "common/model/thruster.h"
#include "common/nav/eskf.h"
#include "common/nav/sensors.h"

namespace holdfast::nav {
namespace {

using model::ThrustVec;

// The T200 shape at 16 V scaled to 8 N forward (deploy/config/sasuv6.pbtxt).
model::ThrusterSpec t200() {
  model::ThrusterSpec s;
  s.curve.esc_us = {1100, 1200, 1300, 1400, 1464, 1536, 1600, 1700, 1800, 1900};
  s.curve.thrust_n = {-6.20, -3.96, -1.98, -0.53, 0.0, 0.0, 0.69, 2.44, 4.88, 8.0};
  return s;
}

TEST(Thruster, TheCurveRoundTripsAndTheDeadbandIsCompensated) {
  const model::ThrusterSpec s = t200();
  ASSERT_EQ(s.problem(), "");
  for (double f = -6.2; f <= 8.0; f += 0.05) {
    EXPECT_NEAR(s.thrustFromEsc(s.escForThrust(f)), f, 1e-9) << f;
  }
  EXPECT_EQ(s.escForThrust(0.0), 1500.0);
  EXPECT_GE(s.escForThrust(0.01), 1536.0);  // past the deadband, not lost in it
  EXPECT_LE(s.escForThrust(-0.01), 1464.0);
  EXPECT_NEAR(s.maxForwardN(), 8.0, 1e-12);
  EXPECT_NEAR(s.maxReverseN() / s.maxForwardN(), -0.775, 1e-3);  // reverse ~78 % of forward
  EXPECT_EQ(s.escForThrust(50.0), 1900.0);  // clamped to the ESC range
  EXPECT_EQ(s.escForThrust(-50.0), 1100.0);
}

TEST(Thruster, DirectionMirrorsTheCommandNotTheThrust) {
  model::ThrusterSpec s = t200();
  s.direction = -1;
  ASSERT_EQ(s.problem(), "");
  EXPECT_NEAR(s.thrustFromEsc(1100), 8.0, 1e-12);
  EXPECT_NEAR(s.maxForwardN(), 8.0, 1e-12);
  for (double f : {-5.0, -0.2, 0.3, 7.0}) EXPECT_NEAR(s.thrustFromEsc(s.escForThrust(f)), f, 1e-9);
}

TEST(Thruster, FirstOrderResponseAndBadCurves) {
  model::ThrusterBank bank({t200()});
  ThrustVec esc(1);
  esc(0) = 1900;
  for (int i = 0; i < 150; ++i) bank.advance(0.001, esc);  // one time constant
  EXPECT_NEAR(bank.thrust()(0), 8.0 * (1.0 - std::exp(-1.0)), 1e-9);
  model::ThrusterSpec bad = t200();
  bad.curve.thrust_n[7] = 0.5;
  EXPECT_NE(bad.problem().find("must not decrease"), std::string::npos) << bad.problem();
  bad = t200();
  bad.curve.thrust_n[5] = 0.2;  // thrust at neutral
  EXPECT_NE(bad.problem().find("zero thrust at neutral"), std::string::npos) << bad.problem();
}

// A real rollout: the sasuv6 hull gliding from a push (no thrust, no
// restoring forces), the truth fed to the sensors at every 1 ms step.
struct Rollout {
  model::Plant plant;
  SensorSimulator sensors;
  Navigator nav;
  State x = State::Zero();
  long long k = 0;
  double dt = 0.02;

  static model::VehicleParams hull() {
    model::VehicleParams p;
    p.inertia << 3.0003, 3.0003, 1.8563, 0.087, 0.087, 0.01553;
    p.linear_drag << 0.7318, 0.7318, 0.3747, 0.001359, 0.001359, 0.006736;
    p.quadratic_drag << 3.006, 3.006, 36.35, 1.2e-5, 1.2e-5, 0.008206;
    p.restoring_forces = false;
    return p;
  }
  static FilterOptions filterFor(const SensorSuite& s) {
    FilterOptions o;
    o.imu = s.imu.mount;
    o.attitude = s.attitude.mount;
    o.depth = s.depth.mount;
    o.dvl = s.dvl.mount;
    o.fix = s.fix.mount;
    return o;
  }
  explicit Rollout(SensorSuite s, FilterOptions f)
      : plant(hull(), model::AllocMatrix::Zero(6, 1), {0.02, 0.001}), sensors(std::move(s), 0.001), nav(std::move(f)) {}
  explicit Rollout(SensorSuite s) : Rollout(s, filterFor(s)) {}

  NavEstimate step() {
    State next;
    const long long n0 = k * 20;
    ThrustVec u = ThrustVec::Zero(1);
    plant.step(x, u, Vec6::Zero(), &next, [&](int i, const State& xs, const State& xd) {
      sensors.observe(n0 + i, xs, xd);
    });
    x = next;
    ++k;
    return nav.step(static_cast<double>(k) * dt, sensors.deliver(static_cast<double>(k) * dt));
  }
};

SensorSuite suiteWithLevers() {
  SensorSuite s;
  s.seed = 7;
  s.dvl.mount.position_m << 0.05, 0.0, 0.1;
  s.depth.mount.position_m << -0.05, 0.0, 0.02;
  s.fix.mount.position_m << 0.0, 0.0, -0.1;
  return s;
}

TEST(Sensors, RatesLatenciesAndDeterminism) {
  Rollout a(suiteWithLevers()), b(suiteWithLevers());
  SensorFrame total;
  double first_fix_delivered = -1;
  for (int i = 0; i < 100; ++i) {  // 2 s
    State next;
    const long long n0 = a.k * 20;
    a.plant.step(a.x, ThrustVec::Zero(1), Vec6::Zero(), &next,
                 [&](int j, const State& xs, const State& xd) { a.sensors.observe(n0 + j, xs, xd); });
    a.x = next;
    ++a.k;
    const SensorFrame f = a.sensors.deliver(a.k * 0.02);
    if (!f.fix.empty() && first_fix_delivered < 0) first_fix_delivered = a.k * 0.02;
    for (const auto& s : f.imu) total.imu.push_back(s);
    for (const auto& s : f.attitude) total.attitude.push_back(s);
    for (const auto& s : f.depth) total.depth.push_back(s);
    for (const auto& s : f.dvl) total.dvl.push_back(s);
    for (const auto& s : f.fix) total.fix.push_back(s);
  }
  EXPECT_EQ(total.imu.size(), 400u);
  EXPECT_EQ(total.attitude.size(), 100u);
  EXPECT_EQ(total.depth.size(), 40u);
  EXPECT_EQ(total.dvl.size(), 15u);  // 8 Hz, delivered 0.1 s late: the ones measured by 1.9 s
  EXPECT_EQ(total.fix.size(), 1u);    // measured at 1 s, delivered at 1.5 s; the 2 s one is in flight
  EXPECT_NEAR(first_fix_delivered, 1.5, 1e-9);
  EXPECT_NEAR(total.fix[0].t, 1.0, 1e-9);
  // The same seed, the same numbers.
  for (int i = 0; i < 100; ++i) b.step();
  (void)b;
  SensorSimulator c(suiteWithLevers(), 0.001), d(suiteWithLevers(), 0.001);
  EXPECT_EQ(c.gyroBias(), d.gyroBias());
  EXPECT_EQ(c.accelBias(), d.accelBias());
}

TEST(Sensors, AStaticImuMeasuresGravityBiasAndItsNoiseDensity) {
  SensorSuite s;
  s.seed = 3;
  SensorSimulator sim(s, 0.001);
  State x = State::Zero(), xd = State::Zero();
  std::vector<double> az;
  for (long long n = 1; n <= 20000; ++n) sim.observe(n, x, xd);  // 20 s at rest, level
  const SensorFrame f = sim.deliver(20.0);
  ASSERT_EQ(f.imu.size(), 4000u);
  for (const auto& m : f.imu) az.push_back(m.accel(2));
  const double mean = std::accumulate(az.begin(), az.end(), 0.0) / static_cast<double>(az.size());
  double var = 0;
  for (double v : az) var += (v - mean) * (v - mean);
  var /= static_cast<double>(az.size() - 1);
  // Specific force of a vehicle at rest, NED body axes: -g on z, plus the bias.
  EXPECT_NEAR(mean, -9.80665 + sim.accelBias()(2), 0.02);
  EXPECT_NEAR(std::sqrt(var), 0.02 * std::sqrt(200.0), 0.02 * std::sqrt(200.0) * 0.05);
  EXPECT_NEAR(std::abs(sim.gyroBias()(0)), 0.002, 5e-4);  // the turn-on bias plus 20 s of walk
}

TEST(Sensors, OutagesSilenceASensorOnlyAndTheDvlNeedsBottomLock) {
  SensorSuite s;
  s.dvl.bottom_depth_m = 10.0;
  s.dvl.max_altitude_m = 5.0;  // at z = 0 the bottom is 10 m away: no lock
  SensorSimulator a(s, 0.001), b(s, 0.001);
  b.setOutage(SensorKind::kDepth, true);
  State x = State::Zero(), xd = State::Zero();
  for (long long n = 1; n <= 1000; ++n) {
    a.observe(n, x, xd);
    b.observe(n, x, xd);
  }
  const SensorFrame fa = a.deliver(1.0), fb = b.deliver(1.0);
  EXPECT_EQ(fb.depth.size(), 0u);
  EXPECT_EQ(fa.depth.size(), 20u);
  ASSERT_EQ(fa.imu.size(), fb.imu.size());
  for (size_t i = 0; i < fa.imu.size(); ++i) EXPECT_EQ(fa.imu[i].accel, fb.imu[i].accel) << "an outage changed another sensor";
  ASSERT_FALSE(fa.dvl.empty());
  for (const auto& m : fa.dvl) EXPECT_FALSE(m.valid);
}

double wrapped(double a) { return std::atan2(std::sin(a), std::cos(a)); }

TEST(Navigator, ConvergesStaysConsistentAndNeverPublishesANaN) {
  Rollout r(suiteWithLevers());
  r.x.tail<6>() << 0.15, -0.05, 0.02, 0.0, 0.0, 0.03;  // a push: it glides and turns
  double nees_sum = 0, err2 = 0;
  long long n = 0, within = 0;
  for (int i = 0; i < 6000; ++i) {  // 120 s
    const NavEstimate e = r.step();
    ASSERT_TRUE(e.eta.allFinite() && e.nu.allFinite() && e.covariance.allFinite()) << i;
    if (!e.initialised || r.k * r.dt < 20.0) continue;
    Eigen::Vector4d d(r.x(0) - e.eta(0), r.x(1) - e.eta(1), r.x(2) - e.eta(2), wrapped(r.x(5) - e.eta(5)));
    Eigen::Matrix4d p;
    const int idx[4] = {0, 1, 2, 5};
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) p(a, b) = e.covariance(idx[a], idx[b]);
    const double nees = d.dot(p.ldlt().solve(d));
    nees_sum += nees;
    bool in = true;
    for (int a = 0; a < 4; ++a) in = in && std::abs(d(a)) <= 3.0 * std::sqrt(p(a, a));
    within += in ? 1 : 0;
    err2 += d.head<2>().squaredNorm();
    ++n;
    EXPECT_EQ(e.health, NavHealth::kOk) << e.detail << " at " << r.k * r.dt;
  }
  ASSERT_GT(n, 4000);
  const double nees_mean = nees_sum / static_cast<double>(n);
  std::printf("120 s glide: horizontal rms %.3f m, NEES mean %.2f (dim 4), within 3 sigma %.3f\n",
              std::sqrt(err2 / static_cast<double>(n)), nees_mean, static_cast<double>(within) / static_cast<double>(n));
  EXPECT_LT(std::sqrt(err2 / static_cast<double>(n)), 0.3);
  EXPECT_GE(nees_mean, 2.0);
  EXPECT_LE(nees_mean, 8.0);
  EXPECT_GE(static_cast<double>(within) / static_cast<double>(n), 0.95);
}

TEST(Navigator, FixOutliersAreRejectedByTheGateAndCounted) {
  SensorSuite s = suiteWithLevers();
  s.fix.outlier_probability = 0.3;
  Rollout r(s);
  NavEstimate e;
  for (int i = 0; i < 5000; ++i) e = r.step();  // 100 s: ~100 fixes, ~30 outliers of 5 m
  const auto fix = static_cast<size_t>(SensorKind::kFix);
  EXPECT_GE(e.rejected[fix], 15) << "accepted " << e.accepted[fix];
  EXPECT_GE(e.accepted[fix], 50);
  EXPECT_LT(std::hypot(r.x(0) - e.eta(0), r.x(1) - e.eta(1)), 0.6);
}

TEST(Navigator, ALateMeasurementGivesTheSameStateAsOneOnTime) {
  // Two filters see the same samples. One gets every fix in the period it
  // was measured; the other, from t = 10 s on, 0.5 s late (as the USBL
  // delivers it). Each late fix is put at its measurement time and the
  // steps after it applied again with their own measurements, so once it
  // has arrived the two agree to rounding.
  SensorSuite s = suiteWithLevers();
  s.fix.latency_s = 0.0;
  Rollout on_time(s);
  Navigator late(Rollout::filterFor(s));
  std::vector<FixSample> held;
  NavEstimate a, b;
  double worst = 0.0;
  long long compared = 0;
  for (int i = 0; i < 3000; ++i) {  // 60 s
    State next;
    const long long n0 = on_time.k * 20;
    on_time.plant.step(on_time.x, ThrustVec::Zero(1), Vec6::Zero(), &next, [&](int j, const State& xs, const State& xd) {
      on_time.sensors.observe(n0 + j, xs, xd);
    });
    on_time.x = next;
    ++on_time.k;
    const double t = on_time.k * 0.02;
    const SensorFrame f = on_time.sensors.deliver(t);
    a = on_time.nav.step(t, f);
    SensorFrame g = f;
    if (t > 10.0) {
      g.fix.clear();
      for (const auto& m : f.fix) held.push_back(m);
      for (auto it = held.begin(); it != held.end();) {
        if (it->t + 0.5 <= t + 1e-9) {
          g.fix.push_back(*it);
          it = held.erase(it);
        } else {
          ++it;
        }
      }
    }
    b = late.step(t, g);
    if (held.empty() && a.initialised) {
      worst = std::max(worst, (a.eta - b.eta).cwiseAbs().maxCoeff());
      worst = std::max(worst, (a.covariance - b.covariance).cwiseAbs().maxCoeff());
      ++compared;
    }
  }
  EXPECT_GT(b.replayed, 40);
  EXPECT_GT(compared, 1500);  // the steps with no fix in flight
  EXPECT_LT(worst, 1e-9) << "a late fix did not end where the on-time one did";
}

TEST(Navigator, ThroughADvlAndFixOutageItKeepsPredictingItsCovarianceGrowsAndItSaysSo) {
  Rollout r(suiteWithLevers());
  NavEstimate e;
  for (int i = 0; i < 2000; ++i) e = r.step();  // 40 s, converged
  ASSERT_EQ(e.health, NavHealth::kOk) << e.detail;
  const double sigma_before = e.horizontal_sigma_m;
  r.sensors.setOutage(SensorKind::kDvl, true);
  r.sensors.setOutage(SensorKind::kFix, true);
  double last = sigma_before;
  for (int i = 1; i <= 1500; ++i) {  // 30 s on the IMU, attitude and depth alone
    e = r.step();
    ASSERT_TRUE(e.eta.allFinite());
    if (i % 250 == 0) {  // every 5 s: the horizontal uncertainty only grows
      EXPECT_GT(e.horizontal_sigma_m, last) << "at " << i * 0.02 << " s of the outage";
      std::printf("outage %4.1f s: horizontal sigma %.3f m\n", i * 0.02, e.horizontal_sigma_m);
      last = e.horizontal_sigma_m;
    }
  }
  EXPECT_GT(e.horizontal_sigma_m, 2.0 * sigma_before);
  EXPECT_NE(e.health, NavHealth::kOk);
  EXPECT_NE(e.detail.find("dvl"), std::string::npos) << e.detail;
  EXPECT_NE(e.detail.find("fix"), std::string::npos) << e.detail;
  // Back: it recovers.
  r.sensors.setOutage(SensorKind::kDvl, false);
  r.sensors.setOutage(SensorKind::kFix, false);
  for (int i = 0; i < 1500; ++i) e = r.step();
  EXPECT_EQ(e.health, NavHealth::kOk) << e.detail;
  EXPECT_LT(std::hypot(r.x(0) - e.eta(0), r.x(1) - e.eta(1)), 0.6);
}

}  // namespace
}  // namespace holdfast::nav
