// The planner driven as a user drives it, under Xvfb: clicks and typed values into the
// panels, the view's pick mode and sphere dragging, runs on the worker thread with the
// simulated robot, the E-STOP (button and key), pause/resume/stop, and the pixels of the
// window's capture.
#include <gtest/gtest.h>

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QElapsedTimer>
#include <QImage>
#include <QLabel>
#include <QLineEdit>
#include <QMouseEvent>
#include <QPushButton>
#include <QRadioButton>
#include <QSignalSpy>
#include <QStatusBar>
#include <QTableWidget>
#include <QTest>
#include <QTimer>
#include <QUndoStack>
#include <QtCharts/QChartView>

#include <cmath>

#include "app/planner/MainWindow.h"
#include "app/planner/PlanGeometry.h"
#include "app/planner/logic/CalibrationLogic.h"
#include "app/planner/logic/DeviceHub.h"
#include "app/planner/logic/PlannerLogic.h"
#include "app/planner/logic/PlanningLogic.h"
#include "app/planner/logic/ResultsLogic.h"
#include "app/planner/logic/RunController.h"
#include "devices/files/ScenarioFile.h"
#include "render/Scene.h"
#include "tests/app/planner/GuiTestSupport.h"
#include "widgets/common/EStopButton.h"
#include "widgets/panels/CalibrationPanel.h"
#include "widgets/panels/PlanningPanel.h"
#include "widgets/panels/ResultsPanel.h"
#include "widgets/panels/WorkflowPanel.h"
#include "widgets/plots/HeatMapWidget.h"
#include "widgets/plots/PlotsWidget.h"
#include "widgets/view/ViewWidget.h"

Q_DECLARE_METATYPE(vrcm::RunResult)

using vrcm::MainWindow;
using vrcm::Vector3d;

namespace {

using vrcm::testing::typeInto;
using vrcm::testing::typePlan;

// Bounds on how long a condition may take to come true: generous safety nets so a broken
// build fails instead of hanging; nothing is asserted about how long things take.
constexpr int kRunTimeoutMs = 120000;

template <class T>
T* child(QObject& parent, const char* name) {
    T* c = parent.findChild<T*>(name);
    EXPECT_NE(c, nullptr) << "no widget named " << name;
    return c;
}

void click(QWidget* w) {
    ASSERT_NE(w, nullptr);
    ASSERT_TRUE(w->isEnabled()) << w->objectName().toStdString() << " is disabled";
    QTest::mouseClick(w, Qt::LeftButton);
}

void selectData(QComboBox* box, const QString& key) {
    ASSERT_NE(box, nullptr);
    const int i = box->findData(key);
    ASSERT_GE(i, 0) << key.toStdString();
    box->setCurrentIndex(i);
}

struct Window {
    MainWindow w;
    Window(const char* scenario, int speedIndex) {
        w.resize(1280, 900);
        w.show();
        EXPECT_TRUE(QTest::qWaitForWindowExposed(&w));
        w.activateWindow();  // keyboard shortcuts need an active window
        EXPECT_TRUE(QTest::qWaitForWindowActive(&w));
        w.setScenario(vrcm::loadScenario(scenario));
        auto* speed = w.findChild<QComboBox*>("speedCombo");
        speed->setCurrentIndex(speedIndex < 0 ? speed->count() - 1 : speedIndex);
    }
};

// Pixels of `img` within `rect` whose colour is within `tol` (sum of channel differences,
// 0..765) of `c`.
int countColour(const QImage& img, const QRect& rect, const QColor& c, int tol) {
    int n = 0;
    const QRect r = rect.intersected(img.rect());
    for (int y = r.top(); y <= r.bottom(); ++y)
        for (int x = r.left(); x <= r.right(); ++x) {
            const QColor p = img.pixelColor(x, y);
            if (std::abs(p.red() - c.red()) + std::abs(p.green() - c.green()) + std::abs(p.blue() - c.blue()) <= tol) ++n;
        }
    return n;
}

double colourDiff(const QImage& a, const QImage& b, int x, int y) {
    const QColor p = a.pixelColor(x, y), q = b.pixelColor(x, y);
    return std::abs(p.redF() - q.redF()) + std::abs(p.greenF() - q.greenF()) + std::abs(p.blueF() - q.blueF());
}

}  // namespace

