// The navigation filter (issue #11; docs/navigation.md, "The filter"): an
// error-state extended Kalman filter driven by the IMU and aided by the
// attitude reference, the depth sensor, the DVL and the position fix.
//
// Nominal state: position p and velocity v (NED), attitude q (body to NED),
// gyro and accelerometer biases, the attitude reference's heading bias and
// the fix's slowly varying (Gauss-Markov) horizontal error. Error state (18):
//   [dp 0..2, dv 3..5, dtheta 6..8 (NED: R = Exp(dtheta) R_hat), dbg 9..11,
//    dba 12..14, dbh 15, dbf 16..17].
// A measurement is used at its measurement time: the filter keeps the last
// `history_s` of IMU steps (state, covariance and the IMU sample), applies a
// late measurement at the step it belongs to and propagates again to now
// with the stored IMU samples, so a 0.5 s old fix updates the state as if it
// had arrived on time. Each update is gated on its normalised innovation
// squared (NIS, chi-square at `gate_probability`); every rejection is
// counted. Pure: no clocks, no I/O.
#pragma once

#include <array>
#include <deque>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/nav/sensors.h"

namespace holdfast::nav {

inline constexpr int kErrorStates = 18;
using ErrorCov = Eigen::Matrix<double, kErrorStates, kErrorStates>;
using Cov12 = Eigen::Matrix<double, 12, 12>;

struct FilterOptions {
  // What the filter is told about its sensors (their datasheets) and mounts.
  // Effects it is not told about (the DVL's scale error, the attitude
  // reference's constant heading bias beyond its prior, fix outliers) are
  // left to the state it estimates and to the gates.
  double imu_rate_hz = 200.0;
  double gyro_noise_density = 1e-3;        // rad/s/sqrt(Hz)
  double gyro_bias_walk_density = 1e-5;    // rad/s^2/sqrt(Hz)
  double accel_noise_density = 0.02;       // m/s^2/sqrt(Hz)
  double accel_bias_walk_density = 1e-4;   // m/s^3/sqrt(Hz): turn-on bias treated as a slow walk
  double initial_velocity_sigma_m_s = 0.3;
  double initial_gyro_bias_sigma_rad_s = 0.004;
  double initial_accel_bias_sigma_m_s2 = 0.04;
  double roll_pitch_sigma_rad = 0.2 * 3.141592653589793 / 180.0;
  double heading_sigma_rad = 1.5 * 3.141592653589793 / 180.0;
  double heading_bias_sigma_rad = 2.0 * 3.141592653589793 / 180.0;  // prior of the heading bias state
  double depth_sigma_m = 0.005;            // plus resolution / sqrt(12)
  double depth_resolution_m = 0.002;
  double dvl_sigma_floor_m_s = 0.003;      // a sample's own sigma is used, never below this
  double fix_sigma_m = 0.3;
  double fix_gm_sigma_m = 0.15;
  double fix_gm_time_constant_s = 30.0;
  Mount imu, attitude, depth, dvl, fix;
  double gate_probability = 0.999;         // NIS gate: chi-square quantile per measurement dimension
  // A sensor is stale when nothing of it was accepted for this long.
  std::array<double, kSensorKinds> stale_after_s = {0.1, 0.5, 1.0, 2.0, 5.0};
  double history_s = 2.0;                  // how late a measurement may be and still be used
  double dvl_init_wait_s = 2.0;            // initialise without a DVL velocity after this long without a lock
  double max_horizontal_sigma_m = 2.0;     // above: unhealthy (position no longer usable)
};

enum class NavHealth { kInitialising = 0, kOk = 1, kDegraded = 2, kUnhealthy = 3 };
const char* toString(NavHealth h);

struct NavEstimate {
  double t = 0.0;
  bool initialised = false;
  Vec6 eta = Vec6::Zero();                 // x, y, z (NED), phi, theta, psi
  Vec6 nu = Vec6::Zero();                  // body velocity and rate
  Cov12 covariance = Cov12::Zero();        // of (eta, nu)
  NavHealth health = NavHealth::kInitialising;
  std::string detail;                      // why not OK
  std::array<double, kSensorKinds> age_s{};        // since the last accepted sample (-1: never)
  std::array<long long, kSensorKinds> accepted{};  // since start
  std::array<long long, kSensorKinds> rejected{};  // by the NIS gate, since start
  long long too_old = 0;                   // older than history_s: dropped
  long long out_of_order = 0;              // IMU samples not newer than the last
  long long resets = 0;                    // re-initialisations after a non-finite state
  long long replayed = 0;                  // late measurements applied in their place (steps replayed)
  Vec3 gyro_bias = Vec3::Zero(), accel_bias = Vec3::Zero();
  double heading_bias = 0.0;
  double horizontal_sigma_m = 0.0;
};

// chi-square quantile for 1..6 degrees of freedom at probability p (0.99, 0.999 or 0.9999).
double chiSquareGate(int dof, double p);

class Navigator {
 public:
  explicit Navigator(FilterOptions options);
  // Processes what arrived over one control period, ordered by measurement
  // time (IMU first at equal times), and returns the estimate at `t`.
  NavEstimate step(double t, const SensorFrame& frame);
  // Propagation over one IMU sample, for benchmarks: the cost per sample.
  void propagateOnly(const ImuSample& s);
  const FilterOptions& options() const { return o_; }
  bool initialised() const { return initialised_; }

