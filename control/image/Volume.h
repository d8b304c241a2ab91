#pragma once
// A scalar 3-D image with its physical geometry: the one value type every layer passes around.
// The readers (devices/images, the only code that sees ITK) fill it, the fiducial detector and
// the phantom work on it, the planner's slice views draw it. No codec here, no ITK, no VTK.
//
// Frames (docs/images.md). A voxel index (i, j, k), 0-based, at the voxel centre, maps to
// patient coordinates in millimetres by
//     p_LPS = originLps + directionLps * diag(spacingMm) * (i, j, k)^T
// LPS is the DICOM / ITK / NRRD patient frame: x grows to the patient's Left, y to Posterior,
// z to Superior. RAS (3D Slicer's world, NIfTI's qform/sform) is the same frame with x and y
// negated: p_RAS = diag(-1, -1, 1) p_LPS. Every reader converts to LPS on the way in, so a
// Volume never carries a RAS geometry; image plans and fiducials are kept in RAS (as Slicer
// keeps them) and converted with lpsToRas / rasToLps.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "control/core/Error.h"
#include "control/geometry/Geometry.h"

namespace vrcm {

// The pixel type a file stored; voxels are held as float whatever it was (every 8- and 16-bit
// type is exact in float; CT values in HU after the file's rescale slope and intercept).
enum class PixelType { UInt8, Int8, UInt16, Int16, UInt32, Int32, UInt64, Int64, Float32, Float64 };
const char* toString(PixelType t);

// Where a volume came from.
struct VolumeSource {
    std::string path;         // the file or DICOM folder as given
    std::string format;       // "NRRD", "NIfTI", "MetaImage", "DICOM"
    std::string seriesUid;    // DICOM: the Series Instance UID read
    std::string description;  // DICOM: Series Description
    std::string modality;     // DICOM: Modality ("CT", "MR", ...)
    PixelType storedType = PixelType::Float32;
};

struct Volume {
    std::array<int, 3> size{0, 0, 0};                 // voxels along i, j, k
    Vector3d spacingMm = Vector3d::Ones();            // along i, j, k
    Matrix3d directionLps = Matrix3d::Identity();     // columns: unit i, j, k directions (LPS)
    Vector3d originLps = Vector3d::Zero();            // centre of voxel (0, 0, 0), LPS mm
    std::vector<float> voxels;                        // i fastest, then j, then k
    VolumeSource source;

    std::size_t voxelCount() const {
        return static_cast<std::size_t>(size[0]) * static_cast<std::size_t>(size[1]) *
               static_cast<std::size_t>(size[2]);
    }
    std::size_t index(int i, int j, int k) const {
        return static_cast<std::size_t>(i) +
               static_cast<std::size_t>(size[0]) *
                   (static_cast<std::size_t>(j) + static_cast<std::size_t>(size[1]) * static_cast<std::size_t>(k));
    }
    float at(int i, int j, int k) const { return voxels[index(i, j, k)]; }
    bool contains(int i, int j, int k) const {
        return i >= 0 && j >= 0 && k >= 0 && i < size[0] && j < size[1] && k < size[2];
    }

    // Voxel index (continuous) to patient coordinates and back, as 4x4 homogeneous matrices.
    Eigen::Matrix4d ijkToLps() const;
    Eigen::Matrix4d ijkToRas() const;
    Vector3d ijkToLps(const Vector3d& ijk) const;
    Vector3d ijkToRas(const Vector3d& ijk) const;
    Vector3d lpsToIjk(const Vector3d& lps) const;
    Vector3d rasToIjk(const Vector3d& ras) const;

    // Largest angle (degrees) between a grid axis and the nearest patient axis: 0 for an
    // axial, sagittal or coronal acquisition, more for an oblique one.
    double obliquityDeg() const;

    // Sizes positive, voxel count matching, spacing positive and finite, direction orthonormal
    // (a left-handed grid, determinant -1, is valid: many NIfTI files are stored so).
    Status validate() const;
};

// diag(-1, -1, 1, 1): LPS to RAS and back (it is its own inverse).
Eigen::Matrix4d lpsToRasMatrix();
inline Vector3d lpsToRas(const Vector3d& p) { return {-p.x(), -p.y(), p.z()}; }
inline Vector3d rasToLps(const Vector3d& p) { return {-p.x(), -p.y(), p.z()}; }

}  // namespace vrcm
