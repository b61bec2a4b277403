// peakcast — a 3-vector over a lane type (GLM cannot hold SIMD packets; this can).
#pragma once

#include <cmath>

#include <glm/vec3.hpp>

namespace peakcast {

template <class L>
struct Vec3 {
  L x, y, z;
  Vec3() = default;
  constexpr Vec3(L a, L b, L c) : x(a), y(b), z(c) {}
  explicit constexpr Vec3(L a) : x(a), y(a), z(a) {}
  template <class D>
  static Vec3 from(const glm::tvec3<D>& v) {
    return Vec3(L(v.x), L(v.y), L(v.z));
  }
  L operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  L& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
};

template <class L> inline Vec3<L> operator+(Vec3<L> a, Vec3<L> b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
template <class L> inline Vec3<L> operator-(Vec3<L> a, Vec3<L> b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
template <class L> inline Vec3<L> operator-(Vec3<L> a) { return {-a.x, -a.y, -a.z}; }
template <class L> inline Vec3<L> operator*(Vec3<L> a, L s) { return {a.x * s, a.y * s, a.z * s}; }
template <class L> inline Vec3<L> operator*(L s, Vec3<L> a) { return {a.x * s, a.y * s, a.z * s}; }
template <class L> inline Vec3<L> operator*(Vec3<L> a, Vec3<L> b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
template <class L> inline L dot(Vec3<L> a, Vec3<L> b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <class L> inline L length(Vec3<L> a) { using std::sqrt; return sqrt(dot(a, a)); }

}  // namespace peakcast
