#pragma once
// ITK transform text files (.tfm, .txt; "#Insight Transform File V1.0"), holding one linear
// transform, read and written the way 3D Slicer reads and writes a linear transform node (such
// as ImageToTracker) to them. Two conventions meet here and both are applied explicitly:
//   1. ITK works in LPS, Slicer in RAS: T_RAS = F T_LPS F with F = diag(-1, -1, 1, 1)
//      (vtkITKTransformConverter);
//   2. Slicer stores a node's transform FROM its parent (ITK's resampling direction), so the
//      file of ImageToTracker holds the inverse: file = F inverse(ImageToTracker_RAS) F.
// So writeSlicerTransformFile(path, imageToTracker) writes what Slicer would write for a node
// whose "transform to parent" is imageToTracker, and readSlicerTransformFile gives it back.
//
// The text format: lines "Transform: <class>_<double|float>_3_3", "Parameters: ...",
// "FixedParameters: ..."; lines starting with '#' are comments (ITK skips them). Read: the
// classes Slicer reads as linear transforms that occur in practice: AffineTransform,
// MatrixOffsetTransformBase, Rigid3DTransform, Euler3DTransform, VersorRigid3DTransform,
// Similarity3DTransform, TranslationTransform, IdentityTransform, and a CompositeTransform of
// exactly one of them; with its centre (FixedParameters), x' = A (x - c) + t + c. Several
// transforms in one file are refused, as Slicer refuses them. Written: AffineTransform_double_3_3
// with centre 0, as Slicer writes a linear transform.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "control/core/Error.h"
#include "control/geometry/Geometry.h"

namespace vrcm {

// The file's transform exactly as stored (LPS, resampling direction): x' = M x.
Result<Eigen::Matrix4d> parseItkTransformText(const std::string& text, const std::string& origin = "transform");
// One AffineTransform_double_3_3 of M (LPS), centre 0; `comments` become '#' lines after the
// header (provenance; ITK and Slicer ignore them).
std::string itkTransformText(const Eigen::Matrix4d& m, const std::vector<std::string>& comments = {});

// A Slicer linear transform node's "transform to parent" (RAS), e.g. ImageToTracker.
Result<Eigen::Matrix4d> readSlicerTransformFile(const std::string& path);
Status writeSlicerTransformFile(const std::string& path, const Eigen::Matrix4d& toParentRas,
                                const std::vector<std::string>& comments = {});

// The same for a rigid transform: reading refuses a matrix that is not a rotation (scale,
// shear or reflection beyond `tolerance` in any element of R^T R - I, or det R < 0).
Result<Pose> readRigidTransformFile(const std::string& path, double tolerance = 1e-4);
Status writeRigidTransformFile(const std::string& path, const Pose& toParentRas,
                               const std::vector<std::string>& comments = {});

// F M F with F = diag(-1, -1, 1, 1): LPS to RAS and back (its own inverse).
Eigen::Matrix4d flipLpsRas(const Eigen::Matrix4d& m);

}  // namespace vrcm
