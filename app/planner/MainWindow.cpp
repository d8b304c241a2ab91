#include "app/planner/MainWindow.h"

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QDockWidget>
#include <QElapsedTimer>
#include <QFrame>
#include <QLabel>
#include <QMenuBar>
#include <QPointer>
#include <QSaveFile>
#include <QScreen>
#include <QSettings>
#include <QSplitter>
#include <QStandardPaths>
#include <QStatusBar>
#include <QTimer>
#include <QToolBar>
#include <QToolBox>
#include <QVBoxLayout>

#include <vtkVersionMacros.h>

#include <cstdio>
#include <functional>
#include <iterator>

#include "app/Version.h"
#include "app/planner/Diagnostics.h"
#include "app/planner/UserManual.h"
#include "app/planner/controllers/CalibrationController.h"
#include "app/planner/controllers/DataController.h"
#include "app/planner/controllers/DevicesController.h"
#include "app/planner/controllers/DisplayController.h"
#include "app/planner/controllers/ImageController.h"
#include "app/planner/controllers/PlanningController.h"
#include "app/planner/controllers/ResultsController.h"
#include "app/planner/controllers/SceneController.h"
#include "app/planner/controllers/SessionController.h"
#include "app/planner/controllers/SlicerController.h"
#include "app/planner/controllers/WorkflowController.h"
#include "app/planner/logic/CalibrationLogic.h"
#include "app/planner/logic/DevicesLogic.h"
#include "app/planner/logic/PlannerLogic.h"
#include "app/planner/logic/RunController.h"
#include "app/planner/logic/RunLogic.h"
#include "app/planner/logic/ScriptedMode.h"
#include "app/planner/logic/SessionReviewLogic.h"
#include "widgets/common/EStopButton.h"
#include "widgets/common/EStopDialog.h"
#include "widgets/common/EStopKeyFilter.h"
#include "widgets/common/LogWidget.h"
#include "widgets/common/StatusIndicator.h"
#include "widgets/panels/CalibrationPanel.h"
#include "widgets/panels/DataPanel.h"
#include "widgets/panels/DevicesPanel.h"
#include "widgets/panels/ImagePanel.h"
#include "widgets/panels/PlanningPanel.h"
#include "widgets/panels/ResultsPanel.h"
#include "widgets/panels/SessionPlayerBar.h"
#include "widgets/panels/WorkflowPanel.h"
#include "widgets/plots/HeatMapWidget.h"
#include "widgets/plots/PlotsWidget.h"
#include "widgets/view/SliceViewsWidget.h"
#include "widgets/view/ViewWidget.h"

namespace vrcm {

namespace {

constexpr int kDisplayMs = 33;  // display rate: about 30 updates per second

const char* kModules[][2] = {
    {"Devices", "Scenario, tracker and robot"},
    {"Planning", "Entry and target"},
    {"Image", "CT/MR volume, plan on the image, fiducial registration to the tracker"},
    {"Calibration", "Pivot, spin and stage calibrations"},
    {"Workflow", "Workflow, strategy, parameters; Run, Pause, Stop"},
    {"Results", "Summary and history of runs; export"},
    {"Data", "What the 3D view draws: show and hide each item"}};

const char* kShortcutHelp =
    "F1  the user manual\nF5  run the workflow\nF6  pause / resume\nShift+F5  stop\n"
    "F12 or Pause/Break  E-STOP, in every window and dialog\nEsc  cancel (a pick, a popup, a "
    "dialog)\n\n"
    "E  pick the entry on the skin\nT  pick the target on the target plane\n"
    "Ctrl+Z / Ctrl+Shift+Z  undo / redo a plan change\n\n"
    "Ctrl+R  reset the camera\nCtrl+1  look along the needle\nCtrl+2  look along the path\n"
    "Ctrl+T  show the true stage axes\n\nCtrl+D  connect the devices\nCtrl+O  open a scenario\n"
    "Ctrl+L / Ctrl+S  load / save a plan\nCtrl+Shift+L  open a session log for review\n"
    "Ctrl+Shift+S  save a screenshot of the window";

QLabel* statusLabel(const char* name, const QString& text, const QString& tip) {
    auto* l = new QLabel(text);
    l->setObjectName(name);
    l->setToolTip(tip);
    return l;
}

}  // namespace

struct MainWindow::Impl {
    MainWindow* w = nullptr;
    PlannerLogic logic;
    Dialogs dialogs;
    QTimer displayTimer;
    bool scripted = false;
    Autorun autorunOptions;

