#pragma once
// Geometry vocabulary shared by every layer: one pose type, unit conversions, small helpers.
// A Pose maps child coordinates to parent coordinates (p_parent = R p_child + t) and is
// named for what it maps, e.g. sensorToTracker.
#include <Eigen/Geometry>

namespace vrcm {

using Pose = Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;
constexpr double degToRad(double deg) { return deg * kPi / 180.0; }
constexpr double radToDeg(double rad) { return rad * 180.0 / kPi; }

// Rotation about `axis` (normalised here; must be non-zero unless angle is zero) by degrees.
Matrix3d rotationFromAxisAngleDeg(const Vector3d& axis, double angleDeg);

// Pose from a rotation and a translation in millimetres.
Pose makePose(const Matrix3d& rotation, const Vector3d& translationMm);

// Angle between two non-zero vectors, in degrees, in [0, 180]; numerically stable near 0.
double angleBetweenDeg(const Vector3d& a, const Vector3d& b);

// Rotation matrices about the x and y axes by radians (the rotation stage's alpha and beta).
Matrix3d rotX(double rad);
Matrix3d rotY(double rad);

}  // namespace vrcm
