// The Data section (issue 16, "Slicer habits"), under Xvfb: the list of what the 3D view draws,
// whose checkboxes show and hide each item through the render layer, and keep it hidden while a
// run redraws the scene; the transform hierarchy with the live NeedleToTracker; the point list,
// edited as the Planning panel edits, with locks the panel and the pick mode honour.
#include <gtest/gtest.h>

#include <QAction>
#include <QApplication>
#include <QClipboard>
#include <QComboBox>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSignalSpy>
#include <QStatusBar>
#include <QTableWidget>
#include <QTest>
#include <QTreeWidget>
#include <QUndoStack>

#include "app/planner/MainWindow.h"
#include "app/planner/logic/CalibrationLogic.h"
#include "app/planner/logic/DeviceHub.h"
#include "app/planner/logic/PlannerLogic.h"
#include "app/planner/logic/PlanningLogic.h"
#include "app/planner/logic/RunLogic.h"
#include "app/planner/logic/TransformTree.h"
#include "devices/files/ScenarioFile.h"
#include "render/Scene.h"
#include "tests/app/planner/GuiTestSupport.h"
#include "widgets/panels/DataPanel.h"
#include "widgets/panels/PlanningPanel.h"
#include "widgets/panels/WorkflowPanel.h"
#include "widgets/view/ViewWidget.h"

Q_DECLARE_METATYPE(vrcm::RunResult)

using vrcm::MainWindow;
using vrcm::SceneItem;
using vrcm::Vector3d;

namespace {

constexpr int kTimeoutMs = 120000;  // a safety net against hanging; nothing is timed

struct Window {
    MainWindow w;
    explicit Window(const char* scenario = "default") {
        w.resize(1280, 900);
        w.show();
        EXPECT_TRUE(QTest::qWaitForWindowExposed(&w));
        w.setScenario(vrcm::loadScenario(scenario));
        auto* speed = w.findChild<QComboBox*>("speedCombo");
        speed->setCurrentIndex(speed->count() - 1);  // as fast as possible
        w.showModule("Data");
        QTest::qWait(50);
    }
    vrcm::Scene& scene() { return w.view()->scene(); }
    vrcm::DataPanel& data() { return *w.dataPanel(); }
    void runToEnd() { vrcm::testing::runToEndIdeal(w, 300); }
};

// The checkbox item of the tree whose text starts with `name`.
QTreeWidgetItem* treeItem(QTreeWidget* t, const QString& name) {
    for (QTreeWidgetItemIterator it(t); *it; ++it)
        if ((*it)->text(0).startsWith(name)) return *it;
    return nullptr;
}

}  // namespace

TEST(DataGui, TreeListsWhatTheSceneDraws) {
    Window win;
    ASSERT_EQ(win.w.connectDevices(), "");  // the simulator: the needle and its sensor
    QTest::qWait(400);                      // the section's refresh (a few hertz)
    QTreeWidget* tree = win.data().sceneTree();
    EXPECT_EQ(tree->topLevelItemCount(), vrcm::kSceneItemCount);
    ASSERT_NE(tree, nullptr);
    for (int i = 0; i < vrcm::kSceneItemCount; ++i) {
        const auto item = SceneItem(i);
        SCOPED_TRACE(vrcm::toString(item));
        EXPECT_EQ(win.data().sceneItemChecked(i), win.scene().isVisible(item));
        EXPECT_EQ(win.data().sceneItemDrawn(i), win.scene().isDrawn(item));
    }
    // The default scenario draws its plan and skin, the simulator the needle and the sensor.
    for (SceneItem i : {SceneItem::Entry, SceneItem::Target, SceneItem::Trajectory, SceneItem::Skin,
                        SceneItem::Needle, SceneItem::Sensor})
        EXPECT_TRUE(win.data().sceneItemDrawn(int(i))) << vrcm::toString(i);
    EXPECT_NE(treeItem(tree, "Needle model"), nullptr);
    EXPECT_NE(treeItem(tree, "Sensor (NeedleToTracker)"), nullptr);
}