    ViewWidget* view = nullptr;
    QToolBox* modules = nullptr;
    DevicesPanel* devices = nullptr;
    PlanningPanel* planning = nullptr;
    CalibrationPanel* calibration = nullptr;
    WorkflowPanel* workflow = nullptr;
    ResultsPanel* results = nullptr;
    DataPanel* data = nullptr;
    ImagePanel* image = nullptr;
    SliceViewsWidget* slices = nullptr;
    QSplitter* centralSplit = nullptr;
    PlotsWidget* plots = nullptr;
    HeatMapWidget* heatMap = nullptr;
    LogWidget* log = nullptr;
    EStopButton* estop = nullptr;
    QSplitter* bottomSplit = nullptr;
    QDockWidget *modulesDock = nullptr, *plotsDock = nullptr, *searchDock = nullptr;
    QAction* trueAxesAction = nullptr;
    QAction *pauseAction = nullptr, *stopAction = nullptr;
    QLabel *stateLabel = nullptr, *stepsLabel = nullptr, *timeLabel = nullptr, *scenarioLabel = nullptr;
    StatusIndicator* trackerIndicator = nullptr;

    DevicesController* devicesCtl = nullptr;
    PlanningController* planningCtl = nullptr;
    CalibrationController* calibrationCtl = nullptr;
    WorkflowController* workflowCtl = nullptr;
    ResultsController* resultsCtl = nullptr;
    DataController* dataCtl = nullptr;
    ImageController* imageCtl = nullptr;
    SlicerController* slicerCtl = nullptr;
    SessionController* sessionCtl = nullptr;
    SceneController* sceneCtl = nullptr;
    SessionPlayerBar* sessionBar = nullptr;
    QToolBar* sessionToolbar = nullptr;
    QAction* closeSessionAction = nullptr;
    DisplayController* display = nullptr;
    DiagnosticsMonitor* diagnostics = nullptr;
    QPointer<EStopDialog> diagnosticsDialog;  // Help > Diagnostics while open

    explicit Impl(MainWindow* window) : w(window), dialogs(window, [window] { window->emergencyStop(); }) {}

    ControllerContext context() { return {logic, *w, dialogs, [this](const QString& m) { w->showModule(m); }}; }
    void buildModulePanel();
    void buildSearchDock();
    void buildBottomDock();
    void buildStatusBar();
    void buildControllers();
    void connectWindowSignals();
    void buildFileMenu();
    void buildEditMenu();
    void buildRunMenuAndToolbar();
    void buildViewMenu(QToolBar* toolbar);
    void buildHelpMenu();
    void updateRunActions();
    void restoreSettings();
    void saveSettings();
    void finishScript(int exitCode, bool ranToEnd, const QString& why);
};

// ---- layout -------------------------------------------------------------------------------

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent), d(std::make_unique<Impl>(this)) {
    setWindowTitle("vrcm planner - Virtual RCM needle placement");
    setObjectName("MainWindow");
    d->view = new ViewWidget(this);
    d->view->setToolTip({});
    // 3D Slicer's conventional layout once a volume is open: the 3D view above, the axial,
    // sagittal and coronal slice views below (hidden while there is no volume).
    d->slices = new SliceViewsWidget(this);
    d->slices->setObjectName("sliceViews");
    d->slices->hide();
    d->centralSplit = new QSplitter(Qt::Vertical, this);
    d->centralSplit->setObjectName("centralSplit");
    d->centralSplit->addWidget(d->view);
    d->centralSplit->addWidget(d->slices);
    d->centralSplit->setStretchFactor(0, 1);
    d->centralSplit->setStretchFactor(1, 1);
    d->centralSplit->setChildrenCollapsible(false);
    setCentralWidget(d->centralSplit);
    d->buildModulePanel();
    d->buildSearchDock();
    d->buildBottomDock();
    d->buildStatusBar();
    d->buildControllers();
    d->connectWindowSignals();
    d->buildFileMenu();
    d->buildEditMenu();
    d->buildRunMenuAndToolbar();
    d->buildHelpMenu();
    d->restoreSettings();
    d->diagnostics = new DiagnosticsMonitor(
        {[this] { return d->logic.jobs().busy(); }, [this] { return d->view->renderCount(); },
         [this] { return d->view->renderMsTotal(); }, [this] { return d->view->renderMsMax(); }},
        this);
    // Help > Diagnostics is live: its text follows the monitor's samples while it is open.
    connect(d->diagnostics, &DiagnosticsMonitor::updated, this, [this] {
        if (!d->diagnosticsDialog) return;
        if (auto* text = d->diagnosticsDialog->findChild<QLabel*>("messageText"))
            text->setText(diagnosticsReport());
    });
    d->displayTimer.setInterval(kDisplayMs);
    connect(&d->displayTimer, &QTimer::timeout, this, [this] {
        QElapsedTimer t;
        t.start();
        d->display->tick();
        d->devicesCtl->refreshStatus();
        d->calibrationCtl->refreshProgress();
        d->dataCtl->tick();
        d->imageCtl->tick();
        d->diagnostics->noteTick(t.nsecsElapsed() / 1e6);
    });
    d->displayTimer.start();
}

