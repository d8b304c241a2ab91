#pragma once
// The central 3D view: a QVTKOpenGLNativeWidget showing a vrcm::Scene. Qt-side only; the
// scene itself lives in render/.
#include <QWidget>
#include <memory>

namespace vrcm {
class Scene;

class ViewWidget : public QWidget {
    Q_OBJECT
public:
    explicit ViewWidget(QWidget* parent = nullptr);
    ~ViewWidget() override;

    Scene& scene();
    // Renders now (instead of waiting for the next paint event).
    void renderNow();
    // The rendered scene as an image, via VTK's window-to-image path (works under Xvfb).
    QImage captureScene();
    // Device pixel ratio of the render window, so scene display coordinates map to widget
    // coordinates in tests.
    double pixelRatio() const;

private:
    struct Impl;
    std::unique_ptr<Impl> d;
};

}  // namespace vrcm
