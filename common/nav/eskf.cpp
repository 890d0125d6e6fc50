#include "common/nav/eskf.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

#include "common/model/dynamics.h"

namespace holdfast::nav {

namespace {

constexpr double kGravity = 9.80665;
constexpr double kEps = 1e-9;

Mat3 skew(const Vec3& a) {
  Mat3 s;
  s << 0.0, -a(2), a(1), a(2), 0.0, -a(0), -a(1), a(0), 0.0;
  return s;
}

Eigen::Quaterniond expRotation(const Vec3& w) {
  const double angle = w.norm();
  if (angle < 1e-12) return Eigen::Quaterniond(1.0, 0.5 * w(0), 0.5 * w(1), 0.5 * w(2)).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, w / angle));
}

Vec3 logRotation(const Mat3& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}

Mat3 rotZ(double a) {
  Mat3 r;
  r << std::cos(a), -std::sin(a), 0.0, std::sin(a), std::cos(a), 0.0, 0.0, 0.0, 1.0;
  return r;
}

// State indices.
constexpr int P = 0, V = 3, TH = 6, BG = 9, BA = 12, BH = 15, BF = 16;

}  // namespace

const char* toString(NavHealth h) {
  switch (h) {
    case NavHealth::kInitialising: return "INITIALISING";
    case NavHealth::kOk: return "OK";
    case NavHealth::kDegraded: return "DEGRADED";
    case NavHealth::kUnhealthy: return "UNHEALTHY";
  }
  return "?";
}

double chiSquareGate(int dof, double p) {
  static const double q99[] = {6.635, 9.210, 11.345, 13.277, 15.086, 16.812};
  static const double q999[] = {10.828, 13.816, 16.266, 18.467, 20.515, 22.458};
  static const double q9999[] = {15.137, 18.421, 21.108, 23.513, 25.745, 27.856};
  const int i = std::clamp(dof, 1, 6) - 1;
  if (p >= 0.99995) return q9999[i];
  if (p >= 0.9995) return q999[i] + (q9999[i] - q999[i]) * (p - 0.999) / 0.0009;
  if (p >= 0.999) return q999[i];
  return q99[i];
}

Navigator::Navigator(FilterOptions options) : o_(std::move(options)) {
  last_accepted_t_.fill(-std::numeric_limits<double>::infinity());
}

Navigator::Entry Navigator::propagate(const Entry& from, const ImuSample& s) const {
  Entry to;
  to.t = s.t;
  to.imu = s;
  const double dt = s.t - from.t;
  const Nominal& x = from.x;
  const Mat3& rm = o_.imu.rotation;
  // The IMU reports point samples: integrate with the mean of the rate and
  // of the specific force at both ends (second order). With the end value
  // alone the 2.7 rad/s yaw of the approach left a 3 degree heading error
  // that the DVL then made the filter believe (NEES 28 over 300 s).
  const auto rate = [&](const ImuSample& m) { return Vec3(rm * (m.gyro - x.bg)); };
  const auto force = [&](const ImuSample& m, const Vec3& w) {
    return Vec3(rm * (m.accel - x.ba) - w.cross(w.cross(o_.imu.position_m)));
  };
  const Vec3 w0 = rate(from.imu), w1 = rate(s);
  const Vec3 w = 0.5 * (w0 + w1);
  const Mat3 r = x.q.toRotationMatrix();
  const Eigen::Quaterniond q1 = (x.q * expRotation(w * dt)).normalized();
  const Vec3 rf0 = r * force(from.imu, w0), rf1 = q1.toRotationMatrix() * force(s, w1);
  const Vec3 rf = 0.5 * (rf0 + rf1);
  const Vec3 a = rf + Vec3(0.0, 0.0, kGravity);
  to.omega = w1;
  to.prior_x = x;
  to.prior_x.p = x.p + x.v * dt + 0.5 * a * dt * dt;
  to.prior_x.v = x.v + a * dt;
  to.prior_x.q = q1;
  const double decay = std::exp(-dt / o_.fix_gm_time_constant_s);
  to.prior_x.bf = x.bf * decay;
  to.x = to.prior_x;

  // P <- F P F^T + Q with F = I plus five blocks (18 x 18 dense would be
  // 12k multiply-adds per IMU sample; by blocks about a tenth of that).
  const Mat3 a_vth = -skew(rf) * dt, a_vba = -r * rm * dt, a_thbg = -r * rm * dt;
  const ErrorCov& p0 = from.P;
  ErrorCov p1 = p0;  // F P
  p1.middleRows<3>(P) += dt * p0.middleRows<3>(V);
  p1.middleRows<3>(V) += a_vth * p0.middleRows<3>(TH) + a_vba * p0.middleRows<3>(BA);
  p1.middleRows<3>(TH) += a_thbg * p0.middleRows<3>(BG);
  p1.middleRows<2>(BF) *= decay;
  ErrorCov p2 = p1;  // (F P) F^T
  p2.middleCols<3>(P) += dt * p1.middleCols<3>(V);
  p2.middleCols<3>(V) += p1.middleCols<3>(TH) * a_vth.transpose() + p1.middleCols<3>(BA) * a_vba.transpose();
  p2.middleCols<3>(TH) += p1.middleCols<3>(BG) * a_thbg.transpose();
  p2.middleCols<2>(BF) *= decay;
  p2.block<3, 3>(V, V).diagonal().array() += o_.accel_noise_density * o_.accel_noise_density * dt;
  p2.block<3, 3>(TH, TH).diagonal().array() += o_.gyro_noise_density * o_.gyro_noise_density * dt;
  p2.block<3, 3>(BG, BG).diagonal().array() += o_.gyro_bias_walk_density * o_.gyro_bias_walk_density * dt;
  p2.block<3, 3>(BA, BA).diagonal().array() += o_.accel_bias_walk_density * o_.accel_bias_walk_density * dt;
  p2.block<2, 2>(BF, BF).diagonal().array() += o_.fix_gm_sigma_m * o_.fix_gm_sigma_m * (1.0 - decay * decay);
  to.prior_P = p2;
  to.prior_P = 0.5 * (to.prior_P + to.prior_P.transpose());
  to.P = to.prior_P;
  return to;
}

