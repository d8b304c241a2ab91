#include "widgets/view/ViewWidget.h"

#include "widgets/view/RenderCapture.h"

#include <QVTKOpenGLNativeWidget.h>
#include <vtkCamera.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>
#include <QElapsedTimer>
#include <QEvent>
#include <QImage>
#include <QMouseEvent>
#include <QTimer>
#include <QVBoxLayout>

#include <algorithm>

namespace vrcm {

namespace {
constexpr int kFrameMs = 33;  // display rate cap: about 30 renders per second
}

struct ViewWidget::Impl {
    QVTKOpenGLNativeWidget* vtkWidget = nullptr;
    vtkNew<vtkGenericOpenGLRenderWindow> window;
    Scene scene;
    QTimer frameTimer;
    bool renderPending = false;
    long long renders = 0;
    double renderMsTotal = 0.0, renderMsMax = 0.0;

    PickMode pickMode = PickMode::None;
    bool editing = true;
    Vector3d targetPlanePoint = Vector3d::Zero();
    Vector3d targetPlaneNormal = Vector3d::UnitZ();
    bool haveTargetPlane = false;

    Scene::Handle dragging = Scene::Handle::None;
    Vector3d dragFrom = Vector3d::Zero();
    Vector3d dragNow = Vector3d::Zero();
    Vector3d dragPlaneNormal = Vector3d::UnitZ();

    Vector3d viewDirection() const {
        vtkCamera* cam = scene.renderer()->GetActiveCamera();
        double p[3], f[3];
        cam->GetPosition(p);
        cam->GetFocalPoint(f);
        return (Vector3d(f[0], f[1], f[2]) - Vector3d(p[0], p[1], p[2])).normalized();
    }
};

ViewWidget::ViewWidget(QWidget* parent) : QWidget(parent), d(std::make_unique<Impl>()) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    d->vtkWidget = new QVTKOpenGLNativeWidget(this);
    d->vtkWidget->setObjectName("vtkView");
    d->vtkWidget->setRenderWindow(d->window);
    d->vtkWidget->installEventFilter(this);
    d->vtkWidget->setMouseTracking(true);
    layout->addWidget(d->vtkWidget);
    d->scene.attach(d->window);
    d->scene.resetCamera();
    setMinimumSize(320, 240);

    d->frameTimer.setSingleShot(true);
    d->frameTimer.setInterval(kFrameMs);
    connect(&d->frameTimer, &QTimer::timeout, this, [this] {
        if (d->renderPending) renderNow();
    });
}

ViewWidget::~ViewWidget() = default;

Scene& ViewWidget::scene() { return d->scene; }

void ViewWidget::renderNow() {
    d->renderPending = false;
    ++d->renders;
    QElapsedTimer t;
    t.start();
    d->window->Render();
    const double ms = t.nsecsElapsed() / 1e6;
    d->renderMsTotal += ms;
    d->renderMsMax = std::max(d->renderMsMax, ms);
    d->vtkWidget->update();
}

void ViewWidget::requestRender() {
    d->renderPending = true;
    if (!d->frameTimer.isActive()) d->frameTimer.start();
}

long long ViewWidget::renderCount() const { return d->renders; }
double ViewWidget::renderMsTotal() const { return d->renderMsTotal; }
double ViewWidget::renderMsMax() const { return d->renderMsMax; }

double ViewWidget::pixelRatio() const { return d->vtkWidget->devicePixelRatioF(); }

QWidget* ViewWidget::interactionWidget() const { return d->vtkWidget; }

Eigen::Vector2d ViewWidget::widgetToDisplay(const QPointF& p) const {
    const double r = pixelRatio();
    const int heightPx = d->window->GetSize()[1];
    return {p.x() * r, heightPx - 1 - p.y() * r};
}

QPointF ViewWidget::displayToWidget(const Eigen::Vector2d& p) const {
    const double r = pixelRatio();
    const int heightPx = d->window->GetSize()[1];
    return {p.x() / r, (heightPx - 1 - p.y()) / r};
}

QImage ViewWidget::captureScene() {
    renderNow();
    return captureRenderWindow(d->window);
}

void ViewWidget::setPickMode(PickMode mode) {
    if (d->pickMode == mode) return;
    d->pickMode = mode;
    d->vtkWidget->setCursor(mode == PickMode::None ? Qt::ArrowCursor : Qt::CrossCursor);
    if (mode == PickMode::Target && d->haveTargetPlane)
        d->scene.setPickPlane(d->targetPlanePoint, d->targetPlaneNormal);
    else
        d->scene.clearPickPlane();
    requestRender();
    emit pickModeChanged(mode);
}

