// The Planning module as a user meets it (issue 16 defects 5 and 6), under Xvfb: plans and
// scenarios out of reach said when they are loaded (panel, log, status bar) and the last run's
// overlay and counts gone with its plan; plan files refused wherever the user looks, with the
// key named; Undo clearing old errors, no steps for nothing, the labels keeping their width,
// and the undo keys working with a coordinate field focused.
#include <gtest/gtest.h>

#include <QAction>
#include <QApplication>
#include <QComboBox>
#include <QFile>
#include <QFileDialog>
#include <QLabel>
#include <QLineEdit>
#include <QScrollArea>
#include <QScrollBar>
#include <QSignalSpy>
#include <QStatusBar>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>
#include <QToolButton>
#include <QUndoStack>

#include "app/planner/MainWindow.h"
#include "app/planner/logic/CalibrationLogic.h"
#include "app/planner/logic/PlannerLogic.h"
#include "app/planner/logic/PlanningLogic.h"
#include "app/planner/logic/RunLogic.h"
#include "devices/files/PlanFile.h"
#include "devices/files/ScenarioFile.h"
#include "render/Scene.h"
#include "tests/app/planner/GuiTestSupport.h"
#include "widgets/panels/PlanningPanel.h"
#include "widgets/panels/WorkflowPanel.h"
#include "widgets/view/ViewWidget.h"

Q_DECLARE_METATYPE(vrcm::RunResult)

using vrcm::MainWindow;
using vrcm::Vector3d;

namespace {

using vrcm::testing::typeInto;
using vrcm::testing::typePlan;

constexpr int kTimeoutMs = 120000;  // a safety net against hanging; nothing is timed

struct Window {
    MainWindow w;
    QSignalSpy logged{&w.logic(), &vrcm::PlannerLogic::logged};
    explicit Window(const char* scenario) {
        w.resize(1280, 900);
        w.show();
        EXPECT_TRUE(QTest::qWaitForWindowExposed(&w));
        w.activateWindow();  // keyboard shortcuts need an active window
        EXPECT_TRUE(QTest::qWaitForWindowActive(&w));
        w.setScenario(vrcm::loadScenario(scenario));
        auto* speed = w.findChild<QComboBox*>("speedCombo");
        speed->setCurrentIndex(speed->count() - 1);  // as fast as possible
    }
    bool logContains(const QString& text) const {
        for (const QList<QVariant>& l : logged)
            if (l.at(1).toString().contains(text)) return true;
        return false;
    }
    void runToEnd() { vrcm::testing::runToEndIdeal(w, 100); }
};

QWidget* visibleTopLevel(const char* name) {
    for (QWidget* x : QApplication::topLevelWidgets())
        if (x->isVisible() && x->objectName() == name) return x;
    return nullptr;
}

// Triggers the File menu action `action` and chooses `path` in its file dialog, typed as the
// user types it.
void openThroughDialog(MainWindow& w, const char* action, const QString& path) {
    auto* a = w.findChild<QAction*>(action);
    ASSERT_NE(a, nullptr) << action;
    QTimer steer;
    steer.setInterval(20);
    bool chosen = false;
    QObject::connect(&steer, &QTimer::timeout, [&] {
        QWidget* files = visibleTopLevel("openFileDialog");
        auto* fd = files ? files->findChild<QFileDialog*>("fileDialog") : nullptr;
        auto* field = fd ? fd->findChild<QLineEdit*>("fileNameEdit") : nullptr;
        if (!field || chosen) return;
        chosen = true;
        field->setText(path);
        QMetaObject::invokeMethod(fd, "accept", Qt::QueuedConnection);
    });
    steer.start();
    a->trigger();  // returns once the dialog is done (it runs its own event loop)
    steer.stop();
    EXPECT_TRUE(chosen) << "no file dialog for " << action;
    QTest::qWait(20);
}

void writeFile(const QString& path, const std::string& text) {
    QFile f(path);
    ASSERT_TRUE(f.open(QIODevice::WriteOnly));
    f.write(text.data(), qint64(text.size()));
}

// The plan of issue 16: the target 989 mm from the entry, on the outside of the patient.
vrcm::Plan outOfReach(const vrcm::Plan& p) {
    vrcm::Plan far = p;
    far.targetMm = p.entryMm + 989.0 * (p.entryMm - p.targetMm).normalized();
    return far;
}

QString runBlockedText(MainWindow& w) {
    auto* l = w.findChild<QLabel*>("runBlocked");
    return l ? l->text() : QString();
}

}  // namespace

