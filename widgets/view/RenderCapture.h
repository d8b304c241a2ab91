#pragma once
// The pixels a VTK render window shows, as a QImage (top row first), through VTK's
// window-to-image path, which works under Xvfb where Qt's own grab of the VTK widget does not.
// Shared by the 3D view and the slice views (their captureScene() / captureSlice()).
#include <QImage>

class vtkRenderWindow;

namespace vrcm {

QImage captureRenderWindow(vtkRenderWindow* window);

}  // namespace vrcm