MainWindow::~MainWindow() {
    d->displayTimer.stop();
    d->logic.jobs().emergencyStop();
}

void MainWindow::Impl::buildModulePanel() {
    // Left: E-STOP above the module sections.
    modulesDock = new QDockWidget("Modules", w);
    modulesDock->setObjectName("ModulesDock");
    modulesDock->setFeatures(QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetFloatable);
    auto* left = new QWidget;
    auto* ll = new QVBoxLayout(left);
    ll->setContentsMargins(4, 4, 4, 4);
    estop = new EStopButton;
    ll->addWidget(estop);
    modules = new QToolBox;
    modules->setObjectName("modules");
    modules->setStyleSheet(
        "QToolBox::tab { background: #e2e7ee; border: 1px solid #c4ccd6; border-radius: 3px;"
        " font-weight: bold; padding-left: 8px; color: #203040; }"
        "QToolBox::tab:selected { background: #c9d7ea; border-color: #8fa6c4; }"
        "QToolBox::tab:hover { background: #d5e0ee; }");
    devices = new DevicesPanel;
    planning = new PlanningPanel;
    calibration = new CalibrationPanel;
    workflow = new WorkflowPanel;
    results = new ResultsPanel;
    data = new DataPanel;
    image = new ImagePanel;
    QWidget* const panels[] = {devices, planning, image, calibration, workflow, results, data};
    static_assert(std::size(panels) == std::size(kModules));
    for (int i = 0; i < int(std::size(panels)); ++i) {
        modules->addItem(panels[i], kModules[i][0]);
        modules->setItemToolTip(i, kModules[i][1]);
    }
    // Tabs close together: seven sections leave the open one its height on a 1280x720 screen
    // (the style's spacing of 6 px between tabs cost a section 35 px).
    if (modules->layout()) modules->layout()->setSpacing(1);
    ll->addWidget(modules, 1);
    left->setMinimumWidth(370);
    modulesDock->setWidget(left);
    w->addDockWidget(Qt::LeftDockWidgetArea, modulesDock);
}

void MainWindow::Impl::buildSearchDock() {
    searchDock = new QDockWidget("Search space (α, β)", w);
    searchDock->setObjectName("SearchDock");
    auto* search = new QWidget;
    auto* sl = new QVBoxLayout(search);
    sl->setContentsMargins(4, 4, 4, 4);
    heatMap = new HeatMapWidget;
    heatMap->setToolTip("The heuristic over the rotation stage's angles (true kinematics)");
    sl->addWidget(heatMap, 1);
    auto* caption = new QLabel(
        "The heuristic over the rotation stage's range (robot kinematics). White: the search path "
        "(commanded α, β from the start); ring: start; orange: now; circles: the solutions.");
    caption->setWordWrap(true);
    caption->setStyleSheet("QLabel { color: #555; }");
    sl->addWidget(caption);
    searchDock->setWidget(search);
    w->addDockWidget(Qt::RightDockWidgetArea, searchDock);
}

void MainWindow::Impl::buildBottomDock() {
    plotsDock = new QDockWidget("Convergence and log", w);
    plotsDock->setObjectName("PlotsDock");
    bottomSplit = new QSplitter(Qt::Horizontal);
    plots = new PlotsWidget;
    log = new LogWidget;
    bottomSplit->addWidget(plots);
    bottomSplit->addWidget(log);
    bottomSplit->setStretchFactor(0, 5);
    bottomSplit->setStretchFactor(1, 2);
    log->setMinimumWidth(200);
    bottomSplit->setMinimumHeight(210);
    plotsDock->setWidget(bottomSplit);
    w->addDockWidget(Qt::BottomDockWidgetArea, plotsDock);
    // The module panel takes the left edge from the toolbar to the status bar, as Slicer's
    // does: with the bottom dock under it too, a 1280x720 screen left its sections about 150
    // px and cut Set plan off (issue 16 defect 12).
    w->setCorner(Qt::BottomLeftCorner, Qt::LeftDockWidgetArea);
    w->resizeDocks({plotsDock}, {250}, Qt::Vertical);
    w->resizeDocks({searchDock}, {290}, Qt::Horizontal);
}

