#pragma once
// The Image module's logic (issue 14, docs/gui.md "Planning on an image"): a CT or MR volume,
// the plan picked on it, the fiducials seen in it and touched in the tracker frame, and the
// registration ImageToTracker that joins the two, as 3D Slicer's Volumes module and SlicerIGT's
// Fiducial Registration Wizard hold them. QtCore only; the slice views draw what it holds.
//
// Frames: points on the image are image RAS (mm), as Slicer shows them; the station's plan
// and every pose of the controller are in the tracker frame. ImageToTracker maps the first
// to the second (docs/images.md, "Frames").
//
// The image plan and the station's plan. Once an entry or a target is set on the image, the
// plan "is on the image": with a registration the station's plan is the image plan mapped into
// the tracker frame (stationPlan()), and a plan edited in the tracker frame maps back (follow
// StationPlan); without one no run may start (runProblem()). A plan replacing the station's
// plan from elsewhere (a plan file, typed values, 3D Slicer's) takes the plan off the image
// when there is no registration to map it back.
#include <QObject>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/planner/logic/PlannerLog.h"
#include "control/core/Error.h"
#include "control/image/Volume.h"
#include "control/registration/PointRegistration.h"
#include "control/workflow/RunTypes.h"
#include "devices/files/Scenario.h"
#include "devices/files/SceneFile.h"
#include "devices/phantom/Phantom.h"

namespace vrcm {

// One fiducial: where it is on the image, and where it was touched in the tracker frame.
struct ImageFiducial {
    std::string label;                  // "F-1", ... (unique in the list)
    Vector3d ras = Vector3d::Zero();    // image RAS, mm
    std::optional<Vector3d> trackerMm;  // digitised (touched, or read from a file)
    std::string trackerSource;  // "touched (60 samples, SE 0.05 mm)", "file tracker.mrk.json"
};

// The registration in force: ImageToTracker and where it came from.
struct StationRegistration {
    Pose imageToTracker = Pose::Identity();
    std::string source;   // "fiducial registration (7 points)", "file X.tfm", "scene file X"
    std::string created;  // ISO 8601 UTC, when it was made (or read)
    std::optional<double> freMm;
    int points = 0;  // fiducials it was computed from (0: not from fiducials here)
};

// A registration computed from the fiducials, waiting for Accept (as the wizard shows it).
struct RegistrationProposal {
    RigidRegistration result;
    std::vector<std::string> labels;      // the fiducials used, in the result's order
    std::optional<double> treAtTargetMm;  // expected TRE at the image plan's target
};

class ImageLogic : public QObject {
    Q_OBJECT
  public:
    explicit ImageLogic(LogSink log, QObject* parent = nullptr);
    ~ImageLogic() override;

    // ---- the volume ----------------------------------------------------------------------
    // A volume file or DICOM folder (devices/images/VolumeIo.h; `dicomSeries` as
    // VolumeReadOptions takes it). On a refusal nothing changed. A new volume drops the
    // fiducials, the image plan and the registration of the previous one.
    Status openVolume(const std::string& path, const std::string& dicomSeries = "");
    // The scenario's CT phantom (devices/phantom), made in memory: the volume, its fiducials
    // and its suggested plan; in simulation the phantom is what the simulated world holds
    // (simulatedPhantom()), so touching its fiducials touches their true places.
    Status openSamplePhantom(const Scenario& scenario, const PhantomOptions& options = {});
    void closeVolume();
    // The DICOM series a folder (or the folder of a .dcm file) holds, for the user to choose
    // from when there are several: their UIDs and one line each ("2: CT, Abdomen 1.0 mm, 240
    // files"). An empty list for a path that is neither a folder nor a .dcm file.
    struct DicomSeriesChoice {
        std::string uid;
        std::string text;
    };
    Result<std::vector<DicomSeriesChoice>> dicomSeriesIn(const std::string& path) const;
    bool haveVolume() const { return volume_ != nullptr; }
    std::shared_ptr<const Volume> volume() const { return volume_; }
    // One line: source, size, spacing, modality, orientation.
    std::string volumeDescription() const;
    // The design behind the sample phantom (nullopt for a volume read from a file).
    const std::optional<PhantomDesign>& simulatedPhantom() const { return phantom_; }

    // ---- the image plan ------------------------------------------------------------------
    std::optional<Vector3d> entryRas() const { return entry_; }
    std::optional<Vector3d> targetRas() const { return target_; }
    bool haveImagePlan() const { return entry_ && target_; }
    // Sets one point of the plan on the image (a pick or a drag on a slice view).
    void setImageEntry(const Vector3d& ras);
    void setImageTarget(const Vector3d& ras);
    // A Slicer markups plan (a Line entry -> target, or points labelled entry and target).
    Status loadImagePlan(const std::string& path);
    Status saveImagePlan(const std::string& path) const;
    // Whether the plan is on the image (see above).
    bool planOnImage() const { return planOnImage_; }
    // The station's plan from the image plan: nullopt without an image plan or registration.
    std::optional<Plan> stationPlan() const;
    // The station's plan changed elsewhere (tracker frame): with a registration the image plan
    // follows it; without one the plan is no longer on the image.
    void followStationPlan(const Plan& plan);