// Issue 16 defect 5: a scenario whose plan was out of reach loaded without a word (refused only
// at Run), and the view kept the last run's overlay and counts after the plan or scenario
// changed.
TEST(PlanningGui, APlanOutOfReachIsSaidWhenLoadedAndANewPlanClearsTheLastRun) {
    QTemporaryDir dir;
    ASSERT_TRUE(dir.isValid());
    Window win("default");
    MainWindow& w = win.w;
    vrcm::PlanningPanel* p = w.planningPanel();
    vrcm::Scene& scene = w.view()->scene();
    const Vector3d e0 = p->entry(), t0 = p->target();

    win.runToEnd();
    ASSERT_NE(w.stepCountsText(), "steps: -");
    ASSERT_NE(scene.statusText(), "") << "no overlay after the run";

    // Enter on the unchanged fields is no change: the run stays shown.
    w.showModule("Planning");
    p->field(1, 2)->setFocus();
    QTest::keyClick(p->field(1, 2), Qt::Key_Return);
    EXPECT_NE(w.stepCountsText(), "steps: -");

    // Another plan: the last run's overlay and counts go with the old plan.
    typePlan(w, e0, t0 + Vector3d(2, 0, 0));
    ASSERT_FALSE(p->messageIsError()) << p->message().toStdString();
    EXPECT_EQ(w.stepCountsText(), "steps: -");
    EXPECT_EQ(w.simTimeText(), "t = -");
    EXPECT_EQ(scene.statusText(), "") << "the last run's overlay stayed with a new plan";
    EXPECT_EQ(w.logic().run().progress().eventsShown(), 0);

    // A run again, then a scenario whose plan is out of reach, opened from another panel.
    win.runToEnd();
    ASSERT_NE(w.stepCountsText(), "steps: -");
    w.showModule("Results");
    vrcm::Scenario far = vrcm::loadScenario("default");
    far.name = "far";
    const vrcm::Plan farPlan = outOfReach(w.logic().planning().plan());
    far.plan.entryMm = farPlan.entryMm;
    far.plan.targetMm = farPlan.targetMm;
    const QString farPath = dir.filePath("far.json");
    writeFile(farPath, vrcm::scenarioToJson(far));
    openThroughDialog(w, "openScenarioAction", farPath);
    ASSERT_EQ(w.scenario().name, "far");
    const QString why = QString::fromStdString(w.logic().planning().reachProblem(farPlan));
    ASSERT_FALSE(why.isEmpty()) << "the test's plan is within reach";
    EXPECT_TRUE(win.logContains("The scenario's plan is out of reach: " + why)) << "not in the log";
    EXPECT_TRUE(w.statusBar()->currentMessage().contains(why))
        << w.statusBar()->currentMessage().toStdString();
    EXPECT_TRUE(p->messageIsError());
    EXPECT_TRUE(p->message().contains(why)) << p->message().toStdString();
    EXPECT_TRUE(runBlockedText(w).contains("Plan out of reach")) << runBlockedText(w).toStdString();
    EXPECT_EQ(w.stepCountsText(), "steps: -") << "the last run's counts stayed with a new scenario";
    EXPECT_EQ(scene.statusText(), "");
    // Run still refuses it.
    EXPECT_NE(w.startRun(), "");
}