void Navigator::propagateOnly(const ImuSample& s) {
  if (history_.empty()) {
    Entry e;
    e.t = s.t - 0.005;
    e.P = e.prior_P = ErrorCov::Identity() * 1e-2;
    history_.push_back(e);
  }
  history_.push_back(propagate(history_.back(), s));
  while (history_.size() > 2 && history_.back().t - history_.front().t > o_.history_s) history_.pop_front();
}

template <int M>
bool Navigator::update(Entry* e, const Eigen::Matrix<double, M, 1>& r, const Eigen::Matrix<double, M, kErrorStates>& h,
                       const Eigen::Matrix<double, M, M>& noise, SensorKind kind, bool count) {
  const int k = static_cast<int>(kind);
  const Eigen::Matrix<double, kErrorStates, M> pht = e->P * h.transpose();
  const Eigen::Matrix<double, M, M> s = h * pht + noise;
  const Eigen::LDLT<Eigen::Matrix<double, M, M>> ldlt(s);
  if (ldlt.info() != Eigen::Success || !r.allFinite()) {
    if (count) ++counters_.rejected[static_cast<size_t>(k)];
    return false;
  }
  const Eigen::Matrix<double, M, M> s_inv = ldlt.solve(Eigen::Matrix<double, M, M>::Identity());
  const double nis = r.dot(s_inv * r);
  if (!(nis <= chiSquareGate(M, o_.gate_probability))) {
    if (count) ++counters_.rejected[static_cast<size_t>(k)];
    return false;
  }
  const Eigen::Matrix<double, kErrorStates, M> gain = pht * s_inv;
  const Eigen::Matrix<double, kErrorStates, 1> dx = gain * r;
  // Joseph form, expanded: (I - K H) P (I - K H)^T + K R K^T
  //   = P - K (H P) - (K (H P))^T + K S K^T, symmetric by construction.
  const ErrorCov khp = gain * pht.transpose();
  e->P = e->P - khp - khp.transpose() + gain * s * gain.transpose();
  e->P = 0.5 * (e->P + e->P.transpose());
  Nominal& x = e->x;
  x.p += dx.segment<3>(P);
  x.v += dx.segment<3>(V);
  x.q = (expRotation(dx.segment<3>(TH)) * x.q).normalized();
  x.bg += dx.segment<3>(BG);
  x.ba += dx.segment<3>(BA);
  x.bh += dx(BH);
  x.bf += dx.segment<2>(BF);
  if (count) ++counters_.accepted[static_cast<size_t>(k)];
  return true;
}

