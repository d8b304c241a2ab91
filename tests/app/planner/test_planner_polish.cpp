// The planner's smaller defects of issue 16 (item 13) that a user sees at once, and Help >
// User manual: a finished calibration's result is in view; the needle is drawn from the
// network tracker's readings before any run; the run overlay leaves the tracker axes' labels
// free; the heat map's title is whole; the manual opens from the Help menu and F1, shows
// docs/gui.md and leaves the E-STOP keys working.
#include <gtest/gtest.h>

#include <QAction>
#include <QApplication>
#include <QComboBox>
#include <QFile>
#include <QFontMetricsF>
#include <QLineEdit>
#include <QProcess>
#include <QPushButton>
#include <QScrollArea>
#include <QScrollBar>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QTest>
#include <QTextBrowser>

#include <vtkAxesActor.h>
#include <vtkCaptionActor2D.h>
#include <vtkCoordinate.h>
#include <vtkProp.h>
#include <vtkPropCollection.h>
#include <vtkRenderer.h>
#include <vtkTextActor.h>

#include "app/planner/MainWindow.h"
#include "app/planner/logic/DeviceHub.h"
#include "app/planner/logic/PlannerLogic.h"
#include "devices/files/CalibrationFile.h"
#include "devices/files/ScenarioFile.h"
#include "devices/sim/SimulatedWorld.h"
#include "render/Scene.h"
#include "tests/app/planner/GuiTestSupport.h"
#include "widgets/common/EStopButton.h"
#include "widgets/common/EStopDialog.h"
#include "widgets/panels/CalibrationPanel.h"
#include "widgets/panels/WorkflowPanel.h"
#include "widgets/plots/HeatMapWidget.h"
#include "widgets/view/ViewWidget.h"

Q_DECLARE_METATYPE(vrcm::RunResult)

using vrcm::MainWindow;

namespace {

constexpr int kTimeoutMs = 120000;  // safety net only

struct Window {
    MainWindow w;
    explicit Window(QSize size, const char* scenario = "default") {
        w.resize(size);
        w.show();
        EXPECT_TRUE(QTest::qWaitForWindowExposed(&w));
        w.activateWindow();  // keyboard focus and shortcuts need an active window
        EXPECT_TRUE(QTest::qWaitForWindowActive(&w));
        w.setScenario(vrcm::loadScenario(scenario));
        QTest::qWait(50);
    }
};

QScrollArea* enclosingScrollArea(QWidget* w) {
    for (QWidget* p = w->parentWidget(); p; p = p->parentWidget())
        if (auto* s = qobject_cast<QScrollArea*>(p)) return s;
    return nullptr;
}

// Whether `c` lies wholly inside its scroll area's viewport.
bool inView(QWidget* c) {
    QScrollArea* scroll = enclosingScrollArea(c);
    if (!scroll) return false;
    const QRect r(c->mapTo(scroll->viewport(), QPoint(0, 0)), c->size());
    return scroll->viewport()->rect().contains(r);
}

QWidget* visibleTopLevel(const char* name) {
    for (QWidget* w : QApplication::topLevelWidgets())
        if (w->isVisible() && w->objectName() == name) return w;
    return nullptr;
}

}  // namespace

// Issue 16 defect 13: "after a calibration the panel scrolls past the result". Run from the
// panel at 1280x720 (the panel is taller than its viewport), the stage calibration's result and
// its Accept button are in view when it finishes.
TEST(PlannerPolish, AFinishedCalibrationIsShownInThePanel) {
    qRegisterMetaType<vrcm::RunResult>();
    Window win(QSize(1280, 720));
    MainWindow& w = win.w;
    w.showModule("Calibration");
    QTest::qWait(50);
    vrcm::CalibrationPanel* panel = w.calibrationPanel();
    QScrollArea* scroll = enclosingScrollArea(panel);
    ASSERT_NE(scroll, nullptr);
    QSignalSpy finished(&w, &MainWindow::calibrationFinished);
    using K = vrcm::CalibrationPanel;
    for (const K::Kind kind : {K::Pivot, K::Stage}) {
        SCOPED_TRACE(K::kindName(kind).toStdString());
        QPushButton* run = panel->runButton(kind);
        // The Run button in view, as the user scrolls to it.
        scroll->ensureWidgetVisible(run, 0, 0);
        QApplication::processEvents();
        ASSERT_TRUE(inView(run));
        finished.clear();
        QTest::mouseClick(run, Qt::LeftButton);
        ASSERT_TRUE(QTest::qWaitFor([&] { return finished.count() == 1; }, kTimeoutMs));
        ASSERT_TRUE(finished.first().at(1).toBool()) << "calibration refused";
        QTest::qWait(100);  // the new text laid out
        auto* result = panel->findChild<QWidget*>("calibrationResult_" + K::kindName(kind));
        ASSERT_NE(result, nullptr);
        EXPECT_GT(result->height(), 20) << "no result text";
        EXPECT_TRUE(inView(result))
            << "the result at y " << result->mapTo(scroll->viewport(), QPoint(0, 0)).y() << ", "
            << result->height() << " px high, in a " << scroll->viewport()->height()
            << " px viewport scrolled to " << scroll->verticalScrollBar()->value();
        QPushButton* accept = panel->acceptButton(kind);
        EXPECT_TRUE(inView(accept))
            << "Accept out of view: at y " << accept->mapTo(scroll->viewport(), QPoint(0, 0)).y()
            << " in a " << scroll->viewport()->height() << " px viewport";
        QTest::mouseClick(accept, Qt::LeftButton);
    }
}

