// File > Open session in the window, under Xvfb: the player bar appears with the session, its
// slider, step buttons and play move the 3D view's needle, the plots, the search path and the
// status bar together; the live needle is not drawn over the session's; E-STOP works while a
// session is open; Close brings the live station back; a bad file is one clear error.
#include <gtest/gtest.h>

#include <QComboBox>
#include <QLabel>
#include <QPushButton>
#include <QSignalSpy>
#include <QSlider>
#include <QStatusBar>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTest>
#include <QToolBar>
#include <QToolButton>
#include <cmath>
#include <fstream>

#include "app/planner/MainWindow.h"
#include "app/planner/logic/CalibrationLogic.h"
#include "app/planner/logic/PlannerLogic.h"
#include "app/planner/logic/RunLogic.h"
#include "app/planner/logic/SessionReviewLogic.h"
#include "devices/files/ScenarioFile.h"
#include "render/Scene.h"
#include "widgets/common/EStopButton.h"
#include "widgets/panels/ResultsPanel.h"
#include "widgets/panels/SessionPlayerBar.h"
#include "widgets/panels/WorkflowPanel.h"
#include "widgets/plots/HeatMapWidget.h"
#include "widgets/plots/PlotsWidget.h"
#include "widgets/view/ViewWidget.h"

Q_DECLARE_METATYPE(vrcm::RunResult)

using vrcm::MainWindow;
using vrcm::Vector3d;

namespace {

constexpr int kTimeoutMs = 120000;  // safety nets against hangs, nothing is timed

QToolBar* sessionToolbar(MainWindow& w) { return w.findChild<QToolBar*>("SessionToolbar"); }

// The views agree with the session's cursor: needle, plots, search path, status bar.
void expectViewsAtCursor(MainWindow& w) {
    const vrcm::SessionReviewLogic& review = w.logic().review();
    ASSERT_TRUE(review.active());
    const int frame = review.player().frame();
    const std::optional<vrcm::PlayerNeedle> n = review.needle();
    ASSERT_TRUE(n.has_value());
    EXPECT_LT((w.view()->scene().needleTipMm() - n->tipMm).norm(), 1e-6) << "frame " << frame;
    int samples = 0, pathPoints = 0;
    // What the live view drew up to this frame, recounted through a fresh progress.
    vrcm::RunProgress p;
    p.begin(review.progress().plan(), review.progress().parameters());
    const Eigen::Vector2d start = review.player().startAnglesDeg();
    p.setStart(start.x(), start.y());
    for (int k = 0; k <= frame; ++k) {
        const vrcm::ProgressUpdate u =
            p.apply(review.player().log().steps[static_cast<std::size_t>(k)].step);
        if (u.sample && !std::isnan(u.sample->heuristic)) ++samples;
        pathPoints += (u.pathStartDeg ? 1 : 0) + (u.pathPointDeg ? 1 : 0);
    }
    EXPECT_EQ(w.plots()->pointCount(vrcm::PlotsWidget::Heuristic), samples) << "frame " << frame;
    EXPECT_EQ(w.heatMap()->pathLength(), pathPoints) << "frame " << frame;
    EXPECT_EQ(w.simTimeText(), QString("t = %1 s").arg(review.player().timeS(), 0, 'f', 2));
    EXPECT_EQ(w.sessionPlayer()->positionText().toStdString(), review.positionText());
}

}  // namespace

