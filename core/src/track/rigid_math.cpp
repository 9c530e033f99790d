#include "track/rigid_math.h"

#include <Eigen/Geometry>

namespace burrow::track {

Affine reference_to_frame(const RigidTransform& frame_to_reference) {
  const Quat& q = frame_to_reference.rotation;
  const Eigen::Matrix3d r =
      Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  const Eigen::Vector3d t(frame_to_reference.translation[0], frame_to_reference.translation[1],
                          frame_to_reference.translation[2]);
  const Eigen::Matrix3d m = r.transpose();
  const Eigen::Vector3d o = -(m * t);
  Affine a{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      a.m[i][j] = m(i, j);
    a.o[i] = o[i];
  }
  return a;
}

RigidTransform frame_to_reference_of(const Affine& a) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      m(i, j) = a.m[i][j];
  const Eigen::Vector3d o(a.o[0], a.o[1], a.o[2]);
  // x_frame = M x_ref + o  ⇒  x_ref = Mᵀ x_frame − Mᵀ o
  const Eigen::Quaterniond q(Eigen::Matrix3d(m.transpose()));
  const Eigen::Vector3d t = -(m.transpose() * o);
  return {{q.w(), q.x(), q.y(), q.z()}, {t.x(), t.y(), t.z()}};
}

}  // namespace burrow::track
