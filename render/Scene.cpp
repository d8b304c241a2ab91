#include "render/Scene.h"

#include <vtkActor.h>
#include <vtkArrowSource.h>
#include <vtkAxesActor.h>
#include <vtkBillboardTextActor3D.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCaptionActor2D.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCoordinate.h>
#include <vtkCubeSource.h>
#include <vtkImageActor.h>
#include <vtkImageData.h>
#include <vtkImageMapper3D.h>
#include <vtkImageProperty.h>
#include <vtkImageReslice.h>
#include <vtkLineSource.h>
#include <vtkMatrix4x4.h>
#include <vtkNew.h>
#include <vtkOrientationMarkerWidget.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataNormals.h>
#include <vtkProp.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkSphereSource.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkTubeFilter.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include "render/SliceScene.h"
#include "render/detail/VolumeImage.h"

namespace vrcm {

namespace {

constexpr double kSphereRadiusMm = 4.0;
constexpr double kNeedleRadiusMm = 1.3;
constexpr double kTipLengthMm = 8.0;
constexpr double kStageArrowMmPerUnit = 40.0;
constexpr double kPathColor[3] = {0.95, 0.85, 0.30};
constexpr double kStatusColor[3] = {0.95, 0.95, 0.95};
constexpr double kLegendColor[3] = {0.85, 0.87, 0.90};

void setColor(vtkActor* a, const double c[3]) { a->GetProperty()->SetColor(c[0], c[1], c[2]); }

void styleLabel(vtkTextProperty* p, const double c[3], int size) {
    p->SetFontSize(size);
    p->SetBold(true);
    p->SetColor(c[0], c[1], c[2]);
    p->SetShadow(true);
}

// A unit vector perpendicular to n, chosen deterministically (tracker x, else y, projected).
Vector3d perpendicularTo(const Vector3d& n) {
    Vector3d seed = std::abs(n.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
    Vector3d p = seed - seed.dot(n) * n;
    return p.normalized();
}

// A view-up vector perpendicular to the viewing direction: the tracker's z when possible.
Vector3d viewUpFor(const Vector3d& viewDir) {
    const Vector3d dir = viewDir.normalized();
    Vector3d up = Vector3d::UnitZ();
    if (std::abs(up.dot(dir)) > 0.95) up = Vector3d::UnitY();
    up = up - up.dot(dir) * dir;
    return up.normalized();
}

struct LabelledSphere {
    vtkNew<vtkSphereSource> source;
    vtkNew<vtkActor> actor;
    vtkNew<vtkBillboardTextActor3D> label;
    Vector3d center = Vector3d::Zero();

    void build(vtkRenderer* r, const double color[3], const char* text, double radius) {
        source->SetRadius(radius);
        source->SetThetaResolution(32);
        source->SetPhiResolution(24);
        vtkNew<vtkPolyDataMapper> mapper;
        mapper->SetInputConnection(source->GetOutputPort());
        actor->SetMapper(mapper);
        setColor(actor, color);
        actor->GetProperty()->SetAmbient(0.35);
        actor->GetProperty()->SetDiffuse(0.75);
        label->SetInput(text);
        styleLabel(label->GetTextProperty(), color, 16);
        label->SetDisplayOffset(10, 10);
        r->AddActor(actor);
        r->AddActor(label);
    }
    void place(const Vector3d& p) {
        center = p;
        source->SetCenter(p.x(), p.y(), p.z());
        label->SetPosition(p.x(), p.y(), p.z());
    }
};

// A tube along a segment.
struct Tube {
    vtkNew<vtkLineSource> line;
    vtkNew<vtkTubeFilter> tube;
    vtkNew<vtkActor> actor;

    void build(vtkRenderer* r, const double color[3], double radius, int sides = 20) {
        tube->SetInputConnection(line->GetOutputPort());
        tube->SetRadius(radius);
        tube->SetNumberOfSides(sides);
        tube->CappingOn();
        vtkNew<vtkPolyDataMapper> mapper;
        mapper->SetInputConnection(tube->GetOutputPort());
        actor->SetMapper(mapper);
        setColor(actor, color);
        r->AddActor(actor);
    }
    void place(const Vector3d& a, const Vector3d& b) {
        line->SetPoint1(a.data());
        line->SetPoint2(b.data());
    }
};

// Three arrows for the columns of a stage matrix.
struct StageArrows {
    std::array<vtkSmartPointer<vtkActor>, 3> arrows;
    std::array<vtkSmartPointer<vtkBillboardTextActor3D>, 3> labels;
    bool shown = false;

    void build(vtkRenderer* r, bool calibrated) {
        static const double colors[3][3] = {{1.0, 0.55, 0.20}, {0.75, 0.95, 0.25}, {0.30, 0.70, 1.0}};
        static const char* names[3] = {"s1", "s2", "s3"};
        vtkNew<vtkArrowSource> source;
        source->SetShaftResolution(16);
        source->SetTipResolution(24);
        source->SetTipLength(0.22);
        source->SetTipRadius(0.07);
        source->SetShaftRadius(0.022);
        for (int i = 0; i < 3; ++i) {
            arrows[i] = vtkSmartPointer<vtkActor>::New();
            vtkNew<vtkPolyDataMapper> mapper;
            mapper->SetInputConnection(source->GetOutputPort());
            arrows[i]->SetMapper(mapper);
            if (calibrated) {
                setColor(arrows[i], colors[i]);
            } else {
                // The truth: pale and see-through, so the calibrated arrow reads on top of it.
                const double pale[3] = {0.5 * colors[i][0] + 0.5, 0.5 * colors[i][1] + 0.5,
                                        0.5 * colors[i][2] + 0.5};
                setColor(arrows[i], pale);
                arrows[i]->GetProperty()->SetOpacity(0.45);
            }
            arrows[i]->SetVisibility(false);
            r->AddActor(arrows[i]);
            labels[i] = vtkSmartPointer<vtkBillboardTextActor3D>::New();
            labels[i]->SetInput(calibrated ? names[i] : "");
            styleLabel(labels[i]->GetTextProperty(), colors[i], 13);
            labels[i]->SetVisibility(false);
            r->AddActor(labels[i]);
        }
    }
    void place(const Matrix3d& m, const Vector3d& origin) {
        for (int i = 0; i < 3; ++i) {
            const Vector3d col = m.col(i);
            const double len = std::max(col.norm(), 1e-9) * kStageArrowMmPerUnit;
            const Vector3d dir = col.normalized();
            const Vector3d e2 = perpendicularTo(dir);
            const Vector3d e3 = dir.cross(e2);
            // The arrow source points along +x from 0 to 1; map x to the axis, and keep the
            // cross-section a fixed size whatever the scale.
            const double width = kStageArrowMmPerUnit;
            vtkNew<vtkMatrix4x4> mat;
            for (int row = 0; row < 3; ++row) {
                mat->SetElement(row, 0, dir[row] * len);
                mat->SetElement(row, 1, e2[row] * width);
                mat->SetElement(row, 2, e3[row] * width);
                mat->SetElement(row, 3, origin[row]);
            }
            arrows[i]->SetUserMatrix(mat);
            const Vector3d tip = origin + dir * (len + 4.0);
            labels[i]->SetPosition(tip.x(), tip.y(), tip.z());
        }
    }
};

}  // namespace

struct Scene::Impl {
    vtkNew<vtkRenderer> renderer;
    vtkNew<vtkAxesActor> trackerAxes;
    vtkNew<vtkAxesActor> markerAxes;
    vtkSmartPointer<vtkOrientationMarkerWidget> marker;