TEST(SessionReviewGui, OpenSessionScrubsTheViewsAndCloseBringsTheStationBack) {
    MainWindow w;
    w.resize(1280, 900);
    w.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&w));
    w.activateWindow();
    ASSERT_TRUE(QTest::qWaitForWindowActive(&w));
    w.setScenario(vrcm::loadScenario("default"));
    auto* speed = w.findChild<QComboBox*>("speedCombo");
    speed->setCurrentIndex(speed->count() - 1);  // as fast as possible
    w.workflowPanel()->setConfirmInsertion(false);
    ASSERT_TRUE(w.logic().calibration().setIdealSelected(true).ok());
    qRegisterMetaType<vrcm::RunResult>();
    QToolBar* bar = sessionToolbar(w);
    ASSERT_NE(bar, nullptr);
    EXPECT_FALSE(bar->isVisible()) << "no session: no player";

    QSignalSpy finished(&w, &MainWindow::runFinished);
    ASSERT_EQ(w.startRun(), "");
    const std::string path = w.logic().run().sessionLogPath();
    ASSERT_TRUE(QTest::qWaitFor([&] { return finished.count() == 1; }, kTimeoutMs));
    QTest::qWait(100);
    const int livePoints = w.plots()->pointCount(vrcm::PlotsWidget::Heuristic);
    const int livePath = w.heatMap()->pathLength();
    ASSERT_GT(livePoints, 3);

    // A file that is not a session log: one clear error, nothing opened.
    QTemporaryDir dir;
    const QString junk = dir.filePath("junk.jsonl");
    std::ofstream(junk.toStdString()) << "not json\n";
    const QString why = w.openSession(junk);
    EXPECT_TRUE(why.contains("junk.jsonl")) << why.toStdString();
    EXPECT_FALSE(w.logic().review().active());
    EXPECT_FALSE(bar->isVisible());
    EXPECT_TRUE(w.statusBar()->currentMessage().startsWith("Session not opened: "))
        << w.statusBar()->currentMessage().toStdString();

    // Results > Review: the selected run's session log.
    QTableWidget* table = w.resultsPanel()->table();
    auto* review = w.resultsPanel()->findChild<QPushButton*>("reviewRun");
    ASSERT_NE(review, nullptr);
    EXPECT_FALSE(review->isEnabled()) << "no run selected";
    table->selectRow(0);
    ASSERT_TRUE(review->isEnabled());
    QTest::mouseClick(review, Qt::LeftButton);
    ASSERT_TRUE(w.logic().review().active());
    EXPECT_EQ(w.logic().review().path(), path);
    vrcm::SessionPlayerBar* player = w.sessionPlayer();
    EXPECT_TRUE(bar->isVisible());
    EXPECT_EQ(w.plots()->pointCount(vrcm::PlotsWidget::Heuristic), 0)
        << "the cursor starts at the session's start";
    EXPECT_EQ(w.controllerStateText(), "Session: paused");
    EXPECT_FALSE(player->stepBackButton()->isEnabled());

    // The slider: halfway through the run's device time.
    QSlider* slider = player->slider();
    slider->setValue(slider->maximum() / 2);
    QTest::qWait(100);  // display ticks: the live needle must not be drawn over the session's
    const int mid = w.logic().review().player().frame();
    EXPECT_GT(mid, 0);
    EXPECT_LT(mid, w.logic().review().player().frames() - 1);
    expectViewsAtCursor(w);
    EXPECT_LT(w.plots()->pointCount(vrcm::PlotsWidget::Heuristic), livePoints);

    // Step forward and back with the buttons.
    QTest::mouseClick(player->stepForwardButton(), Qt::LeftButton);
    EXPECT_EQ(w.logic().review().player().frame(), mid + 1);
    expectViewsAtCursor(w);
    QTest::mouseClick(player->stepBackButton(), Qt::LeftButton);
    QTest::mouseClick(player->stepBackButton(), Qt::LeftButton);
    EXPECT_EQ(w.logic().review().player().frame(), mid - 1);
    expectViewsAtCursor(w);

    // Play at 10x to the end: the views end as the live run ended.
    player->speedCombo()->setCurrentIndex(player->speedCombo()->count() - 1);
    QTest::mouseClick(player->playButton(), Qt::LeftButton);
    EXPECT_TRUE(w.logic().review().playing());
    EXPECT_EQ(w.controllerStateText(), "Session: playing");
    ASSERT_TRUE(QTest::qWaitFor([&] { return !w.logic().review().playing(); }, kTimeoutMs));
    EXPECT_EQ(w.logic().review().player().frame(), w.logic().review().player().frames() - 1);
    expectViewsAtCursor(w);
    EXPECT_EQ(w.plots()->pointCount(vrcm::PlotsWidget::Heuristic), livePoints);
    EXPECT_EQ(w.heatMap()->pathLength(), livePath);
    EXPECT_EQ(slider->value(), slider->maximum());

    // E-STOP works while a session is open.
    QTest::keyClick(&w, Qt::Key_F12);
    EXPECT_TRUE(w.estopButton()->latched());

    // Close: the player goes, the live station comes back (its needle, no run drawing).
    QTest::mouseClick(player->closeButton(), Qt::LeftButton);
    EXPECT_FALSE(w.logic().review().active());
    EXPECT_FALSE(bar->isVisible());
    EXPECT_EQ(w.plots()->pointCount(vrcm::PlotsWidget::Heuristic), 0);
    EXPECT_EQ(w.simTimeText(), "t = -");
    ASSERT_TRUE(QTest::qWaitFor(
        [&] {
            const std::optional<vrcm::NeedleDrawing> live = w.logic().needle();
            return live && (w.view()->scene().needleTipMm() - live->tipMm).norm() < 1e-6;
        },
        5000))
        << "the live needle is drawn again";
}
