// The Image module's logic (app/planner/logic/ImageLogic.h; issue 14) driven as the panel and
// the slice views drive it: the sample phantom opened with its fiducials and suggested plan; a
// plan on the image refused at Run until the image is registered; registration from touched
// fiducials making the station's plan; the two plans following each other; the registration
// saved and loaded as a .tfm; the scene file keeping it all (issue 16).
#include <gtest/gtest.h>

#include <QSignalSpy>
#include <QTemporaryDir>

#include "app/planner/logic/CalibrationLogic.h"
#include "app/planner/logic/DevicesLogic.h"
#include "app/planner/logic/ImageLogic.h"
#include "app/planner/logic/PlannerLogic.h"
#include "app/planner/logic/PlanningLogic.h"
#include "app/planner/logic/RunLogic.h"
#include "devices/files/SceneFile.h"
#include "tests/app/planner/logic/LogicTestSupport.h"

using namespace vrcm;

namespace {

struct Station {
    PlannerLogic logic;
    vrcm::testing::LogLines log{logic};
    Station() {
        logic.devices().setPlaybackSpeed(0.0);
        EXPECT_TRUE(logic.openScenario("default").ok());
    }
    ImageLogic& image() { return logic.image(); }
    // Every fiducial "touched" exactly where the sample phantom truly is.
    void touchAllExactly() {
        for (int i = 0; i < int(image().fiducials().size()); ++i) {
            const auto p = image().simulatedTouchPoint(i);
            ASSERT_TRUE(p.has_value()) << i;
            image().setTrackerPoint(i, *p, "test");
        }
    }
};

}  // namespace

TEST(ImageLogic, SamplePhantomPlanRunsOnlyOnceRegisteredAndMapsOntoTheScenario) {
    Station st;
    ImageLogic& im = st.image();
    QSignalSpy volume(&im, &ImageLogic::volumeChanged);
    ASSERT_TRUE(im.openSamplePhantom(st.logic.scenario()).ok());
    EXPECT_EQ(volume.count(), 1);
    ASSERT_TRUE(im.haveVolume());
    ASSERT_TRUE(im.simulatedPhantom().has_value());
    EXPECT_EQ(im.fiducials().size(), im.simulatedPhantom()->fiducials.size());
    EXPECT_GE(im.fiducials().size(), 6u);
    ASSERT_TRUE(im.haveImagePlan());
    EXPECT_TRUE(im.planOnImage());
    EXPECT_NE(im.volumeDescription().find("CT"), std::string::npos) << im.volumeDescription();

    // Not registered: no run (the run is refused before anything else is asked of it).
    EXPECT_FALSE(im.stationPlan().has_value());
    EXPECT_NE(im.runProblem().find("not registered"), std::string::npos) << im.runProblem();
    ASSERT_TRUE(st.logic.calibration().setIdealSelected(true).ok());
    const Status refused = st.logic.run().start();
    ASSERT_FALSE(refused.ok());
    EXPECT_NE(refused.message().find("register it"), std::string::npos) << refused.message();
    EXPECT_NE(st.logic.run().blockedReason().find("not registered"), std::string::npos);

    // Two touches are too few to register.
    for (int i = 0; i < 2; ++i) im.setTrackerPoint(i, *im.simulatedTouchPoint(i), "test");
    EXPECT_FALSE(im.registerFiducials().ok());
    EXPECT_FALSE(im.registration().has_value());

    // Exact touches: the registration is the phantom's true placement, and the suggested plan
    // lands on the scenario's own entry and target.
    st.touchAllExactly();
    QSignalSpy reg(&im, &ImageLogic::registrationChanged);
    ASSERT_TRUE(im.registerFiducials().ok());
    EXPECT_EQ(reg.count(), 1);
    ASSERT_TRUE(im.registration().has_value());
    EXPECT_LT(*im.registration()->freMm, 1e-6);
    EXPECT_LT((im.registration()->imageToTracker.matrix() -
               im.simulatedPhantom()->imageToTracker.matrix())
                  .cwiseAbs()
                  .maxCoeff(),
              1e-6);
    const auto plan = im.stationPlan();
    ASSERT_TRUE(plan.has_value());
    EXPECT_LT((plan->entryMm - st.logic.scenario().plan.entryMm).norm(), 1e-6);
    EXPECT_LT((plan->targetMm - st.logic.scenario().plan.targetMm).norm(), 1e-6);
    EXPECT_EQ(im.runProblem(), "");
    for (const auto& r : im.residualsMm()) {
        ASSERT_TRUE(r.has_value());
        EXPECT_LT(*r, 1e-6);
    }
    EXPECT_TRUE(st.log.contains("Registered: "));
}

