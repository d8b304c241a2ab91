#include "app/planner/MainWindow.h"

#include <QAbstractButton>
#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QDateTime>
#include <QDockWidget>
#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QPointer>
#include <QSaveFile>
#include <QScreen>
#include <QSettings>
#include <QShortcut>
#include <QSplitter>
#include <QStatusBar>
#include <QTime>
#include <QTimer>
#include <QToolBar>
#include <QToolBox>
#include <QUndoStack>
#include <QVBoxLayout>

#include <cmath>
#include <cstdio>

#include "app/planner/PlanGeometry.h"
#include "app/planner/logic/CalibrationStore.h"
#include "app/planner/logic/DeviceHub.h"
#include "app/planner/logic/RunController.h"
#include "devices/sim/CalibrationSimulated.h"
#include "devices/session/RunSession.h"
#include "devices/files/ScenarioFile.h"
#include "devices/sim/SimulatedWorld.h"
#include "render/Scene.h"
#include "widgets/panels/CalibrationPanel.h"
#include "widgets/panels/DevicesPanel.h"
#include "widgets/common/EStopButton.h"
#include "widgets/plots/HeatMapWidget.h"
#include "widgets/common/LogWidget.h"
#include "widgets/panels/PlanningPanel.h"
#include "widgets/plots/PlotsWidget.h"
#include "widgets/panels/ResultsPanel.h"
#include "widgets/common/StatusIndicator.h"
#include "widgets/view/ViewWidget.h"
#include "widgets/panels/WorkflowPanel.h"

namespace vrcm {

namespace {

constexpr int kDisplayMs = 33;  // display rate: about 30 updates per second

QString workflowLabel(WorkflowKind k) {
    switch (k) {
        case WorkflowKind::AlignMove: return "Align/Move";
        case WorkflowKind::VirtualRcm: return "Virtual RCM";
        case WorkflowKind::Hybrid: return "Hybrid";
    }
    return {};
}

QString strategyLabel(StrategyKind k) {
    switch (k) {
        case StrategyKind::Fixed: return "Fixed increment (article)";
        case StrategyKind::Adaptive: return "Adaptive increment";
        case StrategyKind::Jacobian: return "Jacobian (Broyden)";
    }
    return {};
}

QString q(const std::string& s) { return QString::fromStdString(s); }

QString scenarioDescription(const Scenario& s) {
    const TrackerSpec& t = s.tracker;
    return QString("<b>%1</b> · tracker <i>%2</i>: %3 mm / %4° RMS at %5 Hz%6<br>"
                   "plan depth %7 mm · needle tip %8 mm off the fulcrum")
        .arg(q(s.name).toHtmlEscaped(), q(t.preset).toHtmlEscaped())
        .arg(t.positionRmsMm, 0, 'g', 3)
        .arg(t.orientationRmsDeg, 0, 'g', 3)
        .arg(t.rateHz, 0, 'g', 4)
        .arg(t.dropoutProbability > 0 ? QString(", %1% dropouts").arg(100 * t.dropoutProbability, 0, 'g', 3) : QString())
        .arg((s.plan.targetMm - s.plan.entryMm).norm(), 0, 'f', 1)
        .arg(s.robot.needle.tipMm.norm(), 0, 'f', 1);
}

QJsonArray jsonVec(const Vector3d& v) { return QJsonArray{v.x(), v.y(), v.z()}; }

bool readVec(const QJsonValue& v, Vector3d& out) {
    const QJsonArray a = v.toArray();
    if (!v.isArray() || a.size() != 3) return false;
    for (int i = 0; i < 3; ++i) {
        if (!a[i].isDouble()) return false;
        out[i] = a[i].toDouble();
    }
    return out.allFinite();
}

}  // namespace

struct MainWindow::Impl {
    MainWindow* w = nullptr;
    Scenario scenario;
    bool haveScenario = false;

    ViewWidget* view = nullptr;
    QToolBox* modules = nullptr;
    DevicesPanel* devices = nullptr;
    PlanningPanel* planning = nullptr;
    CalibrationPanel* calibration = nullptr;
    WorkflowPanel* workflow = nullptr;
    ResultsPanel* results = nullptr;
    PlotsWidget* plots = nullptr;
    HeatMapWidget* heatMap = nullptr;
    LogWidget* log = nullptr;
    EStopButton* estop = nullptr;
    QSplitter* bottomSplit = nullptr;
    QDockWidget* modulesDock = nullptr;
    QDockWidget* plotsDock = nullptr;
    QDockWidget* searchDock = nullptr;
    QAction* trueAxesAction = nullptr;

    QLabel* stateLabel = nullptr;
    StatusIndicator* trackerIndicator = nullptr;
    QLabel* stepsLabel = nullptr;
    QLabel* timeLabel = nullptr;
    QLabel* scenarioLabel = nullptr;

    DeviceHub hub;
    RunController runner;
    CalibrationStore cal;
    QTimer displayTimer;
    QString lastFolder;

    // Run bookkeeping.
    int runIndex = 0;
    Plan runPlan;
    RunParameters runParams;
    QString runCalibrationName;
    double startAlphaDeg = 0.0, startBetaDeg = 0.0;
    int eventsShown = 0;
    int lastMotions = -1;
    StepEvent lastEvent;
    bool haveLastEvent = false;
    long long estopMotions = -1;
    QPointer<QMessageBox> insertionBox;
    int calibrating = -1;  // CalibrationPanel::Kind under way, -1 none
    long long calibrationSamples0 = 0;
    int calibrationExpected = 1;

    // Scripted mode.
    bool scripted = false;
    Autorun autorunOptions;
    int autorunStage = 0;

    // Last drawn needle (to render only on change).
    Vector3d drawnTip = Vector3d::Constant(NAN), drawnBase = Vector3d::Constant(NAN);

    void logInfo(const QString& s) { log->append(LogWidget::Level::Info, s); }
    void logWarn(const QString& s) { log->append(LogWidget::Level::Warning, s); }
    void logError(const QString& s) { log->append(LogWidget::Level::Error, s); }

    Plan currentPlan() const {
        Plan p;
        p.entryMm = planning->entry();
        p.targetMm = planning->target();
        return p;
    }

    void buildUi();
    void buildMenus();
    void connectSignals();
    void onPlanChanged(const Vector3d& e, const Vector3d& t);
    void updateSearchSpace();
    void updateReadiness();
    void setBusyUi(bool busy);
    void onDisplayTick();
    void drawDevices();
    void applyEvent(const StepEvent& e);
    void onRunFinished(const RunResult& r);
    void runCalibration(CalibrationPanel::Kind kind);
    void onCalibrationAccepted(CalibrationPanel::Kind kind);
    void onCalibrationDiscarded(CalibrationPanel::Kind kind);
    void askInsertion();
    // Runs on the controlling thread: asks the GUI, waits for the answer (or a stop).
    std::function<bool()> insertionGate() {
        return [this] {
            return hub.robot()->waitForAnswer(
                [this] { QMetaObject::invokeMethod(w, [this] { askInsertion(); }, Qt::QueuedConnection); });
        };
    }
    void showState(const QString& s) { stateLabel->setText(s); }
    void connected();
    QString connectFailed(const QString& why);
    void autorunNext();
    void autorunFail(const QString& why, int code);
    void updateStatusFromEvent(const StepEvent& e);
    void refreshTrueAxes();

    // Files.
    void openScenarioFile();
    void saveScenarioFile();
    void loadPlanFile();
    void savePlanFile();
    void loadCalibrationFile();
    void saveCalibrationFile();
    void exportResults(bool json);
    void saveViewImage();
    void savePlotsImage();
    QString askSavePath(const QString& title, const QString& name, const QString& filter);
    QString askOpenPath(const QString& title, const QString& filter);
};

// ---- construction -----------------------------------------------------------------------

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent), d(std::make_unique<Impl>()) {
    d->w = this;
    setWindowTitle("vrcm planner - Virtual RCM needle placement");
    setObjectName("MainWindow");
    d->buildUi();
    d->buildMenus();
    d->connectSignals();

    QSettings settings;
    d->lastFolder = settings.value("lastFolder").toString();
    if (!restoreGeometry(settings.value("geometry").toByteArray())) {
        QSize size(1440, 920);
        if (QScreen* screen = QApplication::primaryScreen()) {
            const QSize avail = screen->availableSize();
            size = size.boundedTo(QSize(avail.width() * 95 / 100, avail.height() * 92 / 100));
        }
        resize(size);
    }
    restoreState(settings.value("windowState").toByteArray());
    d->bottomSplit->restoreState(settings.value("bottomSplit").toByteArray());
    d->workflow->setWorkflow(settings.value("workflow", "hybrid").toString());
    d->workflow->setStrategy(settings.value("strategy", "jacobian").toString());
    d->workflow->setHeuristic(settings.value("heuristic", "cross").toString());
    d->workflow->setConfirmInsertion(settings.value("confirmInsertion", true).toBool());
    d->workflow->setParametersShown(settings.value("parametersShown", false).toBool());
    d->devices->setSpeed(settings.value("speed", 1.0).toDouble());
    d->hub.setPlaybackSpeed(d->devices->speed());
    d->trueAxesAction->setChecked(settings.value("showTrueStageAxes", true).toBool());
    d->modules->setCurrentIndex(settings.value("module", 1).toInt());

    d->displayTimer.setInterval(kDisplayMs);
    connect(&d->displayTimer, &QTimer::timeout, this, [this] { d->onDisplayTick(); });
    d->displayTimer.start();
    d->updateReadiness();
    d->setBusyUi(false);
}

