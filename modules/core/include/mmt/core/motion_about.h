#pragma once
// A rigid motion parametrised about a centre c near the points it moves: M x = R(w) (x - c) + c + t,
// so M = (R, c + t - R c). About the world origin, a scene far from it couples rotation and
// translation so strongly (a 1e-6 rad step moves points by 1 mm at 1 km) that a solver stalls;
// about the points' own centre the two parameters are nearly independent. The alignment
// strategies and the joint estimator both solve for (w, t) this way.

#include <Eigen/Core>

#include "mmt/core/rigid.h"
#include "mmt/core/rotation.h"

namespace mmt {

// M for the rotation vector w and translation t about c.
inline Rigid3d MotionAbout(const Eigen::Vector3d& w, const Eigen::Vector3d& c, const Eigen::Vector3d& t = Eigen::Vector3d::Zero()) {
  const Eigen::Matrix3d R = AngleAxisToRotation<double>(w);
  return Rigid3d(R, c + t - R * c);
}

// The parameters (w, t) of M about c (MotionAbout's inverse; w with |w| in [0, pi]).
inline void MotionAboutParams(const Rigid3d& m, const Eigen::Vector3d& c, double* w, double* t) {
  const Eigen::Vector3d a = RotationToAngleAxis(m.rotation);
  const Eigen::Vector3d local = m.translation - c + m.rotation * c;
  for (int k = 0; k < 3; ++k) {
    w[k] = a[k];
    t[k] = local[k];
  }
}

}  // namespace mmt
