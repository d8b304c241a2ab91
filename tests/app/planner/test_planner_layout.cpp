// The planner on a small screen and the window's small things a user sees first (issue 16
// defects 12 and 13): at 1280x720 every module panel's controls can be brought into view in the
// panel's own scroll area, whole and inside the window; the parameter list has no scroll area of
// its own and prints its numbers without padding zeros; Pause and Stop are enabled only while
// there is something to pause or stop; the status bar keeps its message apart from the
// controller state; About names the version; the devices' dots are grey when disconnected and
// red, naming both devices, when both fail to connect.
#include <gtest/gtest.h>

#include <QAbstractButton>
#include <QAbstractItemView>
#include <QAbstractSpinBox>
#include <QAction>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QRegularExpression>
#include <QScrollArea>
#include <QScrollBar>
#include <QSignalSpy>
#include <QSizeGrip>
#include <QStatusBar>
#include <QTest>
#include <QToolBox>

#include <array>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include "app/Version.h"
#include "app/planner/MainWindow.h"
#include "app/planner/logic/DeviceHub.h"
#include "app/planner/logic/RunController.h"
#include "devices/files/ScenarioFile.h"
#include "widgets/common/LogWidget.h"
#include "widgets/common/StatusIndicator.h"
#include "widgets/panels/CalibrationPanel.h"
#include "widgets/panels/DevicesPanel.h"
#include "widgets/panels/WorkflowPanel.h"

Q_DECLARE_METATYPE(vrcm::RunResult)

using vrcm::MainWindow;