TEST(PlannerGui, FullHybridRunDrivenThroughTheWidgets) {
    Window win("default", -1);  // as fast as possible
    MainWindow& w = win.w;
    qRegisterMetaType<vrcm::RunResult>();
    QSignalSpy finished(&w, &MainWindow::runFinished);
    QSignalSpy calibrated(&w, &MainWindow::calibrationFinished);

    // Devices: disconnect, then connect again with the button.
    w.showModule("Devices");
    click(child<QPushButton>(w, "disconnectDevices"));
    EXPECT_FALSE(w.devices().connected());
    click(child<QPushButton>(w, "connectDevices"));
    ASSERT_TRUE(w.devices().connected());

    // Planning: a new target typed in (checked first to be within reach, so a failure here is
    // the GUI's and not the plan's).
    w.showModule("Planning");
    const Vector3d entry(7.84, 7.81, -89.32), target(22.5, 3.0, -160.0);
    vrcm::Plan plan;
    plan.entryMm = entry;
    plan.targetMm = target;
    ASSERT_EQ(vrcm::planReachProblem(w.scenario().robot, plan), "");
    typePlan(w, entry, target);
    ASSERT_FALSE(w.planningPanel()->messageIsError()) << w.planningPanel()->message().toStdString();
    EXPECT_LT((w.planningPanel()->target() - target).norm(), 1e-9);
    EXPECT_LT((w.scenario().plan.targetMm - target).norm(), 1e-9);

    // Calibration: run and accept the three, by clicks.
    w.showModule("Calibration");
    for (const char* kind : {"pivot", "spin", "stage"}) {
        const int before = calibrated.count();
        click(child<QPushButton>(w, (std::string("calibrate_") + kind).c_str()));
        ASSERT_TRUE(QTest::qWaitFor([&] { return calibrated.count() > before; }, kRunTimeoutMs)) << kind;
        ASSERT_TRUE(calibrated.last().at(1).toBool()) << kind << " calibration refused";
        click(child<QPushButton>(w, (std::string("accept_") + kind).c_str()));
    }
    EXPECT_TRUE(w.calibrationPanel()->isReady());

    // Workflow: Hybrid with the Jacobian strategy, insertion confirmed in the dialog.
    w.showModule("Workflow");
    selectData(child<QComboBox>(w, "workflowCombo"), "hybrid");
    selectData(child<QComboBox>(w, "strategyCombo"), "jacobian");
    child<QCheckBox>(w, "confirmInsertion")->setChecked(true);
    click(w.workflowPanel()->runButton());
    ASSERT_TRUE(w.running());
    QWidget* box = nullptr;
    ASSERT_TRUE(QTest::qWaitFor([&] {
        box = w.findChild<QWidget*>("insertionConfirmation");
        return box && box->isVisible();
    }, kRunTimeoutMs)) << "no insertion confirmation";
    EXPECT_EQ(finished.count(), 0) << "the run went on without confirmation";
    QTest::mouseClick(child<QPushButton>(*box, "yes"), Qt::LeftButton);
    ASSERT_TRUE(QTest::qWaitFor([&] { return finished.count() == 1; }, kRunTimeoutMs));
    QTest::qWait(100);  // a display frame

    const auto r = finished.first().at(0).value<vrcm::RunResult>();
    EXPECT_EQ(r.status, vrcm::RunStatus::Ok) << r.message;
    EXPECT_EQ(r.workflow, vrcm::WorkflowKind::Hybrid);
    EXPECT_EQ(r.steps.insertion, 1);
    ASSERT_TRUE(r.haveTruth);

    // The results shown are the run's.
    QTableWidget* table = w.resultsPanel()->table();
    ASSERT_EQ(table->rowCount(), 1);
    auto cell = [&](int c) { return table->item(0, c)->text(); };
    EXPECT_EQ(cell(1), "default");
    EXPECT_EQ(cell(2), "hybrid");
    EXPECT_EQ(cell(3), "jacobian");
    EXPECT_EQ(cell(4), "ok");
    EXPECT_EQ(cell(5), QString::number(r.steps.rotation));
    EXPECT_EQ(cell(6), QString::number(r.steps.translation));
    EXPECT_EQ(cell(7), "1");
    EXPECT_EQ(cell(8), QString::number(r.finalAngleErrorDeg, 'f', 2));
    EXPECT_EQ(cell(9), QString::number(r.finalTargetDisplacementMm, 'f', 2));
    EXPECT_EQ(cell(10), QString::number(r.finalEntryErrorMm, 'f', 2));
    EXPECT_TRUE(w.resultsPanel()->summaryText().contains(">ok<"));
    EXPECT_TRUE(w.stepCountsText().contains(QString("%1 rotation").arg(r.steps.rotation)))
        << w.stepCountsText().toStdString();
    EXPECT_GT(w.heatMap()->pathLength(), 1);
    EXPECT_FALSE(w.estopButton()->latched());

    // Pixels of the window's capture: the plots are not empty (their series colours appear in
    // each chart) and the needle is drawn (removing it changes the pixels along its image).
    const QString path = QString(VRCM_BINARY_DIR) + "/test-planner-hybrid.png";
    ASSERT_TRUE(w.saveScreenshot(path));
    const QImage shot(path);
    ASSERT_FALSE(shot.isNull());
    const double dpr = w.devicePixelRatioF();
    const std::pair<vrcm::PlotsWidget::Plot, QColor> series[] = {{vrcm::PlotsWidget::Heuristic, QColor(0x1f, 0x77, 0xb4)},
                                                                 {vrcm::PlotsWidget::AngleError, QColor(0xd6, 0x27, 0x28)},
                                                                 {vrcm::PlotsWidget::TipToEntry, QColor(0x2c, 0xa0, 0x2c)}};
    for (const auto& [plot, colour] : series) {
        QWidget* chart = w.plots()->chartView(plot);
        EXPECT_GT(w.plots()->pointCount(plot), 1);
        const QRect rect(chart->mapTo(&w, QPoint(0, 0)) * dpr, chart->size() * dpr);
        EXPECT_GT(countColour(shot, rect, colour, 60), 40) << "plot " << plot << " looks empty";
    }

    vrcm::ViewWidget* view = w.view();
    vrcm::Scene& scene = view->scene();
    const Vector3d tip = w.devices().truth()->tipInTracker(), base = w.devices().truth()->baseInTracker();
    const QPoint viewOrigin = view->mapTo(&w, QPoint(0, 0));
    scene.clearNeedle();
    view->renderNow();
    const QImage without = w.grab().toImage();
    scene.setNeedle(tip, base);
    view->renderNow();
    const QImage with = w.grab().toImage();
    int changed = 0, samples = 0;
    for (int i = 1; i < 20; ++i) {
        const Vector3d p = base + (tip - base) * (i / 20.0);
        const QPointF wp = view->displayToWidget(scene.worldToDisplay(p)) + viewOrigin;
        const int x = int(std::lround(wp.x() * dpr)), y = int(std::lround(wp.y() * dpr));
        if (!with.rect().contains(x, y)) continue;
        ++samples;
        if (colourDiff(with, without, x, y) > 0.1) ++changed;
    }
    ASSERT_GT(samples, 10);
    EXPECT_GE(changed, samples * 3 / 4) << "the needle is not drawn in the capture";

    // Results > Clear asks first (issue 16: it deleted the history at once, with no undo).
    w.showModule("Results");
    auto answerClear = [&](const char* button) {
        click(child<QPushButton>(w, "clearResults"));
        QWidget* q = nullptr;
        EXPECT_TRUE(QTest::qWaitFor(
            [&] {
                q = w.findChild<QWidget*>("clearResultsQuestion");
                return q && q->isVisible();
            },
            5000))
            << "no question before clearing";
        if (q) QTest::mouseClick(child<QPushButton>(*q, button), Qt::LeftButton);
        QTest::qWait(50);
    };
    answerClear("no");
    EXPECT_EQ(table->rowCount(), 1) << "Keep cleared the history";
    EXPECT_EQ(w.logic().results().records().size(), 1u);
    answerClear("yes");
    EXPECT_EQ(table->rowCount(), 0);
    EXPECT_TRUE(w.logic().results().records().empty());
    auto* undo = child<QPushButton>(w, "undoClearResults");
    ASSERT_TRUE(undo->isEnabled());
    click(undo);
    ASSERT_EQ(table->rowCount(), 1) << "Undo clear did not bring the run back";
    EXPECT_EQ(table->item(0, 0)->text(), "1");
    EXPECT_EQ(w.logic().results().records().size(), 1u);
    EXPECT_FALSE(undo->isEnabled());
}

