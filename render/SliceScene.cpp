#include "render/SliceScene.h"

#include <vtkActor.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCoordinate.h>
#include <vtkCornerAnnotation.h>
#include <vtkImageActor.h>
#include <vtkImageData.h>
#include <vtkImageMapper3D.h>
#include <vtkImageProperty.h>
#include <vtkImageReslice.h>
#include <vtkLineSource.h>
#include <vtkNew.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRegularPolygonSource.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "render/detail/VolumeImage.h"

namespace vrcm {

namespace {

constexpr double kDiscRadiusMm = 3.0;       // entry, target, fiducials at full size
constexpr double kSmallDiscRadiusMm = 1.4;  // the path's crossing, the needle tip
constexpr double kOverlayW = 1.0;           // overlays lie this far in front of the image
constexpr double kCameraDistance = 1000.0;

void setColor(vtkActor* a, const double c[3]) { a->GetProperty()->SetColor(c[0], c[1], c[2]); }

std::string formatMm(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f mm", std::abs(v) < 0.05 ? 0.0 : v);
    return buf;
}

// A filled disc in the view's plane (a point glyph).
struct Disc {
    vtkNew<vtkRegularPolygonSource> source;
    vtkNew<vtkActor> actor;
    void build(vtkRenderer* r, const double c[3]) {
        source->SetNumberOfSides(28);
        source->GeneratePolygonOn();
        source->GeneratePolylineOff();
        source->SetNormal(0, 0, 1);
        vtkNew<vtkPolyDataMapper> m;
        m->SetInputConnection(source->GetOutputPort());
        actor->SetMapper(m);
        setColor(actor, c);
        actor->GetProperty()->SetLighting(false);
        actor->SetVisibility(false);
        actor->PickableOff();
        r->AddActor(actor);
    }
    void place(double u, double v, double w, double radius, double opacity) {
        source->SetCenter(u, v, w);
        source->SetRadius(radius);
        actor->GetProperty()->SetOpacity(opacity);
        actor->SetVisibility(true);
    }
    void hide() { actor->SetVisibility(false); }
};

struct Line {
    vtkNew<vtkLineSource> source;
    vtkNew<vtkActor> actor;
    void build(vtkRenderer* r, const double c[3], double width, double opacity) {
        vtkNew<vtkPolyDataMapper> m;
        m->SetInputConnection(source->GetOutputPort());
        actor->SetMapper(m);
        setColor(actor, c);
        actor->GetProperty()->SetLineWidth(float(width));
        actor->GetProperty()->SetOpacity(opacity);
        actor->GetProperty()->SetLighting(false);
        actor->SetVisibility(false);
        actor->PickableOff();
        r->AddActor(actor);
    }
    void place(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double w) {
        source->SetPoint1(a.x(), a.y(), w);
        source->SetPoint2(b.x(), b.y(), w);
        actor->SetVisibility(true);
    }
    void hide() { actor->SetVisibility(false); }
};

// A 3-D segment drawn on a slice: its projection faint, the part within the slab of
// +-half a slice step solid, and the point where it crosses the plane marked.
struct Segment {
    Line faint, solid;
    Disc crossing;
    void build(vtkRenderer* r, const double c[3], double width) {
        faint.build(r, c, width, 0.40);
        solid.build(r, c, width + 1.0, 1.0);
        crossing.build(r, c);
    }
    void hide() {
        faint.hide();
        solid.hide();
        crossing.hide();
    }
};

}  // namespace

const char* toString(SliceOrientation o) {
    switch (o) {
        case SliceOrientation::Axial:
            return "Axial";
        case SliceOrientation::Sagittal:
            return "Sagittal";
        case SliceOrientation::Coronal:
            return "Coronal";
        case SliceOrientation::AlongPath:
            return "Along path";
        case SliceOrientation::AcrossPath:
            return "Across path";
    }
    return "?";
}

const char* toString(WindowPreset p) {
    switch (p) {
        case WindowPreset::CtSoftTissue:
            return "CT soft tissue";
        case WindowPreset::CtBone:
            return "CT bone";
        case WindowPreset::CtLung:
            return "CT lung";
        case WindowPreset::Auto:
            return "Auto";
    }
    return "?";
}

std::string nearestPatientAxisLetter(const Vector3d& v) {
    int axis = 0;
    v.cwiseAbs().maxCoeff(&axis);
    static const char* pos[3] = {"R", "A", "S"};
    static const char* neg[3] = {"L", "P", "I"};
    return v[axis] >= 0 ? pos[axis] : neg[axis];
}

namespace {
bool isPathView(SliceOrientation o) {
    return o == SliceOrientation::AlongPath || o == SliceOrientation::AcrossPath;
}
}  // namespace

SlicePlane slicePlane(SliceOrientation o, double offsetMm, const std::optional<Vector3d>& entry,
                      const std::optional<Vector3d>& target) {
    SlicePlane p;
    const bool havePath = entry && target && (*target - *entry).norm() > 1e-6;
    if (isPathView(o) && havePath) {
        const Vector3d d = (*target - *entry).normalized();  // entry to target
        // The patient axis, S or A, least parallel to the path.
        const Vector3d s = Vector3d::UnitZ(), a = Vector3d::UnitY();
        const Vector3d ref = std::abs(s.dot(d)) <= std::abs(a.dot(d)) ? s : a;
        const Vector3d refPerp = (ref - ref.dot(d) * d).normalized();
        if (o == SliceOrientation::AlongPath) {
            // The path vertical, entry on top; the reference axis across.
            p.up = -d;
            p.right = refPerp;
            p.normal = p.right.cross(p.up);
        } else {
            // Seen from the entry: the normal (towards the viewer) points back along the path.
            p.normal = -d;
            p.up = refPerp;
            p.right = p.up.cross(p.normal);
        }
        p.origin = *target + offsetMm * p.normal;
        return p;
    }
    switch (o) {
        case SliceOrientation::Sagittal:
            p.right = Vector3d(0, -1, 0);
            p.up = Vector3d(0, 0, 1);
            p.normal = Vector3d(1, 0, 0);
            break;
        case SliceOrientation::Coronal:
            p.right = Vector3d(-1, 0, 0);
            p.up = Vector3d(0, 0, 1);
            p.normal = Vector3d(0, 1, 0);
            break;
        default:  // axial, and the path views without a plan
            p.right = Vector3d(-1, 0, 0);
            p.up = Vector3d(0, 1, 0);
            p.normal = Vector3d(0, 0, 1);
            break;
    }
    p.origin = offsetMm * p.normal;
    return p;
}

struct SliceScene::Impl {
    vtkNew<vtkRenderer> renderer;
    vtkRenderWindow* window = nullptr;

