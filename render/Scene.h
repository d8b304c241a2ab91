#pragma once
// The 3D scene of the planning station, in tracker coordinates (mm). It draws what the
// application hands it and computes nothing of the method:
//   - the tracker frame axes with labels and an orientation marker;
//   - the plan: entry (green) and target (red) as labelled spheres and the planned path;
//   - the needle (base to tip) as a tube with its tip highlighted, and the tracker sensor as
//     a small glyph (sensorToTracker);
//   - the trail of the tip over a run, the robot's mechanical RCM point;
//   - the Cartesian stage axes as calibrated and, toggleable, as they truly are (simulation);
//   - the phantom's skin, a smooth patch through the entry (see setSkin);
//   - the insertion depth as it happens, and a short status line;
//   - the image's axial, sagittal and coronal slices at their registered place (setVolumeSlices).
// Camera presets (reset, along the needle, along the path) and picking (the world point
// under a display point on the skin or on any plane; which plan sphere is under the cursor).
// VTK stays behind a pimpl so that including this header costs nothing; the Qt side only
// hands over its render window. Display coordinates are VTK's: pixels, origin bottom left.
#include <memory>
#include <optional>
#include <string>

#include "control/geometry/Geometry.h"
#include "control/image/Volume.h"

class vtkRenderWindow;
class vtkRenderer;

namespace vrcm {

// What the scene draws, item by item, as the Data module's tree lists them (docs/gui.md, Data).
enum class SceneItem {
    TrackerAxes,    // the tracker frame's axes
    Entry,          // the plan's entry sphere and label
    Target,         // the plan's target sphere and label
    Trajectory,     // the planned path, entry to target
    Skin,           // the phantom's skin patch
    TargetPlane,    // the pickable plane (shown while placing a target)
    Needle,         // the needle model: shaft, tip segment, tip bead
    Sensor,         // the tracker sensor glyph (NeedleToTracker)
    Trail,          // the tip's path over a run
    RcmPoint,       // the robot's mechanical RCM point (simulation)
    StageAxes,      // the calibrated stage axes (and their legend)
    TrueStageAxes,  // the simulator's true stage axes (setTrueStageAxesVisible)
    VolumeSlices,   // the image's axial, sagittal and coronal slices (setVolumeSlices)
};
constexpr int kSceneItemCount = 13;
const char* toString(SceneItem item);  // "Tracker axes", "Entry", ...

class Scene {
public:
    Scene();
    ~Scene();
    Scene(const Scene&) = delete;
    Scene& operator=(const Scene&) = delete;

    // Adds the scene's renderer (and, when the window has an interactor, the orientation
    // marker) to a render window. Call once.
    void attach(vtkRenderWindow* window);
    vtkRenderer* renderer() const;

    // ---- the plan ------------------------------------------------------------------------
    void setPlan(const Vector3d& entryMm, const Vector3d& targetMm);
    void clearPlan();
    bool hasPlan() const;
    // The plan's points as last set (meaningful when hasPlan()).
    Vector3d planEntry() const;
    Vector3d planTarget() const;

    // ---- the phantom's skin --------------------------------------------------------------
    // A smooth skin patch through `centerMm` whose outward normal there is `outwardNormal`:
    // a cylindrical surface (like a torso or a limb) curved about an axis perpendicular to
    // the normal, with radius of curvature `curvatureRadiusMm`, flat along that axis,
    // `halfSizeMm` wide each way. The application builds it through the scenario's entry with
    // the normal pointing from the target to the entry, so the planned path meets it at right
    // angles. Drawn semi-transparent so the needle stays visible beneath it.
    void setSkin(const Vector3d& centerMm, const Vector3d& outwardNormal,
                 double halfSizeMm = 80.0, double curvatureRadiusMm = 220.0);
    void clearSkin();
    bool hasSkin() const;
    // Largest distance between the drawn (triangulated) skin and the exact cylinder: the
    // accuracy of a pick on the skin.
    double skinMeshToleranceMm() const;