// A user unticks the needle, the sensor and the target in the tree: their actors go, and a run
// (which redraws the needle every frame, the plan and the trail) does not bring them back;
// ticking brings them back with what was drawn meanwhile.
TEST(DataGui, HiddenItemStaysHiddenThroughARun) {
    Window win;
    QTreeWidget* tree = win.data().sceneTree();
    for (const char* name : {"Needle model", "Sensor (NeedleToTracker)", "Target", "Tip trail"}) {
        QTreeWidgetItem* it = treeItem(tree, name);
        ASSERT_NE(it, nullptr) << name;
        it->setCheckState(0, Qt::Unchecked);  // as a click on the checkbox does
    }
    for (SceneItem i :
         {SceneItem::Needle, SceneItem::Sensor, SceneItem::Target, SceneItem::Trail}) {
        EXPECT_FALSE(win.scene().isVisible(i)) << vrcm::toString(i);
        EXPECT_FALSE(win.scene().actorVisible(i)) << vrcm::toString(i);
    }
    EXPECT_TRUE(win.scene().actorVisible(SceneItem::Entry));

    win.runToEnd();
    for (SceneItem i :
         {SceneItem::Needle, SceneItem::Sensor, SceneItem::Target, SceneItem::Trail}) {
        EXPECT_FALSE(win.scene().actorVisible(i)) << vrcm::toString(i) << " shown again by the run";
        EXPECT_FALSE(win.data().sceneItemChecked(int(i))) << vrcm::toString(i);
    }
    EXPECT_TRUE(win.scene().isDrawn(SceneItem::Trail));  // the run drew its path, hidden

    treeItem(tree, "Needle model")->setCheckState(0, Qt::Checked);
    treeItem(tree, "Tip trail")->setCheckState(0, Qt::Checked);
    EXPECT_TRUE(win.scene().actorVisible(SceneItem::Needle));
    EXPECT_TRUE(win.scene().actorVisible(SceneItem::Trail));
    EXPECT_GT(win.scene().trailPointCount(), 1);
}

// Hide all and Show all do every item; the true stage axes are the View menu's action's.
TEST(DataGui, ShowHideAllAndTrueStageAxesFollowTheMenu) {
    Window win;
    QTest::mouseClick(win.w.findChild<QPushButton*>("hideAllItems"), Qt::LeftButton);
    for (int i = 0; i < vrcm::kSceneItemCount; ++i) {
        EXPECT_FALSE(win.scene().isVisible(SceneItem(i))) << vrcm::toString(SceneItem(i));
        EXPECT_FALSE(win.scene().actorVisible(SceneItem(i))) << vrcm::toString(SceneItem(i));
    }
    QTest::mouseClick(win.w.findChild<QPushButton*>("showAllItems"), Qt::LeftButton);
    for (SceneItem i : {SceneItem::Entry, SceneItem::Target, SceneItem::Trajectory, SceneItem::Skin,
                        SceneItem::TrackerAxes})
        EXPECT_TRUE(win.scene().actorVisible(i)) << vrcm::toString(i);

    QAction* trueAxes = nullptr;
    for (QAction* a : win.w.findChildren<QAction*>())
        if (a->text() == "True stage axes") trueAxes = a;
    ASSERT_NE(trueAxes, nullptr);
    trueAxes->setChecked(false);
    EXPECT_FALSE(win.data().sceneItemChecked(int(SceneItem::TrueStageAxes)));
    win.data().setSceneItemChecked(int(SceneItem::TrueStageAxes), true);
    EXPECT_TRUE(trueAxes->isChecked());
    EXPECT_TRUE(win.scene().isVisible(SceneItem::TrueStageAxes));
}

