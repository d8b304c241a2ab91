#include "app/MainWindow.h"

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QSettings>
#include <QStatusBar>
#include <QToolBox>
#include <QVBoxLayout>

#include "devices/ScenarioFile.h"
#include "render/Scene.h"
#include "widgets/ViewWidget.h"

namespace vrcm {

namespace {
QString formatPoint(const Vector3d& p) {
    return QString("(%1, %2, %3) mm").arg(p.x(), 0, 'f', 1).arg(p.y(), 0, 'f', 1).arg(p.z(), 0, 'f', 1);
}
}  // namespace

struct MainWindow::Impl {
    ViewWidget* view = nullptr;
    QToolBox* modules = nullptr;
    QLabel* scenarioName = nullptr;
    QLabel* entry = nullptr;
    QLabel* target = nullptr;
    QLabel* depth = nullptr;
    QLabel* statusScenario = nullptr;
    QString lastFolder;
};

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent), d(std::make_unique<Impl>()) {
    setWindowTitle("vrcm planner - Virtual RCM needle placement");
    d->view = new ViewWidget(this);
    setCentralWidget(d->view);

    // Module panel (left), Slicer style.
    auto* dock = new QDockWidget("Modules", this);
    dock->setObjectName("ModulesDock");
    dock->setFeatures(QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetFloatable);
    d->modules = new QToolBox(dock);
    d->modules->setMinimumWidth(300);

    auto* planning = new QWidget;
    auto* form = new QFormLayout(planning);
    d->scenarioName = new QLabel("-");
    d->entry = new QLabel("-");
    d->target = new QLabel("-");
    d->depth = new QLabel("-");
    for (QLabel* l : {d->scenarioName, d->entry, d->target, d->depth})
        l->setTextInteractionFlags(Qt::TextSelectableByMouse);
    form->addRow("Scenario:", d->scenarioName);
    form->addRow("Entry:", d->entry);
    form->addRow("Target:", d->target);
    form->addRow("Depth:", d->depth);
    d->modules->addItem(planning, "Planning");
    dock->setWidget(d->modules);
    addDockWidget(Qt::LeftDockWidgetArea, dock);

    // Menus.
    QMenu* file = menuBar()->addMenu("&File");
    QAction* open = file->addAction("&Open scenario...", this, &MainWindow::openScenario);
    open->setShortcut(QKeySequence::Open);
    QAction* shot = file->addAction("Save &screenshot...", this, &MainWindow::saveScreenshotInteractive);
    shot->setShortcut(QKeySequence("Ctrl+Shift+S"));
    file->addSeparator();
    QAction* quit = file->addAction("&Quit", this, &QWidget::close);
    quit->setShortcut(QKeySequence::Quit);
    QMenu* viewMenu = menuBar()->addMenu("&View");
    QAction* reset = viewMenu->addAction("&Reset camera", this, [this] {
        d->view->scene().resetCamera();
        d->view->renderNow();
    });
    reset->setShortcut(QKeySequence("Ctrl+R"));
    viewMenu->addAction(dock->toggleViewAction());

    d->statusScenario = new QLabel;
    statusBar()->addPermanentWidget(d->statusScenario);
    statusBar()->showMessage("Ready");

    QSettings settings;
    d->lastFolder = settings.value("lastFolder").toString();
    if (!restoreGeometry(settings.value("geometry").toByteArray())) resize(1280, 800);
    restoreState(settings.value("windowState").toByteArray());
}

MainWindow::~MainWindow() = default;

ViewWidget* MainWindow::view() const { return d->view; }

void MainWindow::setScenario(const Scenario& s) {
    d->scenarioName->setText(QString::fromStdString(s.name));
    d->entry->setText(formatPoint(s.plan.entryMm));
    d->target->setText(formatPoint(s.plan.targetMm));
    d->depth->setText(QString("%1 mm").arg((s.plan.targetMm - s.plan.entryMm).norm(), 0, 'f', 1));
    d->statusScenario->setText(QString("Scenario: %1").arg(QString::fromStdString(s.name)));
    d->view->scene().setPlan(s.plan.entryMm, s.plan.targetMm);
    d->view->scene().resetCamera();
    d->view->renderNow();
}

void MainWindow::openScenario() {
    const QString path = QFileDialog::getOpenFileName(this, "Open scenario", d->lastFolder,
                                                      "Scenario files (*.json);;All files (*)");
    if (path.isEmpty()) return;
    d->lastFolder = QFileInfo(path).absolutePath();
    try {
        setScenario(loadScenario(path.toStdString()));
        statusBar()->showMessage("Loaded " + path, 5000);
    } catch (const std::exception& e) {
        QMessageBox::warning(this, "Cannot open scenario", QString::fromStdString(e.what()));
    }
}

bool MainWindow::saveScreenshot(const QString& path) {
    d->view->renderNow();
    const QPixmap pixmap = grab();
    if (!pixmap.save(path, "PNG")) {
        statusBar()->showMessage("Could not write " + path, 5000);
        return false;
    }
    statusBar()->showMessage("Saved " + path, 5000);
    return true;
}

void MainWindow::saveScreenshotInteractive() {
    const QString path = QFileDialog::getSaveFileName(this, "Save screenshot",
                                                      d->lastFolder + "/vrcm.png", "PNG (*.png)");
    if (path.isEmpty()) return;
    d->lastFolder = QFileInfo(path).absolutePath();
    saveScreenshot(path);
}

void MainWindow::closeEvent(QCloseEvent* event) {
    QSettings settings;
    settings.setValue("geometry", saveGeometry());
    settings.setValue("windowState", saveState());
    settings.setValue("lastFolder", d->lastFolder);
    event->accept();
}

}  // namespace vrcm
