// The slice views' widgets (widgets/view/SliceViewWidget.h, SliceViewsWidget.h) on the CT phantom
// under Xvfb: picking in a pick mode, the crosshair linking the views, scrolling by the grid's
// spacing, window/level by the mouse, the capture.
#include <gtest/gtest.h>

#include <QApplication>
#include <QMouseEvent>
#include <QTest>
#include <QWheelEvent>

#include <cmath>
#include <map>
#include <memory>
#include <optional>

#include "devices/files/ScenarioFile.h"
#include "devices/phantom/Phantom.h"
#include "widgets/view/SliceViewsWidget.h"

using namespace vrcm;

namespace {

struct Phantom {
    PhantomDesign design;
    std::shared_ptr<const Volume> volume;
};

const Phantom& phantom(double obliqueDeg) {
    static std::map<double, Phantom> cache;
    auto it = cache.find(obliqueDeg);
    if (it == cache.end()) {
        PhantomOptions o;
        o.obliqueDeg = obliqueDeg;
        o.noiseHu = 0.0;
        Phantom p{*designPhantom(loadScenario("default"), o), nullptr};
        p.volume = std::make_shared<const Volume>(renderPhantom(p.design));
        it = cache.emplace(obliqueDeg, std::move(p)).first;
    }
    return it->second;
}

QPoint widgetPoint(SliceViewWidget& v, const Vector3d& ras) {
    return v.displayToWidget(v.scene().rasToDisplay(ras)).toPoint();
}

void sendMouse(QWidget* w, QEvent::Type type, const QPoint& pos, Qt::MouseButton button,
               Qt::MouseButtons buttons, Qt::KeyboardModifiers mods = Qt::NoModifier) {
    QMouseEvent e(type, QPointF(pos), w->mapToGlobal(pos), button, buttons, mods);
    QApplication::sendEvent(w, &e);
}

class SliceViewsTest : public ::testing::TestWithParam<double> {
  protected:
    void SetUp() override {
        views.resize(900, 760);
        views.show();
        ASSERT_TRUE(QTest::qWaitForWindowExposed(&views));
        views.setVolume(phantom(GetParam()).volume);
        views.setCrosshair(phantom(GetParam()).design.targetRas);
        QTest::qWait(80);
        for (int i = 0; i < 3; ++i) views.view(i).renderNow();
    }
    SliceViewsWidget views;
};

}  // namespace

// (e) A click in Target pick mode emits the point under the cursor (within a voxel), on the
// view's slice, without moving the crosshair.
TEST_P(SliceViewsTest, TargetPickEmitsThePointUnderTheCursor) {
    const PhantomDesign& d = phantom(GetParam()).design;
    views.setPickMode(SliceViewWidget::PickMode::Target);
    for (int i = 0; i < 3; ++i) {
        SliceViewWidget& v = views.view(i);
        const SlicePlane pl = v.scene().plane();
        const Vector3d want = pl.toRas(pl.right.dot(d.targetRas - pl.origin) + 11.0,
                                       pl.up.dot(d.targetRas - pl.origin) - 6.0);
        std::optional<Vector3d> got;
        SliceViewWidget::PickMode mode = SliceViewWidget::PickMode::None;
        const auto c =
            QObject::connect(&views, &SliceViewsWidget::pointPicked,
                             [&](SliceViewWidget::PickMode m, const Eigen::Vector3d& ras) {
                                 mode = m;
                                 got = ras;
                             });
        QTest::mouseClick(v.interactionWidget(), Qt::LeftButton, Qt::NoModifier,
                          widgetPoint(v, want));
        QObject::disconnect(c);
        ASSERT_TRUE(got) << i;
        EXPECT_EQ(mode, SliceViewWidget::PickMode::Target);
        EXPECT_LT((*got - want).norm(), 1.0) << i;  // a voxel: 1 x 1 x 1.5 mm
        EXPECT_NEAR(v.scene().distanceToPlaneMm(*got), 0.0, 1e-6);
        EXPECT_LT((views.crosshair() - d.targetRas).norm(), 1e-9)
            << "a pick is not a crosshair move";
    }
}

