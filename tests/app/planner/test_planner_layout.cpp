// The planner on a small screen (issue 16 defect 12): at 1280x720 every module panel's controls
// can be brought into view in the panel's own scroll area, whole and inside the window; the
// parameter list has no scroll area of its own and prints its numbers without padding zeros.
#include <gtest/gtest.h>

#include <QAbstractButton>
#include <QAbstractItemView>
#include <QAbstractSpinBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QRegularExpression>
#include <QScrollArea>
#include <QScrollBar>
#include <QStatusBar>
#include <QTest>
#include <QToolBox>

#include "app/planner/MainWindow.h"
#include "devices/files/ScenarioFile.h"
#include "widgets/panels/WorkflowPanel.h"

using vrcm::MainWindow;

namespace {

QScrollArea* enclosingScrollArea(QWidget* w) {
    for (QWidget* p = w->parentWidget(); p; p = p->parentWidget())
        if (auto* s = qobject_cast<QScrollArea*>(p)) return s;
    return nullptr;
}

bool isControl(QWidget* c) {
    return qobject_cast<QAbstractButton*>(c) || qobject_cast<QComboBox*>(c) ||
           qobject_cast<QLineEdit*>(c) || qobject_cast<QAbstractSpinBox*>(c) ||
           qobject_cast<QAbstractItemView*>(c) ||
           (qobject_cast<QLabel*>(c) && !qobject_cast<QLabel*>(c)->text().isEmpty());
}

std::string nameOf(QWidget* c) {
    QString n = c->objectName();
    if (auto* b = qobject_cast<QAbstractButton*>(c)) n += " '" + b->text() + "'";
    if (auto* l = qobject_cast<QLabel*>(c)) n += " '" + l->text().left(40) + "'";
    return (QString(c->metaObject()->className()) + " " + n).toStdString();
}

struct Window {
    MainWindow w;
    explicit Window(QSize size) {
        w.resize(size);
        w.show();
        EXPECT_TRUE(QTest::qWaitForWindowExposed(&w));
        w.setScenario(vrcm::loadScenario("default"));
        QTest::qWait(50);
    }
};

}  // namespace

