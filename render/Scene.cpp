#include "render/Scene.h"

#include <vtkActor.h>
#include <vtkAxesActor.h>
#include <vtkBillboardTextActor3D.h>
#include <vtkCamera.h>
#include <vtkCaptionActor2D.h>
#include <vtkLineSource.h>
#include <vtkNew.h>
#include <vtkOrientationMarkerWidget.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkSphereSource.h>
#include <vtkTextProperty.h>
#include <vtkTubeFilter.h>

namespace vrcm {

namespace {

struct LabelledSphere {
    vtkNew<vtkSphereSource> source;
    vtkNew<vtkActor> actor;
    vtkNew<vtkBillboardTextActor3D> label;

    void build(vtkRenderer* r, const double color[3], const char* text) {
        source->SetRadius(4.0);
        source->SetThetaResolution(32);
        source->SetPhiResolution(24);
        vtkNew<vtkPolyDataMapper> mapper;
        mapper->SetInputConnection(source->GetOutputPort());
        actor->SetMapper(mapper);
        actor->GetProperty()->SetColor(color[0], color[1], color[2]);
        actor->GetProperty()->SetAmbient(0.35);
        actor->GetProperty()->SetDiffuse(0.75);
        label->SetInput(text);
        label->GetTextProperty()->SetFontSize(16);
        label->GetTextProperty()->SetBold(true);
        label->GetTextProperty()->SetColor(color[0], color[1], color[2]);
        label->GetTextProperty()->SetShadow(true);
        label->SetDisplayOffset(10, 10);
        r->AddActor(actor);
        r->AddActor(label);
    }
    void place(const Vector3d& p) {
        source->SetCenter(p.x(), p.y(), p.z());
        label->SetPosition(p.x(), p.y(), p.z());
    }
    void setVisible(bool v) {
        actor->SetVisibility(v);
        label->SetVisibility(v);
    }
};

}  // namespace

struct Scene::Impl {
    vtkNew<vtkRenderer> renderer;
    vtkNew<vtkAxesActor> trackerAxes;
    vtkNew<vtkAxesActor> markerAxes;
    vtkSmartPointer<vtkOrientationMarkerWidget> marker;
    LabelledSphere entry, target;
    vtkNew<vtkLineSource> pathSource;
    vtkNew<vtkTubeFilter> pathTube;
    vtkNew<vtkActor> pathActor;
    bool hasPlan = false;
};

Scene::Scene() : d(std::make_unique<Impl>()) {
    vtkRenderer* r = d->renderer;
    r->SetBackground(0.10, 0.11, 0.14);
    r->SetBackground2(0.30, 0.33, 0.40);
    r->GradientBackgroundOn();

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
        c->GetCaptionTextProperty()->SetFontSize(14);
        c->GetCaptionTextProperty()->SetItalic(false);
        c->GetCaptionTextProperty()->SetShadow(false);
    }
    r->AddActor(d->trackerAxes);

    d->entry.build(r, kEntryColor, "Entry");
    d->target.build(r, kTargetColor, "Target");

    d->pathTube->SetInputConnection(d->pathSource->GetOutputPort());
    d->pathTube->SetRadius(0.8);
    d->pathTube->SetNumberOfSides(16);
    vtkNew<vtkPolyDataMapper> pathMapper;
    pathMapper->SetInputConnection(d->pathTube->GetOutputPort());
    d->pathActor->SetMapper(pathMapper);
    d->pathActor->GetProperty()->SetColor(0.95, 0.85, 0.30);
    d->pathActor->GetProperty()->SetOpacity(0.8);
    r->AddActor(d->pathActor);
    clearPlan();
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
        d->marker->SetViewport(0.0, 0.0, 0.18, 0.18);
        d->marker->SetEnabled(1);
        d->marker->InteractiveOff();
    }
}

vtkRenderer* Scene::renderer() const { return d->renderer; }

void Scene::setPlan(const Vector3d& entryMm, const Vector3d& targetMm) {
    d->entry.place(entryMm);
    d->target.place(targetMm);
    d->pathSource->SetPoint1(entryMm.data());
    d->pathSource->SetPoint2(targetMm.data());
    d->entry.setVisible(true);
    d->target.setVisible(true);
    d->pathActor->SetVisibility(true);
    d->hasPlan = true;
}

void Scene::clearPlan() {
    d->entry.setVisible(false);
    d->target.setVisible(false);
    d->pathActor->SetVisibility(false);
    d->hasPlan = false;
}

void Scene::resetCamera() {
    vtkCamera* cam = d->renderer->GetActiveCamera();
    cam->SetFocalPoint(0, 0, 0);
    cam->SetPosition(260, -320, 220);
    cam->SetViewUp(0, 0, 1);
    d->renderer->ResetCamera();
    cam->Zoom(1.15);
    d->renderer->ResetCameraClippingRange();
}

Eigen::Vector2d Scene::worldToDisplay(const Vector3d& worldMm) const {
    d->renderer->SetWorldPoint(worldMm.x(), worldMm.y(), worldMm.z(), 1.0);
    d->renderer->WorldToDisplay();
    double out[3];
    d->renderer->GetDisplayPoint(out);
    return {out[0], out[1]};
}

}  // namespace vrcm
