// E-STOP latency, a figure for the README (never asserted: tests check the counts, not times).
// The planner's main window runs a Hybrid workflow at real time on the simulated robot, in
// process ("sim") and over the network through vrcm-sim-server ("network", loopback, realtime
// pace). During each run a modal dialog (Save plan's file dialog) is opened and its own
// E-STOP clicked after a seeded random number of motions and a random delay, so the press
// falls at any phase of a motion. Per press it records:
// - whether a motion was under way at the press, and how many motions the robot carried out
//   (completed, or stopped part way) after it: 0, or 1 if that was the one under way; a motion
//   begun after the press must never be carried out (the calls the stopped robot refused are
//   counted apart),
// - the time from the press to the robot's STOP: until Robot::stop() has returned in the
//   press's own handler (in process the robot is then stopped; over the network STOP has been
//   sent), and over the network also until the robot server's STATE report of the stop
//   reaches the planner (a round trip, so an upper bound of the press to the STOP at the
//   robot), seen by a watcher thread. The machine's load is in these times (the GUI thread
//   and the watcher wait for a core like any thread).
// Usage (needs an X display, as the planner does):
//   xvfb-run -a -s '-screen 0 1280x1024x24' build/bench/estop_latency [--presses N] [--seed S]
//                                                                    [--only sim|network]
//                                                                    [--screenshot PNG]
// --screenshot: the main window's part of the screen at the first in-process press (the
// dialog over the window), written before the press.
#include <QAction>
#include <QApplication>
#include <QComboBox>
#include <QDir>
#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QLineEdit>
#include <QProcess>
#include <QPushButton>
#include <QScreen>
#include <QSettings>
#include <QSignalSpy>
#include <QSurfaceFormat>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>
#include <QVTKOpenGLNativeWidget.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "app/planner/MainWindow.h"
#include "app/planner/logic/DeviceHub.h"
#include "app/planner/logic/PlannerLogic.h"
#include "app/planner/logic/RunLogic.h"
#include "control/core/Text.h"
#include "devices/DeviceSet.h"
#include "devices/files/CalibrationFile.h"
#include "devices/files/ScenarioFile.h"
#include "devices/igtl/IgtlRobot.h"
#include "devices/sim/SimulatedWorld.h"
#include "widgets/common/EStopButton.h"
#include "widgets/common/EStopDialog.h"
#include "widgets/panels/WorkflowPanel.h"
#include "widgets/plots/PlotsWidget.h"

Q_DECLARE_METATYPE(vrcm::RunResult)

