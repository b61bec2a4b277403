// peakcast data_gen — `ftle-pair` (paper Fig. 5): forward and backward finite-time Lyapunov
// exponents of a time-periodic ABC flow, computed on the grid: RK4 flow maps over ±T from
// every node (and a ghost layer), the Cauchy–Green tensor C = FᵀF from central differences of
// the flow map, FTLE = ln √λ_max(C) / |T|. No analytic field: the flow map is the data.
#pragma once

#include <vector>

#include "data_gen/generator.h"

namespace peakcast::datagen {

/// A double gyre (Shadden et al. 2005) made three-dimensional: the forcing phase varies with
/// z and a weak cellular w stirs across layers. On the physical box [0, 2] × [0, 1] × [0, 1]:
///   f = a x² + b x, a = ε sin(ωt + κz), b = 1 − 2a,
///   u = −πA sin(πf) cos(πy), v = πA cos(πf) sin(πy) ∂f/∂x, w = W sin(πz) cos(πx).
/// The walls x ∈ {0, 2}, y ∈ {0, 1}, z ∈ {0, 1} are invariant.
struct DoubleGyre3d {
  double A = 0.1, epsilon = 0.25, omega = 0.6283185307179586, kappa = 3.14159265358979323846, W = 0.05;
  /// The volume covers [0.1, 1.9] × [0.05, 0.95]²: the flow's walls are invariant manifolds
  /// with high FTLE along their whole extent, which would frame every view.
  static constexpr double kLo[3] = {0.1, 0.05, 0.05}, kHi[3] = {1.9, 0.95, 0.95};
  glm::dvec3 velocity(const glm::dvec3& p, double t) const;
  /// Position after integrating from (p, t0) over `duration` (either sign) in `steps` RK4 steps.
  glm::dvec3 flowMap(const glm::dvec3& p, double t0, double duration, int steps) const;
};

/// Largest eigenvalue of the symmetric 3×3 matrix m (row-major), closed form.
double largestSymmetricEigenvalue(const double m[9]);

/// Raw FTLE (1/time units) of every node, x fastest: forward when duration > 0.
std::vector<double> ftleField(const DoubleGyre3d& flow, const glm::ivec3& dims, double t0, double duration,
                              int steps);

const Generator& ftlePairGenerator();

}  // namespace peakcast::datagen