    std::shared_ptr<const Volume> volume;
    vtkSmartPointer<vtkImageData> image;
    vtkNew<vtkImageReslice> reslice;
    vtkNew<vtkImageActor> imageActor;
    double pixelMm = 1.0;

    SliceOrientation orientation = SliceOrientation::Axial;
    double offset = 0.0;
    SlicePlane plane;
    double extent[4] = {-100, 100, -100, 100};  // u0 u1 v0 v1 of what the camera fits
    double zoom = 1.0;
    Eigen::Vector2d pan = Eigen::Vector2d::Zero();  // of the view's centre from the extent's, mm
    // The plane point (u, v) under a display point for the present camera.
    Eigen::Vector2d displayToPlane(const Eigen::Vector2d& px) const {
        fitCamera();
        renderer->SetDisplayPoint(px.x(), px.y(), 0.0);
        renderer->DisplayToWorld();
        double w[4];
        renderer->GetWorldPoint(w);
        return {w[0] / w[3], w[1] / w[3]};
    }

    Vector3d cross = Vector3d::Zero();
    bool crossVisible = true;
    Line crossH, crossV;

    double window_ = 350.0, level_ = 40.0;

    std::optional<Vector3d> entry, target;
    std::vector<std::pair<std::string, Vector3d>> fids;
    std::optional<std::pair<Vector3d, Vector3d>> needle;

