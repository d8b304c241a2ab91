// The planner on OpenIGTLink devices chosen by URL in the Devices panel: vrcm-sim-server
// serves the default scenario's tracker and robot on 127.0.0.1 (ports it picks), the planner
// connects with typed URLs, runs the stage calibration, loads a calibration file, runs Hybrid
// and shows the result. The served simulator's ground truth comes with its robot (its HELLO
// answer), so the planner shows it as `vrcm run` does: the true stage axes, the calibration
// review's true errors, the ideal calibration, and true errors in the results.
#include <gtest/gtest.h>

#include <QComboBox>
#include <QFile>
#include <QLineEdit>
#include <QProcess>
#include <QPushButton>
#include <QSignalSpy>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTest>

#include "app/planner/MainWindow.h"
#include "app/planner/logic/DeviceHub.h"
#include "app/planner/logic/PlannerLogic.h"
#include "devices/files/CalibrationFile.h"
#include "devices/files/ScenarioFile.h"
#include "devices/sim/SimulatedWorld.h"
#include "tests/app/planner/GuiTestSupport.h"
#include "widgets/panels/CalibrationPanel.h"
#include "widgets/panels/DevicesPanel.h"
#include "widgets/panels/ResultsPanel.h"
#include "widgets/panels/WorkflowPanel.h"

Q_DECLARE_METATYPE(vrcm::RunResult)

namespace {
constexpr int kTimeoutMs = 120000;  // safety net only
}

