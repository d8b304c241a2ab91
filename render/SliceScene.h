#pragma once
// One 2-D slice view of a volume, as a 3D Slicer slice view shows it (docs/images.md, "Slice
// views"). Everything here is in image RAS (mm), the frame Slicer and the plan use; the volume's
// own LPS geometry (Volume::ijkToRas) is honoured exactly, also for an oblique grid: the slice
// is resampled (linear interpolation) on the view's plane, not on the grid's.
//
// The plane. Axial, sagittal and coronal use Slicer's sliceToRAS (vtkMRMLSliceNode::
// SetOrientationToAxial/Sagittal/Coronal): the columns are the screen's right, the screen's up
// and the plane normal (the direction of a growing slice offset):
//     axial     right = L, up = A, normal = S   (seen from the feet: patient's R on screen left)
//     sagittal  right = P, up = S, normal = R   (seen from the patient's left: A on screen left)
//     coronal   right = L, up = S, normal = A   (seen from the front: patient's R on screen left)
// The slice offset is normal . p for a point p on the plane (Slicer's SliceOffset: "S 12.5 mm"
// is the axial plane z_RAS = 12.5). The two path views follow SlicerIGT's volume reslice
// driver: AlongPath ("Inplane") holds the planned path vertical on screen (entry on top) and
// the patient axis, S or A, that is least parallel to it; AcrossPath ("Transverse") is
// perpendicular to the path, seen from the entry, through the target. For them the offset is
// measured from the target along the normal (0: through the path / the target). Without a plan
// they show the axial plane.
//
// The owner renders (vtkRenderWindow::Render): this class never renders by itself. Display
// coordinates are VTK's: pixels, origin at the bottom left.
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "control/geometry/Geometry.h"
#include "control/image/Volume.h"

class vtkRenderWindow;
class vtkRenderer;

namespace vrcm {

enum class SliceOrientation { Axial, Sagittal, Coronal, AlongPath, AcrossPath };
const char* toString(SliceOrientation o);  // "Axial", ..., "Along path", "Across path"

// Window/level presets, 3D Slicer's values (Modules/Loadable/Volumes/Resources/
// VolumeDisplayPresets.json): CT-Abdomen (our soft tissue) 350/40, CT-Bone 1000/400, CT-Lung
// 1400/-500. Auto: the 1st to 99th percentile of the voxels (window = their difference, level
// = their mean), robust to the air and metal tails.
enum class WindowPreset { CtSoftTissue, CtBone, CtLung, Auto };
const char* toString(WindowPreset p);  // "CT soft tissue", "CT bone", "CT lung", "Auto"

// The plane of a slice view: screen right, screen up, normal (unit, RAS) and a point on it.
struct SlicePlane {
    Vector3d right = Vector3d::UnitX();
    Vector3d up = Vector3d::UnitY();
    Vector3d normal = Vector3d::UnitZ();
    Vector3d origin = Vector3d::Zero();  // (u, v) = (0, 0) in the plane's coordinates
    Vector3d toRas(double u, double v) const { return origin + u * right + v * up; }
};

// The plane of an orientation at slice offset `offsetMm` (see above). entry/target: the plan
// (used by the path views; without both they fall back to axial).
SlicePlane slicePlane(SliceOrientation o, double offsetMm, const std::optional<Vector3d>& entry,
                      const std::optional<Vector3d>& target);

// The patient-axis letter nearest to a RAS direction: "R", "L", "A", "P", "S" or "I".
std::string nearestPatientAxisLetter(const Vector3d& rasDirection);

class SliceScene {
  public:
    SliceScene();
    ~SliceScene();
    SliceScene(const SliceScene&) = delete;
    SliceScene& operator=(const SliceScene&) = delete;

    // Adds the view's renderer to a window (call once).
    void attach(vtkRenderWindow* window);
    vtkRenderer* renderer() const;

    // ---- the volume -----------------------------------------------------------------------
    // Shown without copying the voxels (the view holds the shared volume); the crosshair goes to
    // the volume's centre and the orthogonal views' slices through it; the orientation stays.
    void setVolume(std::shared_ptr<const Volume> volume);
    void clearVolume();
    bool hasVolume() const;

    // ---- plane ------------------------------------------------------------------------------
    void setOrientation(SliceOrientation o);
    SliceOrientation orientation() const;
    // Slicer's "Rotate to volume plane": the axial, sagittal and coronal views turned onto the
    // grid axes nearest to theirs, so an oblique acquisition is seen in its own planes (no
    // resampling across slices); the edge letters give the nearest patient axes. Off by default
    // (the patient planes, as Slicer shows a volume).
    void setRotateToVolumePlane(bool on);
    bool rotateToVolumePlane() const;
    // While frozen, a new plan does not move the path views' plane (the widget freezes it while
    // the user drags the entry or target in a path view, so the view does not turn under the
    // mouse); unfreezing applies the plan's plane.
    void setPlaneFrozen(bool frozen);
    bool planeFrozen() const;
    SlicePlane plane() const;
    void setSliceOffsetMm(double offsetMm);  // clamped to sliceRange() when a volume is shown
    double sliceOffsetMm() const;
    // The volume's extent along the plane normal, in offset units (voxel edges included);
    // (0, 0) without a volume.
    std::pair<double, double> sliceRange() const;
    // One step: the spacing of the grid axis nearest the normal.
    double sliceStepMm() const;
    void scroll(int steps);

