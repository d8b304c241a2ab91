// vrcm-planner: the planning and control station (GUI).
#include <QApplication>
#include <QCommandLineParser>
#include <QSurfaceFormat>
#include <QTimer>
#include <QVTKOpenGLNativeWidget.h>
#include <cstdio>
#include <cstdlib>

#include "app/MainWindow.h"
#include "app/Version.h"
#include "devices/ScenarioFile.h"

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

    QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
    QApplication app(argc, argv);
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
    QCommandLineOption screenshotOpt("screenshot", "Save a capture of the window to OUT.png.",
                                     "OUT.png");
    QCommandLineOption quitOpt("quit-when-done", "Quit after the scripted actions.");
    parser.addOption(scenarioOpt);
    parser.addOption(screenshotOpt);
    parser.addOption(quitOpt);
    parser.process(app);

    vrcm::Scenario scenario;
    try {
        scenario = vrcm::loadScenario(parser.value(scenarioOpt).toStdString());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vrcm-planner: %s\n", e.what());
        return 2;
    }

    vrcm::MainWindow window;
    window.show();
    window.setScenario(scenario);

    const QString screenshot = parser.value(screenshotOpt);
    const bool quit = parser.isSet(quitOpt);
    if (!screenshot.isEmpty() || quit) {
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
    return app.exec();
}