void MainWindow::Impl::buildStatusBar() {
    stateLabel = statusLabel("controllerState", "Idle", "Controller state: phase and last action of the workflow");
    stateLabel->setMinimumWidth(230);
    trackerIndicator = new StatusIndicator("Tracker: not connected");
    trackerIndicator->setObjectName("trackerStatus");
    trackerIndicator->setToolTip("Status of the last tracker sample (OK, out of view, missing)");
    stepsLabel = statusLabel("stepCounts", "steps: -", "Robot motions of this run: rotation / translation / insertion");
    timeLabel = statusLabel("simTime", "t = -", "Device clock of this run (simulated time for the simulator)");
    scenarioLabel = new QLabel;
    // Permanent widgets: a temporary message never hides them. Qt clips the message 2 px before
    // the first of them, so without a gap it ran into the state ("...refusedIdle"): each is set
    // off by a rule and a margin (issue 16 defect 13).
    QStatusBar* bar = w->statusBar();
    bar->setStyleSheet("QStatusBar::item { border: none; }");
    for (QWidget* x : std::initializer_list<QWidget*>{stateLabel, trackerIndicator, stepsLabel,
                                                      timeLabel, scenarioLabel}) {
        auto* rule = new QFrame;
        rule->setObjectName("statusSeparator");
        rule->setFrameShape(QFrame::VLine);
        rule->setFrameShadow(QFrame::Sunken);
        bar->addPermanentWidget(rule);
        x->setContentsMargins(6, 0, 6, 0);
        bar->addPermanentWidget(x);
    }
}

void MainWindow::Impl::buildControllers() {
    trueAxesAction = new QAction("True stage axes", w);
    trueAxesAction->setCheckable(true);
    // The display first: a new scenario is drawn before the panels that follow it react.
    display = new DisplayController(context(), {*view, *plots, *heatMap, *estop, *trueAxesAction, *stateLabel,
                                                *stepsLabel, *timeLabel, *scenarioLabel});
    devicesCtl = new DevicesController(context(), *devices, *trackerIndicator);
    planningCtl = new PlanningController(context(), *planning, *view);
    calibrationCtl = new CalibrationController(context(), *calibration);
    workflowCtl = new WorkflowController(context(), *workflow);
    resultsCtl = new ResultsController(
        context(), *results, [this](const QString& p) { return sessionCtl->openSession(p); });
    dataCtl = new DataController(context(), *data, *planning, *view, *trueAxesAction);
    imageCtl = new ImageController(context(), *image, *planning, *slices, *view, [this](bool show) {
        if (show == slices->isVisible()) return;
        slices->setVisible(show);
        if (show) centralSplit->setSizes({centralSplit->height() / 2, centralSplit->height() / 2});
    });
    slicerCtl =
        new SlicerController(context(), *planning, [this] { return workflowCtl->startRun(); });
    // File > Open session: the player bar under the views, as 3D Slicer's sequence browser.
    sessionBar = new SessionPlayerBar;
    sessionToolbar = new QToolBar("Session player", w);
    sessionToolbar->setObjectName("SessionToolbar");
    sessionToolbar->setMovable(false);
    sessionToolbar->addWidget(sessionBar);
    w->addToolBar(Qt::BottomToolBarArea, sessionToolbar);
    closeSessionAction = new QAction("C&lose session", w);
    closeSessionAction->setObjectName("closeSessionAction");
    sessionCtl =
        new SessionController(context(), *sessionBar, *sessionToolbar, *closeSessionAction);
    sceneCtl = new SceneController(context(), *view, [this] { workflowCtl->pushChoice(); });
}

void MainWindow::Impl::connectWindowSignals() {
    QObject::connect(&logic, &PlannerLogic::logged, w, [this](LogLevel level, const QString& text) {
        log->append(level == LogLevel::Info ? LogWidget::Level::Info
                    : level == LogLevel::Warning ? LogWidget::Level::Warning
                                                 : LogWidget::Level::Error,
                    text);
    });
    // The E-STOP acts on the press (not the release); F12 and Pause/Break in every window and
    // dialog, modal or not, through an application-wide key filter rather than a shortcut
    // (widgets/common/EStopKeyFilter.h); every dialog carries its own button (Dialogs.h).
    QObject::connect(estop, &EStopButton::stopRequested, w, [this] { w->emergencyStop(); });
    QObject::connect(new EStopKeyFilter(w), &EStopKeyFilter::emergencyStopRequested, w,
                     [this] { w->emergencyStop(); });
    QObject::connect(&logic.devices(), &DevicesLogic::connected, w, [this] { emit w->devicesConnected(true, {}); });
    QObject::connect(&logic.devices(), &DevicesLogic::connectFailed, w,
                     [this](const QString& why) { emit w->devicesConnected(false, why); });
    QObject::connect(&logic.calibration(), &CalibrationLogic::finished, w,
                     [this](CalibrationKind k, bool ok) { emit w->calibrationFinished(int(k), ok); });
    QObject::connect(&logic.run(), &RunLogic::finished, w, [this](const RunRecord& r) {
        if (!scripted) modules->setCurrentWidget(results);
        emit w->runFinished(r.result);
    });
}

// ---- menus and toolbar --------------------------------------------------------------------

