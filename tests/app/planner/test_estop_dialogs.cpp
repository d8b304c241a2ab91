// The E-STOP from inside every dialog the planner can open during a run (issue 11, defect 1:
// with a modal dialog open, F12 and the E-STOP button did nothing and the robot kept
// stepping). For each dialog: a run on the simulated robot, the dialog opened from its menu
// action (or by the run, or by a refused file), then F12 pressed in the dialog, or the
// dialog's own E-STOP clicked; the robot must have been stopped at once (it no longer accepts
// motions), no motion may start after the press, and the run must end E-STOP, all while the
// dialog (and its event loop, if modal) is still open.
#include <gtest/gtest.h>

#include <QAction>
#include <QApplication>
#include <QComboBox>
#include <QDir>
#include <QFile>
#include <QFileDialog>
#include <QLineEdit>
#include <QPushButton>
#include <QRadioButton>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>

#include <functional>
#include <string>

#include "app/planner/MainWindow.h"
#include "app/planner/logic/DeviceHub.h"
#include "app/planner/logic/PlannerLogic.h"
#include "app/planner/logic/RunLogic.h"
#include "app/planner/logic/RunController.h"
#include "devices/files/CalibrationFile.h"
#include "devices/files/ScenarioFile.h"
#include "devices/sim/SimulatedWorld.h"
#include "widgets/common/EStopButton.h"
#include "widgets/common/EStopDialog.h"
#include "widgets/panels/CalibrationPanel.h"
#include "widgets/panels/WorkflowPanel.h"

Q_DECLARE_METATYPE(vrcm::RunResult)