MainWindow::~MainWindow() {
    d->displayTimer.stop();
    d->runner.emergencyStop();
}

void MainWindow::Impl::buildUi() {
    view = new ViewWidget(w);
    view->setToolTip({});
    w->setCentralWidget(view);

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
    modules->addItem(devices, "Devices");
    modules->addItem(planning, "Planning");
    modules->addItem(calibration, "Calibration");
    modules->addItem(workflow, "Workflow");
    modules->addItem(results, "Results");
    modules->setItemToolTip(0, "Scenario, tracker and robot");
    modules->setItemToolTip(1, "Entry and target");
    modules->setItemToolTip(2, "Pivot, spin and stage calibrations");
    modules->setItemToolTip(3, "Workflow, strategy, parameters; Run, Pause, Stop");
    modules->setItemToolTip(4, "Summary and history of runs; export");
    ll->addWidget(modules, 1);
    left->setMinimumWidth(370);
    modulesDock->setWidget(left);
    w->addDockWidget(Qt::LeftDockWidgetArea, modulesDock);

    // Right: the search space.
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

    // Bottom: plots and log.
    plotsDock = new QDockWidget("Convergence and log", w);
    plotsDock->setObjectName("PlotsDock");
    bottomSplit = new QSplitter(Qt::Horizontal);
    plots = new PlotsWidget;
    log = new LogWidget;
    bottomSplit->addWidget(plots);
    bottomSplit->addWidget(log);
    bottomSplit->setStretchFactor(0, 5);
    bottomSplit->setStretchFactor(1, 2);
    log->setMinimumWidth(260);
    bottomSplit->setMinimumHeight(210);
    plotsDock->setWidget(bottomSplit);
    w->addDockWidget(Qt::BottomDockWidgetArea, plotsDock);
    w->resizeDocks({plotsDock}, {250}, Qt::Vertical);
    w->resizeDocks({searchDock}, {290}, Qt::Horizontal);

    // Choices and parameters from the controller's tables.
    QVector<ChoiceItem> wf, st, he;
    for (WorkflowKind k : allWorkflows()) wf.push_back({toString(k), workflowLabel(k), {}});
    wf[0].tooltip = "Align away from the patient, one move to the entry, insert: fastest";
    wf[1].tooltip = "Move to the entry, align with a compensating move after every rotation: tip stays on the entry";
    wf[2].tooltip = "Coarse Align/Move, move to the entry, a few fine Virtual RCM steps: most accurate";
    for (StrategyKind k : allStrategies()) st.push_back({toString(k), strategyLabel(k), {}});
    st[0].tooltip = "Alternate alpha and beta by a fixed increment, as in the article";
    st[1].tooltip = "The increment grows while moves improve and shrinks when they do not";
    st[2].tooltip = "Uncalibrated visual servoing: Broyden-updated Jacobian, damped Gauss-Newton steps";
    for (HeuristicKind k : allHeuristics())
        he.push_back({toString(k), k == HeuristicKind::Cross ? "Cross product (sin θ)" : "Distance metric (d, d_normal)", {}});
    workflow->setWorkflows(wf);
    workflow->setStrategies(st);
    workflow->setHeuristics(he);
    QVector<ParameterField> fields;
    for (const ParameterInfo& p : runParameterInfo())
        fields.push_back({q(p.key), q(p.label), q(p.unit), p.minValue, p.maxValue, p.defaultValue, p.integer, q(p.help)});
    workflow->setParameterFields(fields);
    QStringList names;
    for (const std::string& n : builtinScenarioNames()) names << q(n);
    devices->setScenarioNames(names);
    devices->setUrlHelp(q(DeviceHub::urlHelp()));

    planning->setReachCheck([this](const Vector3d& e, const Vector3d& t) -> QString {
        if (!haveScenario) return {};
        Plan p;
        p.entryMm = e;
        p.targetMm = t;
        return q(planReachProblem(scenario.robot, p));
    });

    // Status bar.
    stateLabel = new QLabel("Idle");
    stateLabel->setObjectName("controllerState");
    stateLabel->setMinimumWidth(230);
    stateLabel->setToolTip("Controller state: phase and last action of the workflow");
    trackerIndicator = new StatusIndicator("Tracker: not connected");
    trackerIndicator->setObjectName("trackerStatus");
    trackerIndicator->setToolTip("Status of the last tracker sample (OK, out of view, missing)");
    stepsLabel = new QLabel("steps: -");
    stepsLabel->setObjectName("stepCounts");
    stepsLabel->setToolTip("Robot motions of this run: rotation / translation / insertion");
    timeLabel = new QLabel("t = -");
    timeLabel->setObjectName("simTime");
    timeLabel->setToolTip("Device clock of this run (simulated time for the simulator)");
    scenarioLabel = new QLabel;
    // Permanent widgets: a temporary message never hides them.
    w->statusBar()->addPermanentWidget(stateLabel);
    w->statusBar()->addPermanentWidget(trackerIndicator);
    w->statusBar()->addPermanentWidget(stepsLabel);
    w->statusBar()->addPermanentWidget(timeLabel);
    w->statusBar()->addPermanentWidget(scenarioLabel);
}

