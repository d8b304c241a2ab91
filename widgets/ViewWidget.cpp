#include "widgets/ViewWidget.h"

#include <QImage>
#include <QVBoxLayout>
#include <QVTKOpenGLNativeWidget.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkUnsignedCharArray.h>
#include <vtkPointData.h>
#include <vtkWindowToImageFilter.h>

#include "render/Scene.h"

namespace vrcm {

struct ViewWidget::Impl {
    QVTKOpenGLNativeWidget* vtkWidget = nullptr;
    vtkNew<vtkGenericOpenGLRenderWindow> window;
    Scene scene;
};

ViewWidget::ViewWidget(QWidget* parent) : QWidget(parent), d(std::make_unique<Impl>()) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    d->vtkWidget = new QVTKOpenGLNativeWidget(this);
    d->vtkWidget->setRenderWindow(d->window);
    layout->addWidget(d->vtkWidget);
    d->scene.attach(d->window);
    d->scene.resetCamera();
}

ViewWidget::~ViewWidget() = default;

Scene& ViewWidget::scene() { return d->scene; }

void ViewWidget::renderNow() { d->window->Render(); }

double ViewWidget::pixelRatio() const { return d->vtkWidget->devicePixelRatioF(); }

QImage ViewWidget::captureScene() {
    d->window->Render();
    vtkNew<vtkWindowToImageFilter> grab;
    grab->SetInput(d->window);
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
