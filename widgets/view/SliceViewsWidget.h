#pragma once
// 3D Slicer's slice layout: the axial (red), sagittal (yellow) and coronal (green) views of one
// volume, 2 x 2 with an optional fourth view along or across the planned path, a window/level
// preset shared by all, and one crosshair: setting it in any view (a click, Shift + move) moves
// the other views' slices through it. Every call is forwarded to each view; each renders on
// demand only, coalesced to the display rate. All points in image RAS (mm).
#include <QWidget>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "widgets/view/SliceViewWidget.h"

namespace vrcm {

class SliceViewsWidget : public QWidget {
    Q_OBJECT
  public:
    using PickMode = SliceViewWidget::PickMode;

    explicit SliceViewsWidget(QWidget* parent = nullptr);
    ~SliceViewsWidget() override;

    // The views: 0 axial, 1 sagittal, 2 coronal, 3 the path view (hidden unless shown).
    SliceViewWidget& view(int i);
    static constexpr int kViewCount = 4;

    void setVolume(std::shared_ptr<const Volume> volume);
    void clearVolume();
    void setPlan(const std::optional<Vector3d>& entry, const std::optional<Vector3d>& target);
    void setFiducials(const std::vector<std::pair<std::string, Vector3d>>& labelledRas);
    void setNeedle(const std::optional<std::pair<Vector3d, Vector3d>>& baseTip);
    void setPickMode(PickMode mode);
    PickMode pickMode() const;
    void setEditingEnabled(bool enabled);
    void setCrosshair(const Vector3d& ras);
    Vector3d crosshair() const;
    void setWindowLevel(double window, double level);
    std::pair<double, double> windowLevel() const;
    void setWindowPreset(WindowPreset preset);  // also sets the combo
    // The fourth view, and whether it shows AlongPath or AcrossPath (the combo).
    void setPathViewVisible(bool visible);
    bool pathViewVisible() const;
    void setPathViewOrientation(SliceOrientation o);  // AlongPath or AcrossPath
    // 2 x 2 (axial, sagittal / coronal, path: Slicer's four-up) or all in one row.
    enum class Arrangement { Grid, Row };
    void setArrangement(Arrangement a);
    Arrangement arrangement() const;
    void requestRender();

  signals:
    void pointPicked(vrcm::SliceViewWidget::PickMode mode, const Eigen::Vector3d& ras);
    void handleDragged(const vrcm::SliceScene::Handle& handle, const Eigen::Vector3d& ras);
    void handleDropped(const vrcm::SliceScene::Handle& handle, const Eigen::Vector3d& fromRas,
                       const Eigen::Vector3d& toRas);
    void crosshairMoved(const Eigen::Vector3d& ras);
    void windowLevelChanged(double window, double level);

  private:
    struct Impl;
    std::unique_ptr<Impl> d;
};

}  // namespace vrcm
