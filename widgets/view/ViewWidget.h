#pragma once
// The central 3D view: a QVTKOpenGLNativeWidget showing a vrcm::Scene. Qt side only; the
// scene itself lives in render/. Besides the usual camera interaction (left drag rotates,
// right drag / wheel zooms, middle drag pans) it offers:
//   - pick modes: a left click places the entry on the skin, or the target on the target
//     plane (the plane through the present target parallel to the skin at the entry);
//   - dragging the entry or target sphere (entry slides on the skin, target in the plane
//     facing the camera), reported while dragging and on release, so the owner can
//     validate and record the change (undo);
//   - renders coalesced to the display rate: requestRender() may be called any number of
//     times per frame.
#include <QWidget>
#include <memory>

#include "render/Scene.h"

namespace vrcm {

class ViewWidget : public QWidget {
    Q_OBJECT
public:
    enum class PickMode { None, Entry, Target };

    explicit ViewWidget(QWidget* parent = nullptr);
    ~ViewWidget() override;

    Scene& scene();
    // Renders now (instead of waiting for the next frame).
    void renderNow();
    // Asks for a render at the next display frame (at most about 30 per second).
    void requestRender();
    // Number of renders done so far (for tests of the coalescing).
    long long renderCount() const;
    // Time spent in the 3D view's renders (VTK's Render(), on the GUI thread), since start.
    double renderMsTotal() const;
    double renderMsMax() const;
    // The rendered scene as an image, via VTK's window-to-image path (works under Xvfb).
    QImage captureScene();
    // Device pixel ratio of the render window, so scene display coordinates map to widget
    // coordinates in tests.
    double pixelRatio() const;
    // Widget (logical, top-left origin) <-> VTK display (pixels, bottom-left origin).
    Eigen::Vector2d widgetToDisplay(const QPointF& p) const;
    QPointF displayToWidget(const Eigen::Vector2d& p) const;
    // The QVTKOpenGLNativeWidget that receives the mouse (for tests that send events).
    QWidget* interactionWidget() const;

    void setPickMode(PickMode mode);
    PickMode pickMode() const;
    // The plane a target click lands on (shown while picking the target).
    void setTargetPlane(const Vector3d& pointMm, const Vector3d& normal);
    // Dragging the plan spheres is turned off while a run goes on.
    void setEditingEnabled(bool enabled);
    bool editingEnabled() const;

signals:
    // A click in a pick mode hit the skin / the target plane.
    void pointPicked(vrcm::ViewWidget::PickMode mode, const Eigen::Vector3d& pointMm);
    // A click in a pick mode missed (e.g. off the skin); `why` says what to do.
    void pickMissed(const QString& why);
    // While dragging a sphere (the scene already shows it at `pointMm`).
    void handleDragged(vrcm::Scene::Handle handle, const Eigen::Vector3d& pointMm);
    // The drag ended: the sphere moved from `fromMm` to `toMm`.
    void handleDropped(vrcm::Scene::Handle handle, const Eigen::Vector3d& fromMm,
                       const Eigen::Vector3d& toMm);
    void pickModeChanged(vrcm::ViewWidget::PickMode mode);

protected:
    bool eventFilter(QObject* watched, QEvent* event) override;

private:
    struct Impl;
    std::unique_ptr<Impl> d;
};

}  // namespace vrcm
