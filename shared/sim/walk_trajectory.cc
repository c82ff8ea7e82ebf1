#include "shared/sim/walk_trajectory.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "shared/core/so3.h"
#include "shared/sim/noise.h"

namespace longmap::sim {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

// Uniform cubic B-spline basis and its derivatives at local parameter s in [0, 1):
//   b0 = (1-s)^3/6, b1 = (3s^3 - 6s^2 + 4)/6, b2 = (-3s^3 + 3s^2 + 3s + 1)/6, b3 = s^3/6.
void Basis(double s, double b[4], double db[4], double ddb[4]) {
  const double s2 = s * s, s3 = s2 * s, m = 1.0 - s;
  b[0] = m * m * m / 6.0;
  b[1] = (3.0 * s3 - 6.0 * s2 + 4.0) / 6.0;
  b[2] = (-3.0 * s3 + 3.0 * s2 + 3.0 * s + 1.0) / 6.0;
  b[3] = s3 / 6.0;
  db[0] = -0.5 * m * m;
  db[1] = 0.5 * (3.0 * s2 - 4.0 * s);
  db[2] = 0.5 * (-3.0 * s2 + 2.0 * s + 1.0);
  db[3] = 0.5 * s2;
  ddb[0] = m;
  ddb[1] = 3.0 * s - 2.0;
  ddb[2] = -3.0 * s + 1.0;
  ddb[3] = s;
}

}  // namespace

core::Status WalkOptions::Validate() const {
  auto bad = [](const std::string& what) { return core::InvalidArgument("walk option " + what); };
  if (!(speed_mps > 0.0 && speed_mps < 20.0)) return bad("speed_mps must be in (0, 20)");
  if (!(still_s >= 0.0 && ramp_s > 0.0)) return bad("still_s must be >= 0 and ramp_s > 0");
  if (!(control_spacing_m > 0.1)) return bad("control_spacing_m must be > 0.1");
  if (!(height_m > 0.0)) return bad("height_m must be > 0");
  if (!(step_frequency_hz > 0.0)) return bad("step_frequency_hz must be > 0");
  if (!(bob_amplitude_m >= 0.0 && sway_amplitude_m >= 0.0 && yaw_wobble_deg >= 0.0 &&
        pitch_wobble_deg >= 0.0 && roll_wobble_deg >= 0.0)) {
    return bad("amplitudes must be >= 0");
  }
  return core::Status::Ok();
}

double WalkTrajectory::RequiredRouteLength(double duration_s, const WalkOptions& options) {
  return options.speed_mps * std::max(0.0, duration_s - options.still_s) +
         4.0 * options.control_spacing_m;
}

core::Expected<WalkTrajectory> WalkTrajectory::Create(const std::vector<Eigen::Vector2d>& route,
                                                      double duration_s, const WalkOptions& options,
                                                      uint64_t seed) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  if (!(duration_s > 0.0)) return core::InvalidArgument("walk duration must be > 0");
  double length = 0.0;
  for (size_t k = 1; k < route.size(); ++k) length += (route[k] - route[k - 1]).norm();
  const double needed = RequiredRouteLength(duration_s, options);
  if (route.size() < 2 || length < needed) {
    return core::InvalidArgument("walk route is " + std::to_string(length) +
                                 " m long, the walk needs " + std::to_string(needed) + " m");
  }
  WalkTrajectory w;
  w.options_ = options;
  w.duration_s_ = duration_s;
  // Control points every control_spacing_m of arc length.
  size_t seg = 0;
  double seg_start = 0.0;
  for (double s = 0.0; s <= length; s += options.control_spacing_m) {
    while (seg + 2 < route.size() && s > seg_start + (route[seg + 1] - route[seg]).norm()) {
      seg_start += (route[seg + 1] - route[seg]).norm();
      ++seg;
    }
    const double seg_len = (route[seg + 1] - route[seg]).norm();
    const double f = seg_len > 0.0 ? std::clamp((s - seg_start) / seg_len, 0.0, 1.0) : 0.0;
    w.control_.push_back(route[seg] + f * (route[seg + 1] - route[seg]));
  }
  Rng rng(Hash(seed, 0x3A1Cu));
  auto phase = [&]() { return rng.Uniform(0.0, 2.0 * M_PI); };
  const double sway = options.sway_amplitude_m;
  const double f_step = options.step_frequency_hz;
  for (auto* axis : {&w.wobble_x_, &w.wobble_y_, &w.wobble_z_}) {
    axis->push_back({sway, rng.Uniform(0.25, 0.45), phase(), false});
    axis->push_back({0.5 * sway, rng.Uniform(0.7, 1.1), phase(), false});
  }
  w.wobble_z_.push_back({options.bob_amplitude_m, f_step, phase(), true});
  const double yaw = options.yaw_wobble_deg * kDegToRad;
  const double pitch = options.pitch_wobble_deg * kDegToRad;
  const double roll = options.roll_wobble_deg * kDegToRad;
  w.wobble_yaw_ = {{yaw, rng.Uniform(0.15, 0.3), phase(), false},
                   {0.3 * yaw, rng.Uniform(0.8, 1.0), phase(), false}};
  w.wobble_pitch_ = {{pitch, rng.Uniform(0.25, 0.4), phase(), false},
                     {0.4 * pitch, f_step, phase(), true}};
  w.wobble_roll_ = {{roll, rng.Uniform(0.12, 0.25), phase(), false},
                    {0.6 * roll, 0.5 * f_step, phase(), true}};
  return w;
}

