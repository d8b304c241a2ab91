// The figures of an image plan's run (devices/session/ImagePlanFigures.h): the station's tip in
// image RAS through the inverse registration, the true tip through the true placement, the
// distance to the lesion and the registration's error at the target, each only when it is known.
#include <gtest/gtest.h>

#include <cmath>

#include "devices/files/ScenarioFile.h"
#include "devices/session/ImagePlanFigures.h"

using namespace vrcm;

namespace {

struct Case {
    PhantomDesign d = designPhantom(loadScenario("default")).value();
    ImagePlan plan{d.entryRas, d.targetRas};
    // A finished run as the station saw it: at the entry, along the path, inserted its length.
    StepEvent atTarget(const Pose& registration) const {
        StepEvent e;
        e.haveMeasurement = true;
        const Vector3d entry = registration * plan.entryRas, target = registration * plan.targetRas;
        e.measuredTipMm = entry;
        e.measuredDirection = 3.0 * (target - entry).normalized();  // not unit: normalised
        e.depthCommandedMm = (target - entry).norm();
        return e;
    }
};

}  // namespace

TEST(ImagePlanFigures, TheTrueRegistrationHasNoErrorAndTheTipIsMeasuredFromTheLesion) {
    const Case c;
    const Vector3d trueTip = c.d.imageToTracker * (c.d.lesionCentreRas + Vector3d(1.0, -2.0, 2.0));
    const ImagePlanFigures f =
        imagePlanFigures(c.plan, c.d.imageToTracker, c.atTarget(c.d.imageToTracker), &c.d, trueTip);
    ASSERT_TRUE(f.finalTipRas && f.trueFinalTipRas && f.distanceToLesionMm &&
                f.targetRegistrationErrorMm);
    EXPECT_LT((*f.finalTipRas - c.plan.targetRas).norm(), 1e-9);
    EXPECT_LT((*f.trueFinalTipRas - (c.d.lesionCentreRas + Vector3d(1.0, -2.0, 2.0))).norm(), 1e-9);
    EXPECT_NEAR(*f.distanceToLesionMm, 3.0, 1e-9);
    EXPECT_TRUE(f.insideLesion);
    EXPECT_LT(*f.targetRegistrationErrorMm, 1e-9);
    // Beyond the radius: outside.
    const Vector3d far = c.d.imageToTracker * (c.d.lesionCentreRas + Vector3d(0, 0, 8.0));
    EXPECT_FALSE(
        imagePlanFigures(c.plan, c.d.imageToTracker, std::nullopt, &c.d, far).insideLesion);
}

TEST(ImagePlanFigures, ATurnedRegistrationMissesTheLesionByItsError) {
    const Case c;
    // Turned by 5 degrees about the image's R axis through the entry.
    const Pose turn =
        makePose(rotX(degToRad(5.0)), c.plan.entryRas - rotX(degToRad(5.0)) * c.plan.entryRas);
    const Pose wrong = c.d.imageToTracker * turn;
    const double depth = (c.plan.targetRas - c.plan.entryRas).norm();
    // The station reaches the target it was given; the truth sees where that is.
    const Vector3d trueTip = wrong * c.plan.targetRas;
    const ImagePlanFigures f = imagePlanFigures(c.plan, wrong, c.atTarget(wrong), &c.d, trueTip);
    ASSERT_TRUE(f.targetRegistrationErrorMm && f.distanceToLesionMm && f.finalTipRas);
    EXPECT_NEAR(*f.targetRegistrationErrorMm, 2.0 * depth * std::sin(degToRad(2.5)), 1e-9);
    EXPECT_NEAR(*f.distanceToLesionMm, *f.targetRegistrationErrorMm, 1e-9);
    // The station believes it is at the target.
    EXPECT_LT((*f.finalTipRas - c.plan.targetRas).norm(), 1e-9);
}

TEST(ImagePlanFigures, OnlyWhatIsKnownIsGiven) {
    const Case c;
    ImagePlanFigures f =
        imagePlanFigures(c.plan, c.d.imageToTracker, std::nullopt, nullptr, std::nullopt);
    EXPECT_FALSE(f.finalTipRas || f.trueFinalTipRas || f.distanceToLesionMm ||
                 f.targetRegistrationErrorMm);
    StepEvent unmeasured;
    f = imagePlanFigures(c.plan, c.d.imageToTracker, unmeasured, &c.d, std::nullopt);
    EXPECT_FALSE(f.finalTipRas || f.trueFinalTipRas || f.distanceToLesionMm);
    EXPECT_TRUE(f.targetRegistrationErrorMm);  // needs the phantom only
    f = imagePlanFigures(c.plan, c.d.imageToTracker, std::nullopt, nullptr, Vector3d(1, 2, 3));
    EXPECT_FALSE(f.trueFinalTipRas || f.distanceToLesionMm);  // no phantom, no lesion
    EXPECT_FALSE(stationTipMm(unmeasured));
}