// Issue 16, defect 8: at real-time speed a motion is drawn as a motion, not one new frame: the
// largest step between two drawn frames stays well below the largest motion of the run (the
// approach to the entry, tens of mm), and the insertion readout never runs ahead of the needle.
TEST(PlannerGui, MotionsAreAnimatedAtRealTimeSpeed) {
    Window win("table1-set1", 0);  // real time
    MainWindow& w = win.w;
    w.workflowPanel()->setWorkflow("align-move");
    w.workflowPanel()->setConfirmInsertion(false);
    ASSERT_TRUE(w.logic().calibration().setIdealSelected(true).ok());
    QSignalSpy finished(&w, &MainWindow::runFinished);
    ASSERT_EQ(w.startRun(), "");
    const vrcm::Scene& scene = w.view()->scene();
    const vrcm::DeviceHub& hub = w.devices();
    Vector3d lastDrawn = scene.needleTipMm(), lastTrue = hub.truthSnapshot()->tipMm;
    double maxDrawnStep = 0.0, maxTrueStep = 0.0;
    bool readoutAhead = false;
    QElapsedTimer t;
    t.start();
    while (finished.isEmpty() && t.elapsed() < 120000) {
        QTest::qWait(5);
        const Vector3d drawn = scene.needleTipMm(), truth = hub.truthSnapshot()->tipMm;
        maxDrawnStep = std::max(maxDrawnStep, (drawn - lastDrawn).norm());
        maxTrueStep = std::max(maxTrueStep, (truth - lastTrue).norm());
        lastDrawn = drawn, lastTrue = truth;
        // While the needle is drawn short of the entry-to-target line's end, the readout must
        // not say the planned depth.
        const std::string text = scene.insertionText();
        const double planned = w.logic().planning().plan().depthMm();
        if (!text.empty() && (drawn - w.logic().planning().plan().targetMm).norm() > 10.0 &&
            text.find(QString::number(planned, 'f', 1).toStdString() + " / ") != std::string::npos)
            readoutAhead = true;
    }
    ASSERT_EQ(finished.count(), 1);
    EXPECT_GT(maxTrueStep, 30.0) << "the run had no large motion to draw";
    EXPECT_LT(maxDrawnStep, 0.5 * maxTrueStep) << "a motion was drawn as a jump";
    EXPECT_FALSE(readoutAhead) << "the readout said the planned depth before the needle got there";
}

