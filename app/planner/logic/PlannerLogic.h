#pragma once
// The planner's logic, in the manner of 3D Slicer's module logic: everything the station does
// besides drawing, in classes that tests drive without a display (QtCore at most). One object
// per module of the module panel, plus the loaded scenario they share and the worker that runs
// the controller and the calibrations:
//   DevicesLogic      which tracker and robot, connecting them, their status
//   PlanningLogic     the plan, its reach, the search space, plan files
//   CalibrationLogic  pivot, spin and stage calibrations, their review, calibration files
//   RunLogic          starting, pausing, stopping a run, the insertion question, its progress
//   ResultsLogic      the session's runs, CSV and JSON export
// The main window lays the panels out; one small controller per panel binds it to its logic
// (app/planner/controllers). Every logic object reports through one log (logged()).
#include <QObject>
#include <QString>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/planner/logic/NeedleDrawing.h"
#include "app/planner/logic/PlannerLog.h"
#include "control/core/Error.h"
#include "control/workflow/RunTypes.h"
#include "devices/files/Scenario.h"
#include "devices/files/SceneFile.h"
#include "devices/slicer/SlicerInbound.h"

class QTimer;

namespace vrcm {

class RunController;
class DevicesLogic;
class PlanningLogic;
class CalibrationLogic;
class RunLogic;
class ResultsLogic;
class SessionReviewLogic;
class ImageLogic;
class SlicerLink;
class PlannerBrp;

// The Cartesian stage axes as the view draws them (directions only, beside the entry): the
// true ones (where the devices offer a ground truth), and those the controller would use
// (accepted or ideal).
struct StageAxesDrawing {
    Vector3d originMm = Vector3d::Zero();
    std::optional<Matrix3d> trueMatrix;
    std::optional<Matrix3d> calibratedMatrix;
};

class PlannerLogic : public QObject {
    Q_OBJECT
public:
    explicit PlannerLogic(QObject* parent = nullptr);
    ~PlannerLogic() override;

    RunController& jobs() const { return *jobs_; }
    DevicesLogic& devices() const { return *devices_; }
    PlanningLogic& planning() const { return *planning_; }
    CalibrationLogic& calibration() const { return *calibration_; }
    RunLogic& run() const { return *run_; }
    ResultsLogic& results() const { return *results_; }
    // File > Open session: a recorded run played back in the views (SessionReviewLogic.h).
    SessionReviewLogic& review() const { return *review_; }
    // The Image module: a volume, the plan on it, fiducials and the registration (ImageLogic.h).
    ImageLogic& image() const { return *image_; }

    // Opens a session log for review: refused while a run or calibration is under way;
    // BadInput or Io naming the file and line when it cannot be read (the open session, if
    // any, stays). Logged either way. A run or calibration that starts closes the review.
    Status openSession(const std::string& path);
    // Closes the session under review, if any, saying why in the log.
    void closeReview(const std::string& why);

    // Loads a scenario: its plan, its robot, the simulated devices rebuilt from it (when the
    // Devices URLs name the simulator), nothing calibrated. Refused while a job is under way.
    Status setScenario(const Scenario& scenario);
    // A built-in scenario by name or a scenario file (BadInput naming the field on error).
    Status openScenario(const std::string& nameOrPath);
    Status saveScenario(const std::string& path);
    const Scenario& scenario() const { return scenario_; }
    bool haveScenario() const { return haveScenario_; }
    // The Devices panel's description of the loaded scenario (rich text).
    std::string scenarioDescriptionHtml() const;

    // The whole scene (devices/files/SceneFile.h; File > Save scene / Open scene): the world,
    // plan, device URLs, accepted calibrations (or the ideal choice) and the workflow choice;
    // the camera is the view's to add.
    StationScene scene() const;
    // Applies a scene read from `source` (a file name, for the log): checked whole first (the
    // devices' URLs, the plan's reach, the workflow choice), then applied; refused while a job
    // is under way. On a refusal nothing changed. Simulated devices connect as with a scenario;
    // network devices wait for Connect. The ideal choice stands only where the devices offer
    // a ground truth (else the log says to choose it after connecting).
    Status applyScene(const StationScene& scene, const std::string& source);

    // A plan the Planning panel accepted: it becomes the scenario's plan.
    void setPlan(const Plan& plan);

    // The Slicer link (issue 12, "Outbound"): what the planner shows streamed to 3D Slicer as
    // `vrcm run --slicer-link` streams it (devices/slicer/SlicerLink.h): the plan's Entry and
    // Target whenever the plan changes, every run step (the needle at its inserted depth, phase,
    // steps, heuristic, the end status), runs starting, E-STOP. hostPort as --slicer-link takes
    // it, "[HOST:]PORT[/v1]". BadInput for a malformed one, Network when it cannot listen.
    Status startSlicerLink(const std::string& hostPort);
    void stopSlicerLink();
    bool slicerLinkRunning() const;
    int slicerLinkPort() const;  // 0 when not running