void MainWindow::Impl::buildMenus() {
    QMenu* file = w->menuBar()->addMenu("&File");
    QAction* open = file->addAction("&Open scenario...", w, [this] { openScenarioFile(); });
    open->setShortcut(QKeySequence::Open);
    file->addAction("Save scenario &as...", w, [this] { saveScenarioFile(); })->setShortcut(QKeySequence("Ctrl+Shift+O"));
    file->addSeparator();
    file->addAction("&Load plan...", w, [this] { loadPlanFile(); })->setShortcut(QKeySequence("Ctrl+L"));
    file->addAction("Sa&ve plan...", w, [this] { savePlanFile(); })->setShortcut(QKeySequence::Save);
    file->addSeparator();
    file->addAction("Load &calibration...", w, [this] { loadCalibrationFile(); });
    file->addAction("Save c&alibration...", w, [this] { saveCalibrationFile(); });
    file->addSeparator();
    file->addAction("Export results as CS&V...", w, [this] { exportResults(false); });
    file->addAction("Export results as &JSON...", w, [this] { exportResults(true); });
    file->addSeparator();
    QAction* shot = file->addAction("Save &window screenshot...", w, [this] {
        const QString path = askSavePath("Save screenshot", "vrcm.png", "PNG (*.png)");
        if (!path.isEmpty()) w->saveScreenshot(path);
    });
    shot->setShortcut(QKeySequence("Ctrl+Shift+S"));
    file->addAction("Save 3D &view image...", w, [this] { saveViewImage(); });
    file->addAction("Save &plots image...", w, [this] { savePlotsImage(); });
    file->addSeparator();
    QAction* quit = file->addAction("&Quit", w, &QWidget::close);
    quit->setShortcut(QKeySequence::Quit);

    QMenu* edit = w->menuBar()->addMenu("&Edit");
    QAction* undo = planning->undoStack()->createUndoAction(w, "&Undo plan change");
    undo->setShortcut(QKeySequence::Undo);
    QAction* redo = planning->undoStack()->createRedoAction(w, "&Redo plan change");
    redo->setShortcut(QKeySequence::Redo);
    edit->addAction(undo);
    edit->addAction(redo);
    edit->addSeparator();
    QAction* pickE = edit->addAction("Pick &entry on the skin", w, [this] {
        view->setPickMode(view->pickMode() == ViewWidget::PickMode::Entry ? ViewWidget::PickMode::None
                                                                            : ViewWidget::PickMode::Entry);
    });
    pickE->setShortcut(QKeySequence("E"));
    QAction* pickT = edit->addAction("Pick &target on the target plane", w, [this] {
        view->setPickMode(view->pickMode() == ViewWidget::PickMode::Target ? ViewWidget::PickMode::None
                                                                             : ViewWidget::PickMode::Target);
    });
    pickT->setShortcut(QKeySequence("T"));

    QMenu* run = w->menuBar()->addMenu("&Run");
    QAction* connectAct = run->addAction("&Connect devices", w, [this] { w->connectDevices(); });
    connectAct->setShortcut(QKeySequence("Ctrl+D"));
    run->addSeparator();
    QAction* runAct = run->addAction("&Run workflow", w, [this] {
        const QString why = w->startRun();
        if (!why.isEmpty()) w->statusBar()->showMessage(why, 8000);
    });
    runAct->setShortcut(QKeySequence("F5"));
    QAction* pauseAct = run->addAction("&Pause / resume", w, [this] {
        if (runner.job() != RunController::Job::Run) return;
        if (runner.paused()) runner.resume();
        else runner.pause();
    });
    pauseAct->setShortcut(QKeySequence("F6"));
    QAction* stopAct = run->addAction("&Stop", w, [this] { runner.stop(); });
    stopAct->setShortcut(QKeySequence("Shift+F5"));
    run->addSeparator();
    QAction* estopAct = run->addAction("&E-STOP", w, [this] { w->emergencyStop(); });
    estopAct->setShortcuts({QKeySequence("F12"), QKeySequence(Qt::Key_Escape)});
    estopAct->setShortcutContext(Qt::ApplicationShortcut);

    QMenu* viewMenu = w->menuBar()->addMenu("&View");
    QAction* reset = viewMenu->addAction("&Reset camera", w, [this] {
        view->scene().resetCamera();
        view->requestRender();
    });
    reset->setShortcut(QKeySequence("Ctrl+R"));
    QAction* alongNeedle = viewMenu->addAction("Look along the &needle", w, [this] {
        view->scene().viewAlongNeedle();
        view->requestRender();
    });
    alongNeedle->setShortcut(QKeySequence("Ctrl+1"));
    QAction* alongPath = viewMenu->addAction("Look along the &path (bull's eye)", w, [this] {
        view->scene().viewAlongPath();
        view->requestRender();
    });
    alongPath->setShortcut(QKeySequence("Ctrl+2"));
    viewMenu->addSeparator();
    trueAxesAction = viewMenu->addAction("Show &true stage axes (simulation)");
    trueAxesAction->setCheckable(true);
    trueAxesAction->setShortcut(QKeySequence("Ctrl+T"));
    trueAxesAction->setToolTip("Draw the simulator's true stage axes beside the calibrated ones");
    QObject::connect(trueAxesAction, &QAction::toggled, w, [this](bool on) {
        view->scene().setTrueStageAxesVisible(on);
        view->requestRender();
    });
    viewMenu->addSeparator();
    viewMenu->addAction(modulesDock->toggleViewAction());
    viewMenu->addAction(searchDock->toggleViewAction());
    viewMenu->addAction(plotsDock->toggleViewAction());

    QMenu* help = w->menuBar()->addMenu("&Help");
    help->addAction("&Keyboard shortcuts", w, [this] {
        QMessageBox::information(
            w, "Keyboard shortcuts",
            "F5  run the workflow\nF6  pause / resume\nShift+F5  stop\nF12 or Esc  E-STOP (anywhere)\n\n"
            "E  pick the entry on the skin\nT  pick the target on the target plane\n"
            "Ctrl+Z / Ctrl+Shift+Z  undo / redo a plan change\n\n"
            "Ctrl+R  reset the camera\nCtrl+1  look along the needle\nCtrl+2  look along the path\n"
            "Ctrl+T  show the true stage axes\n\nCtrl+D  connect the devices\nCtrl+O  open a scenario\n"
            "Ctrl+L / Ctrl+S  load / save a plan\nCtrl+Shift+S  save a screenshot of the window");
    });
    help->addAction("&About", w, [this] {
        QMessageBox::about(w, "About vrcm planner",
                           "Virtual Remote Center of Motion needle placement (Boctor et al., 2004): "
                           "plan, calibrate, and watch an unencoded robot align a needle under tracker guidance.");
    });

    // Toolbar with the frequent actions.
    QToolBar* tb = w->addToolBar("Main");
    tb->setObjectName("MainToolbar");
    tb->setToolButtonStyle(Qt::ToolButtonTextOnly);
    runAct->setText("▶ Run");
    runAct->setToolTip("Run the workflow (F5)");
    pauseAct->setText("❚❚ Pause");
    pauseAct->setToolTip("Pause / resume (F6)");
    stopAct->setText("■ Stop");
    stopAct->setToolTip("Stop the run (Shift+F5)");
    connectAct->setToolTip("Connect the tracker and the robot (Ctrl+D)");
    tb->addAction(connectAct);
    tb->addSeparator();
    tb->addAction(runAct);
    tb->addAction(pauseAct);
    tb->addAction(stopAct);
    tb->addSeparator();
    reset->setToolTip("Reset the camera (Ctrl+R)");
    alongNeedle->setToolTip("Look along the needle (Ctrl+1)");
    alongPath->setToolTip("Look down the planned path (Ctrl+2)");
    tb->addAction(reset);
    tb->addAction(alongNeedle);
    tb->addAction(alongPath);
    tb->addAction(trueAxesAction);
    alongNeedle->setText("Along needle");
    alongPath->setText("Along path");
    reset->setText("Reset view");
    trueAxesAction->setText("True stage axes");
}

void MainWindow::Impl::connectSignals() {
    QObject::connect(estop, &QPushButton::clicked, w, [this] { w->emergencyStop(); });

    // Devices.
    QObject::connect(devices, &DevicesPanel::scenarioSelected, w, [this](const QString& name) {
        try {
            w->setScenario(loadScenario(name.toStdString()));
        } catch (const std::exception& e) {
            logError(q(e.what()));
            QMessageBox::warning(w, "Cannot load scenario", q(e.what()));
        }
    });
    QObject::connect(devices, &DevicesPanel::openScenarioRequested, w, [this] { openScenarioFile(); });
    QObject::connect(devices, &DevicesPanel::exportScenarioRequested, w, [this] { saveScenarioFile(); });
    QObject::connect(devices, &DevicesPanel::connectRequested, w, [this] { w->connectDevices(); });
    QObject::connect(devices, &DevicesPanel::disconnectRequested, w, [this] {
        if (runner.busy()) return;
        hub.disconnect();
        devices->setConnected(false);
        devices->setTrackerStatus(StatusIndicator::Level::Off, "disconnected");
        devices->setRobotStatus(StatusIndicator::Level::Off, "disconnected");
        trackerIndicator->setStatus(StatusIndicator::Level::Off, "Tracker: not connected");
        calibration->setIdealAvailable(false);
        logInfo("Devices disconnected.");
        updateReadiness();
    });
    QObject::connect(devices, &DevicesPanel::speedChanged, w, [this](double f) { hub.setPlaybackSpeed(f); });

    // Planning <-> view.
    QObject::connect(planning, &PlanningPanel::planChanged, w,
                     [this](const Eigen::Vector3d& e, const Eigen::Vector3d& t) { onPlanChanged(e, t); });
    QObject::connect(planning, &PlanningPanel::pickRequested, w, [this](int mode) {
        view->setPickMode(mode == 1 ? ViewWidget::PickMode::Entry
                                    : mode == 2 ? ViewWidget::PickMode::Target : ViewWidget::PickMode::None);
    });
    QObject::connect(view, &ViewWidget::pickModeChanged, w, [this](ViewWidget::PickMode m) {
        planning->showPickMode(m == ViewWidget::PickMode::Entry ? 1 : m == ViewWidget::PickMode::Target ? 2 : 0);
        if (m == ViewWidget::PickMode::Entry) w->statusBar()->showMessage("Click on the skin to place the entry", 6000);
        if (m == ViewWidget::PickMode::Target)
            w->statusBar()->showMessage("Click on the blue target plane to place the target", 6000);
    });
    QObject::connect(view, &ViewWidget::pointPicked, w, [this](ViewWidget::PickMode m, const Eigen::Vector3d& p) {
        if (m == ViewWidget::PickMode::Entry) planning->requestPlan(p, planning->target(), "Pick entry");
        else planning->requestPlan(planning->entry(), p, "Pick target");
        view->setPickMode(ViewWidget::PickMode::None);
    });
    QObject::connect(view, &ViewWidget::pickMissed, w, [this](const QString& why) {
        planning->showMessage(why, true);
        w->statusBar()->showMessage(why, 5000);
    });
    QObject::connect(view, &ViewWidget::handleDropped, w,
                     [this](Scene::Handle h, const Eigen::Vector3d&, const Eigen::Vector3d& to) {
                         if (h == Scene::Handle::Entry) planning->requestPlan(to, planning->target(), "Drag entry");
                         else planning->requestPlan(planning->entry(), to, "Drag target");
                         modules->setCurrentWidget(planning);
                     });
    QObject::connect(planning, &PlanningPanel::loadPlanRequested, w, [this] { loadPlanFile(); });
    QObject::connect(planning, &PlanningPanel::savePlanRequested, w, [this] { savePlanFile(); });

    // Calibration.
    QObject::connect(calibration, &CalibrationPanel::runRequested, w,
                     [this](CalibrationPanel::Kind k) { runCalibration(k); });
    QObject::connect(calibration, &CalibrationPanel::accepted, w,
                     [this](CalibrationPanel::Kind k) { onCalibrationAccepted(k); });
    QObject::connect(calibration, &CalibrationPanel::discarded, w,
                     [this](CalibrationPanel::Kind k) { onCalibrationDiscarded(k); });
    QObject::connect(calibration, &CalibrationPanel::readinessChanged, w, [this] { updateReadiness(); });
    QObject::connect(calibration, &CalibrationPanel::idealChanged, w, [this](bool) {
        updateReadiness();
        refreshTrueAxes();
    });
    QObject::connect(calibration, &CalibrationPanel::saveRequested, w, [this] { saveCalibrationFile(); });
    QObject::connect(calibration, &CalibrationPanel::loadRequested, w, [this] { loadCalibrationFile(); });

    // Workflow.
    QObject::connect(workflow, &WorkflowPanel::runRequested, w, [this] {
        const QString why = w->startRun();
        if (!why.isEmpty()) w->statusBar()->showMessage(why, 8000);
    });
    QObject::connect(workflow, &WorkflowPanel::pauseRequested, w, [this] { runner.pause(); });
    QObject::connect(workflow, &WorkflowPanel::resumeRequested, w, [this] { runner.resume(); });
    QObject::connect(workflow, &WorkflowPanel::stopRequested, w, [this] { runner.stop(); });
    QObject::connect(workflow, &WorkflowPanel::choicesChanged, w, [this] { updateSearchSpace(); });

    // Results.
    QObject::connect(results, &ResultsPanel::exportCsvRequested, w, [this] { exportResults(false); });
    QObject::connect(results, &ResultsPanel::exportJsonRequested, w, [this] { exportResults(true); });

    // The controller.
    QObject::connect(&runner, &RunController::eventsReady, w, [this] {
        // Drawn at the display rate by the timer; nothing to do here but make sure it runs.
        if (!displayTimer.isActive()) displayTimer.start();
    });
    QObject::connect(&runner, &RunController::runFinished, w, [this](const RunResult& r) { onRunFinished(r); });
    QObject::connect(&runner, &RunController::runFailed, w, [this](const QString& why) {
        for (const StepEvent& e : runner.takeEvents()) applyEvent(e);
        logError("Run refused: " + why);
        showState("Idle (run refused)");
        setBusyUi(false);
        if (scripted) autorunFail(why, 2);
    });
    QObject::connect(&runner, &RunController::pausedChanged, w, [this](bool p) {
        workflow->setRunState(runner.job() != RunController::Job::Run ? WorkflowPanel::RunState::Idle
                              : p                                     ? WorkflowPanel::RunState::Paused
                                                                      : WorkflowPanel::RunState::Running);
        if (runner.job() == RunController::Job::Run) {
            showState(p ? "Paused" : "Running");
            logInfo(p ? "Paused (after the present step)." : "Resumed.");
        }
    });
    QObject::connect(&runner, &RunController::backgroundFailed, w, [this](const QString& why) {
        logError(why);
        if (calibrating >= 0) calibration->setRunning(CalibrationPanel::Kind(calibrating), false);
        calibrating = -1;
        setBusyUi(false);
        if (scripted) autorunFail(why, 1);
    });
}

