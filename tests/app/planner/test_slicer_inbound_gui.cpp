// The plan from 3D Slicer in the station (issue 12, "Inbound"), under Xvfb: a non-modal notice
// while only part of it has come, then the question "Use the plan from 3D Slicer?". Ignore
// leaves the plan; Use sets it through the Planning panel (its undo step, its validation, which
// refuses a plan out of reach with the usual message). Slicer's `start` asks first.
#include <gtest/gtest.h>

#include <QApplication>
#include <QLabel>
#include <QPushButton>
#include <QTest>
#include <QUndoStack>

#include "app/planner/MainWindow.h"
#include "app/planner/logic/PlannerLogic.h"
#include "app/planner/logic/PlanningLogic.h"
#include "app/planner/logic/RunLogic.h"
#include "devices/files/ScenarioFile.h"
#include "devices/igtl/IgtlWire.h"
#include "render/Scene.h"
#include "widgets/common/EStopDialog.h"
#include "widgets/panels/PlanningPanel.h"
#include "widgets/view/ViewWidget.h"

using namespace vrcm;

namespace {

QWidget* openDialog(const char* name) {
    for (QWidget* w : QApplication::topLevelWidgets())
        if (w->objectName() == name && w->isVisible()) return w;
    return nullptr;
}

QWidget* waitDialog(const char* name) {
    QWidget* d = nullptr;
    EXPECT_TRUE(QTest::qWaitFor([&] { return (d = openDialog(name)) != nullptr; }, 10000)) << name;
    return d;
}

void press(QWidget* dialog, const char* button) {
    ASSERT_NE(dialog, nullptr);
    auto* b = dialog->findChild<QPushButton*>(button);
    ASSERT_NE(b, nullptr) << button;
    QTest::mouseClick(b, Qt::LeftButton);
}

IgtlMessage entryTarget(const Vector3d& e, const Vector3d& t) {
    IgtlPoint a, b;
    a.name = "Entry";
    a.positionMm = e;
    b.name = "Target";
    b.positionMm = t;
    return makePoints("Plan", {a, b});
}

}  // namespace

TEST(SlicerInboundGui, ThePlanIsOfferedAndUsedOnlyWhenAccepted) {
    MainWindow w;
    w.resize(1280, 900);
    w.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&w));
    w.setScenario(loadScenario("default"));
    PlannerLogic& logic = w.logic();
    ASSERT_TRUE(logic.startSlicerLink("127.0.0.1:0").ok());
    TcpConnection slicer = TcpConnection::connect("127.0.0.1", logic.slicerLinkPort(), 2.0);
    PlanningPanel* panel = w.planningPanel();
    const Vector3d e0 = panel->entry(), t0 = panel->target();

    // Only the entry: a notice lists what came, nothing is asked.
    IgtlPoint only;
    only.name = "E";
    only.positionMm = e0 + Vector3d(1, 0, 0);
    sendIgtl(slicer, makePoints("Entry", {only}), 1.0);
    QWidget* notice = waitDialog("slicerInboundNotice");
    ASSERT_NE(notice, nullptr);
    const QString noticeText = notice->findChild<QLabel*>("messageText")->text();
    EXPECT_TRUE(noticeText.contains("Target: not received")) << noticeText.toStdString();
    EXPECT_TRUE(noticeText.contains("POINT 'Entry'")) << noticeText.toStdString();
    EXPECT_EQ(openDialog("slicerPlanQuestion"), nullptr);

    // Entry and target: asked; Ignore leaves the plan as it was.
    const Vector3d t1 = t0 + Vector3d(4, -2, 0);
    sendIgtl(slicer, entryTarget(e0, t1), 1.0);
    QWidget* q = waitDialog("slicerPlanQuestion");
    ASSERT_NE(q, nullptr);
    EXPECT_EQ(openDialog("slicerInboundNotice"), nullptr) << "the notice gave way to the question";
    const QString text = q->findChild<QLabel*>("messageText")->text();
    EXPECT_TRUE(text.contains("Use the plan from 3D Slicer?"));
    EXPECT_TRUE(text.contains("no ImageToTracker: the points are tracker coordinates"));
    EXPECT_EQ(w.view()->scene().orientationLabels(), "x y z")
        << "no image registered: the tracker's axes";
    EXPECT_TRUE(text.contains("within reach")) << text.toStdString();
    EXPECT_EQ(panel->target(), t0);
    press(q, "no");
    QTest::qWait(50);
    EXPECT_EQ(panel->target(), t0);
    EXPECT_EQ(logic.planning().plan().targetMm, t0);

    // Sent again (moved a little): asked again; Use sets it as a typed plan, with its undo step.
    const Vector3d t2 = t1 + Vector3d(0, 0, -1);
    sendIgtl(slicer, entryTarget(e0, t2), 1.0);
    q = waitDialog("slicerPlanQuestion");
    press(q, "yes");
    ASSERT_TRUE(QTest::qWaitFor([&] { return (panel->target() - t2).norm() < 1e-4; }, 5000));
    EXPECT_LT((logic.planning().plan().targetMm - t2).norm(), 1e-4);
    EXPECT_EQ(panel->undoStack()->undoText(), QString("Plan from 3D Slicer"));
    panel->undoStack()->undo();
    EXPECT_EQ(panel->target(), t0);

    // Out of reach: asked (the question says so), and Use is refused with the usual message.
    sendIgtl(slicer, entryTarget(Vector3d(600, 0, -90), Vector3d(600, 0, -170)), 1.0);
    q = waitDialog("slicerPlanQuestion");
    press(q, "yes");
    QTest::qWait(50);
    EXPECT_TRUE(panel->messageIsError());
    EXPECT_TRUE(panel->message().contains("reach")) << panel->message().toStdString();
    EXPECT_EQ(panel->target(), t0);

    // start: asked before anything runs; declined, nothing runs.
    sendIgtl(slicer, makeString("VrcmCommand", "start"), 1.0);
    QWidget* s = waitDialog("slicerStartQuestion");
    ASSERT_NE(s, nullptr);
    EXPECT_FALSE(logic.run().running());
    press(s, "no");
    QTest::qWait(50);
    EXPECT_FALSE(logic.run().running());

    // A registration arrives: the orientation marker says R, A, S, turned as the image is.
    const Matrix3d r = Eigen::AngleAxisd(0.5, Vector3d::UnitZ()).toRotationMatrix();
    sendIgtl(slicer, makeTransform("ImageToTracker", makePose(r, Vector3d(5, -3, 2))), 1.0);
    ASSERT_TRUE(
        QTest::qWaitFor([&] { return w.view()->scene().orientationLabels() == "R A S"; }, 5000));
    EXPECT_LT((w.view()->scene().orientationMatrix() - r).norm(), 1e-4);
    logic.stopSlicerLink();
}