TEST(PlannerGui, EstopButtonHaltsWithinOneMotion) {
    Window win("table1-set3", 0);  // real time: the run is still going when the E-STOP comes
    MainWindow& w = win.w;
    qRegisterMetaType<vrcm::RunResult>();
    QSignalSpy finished(&w, &MainWindow::runFinished);
    w.showModule("Calibration");
    QTest::mouseClick(child<QRadioButton>(w, "calibrationIdeal"), Qt::LeftButton);
    ASSERT_TRUE(w.calibrationPanel()->idealSelected());
    w.showModule("Workflow");
    selectData(child<QComboBox>(w, "strategyCombo"), "fixed");
    click(w.workflowPanel()->runButton());
    vrcm::GuardedRobot* robot = w.devices().robot();
    ASSERT_TRUE(QTest::qWaitFor([&] { return robot->motionsCompleted() >= 3 || finished.count() > 0; }, kRunTimeoutMs));
    ASSERT_EQ(finished.count(), 0) << "the run ended before the E-STOP";

    QTest::mouseClick(w.estopButton(), Qt::LeftButton);
    const long long atPress = w.motionsCompletedAtEstop();
    ASSERT_GE(atPress, 3);
    ASSERT_TRUE(QTest::qWaitFor([&] { return finished.count() == 1; }, kRunTimeoutMs));
    const auto r = finished.first().at(0).value<vrcm::RunResult>();
    EXPECT_EQ(r.status, vrcm::RunStatus::Estop);
    // At most the motion under way when the button was pressed completes; nothing after it.
    EXPECT_LE(robot->motionsCompleted() - atPress, 1);
    EXPECT_NE(robot->state(), vrcm::DeviceState::Enabled) << "the robot still accepts motions";
    EXPECT_TRUE(w.estopButton()->latched());
    ASSERT_EQ(w.resultsPanel()->table()->rowCount(), 1);
    EXPECT_EQ(w.resultsPanel()->table()->item(0, 4)->text(), "estop");
}