// Issue 16 defect 13: "the distance heat-map title is cut off". The title fits the rectangle it
// is drawn in, which lies inside the widget and clear of the legend, for both heuristics, at the
// default layout and at 1280x720.
TEST(PlannerPolish, HeatMapTitleIsWhole) {
    for (const QSize size : {QSize(1440, 920), QSize(1280, 720)}) {
        Window win(size);
        MainWindow& w = win.w;
        for (const char* heuristic : {"distance", "cross"}) {
            SCOPED_TRACE(QString("%1x%2 %3")
                             .arg(size.width())
                             .arg(size.height())
                             .arg(heuristic)
                             .toStdString());
            w.workflowPanel()->setHeuristic(heuristic);
            QTest::qWait(30);
            vrcm::HeatMapWidget* h = w.heatMap();
            ASSERT_FALSE(h->title().isEmpty());
            const QRectF title = h->titleRect();
            const QFontMetricsF fm(h->titleFont());
            const QRectF needed =
                fm.boundingRect(QRectF(title.left(), title.top(), title.width(), 1e6),
                                Qt::AlignLeft | Qt::TextWordWrap, h->title());
            EXPECT_LE(needed.width(), title.width() + 0.5) << h->title().toStdString();
            EXPECT_LE(needed.height(), title.height() + 0.5) << h->title().toStdString();
            // One line at these sizes.
            EXPECT_LE(fm.horizontalAdvance(h->title()), title.width() + 0.5)
                << h->title().toStdString();
            EXPECT_TRUE(QRectF(h->rect()).contains(title)) << "title outside the widget";
            const QRectF legend = h->legendRect();
            EXPECT_FALSE(legend.isEmpty()) << "the solutions' legend";
            EXPECT_TRUE(QRectF(h->rect()).contains(legend));
            EXPECT_FALSE(title.intersects(legend)) << "the legend over the title";
        }
    }
}

// Help > User manual (issue 16, Slicer habits): docs/gui.md built in, in a window of its own
// that is not modal; F1 opens it; F12 still stops the robot while it is open.
TEST(PlannerPolish, UserManualFromTheHelpMenu) {
    qRegisterMetaType<vrcm::RunResult>();
    Window win(QSize(1280, 900));
    MainWindow& w = win.w;
    auto* action = w.findChild<QAction*>("userManualAction");
    ASSERT_NE(action, nullptr);
    EXPECT_EQ(action->shortcut(), QKeySequence(Qt::Key_F1));
    // From the main window's keys.
    QTest::keyClick(&w, Qt::Key_F1);
    ASSERT_TRUE(QTest::qWaitFor([] { return visibleTopLevel("userManual") != nullptr; }, 5000));
    auto* manual = qobject_cast<vrcm::EStopDialog*>(visibleTopLevel("userManual"));
    ASSERT_NE(manual, nullptr) << "the manual's window has no E-STOP of its own";
    EXPECT_FALSE(manual->isModal());
    EXPECT_EQ(QApplication::activeModalWidget(), nullptr);
    auto* text = manual->findChild<QTextBrowser*>("userManualText");
    ASSERT_NE(text, nullptr);
    const QString shown = text->toPlainText();
    EXPECT_TRUE(shown.contains("The planning and control station"))
        << shown.left(200).toStdString();
    EXPECT_TRUE(shown.contains("E-STOP from every window"));
    EXPECT_FALSE(shown.contains("## ")) << "Markdown shown as plain text";
    QTest::qWait(100);  // laid out
    EXPECT_EQ(text->horizontalScrollBar()->maximum(), 0) << "the screenshots wider than the window";
    // Once open, the menu raises the same window.
    action->trigger();
    int open = 0;
    for (QWidget* top : QApplication::topLevelWidgets())
        if (top->isVisible() && top->objectName() == "userManual") ++open;
    EXPECT_EQ(open, 1);

    // The main window stays usable: a run starts beside it, and F12 pressed in the manual stops it.
    w.findChild<QComboBox*>("speedCombo")->setCurrentIndex(0);  // real time: still going
    w.workflowPanel()->setWorkflow("hybrid");
    w.workflowPanel()->setStrategy("fixed");
    w.workflowPanel()->setConfirmInsertion(false);
    w.calibrationPanel()->setIdealSelected(true);
    QSignalSpy finished(&w, &MainWindow::runFinished);
    ASSERT_EQ(w.startRun(), "");
    ASSERT_TRUE(w.running());
    manual->activateWindow();
    QTest::qWait(50);
    vrcm::GuardedRobot* robot = w.devices().robot();
    ASSERT_NE(robot, nullptr);
    QTest::keyClick(text, Qt::Key_F12);
    EXPECT_NE(robot->state(), vrcm::DeviceState::Enabled)
        << "F12 in the manual did not stop the robot";
    ASSERT_TRUE(QTest::qWaitFor([&] { return finished.count() == 1; }, kTimeoutMs));
    EXPECT_EQ(finished.first().at(0).value<vrcm::RunResult>().status, vrcm::RunStatus::Estop);
    EXPECT_TRUE(visibleTopLevel("userManual") != nullptr) << "the manual closed with the E-STOP";
    manual->close();
}

