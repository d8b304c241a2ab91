// The slice views' render layer (render/SliceScene.h) on the CT phantom, drawn into an
// off-screen VTK window under Xvfb; pixels read back with a fixed window/level. Geometry is
// checked against the phantom's design and 3D Slicer's conventions, worked out without VTK.
#include <gtest/gtest.h>

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkRenderWindow.h>
#include <vtkWindowToImageFilter.h>

#include <cmath>
#include <memory>
#include <vector>

#include "devices/files/ScenarioFile.h"
#include "devices/phantom/Phantom.h"
#include "render/Scene.h"
#include "render/SliceScene.h"

using vrcm::SliceOrientation;
using vrcm::SliceScene;
using vrcm::Vector3d;

namespace {

constexpr int kW = 500, kH = 420;

// W/L 400/40: grey = (HU - (40 - 200)) / 400, clamped: lesion 120 -> 0.70, tissue 45 -> 0.51,
// fat -90 -> 0.18, air -> 0.
double expectedGrey(double hu) { return std::clamp((hu + 160.0) / 400.0, 0.0, 1.0); }

struct Phantom {
    vrcm::PhantomDesign design;
    std::shared_ptr<const vrcm::Volume> volume;
};

Phantom makePhantom(double obliqueDeg) {
    vrcm::PhantomOptions o;
    o.obliqueDeg = obliqueDeg;
    o.noiseHu = 0.0;
    auto d = vrcm::designPhantom(vrcm::loadScenario("default"), o);
    EXPECT_TRUE(d.ok()) << d.message();
    Phantom p{*d, nullptr};
    p.volume = std::make_shared<const vrcm::Volume>(vrcm::renderPhantom(p.design));
    return p;
}

const Phantom& axialPhantom() {
    static const Phantom p = makePhantom(0.0);
    return p;
}
const Phantom& obliquePhantom() {
    static const Phantom p = makePhantom(25.0);
    return p;
}

struct Pixels {
    std::vector<unsigned char> rgb;
    int w = 0, h = 0;
    // Colour at display (x, y), origin bottom left, 0..1.
    Eigen::Vector3d at(const Eigen::Vector2d& p) const {
        const int ix = int(std::lround(p.x())), iy = int(std::lround(p.y()));
        if (ix < 0 || iy < 0 || ix >= w || iy >= h) return Eigen::Vector3d(-1, -1, -1);
        const size_t i = (size_t(iy) * size_t(w) + size_t(ix)) * 3;
        return Eigen::Vector3d(rgb[i], rgb[i + 1], rgb[i + 2]) / 255.0;
    }
};

Pixels grab(vtkRenderWindow* window) {
    window->Render();
    vtkNew<vtkWindowToImageFilter> f;
    f->SetInput(window);
    f->SetInputBufferTypeToRGB();
    f->ReadFrontBufferOff();
    f->Update();
    vtkImageData* img = f->GetOutput();
    int dims[3];
    img->GetDimensions(dims);
    const auto* px = static_cast<unsigned char*>(img->GetScalarPointer());
    Pixels out;
    out.w = dims[0];
    out.h = dims[1];
    out.rgb.assign(px, px + size_t(dims[0]) * size_t(dims[1]) * 3);
    return out;
}

Eigen::Vector3d color(const double c[3]) { return {c[0], c[1], c[2]}; }

class SliceSceneTest : public ::testing::Test {
  protected:
    void SetUp() override {
        window->SetOffScreenRendering(1);
        window->SetSize(kW, kH);
        scene.attach(window);
        scene.setWindowLevel(400.0, 40.0);
    }
    vtkNew<vtkRenderWindow> window;
    SliceScene scene;
};

}  // namespace

