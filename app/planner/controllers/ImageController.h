#pragma once
// Binds the Image section (widgets/panels/ImagePanel.h), the slice views
// (widgets/view/SliceViewsWidget.h) and the 3D view's volume slices to the Image module's
// logic (logic/ImageLogic.h), in the manner of 3D Slicer's Volumes module and SlicerIGT's
// Fiducial Registration Wizard:
//   - a volume opened (file, DICOM folder, the sample phantom) shows in the slice views, which
//     appear beside the 3D view (Slicer's conventional layout) and leave when it closes;
//   - entry, target and fiducials are picked and dragged on the slice views; the plan on the
//     image becomes the station's plan through the Planning panel (its checks, one undo step)
//     once the image is registered, and follows every later change of the station's plan;
//   - a fiducial is touched with the calibrated needle on the worker (the simulated person
//     touches the sample phantom's true fiducial); registration, its figures and warnings;
//   - while runs go on, the live needle is drawn on the slices through the registration.
#include <Eigen/Core>
#include <QObject>
#include <functional>
#include <optional>
#include <utility>

#include "app/planner/controllers/ControllerContext.h"

namespace vrcm {

class ImagePanel;
class PlanningPanel;
class SliceViewsWidget;
class ViewWidget;

class ImageController : public QObject {
    Q_OBJECT
  public:
    // `showSlices(true)` puts the slice views on screen (the window's layout), false hides them.
    ImageController(ControllerContext ctx, ImagePanel& panel, PlanningPanel& planning,
                    SliceViewsWidget& slices, ViewWidget& view,
                    std::function<void(bool)> showSlices);

    // At the display rate: the live needle on the slices.
    void tick();
    // Everything the section and the slices show, now.
    void refresh();
    // File > Open volume and the sample phantom (the menu's and the panel's).
    void openVolume();
    void openSamplePhantom();
    void openDicomFolder();
    // A volume file or DICOM folder (several series: a choice first).
    void openVolumePath(const QString& path);
    // Records a touch of fiducial `row` on the worker (refused, with the reason in the log
    // and the status bar, when the tool tip is not calibrated or a job is under way).
    void touchFiducial(int row);
    // Esc: leaves a pick on the slice views.
    void cancelPick() {
        if (pickMode_ != 0) setPickMode(0);
    }

  private:
    void refreshPanel();
    void refreshSlices();
    void refreshVolumeIn3d();
    void pushStationPlan(const char* what);
    void setPickMode(int mode);
    void picked(int mode, const Eigen::Vector3d& ras);
    void refused(const QString& why);
    ControllerContext ctx_;
    ImagePanel& panel_;
    PlanningPanel& planning_;
    SliceViewsWidget& slices_;
    ViewWidget& view_;
    std::function<void(bool)> showSlices_;
    int pickMode_ = 0;
    bool touching_ = false;
    bool needleShown_ = false;
    const void* shownVolume_ = nullptr;  // what the 3D view's slices were made from
    Eigen::Matrix4d shownRegistration_ = Eigen::Matrix4d::Zero();
    std::optional<std::pair<double, double>> windowLevel_;  // the slice views' window, level
    std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> lastNeedle_;  // image RAS
};

}  // namespace vrcm