namespace {

using Clock = std::chrono::steady_clock;
constexpr int kTimeoutMs = 60000;

struct Press {
    bool measured = false;
    bool underWay = false;         // a motion was under way at the press
    long long carriedOutAfter = 0;  // motions the robot carried out (even part way) after it
    long long refusedAfter = 0;     // motion calls after it, refused by the stopped robot
    double stopUs = 0.0;    // press -> Robot::stop() done (in process: stopped; network: STOP sent)
    double reportUs = 0.0;  // press -> the robot reports it stopped (network: its STATE report)
    std::string status;
};

QWidget* visibleTopLevel(const char* name) {
    for (QWidget* w : QApplication::topLevelWidgets())
        if (w->isVisible() && w->objectName() == name) return w;
    return nullptr;
}

// One run with the E-STOP pressed in the file dialog; `stopped` says whether the robot's STOP
// has happened (see the header).
Press pressOnce(vrcm::MainWindow& w, std::mt19937_64& rng, const std::function<bool()>& stopped,
                const QString& screenshot) {
    Press p;
    QSignalSpy finished(&w, &vrcm::MainWindow::runFinished);
    vrcm::GuardedRobot* robot = w.devices().robot();
    if (!robot || !w.startRun().isEmpty()) return p;
    const long long motions = std::uniform_int_distribution<long long>(1, 6)(rng);
    const int delayMs = std::uniform_int_distribution<int>(0, 60)(rng);
    if (!QTest::qWaitFor([&] { return robot->motionsCompleted() >= motions || finished.count() > 0; }, kTimeoutMs) ||
        finished.count() > 0)
        return p;
    bool done = false;
    QTimer poll;
    poll.setInterval(10);
    QObject::connect(&poll, &QTimer::timeout, [&] {
        auto* dialog = qobject_cast<vrcm::EStopDialog*>(visibleTopLevel("saveFileDialog"));
        if (!dialog || done) return;
        done = true;
        QTest::qWait(delayMs);
        if (!screenshot.isEmpty()) {
            // The whole screen (dialog and window), as the operator sees it at the press.
            w.plots()->flush();
            const QRect r = w.frameGeometry();
            QScreen* screen = QGuiApplication::primaryScreen();
            if (!screen || !screen->grabWindow(0, r.x(), r.y(), r.width(), r.height()).save(screenshot))
                std::fprintf(stderr, "estop_latency: could not write %s\n", screenshot.toLocal8Bit().constData());
        }
        // A watcher thread sees the STOP the moment it happens, whatever the GUI thread does
        // after the press (the release, the events the click processes).
        std::atomic<bool> go{false};
        Clock::time_point t0, t1;
        std::thread watcher([&] {
            while (!go.load()) std::this_thread::yield();
            const Clock::time_point limit = t0 + std::chrono::seconds(5);
            while (!stopped() && Clock::now() < limit) std::this_thread::yield();
            t1 = Clock::now();
        });
        t0 = Clock::now();
        go = true;
        QTest::mouseClick(dialog->estopButton(), Qt::LeftButton);
        watcher.join();
        if (QTest::qWaitFor([&] { return finished.count() == 1; }, kTimeoutMs)) {
            const vrcm::RunLogic::EstopCounts& at = w.logic().run().countsAtEmergencyStop();
            const std::optional<Clock::time_point> stopAt = robot->firstStopTime();
            p.measured = stopped() && at.started >= 0 && stopAt && *stopAt >= t0;
            if (stopAt) p.stopUs = std::chrono::duration<double, std::micro>(*stopAt - t0).count();
            p.reportUs = std::chrono::duration<double, std::micro>(t1 - t0).count();
            p.underWay = at.underWay() > 0;
            p.carriedOutAfter = robot->motionsCarriedOut() - at.carriedOut;
            p.refusedAfter = (robot->motionsEnded() - at.ended) - p.carriedOutAfter;
            p.status = vrcm::toString(finished.first().at(0).value<vrcm::RunResult>().status);
        }
        dialog->reject();
    });
    poll.start();
    w.findChild<QAction*>("savePlanAction")->trigger();  // modal: returns when the dialog closed
    (void)QTest::qWaitFor([&] { return !w.running(); }, kTimeoutMs);
    return p;
}

std::string quantiles(std::vector<double> us) {
    std::sort(us.begin(), us.end());
    const auto q = [&](double f) { return us.empty() ? 0.0 : us[std::size_t(f * double(us.size() - 1) + 0.5)]; };
    char line[64];
    std::snprintf(line, sizeof line, "%8s %8s %8s", vrcm::fixed(q(0.5) / 1000.0, 3).c_str(),
                  vrcm::fixed(q(0.9) / 1000.0, 3).c_str(), vrcm::fixed(us.empty() ? 0.0 : us.back() / 1000.0, 3).c_str());
    return line;
}

void report(const char* mode, const std::vector<Press>& presses, bool network) {
    std::vector<double> stopUs, reportUs;
    long long underWay = 0, after[3] = {0, 0, 0}, beyond = 0, refused = 0, failed = 0;
    for (const Press& p : presses) {
        if (!p.measured || p.status != "estop") {
            ++failed;
            continue;
        }
        stopUs.push_back(p.stopUs);
        reportUs.push_back(p.reportUs);
        underWay += p.underWay;
        ++after[std::min<long long>(p.carriedOutAfter, 2)];
        beyond = std::max(beyond, p.carriedOutAfter - (p.underWay ? 1 : 0));
        refused += p.refusedAfter;
    }
    std::printf("%-8s %7zu %6lld %9lld %7lld %7lld %7lld %9lld %13lld  %s  %s\n", mode, presses.size(), failed, underWay,
                after[0], after[1], after[2], beyond, refused, quantiles(stopUs).c_str(),
                network ? quantiles(reportUs).c_str() : "       -        -        -");
}

}  // namespace