    LabelledSphere entry, target;
    Tube path;

    // Skin: exact cylinder parameters (for picking) and the drawn mesh.
    vtkNew<vtkPolyData> skinMesh;
    vtkNew<vtkPolyDataNormals> skinNormals;
    vtkNew<vtkActor> skinActor;
    bool hasSkin = false;
    Vector3d skinCenter = Vector3d::Zero(), skinNormal = Vector3d::UnitZ();
    Vector3d skinE1 = Vector3d::UnitX(), skinE2 = Vector3d::UnitY();
    double skinRadius = 220.0, skinHalf = 80.0;

    Tube shaft, tipSegment;
    vtkNew<vtkSphereSource> tipSphereSource;
    vtkNew<vtkActor> tipSphere;
    bool hasNeedle = false;
    Vector3d needleTip = Vector3d::Zero(), needleBase = Vector3d::Zero();

    vtkNew<vtkActor> sensorBox;
    vtkNew<vtkActor> sensorAxes;

    vtkNew<vtkPoints> trailPoints;
    vtkNew<vtkCellArray> trailLines;
    vtkNew<vtkPolyData> trailData;
    vtkNew<vtkActor> trailActor;

    LabelledSphere rcm;

    StageArrows calibratedStage, trueStage;

    // The image's three orthogonal slices (setVolumeSlices).
    std::shared_ptr<const Volume> sliceVolume;
    vtkSmartPointer<vtkImageData> sliceImage;
    std::array<vtkNew<vtkImageReslice>, 3> sliceReslice;
    std::array<vtkNew<vtkImageActor>, 3> sliceActor;
    Pose imageToTracker = Pose::Identity();
    void placeVolumeSlices(const Vector3d& crosshairRas);

    // What the user wants shown (the Data module) and what has something drawn; an actor is
    // on when both are (sync()). The true stage axes start hidden (a View menu choice).
    std::array<bool, kSceneItemCount> wanted = {true, true, true, true, true,  true, true,
                                                true, true, true, true, false, true};
    std::array<bool, kSceneItemCount> present = {};
    bool& want(SceneItem i) { return wanted[std::size_t(i)]; }
    bool& has(SceneItem i) { return present[std::size_t(i)]; }
    void set(SceneItem i, bool drawn) {
        has(i) = drawn;
        sync(i);
    }
    std::vector<vtkProp*> props(SceneItem i);
    void sync(SceneItem i);
    bool alongView = false;
    void setAlongView(bool on);

    vtkNew<vtkPolyData> pickPlaneMesh;
    vtkNew<vtkActor> pickPlaneActor;
    vtkNew<vtkActor> pickPlaneGrid;

    vtkNew<vtkTextActor> statusText;
    vtkNew<vtkTextActor> insertionText;
    vtkNew<vtkTextActor> legendText;

    std::string status;  // the status text as set (drawn as it is or one field per line)
    vtkNew<vtkCallbackCommand> beforeRender;
    // Where the status text goes for this render's camera (Scene::setStatusText).
    void placeStatusText();
    std::optional<DisplayBox> statusBox() const;
    std::optional<DisplayBox> labelBox(int axis) const;
    Vector3d labelPoint(int axis) const;

