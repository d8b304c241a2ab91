#pragma once
// Shared by the planner's GUI tests (tests/app/planner): typing into the Planning panel as a
// user does (focus, select all, erase, type, Enter).
#include <gtest/gtest.h>

#include <QLineEdit>
#include <QString>
#include <QTest>

#include "app/planner/MainWindow.h"
#include "widgets/panels/PlanningPanel.h"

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

}  // namespace vrcm::testing