    // ---- the needle and the sensor -------------------------------------------------------
    // The needle from its base to its tip (tracker mm); the last `tipLengthMm` are highlighted.
    void setNeedle(const Vector3d& tipMm, const Vector3d& baseMm);
    void clearNeedle();
    bool hasNeedle() const;
    Vector3d needleTipMm() const;  // as drawn
    // The tracker sensor on the tool holder: a small box with its x, y, z axes (red, green,
    // blue), placed by its pose in the tracker frame.
    void setSensorPose(const Pose& sensorToTracker);
    void clearSensor();

    // ---- trail, RCM point ----------------------------------------------------------------
    void appendTrailPoint(const Vector3d& tipMm);
    void clearTrail();
    int trailPointCount() const;
    void setRcmPoint(const Vector3d& pointMm);
    void clearRcmPoint();

    // ---- the Cartesian stage axes --------------------------------------------------------
    // Column i of `tracker mm per commanded mm` is stage axis i; drawn as arrows from
    // `originMm`, 40 mm per unit of scale. The calibrated axes are solid and labelled
    // s1, s2, s3; the true axes (simulation) are pale and can be toggled.
    void setCalibratedStageAxes(const Matrix3d& trackerPerCommandMm, const Vector3d& originMm);
    void clearCalibratedStageAxes();
    void setTrueStageAxes(const Matrix3d& trackerPerCommandMm, const Vector3d& originMm);
    void clearTrueStageAxes();
    // Same as setVisible(SceneItem::TrueStageAxes, visible).
    void setTrueStageAxesVisible(bool visible);
    bool trueStageAxesVisible() const;

    // ---- the image's slices --------------------------------------------------------------
    // The volume's axial, sagittal and coronal planes through `crosshairRas` (image RAS, as the
    // slice views show them, render/SliceScene.h) drawn at their physical place in the tracker
    // frame: each slice's actor carries imageToTracker * sliceToRas, so an oblique grid is
    // resampled exactly. Grey, with the window/level of setVolumeSlicesWindowLevel (default
    // 350/40, Slicer's CT-Abdomen). The scene holds the shared volume; its voxels are not copied.
    void setVolumeSlices(std::shared_ptr<const Volume> volume, const Pose& imageToTracker,
                         const Vector3d& crosshairRas);
    // Moves the three planes through a new crosshair (cheap: no copy of the voxels).
    void setVolumeSlicesCrosshair(const Vector3d& crosshairRas);
    void setVolumeSlicesWindowLevel(double window, double level);
    void clearVolumeSlices();
    bool hasVolumeSlices() const;

    // ---- visibility (the Data module's checkboxes) ---------------------------------------
    // Whether the user wants an item shown. It stays so whatever is drawn afterwards: a set*()
    // call (a run's redraw, a new plan or pose) draws a hidden item's data without showing it,
    // and setVisible(item, true) shows what was drawn meanwhile. All are visible at first.
    void setVisible(SceneItem item, bool visible);
    bool isVisible(SceneItem item) const;
    // Whether the item has something drawn (a plan, a needle pose, ...), visible or not.
    bool isDrawn(SceneItem item) const;
    // Whether any of its actors is on screen now (drawn, visible, not subdued by a view).
    bool actorVisible(SceneItem item) const;

    // ---- text ----------------------------------------------------------------------------
    // Insertion depth along the needle as it happens, out of the planned depth; shown at the
    // bottom of the view. clearInsertion() hides it.
    void setInsertion(double depthMm, double plannedDepthMm);
    void clearInsertion();
    std::string insertionText() const;  // "" when hidden
    // A few lines at the top of the view (workflow, phase, step), fields within a line
    // separated by three spaces: at the top left, or at the top right where the tracker axes'
    // labels project into the top left, else one field per line in either corner (issue 16
    // defect 13: it covered an axis label); chosen at each render for that render's camera.
    void setStatusText(const std::string& text);
    // What is shown there ("" when nothing).
    std::string statusText() const;

    // Display boxes as last laid out (pixels, VTK's origin bottom left), for layout tests:
    // the status text's (none when hidden) and each tracker axis label's (x, y, z; none when
    // the axes are hidden), and the world point each label is attached to (tracker mm).
    struct DisplayBox {
        double x0 = 0, x1 = 0, y0 = 0, y1 = 0;
        bool intersects(const DisplayBox& o) const {
            return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1;
        }
        bool contains(double x, double y) const { return x >= x0 && x <= x1 && y >= y0 && y <= y1; }
    };
    std::optional<DisplayBox> statusTextBox() const;
    std::optional<DisplayBox> trackerAxisLabelBox(int axis) const;
    Vector3d trackerAxisLabelPointMm(int axis) const;