bool Navigator::applyAttitude(Entry* e, const AttitudeSample& m, bool count) {
  // The reference reports its own axes; its heading carries a constant bias bh.
  const Mat3 measured = rotZ(-e->x.bh) * model::rotation(m.rpy(0), m.rpy(1), m.rpy(2)) * o_.attitude.rotation.transpose();
  const Vec3 r = logRotation(measured * e->x.q.toRotationMatrix().transpose());
  Eigen::Matrix<double, 3, kErrorStates> h = Eigen::Matrix<double, 3, kErrorStates>::Zero();
  h.block<3, 3>(0, TH).setIdentity();
  h(2, BH) = 1.0;
  Eigen::Matrix3d noise = Eigen::Matrix3d::Zero();
  noise.diagonal() << o_.roll_pitch_sigma_rad * o_.roll_pitch_sigma_rad, o_.roll_pitch_sigma_rad * o_.roll_pitch_sigma_rad,
      o_.heading_sigma_rad * o_.heading_sigma_rad;
  return update<3>(e, r, h, noise, SensorKind::kAttitude, count);
}

bool Navigator::applyDepth(Entry* e, const DepthSample& m, bool count) {
  const Mat3 rot = e->x.q.toRotationMatrix();
  const Vec3 lever = rot * o_.depth.position_m;
  Eigen::Matrix<double, 1, 1> r;
  r(0) = m.depth_m - (e->x.p(2) + lever(2));
  Eigen::Matrix<double, 1, kErrorStates> h = Eigen::Matrix<double, 1, kErrorStates>::Zero();
  h(0, P + 2) = 1.0;
  h.block<1, 3>(0, TH) = -skew(lever).row(2);
  Eigen::Matrix<double, 1, 1> noise;
  noise(0) = o_.depth_sigma_m * o_.depth_sigma_m + o_.depth_resolution_m * o_.depth_resolution_m / 12.0;
  return update<1>(e, r, h, noise, SensorKind::kDepth, count);
}

bool Navigator::applyDvl(Entry* e, const DvlSample& m, bool count) {
  if (!m.valid) return false;  // no bottom lock: nothing to fuse (not a rejection)
  const Mat3 rot = e->x.q.toRotationMatrix();
  const Mat3 rmt = o_.dvl.rotation.transpose();
  const Vec3 body_v = rot.transpose() * e->x.v;
  const Vec3 predicted = rmt * (body_v + e->omega.cross(o_.dvl.position_m));
  const Vec3 r = m.velocity - predicted;
  Eigen::Matrix<double, 3, kErrorStates> h = Eigen::Matrix<double, 3, kErrorStates>::Zero();
  h.block<3, 3>(0, V) = rmt * rot.transpose();
  h.block<3, 3>(0, TH) = rmt * rot.transpose() * skew(e->x.v);
  h.block<3, 3>(0, BG) = rmt * skew(o_.dvl.position_m) * o_.imu.rotation;
  const double sigma = std::max(m.sigma_m_s, o_.dvl_sigma_floor_m_s);
  const Eigen::Matrix3d noise = Eigen::Matrix3d::Identity() * sigma * sigma;
  return update<3>(e, r, h, noise, SensorKind::kDvl, count);
}

bool Navigator::applyFix(Entry* e, const FixSample& m, bool count) {
  const Mat3 rot = e->x.q.toRotationMatrix();
  const Vec3 lever = rot * o_.fix.position_m;
  Eigen::Vector2d r = m.position.head<2>() - (e->x.p.head<2>() + lever.head<2>() + e->x.bf);
  Eigen::Matrix<double, 2, kErrorStates> h = Eigen::Matrix<double, 2, kErrorStates>::Zero();
  h.block<2, 2>(0, P).setIdentity();
  h.block<2, 3>(0, TH) = -skew(lever).topRows<2>();
  h.block<2, 2>(0, BF).setIdentity();
  const double sigma = std::max(m.sigma_m, o_.fix_sigma_m);
  const Eigen::Matrix2d noise = Eigen::Matrix2d::Identity() * sigma * sigma;
  return update<2>(e, r, h, noise, SensorKind::kFix, count);
}

bool Navigator::apply(Entry* e, const Meas& m, bool count) {
  switch (m.kind) {
    case SensorKind::kAttitude: return applyAttitude(e, m.attitude, count);
    case SensorKind::kDepth: return applyDepth(e, m.depth, count);
    case SensorKind::kDvl: return applyDvl(e, m.dvl, count);
    case SensorKind::kFix: return applyFix(e, m.fix, count);
    case SensorKind::kImu: break;
  }
  return false;
}

