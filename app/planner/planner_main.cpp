// vrcm-planner: the planning and control station (GUI).
#include <QApplication>
#include <QCommandLineParser>
#include <QDir>
#include <QFileInfo>
#include <QSurfaceFormat>
#include <QTimer>
#include <QVTKOpenGLNativeWidget.h>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "app/Version.h"
#include "app/planner/MainWindow.h"
#include "app/planner/logic/PlannerLogic.h"
#include "app/planner/logic/SessionReviewLogic.h"
#include "control/search/StrategyRegistry.h"
#include "devices/brp/BrpServer.h"
#include "devices/files/ScenarioFile.h"
#include "devices/slicer/SlicerLink.h"
#include "widgets/panels/DevicesPanel.h"

namespace {

// Qt's xcb platform (the only one that renders the VTK view) aborts without an X display;
// say what to do instead.
bool displayAvailable(int argc, char** argv) {
    const char* platform = std::getenv("QT_QPA_PLATFORM");
    for (int i = 1; i + 1 < argc; ++i)
        if (std::string(argv[i]) == "-platform") platform = argv[i + 1];
    if (platform && std::string(platform) != "xcb") return true;
    const char* display = std::getenv("DISPLAY");
    return display && *display;
}

}  // namespace

int main(int argc, char** argv) {
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--version" || a == "-v") {
            std::printf("vrcm-planner %s\n", VRCM_VERSION);
            return 0;
        }
    }
    bool wantsHelp = false;
    for (int i = 1; i < argc; ++i)
        if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h") wantsHelp = true;
    if (!wantsHelp && !displayAvailable(argc, argv)) {
        std::fprintf(stderr,
                     "vrcm-planner: no X display (DISPLAY is not set).\n"
                     "  Run it under a virtual display:  xvfb-run -a -s '-screen 0 1280x1024x24' "
                     "vrcm-planner\n"
                     "  or capture a figure headless:    xvfb-run -a vrcm-planner --screenshot "
                     "out.png --quit-when-done\n"
                     "  The command line 'vrcm' needs no display.\n");
        return 3;
    }

    // Help needs no display: print it through the offscreen platform.
    if (wantsHelp && !displayAvailable(argc, argv)) qputenv("QT_QPA_PLATFORM", "offscreen");
    QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
    QApplication app(argc, argv);
    QApplication::setStyle("Fusion");
    QApplication::setOrganizationName("vrcm");
    QApplication::setApplicationName("vrcm-planner");
    QApplication::setApplicationVersion(VRCM_VERSION);

    QCommandLineParser parser;
    parser.setApplicationDescription(
        "Planning and control station for Virtual Remote Center of Motion needle placement.");
    parser.addHelpOption();
    parser.addVersionOption();
    QCommandLineOption scenarioOpt("scenario", "Built-in scenario name or scenario file.", "NAME|FILE",
                                   "default");
    QCommandLineOption workflowOpt("workflow", "Workflow: align-move, virtual-rcm or hybrid.", "W", "hybrid");
    QCommandLineOption strategyOpt("strategy",
                                   QString::fromStdString("Search strategy: " + vrcm::strategyNameList("or") + "."), "S",
                                   QString::fromStdString(vrcm::RunParameters{}.strategy.str()));
    QCommandLineOption heuristicOpt("heuristic", "Heuristic: cross or distance.", "H", "cross");
    QCommandLineOption calibrationOpt("calibration",
                                      "simulate: run and accept the three calibrations first; ideal: the "
                                      "simulator's true tool and stage; or a calibration file to load.",
                                      "simulate|ideal|FILE", "simulate");
    QCommandLineOption trackerOpt("tracker", "Tracker URL: sim, or igtl://HOST[:PORT][/TOOL][?options].", "URL",
                                  "sim");
    QCommandLineOption robotOpt("robot", "Robot URL: sim, or igtl://HOST[:PORT][?options].", "URL", "sim");
    QCommandLineOption seedOpt("seed", "Seed of the simulated world (overrides the scenario's).", "N");
    QCommandLineOption speedOpt("speed", "Playback speed of the simulation: 0 = as fast as possible (the "
                                "default with --autorun), else a factor over real time.", "X");
    QCommandLineOption autorunOpt("autorun", "Connect, calibrate and run the workflow without asking.");
    QCommandLineOption screenshotOpt("screenshot", "Save a capture of the window to OUT.png (after the run "
                                     "with --autorun).", "OUT.png");
    QCommandLineOption moduleOpt(
        "module",
        "Module section to show: Devices, Planning, Image, Calibration, Workflow, Results or "
        "Data (with --autorun: in the capture after the run; default Results).",
        "NAME");
    QCommandLineOption quitOpt("quit-when-done", "Quit after the scripted actions (exit code 0 for a run "
                               "that ended ok, 1 for one that stopped, 2 for bad input).");
    QCommandLineOption slicerOpt(
        "slicer-link",
        "Stream the plan, the needle and the run status to 3D Slicer (OpenIGTLinkIF, a Client "
        "connector) on [HOST:]PORT; /v1 for peers older than OpenIGTLink 3.",
        "[HOST:]PORT[/v1]");
    QCommandLineOption brpOpt(
        "serve-brp",
        "Be a ProstateBRP robot on [HOST:]PORT (127.0.0.1 unless a host is given): navigation "
        "software drives this station's robot (docs/brp.md, \"In the planner\").",
        "[HOST:]PORT");
    QCommandLineOption profileOpt(
        "profile",
        "At exit, print what the station cost on stderr: CPU use, 3D renders and "
        "display ticks, idle and during runs (as Help > Diagnostics shows them).");
    // Not "--session": QApplication takes -session/--session for X11 session management.
    QCommandLineOption sessionOpt("review",
                                  "Open a session log for review, as File > Open session does "
                                  "(docs/gui.md, \"Reviewing a session\").",
                                  "LOG");
    QCommandLineOption sessionTimeOpt("review-time",
                                      "With --review: put the player's cursor at S seconds of the "
                                      "session's device time.",
                                      "S");
    QCommandLineOption sceneOpt(
        "scene",
        "Open a scene file (File > Save scene as...): world, plan, devices, "
        "calibrations, workflow, camera, image. Without --scene, --scenario, "
        "--autorun or --review the last scene opened or saved is reopened (none: the sample "
        "phantom is opened).",
        "FILE");
    QCommandLineOption phantomOpt(
        "sample-phantom",
        "Open the scenario's CT sample phantom in the Image module (its fiducials and suggested "
        "plan; what a start without a last scene shows anyway).");
    parser.addOptions({phantomOpt,   sceneOpt,       scenarioOpt,   workflowOpt, strategyOpt,
                       heuristicOpt, calibrationOpt, trackerOpt,    robotOpt,    seedOpt,
                       speedOpt,     autorunOpt,     screenshotOpt, moduleOpt,   quitOpt,
                       slicerOpt,    brpOpt,         profileOpt,    sessionOpt,  sessionTimeOpt});
    // parse() rather than process(): bad input must exit with 2 (process() exits with 1).
    if (!parser.parse(QCoreApplication::arguments())) {
        std::fprintf(stderr, "vrcm-planner: %s\n", qPrintable(parser.errorText()));
        return 2;
    }
    if (parser.isSet("help")) parser.showHelp(0);
    if (parser.isSet("version")) parser.showVersion();

    vrcm::Scenario scenario;
    try {
        scenario = vrcm::loadScenario(parser.value(scenarioOpt).toStdString());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vrcm-planner: --scenario: %s\n", e.what());
        return 2;
    }
    if (parser.isSet(seedOpt)) {
        bool ok = false;
        const qulonglong seed = parser.value(seedOpt).toULongLong(&ok);
        if (!ok) {
            std::fprintf(stderr, "vrcm-planner: --seed: '%s' is not a non-negative integer\n",
                         qPrintable(parser.value(seedOpt)));
            return 2;
        }
        scenario.seed = seed;
    }
    double speed = 0.0;
    if (parser.isSet(speedOpt)) {
        bool ok = false;
        speed = parser.value(speedOpt).toDouble(&ok);
        if (!ok || !(speed >= 0.0) || !std::isfinite(speed)) {
            std::fprintf(stderr, "vrcm-planner: --speed: '%s' is not a number >= 0\n",
                         qPrintable(parser.value(speedOpt)));
            return 2;
        }
    }
    const QString screenshot = parser.value(screenshotOpt);
    if (!screenshot.isEmpty() && QFileInfo(screenshot).absoluteDir().exists() == false) {
        std::fprintf(stderr, "vrcm-planner: --screenshot: folder of '%s' does not exist\n", qPrintable(screenshot));
        return 2;
    }

    if (parser.isSet(sceneOpt) && parser.isSet(scenarioOpt)) {
        std::fprintf(stderr,
                     "vrcm-planner: --scene and --scenario cannot go together (a scene holds its "
                     "scenario)\n");
        return 2;
    }
    if (parser.isSet(sessionOpt) && parser.isSet(autorunOpt)) {
        std::fprintf(
            stderr,
            "vrcm-planner: --review and --autorun cannot go together (a run closes the review)\n");
        return 2;
    }
    double sessionTimeS = 0.0;
    if (parser.isSet(sessionTimeOpt)) {
        bool ok = false;
        sessionTimeS = parser.value(sessionTimeOpt).toDouble(&ok);
        if (!ok || !std::isfinite(sessionTimeS) || sessionTimeS < 0.0 ||
            !parser.isSet(sessionOpt)) {
            std::fprintf(stderr,
                         "vrcm-planner: --review-time: '%s' must be seconds >= 0, with --review\n",
                         qPrintable(parser.value(sessionTimeOpt)));
            return 2;
        }
    }

    const QString module = parser.value(moduleOpt);
    if (!module.isEmpty() &&
        !QStringList{"Devices", "Planning", "Image", "Calibration", "Workflow", "Results", "Data"}
             .contains(module)) {
        std::fprintf(
            stderr,
            "vrcm-planner: --module: '%s' is not one of Devices, Planning, Image, Calibration, "
            "Workflow, Results, Data\n",
            qPrintable(module));
        return 2;
    }

    if (parser.isSet(slicerOpt)) {
        try {
            (void)vrcm::slicerLinkConfig(
                parser.value(slicerOpt).toStdString());  // refuse a malformed one now
        } catch (const std::exception& e) {
            std::fprintf(stderr, "vrcm-planner: %s\n", e.what());
            return 2;
        }
    }

    if (parser.isSet(brpOpt)) {
        try {
            (void)vrcm::brpServerConfig(parser.value(brpOpt).toStdString());
        } catch (const std::exception& e) {
            std::fprintf(stderr, "vrcm-planner: %s\n", e.what());
            return 2;
        }
    }

    vrcm::MainWindow window;
    window.devicesPanel()->setUrls(parser.value(trackerOpt), parser.value(robotOpt));
    if (parser.isSet(slicerOpt)) {
        if (const vrcm::Status s =
                window.logic().startSlicerLink(parser.value(slicerOpt).toStdString());
            !s) {
            std::fprintf(stderr, "vrcm-planner: --slicer-link: %s\n", s.message().c_str());
            return 2;
        }
    }
    window.show();
    window.setScenario(scenario);
    if (parser.isSet(sceneOpt)) {
        const QString why = window.openScene(parser.value(sceneOpt));
        if (!why.isEmpty()) {
            std::fprintf(stderr, "vrcm-planner: --scene: %s\n", qPrintable(why));
            return 2;
        }
    } else if (!parser.isSet(scenarioOpt) && !parser.isSet(autorunOpt) &&
               !parser.isSet(sessionOpt)) {
        // The first run (no last scene): the sample phantom with its fiducials and plan, so
        // that planning on an image is what a new user sees first (issue 14).
        if (!window.reopenLastScene()) window.openSamplePhantom();
    } else if (parser.isSet(phantomOpt)) {
        window.openSamplePhantom();
    }
    if (parser.isSet(sessionOpt)) {
        const QString why = window.openSession(parser.value(sessionOpt));
        if (!why.isEmpty()) {
            std::fprintf(stderr, "vrcm-planner: --review: %s\n", qPrintable(why));
            return 2;
        }
        if (parser.isSet(sessionTimeOpt)) window.logic().review().seekTime(sessionTimeS);
    }
    if (parser.isSet(brpOpt)) {  // after the scenario: its plan's depth places a target's entry
        if (const vrcm::Status s =
                window.logic().startBrpEndpoint(parser.value(brpOpt).toStdString());
            !s) {
            std::fprintf(stderr, "vrcm-planner: --serve-brp: %s\n", s.message().c_str());
            return 2;
        }
        std::fprintf(stderr, "vrcm-planner: BRP endpoint ready on port %d\n",
                     window.logic().brpPort());
    }
    const bool quit = parser.isSet(quitOpt);

    if (parser.isSet(autorunOpt)) {
        vrcm::MainWindow::Autorun run;
        run.workflow = parser.value(workflowOpt);
        run.strategy = parser.value(strategyOpt);
        run.heuristic = parser.value(heuristicOpt);
        run.calibration = parser.value(calibrationOpt);
        run.screenshot = screenshot;
        run.speed = speed;
        run.module = module;
        QObject::connect(&window, &vrcm::MainWindow::autorunFinished, &app, [&](int rc) {
            if (quit) {
                window.close();
                QApplication::exit(rc);
            }
        });
        QTimer::singleShot(200, &window, [&window, run] { window.autorun(run); });
    } else {
        if (!module.isEmpty()) window.showModule(module);
    }
    if (!parser.isSet(autorunOpt) && (!screenshot.isEmpty() || quit)) {
        QTimer::singleShot(300, &window, [&] {
            int rc = 0;
            if (!screenshot.isEmpty() && !window.saveScreenshot(screenshot)) {
                std::fprintf(stderr, "vrcm-planner: cannot write %s\n", qPrintable(screenshot));
                rc = 1;
            }
            if (quit) {
                window.close();
                QApplication::exit(rc);
            }
        });
    }
    const int rc = app.exec();
    if (parser.isSet(profileOpt))
        std::fprintf(stderr, "vrcm-planner --profile\n%s", qPrintable(window.diagnosticsReport()));
    return rc;
}
