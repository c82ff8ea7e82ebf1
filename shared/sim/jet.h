#pragma once

// A scalar function of time with its first two derivatives, f, f', f'', propagated through
// + - * and sin/cos by the chain rule: the walk trajectory composes splines, ramps and
// oscillations, and the IMU needs their exact derivatives.

#include <cmath>

namespace longmap::sim {

struct Jet2 {
  double v = 0.0;   // f
  double d = 0.0;   // f'
  double dd = 0.0;  // f''

  static Jet2 Constant(double c) { return {c, 0.0, 0.0}; }
};

inline Jet2 operator+(const Jet2& a, const Jet2& b) { return {a.v + b.v, a.d + b.d, a.dd + b.dd}; }
inline Jet2 operator-(const Jet2& a, const Jet2& b) { return {a.v - b.v, a.d - b.d, a.dd - b.dd}; }
inline Jet2 operator*(double s, const Jet2& a) { return {s * a.v, s * a.d, s * a.dd}; }
// (fg)' = f'g + fg',  (fg)'' = f''g + 2f'g' + fg''.
inline Jet2 operator*(const Jet2& a, const Jet2& b) {
  return {a.v * b.v, a.d * b.v + a.v * b.d, a.dd * b.v + 2.0 * a.d * b.d + a.v * b.dd};
}
// sin(f)' = cos(f) f',  sin(f)'' = cos(f) f'' - sin(f) f'^2.
inline Jet2 Sin(const Jet2& a) {
  const double s = std::sin(a.v), c = std::cos(a.v);
  return {s, c * a.d, c * a.dd - s * a.d * a.d};
}
inline Jet2 Cos(const Jet2& a) {
  const double s = std::sin(a.v), c = std::cos(a.v);
  return {c, -s * a.d, -s * a.dd - c * a.d * a.d};
}
// A * sin(2 pi f t + phase) as a jet of t.
inline Jet2 Sinusoid(double amplitude, double frequency_hz, double phase_rad, double t_s) {
  const double w = 2.0 * M_PI * frequency_hz;
  const double arg = w * t_s + phase_rad;
  return {amplitude * std::sin(arg), amplitude * w * std::cos(arg),
          -amplitude * w * w * std::sin(arg)};
}

}  // namespace longmap::sim
