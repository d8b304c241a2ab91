#include "devices/session/ImagePlanFigures.h"

namespace vrcm {

std::optional<Vector3d> stationTipMm(const StepEvent& e) {
    if (!e.haveMeasurement) return std::nullopt;
    return Vector3d(e.measuredTipMm + e.depthCommandedMm * e.measuredDirection.normalized());
}

ImagePlanFigures imagePlanFigures(const ImagePlan& plan, const Pose& imageToTracker,
                                  const std::optional<StepEvent>& lastEvent,
                                  const PhantomDesign* phantom,
                                  const std::optional<Vector3d>& trueTipMm) {
    ImagePlanFigures f;
    if (lastEvent)
        if (const std::optional<Vector3d> tip = stationTipMm(*lastEvent))
            f.finalTipRas = imageToTracker.inverse() * *tip;
    if (!phantom) return f;
    f.targetRegistrationErrorMm =
        (imageToTracker * plan.targetRas - phantom->imageToTracker * plan.targetRas).norm();
    if (trueTipMm) {
        f.trueFinalTipRas = phantom->imageToTracker.inverse() * *trueTipMm;
        f.distanceToLesionMm = (*f.trueFinalTipRas - phantom->lesionCentreRas).norm();
        f.insideLesion = *f.distanceToLesionMm <= phantom->lesionRadiusMm;
    }
    return f;
}

}  // namespace vrcm