void WalkTrajectory::Progress(double t_s, Jet2* u, Jet2* activity) const {
  // Walking activity r(tau) = 6 tau^5 - 15 tau^4 + 10 tau^3 over the ramp; distance walked is
  // speed * integral(r) = speed * T (tau^6 - 3 tau^5 + 2.5 tau^4), then speed * (T/2 + ...).
  const double T = options_.ramp_s;
  const double tau = std::clamp((t_s - options_.still_s) / T, 0.0, 1.0);
  const double t2 = tau * tau, t3 = t2 * tau, t4 = t3 * tau;
  const double r = tau * t2 * (10.0 - 15.0 * tau + 6.0 * t2);
  const double dr = (tau > 0.0 && tau < 1.0) ? 30.0 * t2 * (1.0 - tau) * (1.0 - tau) / T : 0.0;
  const double ddr =
      (tau > 0.0 && tau < 1.0) ? 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / (T * T) : 0.0;
  double distance;
  if (t_s <= options_.still_s) {
    distance = 0.0;
  } else if (tau < 1.0) {
    distance = T * (t4 * t2 - 3.0 * t4 * tau + 2.5 * t4);
  } else {
    distance = 0.5 * T + (t_s - options_.still_s - T);
  }
  const double k = options_.speed_mps / options_.control_spacing_m;
  *u = {k * distance, k * r, k * dr};
  *activity = {r, dr, ddr};
}

Jet2 WalkTrajectory::SumWobbles(const std::vector<Wobble>& wobbles, const Jet2& activity,
                                double t_s) const {
  Jet2 sum;
  for (const Wobble& w : wobbles) {
    const Jet2 s = Sinusoid(w.amplitude, w.frequency_hz, w.phase_rad, t_s);
    sum = sum + (w.gait ? activity * s : s);
  }
  return sum;
}

TrajectoryState WalkTrajectory::Evaluate(double t_s) const {
  Jet2 u, activity;
  Progress(t_s, &u, &activity);
  // The last segment starts at control point size - 4.
  const double u_max = static_cast<double>(control_.size()) - 3.0 - 1e-9;
  const double uu = std::clamp(u.v, 0.0, u_max);
  const auto segment = static_cast<size_t>(uu);
  double b[4], db[4], ddb[4];
  Basis(uu - static_cast<double>(segment), b, db, ddb);
  Eigen::Vector2d p = Eigen::Vector2d::Zero(), dp = Eigen::Vector2d::Zero(),
                  ddp = Eigen::Vector2d::Zero();
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d& c = control_[segment + static_cast<size_t>(k)];
    p += b[k] * c;
    dp += db[k] * c;
    ddp += ddb[k] * c;
  }
  // Chain rule through u(t): p' = B'(u) u', p'' = B''(u) u'^2 + B'(u) u''.
  const Jet2 px{p.x(), dp.x() * u.d, ddp.x() * u.d * u.d + dp.x() * u.dd};
  const Jet2 py{p.y(), dp.y() * u.d, ddp.y() * u.d * u.d + dp.y() * u.dd};
  const Jet2 x = px + SumWobbles(wobble_x_, activity, t_s);
  const Jet2 y = py + SumWobbles(wobble_y_, activity, t_s);
  const Jet2 z = Jet2::Constant(options_.height_m) + SumWobbles(wobble_z_, activity, t_s);

  // Heading of the spline's tangent (defined while standing too): psi = atan2(B'y, B'x),
  // psi' = u' (B'x B''y - B'y B''x) / |B'|^2.
  const double psi = std::atan2(dp.y(), dp.x());
  const double dpsi = u.d * (dp.x() * ddp.y() - dp.y() * ddp.x()) / dp.squaredNorm();
  const Jet2 yaw = Jet2{psi + options_.heading_offset_deg * kDegToRad, dpsi, 0.0} +
                   SumWobbles(wobble_yaw_, activity, t_s);
  const Jet2 pitch =
      Jet2::Constant(options_.pitch_deg * kDegToRad) + SumWobbles(wobble_pitch_, activity, t_s);
  const Jet2 roll = SumWobbles(wobble_roll_, activity, t_s);

  TrajectoryState state;
  const Eigen::Matrix3d R =
      core::RotationZ(yaw.v) *
      Eigen::AngleAxisd(pitch.v, Eigen::Vector3d::UnitY()).toRotationMatrix() *
      Eigen::AngleAxisd(roll.v, Eigen::Vector3d::UnitX()).toRotationMatrix();
  state.T_W_I = core::SE3(R, Eigen::Vector3d(x.v, y.v, z.v));
  state.v_W = Eigen::Vector3d(x.d, y.d, z.d);
  state.a_W = Eigen::Vector3d(x.dd, y.dd, z.dd);
  const double sp = std::sin(roll.v), cp = std::cos(roll.v);
  const double st = std::sin(pitch.v), ct = std::cos(pitch.v);
  state.omega_I = Eigen::Vector3d(roll.d - yaw.d * st, pitch.d * cp + yaw.d * sp * ct,
                                  -pitch.d * sp + yaw.d * cp * ct);
  return state;
}

}  // namespace longmap::sim