// Issue 16 defect 13: "the run overlay covers an axis label". After a run of the default
// scenario at the default camera (the default window and 1280x720), the status overlay's box
// holds neither the point a tracker axis label is attached to nor any part of the label's text
// as VTK drew it.
TEST(PlannerPolish, RunOverlayLeavesTheAxisLabelsFree) {
    qRegisterMetaType<vrcm::RunResult>();
    for (const QSize size : {QSize(1440, 920), QSize(1280, 720)}) {
        SCOPED_TRACE(QString("%1x%2").arg(size.width()).arg(size.height()).toStdString());
        Window win(size);
        MainWindow& w = win.w;
        w.findChild<QComboBox*>("speedCombo")
            ->setCurrentIndex(w.findChild<QComboBox*>("speedCombo")->count() - 1);
        w.workflowPanel()->setConfirmInsertion(false);
        w.calibrationPanel()->setIdealSelected(true);
        QSignalSpy finished(&w, &MainWindow::runFinished);
        ASSERT_EQ(w.startRun(), "");
        ASSERT_TRUE(QTest::qWaitFor([&] { return finished.count() == 1; }, kTimeoutMs));
        vrcm::Scene& scene = w.view()->scene();
        scene.resetCamera();
        w.view()->renderNow();
        w.view()->renderNow();  // the captions place their text during a render
        ASSERT_FALSE(scene.statusText().empty()) << "no overlay after the run";
        const std::optional<vrcm::Scene::DisplayBox> overlay = scene.statusTextBox();
        ASSERT_TRUE(overlay.has_value());
        // The tracker axes' labels as VTK drew them (their captions' text).
        vtkRenderer* r = scene.renderer();
        vtkAxesActor* axes = nullptr;
        vtkPropCollection* props = r->GetViewProps();
        props->InitTraversal();
        for (vtkProp* p = props->GetNextProp(); p; p = props->GetNextProp())
            if (auto* a = vtkAxesActor::SafeDownCast(p)) axes = a;
        ASSERT_NE(axes, nullptr);
        vtkCaptionActor2D* captions[3] = {axes->GetXAxisCaptionActor2D(),
                                          axes->GetYAxisCaptionActor2D(),
                                          axes->GetZAxisCaptionActor2D()};
        for (int a = 0; a < 3; ++a) {
            SCOPED_TRACE(captions[a]->GetCaption());
            const Eigen::Vector2d at = scene.worldToDisplay(scene.trackerAxisLabelPointMm(a));
            EXPECT_FALSE(overlay->contains(at.x(), at.y()))
                << "label point at " << at.transpose() << " under the overlay " << overlay->x0
                << ".." << overlay->x1 << " x " << overlay->y0 << ".." << overlay->y1;
            double b[4];
            vtkTextActor* text = captions[a]->GetTextActor();
            text->GetBoundingBox(r, b);  // relative to the text's anchor
            const double* anchor = text->GetPositionCoordinate()->GetComputedDoubleDisplayValue(r);
            for (int k = 0; k < 4; ++k) b[k] += anchor[k / 2];
            const vrcm::Scene::DisplayBox drawn{b[0], b[1], b[2], b[3]};
            EXPECT_FALSE(drawn.intersects(*overlay))
                << "label drawn at " << b[0] << ".." << b[1] << " x " << b[2] << ".." << b[3]
                << " under the overlay " << overlay->x0 << ".." << overlay->x1 << " x "
                << overlay->y0 << ".." << overlay->y1;
            // The scene's own idea of the label's box holds what VTK drew.
            const std::optional<vrcm::Scene::DisplayBox> own = scene.trackerAxisLabelBox(a);
            ASSERT_TRUE(own.has_value());
            EXPECT_TRUE(own->contains(b[0], b[2]) && own->contains(b[1], b[3]))
                << "drawn " << b[0] << ".." << b[1] << " x " << b[2] << ".." << b[3]
                << ", estimated " << own->x0 << ".." << own->x1 << " x " << own->y0 << ".."
                << own->y1;
        }
        w.view()->grab().save(QString(VRCM_BINARY_DIR) +
                              QString("/test-overlay-%1.png").arg(size.width()));
    }
}