// The transform hierarchy: the tracker at the root, NeedleToTracker under it showing the
// tracker's own last reading (live during a run, at the section's refresh), no ImageToTracker
// before 3D Slicer sent one; Copy puts the matrix on the clipboard.
TEST(DataGui, TransformTreeShowsTheTrackerReading) {
    Window win;
    QTreeWidget* tree = win.data().transformTree();
    ASSERT_NE(tree, nullptr);
    ASSERT_EQ(tree->topLevelItemCount(), 1);
    EXPECT_EQ(tree->topLevelItem(0)->text(0), "Tracker");
    QTreeWidgetItem* sensor = treeItem(tree, "NeedleToTracker");
    ASSERT_NE(sensor, nullptr);
    EXPECT_EQ(sensor->parent(), tree->topLevelItem(0));
    EXPECT_EQ(treeItem(tree, "ImageToTracker"), nullptr) << "no registration has arrived";

    win.w.findChild<QComboBox*>("speedCombo")->setCurrentIndex(0);  // real time: the run lasts
    win.data().selectTransform("NeedleToTracker");
    const QString before = win.data().matrixText();
    qRegisterMetaType<vrcm::RunResult>();
    ASSERT_TRUE(win.w.logic().calibration().setIdealSelected(true).ok());
    win.w.workflowPanel()->setConfirmInsertion(false);
    QSignalSpy finished(&win.w, &MainWindow::runFinished);
    ASSERT_EQ(win.w.startRun(), "");
    // Live: the matrix shown changes while the run moves the needle.
    EXPECT_TRUE(QTest::qWaitFor(
        [&] { return win.data().matrixText() != before && !win.data().matrixText().isEmpty(); },
        kTimeoutMs));
    win.w.emergencyStop();
    ASSERT_TRUE(QTest::qWaitFor([&] { return !win.w.logic().run().running(); }, kTimeoutMs));
    // The run's end brought Results to the front; the section refreshes when shown again.
    win.w.showModule("Data");
    QTest::qWait(100);

    const vrcm::MonitoredTracker* tracker = win.w.devices().tracker();
    ASSERT_NE(tracker, nullptr);
    const std::optional<vrcm::TrackerSample> s = tracker->lastSample();
    ASSERT_TRUE(s);
    ASSERT_EQ(s->status, vrcm::ToolStatus::Ok);
    EXPECT_EQ(win.data().matrixText(),
              QString::fromStdString(vrcm::matrixText(s->sensorToTracker.matrix())));
    auto* shown = win.w.findChild<QLabel*>("transformMatrix");
    ASSERT_NE(shown, nullptr);
    EXPECT_EQ(shown->text(), win.data().matrixText());
    // The numbers are the pose's, in mm: its translation is the last column.
    const QStringList rows = shown->text().split('\n');
    ASSERT_EQ(rows.size(), 4);
    EXPECT_NEAR(rows[0].split(' ', Qt::SkipEmptyParts).last().toDouble(),
                s->sensorToTracker.translation().x(), 5e-4);

    QTest::mouseClick(win.w.findChild<QPushButton*>("copyTransform"), Qt::LeftButton);
    EXPECT_EQ(QApplication::clipboard()->text(), win.data().matrixText());

    // The root selected: the identity.
    win.data().selectTransform("Tracker");
    EXPECT_EQ(win.data().matrixText(),
              QString::fromStdString(vrcm::matrixText(Eigen::Matrix4d::Identity())));
}