TEST(ImageLogic, TheImagePlanAndTheStationPlanFollowEachOther) {
    Station st;
    ImageLogic& im = st.image();
    ASSERT_TRUE(im.openSamplePhantom(st.logic.scenario()).ok());
    st.touchAllExactly();
    ASSERT_TRUE(im.registerFiducials().ok());
    const Pose reg = im.registration()->imageToTracker;

    // The station's plan edited in the tracker frame: the image plan follows through the inverse.
    Plan p = *im.stationPlan();
    p.targetMm += Vector3d(4.0, -2.0, 1.0);
    st.logic.setPlan(p);
    ASSERT_TRUE(im.targetRas().has_value());
    EXPECT_LT((reg * *im.targetRas() - p.targetMm).norm(), 1e-9);
    EXPECT_TRUE(im.planOnImage());

    // Without a registration a tracker-frame plan takes the plan off the image (and the run
    // is no longer refused for the image).
    im.clearRegistration("test");
    EXPECT_NE(im.runProblem(), "");
    p.entryMm += Vector3d(1.0, 0.0, 0.0);
    st.logic.setPlan(p);
    EXPECT_FALSE(im.planOnImage());
    EXPECT_EQ(im.runProblem(), "");
    // Picking on the image puts it back on the image.
    im.setImageTarget(*im.targetRas() + Vector3d(0, 0, 1));
    EXPECT_TRUE(im.planOnImage());
    EXPECT_NE(im.runProblem(), "");
}

TEST(ImageLogic, FilesTheRegistrationTheFiducialsAndThePlanRoundTrip) {
    QTemporaryDir dir;
    ASSERT_TRUE(dir.isValid());
    const std::string base = dir.path().toStdString();
    Station st;
    ImageLogic& im = st.image();
    ASSERT_TRUE(im.openSamplePhantom(st.logic.scenario()).ok());
    st.touchAllExactly();
    ASSERT_TRUE(im.registerFiducials().ok());
    ASSERT_TRUE(im.saveRegistration(base + "/reg.tfm").ok());
    ASSERT_TRUE(im.saveFiducials(base + "/fid.mrk.json").ok());
    ASSERT_TRUE(im.saveImagePlan(base + "/plan.mrk.json").ok());
    const Pose reg = im.registration()->imageToTracker;
    const auto fiducials = im.fiducials();
    const Vector3d target = *im.targetRas();

    im.clearRegistration("test");
    im.clearFiducials();
    ASSERT_TRUE(im.loadRegistration(base + "/reg.tfm").ok());
    EXPECT_LT((im.registration()->imageToTracker.matrix() - reg.matrix()).cwiseAbs().maxCoeff(),
              1e-9);
    ASSERT_TRUE(im.loadFiducials(base + "/fid.mrk.json").ok());
    ASSERT_EQ(im.fiducials().size(), fiducials.size());
    for (std::size_t i = 0; i < fiducials.size(); ++i) {
        EXPECT_EQ(im.fiducials()[i].label, fiducials[i].label);
        EXPECT_LT((im.fiducials()[i].ras - fiducials[i].ras).norm(), 1e-6);
    }
    ASSERT_TRUE(im.loadImagePlan(base + "/plan.mrk.json").ok());
    EXPECT_LT((*im.targetRas() - target).norm(), 1e-6);

    // Refused files change nothing.
    const std::size_t n = im.fiducials().size();
    EXPECT_FALSE(im.loadFiducials(base + "/missing.mrk.json").ok());
    EXPECT_EQ(im.fiducials().size(), n);
    EXPECT_FALSE(im.loadRegistration(base + "/fid.mrk.json").ok());
    EXPECT_TRUE(im.registration().has_value());
    EXPECT_FALSE(im.openVolume(base + "/no-such.nrrd").ok());
    EXPECT_TRUE(im.haveVolume()) << "a refused volume closed the open one";
    EXPECT_TRUE(st.log.contains("Volume not opened"));
}

