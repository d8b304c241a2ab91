#pragma once
// Shared by the planner's GUI tests (tests/app/planner): typing into the Planning panel as a
// user does (focus, select all, erase, type, Enter).
#include <gtest/gtest.h>

#include <QFile>
#include <QLineEdit>
#include <QString>
#include <QTest>

#include "app/planner/MainWindow.h"
#include "app/planner/logic/CalibrationLogic.h"
#include "app/planner/logic/PlannerLogic.h"
#include "app/planner/logic/RunLogic.h"
#include "widgets/panels/PlanningPanel.h"
#include "widgets/panels/WorkflowPanel.h"

namespace vrcm::testing {

inline void typeInto(QLineEdit* f, const QString& text) {
    ASSERT_NE(f, nullptr);
    f->setFocus();
    f->selectAll();
    QTest::keyClick(f, Qt::Key_Backspace);
    QTest::keyClicks(f, text);
}

// Types a plan into the six fields and presses Enter.
inline void typePlan(MainWindow& w, const Vector3d& e, const Vector3d& t) {
    PlanningPanel* p = w.planningPanel();
    for (int a = 0; a < 3; ++a) {
        typeInto(p->field(0, a), QString::number(e[a], 'f', 2));
        typeInto(p->field(1, a), QString::number(t[a], 'f', 2));
    }
    QTest::keyClick(p->field(1, 2), Qt::Key_Return);
}

// A run to its end with the ideal calibrations and no insertion question; then `settleMs` of
// display frames. Fails the test (fatally) when the run is refused or never ends.
inline void runToEndIdeal(MainWindow& w, int settleMs = 100, int timeoutMs = 120000) {
    ASSERT_TRUE(w.logic().calibration().setIdealSelected(true).ok());
    w.workflowPanel()->setConfirmInsertion(false);
    int finished = 0;
    const QMetaObject::Connection c = QObject::connect(
        &w, &MainWindow::runFinished, [&finished](const vrcm::RunResult&) { ++finished; });
    const QString why = w.startRun();
    if (!why.isEmpty()) QObject::disconnect(c);
    ASSERT_EQ(why, "");
    const bool ended = QTest::qWaitFor([&] { return finished == 1; }, timeoutMs);
    QObject::disconnect(c);
    ASSERT_TRUE(ended);
    ASSERT_TRUE(QTest::qWaitFor([&] { return !w.logic().run().running(); }, timeoutMs));
    QTest::qWait(settleMs);
}

// vrcm-sim-server's --port-file ("tracker=PORT" and "robot=PORT" lines): true once both were
// read into trackerPort and robotPort (the file appears when the server listens).
inline bool readServedPorts(const QString& portFile, QString& trackerPort, QString& robotPort) {
    QFile f(portFile);
    if (!f.open(QIODevice::ReadOnly)) return false;
    for (const QString& line : QString::fromUtf8(f.readAll()).split('\n')) {
        if (line.startsWith("tracker=")) trackerPort = line.mid(8).trimmed();
        if (line.startsWith("robot=")) robotPort = line.mid(6).trimmed();
    }
    return !trackerPort.isEmpty() && !robotPort.isEmpty();
}

}  // namespace vrcm::testing