    void updateLegend() {
        std::string s;
        if (calibratedStage.shown && want(SceneItem::StageAxes))
            s += "stage axes s1 s2 s3: calibrated (solid)";
        if (trueStage.shown && want(SceneItem::TrueStageAxes))
            s += std::string(s.empty() ? "stage axes: " : "\n") + "true (pale)";
        legendText->SetInput(s.c_str());
        legendText->SetVisibility(!s.empty());
    }
};

const char* toString(SceneItem item) {
    switch (item) {
        case SceneItem::TrackerAxes:
            return "Tracker axes";
        case SceneItem::Entry:
            return "Entry";
        case SceneItem::Target:
            return "Target";
        case SceneItem::Trajectory:
            return "Trajectory";
        case SceneItem::Skin:
            return "Skin";
        case SceneItem::TargetPlane:
            return "Target plane";
        case SceneItem::Needle:
            return "Needle";
        case SceneItem::Sensor:
            return "Sensor";
        case SceneItem::Trail:
            return "Tip trail";
        case SceneItem::RcmPoint:
            return "RCM point";
        case SceneItem::StageAxes:
            return "Stage axes";
        case SceneItem::TrueStageAxes:
            return "True stage axes";
        case SceneItem::VolumeSlices:
            return "Volume slices";
    }
    return "?";
}

std::vector<vtkProp*> Scene::Impl::props(SceneItem i) {
    switch (i) {
        case SceneItem::TrackerAxes:
            return {trackerAxes};
        case SceneItem::Entry:
            return {entry.actor, entry.label};
        case SceneItem::Target:
            return {target.actor, target.label};
        case SceneItem::Trajectory:
            return {path.actor};
        case SceneItem::Skin:
            return {skinActor};
        case SceneItem::TargetPlane:
            return {pickPlaneActor, pickPlaneGrid};
        case SceneItem::Needle:
            return {shaft.actor, tipSegment.actor, tipSphere};
        case SceneItem::Sensor:
            return {sensorBox, sensorAxes};
        case SceneItem::Trail:
            return {trailActor};
        case SceneItem::RcmPoint:
            return {rcm.actor, rcm.label};
        case SceneItem::StageAxes:
            return {calibratedStage.arrows[0], calibratedStage.arrows[1],
                    calibratedStage.arrows[2], calibratedStage.labels[0],
                    calibratedStage.labels[1], calibratedStage.labels[2]};
        case SceneItem::TrueStageAxes:
            return {trueStage.arrows[0], trueStage.arrows[1], trueStage.arrows[2],
                    trueStage.labels[0], trueStage.labels[1], trueStage.labels[2]};
        case SceneItem::VolumeSlices:
            return {sliceActor[0], sliceActor[1], sliceActor[2]};
    }
    return {};
}

void Scene::Impl::sync(SceneItem i) {
    // The tracker axes are always drawn; the views along a line hide them (setAlongView).
    const bool on = i == SceneItem::TrackerAxes ? want(i) && !alongView : want(i) && has(i);
    for (vtkProp* p : props(i)) p->SetVisibility(on);
    if (i == SceneItem::StageAxes || i == SceneItem::TrueStageAxes) updateLegend();
}

Scene::Scene() : d(std::make_unique<Impl>()) {
    vtkRenderer* r = d->renderer;
    r->SetBackground(0.10, 0.11, 0.14);
    r->SetBackground2(0.30, 0.33, 0.40);
    r->GradientBackgroundOn();

    setImageOrientation(
        std::nullopt);  // the marker: the tracker's x, y, z until an image is registered

    // Tracker frame: 50 mm axes labelled with the frame's name.
    d->trackerAxes->SetTotalLength(50, 50, 50);
    d->trackerAxes->SetShaftTypeToCylinder();
    d->trackerAxes->SetCylinderRadius(0.02);
    d->trackerAxes->SetXAxisLabelText("x (tracker)");
    d->trackerAxes->SetYAxisLabelText("y");
    d->trackerAxes->SetZAxisLabelText("z");
    for (vtkCaptionActor2D* c : {d->trackerAxes->GetXAxisCaptionActor2D(),
                                 d->trackerAxes->GetYAxisCaptionActor2D(),
                                 d->trackerAxes->GetZAxisCaptionActor2D()}) {
        // Fixed-size labels (a caption otherwise scales its text to its box).
        c->GetTextActor()->SetTextScaleModeToNone();
        c->GetCaptionTextProperty()->SetFontSize(14);
        c->GetCaptionTextProperty()->SetItalic(false);
        c->GetCaptionTextProperty()->SetBold(false);
        c->GetCaptionTextProperty()->SetShadow(false);
    }
    r->AddActor(d->trackerAxes);

    // Skin first among the translucent props; the mesh is filled by setSkin.
    d->skinNormals->SetInputData(d->skinMesh);
    d->skinNormals->SplittingOff();
    d->skinNormals->ConsistencyOn();
    vtkNew<vtkPolyDataMapper> skinMapper;
    skinMapper->SetInputConnection(d->skinNormals->GetOutputPort());
    d->skinActor->SetMapper(skinMapper);
    setColor(d->skinActor, kSkinColor);
    d->skinActor->GetProperty()->SetOpacity(0.45);
    d->skinActor->GetProperty()->SetAmbient(0.25);
    d->skinActor->GetProperty()->SetDiffuse(0.8);
    d->skinActor->GetProperty()->SetSpecular(0.1);
    d->skinActor->GetProperty()->BackfaceCullingOff();
    r->AddActor(d->skinActor);

    d->entry.build(r, kEntryColor, "Entry", kSphereRadiusMm);
    d->target.build(r, kTargetColor, "Target", kSphereRadiusMm);
    d->path.build(r, kPathColor, 0.8, 16);
    d->path.actor->GetProperty()->SetOpacity(0.8);

    // Needle: a grey shaft, an orange tip segment and a bead at the very tip.
    d->shaft.build(r, kNeedleColor, kNeedleRadiusMm);
    d->shaft.actor->GetProperty()->SetSpecular(0.6);
    d->shaft.actor->GetProperty()->SetSpecularPower(30);
    d->tipSegment.build(r, kTipColor, kNeedleRadiusMm * 1.05);
    d->tipSegment.actor->GetProperty()->SetAmbient(0.4);
    d->tipSphereSource->SetRadius(kNeedleRadiusMm * 1.8);
    d->tipSphereSource->SetThetaResolution(20);
    d->tipSphereSource->SetPhiResolution(16);
    vtkNew<vtkPolyDataMapper> tipMapper;
    tipMapper->SetInputConnection(d->tipSphereSource->GetOutputPort());
    d->tipSphere->SetMapper(tipMapper);
    setColor(d->tipSphere, kTipColor);
    d->tipSphere->GetProperty()->SetAmbient(0.5);
    r->AddActor(d->tipSphere);

    // The image's slices (setVolumeSlices): grey, unlit, hidden until a volume is given.
    for (int i = 0; i < 3; ++i) {
        d->sliceReslice[i]->SetInputData(detail::makePlaceholderImage(-1e4));
        d->sliceActor[i]->GetMapper()->SetInputConnection(d->sliceReslice[i]->GetOutputPort());
        d->sliceActor[i]->GetProperty()->SetInterpolationTypeToLinear();
        d->sliceActor[i]->GetProperty()->SetColorWindow(350.0);
        d->sliceActor[i]->GetProperty()->SetColorLevel(40.0);
        d->sliceActor[i]->SetVisibility(false);
        r->AddViewProp(d->sliceActor[i]);
    }

    // Sensor glyph: a 10 x 10 x 4 mm box with 16 mm axes (x red, y green, z blue).
    vtkNew<vtkCubeSource> box;
    box->SetXLength(10);
    box->SetYLength(10);
    box->SetZLength(4);
    vtkNew<vtkPolyDataMapper> boxMapper;
    boxMapper->SetInputConnection(box->GetOutputPort());
    d->sensorBox->SetMapper(boxMapper);
    d->sensorBox->GetProperty()->SetColor(0.35, 0.38, 0.45);
    r->AddActor(d->sensorBox);
    {
        vtkNew<vtkPoints> pts;
        vtkNew<vtkCellArray> lines;
        vtkNew<vtkUnsignedCharArray> colors;
        colors->SetNumberOfComponents(3);
        colors->SetName("Colors");
        pts->InsertNextPoint(0, 0, 0);
        const unsigned char rgb[3][3] = {{230, 60, 60}, {60, 210, 80}, {70, 120, 255}};
        for (int i = 0; i < 3; ++i) {
            double p[3] = {0, 0, 0};
            p[i] = 16.0;
            pts->InsertNextPoint(p);
            const vtkIdType ids[2] = {0, i + 1};
            lines->InsertNextCell(2, ids);
            colors->InsertNextTypedTuple(rgb[i]);
        }
        vtkNew<vtkPolyData> glyph;
        glyph->SetPoints(pts);
        glyph->SetLines(lines);
        glyph->GetCellData()->SetScalars(colors);
        vtkNew<vtkTubeFilter> tubes;
        tubes->SetInputData(glyph);
        tubes->SetRadius(0.7);
        tubes->SetNumberOfSides(12);
        vtkNew<vtkPolyDataMapper> m;
        m->SetInputConnection(tubes->GetOutputPort());
        m->SetScalarModeToUseCellData();
        d->sensorAxes->SetMapper(m);
        r->AddActor(d->sensorAxes);
    }

    // Trail of the tip: a polyline grown point by point.
    d->trailData->SetPoints(d->trailPoints);
    d->trailData->SetLines(d->trailLines);
    vtkNew<vtkPolyDataMapper> trailMapper;
    trailMapper->SetInputData(d->trailData);
    d->trailActor->SetMapper(trailMapper);
    setColor(d->trailActor, kTrailColor);
    d->trailActor->GetProperty()->SetLineWidth(2.5);
    d->trailActor->GetProperty()->SetRenderLinesAsTubes(true);
    d->trailActor->GetProperty()->SetPointSize(5);
    d->trailActor->GetProperty()->SetRenderPointsAsSpheres(true);
    r->AddActor(d->trailActor);

    d->rcm.build(r, kRcmColor, "RCM", 2.5);
    d->rcm.label->GetTextProperty()->SetFontSize(13);

    d->calibratedStage.build(r, true);
    d->trueStage.build(r, false);

    // Pickable plane: a translucent square and its grid lines (same points).
    {
        vtkNew<vtkPolyDataMapper> m;
        m->SetInputData(d->pickPlaneMesh);
        d->pickPlaneActor->SetMapper(m);
        d->pickPlaneActor->GetProperty()->SetColor(0.55, 0.75, 1.0);
        d->pickPlaneActor->GetProperty()->SetOpacity(0.18);
        d->pickPlaneActor->GetProperty()->LightingOff();
        r->AddActor(d->pickPlaneActor);
        vtkNew<vtkPolyDataMapper> g;
        g->SetInputData(d->pickPlaneMesh);
        d->pickPlaneGrid->SetMapper(g);
        d->pickPlaneGrid->GetProperty()->SetRepresentationToWireframe();
        d->pickPlaneGrid->GetProperty()->SetColor(0.65, 0.82, 1.0);
        d->pickPlaneGrid->GetProperty()->SetOpacity(0.5);
        d->pickPlaneGrid->GetProperty()->LightingOff();
        r->AddActor(d->pickPlaneGrid);
    }

    // Text overlays.
    styleLabel(d->statusText->GetTextProperty(), kStatusColor, 16);
    d->statusText->GetTextProperty()->SetBold(false);
    d->statusText->GetTextProperty()->SetVerticalJustificationToTop();
    d->statusText->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    d->statusText->SetPosition(0.015, 0.975);
    d->statusText->GetTextProperty()->SetBackgroundColor(0.05, 0.06, 0.08);
    d->statusText->GetTextProperty()->SetBackgroundOpacity(0.55);
    r->AddActor2D(d->statusText);

    // Placed for each render's camera, before anything is drawn.
    d->beforeRender->SetClientData(d.get());
    d->beforeRender->SetCallback([](vtkObject*, unsigned long, void* impl, void*) {
        static_cast<Impl*>(impl)->placeStatusText();
    });
    r->AddObserver(vtkCommand::StartEvent, d->beforeRender);

    styleLabel(d->insertionText->GetTextProperty(), kTipColor, 20);
    d->insertionText->GetTextProperty()->SetJustificationToCentered();
    d->insertionText->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    d->insertionText->SetPosition(0.5, 0.03);
    d->insertionText->GetTextProperty()->SetBackgroundColor(0.05, 0.06, 0.08);
    d->insertionText->GetTextProperty()->SetBackgroundOpacity(0.55);
    r->AddActor2D(d->insertionText);

    styleLabel(d->legendText->GetTextProperty(), kLegendColor, 13);
    d->legendText->GetTextProperty()->SetBold(false);
    d->legendText->GetTextProperty()->SetJustificationToRight();
    d->legendText->GetTextProperty()->SetVerticalJustificationToBottom();
    d->legendText->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    d->legendText->SetPosition(0.985, 0.10);
    d->legendText->GetTextProperty()->SetBackgroundColor(0.05, 0.06, 0.08);
    d->legendText->GetTextProperty()->SetBackgroundOpacity(0.45);
    r->AddActor2D(d->legendText);

    clearPlan();
    clearSkin();
    clearNeedle();
    clearSensor();
    clearTrail();
    clearRcmPoint();
    clearCalibratedStageAxes();
    clearTrueStageAxes();
    clearInsertion();
    clearPickPlane();
    setStatusText("");
}

Scene::~Scene() {
    if (d->marker) d->marker->SetEnabled(0);
}

void Scene::attach(vtkRenderWindow* window) {
    window->AddRenderer(d->renderer);
    if (vtkRenderWindowInteractor* iren = window->GetInteractor()) {
        d->marker = vtkSmartPointer<vtkOrientationMarkerWidget>::New();
        d->marker->SetOrientationMarker(d->markerAxes);
        d->marker->SetInteractor(iren);
        d->marker->SetViewport(0.0, 0.0, 0.16, 0.16);
        d->marker->SetEnabled(1);
        d->marker->InteractiveOff();
    }
}

vtkRenderer* Scene::renderer() const { return d->renderer; }

// ---- plan -------------------------------------------------------------------------------

void Scene::setPlan(const Vector3d& entryMm, const Vector3d& targetMm) {
    d->entry.place(entryMm);
    d->target.place(targetMm);
    d->path.place(entryMm, targetMm);
    for (SceneItem i : {SceneItem::Entry, SceneItem::Target, SceneItem::Trajectory})
        d->set(i, true);
}

void Scene::clearPlan() {
    for (SceneItem i : {SceneItem::Entry, SceneItem::Target, SceneItem::Trajectory})
        d->set(i, false);
}

bool Scene::hasPlan() const { return d->has(SceneItem::Entry); }
Vector3d Scene::planEntry() const { return d->entry.center; }
Vector3d Scene::planTarget() const { return d->target.center; }

// ---- skin -------------------------------------------------------------------------------

void Scene::setSkin(const Vector3d& centerMm, const Vector3d& outwardNormal, double halfSizeMm,
                    double curvatureRadiusMm) {
    const Vector3d n = outwardNormal.normalized();
    d->skinCenter = centerMm;
    d->skinNormal = n;
    d->skinE1 = perpendicularTo(n);  // curved direction
    d->skinE2 = n.cross(d->skinE1);  // flat direction (the cylinder's axis)
    d->skinRadius = std::max(curvatureRadiusMm, halfSizeMm);
    d->skinHalf = halfSizeMm;

    // The cylinder p(theta, v) = c + R sin(theta) e1 + v e2 - R (1 - cos(theta)) n, theta within
    // +-half/R (arc length half each way), v within +-half.
    constexpr int kCurved = 64, kFlat = 16;
    const double thetaMax = d->skinHalf / d->skinRadius;
    vtkNew<vtkPoints> pts;
    for (int j = 0; j <= kFlat; ++j) {
        const double v = -d->skinHalf + 2.0 * d->skinHalf * j / kFlat;
        for (int i = 0; i <= kCurved; ++i) {
            const double th = -thetaMax + 2.0 * thetaMax * i / kCurved;
            const Vector3d p = centerMm + d->skinRadius * std::sin(th) * d->skinE1 + v * d->skinE2 -
                               d->skinRadius * (1.0 - std::cos(th)) * n;
            pts->InsertNextPoint(p.data());
        }
    }
    vtkNew<vtkCellArray> polys;
    for (int j = 0; j < kFlat; ++j) {
        for (int i = 0; i < kCurved; ++i) {
            const vtkIdType a = j * (kCurved + 1) + i;
            const vtkIdType quad[4] = {a, a + 1, a + kCurved + 2, a + kCurved + 1};
            polys->InsertNextCell(4, quad);
        }
    }
    d->skinMesh->SetPoints(pts);
    d->skinMesh->SetPolys(polys);
    d->skinMesh->Modified();
    d->hasSkin = true;
    d->set(SceneItem::Skin, true);
}

void Scene::clearSkin() {
    d->hasSkin = false;
    d->set(SceneItem::Skin, false);
}

bool Scene::hasSkin() const { return d->hasSkin; }

// ---- needle, sensor ---------------------------------------------------------------------

void Scene::setNeedle(const Vector3d& tipMm, const Vector3d& baseMm) {
    const Vector3d axis = tipMm - baseMm;
    const double len = axis.norm();
    if (!(len > 0.0)) return;
    const Vector3d u = axis / len;
    const Vector3d split = tipMm - u * std::min(kTipLengthMm, 0.5 * len);
    d->shaft.place(baseMm, split);
    d->tipSegment.place(split, tipMm);
    d->tipSphereSource->SetCenter(tipMm.data());
    d->needleTip = tipMm;
    d->needleBase = baseMm;
    d->hasNeedle = true;
    d->set(SceneItem::Needle, true);
}

void Scene::clearNeedle() {
    d->hasNeedle = false;
    d->set(SceneItem::Needle, false);
}

bool Scene::hasNeedle() const { return d->hasNeedle; }
Vector3d Scene::needleTipMm() const { return d->needleTip; }

void Scene::setSensorPose(const Pose& sensorToTracker) {
    vtkNew<vtkMatrix4x4> m;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) m->SetElement(r, c, sensorToTracker.matrix()(r, c));
    d->sensorBox->SetUserMatrix(m);
    d->sensorAxes->SetUserMatrix(m);
    if (!d->has(SceneItem::Sensor)) d->set(SceneItem::Sensor, true);
}

void Scene::clearSensor() { d->set(SceneItem::Sensor, false); }

// ---- trail, RCM -------------------------------------------------------------------------

void Scene::appendTrailPoint(const Vector3d& tipMm) {
    const vtkIdType id = d->trailPoints->InsertNextPoint(tipMm.data());
    if (id == 0) {
        d->trailLines->InsertNextCell(1, &id);  // a lone first point is drawn as a dot
    } else {
        const vtkIdType seg[2] = {id - 1, id};
        d->trailLines->InsertNextCell(2, seg);
    }
    d->trailPoints->Modified();
    d->trailLines->Modified();
    d->trailData->Modified();
    if (!d->has(SceneItem::Trail)) d->set(SceneItem::Trail, true);
}

void Scene::clearTrail() {
    d->trailPoints->Reset();
    d->trailLines->Reset();
    d->trailPoints->Modified();
    d->trailLines->Modified();
    d->trailData->Modified();
    d->set(SceneItem::Trail, false);
}

int Scene::trailPointCount() const { return static_cast<int>(d->trailPoints->GetNumberOfPoints()); }

void Scene::setRcmPoint(const Vector3d& pointMm) {
    d->rcm.place(pointMm);
    if (!d->has(SceneItem::RcmPoint)) d->set(SceneItem::RcmPoint, true);
}

void Scene::clearRcmPoint() { d->set(SceneItem::RcmPoint, false); }

// ---- stage axes -------------------------------------------------------------------------

void Scene::setCalibratedStageAxes(const Matrix3d& m, const Vector3d& originMm) {
    d->calibratedStage.place(m, originMm);
    d->calibratedStage.shown = true;
    d->set(SceneItem::StageAxes, true);
}

void Scene::clearCalibratedStageAxes() {
    d->calibratedStage.shown = false;
    d->set(SceneItem::StageAxes, false);
}

void Scene::setTrueStageAxes(const Matrix3d& m, const Vector3d& originMm) {
    d->trueStage.place(m, originMm);
    d->trueStage.shown = true;
    d->set(SceneItem::TrueStageAxes, true);
}

void Scene::clearTrueStageAxes() {
    d->trueStage.shown = false;
    d->set(SceneItem::TrueStageAxes, false);
}

void Scene::setTrueStageAxesVisible(bool visible) { setVisible(SceneItem::TrueStageAxes, visible); }

bool Scene::trueStageAxesVisible() const { return isVisible(SceneItem::TrueStageAxes); }

// ---- visibility -------------------------------------------------------------------------

void Scene::setVisible(SceneItem item, bool visible) {
    d->want(item) = visible;
    d->sync(item);
}

bool Scene::isVisible(SceneItem item) const { return d->want(item); }

bool Scene::isDrawn(SceneItem item) const { return item == SceneItem::TrackerAxes || d->has(item); }

bool Scene::actorVisible(SceneItem item) const {
    for (vtkProp* p : d->props(item))
        if (p->GetVisibility()) return true;
    return false;
}

// ---- text -------------------------------------------------------------------------------

void Scene::setInsertion(double depthMm, double plannedDepthMm) {
    char buf[128];
    // Past the plan (the controller inserts to the target as measured): said, not hidden.
    if (depthMm > plannedDepthMm + 0.05)
        std::snprintf(buf, sizeof buf, "Insertion  %.1f / %.1f mm (%.1f mm past the plan)", depthMm,
                      plannedDepthMm, depthMm - plannedDepthMm);
    else
        std::snprintf(buf, sizeof buf, "Insertion  %.1f / %.1f mm", depthMm, plannedDepthMm);
    d->insertionText->SetInput(buf);
    d->insertionText->SetVisibility(true);
}

void Scene::clearInsertion() {
    d->insertionText->SetInput("");
    d->insertionText->SetVisibility(false);
}

std::string Scene::insertionText() const {
    const char* t = d->insertionText->GetInput();
    return d->insertionText->GetVisibility() && t ? std::string(t) : std::string();
}

void Scene::setStatusText(const std::string& text) {
    d->status = text;
    d->statusText->SetInput(text.c_str());
    d->statusText->SetVisibility(!text.empty());
}

std::string Scene::statusText() const {
    return d->statusText->GetVisibility() ? d->status : std::string();
}

Vector3d Scene::Impl::labelPoint(int axis) const {
    // vtkAxesActor attaches each label at its axis' tip, scaled by the normalized position.
    double len[3], pos[3];
    trackerAxes->GetTotalLength(len);
    trackerAxes->GetNormalizedLabelPosition(pos);
    Vector3d p = Vector3d::Zero();
    p[axis] = len[axis] * pos[axis];
    return p;
}

std::optional<Scene::DisplayBox> Scene::Impl::statusBox() const {
    if (!statusText->GetVisibility() || !renderer->GetRenderWindow()) return std::nullopt;
    // The text's box is relative to its anchor.
    double b[4];
    statusText->GetBoundingBox(renderer, b);
    const double* at = statusText->GetPositionCoordinate()->GetComputedDoubleDisplayValue(renderer);
    return DisplayBox{at[0] + b[0], at[0] + b[1], at[1] + b[2], at[1] + b[3]};
}

std::optional<Scene::DisplayBox> Scene::Impl::labelBox(int axis) const {
    if (!trackerAxes->GetVisibility() || !renderer->GetRenderWindow()) return std::nullopt;
    vtkCaptionActor2D* c = axis == 0   ? trackerAxes->GetXAxisCaptionActor2D()
                           : axis == 1 ? trackerAxes->GetYAxisCaptionActor2D()
                                       : trackerAxes->GetZAxisCaptionActor2D();
    // The caption puts its text about the attachment point, on the side away from the axis
    // (its own layout, up to about twice the text's height away): the box of the text's size
    // and a margin every way round the point holds it.
    const Vector3d w = labelPoint(axis);
    renderer->SetWorldPoint(w.x(), w.y(), w.z(), 1.0);
    renderer->WorldToDisplay();
    double at[3];
    renderer->GetDisplayPoint(at);
    double size[2] = {0.0, 0.0};
    c->GetTextActor()->GetSize(renderer, size);
    const double pad = 12.0;
    DisplayBox b;
    b.x0 = at[0] - size[0] - pad;
    b.x1 = at[0] + size[0] + pad;
    b.y0 = at[1] - size[1] - pad;
    b.y1 = at[1] + size[1] + pad;
    return b;
}

void Scene::Impl::placeStatusText() {
    if (!statusText->GetVisibility()) return;
    // The fields of a line ("phase: done   step 7") one per line: a narrower box for a view
    // too narrow for either corner (the window at 1280x720).
    std::string narrow = status;
    for (std::size_t i; (i = narrow.find("   ")) != std::string::npos;) narrow.replace(i, 3, "\n");
    const auto place = [this](bool left, const std::string& text) {
        statusText->SetInput(text.c_str());
        statusText->GetTextProperty()->SetJustification(left ? VTK_TEXT_LEFT : VTK_TEXT_RIGHT);
        statusText->SetPosition(left ? 0.015 : 0.985, 0.975);
    };
    const auto covers = [this] {
        const std::optional<DisplayBox> s = statusBox();
        if (!s) return false;
        for (int a = 0; a < 3; ++a)
            if (const std::optional<DisplayBox> l = labelBox(a); l && l->intersects(*s))
                return true;
        return false;
    };
    for (const std::string* text : {&status, &narrow})
        for (const bool left : {true, false}) {
            place(left, *text);
            if (!covers()) return;
        }
    place(true, status);  // no place free of them: where it always was
}

std::optional<Scene::DisplayBox> Scene::statusTextBox() const { return d->statusBox(); }
std::optional<Scene::DisplayBox> Scene::trackerAxisLabelBox(int axis) const {
    return d->labelBox(axis);
}
Vector3d Scene::trackerAxisLabelPointMm(int axis) const { return d->labelPoint(axis); }

// ---- camera -----------------------------------------------------------------------------

void Scene::Impl::setAlongView(bool on) {
    alongView = on;
    sync(SceneItem::TrackerAxes);
    // Seen end-on, the path tube is a disc over the target: the view itself is the path.
    path.actor->GetProperty()->SetOpacity(on ? 0.0 : 1.0);
    sensorBox->GetProperty()->SetOpacity(on ? 0.1 : 1.0);
    sensorAxes->GetProperty()->SetOpacity(on ? 0.1 : 1.0);
    shaft.actor->GetProperty()->SetOpacity(on ? 0.3 : 1.0);
    tipSegment.actor->GetProperty()->SetOpacity(on ? 0.5 : 1.0);
    tipSphere->GetProperty()->SetOpacity(on ? 0.5 : 1.0);
    entry.actor->GetProperty()->SetOpacity(on ? 0.15 : 1.0);
    // Down the path the two labels meet: the entry's goes to the left of the point.
    entry.label->SetDisplayOffset(on ? -58 : 10, 10);
}

bool Scene::alongView() const { return d->alongView; }

Scene::CameraPose Scene::camera() const {
    vtkCamera* cam = d->renderer->GetActiveCamera();
    CameraPose p;
    double v[3];
    cam->GetPosition(v);
    p.positionMm = Vector3d(v[0], v[1], v[2]);
    cam->GetFocalPoint(v);
    p.focalPointMm = Vector3d(v[0], v[1], v[2]);
    cam->GetViewUp(v);
    p.viewUp = Vector3d(v[0], v[1], v[2]);
    p.viewAngleDeg = cam->GetViewAngle();
    return p;
}

void Scene::setCamera(const CameraPose& p) {
    d->setAlongView(false);
    vtkCamera* cam = d->renderer->GetActiveCamera();
    cam->SetPosition(p.positionMm.x(), p.positionMm.y(), p.positionMm.z());
    cam->SetFocalPoint(p.focalPointMm.x(), p.focalPointMm.y(), p.focalPointMm.z());
    cam->SetViewUp(p.viewUp.x(), p.viewUp.y(), p.viewUp.z());
    cam->SetViewAngle(p.viewAngleDeg);
    cam->OrthogonalizeViewUp();
    d->renderer->ResetCameraClippingRange();
}

void Scene::setImageOrientation(const std::optional<Matrix3d>& imageToTracker) {
    vtkAxesActor* a = d->markerAxes;
    const bool ras = imageToTracker.has_value();
    a->SetXAxisLabelText(ras ? "R" : "x");
    a->SetYAxisLabelText(ras ? "A" : "y");
    a->SetZAxisLabelText(ras ? "S" : "z");
    vtkNew<vtkMatrix4x4> m;  // identity
    if (ras)
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) m->SetElement(r, c, (*imageToTracker)(r, c));
    a->SetUserMatrix(m);
    a->Modified();
}