namespace {

constexpr int kTimeoutMs = 120000;  // a safety net against hanging; nothing is timed

enum class Press { F12, Button };

struct DialogCase {
    const char* name;    // the test's name
    const char* action;  // the menu action that opens it ("" when the run or a refusal does)
    const char* dialog;  // the dialog's objectName
};

// Every dialog the planner can open (app/planner/controllers/Dialogs.h and its callers).
const DialogCase kCases[] = {
    {"OpenScenario", "openScenarioAction", "openFileDialog"},
    {"SaveScenario", "saveScenarioAction", "saveFileDialog"},
    {"LoadPlan", "loadPlanAction", "openFileDialog"},
    {"SavePlan", "savePlanAction", "saveFileDialog"},
    {"LoadCalibration", "loadCalibrationAction", "openFileDialog"},
    {"SaveCalibration", "saveCalibrationAction", "saveFileDialog"},
    {"ExportCsv", "exportCsvAction", "saveFileDialog"},
    {"ExportJson", "exportJsonAction", "saveFileDialog"},
    {"SaveScreenshot", "saveScreenshotAction", "saveFileDialog"},
    {"SaveViewImage", "saveViewImageAction", "saveFileDialog"},
    {"SavePlotsImage", "savePlotsImageAction", "saveFileDialog"},
    {"SessionsFolder", "sessionsFolderAction", "openFolderDialog"},
    {"KeyboardShortcuts", "shortcutsAction", "keyboardShortcuts"},
    {"About", "aboutAction", "about"},
    {"Diagnostics", "diagnosticsAction", "diagnostics"},
    {"UserManual", "userManualAction", "userManual"},
    {"ReplaceFileQuestion", "savePlanAction",
     "replaceFileQuestion"},                                     // saving over an existing file
    {"CalibrationWarning", "loadCalibrationAction", "warning"},  // a calibration file refused
    {"InsertionConfirmation", "", "insertionConfirmation"},      // asked by the run
};

QWidget* visibleTopLevel(const char* name) {
    for (QWidget* w : QApplication::topLevelWidgets())
        if (w->isVisible() && w->objectName() == name) return w;
    return nullptr;
}

class EstopInDialog : public ::testing::TestWithParam<std::tuple<DialogCase, Press>> {};

TEST_P(EstopInDialog, StopsTheRobotAndNothingMovesAfter) {
    const DialogCase c = std::get<0>(GetParam());
    const Press press = std::get<1>(GetParam());
    const std::string name = c.dialog;
    const bool insertion = name == "insertionConfirmation";
    qRegisterMetaType<vrcm::RunResult>();

    QTemporaryDir dir;
    ASSERT_TRUE(dir.isValid());
    // The true tool and stage as a calibration file: the run uses it, and Save calibration
    // has something to save.
    const vrcm::Scenario scenario = vrcm::loadScenario("table1-set3");
    const vrcm::CalibrationFile truth =
        vrcm::CalibrationFile::of(vrcm::idealCalibrations(vrcm::SimulatedWorld(scenario)));
    const QString calPath = dir.filePath("calibration.json");
    ASSERT_TRUE(vrcm::saveCalibrationFile(calPath.toStdString(), truth).ok());
    const QString badPath = dir.filePath("bad.json");
    {
        QFile bad(badPath);
        ASSERT_TRUE(bad.open(QIODevice::WriteOnly));
        bad.write("{\"tool\": ");
    }
    const QString existingPath = dir.filePath("plan.json");
    {
        QFile existing(existingPath);
        ASSERT_TRUE(existing.open(QIODevice::WriteOnly));
        existing.write("{}");
    }

    vrcm::MainWindow w;
    w.resize(1280, 900);
    w.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&w));
    w.activateWindow();
    w.setScenario(scenario);
    ASSERT_EQ(w.loadCalibration(calPath), "");
    auto* speed = w.findChild<QComboBox*>("speedCombo");
    ASSERT_NE(speed, nullptr);
    // Real time (the run is still going when the dialog is up); as fast as possible up to
    // the insertion question, where the run waits for the operator.
    speed->setCurrentIndex(insertion ? speed->count() - 1 : 0);
    w.workflowPanel()->setWorkflow("hybrid");
    w.workflowPanel()->setStrategy(insertion ? "jacobian" : "fixed");
    w.workflowPanel()->setConfirmInsertion(insertion);
    QSignalSpy finished(&w, &vrcm::MainWindow::runFinished);
    vrcm::GuardedRobot* robot = w.devices().robot();
    ASSERT_NE(robot, nullptr);

    if (name == "saveFileDialog" && std::string(c.action).rfind("export", 0) == 0) {
        // Something to export: a first run, ended at once.
        QTest::mouseClick(w.workflowPanel()->runButton(), Qt::LeftButton);
        ASSERT_TRUE(w.running());
        QTest::mouseClick(w.estopButton(), Qt::LeftButton);
        ASSERT_TRUE(QTest::qWaitFor([&] { return finished.count() == 1; }, kTimeoutMs));
        finished.clear();
    }

    QTest::mouseClick(w.workflowPanel()->runButton(), Qt::LeftButton);
    ASSERT_TRUE(w.running()) << "the run did not start";
    if (!insertion) {
        ASSERT_TRUE(QTest::qWaitFor([&] { return robot->motionsCompleted() >= 2 || finished.count() > 0; }, kTimeoutMs));
    }
    ASSERT_EQ(finished.count(), 0) << "the run ended before the dialog opened";

    // Driven from a timer: a modal dialog runs its own event loop, which runs this too.
    bool done = false, stoppedAtOnce = false, enabledBefore = false, finishedWhileOpen = false;
    bool hadButton = true;
    long long carriedOutAfter = -1, completedAfter = -1;
    bool steered = false;
    QTimer poll;
    poll.setInterval(20);
    QObject::connect(&poll, &QTimer::timeout, [&] {
        if (done) {
            // Whatever opens again after the press (the file dialog after the replace
            // question) is closed, so the action returns.
            for (const char* open : {"openFileDialog", "saveFileDialog", "replaceFileQuestion"})
                if (QWidget* x = visibleTopLevel(open)) x->close();
            return;
        }
        if (name == "replaceFileQuestion" || name == "warning") {
            // First the file dialog: a file that exists (to be replaced) or a refused one.
            if (QWidget* files = visibleTopLevel(name == "warning" ? "openFileDialog" : "saveFileDialog"); files && !steered) {
                auto* fd = files->findChild<QFileDialog*>("fileDialog");
                if (!fd) return;
                steered = true;
                // Typed, as the user does (selectFile leaves a focused name field alone).
                auto* field = fd->findChild<QLineEdit*>("fileNameEdit");
                if (!field) return;
                field->setText(name == "warning" ? badPath : existingPath);
                QMetaObject::invokeMethod(fd, "accept", Qt::QueuedConnection);
                return;
            }
        }
        auto* dialog = qobject_cast<vrcm::EStopDialog*>(visibleTopLevel(c.dialog));
        if (!dialog) {
            // Today's dialogs (no E-STOP of their own) still count: the keys must work there.
            QWidget* any = visibleTopLevel(c.dialog);
            if (!any && insertion) any = QApplication::activeModalWidget();
            if (!any) return;
            hadButton = false;
            enabledBefore = robot->state() == vrcm::DeviceState::Enabled;
            if (press == Press::F12) {
                QWidget* target = QApplication::focusWidget();
                QTest::keyClick(target && target->window() == any ? target : any, Qt::Key_F12);
            }
        } else {
            enabledBefore = robot->state() == vrcm::DeviceState::Enabled;
            if (press == Press::F12) {
                QWidget* target = QApplication::focusWidget();
                QTest::keyClick(target && target->window() == dialog ? target : static_cast<QWidget*>(dialog), Qt::Key_F12);
            } else {
                QTest::mouseClick(dialog->estopButton(), Qt::LeftButton);
            }
        }
        // The robot was stopped by the press itself, not later by the worker.
        stoppedAtOnce = robot->state() != vrcm::DeviceState::Enabled;
        // The dialog stays open while the run ends: nothing waits for it to close.
        finishedWhileOpen = QTest::qWaitFor([&] { return finished.count() == 1; }, stoppedAtOnce ? kTimeoutMs : 1500);
        carriedOutAfter = robot->motionsCarriedOut();
        completedAfter = robot->motionsCompleted();
        done = true;
        if (QWidget* open = visibleTopLevel(c.dialog)) {
            if (auto* d = qobject_cast<QDialog*>(open)) d->reject();
            else open->close();
        }
        if (QWidget* files = visibleTopLevel("openFileDialog")) files->close();
        if (QWidget* files = visibleTopLevel("saveFileDialog")) files->close();
    });
    poll.start();
    if (*c.action) {
        auto* action = w.findChild<QAction*>(c.action);
        ASSERT_NE(action, nullptr) << "no action " << c.action;
        action->trigger();  // returns when a modal dialog has closed, at once otherwise
    }
    ASSERT_TRUE(QTest::qWaitFor([&] { return done; }, kTimeoutMs)) << "the dialog " << c.dialog << " never opened";
    poll.stop();

    EXPECT_TRUE(enabledBefore) << "the robot was not moving when the dialog opened";
    EXPECT_TRUE(hadButton) << "the dialog " << c.dialog << " has no E-STOP of its own";
    EXPECT_TRUE(stoppedAtOnce) << "the robot was not stopped by the press in " << c.dialog;
    EXPECT_TRUE(finishedWhileOpen) << "the run went on with " << c.dialog << " open";
    // Against the counts the press itself took before stopping (a snapshot here could race a
    // motion starting just before the press): the robot carried out no motion begun after it.
    const vrcm::RunLogic::EstopCounts& at = w.logic().run().countsAtEmergencyStop();
    if (stoppedAtOnce) {
        ASSERT_GE(at.started, 0) << "the E-STOP took no counts";
        EXPECT_LE(carriedOutAfter - at.carriedOut, at.underWay()) << "a motion begun after the E-STOP was carried out";
        EXPECT_LE(completedAfter - at.completed, 1) << "more than the motion under way completed";
    }
    if (finishedWhileOpen) {
        EXPECT_EQ(finished.first().at(0).value<vrcm::RunResult>().status, vrcm::RunStatus::Estop);
        EXPECT_TRUE(w.estopButton()->latched());
    }
    QTest::qWait(50);
    for (QWidget* top : QApplication::topLevelWidgets())
        if (top != &w && top->isVisible() && qobject_cast<QDialog*>(top)) static_cast<QDialog*>(top)->reject();
}

std::string caseName(const ::testing::TestParamInfo<std::tuple<DialogCase, Press>>& info) {
    return std::string(std::get<0>(info.param).name) + (std::get<1>(info.param) == Press::F12 ? "_F12" : "_Button");
}

INSTANTIATE_TEST_SUITE_P(EveryDialog, EstopInDialog,
                         ::testing::Combine(::testing::ValuesIn(kCases), ::testing::Values(Press::F12, Press::Button)),
                         caseName);

}  // namespace