TEST(PlannerNetwork, HybridRunOnDevicesChosenByUrl) {
    QTemporaryDir dir;
    const QString portFile = dir.filePath("ports");
    QProcess server;
    server.setProgram(QString(VRCM_BINARY_DIR) + "/app/vrcm-sim-server");
    server.setArguments({"--scenario", "default", "--tracker-port", "0", "--robot-port", "0",
                         "--port-file", portFile, "--pace", "realtime", "--speed", "8", "--quiet"});
    server.start();
    ASSERT_TRUE(server.waitForStarted(10000)) << server.errorString().toStdString();
    QString trackerPort, robotPort;
    ASSERT_TRUE(QTest::qWaitFor(
        [&] { return vrcm::testing::readServedPorts(portFile, trackerPort, robotPort); },
        kTimeoutMs));

    // The true tool and stage of the scenario, as a calibration file.
    const vrcm::Scenario scenario = vrcm::loadScenario("default");
    const vrcm::CalibrationFile truth =
        vrcm::CalibrationFile::of(vrcm::idealCalibrations(vrcm::SimulatedWorld(scenario)));
    const QString calPath = dir.filePath("calibration.json");
    ASSERT_TRUE(vrcm::saveCalibrationFile(calPath.toStdString(), truth).ok());

    vrcm::MainWindow w;
    w.resize(1280, 900);
    w.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&w));
    w.setScenario(scenario);
    qRegisterMetaType<vrcm::RunResult>();
    QSignalSpy connected(&w, &vrcm::MainWindow::devicesConnected);
    QSignalSpy finished(&w, &vrcm::MainWindow::runFinished);

    w.showModule("Devices");
    QTest::mouseClick(w.findChild<QPushButton*>("disconnectDevices"), Qt::LeftButton);
    auto* trackerUrl = w.findChild<QLineEdit*>("trackerUrl");
    auto* robotUrl = w.findChild<QLineEdit*>("robotUrl");
    // A bad URL first: refused with a message naming it, nothing connected.
    trackerUrl->setText("igtl://127.0.0.1:notaport");
    robotUrl->setText("igtl://127.0.0.1:" + robotPort);
    QTest::mouseClick(w.findChild<QPushButton*>("connectDevices"), Qt::LeftButton);
    ASSERT_TRUE(QTest::qWaitFor([&] { return connected.count() == 1; }, kTimeoutMs));
    EXPECT_FALSE(connected.last().at(0).toBool());
    EXPECT_TRUE(connected.last().at(1).toString().contains("notaport")) << connected.last().at(1).toString().toStdString();
    EXPECT_FALSE(w.devices().connected());

    // Streamed, connected long before the run: when the run resets the served world (its clock
    // starts again at 0), samples of the old world are still queued, stamped later than the
    // new world's present (issue 16: they were taken as fresh, and the run ended in
    // motion-mismatch; network runs' times counted from the server's start).
    QTest::qWait(1500);
    trackerUrl->setText("igtl://127.0.0.1:" + trackerPort);
    QTest::mouseClick(w.findChild<QPushButton*>("connectDevices"), Qt::LeftButton);
    ASSERT_TRUE(QTest::qWaitFor([&] { return connected.count() == 2; }, kTimeoutMs));
    ASSERT_TRUE(connected.last().at(0).toBool()) << connected.last().at(1).toString().toStdString();
    ASSERT_NE(w.devices().truth(), nullptr) << "the served simulator's ground truth";
    EXPECT_EQ(w.devices().handHeld(), nullptr) << "no simulated person across the wire";
    EXPECT_TRUE(w.logic().stageAxes().trueMatrix.has_value()) << "the true stage axes are drawn";

    // The stage calibration on the served robot; its review shows the error against the truth.
    QSignalSpy calibrated(&w, &vrcm::MainWindow::calibrationFinished);
    w.showModule("Calibration");
    QTest::mouseClick(w.findChild<QPushButton*>("calibrate_stage"), Qt::LeftButton);
    ASSERT_TRUE(QTest::qWaitFor([&] { return calibrated.count() == 1; }, kTimeoutMs));
    ASSERT_TRUE(calibrated.last().at(1).toBool()) << "stage calibration refused";
    EXPECT_TRUE(w.calibrationPanel()->resultText(vrcm::CalibrationPanel::Stage).contains("truth: axis errors"))
        << w.calibrationPanel()->resultText(vrcm::CalibrationPanel::Stage).toStdString();

    // The ideal calibration is offered (the devices have a truth); a calibration file is used.
    EXPECT_TRUE(w.findChild<QWidget*>("calibrationIdeal")->isEnabled());
    EXPECT_FALSE(w.calibrationPanel()->isReady());
    ASSERT_EQ(w.loadCalibration(calPath), "");
    EXPECT_TRUE(w.calibrationPanel()->isReady());

    w.workflowPanel()->setWorkflow("hybrid");
    w.workflowPanel()->setStrategy("jacobian");
    w.workflowPanel()->setConfirmInsertion(false);
    // Played at 8x real time, the default 0.5 s of device time without a sample is 62 ms of
    // wall time: a loaded machine (the suite runs in parallel) must not end the run tracker-lost.
    ASSERT_TRUE(w.workflowPanel()->setParameterValue("sensing.timeoutS", 20.0));
    QTest::mouseClick(w.workflowPanel()->runButton(), Qt::LeftButton);
    ASSERT_TRUE(QTest::qWaitFor([&] { return finished.count() == 1; }, kTimeoutMs));
    const auto r = finished.first().at(0).value<vrcm::RunResult>();
    EXPECT_EQ(r.status, vrcm::RunStatus::Ok) << r.message;
    ASSERT_TRUE(r.haveTruth) << "the metrics come from the served world's truth";
    // The run's own time, from its start: an in-process run of this takes about 13 s; the
    // server had been up for more than 12 s of its time before the run began.
    EXPECT_GT(r.simTimeS, 1.0);
    EXPECT_LT(r.simTimeS, 40.0) << "the run's time counts from before its start";
    EXPECT_TRUE(w.simTimeText().contains(QString::number(r.simTimeS, 'f', 2)))
        << w.simTimeText().toStdString();
    EXPECT_EQ(r.steps.insertion, 1);
    QTableWidget* table = w.resultsPanel()->table();
    ASSERT_EQ(table->rowCount(), 1);
    EXPECT_EQ(table->item(0, 4)->text(), "ok");
    EXPECT_EQ(table->item(0, 8)->text(), QString::number(r.finalAngleErrorDeg, 'f', 2)) << "the true error";

    w.close();
    server.terminate();
    EXPECT_TRUE(server.waitForFinished(10000));
}