std::string Scene::orientationLabels() const {
    vtkAxesActor* a = d->markerAxes;
    return std::string(a->GetXAxisLabelText()) + " " + a->GetYAxisLabelText() + " " +
           a->GetZAxisLabelText();
}

Matrix3d Scene::orientationMatrix() const {
    Matrix3d r = Matrix3d::Identity();
    if (vtkMatrix4x4* m = d->markerAxes->GetUserMatrix())
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) r(i, j) = m->GetElement(i, j);
    return r;
}

void Scene::resetCamera() {
    d->setAlongView(false);
    vtkCamera* cam = d->renderer->GetActiveCamera();
    cam->SetFocalPoint(0, 0, 0);
    cam->SetPosition(260, -320, 220);
    cam->SetViewUp(0, 0, 1);
    // Fit what the user works on (plan, skin, needle); the tracker axes only when nothing else
    // is shown, so a plan far from the tracker's origin is not drawn tiny.
    const bool other = hasPlan() || d->hasSkin || d->hasNeedle;
    d->trackerAxes->SetVisibility(!other && d->want(SceneItem::TrackerAxes));
    double b[6];
    d->renderer->ComputeVisiblePropBounds(b);
    d->sync(SceneItem::TrackerAxes);
    if (b[0] <= b[1]) d->renderer->ResetCamera(b);
    else d->renderer->ResetCamera();
    cam->Zoom(1.15);
    d->renderer->ResetCameraClippingRange();
}