void MainWindow::Impl::buildFileMenu() {
    QMenu* file = w->menuBar()->addMenu("&File");
    // Each action named: the tests open every dialog of the planner during a run by these.
    const auto item = [this, file](const char* text, const char* name, std::function<void()> act) {
        QAction* a = file->addAction(text, w, std::move(act));
        a->setObjectName(name);
        return a;
    };
    item("Open sc&ene...", "openSceneAction", [this] { sceneCtl->openSceneFile(); });
    item("Save scene as...", "saveSceneAction", [this] { sceneCtl->saveSceneFile(); });
    file->addSeparator();
    item("&Open scenario...", "openScenarioAction", [this] { devicesCtl->openScenarioFile(); })->setShortcut(QKeySequence::Open);
    item("Save scenario &as...", "saveScenarioAction", [this] { devicesCtl->saveScenarioFile(); })
        ->setShortcut(QKeySequence("Ctrl+Shift+O"));
    file->addSeparator();
    item("Open &volume...", "openVolumeAction", [this] {
        imageCtl->openVolume();
    })->setShortcut(QKeySequence("Ctrl+I"));
    item("Open &DICOM folder...", "openDicomFolderAction", [this] { imageCtl->openDicomFolder(); });
    item("Open sample &phantom", "openSamplePhantomAction",
         [this] { imageCtl->openSamplePhantom(); });
    file->addSeparator();
    item("&Load plan...", "loadPlanAction", [this] { planningCtl->loadPlanFile(); })->setShortcut(QKeySequence("Ctrl+L"));
    item("Sa&ve plan...", "savePlanAction", [this] { planningCtl->savePlanFile(); })->setShortcut(QKeySequence::Save);
    file->addSeparator();
    item("Load &calibration...", "loadCalibrationAction", [this] { calibrationCtl->loadFile(); });
    item("Save c&alibration...", "saveCalibrationAction", [this] { calibrationCtl->saveFile(); });
    file->addSeparator();
    item("Export results as CS&V...", "exportCsvAction", [this] { resultsCtl->exportHistory(false); });
    item("Export results as &JSON...", "exportJsonAction", [this] { resultsCtl->exportHistory(true); });
    item("Open &session...", "openSessionAction", [this] {
        sessionCtl->openSessionFile();
    })->setShortcut(QKeySequence("Ctrl+Shift+L"));
    file->addAction(closeSessionAction);
    item("Sessions &folder...", "sessionsFolderAction", [this] {
        // Where each run's session log goes (docs/session-log.md); the next run uses it.
        const QString now = QString::fromStdString(logic.run().sessionsFolder());
        const QString folder = dialogs.folderPath("Sessions folder: each run's session log", now);
        if (folder.isEmpty() || folder == now) return;
        logic.run().setSessionsFolder(folder.toStdString());
        QSettings().setValue("sessionsFolder", folder);
        logic.log(LogLevel::Info, "Session logs now go to " + folder.toStdString() + ".");
    });
    file->addSeparator();
    item("Save &window screenshot...", "saveScreenshotAction", [this] {
        const QString path = dialogs.savePath("Save screenshot", "vrcm.png", "PNG (*.png)");
        if (!path.isEmpty()) w->saveScreenshot(path);
    })->setShortcut(QKeySequence("Ctrl+Shift+S"));
    item("Save 3D &view image...", "saveViewImageAction", [this] { display->saveViewImage(); });
    item("Save &plots image...", "savePlotsImageAction", [this] { display->savePlotsImage(); });
    file->addSeparator();
    file->addAction("&Quit", w, &QWidget::close)->setShortcut(QKeySequence::Quit);
}

void MainWindow::Impl::buildEditMenu() {
    QMenu* edit = w->menuBar()->addMenu("&Edit");
    // The panel's own actions: off during a run, and their keys reach them from its fields.
    edit->addAction(planning->undoAction());
    edit->addAction(planning->redoAction());
    edit->addSeparator();
    edit->addAction("Pick &entry on the skin", w, [this] { planningCtl->togglePick(1); })->setShortcut(QKeySequence("E"));
    edit->addAction("Pick &target on the target plane", w, [this] { planningCtl->togglePick(2); })
        ->setShortcut(QKeySequence("T"));
    // Esc cancels, as in every desktop program (the E-STOP keys are F12 and Pause/Break).
    edit->addAction("&Cancel pick", w,
                    [this] {
                        planningCtl->cancelPick();
                        imageCtl->cancelPick();
                    })
        ->setShortcut(QKeySequence(Qt::Key_Escape));
}