    // The crosshair (RAS). Axial, sagittal and coronal move their slice through it.
    void setCrosshair(const Vector3d& ras);
    Vector3d crosshair() const;
    void setCrosshairVisible(bool visible);

    // ---- zoom and pan ------------------------------------------------------------------------
    // The view fits the volume's section (zoom 1, no pan) until zoomed or panned; a new
    // orientation or volume fits again. zoomBy keeps the plane point under `aboutDisplayPx` where
    // it is on screen (the view's centre when none).
    void zoomBy(double factor, const std::optional<Eigen::Vector2d>& aboutDisplayPx = std::nullopt);
    double zoom() const;
    // Moves the view so that the content under display point `fromPx` comes under `toPx`.
    void panDisplay(const Eigen::Vector2d& fromPx, const Eigen::Vector2d& toPx);
    void resetView();

    // ---- window / level ---------------------------------------------------------------------
    void setWindowLevel(double window, double level);
    void setWindowPreset(WindowPreset preset);
    // The preset's (window, level) for the present volume (Auto needs one; else soft tissue).
    std::pair<double, double> presetWindowLevel(WindowPreset preset) const;
    double window() const;
    double level() const;

    // ---- overlays (image RAS) ---------------------------------------------------------------
    // Points on the slice are drawn full size, points off it smaller and fainter with their
    // distance, up to kPointFadeMm away, and not beyond (as Slicer's markups fade).
    void setPlan(const std::optional<Vector3d>& entry, const std::optional<Vector3d>& target);
    std::optional<Vector3d> planEntry() const;
    std::optional<Vector3d> planTarget() const;
    void setFiducials(const std::vector<std::pair<std::string, Vector3d>>& labelledRas);
    std::vector<std::pair<std::string, Vector3d>> fiducials() const;
    // The live needle, base then tip.
    void setNeedle(const std::optional<std::pair<Vector3d, Vector3d>>& baseTip);

    // ---- annotations ------------------------------------------------------------------------
    struct EdgeLetters {
        std::string left, right, top, bottom;
    };
    // The patient-axis letters at the four edges of the view (nearest axis, also when oblique).
    EdgeLetters edgeLetters() const;
    // "S 12.5 mm" (I for a negative offset; R/L, A/P likewise), "offset 12.5 mm" on path views.
    std::string slicePositionText() const;
    // The text in the view's four corners: 0 lower left, 1 lower right, 2 upper left, 3 upper
    // right (the orientation and slice position, "RAS, mm", W/L).
    std::string cornerText(int corner) const;

    // ---- picking ------------------------------------------------------------------------------
    // The point of the current slice plane under a display point (none before attach() or while
    // the window has no size; a volume is not needed).
    std::optional<Vector3d> displayToRas(const Eigen::Vector2d& displayPx) const;
    // Where a RAS point projects (along the normal) on the display.
    Eigen::Vector2d rasToDisplay(const Vector3d& ras) const;
    // Signed distance of a point from the slice plane, along the normal (mm).
    double distanceToPlaneMm(const Vector3d& ras) const;

    struct Handle {
        enum class Kind { Entry, Target, Fiducial };
        Kind kind = Kind::Entry;
        int index = 0;  // the fiducial's index; 0 for entry and target
        bool operator==(const Handle& o) const { return kind == o.kind && index == o.index; }
        bool operator!=(const Handle& o) const { return !(*this == o); }
    };
    // The drawn point (entry, target or fiducial, on screen now) nearest to the display point
    // within tolerancePx.
    std::optional<Handle> handleAt(const Eigen::Vector2d& displayPx,
                                   double tolerancePx = 10.0) const;

    static constexpr double kPointFadeMm = 5.0;
    static constexpr double kEntryColor[3] = {0.20, 0.85, 0.30};
    static constexpr double kTargetColor[3] = {0.95, 0.20, 0.20};
    static constexpr double kPathColor[3] = {0.95, 0.85, 0.30};
    static constexpr double kFiducialColor[3] = {1.00, 0.95, 0.10};
    static constexpr double kNeedleColor[3] = {0.20, 0.90, 1.00};
    static constexpr double kCrosshairColor[3] = {1.00, 0.60, 0.20};

  private:
    struct Impl;
    std::unique_ptr<Impl> d;
};

}  // namespace vrcm