namespace {

// Puts the camera on the line through `focal` along `viewDir`, far enough back that every
// point in `keep` fits in the view angle.
void lookAlong(vtkRenderer* r, const Vector3d& focal, const Vector3d& viewDir,
               std::initializer_list<Vector3d> keep, double minDistance) {
    vtkCamera* cam = r->GetActiveCamera();
    const Vector3d dir = viewDir.normalized();
    double radius = 30.0;
    for (const Vector3d& p : keep) {
        const Vector3d rel = p - focal;
        const Vector3d lateral = rel - rel.dot(dir) * dir;
        radius = std::max(radius, lateral.norm());
    }
    const double halfAngle = degToRad(cam->GetViewAngle() / 2.0);
    const double dist = std::max(minDistance, 1.25 * radius / std::tan(halfAngle));
    const Vector3d pos = focal - dir * dist;
    const Vector3d up = viewUpFor(dir);
    cam->SetFocalPoint(focal.data());
    cam->SetPosition(pos.data());
    cam->SetViewUp(up.data());
    r->ResetCameraClippingRange();
}

}  // namespace

void Scene::viewAlongNeedle() {
    if (!d->hasNeedle) {
        resetCamera();
        return;
    }
    d->setAlongView(true);
    const Vector3d u = d->needleTip - d->needleBase;
    const double len = u.norm();
    std::initializer_list<Vector3d> keepWithPlan = {d->entry.center, d->target.center};
    std::initializer_list<Vector3d> keepAlone = {d->needleTip};
    lookAlong(d->renderer, d->needleTip, u, hasPlan() ? keepWithPlan : keepAlone, len + 120.0);
}