void MainWindow::Impl::buildRunMenuAndToolbar() {
    QMenu* run = w->menuBar()->addMenu("&Run");
    QAction* connectAct = run->addAction("&Connect devices", w, [this] { w->connectDevices(); });
    connectAct->setShortcut(QKeySequence("Ctrl+D"));
    connectAct->setToolTip("Connect the tracker and the robot (Ctrl+D)");
    run->addSeparator();
    QAction* runAct = run->addAction("&Run workflow", w, [this] {
        const QString why = w->startRun();
        if (!why.isEmpty()) w->statusBar()->showMessage(why, 8000);
    });
    runAct->setShortcut(QKeySequence("F5"));
    runAct->setObjectName("runAction");
    QAction* pauseAct = run->addAction("&Pause / resume", w, [this] { workflowCtl->togglePause(); });
    pauseAct->setShortcut(QKeySequence("F6"));
    pauseAct->setObjectName("pauseAction");
    QAction* stopAct = run->addAction("&Stop", w, [this] { logic.run().stop(); });
    stopAct->setShortcut(QKeySequence("Shift+F5"));
    stopAct->setObjectName("stopAction");
    pauseAction = pauseAct;
    stopAction = stopAct;
    run->addSeparator();
    // Its keys are the key filter's (connectWindowSignals), not a shortcut: shown, not bound.
    run->addAction("&E-STOP\tF12", w, [this] { w->emergencyStop(); })->setObjectName("estopAction");

    // The toolbar: the frequent actions, short names.
    QToolBar* tb = w->addToolBar("Main");
    tb->setObjectName("MainToolbar");
    tb->setToolButtonStyle(Qt::ToolButtonTextOnly);
    runAct->setText("▶ Run");
    runAct->setToolTip("Run the workflow (F5)");
    pauseAct->setText("❚❚ Pause");
    pauseAct->setToolTip("Pause / resume (F6)");
    stopAct->setText("■ Stop");
    stopAct->setToolTip("Stop the run (Shift+F5)");
    tb->addAction(connectAct);
    tb->addSeparator();
    tb->addActions({runAct, pauseAct, stopAct});
    tb->addSeparator();
    buildViewMenu(tb);

    // Pause and Stop only while there is something to pause or stop: Pause a run, Stop any job
    // (a run, a calibration, a connection); they looked enabled when idle (issue 16 defect 13).
    QObject::connect(&logic.jobs(), &RunController::jobChanged, w, [this] { updateRunActions(); });
    QObject::connect(&logic.jobs(), &RunController::pausedChanged, w,
                     [this] { updateRunActions(); });
    updateRunActions();
}

void MainWindow::Impl::updateRunActions() {
    const RunController::Job job = logic.jobs().job();
    pauseAction->setEnabled(job == RunController::Job::Run);
    stopAction->setEnabled(job != RunController::Job::None);
    pauseAction->setText(job == RunController::Job::Run && logic.jobs().paused() ? "▶ Resume"
                                                                                 : "❚❚ Pause");
}

void MainWindow::Impl::buildViewMenu(QToolBar* tb) {
    QMenu* viewMenu = w->menuBar()->addMenu("&View");
    // The camera presets; their toolbar names are short (and so is the menu's then).
    const auto camera = [this, viewMenu](const char* key, const char* text, const char* tip, void (Scene::*move)()) {
        QAction* a = viewMenu->addAction(text, w, [this, move] {
            (view->scene().*move)();
            view->requestRender();
        });
        a->setShortcut(QKeySequence(key));
        a->setToolTip(tip);
        return a;
    };
    QAction* reset = camera("Ctrl+R", "Reset view", "Reset the camera (Ctrl+R)", &Scene::resetCamera);
    QAction* alongNeedle = camera("Ctrl+1", "Along needle", "Look along the needle (Ctrl+1)", &Scene::viewAlongNeedle);
    QAction* alongPath = camera("Ctrl+2", "Along path", "Look down the planned path (Ctrl+2)", &Scene::viewAlongPath);
    viewMenu->addSeparator();
    trueAxesAction->setShortcut(QKeySequence("Ctrl+T"));
    trueAxesAction->setToolTip("Draw the simulator's true stage axes beside the calibrated ones");
    viewMenu->addAction(trueAxesAction);
    viewMenu->addSeparator();
    viewMenu->addActions({modulesDock->toggleViewAction(), searchDock->toggleViewAction(), plotsDock->toggleViewAction()});
    tb->addActions({reset, alongNeedle, alongPath, trueAxesAction});
}

