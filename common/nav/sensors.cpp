#include "common/nav/sensors.h"

#include <algorithm>
#include <cmath>

#include "common/model/dynamics.h"

namespace holdfast::nav {

namespace {

constexpr double kGravity = 9.80665;  // m/s^2, also the filter's

double wrap(double a) { return model::wrapAngle(a); }

// Whole internal steps in `seconds`, or -1 when it is not (close to) whole.
long long wholeSteps(double seconds, double h) {
  const double n = seconds / h;
  const double r = std::round(n);
  return std::abs(n - r) < 1e-6 * std::max(1.0, r) ? static_cast<long long>(r) : -1;
}

}  // namespace

const char* toString(SensorKind k) {
  switch (k) {
    case SensorKind::kImu: return "imu";
    case SensorKind::kAttitude: return "attitude";
    case SensorKind::kDepth: return "depth";
    case SensorKind::kDvl: return "dvl";
    case SensorKind::kFix: return "fix";
  }
  return "?";
}

bool parseSensorKind(const std::string& s, SensorKind* out) {
  for (int i = 0; i < kSensorKinds; ++i) {
    if (s == toString(static_cast<SensorKind>(i))) {
      *out = static_cast<SensorKind>(i);
      return true;
    }
  }
  return false;
}

Vec3 eulerOf(const Mat3& r) {
  return Vec3(std::atan2(r(2, 1), r(2, 2)), -std::asin(std::clamp(r(2, 0), -1.0, 1.0)), std::atan2(r(1, 0), r(0, 0)));
}

std::string suiteProblem(const SensorSuite& s, double h) {
  const struct {
    const char* name;
    double rate;
  } rates[] = {{"imu.rate_hz", s.imu.rate_hz}, {"attitude.rate_hz", s.attitude.rate_hz},
               {"depth.rate_hz", s.depth.rate_hz}, {"dvl.rate_hz", s.dvl.rate_hz}, {"fix.rate_hz", s.fix.rate_hz}};
  for (const auto& r : rates) {
    if (!(r.rate > 0.0) || wholeSteps(1.0 / r.rate, h) < 1) {
      return std::string(r.name) + " = " + std::to_string(r.rate) + ": its period must be a whole number of the plant's " +
             std::to_string(h * 1e3) + " ms internal steps";
    }
  }
  if (wholeSteps(s.dvl.delay_s, h) < 0) return "dvl.delay_s = " + std::to_string(s.dvl.delay_s) + ": not a whole number of internal steps";
  if (wholeSteps(s.fix.latency_s, h) < 0) return "fix.latency_s = " + std::to_string(s.fix.latency_s) + ": not a whole number of internal steps";
  if (!(s.dvl.min_altitude_m < s.dvl.max_altitude_m)) return "dvl.min_altitude_m must be below dvl.max_altitude_m";
  if (!(s.fix.outlier_probability >= 0.0 && s.fix.outlier_probability <= 1.0)) return "fix.outlier_probability must be in 0..1";
  return "";
}

SensorSimulator::SensorSimulator(SensorSuite suite, double internal_step_s)
    : suite_(std::move(suite)), h_(internal_step_s), rng_(suite_.seed) {
  imu_every_ = every(suite_.imu.rate_hz);
  attitude_every_ = every(suite_.attitude.rate_hz);
  depth_every_ = every(suite_.depth.rate_hz);
  dvl_every_ = every(suite_.dvl.rate_hz);
  fix_every_ = every(suite_.fix.rate_hz);
  dvl_delay_n_ = std::max(0LL, wholeSteps(suite_.dvl.delay_s, h_));
  fix_delay_n_ = std::max(0LL, wholeSteps(suite_.fix.latency_s, h_));
  // Turn-on biases: the configured magnitude on each axis, with a random sign.
  for (int i = 0; i < 3; ++i) gyro_bias_(i) = (rng_.uniform() < 0.5 ? -1.0 : 1.0) * suite_.imu.gyro_bias_rad_s;
  for (int i = 0; i < 3; ++i) accel_bias_(i) = (rng_.uniform() < 0.5 ? -1.0 : 1.0) * suite_.imu.accel_bias_m_s2;
  // The fix's Gauss-Markov error starts stationary.
  fix_gm_x_ = suite_.fix.gm_sigma_m * rng_.gaussian();
  fix_gm_y_ = suite_.fix.gm_sigma_m * rng_.gaussian();
}

long long SensorSimulator::every(double rate_hz) const { return std::max(1LL, wholeSteps(1.0 / rate_hz, h_)); }

Vec3 SensorSimulator::gaussian3() {
  const double a = rng_.gaussian(), b = rng_.gaussian(), c = rng_.gaussian();
  return Vec3(a, b, c);
}

void SensorSimulator::observe(long long n, const State& x, const State& xdot) {
  if (n <= 0) return;
  const double t = static_cast<double>(n) * h_;
  const Mat3 r = model::rotation(x(3), x(4), x(5));
  const Vec3 p = x.head<3>(), v = x.segment<3>(6), w = x.segment<3>(9);
  const Vec3 vdot = xdot.segment<3>(6), wdot = xdot.segment<3>(9);
  // Every sensor draws its noise whether or not it is in an outage, so an
  // injected outage does not change what the others measure.
  if (n % imu_every_ == 0) {
    const ImuSpec& s = suite_.imu;
    const double dt = 1.0 / s.rate_hz;
    const Vec3& lever = s.mount.position_m;
    // Specific force at the IMU: the acceleration of that point (body
    // frame) minus gravity; nu_dot is the body-frame derivative, so the
    // transport term w x v completes the origin's acceleration.
    const Vec3 a_origin = vdot + w.cross(v);
    const Vec3 a_imu = a_origin + wdot.cross(lever) + w.cross(w.cross(lever));
    const Vec3 f_body = a_imu - r.transpose() * Vec3(0.0, 0.0, kGravity);
    gyro_bias_ += s.gyro_bias_walk_density * std::sqrt(dt) * gaussian3();
    const Vec3 ng = gaussian3(), na = gaussian3();
    ImuSample m;
    m.t = t;
    m.gyro = s.mount.rotation.transpose() * w + gyro_bias_ + s.gyro_noise_density * std::sqrt(s.rate_hz) * ng;
    m.accel = s.mount.rotation.transpose() * f_body + accel_bias_ + s.accel_noise_density * std::sqrt(s.rate_hz) * na;
    if (!outage(SensorKind::kImu)) imu_.push_back({n, m});
  }
  if (n % attitude_every_ == 0) {
    const AttitudeSpec& s = suite_.attitude;
    const Vec3 rpy = eulerOf(r * s.mount.rotation);
    const Vec3 noise = gaussian3();
    AttitudeSample m;
    m.t = t;
    m.rpy = Vec3(wrap(rpy(0) + s.roll_pitch_sigma_rad * noise(0)), rpy(1) + s.roll_pitch_sigma_rad * noise(1),
                 wrap(rpy(2) + s.heading_bias_rad + s.heading_sigma_rad * noise(2)));
    if (!outage(SensorKind::kAttitude)) attitude_.push_back({n, m});
  }
  if (n % depth_every_ == 0) {
    const DepthSpec& s = suite_.depth;
    const double z = p(2) + (r * s.mount.position_m)(2);
    const double rho_g = s.water_density_kg_m3 * kGravity;
    DepthSample m;
    m.t = t;
    m.pressure_pa = s.surface_pressure_pa + rho_g * (z + s.sigma_m * rng_.gaussian());
    m.depth_m = std::round((m.pressure_pa - s.surface_pressure_pa) / rho_g / s.resolution_m) * s.resolution_m;
    if (!outage(SensorKind::kDepth)) depth_.push_back({n, m});
  }
  if (n % dvl_every_ == 0) {
    const DvlSpec& s = suite_.dvl;
    const Vec3 at = v + w.cross(s.mount.position_m);
    DvlSample m;
    m.t = t;
    m.altitude_m = s.bottom_depth_m - (p(2) + (r * s.mount.position_m)(2));
    m.valid = m.altitude_m >= s.min_altitude_m && m.altitude_m <= s.max_altitude_m;
    m.velocity = (1.0 + s.scale_error) * (s.mount.rotation.transpose() * at) + s.sigma_m_s * gaussian3();
    m.sigma_m_s = s.sigma_m_s;
    if (!m.valid) m.velocity.setZero();
    if (!outage(SensorKind::kDvl)) dvl_.push_back({n + dvl_delay_n_, m});
  }
  if (n % fix_every_ == 0) {
    const FixSpec& s = suite_.fix;
    const double a = std::exp(-1.0 / (s.rate_hz * s.gm_time_constant_s));
    const double q = s.gm_sigma_m * std::sqrt(1.0 - a * a);
    fix_gm_x_ = a * fix_gm_x_ + q * rng_.gaussian();
    fix_gm_y_ = a * fix_gm_y_ + q * rng_.gaussian();
    const Vec3 white = gaussian3();
    const bool outlier = rng_.uniform() < s.outlier_probability || fix_outliers_;
    const double sx = rng_.uniform() < 0.5 ? -1.0 : 1.0, sy = rng_.uniform() < 0.5 ? -1.0 : 1.0;
    FixSample m;
    m.t = t;
    m.position = p + r * s.mount.position_m +
                 Vec3(fix_gm_x_ + s.sigma_m * white(0), fix_gm_y_ + s.sigma_m * white(1), s.sigma_m * white(2));
    if (outlier) m.position += Vec3(sx * s.outlier_m, sy * s.outlier_m, 0.0);
    m.sigma_m = s.sigma_m;
    if (!outage(SensorKind::kFix)) fix_.push_back({n + fix_delay_n_, m});
  }
}

SensorFrame SensorSimulator::deliver(double t) {
  const long long now = std::llround(t / h_);
  SensorFrame f;
  const auto take = [now](auto& queue, auto& out) {
    while (!queue.empty() && queue.front().deliver_n <= now) {
      out.push_back(queue.front().sample);
      queue.pop_front();
    }
  };
  take(imu_, f.imu);
  take(attitude_, f.attitude);
  take(depth_, f.depth);
  take(dvl_, f.dvl);
  take(fix_, f.fix);
  return f;
}

}  // namespace holdfast::nav
