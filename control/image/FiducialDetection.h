#pragma once
// Automatic detection of bright spherical fiducials (metal or ceramic beads) in a volume, to be
// offered to the user for confirmation, never used unconfirmed. Three steps on the voxel grid:
//   1. threshold: voxels brighter than `threshold` (HU in CT; beads are far above soft tissue
//      and above most bone);
//   2. connected components of those voxels (26-connectivity);
//   3. per component, the intensity-weighted centroid sum w_v x_v / sum w_v with
//      w_v = value_v - threshold, in continuous voxel indices, then mapped to LPS and RAS by the
//      volume's geometry (so oblique grids are handled exactly).
// A component is kept when its size and shape fit a sphere: equivalent diameter (the sphere of
// the component's volume in mm^3) within [minDiameterMm, maxDiameterMm], roundness (the smallest
// over the largest principal RMS extent, in mm, 1 for a sphere) at least minRoundness, and not
// cut by the edge of the volume. Rejected components are returned with the reason, so a user
// can see why a marker was missed.
#include <string>
#include <vector>

#include "control/core/Error.h"
#include "control/image/Volume.h"

namespace vrcm {

struct FiducialDetectionOptions {
    double threshold = 1000.0;
    double minDiameterMm = 2.0;
    double maxDiameterMm = 10.0;
    double minRoundness = 0.6;
    int maxComponents = 5000;  // refuse beyond: the threshold is too low for this image
};

struct FiducialCandidate {
    Vector3d ijk = Vector3d::Zero();   // continuous voxel index of the centroid
    Vector3d lps = Vector3d::Zero();   // mm
    Vector3d ras = Vector3d::Zero();   // mm
    int voxelCount = 0;
    double diameterMm = 0.0;           // of the sphere with the component's volume
    double roundness = 0.0;
    double peak = 0.0;                 // brightest voxel value
    bool accepted = false;
    std::string reason;                // why it was rejected; empty when accepted
};

struct FiducialDetection {
    std::vector<FiducialCandidate> candidates;  // every component, in scan order (k, j, i)
    std::vector<FiducialCandidate> accepted() const;
};

Result<FiducialDetection> detectSphericalFiducials(const Volume& volume,
                                                   const FiducialDetectionOptions& options = {});

}  // namespace vrcm