void MainWindow::Impl::buildHelpMenu() {
    QMenu* help = w->menuBar()->addMenu("&Help");
    // Not modal (Dialogs.h): the run and the main window's E-STOP stay in reach beside them.
    QAction* manual = help->addAction("&User manual", w, [this] {
        dialogs.window("userManual", "vrcm planner - user manual", makeUserManualView,
                       QSize(820, 680));
    });
    manual->setObjectName("userManualAction");
    manual->setShortcut(QKeySequence(Qt::Key_F1));
    help->addAction("&Keyboard shortcuts", w, [this] { dialogs.inform("keyboardShortcuts", "Keyboard shortcuts", kShortcutHelp); })
        ->setObjectName("shortcutsAction");
    const QString about =
        QString(
            "vrcm planner %1\n\n"
            "Virtual Remote Center of Motion needle placement (Boctor et al., 2004): plan, "
            "calibrate, and watch an unencoded robot align a needle under tracker guidance."
            "\n\nBuilt with Qt %2 (running on %3) and VTK %4.")
            .arg(VRCM_VERSION, QT_VERSION_STR, qVersion(), VTK_VERSION);
    help->addAction("&About", w,
                    [this, about] { dialogs.inform("about", "About vrcm planner", about); })
        ->setObjectName("aboutAction");
    help->addAction("&Diagnostics", w,
                    [this] {
                        diagnosticsDialog =
                            dialogs.inform("diagnostics", "Diagnostics", w->diagnosticsReport());
                    })
        ->setObjectName("diagnosticsAction");
}

QString MainWindow::diagnosticsReport() const {
    return "What this station has cost since it started (CPU of this process; the 3D view's "
           "renders; the display's ticks):\n\n" +
           QString::fromStdString(d->diagnostics->report());
}

// ---- settings -----------------------------------------------------------------------------

void MainWindow::Impl::restoreSettings() {
    QSettings settings;
    dialogs.setLastFolder(settings.value("lastFolder").toString());
    // Every run leaves its session log (docs/session-log.md), by default in the user's data.
    logic.run().setSessionsFolder(
        settings
            .value("sessionsFolder",
                   QStandardPaths::writableLocation(QStandardPaths::AppLocalDataLocation) +
                       "/sessions")
            .toString()
            .toStdString());
    if (!w->restoreGeometry(settings.value("geometry").toByteArray())) {
        QSize size(1440, 920);
        if (QScreen* screen = QApplication::primaryScreen()) {
            const QSize avail = screen->availableSize();
            size = size.boundedTo(QSize(avail.width() * 95 / 100, avail.height() * 92 / 100));
        }
        w->resize(size);
    }
    w->restoreState(settings.value("windowState").toByteArray());
    sessionToolbar->setVisible(logic.review().active());  // the player shows with a session only
    bottomSplit->restoreState(settings.value("bottomSplit").toByteArray());
    workflow->setWorkflow(settings.value("workflow", "hybrid").toString());
    workflow->setStrategy(settings.value("strategy", "jacobian").toString());
    workflow->setHeuristic(settings.value("heuristic", "cross").toString());
    workflow->setConfirmInsertion(settings.value("confirmInsertion", true).toBool());
    workflow->setParametersShown(settings.value("parametersShown", false).toBool());
    devices->setSpeed(settings.value("speed", 1.0).toDouble());
    trueAxesAction->setChecked(settings.value("showTrueStageAxes", true).toBool());
    // By name: an index would point elsewhere once a module is added.
    const QString module = settings.value("moduleName", "Planning").toString();
    for (int i = 0; i < modules->count(); ++i)
        if (modules->itemText(i) == module) modules->setCurrentIndex(i);
}

void MainWindow::Impl::saveSettings() {
    QSettings settings;
    settings.setValue("geometry", w->saveGeometry());
    settings.setValue("windowState", w->saveState());
    settings.setValue("bottomSplit", bottomSplit->saveState());
    settings.setValue("lastFolder", dialogs.lastFolder());
    settings.setValue("workflow", workflow->workflow());
    settings.setValue("strategy", workflow->strategy());
    settings.setValue("heuristic", workflow->heuristic());
    // A script's choices are its own: the user's confirmation and speed stay as they were.
    if (!scripted) settings.setValue("confirmInsertion", workflow->confirmInsertion());
    if (!scripted) settings.setValue("speed", devices->speed());
    settings.setValue("showTrueStageAxes", trueAxesAction->isChecked());
    settings.setValue("parametersShown", workflow->parametersShown());
    settings.setValue("moduleName", modules->itemText(modules->currentIndex()));
}

void MainWindow::closeEvent(QCloseEvent* event) {
    if (d->logic.jobs().busy()) {
        d->logic.jobs().emergencyStop();
        d->logic.log(LogLevel::Warning, "Closing during a run: E-STOP.");
    }
    d->saveSettings();
    event->accept();
}

// ---- what the window offers its owner and the tests ---------------------------------------

void MainWindow::setScenario(const Scenario& s) { (void)d->logic.setScenario(s); }
const Scenario& MainWindow::scenario() const { return d->logic.scenario(); }

QString MainWindow::connectDevices() { return d->devicesCtl->connectDevices(); }

QString MainWindow::startRun() { return d->workflowCtl->startRun(); }