// Issue 16 defect 12: at 1280x720 (and at the 1216x662 the window takes on such a screen) the
// module panel kept about 150 px, cut Set plan off, and the parameter list sat in a nested
// scroll area with about two rows visible.
TEST(PlannerLayout, EveryModulePanelControlIsVisibleAt1280x720) {
    for (const QSize size : {QSize(1280, 720), QSize(1216, 662)}) {
        SCOPED_TRACE(QString("window %1x%2").arg(size.width()).arg(size.height()).toStdString());
        Window win(size);
        MainWindow& w = win.w;
        // The window fits the screen: no part of it (the status bar, a dock) asks for more.
        EXPECT_EQ(w.size(), size) << "window " << w.width() << "x" << w.height()
                                  << ", status bar needs "
                                  << w.statusBar()->minimumSizeHint().width() << " px, the window "
                                  << w.minimumSizeHint().width() << "x"
                                  << w.minimumSizeHint().height();
        w.workflowPanel()->setParametersShown(true);  // the longest panel, all its rows
        auto* modules = w.findChild<QToolBox*>("modules");
        ASSERT_NE(modules, nullptr);
        ASSERT_EQ(modules->count(), 5);
        for (int i = 0; i < modules->count(); ++i) {
            SCOPED_TRACE(modules->itemText(i).toStdString());
            modules->setCurrentIndex(i);
            QTest::qWait(30);
            QWidget* panel = modules->widget(i);
            // The panel scrolls in the tool box's own scroll area, and in no other.
            QScrollArea* scroll = enclosingScrollArea(panel);
            ASSERT_NE(scroll, nullptr);
            EXPECT_TRUE(panel->findChildren<QScrollArea*>().isEmpty()) << "a nested scroll area";
            QWidget* viewport = scroll->viewport();
            // Room for a panel, not a slit: the sections take the height beside the view.
            EXPECT_GE(viewport->height(), 300);
            // No sideways scrolling: every control fits the panel's width.
            EXPECT_EQ(scroll->horizontalScrollBar()->maximum(), 0)
                << "panel " << panel->minimumSizeHint().width() << " px wide in a "
                << viewport->width() << " px viewport";
            int checked = 0;
            for (QWidget* c : panel->findChildren<QWidget*>()) {
                if (!isControl(c) || !c->isVisibleTo(panel)) continue;
                scroll->ensureWidgetVisible(c, 0, 0);
                QApplication::processEvents();
                const QRect inViewport(c->mapTo(viewport, QPoint(0, 0)), c->size());
                const QRect inWindow(c->mapTo(&w, QPoint(0, 0)), c->size());
                EXPECT_TRUE(c->isVisible()) << nameOf(c);
                EXPECT_GT(c->width(), 0) << nameOf(c);
                EXPECT_GT(c->height(), 0) << nameOf(c);
                EXPECT_TRUE(viewport->rect().contains(inViewport))
                    << nameOf(c) << " clipped: at " << inViewport.x() << "," << inViewport.y()
                    << " " << inViewport.width() << "x" << inViewport.height() << " in a "
                    << viewport->width() << "x" << viewport->height() << " viewport";
                EXPECT_TRUE(w.rect().contains(inWindow)) << nameOf(c) << " outside the window";
                // Not squeezed below what its text needs.
                if (qobject_cast<QAbstractButton*>(c) || qobject_cast<QComboBox*>(c) ||
                    qobject_cast<QAbstractSpinBox*>(c)) {
                    EXPECT_GE(c->width(), c->minimumSizeHint().width()) << nameOf(c) << " squeezed";
                }
                ++checked;
            }
            EXPECT_GT(checked, 3);
            // The whole panel as an image, to look at (build/test-layout-<section>.png).
            if (size == QSize(1216, 662))
                panel->grab().save(QString(VRCM_BINARY_DIR) + "/test-layout-" +
                                   modules->itemText(i) + ".png");
            scroll->verticalScrollBar()->setValue(0);
        }

        // What matters most is in sight without scrolling: Set plan and the pick buttons, and
        // Run / Pause / Stop.
        const auto inSightUnscrolled = [&](const char* section, const char* name) {
            w.showModule(section);
            QTest::qWait(30);
            auto* b = w.findChild<QPushButton*>(name);
            ASSERT_NE(b, nullptr) << name;
            QScrollArea* scroll = enclosingScrollArea(b);
            ASSERT_NE(scroll, nullptr);
            scroll->verticalScrollBar()->setValue(0);
            QApplication::processEvents();
            const QRect r(b->mapTo(scroll->viewport(), QPoint(0, 0)), b->size());
            EXPECT_TRUE(scroll->viewport()->rect().contains(r)) << name << " needs scrolling";
        };
        inSightUnscrolled("Planning", "setPlan");
        inSightUnscrolled("Planning", "pickTarget");
        inSightUnscrolled("Workflow", "runButton");
        inSightUnscrolled("Workflow", "stopButton");
    }
}

// Issue 16 defect 12: "0.05000000 deg" in the parameter list.
TEST(PlannerLayout, ParameterValuesHaveNoPaddingZeros) {
    Window win(QSize(1280, 720));
    vrcm::WorkflowPanel* p = win.w.workflowPanel();
    QDoubleSpinBox* fine = p->parameterEditor("sensing.fineStdErrDeg");
    ASSERT_NE(fine, nullptr);
    EXPECT_EQ(fine->text(), "0.05 deg");
    EXPECT_EQ(p->parameterEditor("sensing.samples")->text(), "8");
    // A typed value with more digits keeps them.
    ASSERT_TRUE(p->setParameterValue("sensing.fineStdErrDeg", 0.0125));
    EXPECT_EQ(fine->text(), "0.0125 deg");
    const QRegularExpression padded("\\.\\d*0( |$)");
    for (const QString& key : p->parameterValues().keys()) {
        const QString text = p->parameterEditor(key)->text();
        EXPECT_FALSE(padded.match(text).hasMatch())
            << key.toStdString() << ": " << text.toStdString();
        const QString tip = p->parameterEditor(key)->toolTip();
        EXPECT_FALSE(QRegularExpression("\\.\\d*0(\\D|$)").match(tip).hasMatch())
            << tip.toStdString();
    }
}
