#include "control/geometry/Geometry.h"

#include <cmath>

namespace vrcm {

Matrix3d rotationFromAxisAngleDeg(const Vector3d& axis, double angleDeg) {
    if (angleDeg == 0.0) return Matrix3d::Identity();
    return Eigen::AngleAxisd(degToRad(angleDeg), axis.normalized()).toRotationMatrix();
}

Pose makePose(const Matrix3d& rotation, const Vector3d& translationMm) {
    Pose p = Pose::Identity();
    p.linear() = rotation;
    p.translation() = translationMm;
    return p;
}

double angleBetweenDeg(const Vector3d& a, const Vector3d& b) {
    // atan2(|a x b|, a.b) keeps full precision for nearly parallel vectors, unlike acos.
    return radToDeg(std::atan2(a.cross(b).norm(), a.dot(b)));
}

Matrix3d rotX(double rad) { return Eigen::AngleAxisd(rad, Vector3d::UnitX()).toRotationMatrix(); }
Matrix3d rotY(double rad) { return Eigen::AngleAxisd(rad, Vector3d::UnitY()).toRotationMatrix(); }

}  // namespace vrcm
