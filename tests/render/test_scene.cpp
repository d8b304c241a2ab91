// The render layer alone (no Qt widgets): the scene is drawn into an off-screen VTK window
// under Xvfb, and its projection, camera presets and picking are checked against geometry
// worked out independently of VTK.
#include <gtest/gtest.h>

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkWindowToImageFilter.h>

#include <cmath>
#include <vector>

#include "render/Scene.h"

using vrcm::Scene;
using vrcm::Vector3d;

namespace {

struct Rgb {
    double r, g, b;
};

class SceneTest : public ::testing::Test {
protected:
    void SetUp() override {
        window->SetOffScreenRendering(1);
        window->SetSize(kW, kH);
        scene.attach(window);
    }

    // Renders and returns the pixel colour (0..1) at display (x, y), origin bottom left.
    std::vector<unsigned char> grab() {
        window->Render();
        vtkNew<vtkWindowToImageFilter> f;
        f->SetInput(window);
        f->SetInputBufferTypeToRGB();
        f->ReadFrontBufferOff();
        f->Update();
        vtkImageData* img = f->GetOutput();
        const auto* px = static_cast<unsigned char*>(img->GetScalarPointer());
        return std::vector<unsigned char>(px, px + kW * kH * 3);
    }
    static Rgb at(const std::vector<unsigned char>& img, double x, double y) {
        const int ix = int(std::lround(x)), iy = int(std::lround(y));
        const size_t i = (size_t(iy) * kW + size_t(ix)) * 3;
        return {img[i] / 255.0, img[i + 1] / 255.0, img[i + 2] / 255.0};
    }
    static double diff(const Rgb& a, const Rgb& b) {
        return std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b);
    }
    Eigen::Vector2d project(const Vector3d& p) { return scene.worldToDisplay(p); }

    static constexpr int kW = 800, kH = 600;
    vtkNew<vtkRenderWindow> window;
    Scene scene;
    const Vector3d entry{20, 10, 40};
    const Vector3d target{-10, 0, -50};
};

TEST_F(SceneTest, NeedleTubeWithHighlightedTip) {
    const Vector3d tip(60, -40, 60), base(60, -40, 160);
    scene.setNeedle(tip, base);
    scene.resetCamera();
    const auto img = grab();
    ASSERT_TRUE(scene.hasNeedle());
    // Just behind the tip: the orange highlight (red well above blue).
    const Rgb t = at(img, project(tip + Vector3d(0, 0, 3)).x(), project(tip + Vector3d(0, 0, 3)).y());
    EXPECT_GT(t.r, 0.5);
    EXPECT_GT(t.r, t.b + 0.3) << "tip not highlighted";
    // Mid-shaft: grey, channels nearly equal and bright.
    const Eigen::Vector2d mid = project(0.5 * (tip + base));
    const Rgb m = at(img, mid.x(), mid.y());
    EXPECT_GT(m.r + m.g + m.b, 1.2);
    EXPECT_LT(std::abs(m.r - m.b), 0.2);

    scene.clearNeedle();
    const auto none = grab();
    EXPECT_GT(diff(at(img, mid.x(), mid.y()), at(none, mid.x(), mid.y())), 0.3);
}

TEST_F(SceneTest, PickOnSkinReturnsTheSurfacePoint) {
    scene.setPlan(entry, target);
    const Vector3d n = (entry - target).normalized();
    scene.setSkin(entry, n, 80.0, 220.0);
    scene.resetCamera();
    grab();
    // The ray through the entry's projection meets the skin at the entry itself.
    const Eigen::Vector2d pe = project(entry);
    const auto hit = scene.pickSkin(pe.x(), pe.y());
    ASSERT_TRUE(hit.has_value());
    EXPECT_LT((*hit - entry).norm(), 1e-6);

    // Another display point: the hit projects back onto it, lies on the outward side of the
    // cylinder's axis (through entry - R n) and within the patch.
    const Vector3d a = entry - 220.0 * n;
    const auto hit2 = scene.pickSkin(pe.x() + 40, pe.y() + 25);
    ASSERT_TRUE(hit2.has_value());
    const Eigen::Vector2d back = project(*hit2);
    EXPECT_NEAR(back.x(), pe.x() + 40, 1e-6);
    EXPECT_NEAR(back.y(), pe.y() + 25, 1e-6);
    EXPECT_GT((*hit2 - a).dot(n), 0.0);
    EXPECT_LE((*hit2 - entry).norm(), 80.0 * std::sqrt(2.0) + 1e-9);

    // Far outside the patch: no hit.
    EXPECT_FALSE(scene.pickSkin(2, 2).has_value());
    scene.clearSkin();
    EXPECT_FALSE(scene.pickSkin(pe.x(), pe.y()).has_value());
}