TEST(PlannerGui, EventLoopKeepsRespondingDuringARunAndF12Stops) {
    Window win("table1-set3", 0);
    MainWindow& w = win.w;
    qRegisterMetaType<vrcm::RunResult>();
    QSignalSpy finished(&w, &MainWindow::runFinished);
    w.calibrationPanel()->setIdealSelected(true);
    selectData(child<QComboBox>(w, "strategyCombo"), "fixed");

    int ticks = 0, ticksWhileRunning = 0;
    QVector<int> eventsAtTick;
    QTimer timer;
    timer.setInterval(10);
    QObject::connect(&timer, &QTimer::timeout, [&] {
        ++ticks;
        if (w.running()) {
            ++ticksWhileRunning;
            eventsAtTick.push_back(w.eventsShown());
        }
    });
    timer.start();
    click(w.workflowPanel()->runButton());
    // The GUI thread keeps handling timers while the controller works on its thread; the run,
    // paced to real time, outlasts many ticks.
    ASSERT_TRUE(QTest::qWaitFor([&] { return ticksWhileRunning >= 40 || finished.count() > 0; }, kRunTimeoutMs));
    EXPECT_EQ(finished.count(), 0);
    EXPECT_GE(ticksWhileRunning, 40);
    ASSERT_FALSE(eventsAtTick.isEmpty());
    EXPECT_GT(eventsAtTick.back(), eventsAtTick.front()) << "no step was drawn while the timer ran";

    QTest::keyClick(&w, Qt::Key_F12);
    ASSERT_TRUE(QTest::qWaitFor([&] { return finished.count() == 1; }, kRunTimeoutMs));
    EXPECT_EQ(finished.first().at(0).value<vrcm::RunResult>().status, vrcm::RunStatus::Estop);
    EXPECT_LE(w.devices().robot()->motionsCompleted() - w.motionsCompletedAtEstop(), 1);
}

