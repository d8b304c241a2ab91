#pragma once
// Internal to render/: a Volume as VTK image data and the reslice of it on a slice plane,
// shared by SliceScene (the 2-D views) and Scene (the slices in the 3-D view). Not for widgets.
//
// The VTK image is the volume's grid in its "local" frame: origin 0, spacing spacingMm, no
// direction (VTK 9.1's filters ignore an image's direction matrix), so
//     p_RAS = localToRas * p_local,   localToRas = ijkToRas * diag(1 / spacingMm, 1).
// A reslice maps its output point (u, v, 0) of the slice plane to the local frame through
// ResliceAxes = rasToLocal * sliceToRas, which keeps an oblique grid's geometry exact.
#include <array>

#include <vtkSmartPointer.h>
#include <Eigen/Core>

#include "control/image/Volume.h"
#include "render/SliceScene.h"

class vtkImageData;
class vtkImageReslice;

namespace vrcm::detail {

// The image shares the volume's voxels (no copy): keep the volume alive while it is used.
vtkSmartPointer<vtkImageData> makeVtkImage(const Volume& volume);
// A 1-voxel image of `value`: the input of a reslice while no volume is shown (a reslice with
// no input makes VTK log an error at each render).
vtkSmartPointer<vtkImageData> makePlaceholderImage(double value);
Eigen::Matrix4d localToRas(const Volume& volume);
// The 8 outer corners of the grid (voxel edges, half a voxel beyond the centres), RAS.
std::array<Vector3d, 8> gridCornersRas(const Volume& volume);
// The plane's 4x4 slice-to-RAS matrix (columns right, up, normal, origin).
Eigen::Matrix4d sliceToRas(const SlicePlane& plane);
// A linear reslice of `image` (made by makeVtkImage from `volume`) on `plane`, covering the
// grid's projection onto the plane with square pixels of pixelMm; voxels outside the grid get
// `background`. The output's points are in the plane's (u, v) coordinates (mm).
void configureReslice(vtkImageReslice* reslice, const Volume& volume, const SlicePlane& plane,
                      double pixelMm, double background);
// The 1st and 99th percentiles of the voxels (sampled when there are many).
std::pair<double, double> percentiles1And99(const Volume& volume);

}  // namespace vrcm::detail