TEST_F(SceneTest, SkinIsACylinderThroughTheEntry) {
    const Vector3d n = (entry - target).normalized();
    scene.setSkin(entry, n, 80.0, 220.0);
    scene.resetCamera();
    grab();
    // Collect hits on a grid of display points; each lies at distance R from one common axis.
    std::vector<Vector3d> hits;
    const Eigen::Vector2d pe = project(entry);
    for (int i = -3; i <= 3; ++i)
        for (int j = -3; j <= 3; ++j)
            if (auto h = scene.pickSkin(pe.x() + 20 * i, pe.y() + 20 * j)) hits.push_back(*h);
    ASSERT_GT(hits.size(), 20u);
    // The axis lies in the plane perpendicular to n through entry - R n; scan its direction
    // over the tangent half circle for the one that puts every hit at distance R.
    const Vector3d t1 = n.unitOrthogonal(), t2 = n.cross(t1);
    const Vector3d a = entry - 220.0 * n;
    double bestErr = 1e9;
    for (int k = 0; k < 3600; ++k) {
        const double phi = vrcm::kPi * k / 3600.0;
        const Vector3d e2 = std::cos(phi) * t1 + std::sin(phi) * t2;
        double err = 0.0;
        for (const Vector3d& p : hits) err = std::max(err, std::abs((p - a).cross(e2).norm() - 220.0));
        bestErr = std::min(bestErr, err);
    }
    // Half a scan step (4.4e-4 rad) of axis error moves the distance of a hit within 80 mm of
    // the entry by at most 80 * 80 * 4.4e-4 / 220 = 0.013 mm.
    EXPECT_LT(bestErr, 0.03);
}

TEST_F(SceneTest, PickPlane) {
    scene.resetCamera();
    grab();
    const Vector3d p0(10, 20, -30), n(0.2, 0.3, 0.9);
    const Vector3d onPlane = p0 + Vector3d(0.9, -0.2, 0).normalized().cross(n.normalized()) * 25.0;
    const Eigen::Vector2d px = project(onPlane);
    const auto hit = scene.pickPlane(px.x(), px.y(), p0, n);
    ASSERT_TRUE(hit.has_value());
    EXPECT_LT((*hit - onPlane).norm(), 1e-6);
    EXPECT_NEAR((*hit - p0).dot(n.normalized()), 0.0, 1e-9);
}

TEST_F(SceneTest, HandlesUnderTheCursor) {
    scene.setPlan(entry, target);
    scene.resetCamera();
    grab();
    const Eigen::Vector2d pe = project(entry), pt = project(target);
    EXPECT_EQ(scene.handleAt(pe.x(), pe.y()), Scene::Handle::Entry);
    EXPECT_EQ(scene.handleAt(pt.x() + 2, pt.y() - 2), Scene::Handle::Target);
    EXPECT_EQ(scene.handleAt(5, 5), Scene::Handle::None);
    scene.clearPlan();
    EXPECT_EQ(scene.handleAt(pe.x(), pe.y()), Scene::Handle::None);
}

TEST_F(SceneTest, CameraPresetsLookAlongTheirLines) {
    scene.setPlan(entry, target);
    const Vector3d tip(60, -40, 60), base(90, -20, 150);
    scene.setNeedle(tip, base);
    window->Render();

    scene.viewAlongPath();
    window->Render();
    // Entry and target on one display point, the entry nearer the camera.
    EXPECT_LT((project(entry) - project(target)).norm(), 1e-6);
    scene.renderer()->SetWorldPoint(entry.x(), entry.y(), entry.z(), 1.0);
    scene.renderer()->WorldToDisplay();
    const double ze = scene.renderer()->GetDisplayPoint()[2];
    scene.renderer()->SetWorldPoint(target.x(), target.y(), target.z(), 1.0);
    scene.renderer()->WorldToDisplay();
    const double zt = scene.renderer()->GetDisplayPoint()[2];
    EXPECT_LT(ze, zt);

    scene.viewAlongNeedle();
    window->Render();
    EXPECT_LT((project(tip) - project(base)).norm(), 1e-6);
    // The tip is in the view (its point is inside the window).
    const Eigen::Vector2d p = project(tip);
    EXPECT_GT(p.x(), 0);
    EXPECT_LT(p.x(), kW);
    EXPECT_GT(p.y(), 0);
    EXPECT_LT(p.y(), kH);
}