// (e) A click without a pick mode moves the crosshair there, and the other views' slices
// through it (Slicer's linked crosshair); Shift + move does the same.
TEST_P(SliceViewsTest, CrosshairLinksTheViews) {
    const PhantomDesign& d = phantom(GetParam()).design;
    SliceViewWidget& axial = views.view(0);
    const Vector3d want = d.targetRas + Vector3d(-23.0, 17.0, 0.0);  // on the axial slice
    std::optional<Vector3d> moved;
    QObject::connect(&views, &SliceViewsWidget::crosshairMoved,
                     [&](const Eigen::Vector3d& r) { moved = r; });
    QTest::mouseClick(axial.interactionWidget(), Qt::LeftButton, Qt::NoModifier,
                      widgetPoint(axial, want));
    ASSERT_TRUE(moved);
    EXPECT_LT((*moved - want).norm(), 1.0);
    EXPECT_NEAR(views.view(1).scene().sliceOffsetMm(), moved->x(), 1e-9);  // sagittal: R
    EXPECT_NEAR(views.view(2).scene().sliceOffsetMm(), moved->y(), 1e-9);  // coronal: A
    EXPECT_NEAR(axial.scene().sliceOffsetMm(), d.targetRas.z(), 1e-9);
    EXPECT_NEAR(views.view(1).scene().sliceOffsetMm(), want.x(), 1.0);

    // Shift + move in the coronal view: the axial slice follows the superior coordinate.
    SliceViewWidget& coronal = views.view(2);
    const Vector3d there(d.targetRas.x() + 5.0, moved->y(), d.targetRas.z() + 30.0);
    sendMouse(coronal.interactionWidget(), QEvent::MouseMove, widgetPoint(coronal, there),
              Qt::NoButton, Qt::NoButton, Qt::ShiftModifier);
    EXPECT_NEAR(axial.scene().sliceOffsetMm(), there.z(), 1.0);
    EXPECT_NEAR(axial.scene().sliceOffsetMm(), moved->z(), 1e-9);
}

// (e) The wheel scrolls one slice per notch, by the grid's spacing along the normal.
TEST_P(SliceViewsTest, WheelScrollsBySpacing) {
    SliceViewWidget& axial = views.view(0);
    const double before = axial.scene().sliceOffsetMm();
    const double step = axial.scene().sliceStepMm();
    EXPECT_DOUBLE_EQ(step, 1.5);  // the phantom's k spacing; its k axis is nearest S also at 25 deg
    QWidget* w = axial.interactionWidget();
    const QPointF c(w->width() / 2.0, w->height() / 2.0);
    QWheelEvent up(c, QPointF(w->mapToGlobal(c.toPoint())), QPoint(), QPoint(0, 240), Qt::NoButton,
                   Qt::NoModifier, Qt::NoScrollPhase, false);
    QApplication::sendEvent(w, &up);
    EXPECT_NEAR(axial.scene().sliceOffsetMm(), before + 2 * step, 1e-9);
    QTest::keyClick(w, Qt::Key_Down);
    EXPECT_NEAR(axial.scene().sliceOffsetMm(), before + step, 1e-9);
    // Ctrl + wheel zooms instead.
    QWheelEvent zoom(c, QPointF(w->mapToGlobal(c.toPoint())), QPoint(), QPoint(0, 120),
                     Qt::NoButton, Qt::ControlModifier, Qt::NoScrollPhase, false);
    QApplication::sendEvent(w, &zoom);
    EXPECT_NEAR(axial.scene().sliceOffsetMm(), before + step, 1e-9);
    EXPECT_NEAR(axial.scene().zoom(), 1.2, 1e-9);
    QTest::keyClick(w, Qt::Key_R);
    EXPECT_DOUBLE_EQ(axial.scene().zoom(), 1.0);
    // The slider follows.
    const auto [lo, hi] = axial.scene().sliceRange();
    (void)hi;
    auto* slider = axial.findChild<QWidget*>("sliceSlider");
    ASSERT_TRUE(slider);
    EXPECT_EQ(slider->property("value").toInt(), int(std::lround((before + step - lo) / step)));
}

