#pragma once
// One slice view as 3D Slicer lays it out: a thin header bar (the view's colour tag, its
// orientation, a slice slider and the offset in mm) over a QVTKOpenGLNativeWidget showing a
// vrcm::SliceScene (render/SliceScene.h; image RAS, mm). Qt side only.
//
// Mouse and keys (docs/images.md, "Slice views"):
//   - wheel, Up/Down and PageUp/PageDown arrows: one slice per notch or key press (the grid's
//     spacing along the normal);
//   - in a pick mode, a left click emits pointPicked with the point of the slice under it;
//   - left drag on the entry, target or a fiducial moves it (handleDragged while moving,
//     handleDropped on release, as the 3-D view does);
//   - otherwise a left click, or moving the mouse with Shift held, puts the crosshair there
//     (crosshairMoved);
//   - right drag, or Ctrl + left drag, sets window/level: right/left widens/narrows the window,
//     up/down raises/lowers the level (Slicer's window/level mouse mode uses left drag; here the
//     left button is for picking and the crosshair);
//   - Ctrl + wheel zooms about the cursor, middle drag pans, R fits the view again (Slicer's).
// Renders are coalesced to the display rate (requestRender); nothing renders on its own.
#include <QImage>
#include <QMetaType>
#include <QWidget>
#include <memory>

#include "render/SliceScene.h"

namespace vrcm {

class SliceViewWidget : public QWidget {
    Q_OBJECT
  public:
    enum class PickMode { None, Entry, Target, Fiducial };
    Q_ENUM(PickMode)

    // colorTag: Slicer's bar colours, e.g. "#f34a33" red (axial), "#edd54c" yellow (sagittal),
    // "#6ebe49" green (coronal).
    explicit SliceViewWidget(SliceOrientation orientation, const QString& colorTag = QString(),
                             QWidget* parent = nullptr);
    ~SliceViewWidget() override;

    SliceScene& scene();
    // After changing the scene directly, call this (the header follows the scene).
    void sceneChanged();

    void setOrientation(SliceOrientation o);
    SliceOrientation orientation() const;

    void setPickMode(PickMode mode);
    PickMode pickMode() const;
    void setEditingEnabled(bool enabled);  // dragging handles (off while a run goes on)

    // A hidden view does not render; it renders when shown.
    void renderNow();
    void requestRender();
    long long renderCount() const;
    // The rendered slice through VTK's window-to-image path (works under Xvfb).
    QImage captureSlice();

    // Widget (logical, top-left origin) <-> VTK display (pixels, bottom-left origin).
    Eigen::Vector2d widgetToDisplay(const QPointF& p) const;
    QPointF displayToWidget(const Eigen::Vector2d& p) const;
    // The QVTKOpenGLNativeWidget that receives the mouse (for tests that send events).
    QWidget* interactionWidget() const;

  signals:
    void pointPicked(vrcm::SliceViewWidget::PickMode mode, const Eigen::Vector3d& ras);
    void handleDragged(const vrcm::SliceScene::Handle& handle, const Eigen::Vector3d& ras);
    void handleDropped(const vrcm::SliceScene::Handle& handle, const Eigen::Vector3d& fromRas,
                       const Eigen::Vector3d& toRas);
    void crosshairMoved(const Eigen::Vector3d& ras);
    void windowLevelChanged(double window, double level);
    void sliceOffsetChanged(double offsetMm);

  protected:
    bool eventFilter(QObject* watched, QEvent* event) override;
    void showEvent(QShowEvent* event) override;

  private:
    struct Impl;
    std::unique_ptr<Impl> d;
};

}  // namespace vrcm

// For queued connections and QSignalSpy (Eigen::Vector3d is the receiver's to declare).
Q_DECLARE_METATYPE(vrcm::SliceScene::Handle)