// Issue 16, defect 10: looking down the path (and along the needle) the target must show, not
// the tracker axes, the sensor glyph or the entry sphere standing in front of it.
TEST_F(SceneTest, AlongViewsShowTheTarget) {
    // As in the default scenario at the start: the tracker's origin above the entry on the
    // path's line, the needle off the path, and (the worst case) its sensor glyph on the line.
    const Vector3d e(7.8, 7.8, -89.3), t(14.8, 14.8, -168.7);
    const Vector3d u = (t - e).normalized();
    scene.setPlan(e, t);
    scene.setNeedle(e + Vector3d(50, 0, 0), e + Vector3d(50, 0, 100));
    scene.setSensorPose(vrcm::makePose(vrcm::Matrix3d::Identity(), e - 40.0 * u));
    const auto targetShows = [&] {
        const std::vector<unsigned char> img = grab();
        const Eigen::Vector2d p = project(t);
        const Rgb c = at(img, p.x(), p.y());
        // The target's red dominates (behind the translucent entry; the opaque entry was green,
        // the sensor glyph grey).
        return c.r > c.g + 0.08 && c.r > c.b + 0.2;
    };
    scene.viewAlongPath();
    EXPECT_TRUE(scene.alongView());
    EXPECT_TRUE(targetShows()) << "along the path the target is hidden";
    scene.viewAlongNeedle();
    EXPECT_TRUE(targetShows()) << "along the needle the target is hidden";
    scene.resetCamera();
    EXPECT_FALSE(scene.alongView());
}

TEST_F(SceneTest, TrueStageAxesToggle) {
    const Vector3d origin(-60, 60, 0);
    vrcm::Matrix3d calibrated = vrcm::Matrix3d::Identity();
    vrcm::Matrix3d truth;
    truth << 0.8, 0.0, 0.0, 0.6, 1.0, 0.0, 0.0, 0.0, 1.0;  // axis 1 tilted by 36.9 deg
    scene.setCalibratedStageAxes(calibrated, origin);
    scene.setTrueStageAxes(truth, origin);
    scene.resetCamera();
    const Eigen::Vector2d mid = project(origin + 0.5 * 40.0 * truth.col(0));
    scene.setTrueStageAxesVisible(false);
    const auto hidden = grab();
    scene.setTrueStageAxesVisible(true);
    EXPECT_TRUE(scene.trueStageAxesVisible());
    const auto shown = grab();
    EXPECT_GT(diff(at(hidden, mid.x(), mid.y()), at(shown, mid.x(), mid.y())), 0.15)
        << "the true stage axis is not drawn when toggled on";
}

TEST_F(SceneTest, TrailGrowsAndClears) {
    for (int i = 0; i < 5; ++i) scene.appendTrailPoint(Vector3d(10.0 * i, 30, 20));
    EXPECT_EQ(scene.trailPointCount(), 5);
    scene.resetCamera();
    const auto withTrail = grab();
    scene.clearTrail();
    EXPECT_EQ(scene.trailPointCount(), 0);
    const auto without = grab();
    const Eigen::Vector2d p = project(Vector3d(25, 30, 20));
    EXPECT_GT(diff(at(withTrail, p.x(), p.y()), at(without, p.x(), p.y())), 0.2);
}

TEST_F(SceneTest, InsertionDepthIsShown) {
    scene.resetCamera();
    const auto before = grab();
    scene.setInsertion(42.5, 80.0);
    const auto after = grab();
    // Text at the bottom centre: some pixels in that band change.
    int changed = 0;
    for (int x = kW / 2 - 120; x < kW / 2 + 120; ++x)
        for (int y = 10; y < 50; ++y)
            if (diff(at(before, x, y), at(after, x, y)) > 0.3) ++changed;
    EXPECT_GT(changed, 50);
    EXPECT_EQ(scene.insertionText(), "Insertion  42.5 / 80.0 mm");
    // Deeper than planned is said (issue 16, defect 13: "84.4 / 84.3 mm" without comment).
    scene.setInsertion(84.4, 84.3);
    EXPECT_EQ(scene.insertionText(), "Insertion  84.4 / 84.3 mm (0.1 mm past the plan)");
    scene.setInsertion(84.3, 84.3);
    EXPECT_EQ(scene.insertionText(), "Insertion  84.3 / 84.3 mm");
    scene.clearInsertion();
    EXPECT_EQ(scene.insertionText(), "");
}

}  // namespace

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    return RUN_ALL_TESTS();
}