// ---- scenario and plan ------------------------------------------------------------------

void MainWindow::setScenario(const Scenario& s) {
    if (d->runner.busy()) {
        d->logWarn("A run or calibration is under way: the scenario was not changed.");
        return;
    }
    d->scenario = s;
    d->haveScenario = true;
    d->devices->setCurrentScenario(q(s.name), scenarioDescription(s));
    d->scenarioLabel->setText(QString("Scenario: %1").arg(q(s.name)));
    Scene& scene = d->view->scene();
    // The phantom: a skin patch through the scenario's entry, perpendicular to its path.
    const Vector3d n = s.plan.entryMm - s.plan.targetMm;
    if (n.norm() > 0) scene.setSkin(s.plan.entryMm, n.normalized());
    scene.clearTrail();
    scene.clearInsertion();
    d->cal.clear();
    d->calibration->resetAll();
    d->planning->resetPlan(s.plan.entryMm, s.plan.targetMm);
    d->plots->clear();
    d->heatMap->clearPath();
    d->haveLastEvent = false;
    // Reconnect simulated devices to the new world (or connect them the first time).
    if (DeviceHub::isSimulatorUrl(d->devices->trackerUrl().toStdString())) connectDevices();
    d->refreshTrueAxes();
    d->drawDevices();  // the needle at its start, so the camera takes it in
    scene.resetCamera();
    d->view->renderNow();
    d->logInfo(QString("Scenario '%1' loaded.").arg(q(s.name)));
    d->updateReadiness();
}

const Scenario& MainWindow::scenario() const { return d->scenario; }

void MainWindow::Impl::onPlanChanged(const Vector3d& e, const Vector3d& t) {
    Scene& scene = view->scene();
    scene.setPlan(e, t);
    // The target plane: through the target, parallel to the skin at the entry.
    const Vector3d n = scenario.plan.entryMm - scenario.plan.targetMm;
    view->setTargetPlane(t, n.norm() > 0 ? n.normalized() : Vector3d(t - e).normalized());
    scenario.plan.entryMm = e;
    scenario.plan.targetMm = t;
    updateSearchSpace();
    view->requestRender();
}

void MainWindow::Impl::updateSearchSpace() {
    if (!haveScenario || !planning->hasPlan()) return;
    const HeuristicKind kind = heuristicFromString(workflow->heuristic().toStdString()).value_or(HeuristicKind::Cross);
    const Plan plan = currentPlan();
    const HeuristicMap m = heuristicMap(scenario.robot, plan, kind);
    HeatMapData data;
    data.xMin = m.alphaMinDeg;
    data.xMax = m.alphaMaxDeg;
    data.yMin = m.betaMinDeg;
    data.yMax = m.betaMaxDeg;
    data.nx = m.nAlpha;
    data.ny = m.nBeta;
    data.values = QVector<double>(m.values.begin(), m.values.end());
    data.title = kind == HeuristicKind::Cross ? "cross product, sin θ" : "d_normal (mm), tip at entry";
    heatMap->setData(data);
    QVector<QPointF> sols;
    for (const AlignmentSolution& s : alignmentSolutions(scenario.robot, plan)) sols.push_back({s.alphaDeg, s.betaDeg});
    heatMap->setMarkers(sols, "solutions");
    plots->setTitle(PlotsWidget::Heuristic, kind == HeuristicKind::Cross ? "Heuristic (sin θ)" : "Heuristic (d_normal, mm)");
}

void MainWindow::Impl::refreshTrueAxes() {
    Scene& scene = view->scene();
    // The stage axes are directions only: draw them beside the entry, on the skin, where the
    // user looks, not at the robot's base (which may coincide with the tracker axes).
    const Vector3d n0 = scenario.plan.entryMm - scenario.plan.targetMm;
    const Vector3d n = n0.norm() > 0 ? Vector3d(n0.normalized()) : Vector3d::UnitZ();
    const Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
    const Vector3d origin = scenario.plan.entryMm + 70.0 * e1 + 45.0 * e2 + 10.0 * n;
    if (const GroundTruth* t = hub.truth()) scene.setTrueStageAxes(t->stageMatrix(), origin);
    else scene.clearTrueStageAxes();
    if (cal.stage) scene.setCalibratedStageAxes(cal.stage->matrix, origin);
    else if (calibration->idealSelected() && hub.truth()) scene.setCalibratedStageAxes(hub.truth()->stageMatrix(), origin);
    else scene.clearCalibratedStageAxes();
    scene.setTrueStageAxesVisible(trueAxesAction->isChecked());
    view->requestRender();
}

// ---- devices ----------------------------------------------------------------------------

QString MainWindow::connectDevices() {
    if (d->runner.busy()) return "busy";
    if (!d->haveScenario) return "no scenario loaded";
    const std::string trackerUrl = d->devices->trackerUrl().toStdString();
    const std::string robotUrl = d->devices->robotUrl().toStdString();
    if (DeviceHub::isSimulatorUrl(trackerUrl) && DeviceHub::isSimulatorUrl(robotUrl)) {
        const std::string err = d->hub.connect(trackerUrl, robotUrl, d->scenario);
        if (!err.empty()) return d->connectFailed(q(err));
        d->connected();
        return {};
    }
    if (DeviceHub::isSimulatorUrl(trackerUrl) != DeviceHub::isSimulatorUrl(robotUrl))
        return d->connectFailed("the tracker and the robot must both be sim, or both igtl:// devices");
    // Network devices: connecting may take up to their timeouts, so it runs off the GUI thread.
    d->hub.disconnect();
    d->devices->setConnected(false);
    d->devices->setTrackerStatus(StatusIndicator::Level::Warning, "connecting...");
    d->devices->setRobotStatus(StatusIndicator::Level::Warning, "connecting...");
    d->logInfo(QString("Connecting to %1 and %2...").arg(q(trackerUrl), q(robotUrl)));
    d->setBusyUi(true);
    d->runner.startBackground(
        [this, trackerUrl, robotUrl]() -> std::function<void()> {
            try {
                auto opened = std::make_shared<NetworkDevices>(DeviceHub::openNetworkDevices(trackerUrl, robotUrl));
                return [this, opened] {
                    d->setBusyUi(false);
                    d->hub.adopt(std::move(*opened));
                    d->connected();
                };
            } catch (const std::exception& e) {
                const QString why = q(e.what());
                return [this, why] {
                    d->setBusyUi(false);
                    d->connectFailed(why);
                };
            }
        },
        nullptr);
    return {};
}

