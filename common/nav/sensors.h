// Simulated sensors (issue #11; docs/navigation.md, "Sensors"): an IMU, an
// attitude and heading reference (AHRS), a pressure depth sensor, a Doppler
// velocity log (DVL) and an acoustic position fix (USBL), each with its
// mounting (lever arm and rotation), rate, noise, biases and latency, drawn
// from one seeded source so a run is reproducible. The plant calls observe()
// at every internal step with the true state and its derivative; deliver()
// hands out what has reached the vehicle computer by a time, in measurement
// time order. Pure: no clocks, no I/O; times are simulated seconds, kept as
// integer internal-step counts so that rates and latencies are exact.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "common/model/rng.h"
#include "common/model/types.h"

namespace holdfast::nav {

using model::Mat3;
using model::State;
using model::Vec3;
using model::Vec6;

enum class SensorKind { kImu = 0, kAttitude = 1, kDepth = 2, kDvl = 3, kFix = 4 };
inline constexpr int kSensorKinds = 5;
const char* toString(SensorKind k);
bool parseSensorKind(const std::string& s, SensorKind* out);

// Where a sensor sits: its origin in the body frame, and the rotation from
// its own axes to the body's (v_body = rotation * v_sensor).
struct Mount {
  Vec3 position_m = Vec3::Zero();
  Mat3 rotation = Mat3::Identity();
};

struct ImuSpec {
  double rate_hz = 200.0;
  double gyro_noise_density = 1e-3;       // rad/s/sqrt(Hz)
  double gyro_bias_walk_density = 1e-5;   // rad/s^2/sqrt(Hz)
  double gyro_bias_rad_s = 0.002;         // turn-on bias per axis (random sign)
  double accel_noise_density = 0.02;      // m/s^2/sqrt(Hz)
  double accel_bias_m_s2 = 0.02;          // turn-on bias per axis (random sign)
  Mount mount;
};

struct AttitudeSpec {
  double rate_hz = 50.0;
  double roll_pitch_sigma_rad = 0.2 * 3.141592653589793 / 180.0;
  double heading_sigma_rad = 1.5 * 3.141592653589793 / 180.0;
  double heading_bias_rad = 1.0 * 3.141592653589793 / 180.0;  // constant
  Mount mount;
};

struct DepthSpec {
  double rate_hz = 20.0;
  double sigma_m = 0.005;
  double resolution_m = 0.002;
  double water_density_kg_m3 = 1025.0;
  double surface_pressure_pa = 101325.0;
  Mount mount;
};

struct DvlSpec {
  double rate_hz = 8.0;
  double sigma_m_s = 0.005;
  double scale_error = 0.002;        // relative, unknown to the filter
  double min_altitude_m = 0.05;
  double max_altitude_m = 50.0;
  double delay_s = 0.1;              // delivery after the measurement
  double bottom_depth_m = 30.0;      // the seabed under the vehicle (altitude = bottom - depth)
  Mount mount;
};

struct FixSpec {
  double rate_hz = 1.0;
  double sigma_m = 0.3;              // white, per horizontal axis
  double gm_sigma_m = 0.15;          // Gauss-Markov part, per horizontal axis
  double gm_time_constant_s = 30.0;
  double latency_s = 0.5;
  double outlier_probability = 0.01;
  double outlier_m = 5.0;            // added on each horizontal axis, random sign
  Mount mount;
};

struct SensorSuite {
  std::string name = "realistic";
  ImuSpec imu;
  AttitudeSpec attitude;
  DepthSpec depth;
  DvlSpec dvl;
  FixSpec fix;
  std::uint64_t seed = 1;
};

// Samples, as the drivers of real sensors report them (in the sensor's axes).
struct ImuSample {
  double t = 0.0;                    // measurement time, s
  Vec3 gyro = Vec3::Zero();          // rad/s
  Vec3 accel = Vec3::Zero();         // specific force, m/s^2
};
struct AttitudeSample {
  double t = 0.0;
  Vec3 rpy = Vec3::Zero();           // roll, pitch, heading of the sensor's axes, rad (zyx)
};
struct DepthSample {
  double t = 0.0;
  double pressure_pa = 0.0;
  double depth_m = 0.0;              // from the pressure with the configured density, quantised
};
struct DvlSample {
  double t = 0.0;
  bool valid = false;                // bottom lock: altitude inside the DVL's range
  Vec3 velocity = Vec3::Zero();      // m/s, sensor axes
  double sigma_m_s = 0.0;            // figure of merit: its own one-sigma per axis
  double altitude_m = 0.0;
};
struct FixSample {
  double t = 0.0;
  Vec3 position = Vec3::Zero();      // NED of the transponder, m (z as reported, not used)
  double sigma_m = 0.0;              // the fix's own one-sigma per horizontal axis
};

// What reached the vehicle computer over one control period.
struct SensorFrame {
  std::vector<ImuSample> imu;
  std::vector<AttitudeSample> attitude;
  std::vector<DepthSample> depth;
  std::vector<DvlSample> dvl;
  std::vector<FixSample> fix;
  size_t size() const { return imu.size() + attitude.size() + depth.size() + dvl.size() + fix.size(); }
};

// Why a suite cannot run at this internal step (a rate that is not a whole
// number of steps, a negative sigma, ...), or empty.
std::string suiteProblem(const SensorSuite& s, double internal_step_s);

class SensorSimulator {
 public:
  SensorSimulator(SensorSuite suite, double internal_step_s);
  // The truth at internal step `n` (t = n h): state and derivative.
  void observe(long long n, const State& x, const State& xdot);
  // Everything delivered by time t (>= its measurement time + latency), oldest first.
  SensorFrame deliver(double t);
  // A sensor that stops (outage on) or comes back (off); an IMU outage stops it too.
  void setOutage(SensorKind k, bool out) { outage_[static_cast<int>(k)] = out; }
  bool outage(SensorKind k) const { return outage_[static_cast<int>(k)]; }
  // A burst of fix outliers: while on, every fix is an outlier.
  void setFixOutliers(bool on) { fix_outliers_ = on; }
  const SensorSuite& suite() const { return suite_; }
  // The biases drawn at start (the truth the filter estimates).
  const Vec3& gyroBias() const { return gyro_bias_; }
  const Vec3& accelBias() const { return accel_bias_; }

 private:
  template <typename S>
  struct Pending {
    long long deliver_n;
    S sample;
  };
  long long every(double rate_hz) const;
  Vec3 gaussian3();

  SensorSuite suite_;
  double h_;
  model::GaussianRng rng_;
  bool outage_[kSensorKinds] = {false, false, false, false, false};
  bool fix_outliers_ = false;
  Vec3 gyro_bias_ = Vec3::Zero(), accel_bias_ = Vec3::Zero();
  double fix_gm_x_ = 0.0, fix_gm_y_ = 0.0;
  long long imu_every_, attitude_every_, depth_every_, dvl_every_, fix_every_;
  long long dvl_delay_n_, fix_delay_n_;
  std::deque<Pending<ImuSample>> imu_;
  std::deque<Pending<AttitudeSample>> attitude_;
  std::deque<Pending<DepthSample>> depth_;
  std::deque<Pending<DvlSample>> dvl_;
  std::deque<Pending<FixSample>> fix_;
};

// Roll, pitch and yaw (zyx) of a rotation matrix.
Vec3 eulerOf(const Mat3& r);

}  // namespace holdfast::nav