// The Data module's checkboxes (issue 16, Slicer habits): a hidden item stays hidden whatever is
// drawn afterwards (a new plan, a needle pose, a run's trail), is not grabbed as a handle, and
// shows what was drawn meanwhile once shown again; its pixels go with it.
TEST_F(SceneTest, HiddenItemsStayHiddenWhenRedrawn) {
    using vrcm::SceneItem;
    const Vector3d tip(60, -40, 60), base(60, -40, 160);
    scene.setPlan(entry, target);
    scene.setNeedle(tip, base);
    scene.resetCamera();
    for (int i = 0; i < vrcm::kSceneItemCount; ++i)
        EXPECT_EQ(scene.isVisible(SceneItem(i)), SceneItem(i) != SceneItem::TrueStageAxes)
            << vrcm::toString(SceneItem(i));
    const Eigen::Vector2d mid = project(0.5 * (tip + base));
    const auto shown = grab();

    scene.setVisible(SceneItem::Needle, false);
    scene.setVisible(SceneItem::Target, false);
    scene.setVisible(SceneItem::Trail, false);
    scene.setVisible(SceneItem::Sensor, false);
    EXPECT_FALSE(scene.actorVisible(SceneItem::Needle));
    EXPECT_TRUE(scene.isDrawn(SceneItem::Needle));
    const auto hidden = grab();
    EXPECT_GT(diff(at(shown, mid.x(), mid.y()), at(hidden, mid.x(), mid.y())), 0.3)
        << "the hidden needle is still drawn";

    // What a run draws: a new pose, the plan again, the trail, the sensor.
    const Vector3d tip2 = tip + Vector3d(5, 0, 0);
    scene.setNeedle(tip2, base);
    scene.setPlan(entry, target);
    scene.appendTrailPoint(tip2);
    scene.setSensorPose(vrcm::Pose::Identity());
    for (SceneItem i :
         {SceneItem::Needle, SceneItem::Target, SceneItem::Trail, SceneItem::Sensor}) {
        EXPECT_FALSE(scene.actorVisible(i)) << vrcm::toString(i) << " shown again by a redraw";
        EXPECT_TRUE(scene.isDrawn(i)) << vrcm::toString(i);
    }
    EXPECT_TRUE(scene.actorVisible(SceneItem::Entry));
    EXPECT_TRUE(scene.hasPlan());  // hidden, not gone
    // A hidden target is not there to grab; the entry still is.
    const Eigen::Vector2d t = project(target), e = project(entry);
    EXPECT_EQ(scene.handleAt(t.x(), t.y()), Scene::Handle::None);
    EXPECT_EQ(scene.handleAt(e.x(), e.y()), Scene::Handle::Entry);
    // The views along a line and back leave a hidden tracker frame hidden.
    scene.setVisible(SceneItem::TrackerAxes, false);
    scene.viewAlongPath();
    scene.resetCamera();
    EXPECT_FALSE(scene.actorVisible(SceneItem::TrackerAxes));

    scene.setVisible(SceneItem::Needle, true);
    EXPECT_TRUE(scene.actorVisible(SceneItem::Needle));
    EXPECT_EQ(scene.needleTipMm(), tip2);
    scene.setVisible(SceneItem::Trail, true);
    EXPECT_TRUE(scene.actorVisible(SceneItem::Trail));
    // Cleared while shown: nothing on screen, though wanted.
    scene.clearTrail();
    EXPECT_FALSE(scene.actorVisible(SceneItem::Trail));
    EXPECT_TRUE(scene.isVisible(SceneItem::Trail));
}

// The orientation marker: the tracker's x, y, z until an image is registered, then the image's
// R, A, S turned as the registration turns them (issue 16, "Slicer habits").
TEST_F(SceneTest, OrientationMarkerSaysRasOnceAnImageIsRegistered) {
    EXPECT_EQ(scene.orientationLabels(), "x y z");
    EXPECT_TRUE(scene.orientationMatrix().isIdentity(1e-12));
    const vrcm::Matrix3d r =
        Eigen::AngleAxisd(0.7, Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    scene.setImageOrientation(r);
    EXPECT_EQ(scene.orientationLabels(), "R A S");
    EXPECT_LT((scene.orientationMatrix() - r).norm(), 1e-12);
    scene.setImageOrientation(std::nullopt);
    EXPECT_EQ(scene.orientationLabels(), "x y z");
    EXPECT_TRUE(scene.orientationMatrix().isIdentity(1e-12));
}