// (a) An axial slice through the target shows the lesion's HU at the target's display point,
// soft tissue beside it and air outside the box; on the axial grid and on a 25-degree oblique
// one (resampled through the grid's exact geometry).
TEST_F(SliceSceneTest, AxialSliceThroughTargetShowsLesionTissueAndAir) {
    for (const Phantom* p : {&axialPhantom(), &obliquePhantom()}) {
        const vrcm::PhantomDesign& d = p->design;
        scene.setVolume(p->volume);
        scene.setOrientation(SliceOrientation::Axial);
        scene.setCrosshair(d.targetRas);
        scene.setCrosshairVisible(false);
        EXPECT_NEAR(scene.sliceOffsetMm(), d.targetRas.z(), 1e-9);
        const Pixels img = grab(window);
        const double tol = 0.06;
        const Eigen::Vector3d lesion = img.at(scene.rasToDisplay(d.targetRas));
        EXPECT_NEAR(lesion.x(), expectedGrey(d.hu.lesion), tol) << d.options.obliqueDeg;
        EXPECT_NEAR(lesion.y(), lesion.x(), 0.01);
        // 15 mm to the patient's right of the lesion centre (radius 7.5): soft tissue.
        const Vector3d tissue = d.targetRas + Vector3d(15, 0, 0);
        EXPECT_NEAR(img.at(scene.rasToDisplay(tissue)).x(), expectedGrey(d.hu.tissue), tol);
        // 5 mm beyond the box's right face: air (black), still inside the grid's margin.
        const Vector3d air(d.boxCentreRas.x() + d.boxSizeMm.x() / 2 + 5, d.targetRas.y(),
                           d.targetRas.z());
        EXPECT_LT(img.at(scene.rasToDisplay(air)).x(), 0.03);
        // The patient's right is on the screen's left (Slicer's axial view).
        EXPECT_LT(scene.rasToDisplay(air).x(), scene.rasToDisplay(d.targetRas).x());
    }
}

// (b) Display -> RAS -> display is the identity on the slice plane in every orientation, a point
// off the plane picks its projection, and a pick lies on the plane.
TEST_F(SliceSceneTest, DisplayAndRasRoundTripInEveryOrientation) {
    for (const Phantom* p : {&axialPhantom(), &obliquePhantom()}) {
        const vrcm::PhantomDesign& d = p->design;
        scene.setVolume(p->volume);
        scene.setPlan(d.entryRas + Vector3d(20, 0, 15), d.targetRas);  // an oblique path too
        for (SliceOrientation o :
             {SliceOrientation::Axial, SliceOrientation::Sagittal, SliceOrientation::Coronal,
              SliceOrientation::AlongPath, SliceOrientation::AcrossPath}) {
            scene.setOrientation(o);
            scene.setSliceOffsetMm(o == SliceOrientation::Axial ? d.targetRas.z() + 3.0 : 2.0);
            window->Render();
            for (const Eigen::Vector2d& px :
                 {Eigen::Vector2d(37.5, 61.25), Eigen::Vector2d(250, 210),
                  Eigen::Vector2d(430.5, 390)}) {
                const std::optional<Vector3d> ras = scene.displayToRas(px);
                ASSERT_TRUE(ras) << toString(o);
                EXPECT_NEAR(scene.distanceToPlaneMm(*ras), 0.0, 1e-9) << toString(o);
                EXPECT_LT((scene.rasToDisplay(*ras) - px).norm(), 1e-6) << toString(o);
            }
            const vrcm::SlicePlane pl = scene.plane();
            const Vector3d on = pl.toRas(12.0, -7.0);
            const Vector3d off = on + 4.0 * pl.normal;
            EXPECT_LT((*scene.displayToRas(scene.rasToDisplay(off)) - on).norm(), 1e-6)
                << toString(o);
            // Screen right and up are the plane's right and up.
            EXPECT_GT(scene.rasToDisplay(on + pl.right).x(), scene.rasToDisplay(on).x() + 0.5);
            EXPECT_GT(scene.rasToDisplay(on + pl.up).y(), scene.rasToDisplay(on).y() + 0.5);
        }
    }
}