// Right drag sets window/level in every view; a drag on the target moves it and reports it.
TEST_P(SliceViewsTest, WindowLevelDragAndHandleDrag) {
    const PhantomDesign& d = phantom(GetParam()).design;
    SliceViewWidget& axial = views.view(0);
    QWidget* w = axial.interactionWidget();
    const double w0 = axial.scene().window();
    const QPoint p0(100, 100), p1(160, 70);
    sendMouse(w, QEvent::MouseButtonPress, p0, Qt::RightButton, Qt::RightButton);
    sendMouse(w, QEvent::MouseMove, p1, Qt::NoButton, Qt::RightButton);
    sendMouse(w, QEvent::MouseButtonRelease, p1, Qt::RightButton, Qt::NoButton);
    EXPECT_GT(axial.scene().window(), w0);
    EXPECT_DOUBLE_EQ(views.view(1).scene().window(), axial.scene().window());
    EXPECT_DOUBLE_EQ(views.view(2).scene().level(), axial.scene().level());
    EXPECT_EQ(views.windowLevel(), std::make_pair(axial.scene().window(), axial.scene().level()));

    views.setPlan(d.entryRas, d.targetRas);
    axial.renderNow();
    std::optional<SliceScene::Handle> dropped;
    Vector3d from, to;
    QObject::connect(
        &views, &SliceViewsWidget::handleDropped,
        [&](const SliceScene::Handle& h, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
            dropped = h;
            from = a;
            to = b;
        });
    const Vector3d dest = d.targetRas + Vector3d(10, -5, 0);
    sendMouse(w, QEvent::MouseButtonPress, widgetPoint(axial, d.targetRas), Qt::LeftButton,
              Qt::LeftButton);
    sendMouse(w, QEvent::MouseMove, widgetPoint(axial, dest), Qt::NoButton, Qt::LeftButton);
    sendMouse(w, QEvent::MouseButtonRelease, widgetPoint(axial, dest), Qt::LeftButton,
              Qt::NoButton);
    ASSERT_TRUE(dropped);
    EXPECT_EQ(dropped->kind, SliceScene::Handle::Kind::Target);
    EXPECT_LT((from - d.targetRas).norm(), 1e-9);
    EXPECT_LT((to - dest).norm(), 1.0);
    EXPECT_LT((*views.view(1).scene().planTarget() - to).norm(), 1e-9) << "the other views follow";
}

// Dragging the target in the along-path view: the view does not turn under the mouse; on the
// drop it turns to the new path, which lies in it, entry on top.
TEST_P(SliceViewsTest, PathViewHoldsStillWhileDragging) {
    const PhantomDesign& d = phantom(GetParam()).design;
    views.setPathViewVisible(true);
    views.setPathViewOrientation(SliceOrientation::AlongPath);
    views.setPlan(d.entryRas, d.targetRas);
    SliceViewWidget& path = views.view(3);
    QTest::qWait(50);
    path.renderNow();
    const SlicePlane before = path.scene().plane();
    QWidget* w = path.interactionWidget();
    const Vector3d dest = before.toRas(before.right.dot(d.targetRas - before.origin) + 15.0,
                                       before.up.dot(d.targetRas - before.origin));
    Vector3d dragged = Vector3d::Zero();
    QObject::connect(&views, &SliceViewsWidget::handleDragged,
                     [&](const SliceScene::Handle&, const Eigen::Vector3d& r) { dragged = r; });
    sendMouse(w, QEvent::MouseButtonPress, widgetPoint(path, d.targetRas), Qt::LeftButton,
              Qt::LeftButton);
    sendMouse(w, QEvent::MouseMove, widgetPoint(path, dest), Qt::NoButton, Qt::LeftButton);
    EXPECT_LT((dragged - dest).norm(), 1.0);
    EXPECT_LT((path.scene().plane().up - before.up).norm(), 1e-12) << "turned while dragging";
    sendMouse(w, QEvent::MouseButtonRelease, widgetPoint(path, dest), Qt::LeftButton, Qt::NoButton);
    const SlicePlane after = path.scene().plane();
    EXPECT_LT((after.up + (dragged - d.entryRas).normalized()).norm(), 1e-9)
        << "up is target to entry";
    EXPECT_NEAR(path.scene().distanceToPlaneMm(d.entryRas), 0.0, 1e-9);
}

// The row arrangement puts the views side by side, left to right.
TEST_P(SliceViewsTest, RowArrangement) {
    views.setArrangement(SliceViewsWidget::Arrangement::Row);
    QTest::qWait(50);
    EXPECT_EQ(views.view(0).y(), views.view(1).y());
    EXPECT_EQ(views.view(1).y(), views.view(2).y());
    EXPECT_LT(views.view(0).x(), views.view(1).x());
    EXPECT_LT(views.view(1).x(), views.view(2).x());
    views.setArrangement(SliceViewsWidget::Arrangement::Grid);
    QTest::qWait(50);
    EXPECT_GT(views.view(2).y(), views.view(0).y());
}

// The capture shows the slice: the lesion's grey at the target with W/L 400/40.
TEST_P(SliceViewsTest, CaptureShowsTheLesion) {
    const PhantomDesign& d = phantom(GetParam()).design;
    SliceViewWidget& axial = views.view(0);
    views.setWindowLevel(400, 40);
    axial.scene().setCrosshairVisible(false);
    const QImage img = axial.captureSlice();
    const Eigen::Vector2d p = axial.scene().rasToDisplay(d.targetRas);
    const QColor c =
        img.pixelColor(int(std::lround(p.x())), img.height() - 1 - int(std::lround(p.y())));
    EXPECT_NEAR(c.redF(), (120.0 + 160.0) / 400.0, 0.06);
}

INSTANTIATE_TEST_SUITE_P(AxialAndOblique, SliceViewsTest, ::testing::Values(0.0, 25.0));