QString MainWindow::openSession(const QString& path) { return d->sessionCtl->openSession(path); }

QString MainWindow::openScene(const QString& path) { return d->sceneCtl->openScene(path); }

QString MainWindow::saveScene(const QString& path) { return d->sceneCtl->saveScene(path); }

bool MainWindow::reopenLastScene() { return d->sceneCtl->reopenLastScene(); }

void MainWindow::openSamplePhantom() { d->imageCtl->openSamplePhantom(); }

void MainWindow::openVolume(const QString& path) { d->imageCtl->openVolumePath(path); }

SessionPlayerBar* MainWindow::sessionPlayer() const { return d->sessionBar; }
void MainWindow::emergencyStop() { d->logic.run().emergencyStop(); }
bool MainWindow::running() const { return d->logic.run().running(); }

QString MainWindow::loadCalibration(const QString& path) {
    const Status s = d->logic.calibration().load(path.toStdString());
    return s ? QString() : qstr(s.message());
}

void MainWindow::autorun(const Autorun& o) {
    d->scripted = true;
    d->autorunOptions = o;
    auto* script = new ScriptedMode(d->logic, this);
    connect(script, &ScriptedMode::showModuleRequested, this, &MainWindow::showModule);
    connect(script, &ScriptedMode::finished, this,
            [this](int code, bool ranToEnd, const QString& why) { d->finishScript(code, ranToEnd, why); });
    ScriptedOptions so;
    so.workflow = o.workflow.toStdString();
    so.strategy = o.strategy.toStdString();
    so.heuristic = o.heuristic.toStdString();
    so.calibration = o.calibration.toStdString();
    so.speed = o.speed;
    so.module = o.module.toStdString();
    script->start(so);
}

void MainWindow::Impl::finishScript(int code, bool ranToEnd, const QString& why) {
    const QString shot = autorunOptions.screenshot;
    if (!ranToEnd) {
        std::fprintf(stderr, "vrcm-planner: %s\n", why.toLocal8Bit().constData());
        QTimer::singleShot(0, w, [this, shot, code] {
            if (!shot.isEmpty() && code != 2) w->saveScreenshot(shot);  // the state it stopped in
            emit w->autorunFinished(code);
        });
        return;
    }
    // A few frames for the last drawing, then the capture.
    QTimer::singleShot(150, w, [this, shot, code] {
        int rc = code;
        if (!shot.isEmpty() && !w->saveScreenshot(shot)) rc = 2;
        emit w->autorunFinished(rc);
    });
}

bool MainWindow::saveScreenshot(const QString& path) {
    d->plots->flush();
    d->view->renderNow();
    const QPixmap pixmap = grab();
    QSaveFile f(path);
    if (!f.open(QIODevice::WriteOnly) || !pixmap.save(&f, "PNG") || !f.commit()) {
        statusBar()->showMessage("Could not write " + path, 5000);
        d->logic.log(LogLevel::Error, "Could not write " + path.toStdString());
        return false;
    }
    statusBar()->showMessage("Saved " + path, 5000);
    return true;
}

void MainWindow::showModule(const QString& name) {
    for (int i = 0; i < d->modules->count(); ++i)
        if (d->modules->itemText(i) == name) d->modules->setCurrentIndex(i);
}

PlannerLogic& MainWindow::logic() const { return d->logic; }
ViewWidget* MainWindow::view() const { return d->view; }
DevicesPanel* MainWindow::devicesPanel() const { return d->devices; }
PlanningPanel* MainWindow::planningPanel() const { return d->planning; }
CalibrationPanel* MainWindow::calibrationPanel() const { return d->calibration; }
WorkflowPanel* MainWindow::workflowPanel() const { return d->workflow; }
ResultsPanel* MainWindow::resultsPanel() const { return d->results; }
DataPanel* MainWindow::dataPanel() const { return d->data; }
PlotsWidget* MainWindow::plots() const { return d->plots; }
HeatMapWidget* MainWindow::heatMap() const { return d->heatMap; }
EStopButton* MainWindow::estopButton() const { return d->estop; }
LogWidget* MainWindow::log() const { return d->log; }
StatusIndicator* MainWindow::trackerStatus() const { return d->trackerIndicator; }
DeviceHub& MainWindow::devices() const { return d->logic.devices().hub(); }
RunController& MainWindow::controller() const { return d->logic.jobs(); }
QString MainWindow::controllerStateText() const { return d->stateLabel->text(); }
QString MainWindow::stepCountsText() const { return d->stepsLabel->text(); }
QString MainWindow::simTimeText() const { return d->timeLabel->text(); }
long long MainWindow::motionsCompletedAtEstop() const { return d->logic.run().motionsAtEmergencyStop(); }
int MainWindow::eventsShown() const { return d->logic.run().progress().eventsShown(); }

}  // namespace vrcm