void Scene::viewAlongPath() {
    if (!hasPlan()) {
        resetCamera();
        return;
    }
    d->setAlongView(true);
    const Vector3d e = d->entry.center, t = d->target.center;
    if (d->hasNeedle)
        lookAlong(d->renderer, t, t - e, {d->needleTip, d->needleBase}, (t - e).norm() + 150.0);
    else
        lookAlong(d->renderer, t, t - e, {e}, (t - e).norm() + 150.0);
}

// ---- projection and picking -------------------------------------------------------------

Eigen::Vector2d Scene::worldToDisplay(const Vector3d& worldMm) const {
    d->renderer->SetWorldPoint(worldMm.x(), worldMm.y(), worldMm.z(), 1.0);
    d->renderer->WorldToDisplay();
    double out[3];
    d->renderer->GetDisplayPoint(out);
    return {out[0], out[1]};
}

namespace {

// The view ray through a display point: from the near plane towards the far plane.
void displayRay(vtkRenderer* r, double x, double y, Vector3d& origin, Vector3d& dir) {
    Vector3d pts[2];
    for (int k = 0; k < 2; ++k) {
        r->SetDisplayPoint(x, y, k == 0 ? 0.0 : 1.0);
        r->DisplayToWorld();
        double w[4];
        r->GetWorldPoint(w);
        pts[k] = Vector3d(w[0], w[1], w[2]) / (w[3] != 0.0 ? w[3] : 1.0);
    }
    origin = pts[0];
    dir = (pts[1] - pts[0]).normalized();
}

}  // namespace