QString MainWindow::Impl::connectFailed(const QString& why) {
    devices->setConnected(false);
    devices->setTrackerStatus(StatusIndicator::Level::Error, "not connected");
    devices->setRobotStatus(StatusIndicator::Level::Error, "not connected");
    trackerIndicator->setStatus(StatusIndicator::Level::Error, "Tracker: not connected");
    logError("Cannot connect: " + why);
    w->statusBar()->showMessage("Cannot connect: " + why, 8000);
    calibration->setIdealAvailable(false);
    updateReadiness();
    emit w->devicesConnected(false, why);
    return why;
}

void MainWindow::Impl::connected() {
    hub.setPlaybackSpeed(devices->speed());
    hub.setInsertionGate(insertionGate());
    devices->setConnected(true);
    devices->setTrackerStatus(StatusIndicator::Level::Ok, "connected: " + q(hub.tracker()->toolName()));
    devices->setRobotStatus(StatusIndicator::Level::Ok, "enabled");
    trackerIndicator->setStatus(StatusIndicator::Level::Ok, "Tracker: connected");
    calibration->setIdealAvailable(hub.simulated());
    logInfo("Connected: " + q(hub.description()));
    drawnTip = Vector3d::Constant(NAN);
    refreshTrueAxes();
    updateReadiness();
    emit w->devicesConnected(true, {});
}

void MainWindow::Impl::drawDevices() {
    Scene& scene = view->scene();
    Vector3d tip, base;
    bool have = false;
    if (const GroundTruth* t = hub.truth()) {
        tip = t->tipInTracker();
        base = t->baseInTracker();
        scene.setSensorPose(t->sensorToTracker());
        scene.setRcmPoint(t->rcmToTracker().translation());
        have = true;
    } else if (hub.tracker() && cal.toolReady()) {
        if (auto s = hub.tracker()->lastSample(); s && s->status == ToolStatus::Ok) {
            const ToolCalibration tool = cal.tool();
            const double depth = haveLastEvent ? lastEvent.depthCommandedMm : 0.0;
            tip = tool.tipInTracker(s->sensorToTracker) + depth * (s->sensorToTracker.linear() * tool.axisInSensor());
            base = tool.baseInTracker(s->sensorToTracker) + depth * (s->sensorToTracker.linear() * tool.axisInSensor());
            scene.setSensorPose(s->sensorToTracker);
            have = true;
        }
    }
    if (!have) {
        if (!hub.connected()) {
            scene.clearNeedle();
            scene.clearSensor();
            scene.clearRcmPoint();
        }
        return;
    }
    if (tip != drawnTip || base != drawnBase) {
        scene.setNeedle(tip, base);
        drawnTip = tip;
        drawnBase = base;
        view->requestRender();
    }
}

// ---- the display tick -------------------------------------------------------------------

void MainWindow::Impl::onDisplayTick() {
    if (runner.job() == RunController::Job::Run)
        for (const StepEvent& e : runner.takeEvents()) applyEvent(e);
    drawDevices();
    if (MonitoredTracker* t = hub.tracker()) {
        if (auto s = t->lastSample()) {
            StatusIndicator::Level level = StatusIndicator::Level::Error;
            QString text = toString(s->status);
            if (s->status == ToolStatus::Ok) {
                level = StatusIndicator::Level::Ok;
                text = "OK";
            } else if (s->status == ToolStatus::OutOfView) {
                level = StatusIndicator::Level::Warning;
                text = "out of view";
            }
            trackerIndicator->setStatus(level, "Tracker: " + text);
            devices->setTrackerStatus(level, text);
        }
    }
    if (GuardedRobot* r = hub.robot())
        devices->setRobotStatus(r->state() == DeviceState::Enabled ? StatusIndicator::Level::Ok
                                : r->state() == DeviceState::Fault ? StatusIndicator::Level::Error
                                                                   : StatusIndicator::Level::Warning,
                                toString(r->state()));
    if (calibrating >= 0) {
        long long n = 0;
        if (SimulatedWorld* world = hub.world()) n = world->samplesDrawn();
        else if (hub.tracker()) n = hub.tracker()->samples();
        const int pct = int(std::min<long long>(99, 100 * (n - calibrationSamples0) / std::max(1, calibrationExpected)));
        calibration->setProgress(CalibrationPanel::Kind(calibrating), pct);
        if (const Clock* c = hub.clock()) timeLabel->setText(QString("t = %1 s").arg(c->nowS(), 0, 'f', 2));
    }
}

void MainWindow::Impl::applyEvent(const StepEvent& e) {
    ++eventsShown;
    const int motions = e.steps.rotation + e.steps.translation + e.steps.insertion;
    // Plots: one point per reading, against the robot's motion count.
    if (e.action == "read" || e.finished) {
        const double angle = e.haveTruth ? e.trueAngleErrorDeg
                             : e.haveMeasurement ? angleErrorDeg(e.measuredDirection, runPlan) : NAN;
        // Tip to entry means nothing once the needle goes in: the plot stops there (the view
        // shows the depth instead).
        const bool inserting = e.steps.insertion > 0 || e.depthCommandedMm > 0;
        const double dist = inserting ? NAN
                            : e.haveTruth ? e.trueTipToEntryMm
                            : e.haveMeasurement ? (e.measuredTipMm - runPlan.entryMm).norm() : NAN;
        plots->addSample(motions, e.heuristicValue, angle, dist);
    }
    if (e.action == "rotate") heatMap->appendPathPoint({startAlphaDeg + e.alphaCommandedDeg, startBetaDeg + e.betaCommandedDeg});
    if (motions != lastMotions) {
        const Vector3d tip = e.haveTruth ? e.trueTipMm : e.measuredTipMm;
        if (e.haveTruth || e.haveMeasurement) view->scene().appendTrailPoint(tip);
        lastMotions = motions;
    }
    if (e.depthCommandedMm > 0 || e.phase == "insert") view->scene().setInsertion(e.depthCommandedMm, runPlan.depthMm());
    lastEvent = e;
    haveLastEvent = true;
    updateStatusFromEvent(e);
    view->requestRender();
}

void MainWindow::Impl::updateStatusFromEvent(const StepEvent& e) {
    const QString state = e.finished ? QString("Finished: %1").arg(toString(e.status))
                                     : QString("%1: %2 (%3)").arg(runner.paused() ? "Paused" : "Running", q(e.phase), q(e.action));
    showState(state);
    stepsLabel->setText(QString("steps: %1 rotation · %2 translation · %3 insertion")
                            .arg(e.steps.rotation).arg(e.steps.translation).arg(e.steps.insertion));
    timeLabel->setText(QString("t = %1 s").arg(e.simTimeS, 0, 'f', 2));
    QString text = QString("%1 · %2\nphase: %3   step %4")
                       .arg(workflowLabel(runParams.workflow), q(toString(runParams.strategy)), q(e.phase))
                       .arg(e.steps.rotation + e.steps.translation + e.steps.insertion);
    if (e.haveTruth) {
        text += QString("\nangle error %1°").arg(e.trueAngleErrorDeg, 0, 'f', 2);
        if (e.steps.insertion == 0) text += QString("   tip to entry %1 mm").arg(e.trueTipToEntryMm, 0, 'f', 2);
        else text += QString("   tip to target %1 mm").arg((e.trueTipMm - runPlan.targetMm).norm(), 0, 'f', 2);
    }
    view->scene().setStatusText(text.toStdString());
}

// ---- runs -------------------------------------------------------------------------------

