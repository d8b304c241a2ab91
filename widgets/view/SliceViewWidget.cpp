#include "widgets/view/SliceViewWidget.h"

#include "widgets/view/RenderCapture.h"

#include <QVTKOpenGLNativeWidget.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkWindowToImageFilter.h>
#include <QEvent>
#include <QHBoxLayout>
#include <QKeyEvent>
#include <QLabel>
#include <QMouseEvent>
#include <QShowEvent>
#include <QSlider>
#include <QTimer>
#include <QVBoxLayout>
#include <QWheelEvent>

#include <algorithm>
#include <cmath>

namespace vrcm {

namespace {
constexpr int kFrameMs = 33;  // display rate cap, as the 3-D view
}

struct SliceViewWidget::Impl {
    QVTKOpenGLNativeWidget* vtkWidget = nullptr;
    vtkNew<vtkGenericOpenGLRenderWindow> window;
    SliceScene scene;
    QLabel* tag = nullptr;
    QLabel* name = nullptr;
    QSlider* slider = nullptr;
    QLabel* offset = nullptr;
    QTimer frameTimer;
    bool renderPending = false;
    long long renders = 0;

    PickMode pickMode = PickMode::None;
    bool editing = true;
    int wheelRemainder = 0;

    enum class Drag { None, Handle, Crosshair, WindowLevel, Pan } drag = Drag::None;
    Eigen::Vector2d panFrom = Eigen::Vector2d::Zero();
    SliceScene::Handle handle;
    Vector3d dragFrom = Vector3d::Zero(), dragNow = Vector3d::Zero();
    QPointF dragStart;
    double w0 = 0, l0 = 0;
};

SliceViewWidget::SliceViewWidget(SliceOrientation orientation, const QString& colorTag,
                                 QWidget* parent)
    : QWidget(parent), d(std::make_unique<Impl>()) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    layout->setSpacing(0);

    auto* bar = new QWidget(this);
    bar->setObjectName("sliceBar");
    auto* barLayout = new QHBoxLayout(bar);
    barLayout->setContentsMargins(4, 1, 4, 1);
    barLayout->setSpacing(6);
    d->tag = new QLabel(bar);
    d->tag->setFixedSize(12, 12);
    d->tag->setStyleSheet(QString("background: %1; border-radius: 2px;")
                              .arg(colorTag.isEmpty() ? QString("#888888") : colorTag));
    d->name = new QLabel(bar);
    d->name->setObjectName("sliceName");
    d->slider = new QSlider(Qt::Horizontal, bar);
    d->slider->setObjectName("sliceSlider");
    d->slider->setFocusPolicy(Qt::NoFocus);
    d->offset = new QLabel(bar);
    d->offset->setObjectName("sliceOffset");
    d->offset->setMinimumWidth(90);
    barLayout->addWidget(d->tag);
    barLayout->addWidget(d->name);
    barLayout->addWidget(d->slider, 1);
    barLayout->addWidget(d->offset);
    layout->addWidget(bar);

    d->vtkWidget = new QVTKOpenGLNativeWidget(this);
    d->vtkWidget->setObjectName("sliceVtkView");
    d->vtkWidget->setRenderWindow(d->window);
    d->vtkWidget->installEventFilter(this);
    d->vtkWidget->setMouseTracking(true);
    d->vtkWidget->setFocusPolicy(Qt::StrongFocus);
    layout->addWidget(d->vtkWidget, 1);
    d->scene.attach(d->window);
    d->scene.setOrientation(orientation);
    setMinimumSize(200, 160);

    d->frameTimer.setSingleShot(true);
    d->frameTimer.setInterval(kFrameMs);
    connect(&d->frameTimer, &QTimer::timeout, this, [this] {
        if (d->renderPending) renderNow();
    });
    connect(d->slider, &QSlider::valueChanged, this, [this](int v) {
        const auto [lo, hi] = d->scene.sliceRange();
        (void)hi;
        d->scene.setSliceOffsetMm(lo + v * d->scene.sliceStepMm());
        sceneChanged();
        emit sliceOffsetChanged(d->scene.sliceOffsetMm());
    });
    sceneChanged();
}

SliceViewWidget::~SliceViewWidget() = default;

SliceScene& SliceViewWidget::scene() { return d->scene; }