TEST(PlannerGui, PauseResumeAndStop) {
    Window win("table1-set3", 2);  // 5x real time
    MainWindow& w = win.w;
    qRegisterMetaType<vrcm::RunResult>();
    QSignalSpy finished(&w, &MainWindow::runFinished);
    w.calibrationPanel()->setIdealSelected(true);
    selectData(child<QComboBox>(w, "strategyCombo"), "fixed");
    click(w.workflowPanel()->runButton());
    vrcm::GuardedRobot* robot = w.devices().robot();
    ASSERT_TRUE(QTest::qWaitFor([&] { return robot->motionsStarted() >= 2 || finished.count() > 0; }, kRunTimeoutMs));
    ASSERT_EQ(finished.count(), 0);

    click(w.workflowPanel()->pauseButton());
    EXPECT_EQ(w.workflowPanel()->runState(), vrcm::WorkflowPanel::RunState::Paused);
    EXPECT_EQ(w.workflowPanel()->pauseButton()->text(), QString("▶ Resume"));
    // The step under way finishes; then nothing moves.
    long long last = -1;
    for (int i = 0; i < 100 && robot->motionsStarted() != last; ++i) {
        last = robot->motionsStarted();
        QTest::qWait(100);
    }
    QTest::qWait(300);
    EXPECT_EQ(robot->motionsStarted(), last) << "the robot moved while paused";
    EXPECT_TRUE(w.controllerStateText().startsWith("Paused")) << w.controllerStateText().toStdString();

    click(w.workflowPanel()->pauseButton());  // resume
    ASSERT_TRUE(QTest::qWaitFor([&] { return robot->motionsStarted() > last || finished.count() > 0; }, kRunTimeoutMs));

    click(w.workflowPanel()->stopButton());
    ASSERT_TRUE(QTest::qWaitFor([&] { return finished.count() == 1; }, kRunTimeoutMs));
    EXPECT_EQ(finished.first().at(0).value<vrcm::RunResult>().status, vrcm::RunStatus::Stopped);
    EXPECT_FALSE(w.estopButton()->latched());
    EXPECT_TRUE(w.workflowPanel()->runButton()->isEnabled());
}

TEST(PlannerGui, InvalidPlanInputIsRefused) {
    Window win("default", -1);
    MainWindow& w = win.w;
    vrcm::PlanningPanel* p = w.planningPanel();
    w.showModule("Planning");
    const Vector3d e0 = p->entry(), t0 = p->target();

    typeInto(p->field(0, 1), "abc");
    QTest::keyClick(p->field(0, 1), Qt::Key_Return);
    EXPECT_TRUE(p->messageIsError());
    EXPECT_TRUE(p->message().contains("Entry y")) << p->message().toStdString();
    EXPECT_TRUE(p->message().contains("not a number"));
    EXPECT_EQ(p->entry(), e0);

    typePlan(w, Vector3d(10, 10, -90), Vector3d(10, 10, -90));
    EXPECT_TRUE(p->messageIsError());
    EXPECT_TRUE(p->message().contains("same point")) << p->message().toStdString();
    EXPECT_EQ(p->target(), t0);

    // Deeper than the insertion stage reaches (default 150 mm).
    typePlan(w, e0, e0 + Vector3d(0, 0, -200));
    EXPECT_TRUE(p->messageIsError());
    EXPECT_TRUE(p->message().contains("too deep")) << p->message().toStdString();
    EXPECT_EQ(p->target(), t0);

    // An entry the stage cannot bring the tip to (default limits +-150 mm).
    typePlan(w, Vector3d(600, 0, -90), Vector3d(600, 0, -170));
    EXPECT_TRUE(p->messageIsError());
    EXPECT_TRUE(p->message().contains("reach")) << p->message().toStdString();
    EXPECT_EQ(p->entry(), e0);
    EXPECT_EQ(w.scenario().plan.entryMm, e0);

    // A run without calibrations is refused, naming what is missing.
    EXPECT_FALSE(w.calibrationPanel()->idealSelected());
    QSignalSpy finished(&w, &MainWindow::runFinished);
    click(w.workflowPanel()->runButton());
    EXPECT_FALSE(w.running());
    auto* blocked = child<QLabel>(w, "runBlocked");
    EXPECT_TRUE(blocked->text().contains("pivot")) << blocked->text().toStdString();

    // A valid change is accepted and can be undone and redone.
    const Vector3d t1 = t0 + Vector3d(5, -3, 0);
    typePlan(w, e0, t1);
    EXPECT_FALSE(p->messageIsError()) << p->message().toStdString();
    EXPECT_LT((p->target() - t1).norm(), 0.006);  // typed with two decimals
    p->undoStack()->undo();
    EXPECT_EQ(p->target(), t0);
    p->undoStack()->redo();
    EXPECT_LT((p->target() - t1).norm(), 0.006);
}