 private:
  struct Nominal {
    Vec3 p = Vec3::Zero(), v = Vec3::Zero();
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    Vec3 bg = Vec3::Zero(), ba = Vec3::Zero();
    double bh = 0.0;
    Eigen::Vector2d bf = Eigen::Vector2d::Zero();
  };
  // A measurement kept with the IMU step it belongs to, so that a late one
  // can be put in its place and everything after it applied again.
  struct Meas {
    double t = 0.0;
    SensorKind kind = SensorKind::kAttitude;
    AttitudeSample attitude;
    DepthSample depth;
    DvlSample dvl;
    FixSample fix;
  };
  struct Entry {
    double t = 0.0;
    Nominal prior_x;        // after the propagation to t
    ErrorCov prior_P = ErrorCov::Identity();
    Nominal x;              // after the measurements of this step
    ErrorCov P = ErrorCov::Identity();
    ImuSample imu;          // the sample that propagated to this entry
    Vec3 omega = Vec3::Zero();  // body rate from it, bias removed
    std::vector<Meas> meas;     // in (time, kind) order
  };
  struct Item {
    double t;
    int order;  // IMU first, then by kind
    size_t index;
  };

  Entry propagate(const Entry& from, const ImuSample& s) const;
  void processImu(const ImuSample& s);
  void measure(const Meas& m);
  // Applies one measurement to e's posterior; `count`: the first time it is seen.
  bool apply(Entry* e, const Meas& m, bool count);
  // e's posterior from its prior and all its measurements again; only the
  // one at index `counted` is counted. Returns whether that one was accepted.
  bool reapply(Entry* e, size_t counted = static_cast<size_t>(-1));
  template <int M>
  bool update(Entry* e, const Eigen::Matrix<double, M, 1>& r, const Eigen::Matrix<double, M, kErrorStates>& h,
              const Eigen::Matrix<double, M, M>& noise, SensorKind kind, bool count);
  bool applyAttitude(Entry* e, const AttitudeSample& m, bool count);
  bool applyDepth(Entry* e, const DepthSample& m, bool count);
  bool applyDvl(Entry* e, const DvlSample& m, bool count);
  bool applyFix(Entry* e, const FixSample& m, bool count);
  void tryInitialise();
  NavEstimate estimate(double t);

  FilterOptions o_;
  bool initialised_ = false;
  std::deque<Entry> history_;
  // Before initialisation: the latest of each aiding sample.
  bool have_att_ = false, have_depth_ = false, have_fix_ = false, have_dvl_ = false;
  AttitudeSample first_att_;
  DvlSample first_dvl_;
  DepthSample first_depth_;
  FixSample first_fix_;
  ImuSample last_imu_;
  bool have_imu_ = false;
  std::array<double, kSensorKinds> last_accepted_t_;
  NavEstimate counters_;
  Vec3 rate_sum_ = Vec3::Zero();
  int rate_count_ = 0;
  NavEstimate last_good_;
};

}  // namespace holdfast::nav