int main(int argc, char** argv) {
    int presses = 20;
    unsigned long long seed = 1;
    std::string only;
    QString screenshot;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--presses" && i + 1 < argc) presses = std::max(1, std::atoi(argv[++i]));
        else if (a == "--seed" && i + 1 < argc) seed = std::strtoull(argv[++i], nullptr, 10);
        else if (a == "--only" && i + 1 < argc) only = argv[++i];
        else if (a == "--screenshot" && i + 1 < argc) screenshot = QFileInfo(QString::fromLocal8Bit(argv[++i])).absoluteFilePath();
        else {
            std::fprintf(stderr, "usage: estop_latency [--presses N] [--seed S] [--only sim|network] [--screenshot PNG]\n");
            return 2;
        }
    }
    QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
    QApplication app(argc, argv);
    QApplication::setOrganizationName("vrcm-bench");
    QApplication::setApplicationName("vrcm-estop-latency");
    QSettings().clear();
    qRegisterMetaType<vrcm::RunResult>();

    QTemporaryDir dir;
    const vrcm::Scenario scenario = vrcm::loadScenario("table1-set3");
    const vrcm::CalibrationFile truth =
        vrcm::CalibrationFile::of(vrcm::idealCalibrations(vrcm::SimulatedWorld(scenario)));
    const QString calPath = dir.filePath("calibration.json");
    QDir::setCurrent(dir.path());  // where the file dialogs open
    if (!dir.isValid() || !vrcm::saveCalibrationFile(calPath.toStdString(), truth).ok()) {
        std::fprintf(stderr, "estop_latency: cannot write a calibration file\n");
        return 2;
    }

    std::printf("E-STOP pressed in a modal dialog during a Hybrid run at real time (table1-set3), seed %llu\n", seed);
    // under_way: presses that came during a motion; after_N: presses after which the robot
    // carried out N motions (1: the one under way; 2: two or more); new_after: most motions
    // begun and carried out after one press (must be 0); refused_after: motion calls the
    // stopped robot refused after the presses; stop: the time from the press to Robot::stop()
    // done (in process the robot is stopped then; over the network STOP has been sent);
    // report: to the robot server's report that it stopped (network only; a round trip).
    std::printf("%-8s %7s %6s %9s %7s %7s %7s %9s %13s  %8s %8s %8s  %8s %8s %8s\n", "mode", "presses", "failed",
                "under_way", "after_0", "after_1", "after_2", "new_after", "refused_after", "stop_p50", "stop_p90",
                "stop_max", "rep_p50", "rep_p90", "rep_max");
    std::printf("%-8s %7s %6s %9s %7s %7s %7s %9s %13s  %8s %8s %8s  %8s %8s %8s\n", "", "", "", "", "", "", "", "", "",
                "(ms)", "(ms)", "(ms)", "(ms)", "(ms)", "(ms)");
    int rc = 0;
    for (const char* mode : {"sim", "network"}) {
        if (!only.empty() && only != mode) continue;
        const bool network = std::strcmp(mode, "network") == 0;
        QProcess server;
        vrcm::MainWindow w;
        w.resize(1280, 900);
        w.show();
        (void)QTest::qWaitForWindowExposed(&w);
        w.setScenario(scenario);
        w.workflowPanel()->setWorkflow("hybrid");
        w.workflowPanel()->setStrategy("fixed");
        w.workflowPanel()->setConfirmInsertion(false);
        w.findChild<QComboBox*>("speedCombo")->setCurrentIndex(0);  // real time
        if (network) {
            const QString portFile = dir.filePath("ports");
            server.setProgram(QString(VRCM_BINARY_DIR) + "/app/vrcm-sim-server");
            server.setArguments({"--scenario", "table1-set3", "--tracker-port", "0", "--robot-port", "0", "--port-file",
                                 portFile, "--pace", "realtime", "--quiet"});
            server.start();
            QString trackerPort, robotPort;
            const bool up = server.waitForStarted(10000) && QTest::qWaitFor([&] {
                QFile f(portFile);
                if (!f.open(QIODevice::ReadOnly)) return false;
                for (const QString& line : QString::fromUtf8(f.readAll()).split('\n')) {
                    if (line.startsWith("tracker=")) trackerPort = line.mid(8).trimmed();
                    if (line.startsWith("robot=")) robotPort = line.mid(6).trimmed();
                }
                return !trackerPort.isEmpty() && !robotPort.isEmpty();
            }, kTimeoutMs);
            QSignalSpy connected(&w, &vrcm::MainWindow::devicesConnected);
            w.findChild<QLineEdit*>("trackerUrl")->setText("igtl://127.0.0.1:" + trackerPort);
            w.findChild<QLineEdit*>("robotUrl")->setText("igtl://127.0.0.1:" + robotPort);
            w.findChild<QPushButton*>("disconnectDevices")->click();
            w.findChild<QPushButton*>("connectDevices")->click();
            if (!up || !QTest::qWaitFor([&] { return connected.count() > 0; }, kTimeoutMs) ||
                !connected.last().at(0).toBool()) {
                std::fprintf(stderr, "estop_latency: cannot serve or connect the network devices\n");
                rc = 1;
                continue;
            }
        }
        if (!w.loadCalibration(calPath).isEmpty()) {
            std::fprintf(stderr, "estop_latency: calibration refused\n");
            return 1;
        }
        // The robot's STOP: in process, the robot no longer Enabled; over the network, the
        // robot server's STATE report that it is no longer Enabled.
        std::function<bool()> stopped = [&w] { return w.devices().robot()->state() != vrcm::DeviceState::Enabled; };
        if (network) {
            auto* client = dynamic_cast<vrcm::IgtlRobotClient*>(&w.devices().devices()->robot());
            if (!client) {
                std::fprintf(stderr, "estop_latency: the network robot is not an OpenIGTLink client\n");
                return 1;
            }
            stopped = [client] { return client->reportedState() != vrcm::DeviceState::Enabled; };
        }
        std::mt19937_64 rng(seed);
        std::vector<Press> results;
        for (int i = 0; i < presses; ++i)
            results.push_back(pressOnce(w, rng, stopped, i == 0 && !network ? screenshot : QString()));
        report(mode, results, network);
        std::fflush(stdout);
        w.close();
        if (network) {
            server.terminate();
            server.waitForFinished(10000);
        }
        for (const Press& p : results)
            if (!p.measured || p.carriedOutAfter > (p.underWay ? 1 : 0)) rc = 1;
    }
    return rc;
}