    Disc entryDisc, targetDisc;
    Segment path, needleSeg;
    Disc needleTip;
    struct FiducialGlyph {
        Disc disc;
        vtkNew<vtkTextActor> label;
    };
    std::vector<std::unique_ptr<FiducialGlyph>> fidGlyphs;

    vtkNew<vtkCornerAnnotation> corners;
    vtkNew<vtkCallbackCommand> beforeRender;

    bool rotateToVolume = false;
    bool frozen = false;
    bool pathView() const { return isPathView(orientation); }
    // The plane at an offset: the orientation's, or (rotateToVolume, orthogonal views) the grid
    // axes nearest to its axes, as Slicer's "Rotate to volume plane".
    SlicePlane planeAt(double o) const {
        SlicePlane p = slicePlane(orientation, o, entry, target);
        if (!rotateToVolume || !volume || pathView()) return p;
        const Matrix3d dir = volume->ijkToRas().block<3, 3>(0, 0).colwise().normalized();
        bool used[3] = {false, false, false};
        auto nearest = [&](const Vector3d& want) {
            int best = 0;
            double bestDot = -1.0;
            for (int i = 0; i < 3; ++i) {
                const double dd = std::abs(dir.col(i).dot(want));
                if (!used[i] && dd > bestDot) {
                    bestDot = dd;
                    best = i;
                }
            }
            used[best] = true;
            const Vector3d axis = dir.col(best);
            return Vector3d(axis.dot(want) >= 0 ? axis : Vector3d(-axis));
        };
        p.normal = nearest(p.normal);
        p.up = nearest(p.up);
        p.right = nearest(p.right);
        p.origin = o * p.normal;
        return p;
    }
    Vector3d base() const {
        return pathView() && entry && target && (*target - *entry).norm() > 1e-6 ? *target
                                                                                 : Vector3d::Zero();
    }
    Eigen::Vector3d toSlice(const Vector3d& ras) const {
        const Vector3d q = ras - plane.origin;
        return {plane.right.dot(q), plane.up.dot(q), plane.normal.dot(q)};
    }
    double step() const {
        if (!volume) return 1.0;
        const Matrix3d dir = volume->ijkToRas().block<3, 3>(0, 0);
        int best = 0;
        double bestDot = -1;
        for (int i = 0; i < 3; ++i) {
            const double dd = std::abs(dir.col(i).normalized().dot(plane.normal));
            if (dd > bestDot) {
                bestDot = dd;
                best = i;
            }
        }
        return volume->spacingMm[best];
    }
    std::pair<double, double> range() const {
        if (!volume) return {0.0, 0.0};
        double lo = 1e300, hi = -1e300;
        const Vector3d b = base();
        for (const Vector3d& c : detail::gridCornersRas(*volume)) {
            const double o = plane.normal.dot(c - b);
            lo = std::min(lo, o);
            hi = std::max(hi, o);
        }
        return {lo, hi};
    }
    double clampOffset(double o) const {
        if (!volume) return o;
        const auto [lo, hi] = range();
        return std::clamp(o, lo, hi);
    }