void SliceViewWidget::sceneChanged() {
    d->name->setText(toString(d->scene.orientation()));
    d->offset->setText(QString::fromStdString(d->scene.slicePositionText()));
    const auto [lo, hi] = d->scene.sliceRange();
    const double step = d->scene.sliceStepMm();
    const int n = d->scene.hasVolume() ? std::max(0, int(std::floor((hi - lo) / step + 1e-9))) : 0;
    const QSignalBlocker block(d->slider);
    d->slider->setRange(0, n);
    d->slider->setValue(int(std::lround((d->scene.sliceOffsetMm() - lo) / step)));
    d->slider->setEnabled(d->scene.hasVolume());
    requestRender();
}

void SliceViewWidget::setOrientation(SliceOrientation o) {
    d->scene.setOrientation(o);
    sceneChanged();
}

SliceOrientation SliceViewWidget::orientation() const { return d->scene.orientation(); }

void SliceViewWidget::setPickMode(PickMode mode) {
    d->pickMode = mode;
    d->vtkWidget->setCursor(mode == PickMode::None ? Qt::ArrowCursor : Qt::CrossCursor);
}

SliceViewWidget::PickMode SliceViewWidget::pickMode() const { return d->pickMode; }

void SliceViewWidget::setEditingEnabled(bool enabled) {
    d->editing = enabled;
    if (!enabled && d->drag == Impl::Drag::Handle) d->drag = Impl::Drag::None;
}

void SliceViewWidget::showEvent(QShowEvent* event) {
    QWidget::showEvent(event);
    requestRender();
}

void SliceViewWidget::renderNow() {
    if (!isVisible()) {
        d->renderPending = true;
        return;
    }
    d->renderPending = false;
    ++d->renders;
    d->window->Render();
    d->vtkWidget->update();
}

void SliceViewWidget::requestRender() {
    d->renderPending = true;
    if (!d->frameTimer.isActive()) d->frameTimer.start();
}

long long SliceViewWidget::renderCount() const { return d->renders; }

QWidget* SliceViewWidget::interactionWidget() const { return d->vtkWidget; }

Eigen::Vector2d SliceViewWidget::widgetToDisplay(const QPointF& p) const {
    const double r = d->vtkWidget->devicePixelRatioF();
    const int heightPx = d->window->GetSize()[1];
    return {p.x() * r, heightPx - 1 - p.y() * r};
}

QPointF SliceViewWidget::displayToWidget(const Eigen::Vector2d& p) const {
    const double r = d->vtkWidget->devicePixelRatioF();
    const int heightPx = d->window->GetSize()[1];
    return {p.x() / r, (heightPx - 1 - p.y()) / r};
}

QImage SliceViewWidget::captureSlice() {
    renderNow();
    return captureRenderWindow(d->window);
}

