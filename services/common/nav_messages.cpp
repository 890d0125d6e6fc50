#include "services/common/nav_messages.h"

#include <algorithm>
#include <cmath>

namespace holdfast::service {

namespace {

template <size_t N>
void put3(std::array<double, N>& a, const nav::Vec3& v) {
  for (int i = 0; i < 3; ++i) a[static_cast<size_t>(i)] = v(i);
}

template <size_t N>
nav::Vec3 vec3(const std::array<double, N>& a) {
  return nav::Vec3(a[0], a[1], a[2]);
}

}  // namespace

SensorMessages toMessages(const nav::SensorFrame& f, long long step, double t) {
  SensorMessages m;
  for (const auto& s : f.imu) {
    msg::Imu x;
    x.step(step);
    x.sim_time_s(t);
    x.measured_time_s(s.t);
    x.valid(true);
    put3(x.gyro(), s.gyro);
    put3(x.accel(), s.accel);
    m.imu.push_back(x);
  }
  for (const auto& s : f.attitude) {
    msg::Attitude x;
    x.step(step);
    x.sim_time_s(t);
    x.measured_time_s(s.t);
    x.valid(true);
    put3(x.rpy(), s.rpy);
    m.attitude.push_back(x);
  }
  for (const auto& s : f.depth) {
    msg::Depth x;
    x.step(step);
    x.sim_time_s(t);
    x.measured_time_s(s.t);
    x.valid(true);
    x.pressure_pa(s.pressure_pa);
    x.depth_m(s.depth_m);
    m.depth.push_back(x);
  }
  for (const auto& s : f.dvl) {
    msg::Dvl x;
    x.step(step);
    x.sim_time_s(t);
    x.measured_time_s(s.t);
    x.valid(s.valid);
    put3(x.velocity(), s.velocity);
    x.covariance().fill(0.0);
    for (int i = 0; i < 3; ++i) x.covariance()[static_cast<size_t>(4 * i)] = s.sigma_m_s * s.sigma_m_s;
    x.figure_of_merit(s.sigma_m_s);
    x.altitude_m(s.altitude_m);
    m.dvl.push_back(x);
  }
  for (const auto& s : f.fix) {
    msg::PositionFix x;
    x.step(step);
    x.sim_time_s(t);
    x.measured_time_s(s.t);
    x.valid(true);
    put3(x.position(), s.position);
    x.sigma_m(s.sigma_m);
    m.fix.push_back(x);
  }
  m.sync.step(step);
  m.sync.sim_time_s(t);
  m.sync.imu(static_cast<unsigned>(m.imu.size()));
  m.sync.attitude(static_cast<unsigned>(m.attitude.size()));
  m.sync.depth(static_cast<unsigned>(m.depth.size()));
  m.sync.dvl(static_cast<unsigned>(m.dvl.size()));
  m.sync.fix(static_cast<unsigned>(m.fix.size()));
  return m;
}

void addToFrame(const msg::Imu& m, nav::SensorFrame* f) {
  if (!m.valid()) return;
  f->imu.push_back({m.measured_time_s(), vec3(m.gyro()), vec3(m.accel())});
}
void addToFrame(const msg::Attitude& m, nav::SensorFrame* f) {
  if (!m.valid()) return;
  f->attitude.push_back({m.measured_time_s(), vec3(m.rpy())});
}
void addToFrame(const msg::Depth& m, nav::SensorFrame* f) {
  if (!m.valid()) return;
  f->depth.push_back({m.measured_time_s(), m.pressure_pa(), m.depth_m()});
}
void addToFrame(const msg::Dvl& m, nav::SensorFrame* f) {
  nav::DvlSample s;
  s.t = m.measured_time_s();
  s.valid = m.valid();
  s.velocity = vec3(m.velocity());
  s.sigma_m_s = m.figure_of_merit();
  s.altitude_m = m.altitude_m();
  f->dvl.push_back(s);
}
void addToFrame(const msg::PositionFix& m, nav::SensorFrame* f) {
  if (!m.valid()) return;
  f->fix.push_back({m.measured_time_s(), vec3(m.position()), m.sigma_m()});
}

msg::NavigationState toMessage(const nav::NavEstimate& e, long long step) {
  msg::NavigationState m;
  m.step(step);
  m.sim_time_s(e.t);
  m.initialised(e.initialised);
  put(m.eta(), e.eta);
  put(m.nu(), e.nu);
  for (int r = 0; r < 12; ++r) {
    for (int c = 0; c < 12; ++c) m.covariance()[static_cast<size_t>(12 * r + c)] = e.covariance(r, c);
  }
  m.health(static_cast<unsigned char>(e.health));
  m.detail(e.detail.substr(0, 95));
  for (int k = 0; k < nav::kSensorKinds; ++k) {
    m.age_s()[static_cast<size_t>(k)] = e.age_s[static_cast<size_t>(k)];
    m.accepted()[static_cast<size_t>(k)] = e.accepted[static_cast<size_t>(k)];
    m.rejected()[static_cast<size_t>(k)] = e.rejected[static_cast<size_t>(k)];
  }
  put3(m.gyro_bias(), e.gyro_bias);
  put3(m.accel_bias(), e.accel_bias);
  m.heading_bias(e.heading_bias);
  m.horizontal_sigma_m(e.horizontal_sigma_m);
  return m;
}

msg::NavigationState truthMessage(const msg::VehicleState& s) {
  msg::NavigationState m;
  m.step(s.step());
  m.sim_time_s(s.sim_time_s());
  m.initialised(true);
  m.eta(s.eta());
  m.nu(s.nu());
  m.covariance().fill(0.0);
  m.health(static_cast<unsigned char>(nav::NavHealth::kOk));
  m.age_s().fill(0.0);
  m.state_stamp_ns(s.stamp_ns());
  return m;
}

State stateOf(const msg::NavigationState& m) {
  State x;
  for (int i = 0; i < 6; ++i) {
    x(i) = m.eta()[static_cast<size_t>(i)];
    x(6 + i) = m.nu()[static_cast<size_t>(i)];
  }
  return x;
}

nav::Cov12 covarianceOf(const msg::NavigationState& m) {
  nav::Cov12 c;
  for (int r = 0; r < 12; ++r) {
    for (int k = 0; k < 12; ++k) c(r, k) = m.covariance()[static_cast<size_t>(12 * r + k)];
  }
  return c;
}

}  // namespace holdfast::service
