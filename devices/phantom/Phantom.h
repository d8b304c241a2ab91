#pragma once
// The embedded phantom: a CT-like box phantom placed in a scenario's world so that its
// suggested plan (entry on the skin, target at the lesion centre) maps exactly onto the
// scenario's entry and target. `vrcm phantom` writes it as files; in simulation the same design
// is part of the world (`vrcm run --plan` measures the needle against its lesion; a simulated
// person touches its fiducials, fiducialsInTracker). Plain C++ and Eigen.
//
// The design, in image RAS (mm; the box's axes are the patient axes R, A, S):
//   - a box of soft tissue (45 HU) under a 2 mm skin (60 HU) and an 8 mm fat layer (-90 HU),
//     in air (-1000 HU); 180 mm (R-L) by 160 mm (S-I), deep enough (A-P) for the plan;
//   - the entry on the anterior face, the lesion (120 HU, radius 7.5 mm) straight below it at
//     the plan's depth |target - entry|, its centre the target;
//   - 7 spherical fiducials (2400 HU, radius 2.5 mm, a ceramic or metal bead) centred on the
//     skin surface: four on the anterior face, one on each side face and one on the superior
//     face, so that they are not coplanar and surround the target from above;
//   - imageToTracker, a rigid transform taking the image's anterior axis onto the plan's
//     direction reversed (entry - target), the image's right axis onto the tracker's x made
//     perpendicular to it, and the target onto the scenario's target: then the entry maps onto
//     the scenario's entry, and the skin is perpendicular to the path at the entry, as the
//     planner draws the skin patch.
// The acquisition grid (LPS, as a scanner's): axial (direction cosines identity in LPS) or
// turned by obliqueDeg about the fixed axis (1, 0.5, 0.25)/|.| for an oblique acquisition,
// covering the box with a 10 mm margin. Voxel values: each surface is blended over the voxel's
// extent across it (partial volume), then Gaussian noise of SD noiseHu (seeded, so a seed gives
// the same volume).
#include <string>
#include <vector>

#include "control/core/Error.h"
#include "control/geometry/Geometry.h"
#include "control/image/Volume.h"
#include "devices/files/Scenario.h"

namespace vrcm {

struct PhantomOptions {
    unsigned long long seed = 1;
    double obliqueDeg = 0.0;
    Vector3d spacingMm{1.0, 1.0, 1.5};
    double noiseHu = 12.0;
};

struct PhantomHu {
    double air = -1000.0, skin = 60.0, fat = -90.0, tissue = 45.0, lesion = 120.0, fiducial = 2400.0;
};

struct PhantomFiducial {
    std::string label;            // "F-1", ...
    Vector3d ras = Vector3d::Zero();  // centre, image RAS mm
};

struct PhantomDesign {
    std::string scenario;
    PhantomOptions options;
    PhantomHu hu;
    Vector3d boxCentreRas = Vector3d::Zero();
    Vector3d boxSizeMm = Vector3d::Zero();     // R-L, A-P, S-I
    double skinMm = 2.0, fatMm = 8.0;
    Vector3d lesionCentreRas = Vector3d::Zero();
    double lesionRadiusMm = 7.5;
    double fiducialRadiusMm = 2.5;
    std::vector<PhantomFiducial> fiducials;
    Vector3d entryRas = Vector3d::Zero();      // suggested plan, image RAS
    Vector3d targetRas = Vector3d::Zero();     // = lesionCentreRas
    Pose imageToTracker = Pose::Identity();    // image RAS -> tracker
    Volume grid;                               // the acquisition geometry (no voxels)
};

// Refused (BadInput) when the plan is too shallow for the phantom's layers and lesion, too deep
// for a box of at most 400 mm, or the options are out of range (spacing 0.2-5 mm, obliquity
// 0-60 degrees, noise 0-200 HU).
Result<PhantomDesign> designPhantom(const Scenario& scenario, const PhantomOptions& options = {});

// The CT values of the design on its grid (HU, float).
Volume renderPhantom(const PhantomDesign& design);

// The fiducial centres as a tracked tool touching them would report them in the tracker frame:
// imageToTracker applied, plus isotropic Gaussian error of 3-D RMS touchErrorRmsMm (per-axis
// SD touchErrorRmsMm / sqrt(3)), seeded.
std::vector<Vector3d> touchFiducials(const PhantomDesign& design, double touchErrorRmsMm, unsigned long long seed);

// The true fiducial centres in the tracker frame, imageToTracker * ras (no touch error): where a
// simulated person puts the tool's tip to digitise them (HandHeldTouchMotion::pointMm,
// devices/session/PointDigitising.h), in the order of design.fiducials.
std::vector<Vector3d> fiducialsInTracker(const PhantomDesign& design);

// phantom.json (the manifest devices/images/PhantomFiles.h writes) read back: the design with its
// grid's geometry (no voxels; renderPhantom gives them). `path` is the file or the folder holding
// it. Members the design does not use are ignored; a missing or malformed one is refused
// (BadInput naming the file and the field, Io when the file cannot be read), as is an
// image_to_tracker that is not a rotation.
Result<PhantomDesign> parsePhantomManifest(const std::string& text,
                                           const std::string& origin = "phantom.json");
Result<PhantomDesign> readPhantomManifest(const std::string& path);

}  // namespace vrcm