namespace {

// vrcm-sim-server on 127.0.0.1, ports of its choosing (as tests/app/planner/test_planner_network).
struct SimServer {
    QTemporaryDir dir;
    QProcess process;
    QString trackerPort, robotPort;
    explicit SimServer(const QStringList& extra = {}) {
        const QString portFile = dir.filePath("ports");
        process.setProgram(QString(VRCM_BINARY_DIR) + "/app/vrcm-sim-server");
        process.setArguments(QStringList{"--scenario", "default", "--tracker-port", "0",
                                         "--robot-port", "0", "--port-file", portFile, "--pace",
                                         "realtime", "--quiet"} +
                             extra);
        process.start();
        EXPECT_TRUE(process.waitForStarted(10000)) << process.errorString().toStdString();
        EXPECT_TRUE(QTest::qWaitFor(
            [&] { return vrcm::testing::readServedPorts(portFile, trackerPort, robotPort); },
            kTimeoutMs));
    }
    ~SimServer() {
        process.terminate();
        process.waitForFinished(10000);
    }
};

}  // namespace

// Issue 16 defect 13: "no needle is drawn after connecting network devices until a run
// starts". vrcm-sim-server served as hardware is (no ground truth across the wire: the needle
// can only come from the tracker's readings and the tool calibration), connected by URL with
// the tool calibration loaded: the idle view draws the needle where the tracker's last reading
// and the tool put it, as it does on the in-process simulator, before any run.
TEST(PlannerPolish, NetworkDevicesDrawTheNeedleWhileIdle) {
    SimServer server({"--as-hardware"});
    ASSERT_FALSE(server.trackerPort.isEmpty());
    const vrcm::Scenario scenario = vrcm::loadScenario("default");
    const vrcm::CalibrationFile truth =
        vrcm::CalibrationFile::of(vrcm::idealCalibrations(vrcm::SimulatedWorld(scenario)));
    const QString calPath = server.dir.filePath("calibration.json");
    ASSERT_TRUE(vrcm::saveCalibrationFile(calPath.toStdString(), truth).ok());

    Window win(QSize(1280, 900));
    MainWindow& w = win.w;
    QSignalSpy connected(&w, &MainWindow::devicesConnected);
    w.showModule("Devices");
    QTest::mouseClick(w.findChild<QPushButton*>("disconnectDevices"), Qt::LeftButton);
    QTest::qWait(100);
    vrcm::Scene& scene = w.view()->scene();
    EXPECT_FALSE(scene.hasNeedle()) << "a needle without devices";
    w.findChild<QLineEdit*>("trackerUrl")->setText("igtl://127.0.0.1:" + server.trackerPort);
    w.findChild<QLineEdit*>("robotUrl")->setText("igtl://127.0.0.1:" + server.robotPort);
    QTest::mouseClick(w.findChild<QPushButton*>("connectDevices"), Qt::LeftButton);
    ASSERT_TRUE(QTest::qWaitFor([&] { return connected.count() == 1; }, kTimeoutMs));
    ASSERT_TRUE(connected.first().at(0).toBool())
        << connected.first().at(1).toString().toStdString();
    ASSERT_EQ(w.devices().truth(), nullptr) << "served as hardware: no ground truth";
    ASSERT_EQ(w.loadCalibration(calPath), "");

    ASSERT_TRUE(QTest::qWaitFor([&] { return scene.hasNeedle(); }, 5000))
        << "no needle drawn while idle";
    EXPECT_FALSE(w.running());
    const std::optional<vrcm::TrackerSample> s = w.devices().tracker()->lastSample();
    ASSERT_TRUE(s.has_value()) << "the tracker is not read while idle";
    ASSERT_EQ(s->status, vrcm::ToolStatus::Ok);
    // Where the reading and the tool put the tip (the served world does not move while idle).
    const vrcm::Vector3d tip = s->sensorToTracker * *truth.tipInSensorMm;
    // Drawn from a reading: a later one differs by the tracker's noise only.
    EXPECT_LT((scene.needleTipMm() - tip).norm(), 10.0)
        << "tip drawn at " << scene.needleTipMm().transpose() << ", the tracker says "
        << tip.transpose();
    w.close();
}