QString MainWindow::startRun() {
    auto refuse = [this](const QString& why) {
        d->workflow->setRunBlockedReason(why);
        d->logWarn("Run refused: " + why);
        return why;
    };
    if (d->runner.busy()) return refuse("a run or calibration is already under way");
    if (!d->haveScenario || !d->planning->hasPlan()) return refuse("no plan: set an entry and a target first");
    if (!d->hub.connected()) return refuse("devices not connected (Devices: Connect)");
    if (!d->calibration->isReady()) return refuse(d->calibration->missingText());
    const Plan plan = d->currentPlan();
    if (const std::string reach = planReachProblem(d->scenario.robot, plan); !reach.empty()) return refuse(q(reach));

    RunParameters p;
    const auto wf = workflowFromString(d->workflow->workflow().toStdString());
    const auto st = strategyFromString(d->workflow->strategy().toStdString());
    const auto he = heuristicFromString(d->workflow->heuristic().toStdString());
    if (!wf || !st || !he) return refuse("choose a workflow, a strategy and a heuristic");
    p.workflow = *wf;
    p.strategy = *st;
    p.heuristic = *he;
    const QMap<QString, double> values = d->workflow->parameterValues();
    for (auto it = values.begin(); it != values.end(); ++it) {
        const std::string err = setParameter(p, it.key().toStdString(), it.value());
        if (!err.empty()) return refuse(q(err));
    }
    p.insert = d->workflow->insertAfterAlignment();
    if (const std::string err = validate(p); !err.empty()) return refuse(q(err));

    // A fresh simulated world for each run, as `vrcm run` has, unless told otherwise.
    if (d->hub.simulated() && d->devices->restartEachRun()) {
        const std::string err = d->hub.restartSimulation(d->scenario);
        if (!err.empty()) return refuse(q(err));
        d->hub.setPlaybackSpeed(d->devices->speed());
    }
    GuardedRobot* robot = d->hub.robot();
    if (robot->state() == DeviceState::Connected) robot->request(DeviceRequest::Enable);
    robot->newRun();
    if (d->scripted || !d->workflow->confirmInsertion()) d->hub.setInsertionGate({});
    else d->hub.setInsertionGate(d->insertionGate());

    RunController::RunSetup setup;
    setup.tracker = d->hub.tracker();
    setup.robot = robot;
    setup.plan = plan;
    setup.params = p;
    setup.truth = d->hub.truth();
    setup.clock = d->hub.clock();
    setup.scenario = d->scenario.name;
    if (d->calibration->idealSelected()) {
        const CalibrationSet ideal = idealCalibrations(*d->hub.truth());
        setup.tool = ideal.tool;
        setup.stage = ideal.stage;
        d->runCalibrationName = "ideal";
    } else {
        setup.tool = d->cal.tool();
        setup.stage = *d->cal.stage;
        d->runCalibrationName = "calibrated";
    }
    d->runPlan = plan;
    d->runParams = p;
    if (const GroundTruth* t = d->hub.truth()) {
        d->startAlphaDeg = t->joints().alphaDeg;
        d->startBetaDeg = t->joints().betaDeg;
    } else {
        d->startAlphaDeg = d->scenario.robot.rotationStage.startAlphaDeg;
        d->startBetaDeg = d->scenario.robot.rotationStage.startBetaDeg;
    }
    d->plots->clear();
    d->heatMap->clearPath();
    d->heatMap->appendPathPoint({d->startAlphaDeg, d->startBetaDeg});
    d->view->scene().clearTrail();
    d->view->scene().clearInsertion();
    d->eventsShown = 0;
    d->lastMotions = -1;
    d->haveLastEvent = false;
    d->estop->setLatched(false);
    d->workflow->setRunBlockedReason({});
    if (!d->runner.startRun(setup)) return refuse("the controller is busy");
    ++d->runIndex;
    d->setBusyUi(true);
    d->workflow->setRunState(WorkflowPanel::RunState::Running);
    d->showState("Running");
    d->logInfo(QString("Run %1: %2 / %3 / %4 on '%5' (%6 calibration).")
                   .arg(d->runIndex)
                   .arg(workflowLabel(p.workflow), q(toString(p.strategy)), q(toString(p.heuristic)), q(d->scenario.name),
                        d->runCalibrationName));
    return {};
}

bool MainWindow::running() const { return d->runner.job() == RunController::Job::Run; }

void MainWindow::emergencyStop() {
    d->estopMotions = d->hub.robot() ? d->hub.robot()->motionsCompleted() : 0;
    d->runner.emergencyStop();
    if (GuardedRobot* r = d->hub.robot()) r->stop();
    if (d->insertionBox) d->insertionBox->close();
    d->estop->setLatched(true);
    d->showState("E-STOP");
    d->logError("E-STOP pressed: robot halted.");
    statusBar()->showMessage("E-STOP: the robot is halted. Run again to re-enable it.", 10000);
}

void MainWindow::Impl::askInsertion() {
    if (runner.job() != RunController::Job::Run || !hub.robot() || !hub.robot()->waitingForInsertion()) return;
    auto* box = new QMessageBox(QMessageBox::Question, "Insert the needle?",
                                QString("The needle is aligned at the entry.\nInsert %1 mm to the target?")
                                    .arg(runPlan.depthMm(), 0, 'f', 1),
                                QMessageBox::Yes | QMessageBox::No, w);
    box->setObjectName("insertionConfirmation");
    box->setModal(false);  // the E-STOP stays reachable
    box->setAttribute(Qt::WA_DeleteOnClose);
    box->button(QMessageBox::Yes)->setText("Insert");
    box->button(QMessageBox::No)->setText("Do not insert");
    QObject::connect(box, &QMessageBox::finished, w, [this, box](int) {
        const bool yes = box->clickedButton() == box->button(QMessageBox::Yes);
        if (GuardedRobot* r = hub.robot()) r->answerInsertion(yes);
        logInfo(yes ? "Insertion confirmed." : "Insertion declined.");
    });
    insertionBox = box;
    showState("Waiting: confirm insertion");
    box->show();
}

void MainWindow::Impl::onRunFinished(const RunResult& r) {
    for (const StepEvent& e : runner.takeEvents()) applyEvent(e);
    if (insertionBox) insertionBox->close();
    ResultRow row;
    row.when = QTime::currentTime().toString("HH:mm:ss");
    row.scenario = q(r.scenario);
    row.workflow = toString(r.workflow);
    row.strategy = toString(r.strategy);
    row.heuristic = toString(r.heuristic);
    row.calibration = runCalibrationName;
    row.status = toString(r.status);
    row.message = q(r.message);
    row.converged = r.converged;
    row.rotation = r.steps.rotation;
    row.translation = r.steps.translation;
    row.insertion = r.steps.insertion;
    row.coarseRotation = r.steps.coarseRotation;
    row.haveTruth = r.haveTruth;
    row.initialAngleErrorDeg = r.initialAngleErrorDeg;
    row.initialTargetDisplacementMm = r.initialTargetDisplacementMm;
    row.angleErrorDeg = r.finalAngleErrorDeg;
    row.entryErrorMm = r.finalEntryErrorMm;
    row.targetDisplacementMm = r.finalTargetDisplacementMm;
    row.simTimeS = r.simTimeS;
    row.computeTimeMs = r.computeTimeMs;
    results->addResult(row);
    plots->flush();
    const bool ok = r.status == RunStatus::Ok;
    QString summary = QString("Run %1 %2: %3 rotation, %4 translation, %5 insertion steps")
                          .arg(runIndex)
                          .arg(toString(r.status))
                          .arg(r.steps.rotation)
                          .arg(r.steps.translation)
                          .arg(r.steps.insertion);
    if (r.haveTruth)
        summary += QString("; angle error %1°, target displacement %2 mm").arg(r.finalAngleErrorDeg, 0, 'f', 2).arg(r.finalTargetDisplacementMm, 0, 'f', 2);
    if (!r.message.empty() && !ok) summary += " (" + q(r.message) + ")";
    (ok ? log->append(LogWidget::Level::Info, summary) : log->append(LogWidget::Level::Warning, summary));
    showState(QString("Idle (last run: %1)").arg(toString(r.status)));
    w->statusBar()->showMessage(QString("Run %1: %2").arg(runIndex).arg(toString(r.status)), 10000);
    setBusyUi(false);
    if (!scripted) modules->setCurrentWidget(results);
    view->requestRender();
    emit w->runFinished(r);
    if (scripted) {
        autorunStage = 100;
        const int code = ok ? 0 : r.status == RunStatus::BadInput ? 2 : 1;
        w->showModule(autorunOptions.module.isEmpty() ? QString("Results") : autorunOptions.module);
        QTimer::singleShot(150, w, [this, code] {
            plots->flush();
            view->renderNow();
            int rc = code;
            if (!autorunOptions.screenshot.isEmpty() && !w->saveScreenshot(autorunOptions.screenshot)) rc = 2;
            emit w->autorunFinished(rc);
        });
    }
}

void MainWindow::Impl::setBusyUi(bool busy) {
    planning->setEditingEnabled(!busy);
    view->setEditingEnabled(!busy);
    devices->setEditingEnabled(!busy);
    calibration->setEditingEnabled(!busy);
    if (!busy) workflow->setRunState(WorkflowPanel::RunState::Idle);
}

