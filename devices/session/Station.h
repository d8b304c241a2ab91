#pragma once
// The station builder: ONE way to assemble a run, used by the planner, `vrcm run` (in process
// and against vrcm-sim-server), the study engines (devices/studies/Study.h) and the tests.
// It takes a device set (devices/DeviceSet.h, made by devices/DeviceFactory.h: a tracker, a
// robot and whatever else they offer) and a calibration source, and returns the run session
// with the calibration report:
//
//   DeviceContext ctx;  ctx.scenario = scenario;  ctx.seed = seed;
//   std::unique_ptr<DeviceSet> devices = makeDevices(trackerUrl, robotUrl, ctx).value();
//   StationSetup setup = StationSetup::forScenario(scenario, params);
//   setup.calibration = CalibrationSource::fromText("simulate");   // or "ideal", or a file
//   setup.seed = seed;
//   Result<PreparedRun> run = prepareRun(*devices, setup);
//   if (!run) return report(run.error());          // bad input, unreachable devices, ...
//   RunResult r = run->run(onEvent);               // calibration-failed if it was refused
//
// prepareRun, in order: validates the parameters; connects the robot (learning what the
// devices offer); refuses devices without ground truth when setup.requireTruth; checks a
// simulator against setup.requireScenario and gives it a fresh world with setup.seed when
// setup.resetSimulator; enables the robot; calibrates from the source; connects the tracker
// (after calibrations a simulator ran in its own world, so a streamed tracker starts with
// samples taken after them); builds the RunSession on the devices' truth and clock (when they
// offer them). Devices already connected (the planner's) stay as they are.
//
// Calibration sources:
//   simulate  pivot, spin and stage calibrations by the simulator: vrcm-sim-server runs them in
//             its world (SimulatorControl::calibrateInWorld); the in-process simulator lends
//             its simulated person (DeviceSet::handHeld()) and the station runs them through
//             its tracker and robot (devices/session/CalibrationProcedures.h)
//   ideal     the true tool transform and stage matrix (needs DeviceSet::truth())
//   file      a calibration file (devices/files/CalibrationFile.h), tool and stage both
//   given     calibrations the caller holds (the planner's accepted ones)
// A calibration that refuses its data is not an error: the report's status is Refused, no
// session is built, and run() returns the calibration-failed result (with ground-truth
// metrics of the untouched needle when the devices offer truth). That result is built here
// and nowhere else.
//
// Observers (setup.observers, devices/session/SessionObserver.h; the session-log recorder of
// devices/session/SessionLog.h is one): prepareRun tells them the devices, the plan and
// parameters and the calibration report, and hands them to the session, which tells them the
// rest; a run refused at calibration tells them its result from run().
//
// Threads: everything here runs on the controlling thread (the CLI's, the planner's worker);
// PreparedRun::requestStop()/emergencyStop() may be called from any thread once prepared.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "control/core/Error.h"
#include "control/workflow/RunTypes.h"
#include "devices/DeviceSet.h"
#include "devices/files/CalibrationFile.h"
#include "devices/files/Scenario.h"
#include "devices/session/CalibrationProcedures.h"
#include "devices/session/RunSession.h"
#include "devices/session/SessionObserver.h"
#include "devices/sim/FaultInjection.h"

namespace vrcm {

struct CalibrationSource {
    enum class Kind { Simulate, Ideal, File, Given };
    Kind kind = Kind::Simulate;
    std::string path;      // File
    CalibrationSet given;  // Given
    CalibrationProvenance provenance;  // Given: when, how and how well, as far as the caller knows

    static CalibrationSource simulate() { return {}; }
    static CalibrationSource ideal();
    static CalibrationSource file(std::string path);
    static CalibrationSource givenSet(const CalibrationSet& calibration);
    // As `vrcm run --calibration` takes it: "simulate", "ideal", or else a file path.
    static CalibrationSource fromText(const std::string& text);
    // "simulate", "ideal", the file's path, "given".
    std::string name() const;
};

struct CalibrationReport {
    CalibrationSource source;
    Status status;                 // Refused: a calibration refused its data (reason)
    CalibrationSet calibration;    // meaningful when ok()
    double simTimeS = 0.0;         // simulate: the simulated time the calibrations took
    // simulate through our devices: the pivot, spin and stage results (their reports).
    std::optional<CalibrationRun> procedures;
    // file: what the file held, provenance included.
    std::optional<CalibrationFile> file;
    // simulate: what the calibrations measured of their own precision, from the procedures
    // run here or from a simulator that calibrates in its world (precisionOf below).
    std::optional<CalibrationPrecision> precision;
    bool ok() const { return status.ok(); }
    // The residual checks' warnings (simulate through our devices; none otherwise): residuals
    // far above the tracker's jitter, the sign of a static field distortion.
    std::vector<std::string> warnings() const {
        return procedures ? procedures->warnings() : std::vector<std::string>{};
    }
};

// The calibrations of a source, on their own (prepareRun calls it). What it needs is
// connected on the way: the robot for ideal (truth) and simulate, the robot enabled and the
// tracker connected for simulate through our devices. `tracker` / `robot`: what to record
// and drive through instead of the set's own (wrappers around them); null: the set's.
// Errors: BadInput (ideal without truth, simulate without a simulator, a bad file), Io (an
// unreadable file), Network/Fault (devices unreachable or failing).
Result<CalibrationReport> calibrate(DeviceSet& devices, const CalibrationSource& source,
                                    const CalibrationOptions& options = {}, Tracker* tracker = nullptr,
                                    Robot* robot = nullptr);

struct StationSetup {
    Plan plan;
    // The frame the plan's coordinates are true in (docs/scenario-format.md, plan.frame):
    // Tracker, the metrics measure against the world points the tracker reads as the plan
    // (GroundTruth::worldPointReadAs; a truth that does not know them is refused, BadInput).
    PlanFrame planFrame = PlanFrame::World;
    RunParameters params;
    CalibrationSource calibration;
    CalibrationOptions calibrationOptions;
    std::string scenarioName;          // reported in the result
    // When set, a simulator must serve exactly this scenario (its SimulatorInfo::scenarioHash
    // is scenarioHash(scenarioToJson(*requireScenario))): metrics come from the world asked for.
    const Scenario* requireScenario = nullptr;
    // Refuse devices that offer no ground truth (`vrcm run` reports metrics from it).
    bool requireTruth = false;
    // A fresh simulated world before the run (the scenario's start) with this seed (the
    // scenario's own when absent); false keeps the world as it is. No effect without a simulator.
    bool resetSimulator = true;
    std::optional<unsigned long long> seed;
    // What the session drives instead of the set's own devices: wrappers around them (the
    // planner's monitors, its insertion gate). Null: the set's tracker and robot.
    Tracker* tracker = nullptr;
    Robot* robot = nullptr;
    // Told what the run does (not owned; must outlive the prepared run).
    std::vector<SessionObserver*> observers;
    // Injected faults (devices/sim/FaultInjection.h; a scenario's `faults`): the session drives
    // through them, around `tracker` / `robot` (or the set's own), the first nearest the
    // device. They pass everything through during the calibrations and count the run's motions
    // from its start; an estop fault presses the session's E-STOP.
    std::vector<FaultSpec> faults;