// Issue 16 defect 6: a refused plan file was said only inside the Planning panel and a key not
// a plan's was ignored; errors stayed after Undo; an unchanged value was an undo step; the
// undo keys did nothing in a focused field; the undo label widened the panel.
TEST(PlanningGui, PlanFilesUndoStepsAndKeys) {
    QTemporaryDir dir;
    ASSERT_TRUE(dir.isValid());
    Window win("default");
    MainWindow& w = win.w;
    vrcm::PlanningPanel* p = w.planningPanel();
    QUndoStack* undo = p->undoStack();
    const Vector3d e0 = p->entry(), t0 = p->target();

    // A misspelt key, from another panel: refused, the key named, in the log and status bar.
    w.showModule("Workflow");
    const QString typo = dir.filePath("typo.json");
    writeFile(typo, R"({"entry_mm": [0, 0, 0], "target_mm": [0, 0, -50], "tagret_mm": [1, 2, 3]})");
    openThroughDialog(w, "loadPlanAction", typo);
    EXPECT_EQ(p->entry(), e0);
    EXPECT_EQ(p->target(), t0);
    EXPECT_EQ(undo->count(), 0);
    EXPECT_TRUE(p->messageIsError());
    EXPECT_TRUE(p->message().contains("tagret_mm: unknown key")) << p->message().toStdString();
    EXPECT_TRUE(
        win.logContains("Plan not loaded from " + typo + ": typo.json: tagret_mm: unknown key"));
    EXPECT_TRUE(w.statusBar()->currentMessage().startsWith("Plan not loaded: "))
        << w.statusBar()->currentMessage().toStdString();

    // A plan out of reach: the panel's refusal is said in the log and the status bar too.
    const QString farPath = dir.filePath("far.json");
    vrcm::Plan present;
    present.entryMm = e0;
    present.targetMm = t0;
    writeFile(farPath, vrcm::planFileToJson(outOfReach(present)));
    w.statusBar()->clearMessage();
    openThroughDialog(w, "loadPlanAction", farPath);
    const QString why =
        QString::fromStdString(w.logic().planning().reachProblem(outOfReach(present)));
    ASSERT_FALSE(why.isEmpty());
    EXPECT_EQ(p->target(), t0);
    EXPECT_EQ(undo->count(), 0);
    EXPECT_EQ(p->message(), why);
    EXPECT_TRUE(win.logContains("Plan not loaded from " + farPath + ": " + why));
    EXPECT_EQ(w.statusBar()->currentMessage(), "Plan not loaded: " + why);

    // Nothing changed, nothing to undo: the present plan loaded again, Enter on the fields.
    const QString samePath = dir.filePath("same.json");
    writeFile(samePath, vrcm::planFileToJson(present));
    openThroughDialog(w, "loadPlanAction", samePath);
    EXPECT_FALSE(p->messageIsError()) << p->message().toStdString();
    EXPECT_EQ(undo->count(), 0) << "loading the present plan added an undo step";
    w.showModule("Planning");
    w.activateWindow();  // the file dialogs had it; the keys below need it active
    ASSERT_TRUE(QTest::qWaitForWindowActive(&w));
    p->field(0, 0)->setFocus();
    QTest::keyClick(p->field(0, 0), Qt::Key_Return);
    EXPECT_EQ(undo->count(), 0) << "Enter on unchanged fields added an undo step";
    EXPECT_EQ(p->entry(), e0) << "Enter on unchanged fields rounded the plan";

    // A change, a refused input, then Undo: the plan is the old one and the error is gone.
    const Vector3d t1 = t0 + Vector3d(4, -2, 0);
    const int before = undo->index();
    typePlan(w, e0, t1);
    const int changed = undo->index();
    ASSERT_EQ(changed, before + 1) << p->message().toStdString();
    typeInto(p->field(0, 1), "abc");
    QTest::keyClick(p->field(0, 1), Qt::Key_Return);
    ASSERT_TRUE(p->messageIsError());
    undo->undo();
    EXPECT_LT((p->target() - t0).norm(), 0.006);
    EXPECT_FALSE(p->messageIsError())
        << "the error stayed after Undo: " << p->message().toStdString();
    for (int q = 0; q < 2; ++q)
        for (int a = 0; a < 3; ++a)
            EXPECT_EQ(p->field(q, a)->styleSheet(), "") << "a field stayed red";

    // The undo keys with a field focused (nothing typed in it): the plan's Undo and Redo.
    QLineEdit* x = p->field(0, 0);
    x->setFocus();
    ASSERT_TRUE(QTest::qWaitFor([&] { return x->hasFocus(); }, 2000));
    QTest::keyClick(x, Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);
    EXPECT_EQ(undo->index(), changed) << "Ctrl+Shift+Z in a field did not redo the plan";
    EXPECT_LT((p->target() - t1).norm(), 0.006);
    QTest::keyClick(x, Qt::Key_Z, Qt::ControlModifier);
    EXPECT_EQ(undo->index(), changed - 1) << "Ctrl+Z in a field did not undo the plan";
    EXPECT_LT((p->target() - t0).norm(), 0.006);
    QTest::keyClick(x, Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);
    undo->setIndex(changed);  // (the keys may have failed above)
    // Typing of its own is the field's to undo first, as in any text field.
    const QString shown = x->text();
    QTest::keyClick(x, Qt::Key_End);
    QTest::keyClicks(x, "7");
    ASSERT_EQ(x->text(), shown + "7");
    QTest::keyClick(x, Qt::Key_Z, Qt::ControlModifier);
    EXPECT_EQ(x->text(), shown) << "Ctrl+Z did not undo the typing";
    EXPECT_EQ(undo->index(), changed) << "Ctrl+Z undid the plan before the field's typing";
    QTest::keyClick(x, Qt::Key_Z, Qt::ControlModifier);
    EXPECT_EQ(undo->index(), changed - 1)
        << "with its typing undone, Ctrl+Z did not go on to the plan";

    // A long step name neither widens the panel nor changes the buttons' labels.
    QToolButton* undoButton = nullptr;
    for (QToolButton* b : p->findChildren<QToolButton*>())
        if (b->text().startsWith("Undo")) undoButton = b;
    ASSERT_NE(undoButton, nullptr);
    const int panelWidth = p->minimumSizeHint().width(),
              buttonWidth = undoButton->sizeHint().width();
    const QString longName =
        "Load plan from /home/operator/studies/phantom-2026-12/plans/far-lateral-target-3.json";
    ASSERT_TRUE(p->requestPlan(e0, t1 + Vector3d(1, 1, 0), longName)) << p->message().toStdString();
    QTest::qWait(50);
    EXPECT_EQ(undoButton->text(), "Undo");
    EXPECT_LE(undoButton->sizeHint().width(), buttonWidth);
    EXPECT_LE(p->minimumSizeHint().width(), panelWidth) << "the undo label widened the panel";
    EXPECT_TRUE(undoButton->toolTip().contains(longName)) << undoButton->toolTip().toStdString();
    for (QWidget* up = p->parentWidget(); up; up = up->parentWidget())
        if (auto* area = qobject_cast<QScrollArea*>(up)) {
            EXPECT_FALSE(area->horizontalScrollBar()->isVisible())
                << "the panel needs a horizontal scrollbar";
        }
    EXPECT_EQ(p->field(1, 2)->visibleRegion().boundingRect(), p->field(1, 2)->rect())
        << "the z field is clipped";
}