namespace {

constexpr int kTimeoutMs = 120000;  // safety net only

// Two distinct ports on 127.0.0.1 that nobody listens on: bound by the system's choice (both at
// once, so they differ), then freed.
std::array<quint16, 2> freePorts() {
    std::array<quint16, 2> ports{};
    int fds[2] = {-1, -1};
    for (int i = 0; i < 2; ++i) {
        fds[i] = ::socket(AF_INET, SOCK_STREAM, 0);
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        socklen_t n = sizeof a;
        if (fds[i] >= 0 && ::bind(fds[i], reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
            ::getsockname(fds[i], reinterpret_cast<sockaddr*>(&a), &n) == 0)
            ports[std::size_t(i)] = ntohs(a.sin_port);
    }
    for (int fd : fds)
        if (fd >= 0) ::close(fd);
    return ports;
}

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
        ASSERT_EQ(modules->count(),
                  7);  // Devices, Planning, Image, Calibration, Workflow, Results, Data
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
                // The whole control (ensureWidgetVisible() brings only an item view's current
                // item into view: a tree with a selection was checked by that row alone).
                const QPoint at = c->mapTo(scroll->widget(), QPoint(0, 0));
                scroll->ensureVisible(at.x() + c->width(), at.y() + c->height(), 0, 0);
                scroll->ensureVisible(at.x(), at.y(), 0, 0);  // the top first, if it is taller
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

// Issue 16 defect 13: Pause and Stop looked enabled with nothing to pause or stop.
TEST(PlannerLayout, PauseAndStopOnlyWhileSomethingRuns) {
    Window win(QSize(1280, 720));
    MainWindow& w = win.w;
    qRegisterMetaType<vrcm::RunResult>();
    QSignalSpy finished(&w, &MainWindow::runFinished);
    auto* pause = w.findChild<QAction*>("pauseAction");
    auto* stop = w.findChild<QAction*>("stopAction");
    ASSERT_NE(pause, nullptr);
    ASSERT_NE(stop, nullptr);
    EXPECT_FALSE(pause->isEnabled());
    EXPECT_FALSE(stop->isEnabled());
    EXPECT_FALSE(w.workflowPanel()->pauseButton()->isEnabled());
    EXPECT_FALSE(w.workflowPanel()->stopButton()->isEnabled());

    w.findChild<QComboBox*>("speedCombo")->setCurrentIndex(0);  // real time: the run lasts
    w.calibrationPanel()->setIdealSelected(true);
    ASSERT_EQ(w.startRun(), "");
    EXPECT_TRUE(pause->isEnabled());
    EXPECT_TRUE(stop->isEnabled());
    pause->trigger();
    ASSERT_TRUE(QTest::qWaitFor([&] { return w.controller().paused(); }, kTimeoutMs));
    EXPECT_TRUE(pause->text().contains("Resume")) << pause->text().toStdString();
    EXPECT_TRUE(stop->isEnabled());
    stop->trigger();
    ASSERT_TRUE(QTest::qWaitFor([&] { return finished.count() == 1; }, kTimeoutMs));
    EXPECT_FALSE(pause->isEnabled());
    EXPECT_FALSE(stop->isEnabled());
    EXPECT_TRUE(pause->text().contains("Pause")) << pause->text().toStdString();
}

// Issue 16 defect 13: the status bar's message ran into the controller state ("...okIdle").
// Qt clips the message 2 px before the first permanent widget; the state's text must start
// clearly after that, behind a rule.
TEST(PlannerLayout, StatusMessageKeptApartFromTheState) {
    Window win(QSize(1216, 662));
    MainWindow& w = win.w;
    QStatusBar* bar = w.statusBar();
    bar->showMessage(QString("A long message that fills the status bar ").repeated(6));
    QApplication::processEvents();
    auto* state = w.findChild<QLabel*>("controllerState");
    ASSERT_NE(state, nullptr);
    int firstPermanentX = bar->width();
    for (QWidget* c : bar->findChildren<QWidget*>(QString(), Qt::FindDirectChildrenOnly))
        if (c->isVisible() && !qobject_cast<QSizeGrip*>(c) && c->x() >= state->x() - 40)
            firstPermanentX = std::min(firstPermanentX, c->x());
    const int messageEnds = firstPermanentX - 2;
    const int stateTextStarts = state->mapTo(bar, state->contentsRect().topLeft()).x();
    EXPECT_GE(stateTextStarts - messageEnds, 8)
        << "message clipped at " << messageEnds << ", state text at " << stateTextStarts;
    bool ruled = false;
    for (auto* f : bar->findChildren<QFrame*>("statusSeparator"))
        ruled =
            ruled || (f->isVisible() && f->frameShape() == QFrame::VLine && f->x() < state->x());
    EXPECT_TRUE(ruled) << "no rule between the message and the state";
}

// Issue 16 defect 13: About had no version.
TEST(PlannerLayout, AboutNamesTheVersion) {
    Window win(QSize(1280, 720));
    MainWindow& w = win.w;
    auto* about = w.findChild<QAction*>("aboutAction");
    ASSERT_NE(about, nullptr);
    about->trigger();
    QWidget* box = nullptr;
    ASSERT_TRUE(QTest::qWaitFor(
        [&] {
            box = w.findChild<QWidget*>("about");
            return box && box->isVisible();
        },
        kTimeoutMs));
    bool named = false;
    for (QLabel* l : box->findChildren<QLabel*>())
        named = named || l->text().contains(QString("vrcm planner ") + VRCM_VERSION);
    EXPECT_TRUE(named) << "no 'vrcm planner " << VRCM_VERSION << "' in About";
    EXPECT_STRNE(VRCM_VERSION, "");
    box->close();
}

// Issue 16 defect 13: the disconnected dot (grey, as docs/gui.md now says: nothing is wrong) and
// a failed connection (red); when both devices fail, the robot's error is not dropped.
TEST(PlannerLayout, DeviceDotsAndBothConnectionErrors) {
    Window win(QSize(1280, 720));
    MainWindow& w = win.w;
    vrcm::DevicesPanel* panel = w.devicesPanel();
    const auto grey = vrcm::StatusIndicator::colourFor(vrcm::StatusIndicator::Level::Off);
    EXPECT_EQ(grey.red(), grey.green());  // grey
    EXPECT_EQ(grey.green(), grey.blue());

    w.showModule("Devices");
    QTest::mouseClick(w.findChild<QPushButton*>("disconnectDevices"), Qt::LeftButton);
    ASSERT_FALSE(w.devices().connected());
    EXPECT_EQ(panel->trackerIndicator()->level(), vrcm::StatusIndicator::Level::Off);
    EXPECT_EQ(panel->robotIndicator()->level(), vrcm::StatusIndicator::Level::Off);
    EXPECT_EQ(w.trackerStatus()->level(), vrcm::StatusIndicator::Level::Off);
    EXPECT_EQ(w.trackerStatus()->text(), "Tracker: not connected");

    // Two ports on 127.0.0.1 that nobody listens on (taken, then freed).
    const std::array<quint16, 2> ports = freePorts();
    ASSERT_NE(ports[0], 0);
    ASSERT_NE(ports[1], 0);
    const QString trackerUrl = QString("igtl://127.0.0.1:%1/NeedleToTracker").arg(ports[0]);
    const QString robotUrl = QString("igtl://127.0.0.1:%1").arg(ports[1]);
    panel->setUrls(trackerUrl, robotUrl);
    QSignalSpy failed(&w, &MainWindow::devicesConnected);
    QTest::mouseClick(w.findChild<QPushButton*>("connectDevices"), Qt::LeftButton);
    ASSERT_TRUE(QTest::qWaitFor([&] { return failed.count() > 0; }, kTimeoutMs));
    ASSERT_FALSE(failed.first().at(0).toBool());
    const QString why = failed.first().at(1).toString();
    EXPECT_TRUE(why.contains("robot " + robotUrl)) << why.toStdString();
    EXPECT_TRUE(why.contains("tracker " + trackerUrl)) << why.toStdString();
    EXPECT_TRUE(w.statusBar()->currentMessage().contains("robot " + robotUrl))
        << w.statusBar()->currentMessage().toStdString();
    EXPECT_TRUE(w.statusBar()->currentMessage().contains("tracker " + trackerUrl));
    EXPECT_EQ(panel->trackerIndicator()->level(), vrcm::StatusIndicator::Level::Error);
    EXPECT_EQ(panel->robotIndicator()->level(), vrcm::StatusIndicator::Level::Error);
    EXPECT_TRUE(panel->robotIndicator()->toolTip().contains(robotUrl));
    EXPECT_EQ(w.trackerStatus()->level(), vrcm::StatusIndicator::Level::Error);
    EXPECT_EQ(w.trackerStatus()->text(), "Tracker: connection failed");
}
