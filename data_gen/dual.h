// peakcast data_gen — forward-mode dual numbers with a 3-vector of partials, so that one
// templated formula yields a field's exact value (T = double) and its exact gradient
// (T = Dual3, seeded with ∂/∂q_i = e_i). No truncation error: the derivative of the
// formula as written, to rounding.
#pragma once

#include <cmath>

#include <glm/vec3.hpp>

namespace peakcast::datagen {

struct Dual3 {
  double v = 0.0;
  glm::dvec3 d{0.0};

  Dual3() = default;
  Dual3(double value) : v(value) {}  // NOLINT: constants promote implicitly
  Dual3(double value, const glm::dvec3& partials) : v(value), d(partials) {}
  /// The independent variable q_axis with value `value`.
  static Dual3 variable(double value, int axis) {
    Dual3 x(value);
    x.d[axis] = 1.0;
    return x;
  }
};

inline double valueOf(double x) { return x; }
inline double valueOf(const Dual3& x) { return x.v; }

inline Dual3 operator+(const Dual3& a, const Dual3& b) { return {a.v + b.v, a.d + b.d}; }
inline Dual3 operator-(const Dual3& a, const Dual3& b) { return {a.v - b.v, a.d - b.d}; }
inline Dual3 operator-(const Dual3& a) { return {-a.v, -a.d}; }
inline Dual3 operator*(const Dual3& a, const Dual3& b) { return {a.v * b.v, a.d * b.v + b.d * a.v}; }
inline Dual3 operator/(const Dual3& a, const Dual3& b) {
  const double inv = 1.0 / b.v;
  return {a.v * inv, (a.d - b.d * (a.v * inv)) * inv};
}
inline Dual3 operator+(const Dual3& a, double b) { return {a.v + b, a.d}; }
inline Dual3 operator+(double a, const Dual3& b) { return {a + b.v, b.d}; }
inline Dual3 operator-(const Dual3& a, double b) { return {a.v - b, a.d}; }
inline Dual3 operator-(double a, const Dual3& b) { return {a - b.v, -b.d}; }
inline Dual3 operator*(const Dual3& a, double b) { return {a.v * b, a.d * b}; }
inline Dual3 operator*(double a, const Dual3& b) { return {a * b.v, b.d * a}; }
inline Dual3 operator/(const Dual3& a, double b) { return {a.v / b, a.d / b}; }
inline Dual3 operator/(double a, const Dual3& b) { return Dual3(a) / b; }
inline Dual3& operator+=(Dual3& a, const Dual3& b) { return a = a + b; }
inline Dual3& operator-=(Dual3& a, const Dual3& b) { return a = a - b; }
inline Dual3& operator*=(Dual3& a, const Dual3& b) { return a = a * b; }

// Comparisons look at the value only (branches of a piecewise formula).
inline bool operator<(const Dual3& a, const Dual3& b) { return a.v < b.v; }
inline bool operator>(const Dual3& a, const Dual3& b) { return a.v > b.v; }
inline bool operator<(const Dual3& a, double b) { return a.v < b; }
inline bool operator>(const Dual3& a, double b) { return a.v > b; }

// Chain rule: f(a) with f' given.
inline Dual3 chain(const Dual3& a, double f, double df) { return {f, a.d * df}; }

inline Dual3 exp(const Dual3& a) {
  const double e = std::exp(a.v);
  return chain(a, e, e);
}
inline Dual3 log(const Dual3& a) { return chain(a, std::log(a.v), 1.0 / a.v); }
inline Dual3 sin(const Dual3& a) { return chain(a, std::sin(a.v), std::cos(a.v)); }
inline Dual3 cos(const Dual3& a) { return chain(a, std::cos(a.v), -std::sin(a.v)); }
inline Dual3 tanh(const Dual3& a) {
  const double t = std::tanh(a.v);
  return chain(a, t, 1.0 - t * t);
}
// At 0 the partials are taken as 0: the limit for the even functions of r = √(x² + y²)
// used here (Marschner–Lobb's radial term), where √ itself has no derivative.
inline Dual3 sqrt(const Dual3& a) {
  const double s = std::sqrt(a.v);
  return s > 0.0 ? chain(a, s, 0.5 / s) : Dual3(s);
}
inline Dual3 erf(const Dual3& a) {
  constexpr double kTwoOverSqrtPi = 1.12837916709551257390;
  return chain(a, std::erf(a.v), kTwoOverSqrtPi * std::exp(-a.v * a.v));
}

}  // namespace peakcast::datagen