    void update();
    void placeOverlays();
    void placeSegment(Segment& s, const Vector3d& a, const Vector3d& b, bool markCrossing);
    // Size and opacity of a point glyph by its distance from the plane; false: hidden.
    bool fade(double w, double& scale) const {
        const double half = 0.5 * step();
        const double aw = std::abs(w);
        if (aw > kPointFadeMm) return false;
        scale = aw <= half ? 1.0 : 1.0 - 0.6 * (aw - half) / std::max(kPointFadeMm - half, 1e-6);
        return true;
    }
    void placePoint(Disc& disc, const Vector3d& ras, double radius) {
        const Eigen::Vector3d s = toSlice(ras);
        double k = 1.0;
        if (!fade(s.z(), k)) {
            disc.hide();
            return;
        }
        disc.place(s.x(), s.y(), kOverlayW, radius * k, k);
    }
    void fitCamera() const;
    void updateAnnotations();
    EdgeLetters letters() const {
        return {nearestPatientAxisLetter(-plane.right), nearestPatientAxisLetter(plane.right),
                nearestPatientAxisLetter(plane.up), nearestPatientAxisLetter(-plane.up)};
    }
    std::string positionText() const {
        if (pathView()) return "offset " + formatMm(offset);
        const std::string letter =
            nearestPatientAxisLetter(offset >= 0 ? plane.normal : -plane.normal);
        return letter + " " + formatMm(std::abs(offset));
    }
    std::string cornerText[4];
};

void SliceScene::Impl::update() {
    if (!frozen) plane = planeAt(offset);
    if (volume) {
        detail::configureReslice(reslice, *volume, plane, pixelMm, double(-1e4));
        imageActor->SetVisibility(true);
        double u0 = 1e300, u1 = -1e300, v0 = 1e300, v1 = -1e300;
        for (const Vector3d& c : detail::gridCornersRas(*volume)) {
            const Eigen::Vector3d s = toSlice(c);
            u0 = std::min(u0, s.x());
            u1 = std::max(u1, s.x());
            v0 = std::min(v0, s.y());
            v1 = std::max(v1, s.y());
        }
        extent[0] = u0;
        extent[1] = u1;
        extent[2] = v0;
        extent[3] = v1;
    } else {
        imageActor->SetVisibility(false);
        extent[0] = extent[2] = -100;
        extent[1] = extent[3] = 100;
    }
    placeOverlays();
    updateAnnotations();
}

void SliceScene::Impl::placeSegment(Segment& s, const Vector3d& a, const Vector3d& b,
                                    bool markCrossing) {
    const Eigen::Vector3d pa = toSlice(a), pb = toSlice(b);
    const Eigen::Vector2d a2 = pa.head<2>(), b2 = pb.head<2>();
    s.faint.place(a2, b2, 0.5 * kOverlayW);
    // The part within +-half a step of the plane: w(t) = wa + t (wb - wa), t in [0, 1].
    const double half = 0.5 * step();
    const double wa = pa.z(), wb = pb.z();
    double t0 = 0.0, t1 = 1.0;
    if (std::abs(wb - wa) < 1e-12) {
        if (std::abs(wa) > half) t0 = 2.0;  // parallel and outside: none
    } else {
        double ta = (-half - wa) / (wb - wa), tb = (half - wa) / (wb - wa);
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(0.0, ta);
        t1 = std::min(1.0, tb);
    }
    if (t0 <= t1)
        s.solid.place(a2 + t0 * (b2 - a2), a2 + t1 * (b2 - a2), 0.8 * kOverlayW);
    else
        s.solid.hide();
    // Where it crosses the plane (not when it lies in it: then the solid line says it all).
    if (markCrossing && std::abs(wb - wa) > 1e-9) {
        const double t = wa / (wa - wb);
        if (t >= 0.0 && t <= 1.0) {
            const Eigen::Vector2d c = a2 + t * (b2 - a2);
            s.crossing.place(c.x(), c.y(), 1.5 * kOverlayW, kSmallDiscRadiusMm, 1.0);
            return;
        }
    }
    s.crossing.hide();
}

void SliceScene::Impl::placeOverlays() {
    // The crosshair: two lines through its projection, across the whole view.
    const Eigen::Vector3d c = toSlice(cross);
    if (crossVisible) {
        crossH.place({c.x() - 1e4, c.y()}, {c.x() + 1e4, c.y()}, 0.3 * kOverlayW);
        crossV.place({c.x(), c.y() - 1e4}, {c.x(), c.y() + 1e4}, 0.3 * kOverlayW);
    } else {
        crossH.hide();
        crossV.hide();
    }
    if (entry)
        placePoint(entryDisc, *entry, kDiscRadiusMm);
    else
        entryDisc.hide();
    if (target)
        placePoint(targetDisc, *target, kDiscRadiusMm);
    else
        targetDisc.hide();
    if (entry && target)
        placeSegment(path, *entry, *target, true);
    else
        path.hide();
    if (needle) {
        placeSegment(needleSeg, needle->first, needle->second, false);
        placePoint(needleTip, needle->second, kSmallDiscRadiusMm);
    } else {
        needleSeg.hide();
        needleTip.hide();
    }
    for (std::size_t i = 0; i < fids.size() && i < fidGlyphs.size(); ++i) {
        FiducialGlyph& g = *fidGlyphs[i];
        placePoint(g.disc, fids[i].second, kDiscRadiusMm);
        const bool shown = g.disc.actor->GetVisibility() != 0;
        g.label->SetVisibility(shown);
        if (shown) {
            const Eigen::Vector3d s = toSlice(fids[i].second);
            g.label->GetPositionCoordinate()->SetValue(s.x() + kDiscRadiusMm, s.y() + kDiscRadiusMm,
                                                       kOverlayW);
        }
    }
}

void SliceScene::Impl::fitCamera() const {
    if (!window) return;
    const int* size = window->GetSize();
    const double w = std::max(1, size[0]), h = std::max(1, size[1]);
    const double cu = 0.5 * (extent[0] + extent[1]) + pan.x(),
                 cv = 0.5 * (extent[2] + extent[3]) + pan.y();
    const double halfU = 0.5 * (extent[1] - extent[0]), halfV = 0.5 * (extent[3] - extent[2]);
    const double scale = 1.04 * std::max(halfV, halfU * h / w) / zoom;
    vtkCamera* cam = renderer->GetActiveCamera();
    cam->ParallelProjectionOn();
    cam->SetFocalPoint(cu, cv, 0.0);
    cam->SetPosition(cu, cv, kCameraDistance);
    cam->SetViewUp(0, 1, 0);
    cam->SetParallelScale(std::max(scale, 0.5));
    cam->SetClippingRange(1.0, 2.0 * kCameraDistance);
}

void SliceScene::Impl::updateAnnotations() {
    const EdgeLetters l = letters();
    corners->SetText(4, l.bottom.c_str());  // lower edge
    corners->SetText(5, l.right.c_str());   // right edge
    corners->SetText(6, l.left.c_str());    // left edge
    corners->SetText(7, l.top.c_str());     // upper edge
    char wl[64];
    std::snprintf(wl, sizeof wl, "W %.0f  L %.0f", window_, level_);
    cornerText[0] = wl;
    cornerText[1] = "RAS, mm";
    // Upper left only: the upper edge's letter sits in the middle of the top, and a narrow view
    // (a third of the window) has no room for text in both upper corners beside it.
    cornerText[2] = std::string(toString(orientation)) + "  " + positionText();
    if (volume && !volume->source.description.empty())
        cornerText[2] += "\n" + volume->source.description;
    cornerText[3] = "";
    for (int i = 0; i < 4; ++i) corners->SetText(i, cornerText[i].c_str());
}

SliceScene::SliceScene() : d(std::make_unique<Impl>()) {
    vtkRenderer* r = d->renderer;
    r->SetBackground(0, 0, 0);
    d->reslice->SetInputData(detail::makePlaceholderImage(-1e4));
    d->imageActor->GetMapper()->SetInputConnection(d->reslice->GetOutputPort());
    d->imageActor->GetProperty()->SetInterpolationTypeToLinear();
    d->imageActor->GetProperty()->SetColorWindow(d->window_);
    d->imageActor->GetProperty()->SetColorLevel(d->level_);
    d->imageActor->SetVisibility(false);
    d->imageActor->PickableOff();
    r->AddViewProp(d->imageActor);

    d->crossH.build(r, kCrosshairColor, 1.0, 0.55);
    d->crossV.build(r, kCrosshairColor, 1.0, 0.55);
    d->path.build(r, kPathColor, 2.0);
    d->needleSeg.build(r, kNeedleColor, 2.0);
    d->entryDisc.build(r, kEntryColor);
    d->targetDisc.build(r, kTargetColor);
    const double white[3] = {1, 1, 1};
    d->needleTip.build(r, white);

    d->corners->SetMaximumFontSize(13);
    d->corners->SetLinearFontScaleFactor(2);
    d->corners->SetNonlinearFontScaleFactor(1);
    d->corners->GetTextProperty()->SetColor(0.95, 0.95, 0.95);
    d->corners->GetTextProperty()->SetShadow(true);
    r->AddViewProp(d->corners);

    d->beforeRender->SetClientData(d.get());
    d->beforeRender->SetCallback([](vtkObject*, unsigned long, void* client, void*) {
        static_cast<Impl*>(client)->fitCamera();
    });
    r->AddObserver(vtkCommand::StartEvent, d->beforeRender);
    d->update();
}

SliceScene::~SliceScene() = default;

void SliceScene::attach(vtkRenderWindow* window) {
    d->window = window;
    window->AddRenderer(d->renderer);
    d->fitCamera();
}

vtkRenderer* SliceScene::renderer() const { return d->renderer; }

void SliceScene::setVolume(std::shared_ptr<const Volume> volume) {
    if (!volume || volume->voxelCount() == 0 || volume->voxels.size() != volume->voxelCount()) {
        clearVolume();
        return;
    }
    d->volume = std::move(volume);
    d->image = detail::makeVtkImage(*d->volume);
    d->reslice->SetInputData(d->image);
    d->pixelMm = std::max(0.1, d->volume->spacingMm.minCoeff());
    d->zoom = 1.0;
    d->pan.setZero();
    // The crosshair at the volume's centre, the orthogonal planes through it.
    const Vector3d half(0.5 * (d->volume->size[0] - 1), 0.5 * (d->volume->size[1] - 1),
                        0.5 * (d->volume->size[2] - 1));
    d->cross = d->volume->ijkToRas(half);
    d->plane = d->planeAt(0.0);
    d->offset = d->pathView() ? 0.0 : d->plane.normal.dot(d->cross);
    d->plane = d->planeAt(d->offset);
    d->offset = d->clampOffset(d->offset);
    d->update();
}

void SliceScene::clearVolume() {
    d->volume.reset();
    d->image = nullptr;
    d->reslice->SetInputData(detail::makePlaceholderImage(-1e4));
    d->update();
}

bool SliceScene::hasVolume() const { return d->volume != nullptr; }

void SliceScene::zoomBy(double factor, const std::optional<Eigen::Vector2d>& aboutDisplayPx) {
    if (!(factor > 0.0) || !std::isfinite(factor)) return;
    const double newZoom = std::clamp(d->zoom * factor, 0.25, 64.0);
    factor = newZoom / d->zoom;
    if (aboutDisplayPx && d->window) {
        // Keep the point under the cursor: the centre moves towards it by (1 - 1/factor).
        const Eigen::Vector2d p = d->displayToPlane(*aboutDisplayPx);
        const Eigen::Vector2d c(0.5 * (d->extent[0] + d->extent[1]) + d->pan.x(),
                                0.5 * (d->extent[2] + d->extent[3]) + d->pan.y());
        d->pan += (p - c) * (1.0 - 1.0 / factor);
    }
    d->zoom = newZoom;
    d->fitCamera();
}

double SliceScene::zoom() const { return d->zoom; }

void SliceScene::panDisplay(const Eigen::Vector2d& fromPx, const Eigen::Vector2d& toPx) {
    if (!d->window) return;
    d->pan -= d->displayToPlane(toPx) - d->displayToPlane(fromPx);
    d->fitCamera();
}

void SliceScene::resetView() {
    d->zoom = 1.0;
    d->pan.setZero();
    d->fitCamera();
}

void SliceScene::setOrientation(SliceOrientation o) {
    d->zoom = 1.0;
    d->pan.setZero();
    d->orientation = o;
    d->plane = d->planeAt(0.0);
    d->offset = d->pathView() ? 0.0 : d->clampOffset(d->plane.normal.dot(d->cross));
    d->update();
}

SliceOrientation SliceScene::orientation() const { return d->orientation; }

void SliceScene::setRotateToVolumePlane(bool on) {
    if (d->rotateToVolume == on) return;
    d->rotateToVolume = on;
    setOrientation(d->orientation);
}

bool SliceScene::rotateToVolumePlane() const { return d->rotateToVolume; }

void SliceScene::setPlaneFrozen(bool frozen) {
    if (d->frozen == frozen) return;
    d->frozen = frozen;
    d->update();
}

bool SliceScene::planeFrozen() const { return d->frozen; }
SlicePlane SliceScene::plane() const { return d->plane; }

void SliceScene::setSliceOffsetMm(double offsetMm) {
    d->offset = d->clampOffset(offsetMm);
    d->update();
}

double SliceScene::sliceOffsetMm() const { return d->offset; }
std::pair<double, double> SliceScene::sliceRange() const { return d->range(); }
double SliceScene::sliceStepMm() const { return d->step(); }
void SliceScene::scroll(int steps) { setSliceOffsetMm(d->offset + steps * d->step()); }

void SliceScene::setCrosshair(const Vector3d& ras) {
    d->cross = ras;
    if (!d->pathView()) d->offset = d->clampOffset(d->plane.normal.dot(ras));
    d->update();
}

Vector3d SliceScene::crosshair() const { return d->cross; }

void SliceScene::setCrosshairVisible(bool visible) {
    d->crossVisible = visible;
    d->placeOverlays();
}

void SliceScene::setWindowLevel(double window, double level) {
    d->window_ = std::max(window, 1e-3);
    d->level_ = level;
    d->imageActor->GetProperty()->SetColorWindow(d->window_);
    d->imageActor->GetProperty()->SetColorLevel(d->level_);
    d->updateAnnotations();
}

std::pair<double, double> SliceScene::presetWindowLevel(WindowPreset preset) const {
    switch (preset) {
        case WindowPreset::CtBone:
            return {1000.0, 400.0};
        case WindowPreset::CtLung:
            return {1400.0, -500.0};
        case WindowPreset::Auto:
            if (d->volume) {
                const auto [lo, hi] = detail::percentiles1And99(*d->volume);
                return {std::max(hi - lo, 1.0), 0.5 * (lo + hi)};
            }
            break;
        case WindowPreset::CtSoftTissue:
            break;
    }
    return {350.0, 40.0};
}

void SliceScene::setWindowPreset(WindowPreset preset) {
    const auto [w, l] = presetWindowLevel(preset);
    setWindowLevel(w, l);
}

double SliceScene::window() const { return d->window_; }
double SliceScene::level() const { return d->level_; }

void SliceScene::setPlan(const std::optional<Vector3d>& entry,
                         const std::optional<Vector3d>& target) {
    const bool hadPlan = d->entry && d->target;
    d->entry = entry;
    d->target = target;
    // A path view without a plan shows the axial plane (its offset clamped to the volume's
    // axial range); once the plan is whole it goes through the path, offset 0.
    if (d->pathView() && !hadPlan && entry && target) d->offset = 0.0;
    d->update();
}

std::optional<Vector3d> SliceScene::planEntry() const { return d->entry; }
std::optional<Vector3d> SliceScene::planTarget() const { return d->target; }

void SliceScene::setFiducials(const std::vector<std::pair<std::string, Vector3d>>& labelledRas) {
    d->fids = labelledRas;
    while (d->fidGlyphs.size() < d->fids.size()) {
        auto g = std::make_unique<Impl::FiducialGlyph>();
        g->disc.build(d->renderer, kFiducialColor);
        g->label->GetPositionCoordinate()->SetCoordinateSystemToWorld();
        g->label->GetTextProperty()->SetColor(kFiducialColor[0], kFiducialColor[1],
                                              kFiducialColor[2]);
        g->label->GetTextProperty()->SetFontSize(13);
        g->label->GetTextProperty()->SetShadow(true);
        g->label->PickableOff();
        d->renderer->AddViewProp(g->label);
        d->fidGlyphs.push_back(std::move(g));
    }
    for (std::size_t i = 0; i < d->fidGlyphs.size(); ++i) {
        if (i < d->fids.size()) {
            d->fidGlyphs[i]->label->SetInput(d->fids[i].first.c_str());
        } else {
            d->fidGlyphs[i]->disc.hide();
            d->fidGlyphs[i]->label->SetVisibility(false);
        }
    }
    d->placeOverlays();
}

std::vector<std::pair<std::string, Vector3d>> SliceScene::fiducials() const { return d->fids; }

void SliceScene::setNeedle(const std::optional<std::pair<Vector3d, Vector3d>>& baseTip) {
    d->needle = baseTip;
    d->placeOverlays();
}

SliceScene::EdgeLetters SliceScene::edgeLetters() const { return d->letters(); }
std::string SliceScene::slicePositionText() const { return d->positionText(); }
std::string SliceScene::cornerText(int corner) const {
    return corner >= 0 && corner < 4 ? d->cornerText[corner] : std::string();
}

std::optional<Vector3d> SliceScene::displayToRas(const Eigen::Vector2d& displayPx) const {
    if (!d->window || d->window->GetSize()[0] <= 0 || d->window->GetSize()[1] <= 0)
        return std::nullopt;
    d->fitCamera();
    vtkRenderer* r = d->renderer;
    r->SetDisplayPoint(displayPx.x(), displayPx.y(), 0.0);
    r->DisplayToWorld();
    double w[4];
    r->GetWorldPoint(w);
    if (std::abs(w[3]) < 1e-12) return std::nullopt;
    return d->plane.toRas(w[0] / w[3], w[1] / w[3]);
}

Eigen::Vector2d SliceScene::rasToDisplay(const Vector3d& ras) const {
    d->fitCamera();
    const Eigen::Vector3d s = d->toSlice(ras);
    vtkRenderer* r = d->renderer;
    r->SetWorldPoint(s.x(), s.y(), 0.0, 1.0);
    r->WorldToDisplay();
    double p[3];
    r->GetDisplayPoint(p);
    return {p[0], p[1]};
}

double SliceScene::distanceToPlaneMm(const Vector3d& ras) const { return d->toSlice(ras).z(); }

std::optional<SliceScene::Handle> SliceScene::handleAt(const Eigen::Vector2d& displayPx,
                                                       double tolerancePx) const {
    std::optional<Handle> best;
    double bestDist = tolerancePx;
    auto consider = [&](const Vector3d& ras, Handle h) {
        double k = 1.0;
        if (!d->fade(d->toSlice(ras).z(), k)) return;
        const double dist = (rasToDisplay(ras) - displayPx).norm();
        if (dist <= bestDist) {
            bestDist = dist;
            best = h;
        }
    };
    if (d->target) consider(*d->target, {Handle::Kind::Target, 0});
    if (d->entry) consider(*d->entry, {Handle::Kind::Entry, 0});
    for (std::size_t i = 0; i < d->fids.size(); ++i)
        consider(d->fids[i].second, {Handle::Kind::Fiducial, int(i)});
    return best;
}

}  // namespace vrcm