TEST(PlannerGui, PickEntryOnTheSkinAndDragTheTarget) {
    Window win("default", -1);
    MainWindow& w = win.w;
    vrcm::ViewWidget* view = w.view();
    vrcm::Scene& scene = view->scene();
    vrcm::PlanningPanel* p = w.planningPanel();
    w.showModule("Planning");
    view->renderNow();
    QTest::qWait(50);

    // Pick mode, then a click on the skin near the entry: the entry moves to the point under
    // the cursor.
    click(child<QPushButton>(w, "pickEntry"));
    EXPECT_EQ(view->pickMode(), vrcm::ViewWidget::PickMode::Entry);
    const QPointF pe = view->displayToWidget(scene.worldToDisplay(p->entry()));
    const QPoint at(int(std::lround(pe.x())) + 30, int(std::lround(pe.y())) - 20);
    const Eigen::Vector2d disp = view->widgetToDisplay(QPointF(at));
    const std::optional<Vector3d> expected = scene.pickSkin(disp.x(), disp.y());
    ASSERT_TRUE(expected.has_value()) << "the test point is off the skin";
    QTest::mouseClick(view->interactionWidget(), Qt::LeftButton, Qt::NoModifier, at);
    EXPECT_LT((p->entry() - *expected).norm(), 1e-9) << p->message().toStdString();
    EXPECT_EQ(view->pickMode(), vrcm::ViewWidget::PickMode::None);
    EXPECT_EQ(p->undoStack()->count(), 1);
    EXPECT_FALSE(w.statusBar()->currentMessage().startsWith("Click on the"))
        << "the pick's instruction stayed after the pick";

    // Esc cancels a pick mode (issue 16: it was the E-STOP and could not cancel a pick).
    click(child<QPushButton>(w, "pickTarget"));
    ASSERT_EQ(view->pickMode(), vrcm::ViewWidget::PickMode::Target);
    QTest::keyClick(view->interactionWidget(), Qt::Key_Escape);
    EXPECT_EQ(view->pickMode(), vrcm::ViewWidget::PickMode::None) << "Esc did not cancel the pick";
    EXPECT_EQ(p->undoStack()->count(), 1) << "cancelling a pick changed the plan";
    EXPECT_FALSE(w.estopButton()->latched()) << "Esc E-STOPped";

    // Drag the target sphere by 25 px: it moves in the plane facing the camera.
    const Vector3d t0 = p->target();
    view->renderNow();
    const QPointF pt = view->displayToWidget(scene.worldToDisplay(t0));
    const QPoint from(int(std::lround(pt.x())), int(std::lround(pt.y())));
    const QPoint to = from + QPoint(25, 8);
    QWidget* iw = view->interactionWidget();
    QTest::mousePress(iw, Qt::LeftButton, Qt::NoModifier, from);
    QMouseEvent move(QEvent::MouseMove, QPointF(to), iw->mapToGlobal(to), Qt::NoButton, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(iw, &move);
    QTest::mouseRelease(iw, Qt::LeftButton, Qt::NoModifier, to);
    const Vector3d t1 = p->target();
    EXPECT_GT((t1 - t0).norm(), 1.0) << "the target did not move";
    // It is now drawn under the cursor.
    const QPointF drawn = view->displayToWidget(scene.worldToDisplay(t1));
    EXPECT_LT(std::hypot(drawn.x() - to.x(), drawn.y() - to.y()), 1.0);
    p->undoStack()->undo();
    EXPECT_EQ(p->target(), t0);
}