bool Navigator::reapply(Entry* e, size_t counted) {
  e->x = e->prior_x;
  e->P = e->prior_P;
  bool accepted = false;
  for (size_t i = 0; i < e->meas.size(); ++i) {
    const bool ok = apply(e, e->meas[i], /*count=*/i == counted);
    if (i == counted) accepted = ok;
  }
  return accepted;
}

void Navigator::measure(const Meas& m) {
  if (history_.empty()) return;
  if (m.t < history_.front().t - kEps) {
    ++counters_.too_old;
    return;
  }
  // The last IMU step at or before the measurement; a measurement newer than
  // the last IMU sample is applied at that sample.
  size_t i = history_.size() - 1;
  while (i > 0 && history_[i].t > m.t + kEps) --i;
  Entry& e = history_[i];
  const auto before = [](const Meas& a, const Meas& b) {
    return a.t < b.t || (a.t == b.t && static_cast<int>(a.kind) < static_cast<int>(b.kind));
  };
  const auto at = std::upper_bound(e.meas.begin(), e.meas.end(), m, before);
  const size_t pos = static_cast<size_t>(at - e.meas.begin());
  const bool last_in_order = at == e.meas.end();
  e.meas.insert(at, m);
  // On time (the common case): one more update on the posterior. Otherwise
  // this step again from its prior, with the new one in its place.
  const bool accepted = last_in_order ? apply(&e, m, /*count=*/true) : reapply(&e, pos);
  if (!accepted) return;  // the gate refused it: this step's posterior is what it was
  last_accepted_t_[static_cast<size_t>(m.kind)] = std::max(last_accepted_t_[static_cast<size_t>(m.kind)], m.t);
  // Late: every later step again, from its IMU sample and its own measurements.
  if (i + 1 < history_.size()) ++counters_.replayed;
  for (size_t j = i + 1; j < history_.size(); ++j) {
    Entry next = propagate(history_[j - 1], history_[j].imu);
    next.meas = std::move(history_[j].meas);
    history_[j] = std::move(next);
    reapply(&history_[j]);
  }
}

void Navigator::processImu(const ImuSample& s) {
  if (have_imu_ && !(s.t > last_imu_.t + kEps)) {
    ++counters_.out_of_order;
    return;
  }
  last_imu_ = s;
  have_imu_ = true;
  last_accepted_t_[static_cast<size_t>(SensorKind::kImu)] = s.t;
  ++counters_.accepted[static_cast<size_t>(SensorKind::kImu)];
  if (!initialised_) return;
  history_.push_back(propagate(history_.back(), s));
  while (history_.size() > 2 && history_.back().t - history_[1].t > o_.history_s) history_.pop_front();
  rate_sum_ += history_.back().omega;
  ++rate_count_;
}