// (c) The edge letters as 3D Slicer shows its views (vtkMRMLSliceNode's sliceToRAS), the position
// text, and the nearest patient axis on oblique path views.
TEST_F(SliceSceneTest, OrientationLettersFollowSlicer) {
    const vrcm::PhantomDesign& d = obliquePhantom().design;  // the grid does not turn the views
    scene.setVolume(obliquePhantom().volume);
    struct Want {
        SliceOrientation o;
        const char *left, *right, *top, *bottom;
    };
    for (const Want& w : {Want{SliceOrientation::Axial, "R", "L", "A", "P"},
                          Want{SliceOrientation::Sagittal, "A", "P", "S", "I"},
                          Want{SliceOrientation::Coronal, "R", "L", "S", "I"}}) {
        scene.setOrientation(w.o);
        const SliceScene::EdgeLetters l = scene.edgeLetters();
        EXPECT_EQ(l.left, w.left) << toString(w.o);
        EXPECT_EQ(l.right, w.right) << toString(w.o);
        EXPECT_EQ(l.top, w.top) << toString(w.o);
        EXPECT_EQ(l.bottom, w.bottom) << toString(w.o);
    }
    scene.setOrientation(SliceOrientation::Axial);
    scene.setSliceOffsetMm(-12.5);
    EXPECT_EQ(scene.slicePositionText(), "I 12.5 mm");
    scene.setSliceOffsetMm(d.targetRas.z());
    EXPECT_NE(scene.cornerText(2).find("Axial"), std::string::npos);
    EXPECT_EQ(scene.cornerText(1), "RAS, mm");
    EXPECT_EQ(scene.cornerText(0), "W 400  L 40");

    // The phantom's plan runs straight down the anterior axis: along it, entry on top (A);
    // across it, seen from the entry (anterior), as the coronal view.
    scene.setPlan(d.entryRas, d.targetRas);
    scene.setOrientation(SliceOrientation::AlongPath);
    EXPECT_EQ(scene.edgeLetters().top, "A");
    EXPECT_EQ(scene.edgeLetters().bottom, "P");
    EXPECT_EQ(scene.slicePositionText(), "offset 0.0 mm");
    scene.setOrientation(SliceOrientation::AcrossPath);
    EXPECT_EQ(scene.edgeLetters().left, "R");
    EXPECT_EQ(scene.edgeLetters().top, "S");
    // A path tilted 60 degrees from A towards the patient's left: the screen's up is nearest L.
    const Vector3d tilted =
        d.targetRas + 80.0 * Vector3d(-std::sin(M_PI / 3), std::cos(M_PI / 3), 0.0);
    scene.setPlan(tilted, d.targetRas);
    scene.setOrientation(SliceOrientation::AlongPath);
    EXPECT_EQ(scene.edgeLetters().top, "L");
    EXPECT_EQ(scene.edgeLetters().bottom, "R");
    EXPECT_EQ(vrcm::nearestPatientAxisLetter(Vector3d(0.2, -0.9, 0.3)), "P");
}