// The point list: an edit in the table is the Planning panel's edit (the same checks, one undo
// step), and the table follows the plan wherever it changes (undo, a plan from outside).
TEST(DataGui, PointEditChangesThePlanAsOneUndoStep) {
    Window win;
    QTableWidget* table = win.data().pointTable();
    ASSERT_NE(table, nullptr);
    ASSERT_EQ(table->rowCount(), 2);
    EXPECT_TRUE(table->item(0, 1)->text().contains("Entry"));
    EXPECT_TRUE(table->item(1, 1)->text().contains("Target"));
    const vrcm::Plan before = win.w.logic().planning().plan();
    EXPECT_EQ(table->item(1, 2)->text(), QString::number(before.targetMm.x(), 'f', 2));
    EXPECT_TRUE(table->item(1, 2)->flags() & Qt::ItemIsEditable);
    QUndoStack* undo = win.w.planningPanel()->undoStack();
    const int steps = undo->count();

    const double x = QString::number(before.targetMm.x() + 2.0, 'f', 2).toDouble();  // as typed
    win.data().editPoint(1, 0, QString::number(x, 'f', 2));
    const vrcm::Plan after = win.w.logic().planning().plan();
    EXPECT_NEAR(after.targetMm.x(), x, 1e-9);
    EXPECT_EQ(after.targetMm.y(), before.targetMm.y());
    EXPECT_EQ(after.entryMm, before.entryMm);
    EXPECT_EQ(undo->count(), steps + 1) << "one undo step";
    EXPECT_EQ(undo->undoText(), "Edit Target x");
    EXPECT_EQ(win.w.planningPanel()->field(1, 0)->text(), QString::number(x, 'f', 2));
    EXPECT_EQ(win.scene().planTarget(), after.targetMm);  // drawn
    // The same value again is no change, no step.
    win.data().editPoint(1, 0, QString::number(x, 'f', 2));
    EXPECT_EQ(undo->count(), steps + 1);

    undo->undo();
    EXPECT_EQ(win.w.logic().planning().plan().targetMm, before.targetMm);
    EXPECT_EQ(table->item(1, 2)->text(), QString::number(before.targetMm.x(), 'f', 2))
        << "the table follows undo";
    undo->redo();
    EXPECT_EQ(table->item(1, 2)->text(), QString::number(x, 'f', 2));

    // A plan from outside (a navigation target, a plan from 3D Slicer): the table follows.
    vrcm::Plan other = before;
    other.entryMm += Vector3d(0, 1.5, 0);
    win.w.logic().setPlan(other);
    EXPECT_EQ(table->item(0, 3)->text(), QString::number(other.entryMm.y(), 'f', 2));
}

// An edit the Planning panel would refuse is refused and named: in the list, the status bar
// and the log; the plan and the undo history stay; the cell shows the plan again.
TEST(DataGui, OutOfRangePointEditIsRefusedAndNamed) {
    Window win;
    QSignalSpy logged(&win.w.logic(), &vrcm::PlannerLogic::logged);
    const vrcm::Plan before = win.w.logic().planning().plan();
    QUndoStack* undo = win.w.planningPanel()->undoStack();
    const int steps = undo->count();

    win.data().editPoint(1, 0, "5000");
    EXPECT_EQ(win.w.logic().planning().plan().targetMm, before.targetMm);
    EXPECT_EQ(undo->count(), steps);
    const QString status = win.w.statusBar()->currentMessage();
    EXPECT_TRUE(status.startsWith("Point edit refused: Edit Target x:")) << status.toStdString();
    EXPECT_EQ(status.mid(QString("Point edit refused: ").size()), win.data().pointMessage());
    bool inLog = false;
    for (const QList<QVariant>& l : logged)
        inLog = inLog || (l.at(0).value<vrcm::LogLevel>() == vrcm::LogLevel::Warning &&
                          l.at(1).toString().contains("Edit Target x"));
    EXPECT_TRUE(inLog);
    EXPECT_EQ(win.data().pointTable()->item(1, 2)->text(),
              QString::number(before.targetMm.x(), 'f', 2));

    // Not a number: the Planning panel's own message, naming the field.
    win.data().editPoint(0, 2, "abc");
    EXPECT_TRUE(win.data().pointMessage().contains("Entry z: 'abc' is not a number"))
        << win.data().pointMessage().toStdString();
    EXPECT_EQ(win.w.logic().planning().plan().entryMm, before.entryMm);
}

