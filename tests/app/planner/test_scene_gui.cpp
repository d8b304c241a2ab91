// File > Save scene / Open scene in the window, under Xvfb: a scene saved from one station
// brings another back to the same world, plan, workflow choice, calibration choice, device
// URLs and camera; the last scene reopens at start; a scene that cannot be applied changes
// nothing and says why; a last scene that no longer opens is forgotten.
#include <gtest/gtest.h>

#include <QSettings>
#include <QStatusBar>
#include <QTemporaryDir>
#include <QTest>
#include <fstream>

#include "app/planner/MainWindow.h"
#include "app/planner/logic/CalibrationLogic.h"
#include "app/planner/logic/DevicesLogic.h"
#include "app/planner/logic/PlannerLogic.h"
#include "app/planner/logic/PlanningLogic.h"
#include "app/planner/logic/RunLogic.h"
#include "devices/files/ScenarioFile.h"
#include "devices/files/SceneFile.h"
#include "render/Scene.h"
#include "tests/app/planner/GuiTestSupport.h"
#include "widgets/panels/DevicesPanel.h"
#include "widgets/panels/WorkflowPanel.h"
#include "widgets/view/ViewWidget.h"

using vrcm::MainWindow;
using vrcm::Vector3d;

namespace {

struct Shown {
    MainWindow w;
    explicit Shown(const char* scenario) {
        w.resize(1280, 900);
        w.show();
        EXPECT_TRUE(QTest::qWaitForWindowExposed(&w));
        w.setScenario(vrcm::loadScenario(scenario));
    }
};

}  // namespace

TEST(SceneGui, ASavedSceneBringsAnotherStationBackAndReopensAtStart) {
    QTemporaryDir dir;
    const QString path = dir.filePath("bench.vrcm-scene.json");
    vrcm::Scene::CameraPose pose;
    vrcm::Plan plan;
    QString parameterKey;
    double parameterValue = 0.0;
    {
        Shown a("skewed");
        MainWindow& w = a.w;
        ASSERT_TRUE(w.workflowPanel()->setWorkflow("virtual-rcm"));
        w.workflowPanel()->setConfirmInsertion(false);
        w.workflowPanel()->setInsertAfterAlignment(false);
        const QString key = w.workflowPanel()->parameterValues().firstKey();
        ASSERT_TRUE(w.workflowPanel()->setParameterValue(
            key, w.workflowPanel()->parameterValues()[key] * 0.5));
        parameterKey = key;
        parameterValue = w.workflowPanel()->parameterValues()[key];
        ASSERT_TRUE(w.logic().calibration().setIdealSelected(true).ok());
        plan = w.logic().planning().plan();
        plan.targetMm += Vector3d(2.0, -1.5, 0.0);
        vrcm::testing::typePlan(w, plan.entryMm, plan.targetMm);
        plan = w.logic().planning().plan();  // as the panel's fields give it
        w.view()->scene().viewAlongPath();
        pose = w.view()->scene().camera();
        ASSERT_EQ(w.saveScene(path), "");
        EXPECT_TRUE(w.statusBar()->currentMessage().startsWith("Scene saved: "))
            << w.statusBar()->currentMessage().toStdString();
    }
    {
        Shown b("default");
        MainWindow& w = b.w;
        ASSERT_EQ(w.openScene(path), "");
        EXPECT_EQ(w.logic().scenario().name, "skewed");
        EXPECT_LT((w.logic().planning().plan().entryMm - plan.entryMm).norm(), 1e-9);
        EXPECT_LT((w.logic().planning().plan().targetMm - plan.targetMm).norm(), 1e-9);
        EXPECT_EQ(w.workflowPanel()->workflow(), "virtual-rcm");
        EXPECT_FALSE(w.logic().run().choice().confirmInsertion);
        EXPECT_FALSE(w.workflowPanel()->insertAfterAlignment());
        EXPECT_DOUBLE_EQ(w.workflowPanel()->parameterValues()[parameterKey], parameterValue)
            << parameterKey.toStdString()
            << ": the panel shows the scene's parameter (Run takes it from there)";
        EXPECT_TRUE(w.logic().calibration().idealSelected());
        EXPECT_EQ(w.devicesPanel()->trackerUrl(), "sim");
        const vrcm::Scene::CameraPose c = w.view()->scene().camera();
        EXPECT_LT((c.positionMm - pose.positionMm).norm(), 1e-6);
        EXPECT_LT((c.focalPointMm - pose.focalPointMm).norm(), 1e-6);
        EXPECT_LT((c.viewUp.normalized() - pose.viewUp.normalized()).norm(), 1e-6);
    }
    {
        // A third station started without a scenario of its own reopens the last scene.
        Shown c("default");
        c.w.reopenLastScene();
        EXPECT_EQ(c.w.logic().scenario().name, "skewed");
    }

    // A scene whose plan is out of the robot's reach: refused, nothing changed, the reason said.
    vrcm::Result<vrcm::StationScene> scene = vrcm::loadSceneFile(path.toStdString());
    ASSERT_TRUE(scene.ok()) << scene.message();
    scene.value().plan.targetMm = scene->plan.entryMm + Vector3d(0, 0, -5000.0);
    const QString far = dir.filePath("far.vrcm-scene.json");
    ASSERT_TRUE(vrcm::saveSceneFile(far.toStdString(), *scene).ok());
    scene.value().plan = plan;
    scene.value().robotUrl = "carrier-pigeon://robot";
    const QString bad = dir.filePath("bad-url.vrcm-scene.json");
    ASSERT_TRUE(vrcm::saveSceneFile(bad.toStdString(), *scene).ok());
    {
        Shown d("default");
        const vrcm::Plan before = d.w.logic().planning().plan();
        const QString why = d.w.openScene(far);
        EXPECT_TRUE(why.startsWith("plan: ")) << why.toStdString();
        EXPECT_TRUE(d.w.statusBar()->currentMessage().startsWith("Scene not opened: plan: "));
        EXPECT_EQ(d.w.logic().scenario().name, "default");
        EXPECT_EQ(d.w.logic().planning().plan().targetMm, before.targetMm);
        const QString url = d.w.openScene(bad);
        EXPECT_TRUE(url.startsWith("devices.robot: ")) << url.toStdString();
        EXPECT_EQ(d.w.logic().scenario().name, "default");
    }

    // The last scene no longer opens (overwritten with junk): said, forgotten, default kept.
    std::ofstream(path.toStdString()) << "{ not a scene";
    QSettings().setValue("lastScene", path);
    {
        Shown e("default");
        e.w.reopenLastScene();
        EXPECT_EQ(e.w.logic().scenario().name, "default");
        EXPECT_FALSE(QSettings().contains("lastScene"));
    }
}