// (c) "Rotate to volume plane" on the 25-degree oblique grid: each view lies in the grid's own
// planes (normal along a grid axis, steps of its spacing), its letters the nearest patient axes.
TEST_F(SliceSceneTest, RotateToVolumePlaneOnAnObliqueGrid) {
    const vrcm::Volume& v = *obliquePhantom().volume;
    scene.setVolume(obliquePhantom().volume);
    scene.setRotateToVolumePlane(true);
    const Eigen::Matrix3d dir = v.ijkToRas().block<3, 3>(0, 0).colwise().normalized();
    struct Want {
        SliceOrientation o;
        int normalAxis;  // the grid axis (i, j, k) nearest the view's normal
        const char *left, *top;
    };
    for (const Want& w :
         {Want{SliceOrientation::Axial, 2, "R", "A"}, Want{SliceOrientation::Sagittal, 0, "A", "S"},
          Want{SliceOrientation::Coronal, 1, "R", "S"}}) {
        scene.setOrientation(w.o);
        const vrcm::SlicePlane p = scene.plane();
        EXPECT_NEAR(std::abs(p.normal.dot(dir.col(w.normalAxis))), 1.0, 1e-12) << toString(w.o);
        EXPECT_NEAR(p.right.dot(p.up), 0.0, 1e-12);
        EXPECT_GT(std::acos(std::abs(p.normal.dot(slicePlane(w.o, 0, {}, {}).normal))), 0.1)
            << "turned off the patient plane";
        EXPECT_DOUBLE_EQ(scene.sliceStepMm(), v.spacingMm[w.normalAxis]);
        EXPECT_EQ(scene.edgeLetters().left, w.left) << toString(w.o);
        EXPECT_EQ(scene.edgeLetters().top, w.top) << toString(w.o);
        window->Render();
        const Eigen::Vector2d px(200, 150);
        EXPECT_LT((scene.rasToDisplay(*scene.displayToRas(px)) - px).norm(), 1e-6);
    }
    scene.setRotateToVolumePlane(false);
    EXPECT_NEAR(scene.plane().normal.dot(Vector3d(0, 1, 0)), 1.0, 1e-12);  // coronal again
}

// (d) The planned path: the whole line on the view along it, a dot at the target across it.
// A path view that got its volume before its plan (the planner opens a volume, then its
// plan): it showed the axial fallback's clamped offset and no path once the plan came.
TEST_F(SliceSceneTest, APathViewGoesThroughThePathOnceThePlanArrives) {
    const vrcm::PhantomDesign& d = obliquePhantom().design;
    scene.setOrientation(SliceOrientation::AlongPath);
    scene.setVolume(obliquePhantom().volume);
    scene.setSliceOffsetMm(scene.sliceRange().first +
                           5.0);  // the fallback scrolled (or clamped) off 0
    ASSERT_GT(std::abs(scene.sliceOffsetMm()), 3.0);
    scene.setPlan(d.entryRas, d.targetRas);
    scene.setCrosshairVisible(false);
    EXPECT_DOUBLE_EQ(scene.sliceOffsetMm(), 0.0);
    Pixels img = grab(window);
    const Vector3d mid = 0.5 * (d.entryRas + d.targetRas);
    EXPECT_LT(
        (img.at(scene.rasToDisplay(mid)) - color(SliceScene::kPathColor)).cwiseAbs().maxCoeff(),
        0.12);
}

TEST_F(SliceSceneTest, PathDrawnAlongAndAcross) {
    const vrcm::PhantomDesign& d = obliquePhantom().design;
    scene.setVolume(obliquePhantom().volume);
    const Vector3d entry = d.entryRas + Vector3d(25, 0, 20);  // oblique to the grid and the axes
    scene.setPlan(entry, d.targetRas);
    scene.setCrosshairVisible(false);
    scene.setOrientation(SliceOrientation::AlongPath);
    Pixels img = grab(window);
    const Eigen::Vector3d pathColor = color(SliceScene::kPathColor);
    for (double t = 0.15; t < 0.86; t += 0.1) {
        const Vector3d p = entry + t * (d.targetRas - entry);
        EXPECT_LT((img.at(scene.rasToDisplay(p)) - pathColor).cwiseAbs().maxCoeff(), 0.12) << t;
    }
    EXPECT_LT(
        (img.at(scene.rasToDisplay(entry)) - color(SliceScene::kEntryColor)).cwiseAbs().maxCoeff(),
        0.12);
    // The entry is above the target on screen.
    EXPECT_GT(scene.rasToDisplay(entry).y(), scene.rasToDisplay(d.targetRas).y() + 50);

    scene.setOrientation(SliceOrientation::AcrossPath);
    img = grab(window);
    const Eigen::Vector2d at = scene.rasToDisplay(d.targetRas);
    EXPECT_LT((img.at(at) - pathColor).cwiseAbs().maxCoeff(), 0.12);
    // Around the dot, the target's disc (radius 3 mm, the dot's 1.4 mm).
    const Eigen::Vector2d beside = scene.rasToDisplay(d.targetRas + 2.3 * scene.plane().right);
    EXPECT_LT((img.at(beside) - color(SliceScene::kTargetColor)).cwiseAbs().maxCoeff(), 0.12);
    // 20 mm towards the entry: the target is out of reach (hidden), the path still crosses.
    scene.setSliceOffsetMm(20.0);
    img = grab(window);
    EXPECT_LT((img.at(at) - pathColor).cwiseAbs().maxCoeff(), 0.12);
    EXPECT_GT((img.at(beside) - color(SliceScene::kTargetColor)).cwiseAbs().maxCoeff(), 0.3);
    EXPECT_FALSE(scene.handleAt(at, 10.0));
}