    // The link's inbound side (issue 12, "Inbound"; the rules in devices/slicer/SlicerInbound.h),
    // on whenever the link runs. Nothing that arrives is used without the operator: entry,
    // target and registration are kept here (GUI thread) and reported by slicerInboundChanged()
    // (updates within 100 ms coalesced) for the station to offer; `start` is passed on as
    // slicerStartRequested() (refused while a job is under way); `pause` and `stop` act at once
    // on the run (they can only make the robot do less), each logged.
    const SlicerInboundRecord& slicerInbound() const { return slicerRecord_; }
    // The plan what arrived makes (tracker frame), nullopt while entry or target is missing.
    std::optional<SlicerPlan> slicerPlan() const { return planFromSlicer(slicerRecord_); }
    // What arrived, one line each: entry, target, registration (source, time, validity), then
    // the plan it makes in the tracker frame and whether it is within reach.
    std::vector<std::string> slicerInboundLines() const;

    // The ProstateBRP robot endpoint (issue 12; app/planner/logic/PlannerBrp.h, docs/brp.md "In
    // the planner"): navigation software drives this station's robot with the BRP protocol.
    // hostPort "[HOST:]PORT" (127.0.0.1 when no host; port 0 picks a free one). A target sent
    // without ENT_ has its entry the present plan's depth back along its z axis. BadInput for a
    // malformed hostPort, Network when it cannot listen.
    Status startBrpEndpoint(const std::string& hostPort);
    void stopBrpEndpoint();
    int brpPort() const;  // 0 when not running

    // Touches fiducial `index` of the Image module with the calibrated needle (issue 14): on the
    // worker, digitisePoint (devices/session/PointDigitising.h) reads the tracker at the tip (the
    // accepted pivot calibration, or the true tip with the ideal calibration) and averages the
    // samples, refusing while the tool moves or is not seen; in simulation the simulated person
    // holds the tip on the sample phantom's true fiducial. Refused at once (Status) while a job
    // is under way, without devices or a tip calibration, or in simulation for a fiducial the
    // simulated world does not hold. touchFinished() tells the outcome; the log says it too.
    Status touchFiducial(int index);
    bool touching() const { return touching_ >= 0; }

    std::optional<NeedleDrawing> needle() const;
    StageAxesDrawing stageAxes() const;

    // The one log of the station (what the logic objects report goes here too).
    void log(LogLevel level, const std::string& text) { emit logged(level, QString::fromStdString(text)); }

signals:
    void logged(vrcm::LogLevel level, const QString& text);
    void scenarioChanged();
    void planChanged();
    void slicerInboundChanged();
    void slicerStartRequested();
    void slicerHaltRequested();
    void touchStarted(int index);
    void touchFinished(int index, bool ok, const QString& text);
    void sceneApplied();  // applyScene() changed the station (the panels show what it set)  //
                          // pause or stop came (after acting on it): drop any start question

  private:
    Scenario scenario_;
    bool haveScenario_ = false;
    std::unique_ptr<RunController> jobs_;
    std::unique_ptr<ResultsLogic> results_;
    std::unique_ptr<SessionReviewLogic> review_;
    std::unique_ptr<ImageLogic> image_;
    std::unique_ptr<PlanningLogic> planning_;
    std::unique_ptr<DevicesLogic> devices_;
    std::unique_ptr<CalibrationLogic> calibration_;
    std::unique_ptr<RunLogic> run_;
    std::unique_ptr<SlicerLink> slicer_;
    std::unique_ptr<PlannerBrp> brp_;
    QTimer* idleNeedleTimer_ = nullptr;
    int touching_ = -1;  // the fiducial being touched
    void publishPlanToSlicer();
    // Between runs (5 Hz while the Slicer link or the BRP endpoint is on): the needle as the
    // view draws it, to Slicer and as the BRP CURRENT_POSITION (a run's steps stream it during
    // runs); a tool the tracker reports not OK goes to Slicer as that status (header v2).
    void publishIdleNeedle();
    void updateIdleNeedleTimer();
    void onSlicerInbound(const SlicerInboundEvent& e);
    SlicerInboundRecord slicerRecord_;
    std::uint64_t slicerGeneration_ = 0;  // events of an older link are ignored
    bool slicerReportPending_ = false;
};

}  // namespace vrcm

Q_DECLARE_METATYPE(vrcm::LogLevel)