void Navigator::tryInitialise() {
  if (initialised_ || !(have_att_ && have_depth_ && have_fix_ && have_imu_)) return;
  // The velocity from the DVL when it has bottom lock: starting from v = 0
  // while the vehicle drifts (0.5 m/s in a 2 N current) linearises the first
  // DVL update at the wrong velocity, loses the coupling of velocity and
  // heading errors, and the filter then reads the mismatch as a heading
  // error it is sure of (3 degrees off, NEES 28 over 300 s). Without a
  // lock for dvl_init_wait_s after the rest, from v = 0.
  if (!have_dvl_ && last_imu_.t - first_fix_.t < o_.dvl_init_wait_s) return;
  const Mat3 r0 = model::rotation(first_att_.rpy(0), first_att_.rpy(1), first_att_.rpy(2)) * o_.attitude.rotation.transpose();
  Entry e;
  e.t = last_imu_.t;
  e.imu = last_imu_;
  e.x.q = Eigen::Quaterniond(r0).normalized();
  e.x.p.head<2>() = first_fix_.position.head<2>() - (r0 * o_.fix.position_m).head<2>();
  e.x.p(2) = first_depth_.depth_m - (r0 * o_.depth.position_m)(2);
  e.omega = o_.imu.rotation * last_imu_.gyro;
  ErrorCov p0 = ErrorCov::Zero();
  const double fix_var = o_.fix_sigma_m * o_.fix_sigma_m, gm_var = o_.fix_gm_sigma_m * o_.fix_gm_sigma_m;
  // The first fix is the position plus the fix's Gauss-Markov error: the two start correlated.
  for (int i = 0; i < 2; ++i) {
    p0(P + i, P + i) = fix_var + gm_var;
    p0(BF + i, BF + i) = gm_var;
    p0(P + i, BF + i) = p0(BF + i, P + i) = -gm_var;
  }
  p0(P + 2, P + 2) = o_.depth_sigma_m * o_.depth_sigma_m + 0.01 * 0.01;
  p0.block<3, 3>(V, V).diagonal().setConstant(o_.initial_velocity_sigma_m_s * o_.initial_velocity_sigma_m_s);
  const double rp = o_.roll_pitch_sigma_rad, hd = o_.heading_sigma_rad, hb = o_.heading_bias_sigma_rad;
  p0(TH, TH) = p0(TH + 1, TH + 1) = rp * rp;
  // The first heading is the true one plus the reference's bias: correlated too.
  p0(TH + 2, TH + 2) = hd * hd + hb * hb;
  p0(BH, BH) = hb * hb;
  p0(TH + 2, BH) = p0(BH, TH + 2) = -hb * hb;
  p0.block<3, 3>(BG, BG).diagonal().setConstant(o_.initial_gyro_bias_sigma_rad_s * o_.initial_gyro_bias_sigma_rad_s);
  p0.block<3, 3>(BA, BA).diagonal().setConstant(o_.initial_accel_bias_sigma_m_s2 * o_.initial_accel_bias_sigma_m_s2);
  if (have_dvl_) {
    // v = R (R_dvl v_dvl - w x r_dvl): its error carries the attitude's,
    // dv = -[v]x dtheta, plus the DVL's own noise.
    const Vec3 body_v = o_.dvl.rotation * first_dvl_.velocity - e.omega.cross(o_.dvl.position_m);
    e.x.v = r0 * body_v;
    const Mat3 vx = skew(e.x.v);
    const Mat3 ptt = p0.block<3, 3>(TH, TH);
    const double sv = std::max(first_dvl_.sigma_m_s, o_.dvl_sigma_floor_m_s);
    p0.block<3, 3>(V, V) = vx * ptt * vx.transpose() + Mat3::Identity() * (sv * sv + 1e-4);
    p0.block<3, 3>(V, TH) = -vx * ptt;
    p0.block<3, 3>(TH, V) = p0.block<3, 3>(V, TH).transpose();
    p0.block<3, 1>(V, BH) = -vx * p0.block<3, 1>(TH, BH);
    p0.block<1, 3>(BH, V) = p0.block<3, 1>(V, BH).transpose();
  }
  e.P = e.prior_P = p0;
  e.prior_x = e.x;
  history_.clear();
  history_.push_back(e);
  initialised_ = true;
  for (const SensorKind k : {SensorKind::kAttitude, SensorKind::kDepth, SensorKind::kFix}) {
    last_accepted_t_[static_cast<size_t>(k)] = e.t;
  }
}

NavEstimate Navigator::step(double t, const SensorFrame& frame) {
  std::vector<Item> items;
  items.reserve(frame.size());
  for (size_t i = 0; i < frame.imu.size(); ++i) items.push_back({frame.imu[i].t, 0, i});
  for (size_t i = 0; i < frame.attitude.size(); ++i) items.push_back({frame.attitude[i].t, 1, i});
  for (size_t i = 0; i < frame.depth.size(); ++i) items.push_back({frame.depth[i].t, 2, i});
  for (size_t i = 0; i < frame.dvl.size(); ++i) items.push_back({frame.dvl[i].t, 3, i});
  for (size_t i = 0; i < frame.fix.size(); ++i) items.push_back({frame.fix[i].t, 4, i});
  std::stable_sort(items.begin(), items.end(),
                   [](const Item& a, const Item& b) { return a.t < b.t || (a.t == b.t && a.order < b.order); });
  rate_sum_.setZero();
  rate_count_ = 0;
  for (const Item& it : items) {
    if (it.order == 0) {
      processImu(frame.imu[it.index]);
    } else {
      Meas m;
      m.t = it.t;
      switch (it.order) {
        case 1:
          m.kind = SensorKind::kAttitude;
          m.attitude = frame.attitude[it.index];
          if (!initialised_) first_att_ = m.attitude, have_att_ = true;
          break;
        case 2:
          m.kind = SensorKind::kDepth;
          m.depth = frame.depth[it.index];
          if (!initialised_) first_depth_ = m.depth, have_depth_ = true;
          break;
        case 3:
          m.kind = SensorKind::kDvl;
          m.dvl = frame.dvl[it.index];
          if (!initialised_ && m.dvl.valid) first_dvl_ = m.dvl, have_dvl_ = true;
          break;
        default:
          m.kind = SensorKind::kFix;
          m.fix = frame.fix[it.index];
          if (!initialised_) first_fix_ = m.fix, have_fix_ = true;
          break;
      }
      if (initialised_) measure(m);
    }
    if (!initialised_) tryInitialise();
  }
  // Never a non-finite estimate: start again from the next measurements.
  if (initialised_ && !(history_.back().P.allFinite() && history_.back().x.p.allFinite() && history_.back().x.v.allFinite() &&
                        history_.back().x.q.coeffs().allFinite())) {
    initialised_ = false;
    history_.clear();
    have_att_ = have_depth_ = have_fix_ = have_dvl_ = false;
    ++counters_.resets;
  }
  return estimate(t);
}

