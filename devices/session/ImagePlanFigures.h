#pragma once
// The figures of a run driven by an image plan (docs/images.md, "Image plans drive runs"), for
// `vrcm run --plan` and the planner alike: where the needle ended in the image, as the station
// believes it and, with ground truth, as it truly is against the phantom of the simulated world.
// Frames: image RAS (mm) for the plan and the *Ras points; the tracker frame for trueTipMm and
// the step event's points. Plain C++ and Eigen.
#include <optional>

#include "control/geometry/Geometry.h"
#include "control/workflow/RunTypes.h"
#include "devices/files/MarkupsFile.h"
#include "devices/phantom/Phantom.h"

namespace vrcm {

struct ImagePlanFigures {
    // The tip as the station believes it: the last reading's tip carried along the needle by the
    // commanded depth (as a run without truth measures it), mapped by the inverse registration.
    // Absent when the run took no reading.
    std::optional<Vector3d> finalTipRas;
    // With ground truth and a phantom: the true tip mapped by the inverse of the TRUE placement
    // (the phantom's imageToTracker), its distance from the true lesion centre, and whether that
    // is within the lesion's radius.
    std::optional<Vector3d> trueFinalTipRas;
    std::optional<double> distanceToLesionMm;
    bool insideLesion = false;
    // With a phantom: |registration * target - placement * target| (target: the plan's, RAS).
    std::optional<double> targetRegistrationErrorMm;
};

// The tip the station believes in after a step (tracker frame): measuredTipMm +
// depthCommandedMm * measuredDirection; absent without a measurement.
std::optional<Vector3d> stationTipMm(const StepEvent& event);

// `lastEvent`: the run's last step event (absent: it made none); `phantom`: the world's (null:
// none); `trueTipMm`: the true tip when the run is over (absent without ground truth).
ImagePlanFigures imagePlanFigures(const ImagePlan& plan, const Pose& imageToTracker,
                                  const std::optional<StepEvent>& lastEvent,
                                  const PhantomDesign* phantom,
                                  const std::optional<Vector3d>& trueTipMm);

}  // namespace vrcm