void MainWindow::Impl::updateReadiness() {
    QString why;
    if (!hub.connected()) why = "Devices not connected (Devices: Connect).";
    else if (!calibration->isReady()) why = calibration->missingText();
    if (runner.job() == RunController::Job::None) workflow->setRunBlockedReason(why);
}

// ---- calibrations -----------------------------------------------------------------------

void MainWindow::Impl::runCalibration(CalibrationPanel::Kind kind) {
    if (runner.busy()) return;
    if (!hub.connected()) {
        calibration->setResult(kind, "<span style='color:#c02020'>Connect the devices first (Devices panel).</span>", false);
        return;
    }
    if (kind == CalibrationPanel::Spin && !cal.tipForSpin()) {
        calibration->setResult(kind, "<span style='color:#c02020'>Run the pivot calibration first: the spin "
                                     "calibration orients the axis with the tip.</span>", false);
        return;
    }
    SimulatedWorld* world = hub.world();
    MonitoredTracker* tracker = hub.tracker();
    GuardedRobot* robot = hub.robot();
    if (robot->state() == DeviceState::Connected) robot->request(DeviceRequest::Enable);
    const GroundTruth* truth = hub.truth();
    const SimulatedCalibrationOptions opts;
    calibrating = kind;
    calibrationSamples0 = world ? world->samplesDrawn() : tracker->samples();
    calibrationExpected = kind == CalibrationPanel::Pivot ? opts.pivotPoses
                          : kind == CalibrationPanel::Spin ? opts.spinPoses
                                                           : 7 * opts.stage.samplesPerStation;
    calibration->setRunning(kind, true);
    setBusyUi(true);
    showState(QString("Calibrating: %1").arg(CalibrationPanel::kindName(kind)));
    logInfo(QString("%1 calibration started.").arg(CalibrationPanel::kindName(kind)));
    const Vector3d tip = cal.tipForSpin().value_or(Vector3d::Zero());
    auto finish = [this, kind](QString html, bool ok, std::function<void()> store) {
        return [this, kind, html, ok, store] {
            calibrating = -1;
            if (ok) store();
            calibration->setResult(kind, html, ok);
            setBusyUi(false);
            showState("Idle");
            logInfo(QString("%1 calibration %2.").arg(CalibrationPanel::kindName(kind), ok ? "done: review and accept it" : "refused"));
            emit w->calibrationFinished(kind, ok);
            if (scripted) autorunNext();
        };
    };
    runner.startBackground(
        [=]() -> std::function<void()> {
            if (kind == CalibrationPanel::Pivot) {
                const PivotProcedureResult r = world ? simulatePivotCalibration(*world, opts) : runPivotCalibration(*tracker, opts.pivotPoses);
                return finish(q(pivotReportHtml(r, truth)), r.fit.ok, [this, r] { cal.pendingTip = r.fit.tipInSensorMm; });
            }
            if (kind == CalibrationPanel::Spin) {
                const SpinProcedureResult r = world ? simulateSpinCalibration(*world, tip, opts) : runSpinCalibration(*tracker, tip, opts.spinPoses);
                return finish(q(spinReportHtml(r, truth)), r.fit.ok, [this, r] { cal.pendingAxis = r.fit.axisInSensor; });
            }
            const StageProcedureResult r = world ? simulateStageCalibration(*world, opts) : runStageAxisCalibration(*tracker, *robot, opts.stage);
            return finish(q(stageReportHtml(r, truth)), r.fit.ok, [this, r] { cal.pendingStage = makeStageCalibration(r.fit); });
        },
        robot);
}

void MainWindow::Impl::onCalibrationAccepted(CalibrationPanel::Kind kind) {
    if (kind == CalibrationPanel::Pivot && cal.pendingTip) cal.tip = cal.pendingTip;
    if (kind == CalibrationPanel::Spin && cal.pendingAxis) cal.axis = cal.pendingAxis;
    if (kind == CalibrationPanel::Stage && cal.pendingStage) cal.stage = cal.pendingStage;
    logInfo(QString("%1 calibration accepted.").arg(CalibrationPanel::kindName(kind)));
    refreshTrueAxes();
    updateReadiness();
}

void MainWindow::Impl::onCalibrationDiscarded(CalibrationPanel::Kind kind) {
    if (kind == CalibrationPanel::Pivot) cal.tip = cal.pendingTip = std::nullopt;
    if (kind == CalibrationPanel::Spin) cal.axis = cal.pendingAxis = std::nullopt;
    if (kind == CalibrationPanel::Stage) {
        cal.stage = std::nullopt;
        cal.pendingStage = std::nullopt;
    }
    logInfo(QString("%1 calibration discarded.").arg(CalibrationPanel::kindName(kind)));
    refreshTrueAxes();
    updateReadiness();
}

// ---- scripted mode ----------------------------------------------------------------------

void MainWindow::autorun(const Autorun& options) {
    d->scripted = true;
    d->autorunOptions = options;
    d->autorunStage = 0;
    QString bad;
    if (!d->workflow->setWorkflow(options.workflow)) bad = "--workflow: unknown workflow '" + options.workflow + "' (align-move, virtual-rcm, hybrid)";
    else if (!d->workflow->setStrategy(options.strategy)) bad = "--strategy: unknown strategy '" + options.strategy + "' (fixed, adaptive, jacobian)";
    else if (!d->workflow->setHeuristic(options.heuristic)) bad = "--heuristic: unknown heuristic '" + options.heuristic + "' (cross, distance)";
    if (!bad.isEmpty()) {
        d->autorunFail(bad, 2);
        return;
    }
    d->devices->setSpeed(options.speed);
    d->hub.setPlaybackSpeed(options.speed);
    d->workflow->setConfirmInsertion(false);
    auto proceed = [this] {
        const QString& c = d->autorunOptions.calibration;
        if (c == "ideal") {
            if (!d->hub.simulated()) {
                d->autorunFail("--calibration ideal: only with the simulator (sim devices)", 2);
                return;
            }
            d->calibration->setIdealSelected(true);
        } else if (c != "simulate") {
            const QString err = loadCalibration(c);
            if (!err.isEmpty()) {
                d->autorunFail("--calibration: " + err, 2);
                return;
            }
            d->autorunStage = 3;  // nothing to calibrate
        } else if (!d->hub.simulated()) {
            d->autorunFail("--calibration simulate: only with the simulator; give a calibration file", 2);
            return;
        }
        d->autorunNext();
    };
    if (d->hub.connected()) {
        proceed();
        return;
    }
    auto* once = new QObject(this);
    connect(this, &MainWindow::devicesConnected, once, [this, once, proceed](bool ok, const QString& why) {
        once->deleteLater();
        if (ok) proceed();
        else d->autorunFail("cannot connect: " + why, 2);
    });
    const QString err = connectDevices();
    if (!err.isEmpty() && err != "busy") return;  // devicesConnected(false) already reported it
}

void MainWindow::Impl::autorunNext() {
    // Stages: 0..2 calibrate pivot, spin, stage (accepting each), 3 run.
    if (autorunStage >= 100) return;
    if (autorunOptions.calibration == "simulate" && autorunStage < 3) {
        const auto kind = CalibrationPanel::Kind(autorunStage);
        if (calibration->state(kind) == CalibrationPanel::State::Pending) {
            if (!calibration->acceptButton(kind)->isEnabled()) {
                autorunFail(QString("%1 calibration refused").arg(CalibrationPanel::kindName(kind)), 1);
                return;
            }
            calibration->accept(kind);
            ++autorunStage;
        }
        if (autorunStage < 3) {
            modules->setCurrentWidget(calibration);
            runCalibration(CalibrationPanel::Kind(autorunStage));
            return;
        }
    }
    autorunStage = 3;
    modules->setCurrentWidget(workflow);
    const QString why = w->startRun();
    if (!why.isEmpty()) autorunFail(why, 2);
}

void MainWindow::Impl::autorunFail(const QString& why, int code) {
    autorunStage = 100;
    logError("Scripted run failed: " + why);
    std::fprintf(stderr, "vrcm-planner: %s\n", why.toLocal8Bit().constData());
    QTimer::singleShot(0, w, [this, code] {
        if (!autorunOptions.screenshot.isEmpty() && code != 2) w->saveScreenshot(autorunOptions.screenshot);
        emit w->autorunFinished(code);
    });
}

// ---- files ------------------------------------------------------------------------------

QString MainWindow::Impl::askSavePath(const QString& title, const QString& name, const QString& filter) {
    const QString path = QFileDialog::getSaveFileName(w, title, lastFolder.isEmpty() ? name : lastFolder + "/" + name, filter);
    if (!path.isEmpty()) lastFolder = QFileInfo(path).absolutePath();
    return path;
}

QString MainWindow::Impl::askOpenPath(const QString& title, const QString& filter) {
    const QString path = QFileDialog::getOpenFileName(w, title, lastFolder, filter);
    if (!path.isEmpty()) lastFolder = QFileInfo(path).absolutePath();
    return path;
}