// The live needle: its shaft in cyan where it lies in the slice, its tip white; faint where off.
TEST_F(SliceSceneTest, NeedleDrawnWithItsTip) {
    const vrcm::PhantomDesign& d = axialPhantom().design;
    scene.setVolume(axialPhantom().volume);
    scene.setOrientation(SliceOrientation::Axial);
    scene.setCrosshair(d.targetRas);
    scene.setCrosshairVisible(false);
    const Vector3d base = d.targetRas + Vector3d(-30, 50, 0),
                   tip = d.targetRas + Vector3d(-10, 20, 0);
    scene.setNeedle(std::make_pair(base, tip));
    Pixels img = grab(window);
    const Eigen::Vector3d cyan = color(SliceScene::kNeedleColor);
    EXPECT_LT((img.at(scene.rasToDisplay(0.5 * (base + tip))) - cyan).cwiseAbs().maxCoeff(), 0.12);
    EXPECT_GT(img.at(scene.rasToDisplay(tip)).minCoeff(), 0.9);  // white
    // Tilted out of the slice: the in-slab part solid near the tip, the far part faint.
    const Vector3d high = base + Vector3d(0, 0, 30);
    scene.setNeedle(std::make_pair(high, tip));
    img = grab(window);
    const Eigen::Vector3d far = img.at(scene.rasToDisplay(high + 0.3 * (tip - high)));
    EXPECT_GT((far - cyan).cwiseAbs().maxCoeff(), 0.2) << "faint off the slice";
    EXPECT_GT(far.z(), far.x() + 0.1) << "but drawn";
    scene.setNeedle(std::nullopt);
    img = grab(window);
    EXPECT_GT((img.at(scene.rasToDisplay(0.5 * (base + tip))) - cyan).cwiseAbs().maxCoeff(), 0.2);
}

// The grid's storage order does not matter: the phantom stored with i reversed (direction column
// negated, a left-handed grid) shows the same slices, pixel for pixel, in every orientation.
TEST_F(SliceSceneTest, FlippedGridShowsTheSameSlices) {
    const vrcm::Volume& a = *axialPhantom().volume;
    auto flipped = std::make_shared<vrcm::Volume>(a);
    flipped->directionLps.col(0) *= -1.0;
    flipped->originLps = a.ijkToLps(Vector3d(a.size[0] - 1, 0, 0));
    for (int k = 0; k < a.size[2]; ++k)
        for (int j = 0; j < a.size[1]; ++j)
            for (int i = 0; i < a.size[0]; ++i)
                flipped->voxels[flipped->index(i, j, k)] = a.at(a.size[0] - 1 - i, j, k);
    ASSERT_TRUE(flipped->validate().ok());
    const Vector3d at = axialPhantom().design.targetRas + Vector3d(7, 3, 2);
    scene.setCrosshairVisible(false);
    for (SliceOrientation o :
         {SliceOrientation::Axial, SliceOrientation::Sagittal, SliceOrientation::Coronal}) {
        scene.setVolume(axialPhantom().volume);
        scene.setOrientation(o);
        scene.setCrosshair(at);
        const Pixels one = grab(window);
        scene.setVolume(flipped);
        scene.setOrientation(o);
        scene.setCrosshair(at);
        const Pixels two = grab(window);
        ASSERT_EQ(one.rgb.size(), two.rgb.size());
        int worst = 0;
        for (std::size_t i = 0; i < one.rgb.size(); ++i)
            worst = std::max(worst, std::abs(int(one.rgb[i]) - int(two.rgb[i])));
        EXPECT_LE(worst, 2) << toString(o);
    }
}