ViewWidget::PickMode ViewWidget::pickMode() const { return d->pickMode; }

void ViewWidget::setTargetPlane(const Vector3d& pointMm, const Vector3d& normal) {
    d->targetPlanePoint = pointMm;
    d->targetPlaneNormal = normal.normalized();
    d->haveTargetPlane = true;
    if (d->pickMode == PickMode::Target) {
        d->scene.setPickPlane(pointMm, normal);
        requestRender();
    }
}

void ViewWidget::setEditingEnabled(bool enabled) {
    d->editing = enabled;
    if (!enabled) {
        setPickMode(PickMode::None);
        d->dragging = Scene::Handle::None;
    }
}

bool ViewWidget::editingEnabled() const { return d->editing; }

bool ViewWidget::eventFilter(QObject* watched, QEvent* event) {
    if (watched != d->vtkWidget) return QWidget::eventFilter(watched, event);
    const QEvent::Type type = event->type();
    if (type != QEvent::MouseButtonPress && type != QEvent::MouseMove &&
        type != QEvent::MouseButtonRelease)
        return false;
    auto* me = static_cast<QMouseEvent*>(event);
    const Eigen::Vector2d disp = widgetToDisplay(me->localPos());

    // Pick modes: a left click places a point; everything else goes to the camera.
    if (d->pickMode != PickMode::None && d->editing) {
        if (type == QEvent::MouseButtonPress && me->button() == Qt::LeftButton) {
            std::optional<Vector3d> hit;
            if (d->pickMode == PickMode::Entry) {
                hit = d->scene.pickSkin(disp.x(), disp.y());
                if (!hit) emit pickMissed("Click on the skin surface to place the entry.");
            } else if (d->haveTargetPlane) {
                hit = d->scene.pickPlane(disp.x(), disp.y(), d->targetPlanePoint, d->targetPlaneNormal);
                if (!hit) emit pickMissed("Click on the target plane to place the target.");
            }
            if (hit) emit pointPicked(d->pickMode, *hit);
            return true;
        }
        return type != QEvent::MouseMove && me->button() == Qt::LeftButton;
    }

    // Dragging a plan sphere.
    if (type == QEvent::MouseButtonPress && me->button() == Qt::LeftButton && d->editing) {
        const Scene::Handle h = d->scene.handleAt(disp.x(), disp.y());
        if (h == Scene::Handle::None) return false;
        d->dragging = h;
        d->dragFrom = h == Scene::Handle::Entry ? d->scene.planEntry() : d->scene.planTarget();
        d->dragNow = d->dragFrom;
        d->dragPlaneNormal = d->viewDirection();
        d->vtkWidget->setCursor(Qt::ClosedHandCursor);
        return true;
    }
    if (d->dragging != Scene::Handle::None) {
        if (type == QEvent::MouseMove) {
            std::optional<Vector3d> p;
            if (d->dragging == Scene::Handle::Entry && d->scene.hasSkin())
                p = d->scene.pickSkin(disp.x(), disp.y());
            else
                p = d->scene.pickPlane(disp.x(), disp.y(), d->dragNow, d->dragPlaneNormal);
            if (p) {
                d->dragNow = *p;
                if (d->dragging == Scene::Handle::Entry)
                    d->scene.setPlan(*p, d->scene.planTarget());
                else
                    d->scene.setPlan(d->scene.planEntry(), *p);
                requestRender();
                emit handleDragged(d->dragging, *p);
            }
            return true;
        }
        if (type == QEvent::MouseButtonRelease && me->button() == Qt::LeftButton) {
            const Scene::Handle h = d->dragging;
            d->dragging = Scene::Handle::None;
            d->vtkWidget->setCursor(Qt::ArrowCursor);
            if ((d->dragNow - d->dragFrom).norm() > 0.0) emit handleDropped(h, d->dragFrom, d->dragNow);
            return true;
        }
    }
    // Hover feedback: an open hand over a sphere says it can be dragged.
    if (type == QEvent::MouseMove && me->buttons() == Qt::NoButton && d->editing) {
        const bool over = d->scene.handleAt(disp.x(), disp.y()) != Scene::Handle::None;
        d->vtkWidget->setCursor(over ? Qt::OpenHandCursor : Qt::ArrowCursor);
    }
    return false;
}

}  // namespace vrcm
