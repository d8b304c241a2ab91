#pragma once
// The planning and control station's main window, in the 3D Slicer manner: a module panel on
// the left, the 3D view in the centre, a status bar. Geometry, dock layout and the last-used
// folder persist in QSettings.
#include <QMainWindow>
#include <memory>

#include "control/Geometry.h"

namespace vrcm {
class ViewWidget;
struct Scenario;

class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    // Shows a scenario's plan (entry, target, path) and its name.
    void setScenario(const Scenario& scenario);
    ViewWidget* view() const;
    // Grabs the whole window (VTK view included) to a PNG; false with a status message on error.
    bool saveScreenshot(const QString& path);

protected:
    void closeEvent(QCloseEvent* event) override;

private:
    void openScenario();
    void saveScreenshotInteractive();
    struct Impl;
    std::unique_ptr<Impl> d;
};

}  // namespace vrcm
