#pragma once
// The 3D scene of the planning station, in tracker coordinates (mm): the tracker frame axes
// with labels, the plan's entry (green) and target (red) as labelled spheres, the planned
// path, and an orientation marker. VTK stays behind a pimpl so that including this header
// costs nothing; the Qt side only hands over its render window.
#include <memory>

#include "control/Geometry.h"

class vtkRenderWindow;
class vtkRenderer;

namespace vrcm {

class Scene {
public:
    Scene();
    ~Scene();
    Scene(const Scene&) = delete;
    Scene& operator=(const Scene&) = delete;

    // Adds the scene's renderer (and, when the window has an interactor, the orientation
    // marker) to a render window. Call once.
    void attach(vtkRenderWindow* window);
    vtkRenderer* renderer() const;

    void setPlan(const Vector3d& entryMm, const Vector3d& targetMm);
    void clearPlan();
    void resetCamera();

    // Display (pixel) coordinates of a world point, origin at the bottom left, as VTK
    // computes them for the current camera; for tests and picking.
    Eigen::Vector2d worldToDisplay(const Vector3d& worldMm) const;

    static constexpr double kEntryColor[3] = {0.20, 0.85, 0.30};
    static constexpr double kTargetColor[3] = {0.90, 0.20, 0.20};

private:
    struct Impl;
    std::unique_ptr<Impl> d;
};

}  // namespace vrcm