// Zoom keeps the point under the cursor, pan moves the content with the mouse, R fits again.
TEST_F(SliceSceneTest, ZoomAndPan) {
    const vrcm::PhantomDesign& d = axialPhantom().design;
    scene.setVolume(axialPhantom().volume);
    scene.setCrosshair(d.targetRas);
    window->Render();
    const Vector3d a = d.targetRas, b = d.targetRas + Vector3d(20, 0, 0);
    const double before = (scene.rasToDisplay(a) - scene.rasToDisplay(b)).norm();
    const Eigen::Vector2d cursor(140, 300);
    const Vector3d under = *scene.displayToRas(cursor);
    scene.zoomBy(2.0, cursor);
    EXPECT_DOUBLE_EQ(scene.zoom(), 2.0);
    EXPECT_LT((*scene.displayToRas(cursor) - under).norm(), 1e-6);
    EXPECT_NEAR((scene.rasToDisplay(a) - scene.rasToDisplay(b)).norm(), 2 * before, 1e-6);
    const Vector3d grabbed = *scene.displayToRas({200, 200});
    scene.panDisplay({200, 200}, {260, 170});
    EXPECT_LT((*scene.displayToRas({260, 170}) - grabbed).norm(), 1e-6);
    scene.resetView();
    EXPECT_NEAR((scene.rasToDisplay(a) - scene.rasToDisplay(b)).norm(), before, 1e-6);
    scene.zoomBy(3.0);
    scene.setOrientation(SliceOrientation::Coronal);
    EXPECT_DOUBLE_EQ(scene.zoom(), 1.0);
}

// Points off the slice fade, then vanish; handles are found by their display position.
TEST_F(SliceSceneTest, HandlesAndFading) {
    const vrcm::PhantomDesign& d = axialPhantom().design;
    scene.setVolume(axialPhantom().volume);
    scene.setPlan(d.entryRas, d.targetRas);
    std::vector<std::pair<std::string, Vector3d>> fids;
    for (const auto& f : d.fiducials) fids.emplace_back(f.label, f.ras);
    scene.setFiducials(fids);
    scene.setOrientation(SliceOrientation::Axial);
    scene.setCrosshair(d.targetRas);
    window->Render();
    auto h = scene.handleAt(scene.rasToDisplay(d.targetRas) + Eigen::Vector2d(3, -2));
    ASSERT_TRUE(h);
    EXPECT_EQ(h->kind, SliceScene::Handle::Kind::Target);
    h = scene.handleAt(scene.rasToDisplay(d.entryRas));
    ASSERT_TRUE(h);
    EXPECT_EQ(h->kind, SliceScene::Handle::Kind::Entry);
    // Fiducial F-5 on the right face: on its own axial slice it is a handle, 8 mm away not.
    scene.setCrosshair(d.fiducials[4].ras);
    h = scene.handleAt(scene.rasToDisplay(d.fiducials[4].ras));
    ASSERT_TRUE(h);
    EXPECT_EQ(h->kind, SliceScene::Handle::Kind::Fiducial);
    EXPECT_EQ(h->index, 4);
    scene.setSliceOffsetMm(d.fiducials[4].ras.z() + 8.0);
    EXPECT_FALSE(scene.handleAt(scene.rasToDisplay(d.fiducials[4].ras)));
}