namespace {
bool writeFile(const QString& path, const QByteArray& bytes, QString* error) {
    QSaveFile f(path);
    if (!f.open(QIODevice::WriteOnly) || f.write(bytes) != bytes.size() || !f.commit()) {
        *error = QString("cannot write %1: %2").arg(path, f.errorString());
        return false;
    }
    return true;
}
}  // namespace

void MainWindow::Impl::openScenarioFile() {
    const QString path = askOpenPath("Open scenario", "Scenario files (*.json);;All files (*)");
    if (path.isEmpty()) return;
    try {
        w->setScenario(loadScenario(path.toStdString()));
        w->statusBar()->showMessage("Loaded " + path, 5000);
    } catch (const std::exception& e) {
        logError(q(e.what()));
        QMessageBox::warning(w, "Cannot open scenario", q(e.what()));
    }
}

void MainWindow::Impl::saveScenarioFile() {
    if (!haveScenario) return;
    const QString path = askSavePath("Save scenario", q(scenario.name) + ".json", "Scenario files (*.json)");
    if (path.isEmpty()) return;
    QString err;
    if (!writeFile(path, QByteArray::fromStdString(scenarioToJson(scenario)), &err)) logError(err);
    else logInfo("Scenario saved to " + path);
}

void MainWindow::Impl::loadPlanFile() {
    const QString path = askOpenPath("Load plan", "Plan or scenario files (*.json);;All files (*)");
    if (path.isEmpty()) return;
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly)) {
        planning->showMessage("Cannot read " + path, true);
        return;
    }
    const QJsonDocument doc = QJsonDocument::fromJson(f.readAll());
    QJsonObject o = doc.object();
    if (o.contains("plan")) o = o["plan"].toObject();  // a scenario file: take its plan
    Vector3d e, t;
    if (!readVec(o["entry_mm"], e) || !readVec(o["target_mm"], t)) {
        planning->showMessage(QFileInfo(path).fileName() + ": expected entry_mm and target_mm, three numbers each", true);
        return;
    }
    if (planning->requestPlan(e, t, "Load plan")) logInfo("Plan loaded from " + path);
}

void MainWindow::Impl::savePlanFile() {
    if (!planning->hasPlan()) return;
    const QString path = askSavePath("Save plan", "plan.json", "Plan files (*.json)");
    if (path.isEmpty()) return;
    const QJsonObject o{{"entry_mm", jsonVec(planning->entry())}, {"target_mm", jsonVec(planning->target())}};
    QString err;
    if (!writeFile(path, QJsonDocument(o).toJson(QJsonDocument::Indented), &err)) logError(err);
    else logInfo("Plan saved to " + path);
}

void MainWindow::Impl::loadCalibrationFile() {
    const QString path = askOpenPath("Load calibration", "Calibration files (*.json);;All files (*)");
    if (path.isEmpty()) return;
    const QString err = w->loadCalibration(path);
    if (!err.isEmpty()) QMessageBox::warning(w, "Cannot load calibration", err);
}

QString MainWindow::loadCalibration(const QString& path) {
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly)) {
        const QString err = QString("cannot read %1: %2").arg(path, f.errorString());
        d->logError(err);
        return err;
    }
    CalibrationStore loaded = d->cal;
    const Status bad = loaded.loadJson(f.readAll().toStdString());
    if (!bad) {
        const QString err = QFileInfo(path).fileName() + ": " + q(bad.message());
        d->logError(err);
        return err;
    }
    d->cal = loaded;
    if (d->cal.tip) d->calibration->setAccepted(CalibrationPanel::Pivot, q(acceptedToolHtml(d->cal)));
    if (d->cal.axis) d->calibration->setAccepted(CalibrationPanel::Spin, q(acceptedToolHtml(d->cal)));
    if (d->cal.stage) d->calibration->setAccepted(CalibrationPanel::Stage, q(acceptedStageHtml(*d->cal.stage, d->hub.truth())));
    d->calibration->setIdealSelected(false);
    d->logInfo("Calibration loaded from " + path);
    d->refreshTrueAxes();
    d->updateReadiness();
    return {};
}

void MainWindow::Impl::saveCalibrationFile() {
    if (!cal.tip && !cal.axis && !cal.stage) {
        logWarn("No accepted calibration to save.");
        return;
    }
    const QString path = askSavePath("Save calibration", "calibration.json", "Calibration files (*.json)");
    if (path.isEmpty()) return;
    QString err;
    if (!writeFile(path, QByteArray::fromStdString(cal.toJson()), &err)) logError(err);
    else logInfo("Calibration saved to " + path);
}

void MainWindow::Impl::exportResults(bool json) {
    if (results->rows().isEmpty()) {
        logWarn("No results to export yet.");
        return;
    }
    const QString path = askSavePath(json ? "Export results (JSON)" : "Export results (CSV)",
                                     json ? "results.json" : "results.csv", json ? "JSON (*.json)" : "CSV (*.csv)");
    if (path.isEmpty()) return;
    QString err;
    if (!(json ? results->writeJson(path, &err) : results->writeCsv(path, &err))) logError(err);
    else logInfo("Results exported to " + path);
}

void MainWindow::Impl::saveViewImage() {
    const QString path = askSavePath("Save 3D view", "view.png", "PNG (*.png)");
    if (path.isEmpty()) return;
    if (!view->captureScene().save(path, "PNG")) logError("Cannot write " + path);
    else logInfo("3D view saved to " + path);
}

void MainWindow::Impl::savePlotsImage() {
    const QString path = askSavePath("Save plots", "plots.png", "PNG (*.png)");
    if (path.isEmpty()) return;
    plots->flush();
    if (!plots->grab().save(path, "PNG")) logError("Cannot write " + path);
    else logInfo("Plots saved to " + path);
}

bool MainWindow::saveScreenshot(const QString& path) {
    d->plots->flush();
    d->view->renderNow();
    const QPixmap pixmap = grab();
    QSaveFile f(path);
    if (!f.open(QIODevice::WriteOnly) || !pixmap.save(&f, "PNG") || !f.commit()) {
        statusBar()->showMessage("Could not write " + path, 5000);
        d->logError("Could not write " + path);
        return false;
    }
    statusBar()->showMessage("Saved " + path, 5000);
    return true;
}

// ---- accessors --------------------------------------------------------------------------

ViewWidget* MainWindow::view() const { return d->view; }
DevicesPanel* MainWindow::devicesPanel() const { return d->devices; }
PlanningPanel* MainWindow::planningPanel() const { return d->planning; }
CalibrationPanel* MainWindow::calibrationPanel() const { return d->calibration; }
WorkflowPanel* MainWindow::workflowPanel() const { return d->workflow; }
ResultsPanel* MainWindow::resultsPanel() const { return d->results; }
PlotsWidget* MainWindow::plots() const { return d->plots; }
HeatMapWidget* MainWindow::heatMap() const { return d->heatMap; }
EStopButton* MainWindow::estopButton() const { return d->estop; }
LogWidget* MainWindow::log() const { return d->log; }
StatusIndicator* MainWindow::trackerStatus() const { return d->trackerIndicator; }
DeviceHub& MainWindow::devices() const { return d->hub; }
RunController& MainWindow::controller() const { return d->runner; }
QString MainWindow::controllerStateText() const { return d->stateLabel->text(); }
QString MainWindow::stepCountsText() const { return d->stepsLabel->text(); }
QString MainWindow::simTimeText() const { return d->timeLabel->text(); }
long long MainWindow::motionsCompletedAtEstop() const { return d->estopMotions; }
int MainWindow::eventsShown() const { return d->eventsShown; }

void MainWindow::showModule(const QString& name) {
    for (int i = 0; i < d->modules->count(); ++i)
        if (d->modules->itemText(i) == name) d->modules->setCurrentIndex(i);
}

void MainWindow::closeEvent(QCloseEvent* event) {
    if (d->runner.busy()) {
        d->runner.emergencyStop();
        d->logWarn("Closing during a run: E-STOP.");
    }
    QSettings settings;
    settings.setValue("geometry", saveGeometry());
    settings.setValue("windowState", saveState());
    settings.setValue("bottomSplit", d->bottomSplit->saveState());
    settings.setValue("lastFolder", d->lastFolder);
    settings.setValue("workflow", d->workflow->workflow());
    settings.setValue("strategy", d->workflow->strategy());
    settings.setValue("heuristic", d->workflow->heuristic());
    settings.setValue("confirmInsertion", d->scripted ? settings.value("confirmInsertion", true).toBool()
                                                      : d->workflow->confirmInsertion());
    if (!d->scripted) settings.setValue("speed", d->devices->speed());
    settings.setValue("showTrueStageAxes", d->trueAxesAction->isChecked());
    settings.setValue("parametersShown", d->workflow->parametersShown());
    settings.setValue("module", d->modules->currentIndex());
    event->accept();
}

}  // namespace vrcm