TEST(ImageLogic, TheSceneKeepsTheImageAndTheRegistrationWithItsProvenance) {
    StationScene scene;
    std::vector<ImageFiducial> fiducials;
    Pose reg;
    {
        Station st;
        ImageLogic& im = st.image();
        ASSERT_TRUE(im.openSamplePhantom(st.logic.scenario()).ok());
        st.touchAllExactly();
        im.setTrackerPoint(0, std::nullopt, "");  // one not touched
        ASSERT_TRUE(im.registerFiducials().ok());
        reg = im.registration()->imageToTracker;
        fiducials = im.fiducials();
        scene = st.logic.scene();
    }
    ASSERT_TRUE(scene.image.has_value());
    EXPECT_TRUE(scene.image->samplePhantom);
    const Result<StationScene> read = parseSceneFile(sceneFileToJson(scene), "s.vrcm-scene.json");
    ASSERT_TRUE(read.ok()) << read.message();

    Station other;
    ASSERT_FALSE(other.image().haveVolume());
    ASSERT_TRUE(other.logic.applyScene(*read, "s.vrcm-scene.json").ok());
    ImageLogic& im = other.image();
    ASSERT_TRUE(im.haveVolume());
    ASSERT_TRUE(im.simulatedPhantom().has_value());
    ASSERT_EQ(im.fiducials().size(), fiducials.size());
    EXPECT_FALSE(im.fiducials()[0].trackerMm.has_value());
    EXPECT_EQ(*im.fiducials()[1].trackerMm, *fiducials[1].trackerMm);
    ASSERT_TRUE(im.registration().has_value());
    EXPECT_EQ(im.registration()->imageToTracker.matrix(), reg.matrix());
    EXPECT_NE(im.registration()->source.find("from scene s.vrcm-scene.json"), std::string::npos);
    EXPECT_TRUE(im.planOnImage());
    EXPECT_EQ(im.runProblem(), "");
    EXPECT_TRUE(other.log.contains("it holds only if the patient or phantom has not moved"));

    // A scene naming a volume that cannot be read is refused whole: nothing changed.
    StationScene bad = *read;
    bad.image->samplePhantom = false;
    bad.image->volume = "/no/such/volume.nrrd";
    bad.plan.targetMm += Vector3d(1, 0, 0);
    const Plan before = other.logic.planning().plan();
    const Status s = other.logic.applyScene(bad, "bad.json");
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.message().find("image.volume"), std::string::npos) << s.message();
    EXPECT_EQ(other.logic.planning().plan().targetMm, before.targetMm);
    EXPECT_TRUE(im.registration().has_value());
}

// Touching the fiducials through the station (PlannerLogic::touchFiducial): refused without a
// tip calibration, or where the simulated person has nothing to touch; each touch read on the
// worker through the simulated tracker lands near the fiducial's true place (the touch error
// and the tracker's noise, not zero); the registration from them is close to the truth.
TEST(ImageLogic, TouchesThroughTheSimulatedTrackerRegisterNearTheTruth) {
    Station st;
    ImageLogic& im = st.image();
    ASSERT_TRUE(im.openSamplePhantom(st.logic.scenario()).ok());
    const Status noTip = st.logic.touchFiducial(0);
    ASSERT_FALSE(noTip.ok());
    EXPECT_NE(noTip.message().find("not calibrated"), std::string::npos) << noTip.message();
    ASSERT_TRUE(st.logic.calibration().setIdealSelected(true).ok());
    // A fiducial the phantom does not have (20 mm off every marker): nothing to touch.
    const int stray = im.addFiducial(im.fiducials()[0].ras + Vector3d(0, 0, 20.0));
    const Status nothing = st.logic.touchFiducial(stray);
    ASSERT_FALSE(nothing.ok());
    EXPECT_NE(nothing.message().find("sample phantom"), std::string::npos) << nothing.message();
    im.removeFiducial(stray);

    QSignalSpy finished(&st.logic, &PlannerLogic::touchFinished);
    double worst = 0.0, sum = 0.0;
    for (int i = 0; i < int(im.fiducials().size()); ++i) {
        ASSERT_TRUE(st.logic.touchFiducial(i).ok()) << i;
        EXPECT_TRUE(st.logic.touching());
        EXPECT_FALSE(st.logic.touchFiducial(i).ok()) << "one touch at a time";
        ASSERT_TRUE(vrcm::testing::waitFor([&] { return finished.count() == i + 1; }));
        EXPECT_TRUE(finished.last().at(1).toBool())
            << finished.last().at(2).toString().toStdString();
        ASSERT_TRUE(im.fiducials()[std::size_t(i)].trackerMm.has_value());
        const double err =
            (*im.fiducials()[std::size_t(i)].trackerMm - *im.simulatedTouchPoint(i)).norm();
        worst = std::max(worst, err);
        sum += err;
        EXPECT_NE(im.fiducials()[std::size_t(i)].trackerSource.find("touched ("),
                  std::string::npos);
    }
    // The simulated touch error is 0.5 mm RMS (3-D) on top of the tracker's error: not exact,
    // and within a few millimetres.
    EXPECT_GT(sum, 0.0);
    EXPECT_LT(worst, 6.0);
    ASSERT_TRUE(im.registerFiducials().ok());
    const Pose truth = im.simulatedPhantom()->imageToTracker;
    const Vector3d target = *im.targetRas();
    const double tre = (im.registration()->imageToTracker * target - truth * target).norm();
    EXPECT_LT(tre, 4.0) << "registration error at the target";
    EXPECT_GT(*im.registration()->freMm, 0.0);
}