    // ---- fiducials -----------------------------------------------------------------------
    const std::vector<ImageFiducial>& fiducials() const { return fiducials_; }
    // Adds a fiducial at `ras` labelled F-n (n one more than the largest used); its index.
    int addFiducial(const Vector3d& ras);
    void moveFiducial(int index, const Vector3d& ras);  // the touch (a physical point) stays
    void removeFiducial(int index);
    void clearFiducials();
    // Replaces the list with a Slicer point list's defined points (labels kept).
    Status loadFiducials(const std::string& path);
    Status saveFiducials(const std::string& path) const;
    // Finds bright spherical markers in the volume (control/image/FiducialDetection.h) and adds
    // those farther than 3 mm from every listed fiducial; the number added (log says why
    // candidates were rejected).
    Result<int> detectFiducials();
    // The tracker point of a fiducial (touched); nullopt clears it.
    void setTrackerPoint(int index, const std::optional<Vector3d>& trackerMm,
                         const std::string& source);
    // Tracker points from a point list, paired by label or order (pairFiducialLists).
    Status loadTrackerFiducials(const std::string& path);
    // Where the simulated person touches fiducial `index`: the true place of the sample
    // phantom's fiducial nearest to it (tracker frame). nullopt when the volume is not the
    // sample phantom, or no phantom fiducial lies within 10 mm.
    std::optional<Vector3d> simulatedTouchPoint(int index) const;

    // ---- registration --------------------------------------------------------------------
    // Registers the fiducials that have tracker points (at least 3), with FRE, residuals,
    // warnings and the expected TRE at the image target: the proposal, to accept or discard.
    Result<RegistrationProposal> computeRegistration() const;
    // Computes and, when it succeeds, makes it the registration in force.
    Status registerFiducials();
    const std::optional<StationRegistration>& registration() const { return registration_; }
    void setRegistration(const StationRegistration& registration);
    void clearRegistration(const std::string& why);
    // ImageToTracker as an ITK transform file (.tfm, .txt) in Slicer's form.
    Status loadRegistration(const std::string& path);
    Status saveRegistration(const std::string& path) const;
    // The residual of each fiducial under the registration in force (nullopt: no tracker point).
    std::vector<std::optional<double>> residualsMm() const;
    // The last registration's FLE estimate and the expected TRE at the image target.
    std::optional<double> expectedTreAtTargetMm() const;

    // Another scenario (another world, another set-up): the sample phantom of the old one is
    // closed; a volume from a file stays, its registration and the plan's tie to it do not.
    void newWorld();

    // ---- the scene file (devices/files/SceneFile.h, "image") ------------------------------
    // What a scene file keeps of the module; nullopt when it holds nothing.
    std::optional<SceneImage> sceneImage() const;
    // A scene's image part, read (the volume) but not applied: refused naming the file when
    // the volume cannot be read, so that a scene is opened whole or not at all.
    struct PreparedScene {
        std::optional<Volume> volume;
        std::optional<PhantomDesign> phantom;
        SceneImage image;
    };
    Result<PreparedScene> prepareScene(const SceneImage& image, const Scenario& scenario) const;
    // Applies a prepared scene part; a restored registration is said to hold only while
    // nothing moved since it was made.
    void applyScene(PreparedScene prepared, const std::string& source);

    // After a run: where the needle's tip ended on the image as the station measured it
    // (through the registration) and, for the sample phantom in simulation, how far its true tip
    // is from the lesion centre through the phantom's true placement (ImagePlanFigures.h, as
    // `vrcm run --plan` reports them). "" without a volume, registration, image plan or reading.
    // `lastEvent`: the run's last step; `trueTipMm`: the true tip (with ground truth).
    std::string finalTipReport(const std::optional<StepEvent>& lastEvent,
                               const std::optional<Vector3d>& trueTipMm) const;

    // "" when a run may start as far as the image is concerned, else one sentence why not.
    std::string runProblem() const;

    // Points through the registration (nullopt without one).
    std::optional<Vector3d> toTracker(const Vector3d& ras) const;
    std::optional<Vector3d> toImage(const Vector3d& trackerMm) const;

  signals:
    void volumeChanged();
    void imagePlanChanged();
    void fiducialsChanged();
    void registrationChanged();

  private:
    LogSink log_;
    std::shared_ptr<const Volume> volume_;
    std::optional<PhantomDesign> phantom_;
    std::optional<Vector3d> entry_, target_;
    bool planOnImage_ = false;
    std::vector<ImageFiducial> fiducials_;
    std::optional<StationRegistration> registration_;
    std::optional<double> lastFleMm_;
    void say(LogLevel level, const std::string& text) const;
    void resetImageState();
    void setVolume(Volume v, std::optional<PhantomDesign> phantom);
};

}  // namespace vrcm