std::optional<Vector3d> Scene::pickSkin(double displayX, double displayY) const {
    if (!d->hasSkin) return std::nullopt;
    Vector3d o, r;
    displayRay(d->renderer, displayX, displayY, o, r);
    // Intersect with the exact cylinder (axis through c - R n along e2, radius R).
    const Vector3d axisPoint = d->skinCenter - d->skinRadius * d->skinNormal;
    const Vector3d& e2 = d->skinE2;
    const Vector3d op = (o - axisPoint) - (o - axisPoint).dot(e2) * e2;
    const Vector3d rp = r - r.dot(e2) * e2;
    const double a = rp.squaredNorm();
    if (a < 1e-15) return std::nullopt;  // looking along the cylinder's axis
    const double b = 2.0 * op.dot(rp);
    const double c = op.squaredNorm() - d->skinRadius * d->skinRadius;
    const double disc = b * b - 4.0 * a * c;
    if (disc < 0.0) return std::nullopt;
    const double sq = std::sqrt(disc);
    const double thetaMax = d->skinHalf / d->skinRadius;
    for (double t : {(-b - sq) / (2.0 * a), (-b + sq) / (2.0 * a)}) {
        if (t < 0.0) continue;
        const Vector3d p = o + t * r;
        const Vector3d rel = p - axisPoint;
        const double theta = std::atan2(rel.dot(d->skinE1), rel.dot(d->skinNormal));
        const double v = rel.dot(e2);
        if (std::abs(theta) <= thetaMax && std::abs(v) <= d->skinHalf) return p;
    }
    return std::nullopt;
}

