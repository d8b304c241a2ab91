#include "render/detail/VolumeImage.h"

#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkImageReslice.h>
#include <vtkMatrix4x4.h>
#include <vtkNew.h>
#include <vtkPointData.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace vrcm::detail {

vtkSmartPointer<vtkImageData> makeVtkImage(const Volume& volume) {
    auto image = vtkSmartPointer<vtkImageData>::New();
    image->SetDimensions(volume.size[0], volume.size[1], volume.size[2]);
    image->SetSpacing(volume.spacingMm.x(), volume.spacingMm.y(), volume.spacingMm.z());
    image->SetOrigin(0, 0, 0);
    // No copy: the array points at the volume's voxels (save = 1: VTK never frees or writes
    // them); the caller keeps the volume alive as long as the image.
    vtkNew<vtkFloatArray> scalars;
    scalars->SetNumberOfComponents(1);
    scalars->SetArray(const_cast<float*>(volume.voxels.data()), vtkIdType(volume.voxels.size()), 1);
    scalars->SetName("voxels");
    image->GetPointData()->SetScalars(scalars);
    return image;
}

vtkSmartPointer<vtkImageData> makePlaceholderImage(double value) {
    auto image = vtkSmartPointer<vtkImageData>::New();
    image->SetDimensions(1, 1, 1);
    vtkNew<vtkFloatArray> scalars;
    scalars->SetNumberOfComponents(1);
    scalars->SetNumberOfTuples(1);
    scalars->SetValue(0, float(value));
    image->GetPointData()->SetScalars(scalars);
    return image;
}

Eigen::Matrix4d localToRas(const Volume& volume) {
    Eigen::Matrix4d s = Eigen::Matrix4d::Identity();
    for (int i = 0; i < 3; ++i) s(i, i) = 1.0 / volume.spacingMm[i];
    return volume.ijkToRas() * s;
}

std::array<Vector3d, 8> gridCornersRas(const Volume& volume) {
    std::array<Vector3d, 8> out;
    for (int c = 0; c < 8; ++c) {
        const Vector3d ijk((c & 1) ? volume.size[0] - 0.5 : -0.5,
                           (c & 2) ? volume.size[1] - 0.5 : -0.5,
                           (c & 4) ? volume.size[2] - 0.5 : -0.5);
        out[std::size_t(c)] = volume.ijkToRas(ijk);
    }
    return out;
}

Eigen::Matrix4d sliceToRas(const SlicePlane& plane) {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.block<3, 1>(0, 0) = plane.right;
    m.block<3, 1>(0, 1) = plane.up;
    m.block<3, 1>(0, 2) = plane.normal;
    m.block<3, 1>(0, 3) = plane.origin;
    return m;
}

void configureReslice(vtkImageReslice* reslice, const Volume& volume, const SlicePlane& plane,
                      double pixelMm, double background) {
    const Eigen::Matrix4d axes = localToRas(volume).inverse() * sliceToRas(plane);
    vtkNew<vtkMatrix4x4> m;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) m->SetElement(r, c, axes(r, c));
    reslice->SetResliceAxes(m);
    double u0 = 1e300, u1 = -1e300, v0 = 1e300, v1 = -1e300;
    for (const Vector3d& p : gridCornersRas(volume)) {
        const double u = plane.right.dot(p - plane.origin), v = plane.up.dot(p - plane.origin);
        u0 = std::min(u0, u);
        u1 = std::max(u1, u);
        v0 = std::min(v0, v);
        v1 = std::max(v1, v);
    }
    const int nu = std::max(1, int(std::ceil((u1 - u0) / pixelMm)) + 1);
    const int nv = std::max(1, int(std::ceil((v1 - v0) / pixelMm)) + 1);
    reslice->SetOutputDimensionality(2);
    reslice->SetOutputSpacing(pixelMm, pixelMm, 1.0);
    reslice->SetOutputOrigin(u0, v0, 0.0);
    reslice->SetOutputExtent(0, nu - 1, 0, nv - 1, 0, 0);
    reslice->SetInterpolationModeToLinear();
    reslice->SetBackgroundLevel(background);
}

std::pair<double, double> percentiles1And99(const Volume& volume) {
    if (volume.voxels.empty()) return {0.0, 0.0};
    const std::size_t n = volume.voxels.size();
    const std::size_t stride = std::max<std::size_t>(1, n / 200000);
    std::vector<float> sample;
    sample.reserve(n / stride + 1);
    for (std::size_t i = 0; i < n; i += stride) sample.push_back(volume.voxels[i]);
    auto at = [&](double q) {
        const std::size_t k =
            std::min(sample.size() - 1, std::size_t(q * double(sample.size() - 1)));
        std::nth_element(sample.begin(), sample.begin() + std::ptrdiff_t(k), sample.end());
        return double(sample[k]);
    };
    return {at(0.01), at(0.99)};
}

}  // namespace vrcm::detail
