#include "control/image/Volume.h"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>

#include "control/core/Text.h"

namespace vrcm {

const char* toString(PixelType t) {
    switch (t) {
        case PixelType::UInt8: return "uint8";
        case PixelType::Int8: return "int8";
        case PixelType::UInt16: return "uint16";
        case PixelType::Int16: return "int16";
        case PixelType::UInt32: return "uint32";
        case PixelType::Int32: return "int32";
        case PixelType::UInt64: return "uint64";
        case PixelType::Int64: return "int64";
        case PixelType::Float32: return "float32";
        case PixelType::Float64: return "float64";
    }
    return "?";
}

Eigen::Matrix4d lpsToRasMatrix() {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m(0, 0) = -1.0;
    m(1, 1) = -1.0;
    return m;
}

Eigen::Matrix4d Volume::ijkToLps() const {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topLeftCorner<3, 3>() = directionLps * spacingMm.asDiagonal();
    m.topRightCorner<3, 1>() = originLps;
    return m;
}

Eigen::Matrix4d Volume::ijkToRas() const { return lpsToRasMatrix() * ijkToLps(); }

Vector3d Volume::ijkToLps(const Vector3d& ijk) const {
    return originLps + directionLps * spacingMm.cwiseProduct(ijk);
}

Vector3d Volume::ijkToRas(const Vector3d& ijk) const { return lpsToRas(ijkToLps(ijk)); }

Vector3d Volume::lpsToIjk(const Vector3d& lps) const {
    // direction is orthonormal (validate()), so its inverse is its transpose.
    return (directionLps.transpose() * (lps - originLps)).cwiseQuotient(spacingMm);
}

Vector3d Volume::rasToIjk(const Vector3d& ras) const { return lpsToIjk(rasToLps(ras)); }

double Volume::obliquityDeg() const {
    double worst = 0.0;
    for (int c = 0; c < 3; ++c) {
        const double largest = directionLps.col(c).cwiseAbs().maxCoeff();
        worst = std::max(worst, radToDeg(std::acos(std::clamp(largest, -1.0, 1.0))));
    }
    return worst;
}

Status Volume::validate() const {
    for (int a = 0; a < 3; ++a)
        if (size[a] < 1) return Status::badInput(format("volume size along axis %d is %d", a, size[a]));
    if (voxels.size() != voxelCount())
        return Status::badInput(format("volume holds %zu voxels, its size %dx%dx%d needs %zu", voxels.size(),
                                       size[0], size[1], size[2], voxelCount()));
    for (int a = 0; a < 3; ++a)
        if (!(spacingMm[a] > 0.0) || !std::isfinite(spacingMm[a]))
            return Status::badInput(format("volume spacing along axis %d is %s mm", a, shortest(spacingMm[a]).c_str()));
    if (!originLps.allFinite()) return Status::badInput("volume origin is not finite");
    const Matrix3d g = directionLps.transpose() * directionLps;
    if (!directionLps.allFinite() || (g - Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-4)
        return Status::badInput("volume direction cosines are not orthonormal (sheared or scaled grid)");
    return Status::success();
}

}  // namespace vrcm