bool SliceViewWidget::eventFilter(QObject* watched, QEvent* event) {
    if (watched != d->vtkWidget) return QWidget::eventFilter(watched, event);
    const QEvent::Type type = event->type();
    SliceScene& s = d->scene;

    if (type == QEvent::Wheel) {
        auto* we = static_cast<QWheelEvent*>(event);
        if (we->modifiers() & Qt::ControlModifier) {  // zoom about the cursor
            const double notches = we->angleDelta().y() / 120.0;
            s.zoomBy(std::pow(1.2, notches), widgetToDisplay(we->position()));
            requestRender();
            return true;
        }
        d->wheelRemainder += we->angleDelta().y();
        const int steps = d->wheelRemainder / 120;
        d->wheelRemainder -= steps * 120;
        if (steps != 0) {
            s.scroll(steps);
            sceneChanged();
            emit sliceOffsetChanged(s.sliceOffsetMm());
        }
        return true;
    }
    if (type == QEvent::KeyPress) {
        auto* ke = static_cast<QKeyEvent*>(event);
        int steps = 0;
        if (ke->key() == Qt::Key_Up || ke->key() == Qt::Key_PageUp) steps = 1;
        if (ke->key() == Qt::Key_Down || ke->key() == Qt::Key_PageDown) steps = -1;
        if (ke->key() == Qt::Key_R && ke->modifiers() == Qt::NoModifier) {  // Slicer's reset view
            s.resetView();
            requestRender();
            return true;
        }
        if (steps == 0) return false;
        s.scroll(steps);
        sceneChanged();
        emit sliceOffsetChanged(s.sliceOffsetMm());
        return true;
    }
    if (type != QEvent::MouseButtonPress && type != QEvent::MouseMove &&
        type != QEvent::MouseButtonRelease && type != QEvent::MouseButtonDblClick)
        return false;
    auto* me = static_cast<QMouseEvent*>(event);
    const Eigen::Vector2d disp = widgetToDisplay(me->localPos());

    auto setCross = [&](const Vector3d& ras) {
        s.setCrosshair(ras);
        sceneChanged();
        emit crosshairMoved(ras);
    };

    if (type == QEvent::MouseButtonPress) {
        d->vtkWidget->setFocus(Qt::MouseFocusReason);
        const bool ctrl = me->modifiers() & Qt::ControlModifier;
        if (me->button() == Qt::RightButton || (me->button() == Qt::LeftButton && ctrl)) {
            d->drag = Impl::Drag::WindowLevel;
            d->dragStart = me->localPos();
            d->w0 = s.window();
            d->l0 = s.level();
            return true;
        }
        if (me->button() == Qt::MiddleButton) {
            d->drag = Impl::Drag::Pan;
            d->panFrom = disp;
            return true;
        }
        if (me->button() != Qt::LeftButton) return true;
        const std::optional<Vector3d> ras = s.displayToRas(disp);
        if (!ras) return true;
        if (d->pickMode != PickMode::None && d->editing) {
            emit pointPicked(d->pickMode, *ras);
            return true;
        }
        if (d->editing) {
            if (const std::optional<SliceScene::Handle> h = s.handleAt(disp)) {
                d->drag = Impl::Drag::Handle;
                d->handle = *h;
                if (h->kind == SliceScene::Handle::Kind::Entry)
                    d->dragFrom = *s.planEntry();
                else if (h->kind == SliceScene::Handle::Kind::Target)
                    d->dragFrom = *s.planTarget();
                else
                    d->dragFrom = s.fiducials()[std::size_t(h->index)].second;
                d->dragNow = d->dragFrom;
                d->vtkWidget->setCursor(Qt::ClosedHandCursor);
                s.setPlaneFrozen(true);  // a path view does not turn under the mouse
                return true;
            }
        }
        d->drag = Impl::Drag::Crosshair;
        setCross(*ras);
        return true;
    }

    if (type == QEvent::MouseMove) {
        if (d->drag == Impl::Drag::WindowLevel) {
            const QPointF delta = me->localPos() - d->dragStart;
            const double k = std::max(d->w0, 1.0) / 300.0;
            s.setWindowLevel(std::max(1.0, d->w0 + delta.x() * k), d->l0 - delta.y() * k);
            requestRender();
            emit windowLevelChanged(s.window(), s.level());
            return true;
        }
        if (d->drag == Impl::Drag::Pan) {
            s.panDisplay(d->panFrom, disp);
            d->panFrom = disp;
            requestRender();
            return true;
        }
        const std::optional<Vector3d> ras = s.displayToRas(disp);
        if (!ras) return true;
        if (d->drag == Impl::Drag::Handle) {
            d->dragNow = *ras;
            if (d->handle.kind == SliceScene::Handle::Kind::Entry) {
                s.setPlan(*ras, s.planTarget());
            } else if (d->handle.kind == SliceScene::Handle::Kind::Target) {
                s.setPlan(s.planEntry(), *ras);
            } else {
                auto f = s.fiducials();
                if (std::size_t(d->handle.index) < f.size())
                    f[std::size_t(d->handle.index)].second = *ras;
                s.setFiducials(f);
            }
            requestRender();
            emit handleDragged(d->handle, *ras);
            return true;
        }
        if (d->drag == Impl::Drag::Crosshair ||
            (me->buttons() == Qt::NoButton && (me->modifiers() & Qt::ShiftModifier))) {
            setCross(*ras);
            return true;
        }
        if (me->buttons() == Qt::NoButton && d->editing && d->pickMode == PickMode::None)
            d->vtkWidget->setCursor(s.handleAt(disp) ? Qt::OpenHandCursor : Qt::ArrowCursor);
        return true;
    }

    if (type == QEvent::MouseButtonRelease) {
        const Impl::Drag was = d->drag;
        d->drag = Impl::Drag::None;
        if (was == Impl::Drag::Handle) {
            d->vtkWidget->setCursor(Qt::ArrowCursor);
            s.setPlaneFrozen(false);
            sceneChanged();
            if ((d->dragNow - d->dragFrom).norm() > 0.0)
                emit handleDropped(d->handle, d->dragFrom, d->dragNow);
        }
        return true;
    }
    return true;  // double clicks: nothing, and not VTK's either
}

}  // namespace vrcm