    // ---- camera --------------------------------------------------------------------------
    // Oblique overview fitted to everything shown.
    void resetCamera();
    // Where the camera is (tracker frame, mm), as a scene file keeps it; setCamera() puts it
    // back (the overview's subdued items restored, clipping range fitted).
    struct CameraPose {
        Vector3d positionMm = Vector3d::Zero();
        Vector3d focalPointMm = Vector3d::Zero();
        Vector3d viewUp = Vector3d::UnitZ();
        double viewAngleDeg = 30.0;
    };
    CameraPose camera() const;
    void setCamera(const CameraPose& pose);

    // ---- orientation marker --------------------------------------------------------------
    // The marker in the view's corner shows the tracker's x, y, z; once an image is registered
    // (ImageToTracker, e.g. from 3D Slicer) it shows the image's anatomical axes instead, R, A
    // and S (RAS: right, anterior, superior) turned as the registration turns them, as Slicer
    // labels its views. nullopt: back to the tracker's axes.
    void setImageOrientation(const std::optional<Matrix3d>& imageToTracker);
    // "x y z" or "R A S"; the marker's rotation (identity for the tracker's axes).
    std::string orientationLabels() const;
    Matrix3d orientationMatrix() const;
    // From behind the needle base looking along the needle towards its tip (falls back to the
    // overview when no needle is shown).
    void viewAlongNeedle();
    // From outside the skin looking down the planned path, entry in front of target (the
    // bull's eye view); falls back to the overview without a plan.
    void viewAlongPath();
    // In the two views along a line, what stands on that line in front of what the user looks
    // for is subdued (issue 16, defect 10: the tracker axes and the sensor glyph hid the
    // target): the tracker axes hidden, the sensor glyph, the needle's shaft, the entry sphere
    // and the path tube translucent. The overview (resetCamera) restores them.
    bool alongView() const;

    // ---- projection and picking ----------------------------------------------------------
    // Display (pixel) coordinates of a world point, origin at the bottom left, as VTK
    // computes them for the current camera.
    Eigen::Vector2d worldToDisplay(const Vector3d& worldMm) const;
    // The world point on the skin under a display point, if the skin is shown and hit.
    std::optional<Vector3d> pickSkin(double displayX, double displayY) const;
    // The world point on the plane (point, normal) under a display point; none when the view
    // ray is parallel to the plane or the point lies behind the camera.
    std::optional<Vector3d> pickPlane(double displayX, double displayY, const Vector3d& planePointMm,
                                      const Vector3d& planeNormal) const;
    // A translucent square on a plane (point, normal), `halfSizeMm` each way: shows the user
    // where a click on a pickable plane lands (e.g. the target plane while placing a target).
    void setPickPlane(const Vector3d& pointMm, const Vector3d& normal, double halfSizeMm = 70.0);
    void clearPickPlane();
    bool hasPickPlane() const;

    enum class Handle { None, Entry, Target };
    // The plan sphere whose projection lies within `tolerancePx` of the display point (the
    // nearer one to the point when both do).
    Handle handleAt(double displayX, double displayY, double tolerancePx = 12.0) const;

    static constexpr double kEntryColor[3] = {0.20, 0.85, 0.30};
    static constexpr double kTargetColor[3] = {0.90, 0.20, 0.20};
    static constexpr double kNeedleColor[3] = {0.80, 0.82, 0.86};
    static constexpr double kTipColor[3] = {1.00, 0.62, 0.05};
    static constexpr double kTrailColor[3] = {0.25, 0.80, 0.95};
    static constexpr double kSkinColor[3] = {0.93, 0.74, 0.62};
    static constexpr double kRcmColor[3] = {0.85, 0.35, 0.95};

private:
    struct Impl;
    std::unique_ptr<Impl> d;
};

}  // namespace vrcm