// A locked point cannot be moved from the table, from the Planning panel's fields or by the pick
// mode; each attempt says so. The other point stays editable; unlocked, it moves again.
TEST(DataGui, LockedPointRefusesTableEditPanelEditAndPick) {
    Window win;
    win.w.activateWindow();
    QTableWidget* table = win.data().pointTable();
    const vrcm::Plan before = win.w.logic().planning().plan();
    QUndoStack* undo = win.w.planningPanel()->undoStack();
    const int steps = undo->count();

    // Lock the target as a click on its Lock box does.
    table->item(1, 0)->setCheckState(Qt::Checked);
    EXPECT_TRUE(win.w.logic().planning().locked(vrcm::PlanPoint::Target));
    EXPECT_TRUE(win.data().pointLocked(1));
    EXPECT_FALSE(table->item(1, 2)->flags() & Qt::ItemIsEditable)
        << "a locked cell is not editable";

    // The table: the cell's own path (as the delegate commits it) and the panel's.
    table->item(1, 2)->setText(QString::number(before.targetMm.x() + 1.0, 'f', 2));
    EXPECT_EQ(win.w.logic().planning().plan().targetMm, before.targetMm);
    EXPECT_TRUE(win.w.statusBar()->currentMessage().contains("Target is locked"))
        << win.w.statusBar()->currentMessage().toStdString();
    EXPECT_EQ(table->item(1, 2)->text(), QString::number(before.targetMm.x(), 'f', 2));
    win.w.statusBar()->clearMessage();
    win.data().editPoint(1, 1, "1");
    EXPECT_TRUE(win.w.statusBar()->currentMessage().contains("Target is locked"));
    EXPECT_EQ(win.w.logic().planning().plan().targetMm, before.targetMm);

    // The Planning panel's fields.
    win.w.showModule("Planning");
    vrcm::PlanningPanel* planning = win.w.planningPanel();
    vrcm::testing::typeInto(planning->field(1, 0),
                            QString::number(before.targetMm.x() + 1.0, 'f', 2));
    QTest::keyClick(planning->field(1, 0), Qt::Key_Return);
    EXPECT_EQ(win.w.logic().planning().plan().targetMm, before.targetMm);
    EXPECT_TRUE(planning->messageIsError());
    EXPECT_TRUE(planning->message().contains("Target is locked"))
        << planning->message().toStdString();
    EXPECT_EQ(undo->count(), steps);

    // The pick mode: by the panel's button and by the Edit menu's key.
    QTest::mouseClick(win.w.findChild<QPushButton*>("pickTarget"), Qt::LeftButton);
    EXPECT_EQ(win.w.view()->pickMode(), vrcm::ViewWidget::PickMode::None);
    EXPECT_FALSE(win.w.findChild<QPushButton*>("pickTarget")->isChecked());
    EXPECT_TRUE(win.w.statusBar()->currentMessage().contains("Target is locked"))
        << win.w.statusBar()->currentMessage().toStdString();
    win.w.statusBar()->clearMessage();
    QAction* pickTarget = nullptr;  // Edit > Pick target (its key is T)
    for (QAction* a : win.w.findChildren<QAction*>())
        if (a->text().startsWith("Pick &target")) pickTarget = a;
    ASSERT_NE(pickTarget, nullptr);
    pickTarget->trigger();
    EXPECT_EQ(win.w.view()->pickMode(), vrcm::ViewWidget::PickMode::None);
    EXPECT_TRUE(win.w.statusBar()->currentMessage().contains("Target is locked"));
    // The entry is not locked: its pick mode starts.
    QTest::mouseClick(win.w.findChild<QPushButton*>("pickEntry"), Qt::LeftButton);
    EXPECT_EQ(win.w.view()->pickMode(), vrcm::ViewWidget::PickMode::Entry);
    QTest::mouseClick(win.w.findChild<QPushButton*>("pickEntry"), Qt::LeftButton);

    // The other point moves; unlocked, the target moves again.
    const auto typed = [](double v) { return QString::number(v, 'f', 2); };
    win.data().editPoint(0, 0, typed(before.entryMm.x() + 1.0));
    EXPECT_EQ(win.w.logic().planning().plan().entryMm.x(),
              typed(before.entryMm.x() + 1.0).toDouble());
    win.data().setPointLocked(1, false);
    EXPECT_FALSE(win.w.logic().planning().locked(vrcm::PlanPoint::Target));
    win.data().editPoint(1, 0, typed(before.targetMm.x() + 1.0));
    EXPECT_EQ(win.w.logic().planning().plan().targetMm.x(),
              typed(before.targetMm.x() + 1.0).toDouble());
}
