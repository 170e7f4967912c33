#pragma once
// Smooth, compactly supported falloffs: the shapes of the synthetic heads' features and of the weights
// of their deformations, so that every feature and every deformation fades out without a crease.
#include <algorithm>
#include <cmath>

namespace n3dmm {

inline double clamp01(double t) {
  return std::min(1.0, std::max(0.0, t));
}

// 0 below edge0, 1 above edge1 (or the reverse when edge1 < edge0), C1 in between.
inline double smoothstep(double edge0, double edge1, double x) {
  const double t = clamp01((x - edge0) / (edge1 - edge0));
  return t * t * (3 - 2 * t);
}

// C2 bump: 1 at the centre, 0 on and outside the ellipse of half-axes sx, sy about it.
inline double bump(double dx, double dy, double sx, double sy) {
  const double q = (dx / sx) * (dx / sx) + (dy / sy) * (dy / sy);
  return q < 1 ? (1 - q) * (1 - q) * (1 - q) : 0;
}

// Flat-topped bump: 1 inside the fraction `inner` of the ellipse, falling smoothly to 0 at its edge.
inline double plateau(double dx, double dy, double sx, double sy, double inner) {
  return 1 - smoothstep(inner, 1, std::sqrt((dx / sx) * (dx / sx) + (dy / sy) * (dy / sy)));
}

}  // namespace n3dmm