std::optional<Vector3d> Scene::pickPlane(double displayX, double displayY, const Vector3d& planePointMm,
                                         const Vector3d& planeNormal) const {
    const Vector3d n = planeNormal.normalized();
    Vector3d o, r;
    displayRay(d->renderer, displayX, displayY, o, r);
    const double denom = n.dot(r);
    if (std::abs(denom) < 1e-9) return std::nullopt;
    const double t = n.dot(planePointMm - o) / denom;
    if (t < 0.0) return std::nullopt;
    return Vector3d(o + t * r);
}

void Scene::setPickPlane(const Vector3d& pointMm, const Vector3d& normal, double halfSizeMm) {
    const Vector3d n = normal.normalized();
    const Vector3d e1 = perpendicularTo(n), e2 = n.cross(e1);
    constexpr int kCells = 14;
    vtkNew<vtkPoints> pts;
    for (int j = 0; j <= kCells; ++j)
        for (int i = 0; i <= kCells; ++i) {
            const Vector3d p = pointMm + (-1.0 + 2.0 * i / kCells) * halfSizeMm * e1 +
                               (-1.0 + 2.0 * j / kCells) * halfSizeMm * e2;
            pts->InsertNextPoint(p.data());
        }
    vtkNew<vtkCellArray> polys;
    for (int j = 0; j < kCells; ++j)
        for (int i = 0; i < kCells; ++i) {
            const vtkIdType a = j * (kCells + 1) + i;
            const vtkIdType quad[4] = {a, a + 1, a + kCells + 2, a + kCells + 1};
            polys->InsertNextCell(4, quad);
        }
    d->pickPlaneMesh->SetPoints(pts);
    d->pickPlaneMesh->SetPolys(polys);
    d->pickPlaneMesh->Modified();
    d->set(SceneItem::TargetPlane, true);
}

void Scene::clearPickPlane() { d->set(SceneItem::TargetPlane, false); }

bool Scene::hasPickPlane() const { return d->has(SceneItem::TargetPlane); }

Scene::Handle Scene::handleAt(double displayX, double displayY, double tolerancePx) const {
    if (!hasPlan()) return Handle::None;
    vtkCamera* cam = d->renderer->GetActiveCamera();
    double upArr[3];
    cam->GetViewUp(upArr);
    const Vector3d up(upArr[0], upArr[1], upArr[2]);
    const Eigen::Vector2d click(displayX, displayY);
    Handle best = Handle::None;
    double bestDist = 0.0;
    for (auto [h, sphere] : {std::pair{Handle::Entry, &d->entry}, std::pair{Handle::Target, &d->target}}) {
        // A hidden sphere is not there to grab.
        if (!d->want(h == Handle::Entry ? SceneItem::Entry : SceneItem::Target)) continue;
        const Eigen::Vector2d c = worldToDisplay(sphere->center);
        const double radiusPx = (worldToDisplay(sphere->center + kSphereRadiusMm * up) - c).norm();
        const double dist = (c - click).norm();
        if (dist <= radiusPx + tolerancePx && (best == Handle::None || dist < bestDist)) {
            best = h;
            bestDist = dist;
        }
    }
    return best;
}

void Scene::Impl::placeVolumeSlices(const Vector3d& crosshairRas) {
    if (!sliceVolume) return;
    const SliceOrientation orientations[3] = {SliceOrientation::Axial, SliceOrientation::Sagittal,
                                              SliceOrientation::Coronal};
    const double pixelMm = std::max(1.0, sliceVolume->spacingMm.minCoeff());
    for (int i = 0; i < 3; ++i) {
        const SlicePlane axes = slicePlane(orientations[i], 0.0, std::nullopt, std::nullopt);
        const SlicePlane plane =
            slicePlane(orientations[i], axes.normal.dot(crosshairRas), std::nullopt, std::nullopt);
        detail::configureReslice(sliceReslice[i], *sliceVolume, plane, pixelMm, -1e4);
        const Eigen::Matrix4d m = imageToTracker.matrix() * detail::sliceToRas(plane);
        vtkNew<vtkMatrix4x4> vm;
        for (int row = 0; row < 4; ++row)
            for (int col = 0; col < 4; ++col) vm->SetElement(row, col, m(row, col));
        sliceActor[i]->SetUserMatrix(vm);
    }
}

void Scene::setVolumeSlices(std::shared_ptr<const Volume> volume, const Pose& imageToTracker,
                            const Vector3d& crosshairRas) {
    if (!volume || volume->voxelCount() == 0 || volume->voxels.size() != volume->voxelCount()) {
        clearVolumeSlices();
        return;
    }
    if (volume != d->sliceVolume) {
        d->sliceVolume = std::move(volume);
        d->sliceImage = detail::makeVtkImage(*d->sliceVolume);
        for (auto& r : d->sliceReslice) r->SetInputData(d->sliceImage);
    }
    d->imageToTracker = imageToTracker;
    d->placeVolumeSlices(crosshairRas);
    d->set(SceneItem::VolumeSlices, true);
}

void Scene::setVolumeSlicesCrosshair(const Vector3d& crosshairRas) {
    d->placeVolumeSlices(crosshairRas);
}

void Scene::setVolumeSlicesWindowLevel(double window, double level) {
    for (auto& a : d->sliceActor) {
        a->GetProperty()->SetColorWindow(std::max(window, 1e-3));
        a->GetProperty()->SetColorLevel(level);
    }
}

void Scene::clearVolumeSlices() {
    d->sliceVolume.reset();
    d->sliceImage = nullptr;
    for (auto& r : d->sliceReslice) r->SetInputData(detail::makePlaceholderImage(-1e4));
    d->set(SceneItem::VolumeSlices, false);
}

bool Scene::hasVolumeSlices() const { return d->sliceVolume != nullptr; }

}  // namespace vrcm