    // The plan (and its frame), name and faults of a scenario, with these parameters.
    static StationSetup forScenario(const Scenario& scenario, const RunParameters& params);
};

class PreparedRun {
public:
    const CalibrationReport& calibration() const { return calibration_; }
    // The session; null when the calibration was refused.
    RunSession* session() const { return session_.get(); }
    // Steps the session to its end, calling onEvent after each step; without a session, the
    // calibration-failed result at once.
    RunResult run(const std::function<void(const StepEvent&)>& onEvent = {});
    // Any thread; no-ops without a session.
    void requestStop();
    void emergencyStop();
    // The injected faults (setup.faults, in order): whether and when each began.
    std::vector<const FaultInjector*> faults() const;

  private:
    friend Result<PreparedRun> prepareRun(DeviceSet&, const StationSetup&);
    struct Faults {  // the injectors and the device wrappers the session drives through
        std::vector<std::unique_ptr<FaultInjector>> injectors;
        std::vector<std::unique_ptr<FaultyTracker>> trackers;
        std::vector<std::unique_ptr<FaultyRobot>> robots;
    };
    std::unique_ptr<Faults> faults_;
    CalibrationReport calibration_;
    std::unique_ptr<RunSession> session_;
    RunResult refused_;
    std::vector<SessionObserver*> observers_;
};

Result<PreparedRun> prepareRun(DeviceSet& devices, const StationSetup& setup);

// The parameters a run uses: `requested` with every value that asks to be taken from the
// devices or the calibrations (a negative sentinel, RunTypes.h) resolved from the run's
// calibration report and the tracker's model (nullptr: none known; DeviceSet::trackerModel()).
// prepareRun uses it and tells the observers both (the session log records what was used), so a
// hand-made assembly that wants the station's run calls it too. Today:
//   sensing.jitterCorrelationS < 0   the model's jitter_correlation_s, else 0
//   toolTipUncertaintyMm < 0         the pivot fit's tip standard error (0: ideal or a file)
//   trackerStaticErrorMm < 0         the model's field at the tip, else 0 (docs/controller.md)
//   trackerStaticLengthMm < 0        the model's field correlation length, else 0
//   sensing.floorMm < 0              the pivot's tip standard error (+ the model's static field)
//   sensing.floorDeg < 0             the spin's axis error (+ the model's static field), else 0
//   sensing.moveErrorFraction < 0    the stage calibration's estimate of a translation's error
//                                    (StageAxisCalibrationResult::moveErrorFraction), else 0.05
//   moveErrorBound < 0               its bound (StageAxisCalibrationResult::moveErrorBound),
//                                    else 0.05
// The precision simulated calibrations measured: the procedures' own fits; for a report, its
// own (a simulator that calibrates in its world sends it), else its procedures'.
CalibrationPrecision precisionOf(const CalibrationRun& run);
std::optional<CalibrationPrecision> precisionOf(const CalibrationReport& report);

RunParameters resolveRunParameters(const RunParameters& requested,
                                   const CalibrationReport& calibration,
                                   const TrackerSpec* trackerModel);

// prepareRun and run(), for one-shot callers (the CLI, the study engines).
struct StationRun {
    RunResult result;
    CalibrationReport calibration;
    // The injected faults (setup.faults, in order) as they went.
    struct Fault {
        FaultSpec spec;
        bool begun = false;
        int motionsAfterOnset = 0;  // motions sent from the onset to the run's end
    };
    std::vector<Fault> faults;
};
Result<StationRun> runStation(DeviceSet& devices, const StationSetup& setup,
                              const std::function<void(const StepEvent&)>& onEvent = {});

}  // namespace vrcm