NavEstimate Navigator::estimate(double t) {
  NavEstimate out = counters_;
  out.t = t;
  out.initialised = initialised_;
  for (int k = 0; k < kSensorKinds; ++k) {
    const double last = last_accepted_t_[static_cast<size_t>(k)];
    out.age_s[static_cast<size_t>(k)] = std::isfinite(last) ? t - last : -1.0;  // -1: never
  }
  if (!initialised_) {
    out.health = NavHealth::kInitialising;
    out.detail = counters_.resets > 0 ? "filter reset after a non-finite state: waiting for attitude, depth and a fix"
                                      : "waiting for attitude, depth and a position fix";
    if (last_good_.initialised) {  // the last finite estimate, marked unusable
      out.eta = last_good_.eta;
      out.nu = last_good_.nu;
      out.covariance = last_good_.covariance;
    }
    return out;
  }
  const Entry& e = history_.back();
  const Mat3 r = e.x.q.toRotationMatrix();
  const Vec3 rpy = eulerOf(r);
  out.eta << e.x.p, rpy;
  const Vec3 omega = rate_count_ > 0 ? Vec3(rate_sum_ / rate_count_) : e.omega;
  out.nu << r.transpose() * e.x.v, omega;
  Eigen::Matrix<double, 12, kErrorStates> j = Eigen::Matrix<double, 12, kErrorStates>::Zero();
  j.block<3, 3>(0, P).setIdentity();
  j.block<3, 3>(3, TH) = model::eulerRate(rpy(0), rpy(1)) * r.transpose();
  j.block<3, 3>(6, V) = r.transpose();
  j.block<3, 3>(6, TH) = r.transpose() * skew(e.x.v);
  j.block<3, 3>(9, BG) = -o_.imu.rotation;
  out.covariance = j * e.P * j.transpose();
  // The rate is a mean of this period's gyro samples: their white noise.
  const double n = std::max(1, rate_count_);
  out.covariance.block<3, 3>(9, 9).diagonal().array() += o_.gyro_noise_density * o_.gyro_noise_density * o_.imu_rate_hz / n;
  out.gyro_bias = e.x.bg;
  out.accel_bias = e.x.ba;
  out.heading_bias = e.x.bh;
  out.horizontal_sigma_m = std::sqrt(std::max(0.0, e.P(P, P) + e.P(P + 1, P + 1)));
  std::string stale;
  bool imu_stale = false;
  for (int k = 0; k < kSensorKinds; ++k) {
    const double age = out.age_s[static_cast<size_t>(k)];
    if (age < 0.0 || age > o_.stale_after_s[static_cast<size_t>(k)]) {
      stale += std::string(stale.empty() ? "" : ", ") + toString(static_cast<SensorKind>(k));
      if (k == static_cast<int>(SensorKind::kImu)) imu_stale = true;
    }
  }
  if (imu_stale || out.horizontal_sigma_m > o_.max_horizontal_sigma_m) {
    out.health = NavHealth::kUnhealthy;
    out.detail = imu_stale ? "IMU stale" : "horizontal position sigma above " + std::to_string(o_.max_horizontal_sigma_m) + " m";
    if (!stale.empty()) out.detail += " (stale: " + stale + ")";
  } else if (!stale.empty()) {
    out.health = NavHealth::kDegraded;
    out.detail = "stale: " + stale;
  } else {
    out.health = NavHealth::kOk;
  }
  last_good_ = out;
  return out;
}

}  // namespace holdfast::nav
