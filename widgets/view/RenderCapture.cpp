#include "widgets/view/RenderCapture.h"

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkRenderWindow.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>

namespace vrcm {

QImage captureRenderWindow(vtkRenderWindow* window) {
    vtkNew<vtkWindowToImageFilter> grab;
    grab->SetInput(window);
    grab->SetInputBufferTypeToRGB();
    grab->ReadFrontBufferOff();
    grab->Update();
    vtkImageData* img = grab->GetOutput();
    int dims[3];
    img->GetDimensions(dims);
    QImage out(dims[0], dims[1], QImage::Format_RGB888);
    auto* px = static_cast<unsigned char*>(img->GetScalarPointer());
    // VTK's rows start at the bottom; QImage's at the top.
    for (int y = 0; y < dims[1]; ++y) {
        const unsigned char* src = px + static_cast<size_t>(dims[1] - 1 - y) * dims[0] * 3;
        std::copy(src, src + dims[0] * 3, out.scanLine(y));
    }
    return out;
}

}  // namespace vrcm