// Slicing: the range is the grid's extent along the normal, a step its spacing there.
TEST_F(SliceSceneTest, ScrollStepsBySpacingWithinRange) {
    const vrcm::PhantomDesign& d = axialPhantom().design;
    scene.setVolume(axialPhantom().volume);
    scene.setOrientation(SliceOrientation::Axial);
    EXPECT_DOUBLE_EQ(scene.sliceStepMm(), d.options.spacingMm.z());
    scene.setSliceOffsetMm(d.targetRas.z());
    scene.scroll(2);
    EXPECT_NEAR(scene.sliceOffsetMm(), d.targetRas.z() + 2 * d.options.spacingMm.z(), 1e-9);
    const auto [lo, hi] = scene.sliceRange();
    const vrcm::Volume& v = *axialPhantom().volume;
    EXPECT_NEAR(hi - lo, v.size[2] * v.spacingMm.z(), 1e-6);
    scene.scroll(100000);
    EXPECT_DOUBLE_EQ(scene.sliceOffsetMm(), hi);
    scene.setOrientation(SliceOrientation::Sagittal);
    EXPECT_DOUBLE_EQ(scene.sliceStepMm(), d.options.spacingMm.x());
    EXPECT_EQ(scene.presetWindowLevel(vrcm::WindowPreset::CtBone), std::make_pair(1000.0, 400.0));
    EXPECT_EQ(scene.presetWindowLevel(vrcm::WindowPreset::CtLung), std::make_pair(1400.0, -500.0));
    const auto [aw, al] = scene.presetWindowLevel(vrcm::WindowPreset::Auto);
    EXPECT_GT(aw, 500.0);  // air to tissue
    EXPECT_LT(al, 0.0);
}

// (f) The 3-D scene's slices stand where the registration puts them: looking down the image's
// superior axis in the tracker frame, the target's display point shows the lesion, tissue
// beside it, air beyond the box.
TEST(SceneVolumeSlices, DrawnAtTheirTrackerPlace) {
    vtkNew<vtkRenderWindow> window;
    window->SetOffScreenRendering(1);
    window->SetSize(kW, kH);
    vrcm::Scene scene;
    scene.attach(window);
    const Phantom& p = obliquePhantom();
    const vrcm::PhantomDesign& d = p.design;
    scene.setVolumeSlices(p.volume, d.imageToTracker, d.targetRas);
    scene.setVolumeSlicesWindowLevel(400.0, 40.0);
    EXPECT_TRUE(scene.isDrawn(vrcm::SceneItem::VolumeSlices));
    EXPECT_TRUE(scene.actorVisible(vrcm::SceneItem::VolumeSlices));
    const vrcm::Pose& T = d.imageToTracker;
    vrcm::Scene::CameraPose cam;
    cam.focalPointMm = T * d.targetRas;
    cam.positionMm = T * (d.targetRas + Vector3d(0, 0, 600));
    cam.viewUp = T.linear() * Vector3d(0, 1, 0);
    scene.setCamera(cam);
    const Pixels img = grab(window);
    const auto grey = [&](const Vector3d& ras) {
        return img.at(scene.worldToDisplay(T * ras)).x();
    };
    EXPECT_NEAR(grey(d.targetRas), expectedGrey(d.hu.lesion), 0.06);
    EXPECT_NEAR(grey(d.targetRas + Vector3d(15, 5, 0)), expectedGrey(d.hu.tissue), 0.06);
    const Vector3d air(d.boxCentreRas.x() + d.boxSizeMm.x() / 2 + 5, d.targetRas.y() + 5,
                       d.targetRas.z());
    EXPECT_LT(grey(air), 0.03);
    scene.setVisible(vrcm::SceneItem::VolumeSlices, false);
    EXPECT_FALSE(scene.actorVisible(vrcm::SceneItem::VolumeSlices));
    scene.clearVolumeSlices();
    EXPECT_FALSE(scene.isDrawn(vrcm::SceneItem::VolumeSlices));
}
