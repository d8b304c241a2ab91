#pragma once
// The session log: one run as JSON Lines, one event a line, each line flushed as it is written
// (a crash or power loss loses at most the line being written). Schema "vrcm-session-log",
// version MAJOR.MINOR (docs/session-log.md is the specification; keep it and this file in step).
//
//   writing   SessionRecorder is a SessionObserver (devices/session/SessionObserver.h): give it
//             to the station (StationSetup::observers) and it records what the station and the
//             session report, for the planner and `vrcm run --record` alike. It writes to
//             PATH.recording and renames that to PATH on commit(); abandon() removes it; a
//             crash leaves PATH.recording, which every reader reads. PATH ending in ".gz" is
//             written gzip-compressed, flushed per event all the same.
//   reading   readSessionLog(PATH) parses a log into typed records (plain .jsonl or gzip). A
//             newer major version is refused with a message saying so; within a major version
//             unknown event types and unknown fields are kept aside or ignored, so events added
//             by later minor versions (the controller limits of issue 10, the supervisor of
//             issue 11) never break an older reader. A last line that does not parse (the line
//             a crash cut) is dropped and reported as truncated; a bad line before it is a
//             BadInput naming the line.
// Frames and units: every pose in the tracker frame, mm and degrees, device time in seconds.
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "control/core/Error.h"
#include "control/workflow/RunTypes.h"
#include "control/workflow/Workflow.h"
#include "devices/files/Scenario.h"
#include "devices/session/SessionObserver.h"

namespace vrcm {

constexpr const char* kSessionLogSchema = "vrcm-session-log";
constexpr int kSessionLogMajor = 1;
constexpr int kSessionLogMinor = 1;

// A registration the plan was made through (image to tracker), when there is one.
struct SessionRegistration {
    Pose imageToTracker = Pose::Identity();
    double freMm = 0.0;
    int fiducials = 0;
    std::optional<double> expectedTreMm;  // at the target
    std::string source;                   // e.g. the markups or transform file
};

// What the recorder knows beyond what the station reports.
struct SessionLogContext {
    std::string program;   // "vrcm run", "vrcm-planner"
    std::string version;   // the program's version
    // The scenario the run is planned on (a simulated world is built from it): with it a log
    // of a simulated run can be re-run with other settings (`vrcm replay --what-if`).
    std::optional<Scenario> scenario;
    std::optional<SessionRegistration> registration;
};

class SessionRecorder : public SessionObserver {
public:
    // Creates PATH.recording (replacing one left behind) and writes the header and scenario.
    // Io naming the path when it cannot be created.
    static Result<std::unique_ptr<SessionRecorder>> open(const std::string& path, const SessionLogContext& context);
    // Without commit() or abandon(): closed, PATH.recording kept (as after a crash).
    ~SessionRecorder() override;
    SessionRecorder(const SessionRecorder&) = delete;
    SessionRecorder& operator=(const SessionRecorder&) = delete;

    // Closes the log and renames it to PATH. The first write error, if any, instead.
    Status commit();
    // Closes and removes the log (a run that never started: bad input, unreachable devices).
    void abandon();

    const std::string& path() const { return path_; }
    std::string recordingPath() const { return path_ + ".recording"; }
    // Events and bytes written so far (bytes as stored: compressed for ".gz").
    long long events() const;
    long long bytes() const;
    // Ok, or the first write error (disk full...): the recording stops there, the run goes on.
    Status status() const;

    void onDevices(const SessionDevices& d) override;
    void onPlan(const Plan& plan) override;
    void onCalibration(const CalibrationReport& report) override;
    void onParameters(const RunParameters& used, const RunParameters& requested) override;
    void onStart(const SessionStart& s) override;
    void onSample(const TrackerSample& s, SampleUse use) override;
    void onReading(const TrackerReading& r, double timeS) override;
    void onMotion(const SessionMotion& m) override;
    void onDecision(const SessionDecision& d) override;
    void onStep(const StepEvent& e, const JointValues* trueJoints) override;
    void onOperator(OperatorAction a, const std::string& detail, double timeS) override;
    void onEvent(const std::string& type, const std::string& fieldsJson, double timeS) override;
    void onResult(const RunResult& r) override;

private:
    struct Writer;
    SessionRecorder(std::string path, std::unique_ptr<Writer> writer, SessionLogContext context);
    // Adds "type" and "seq" to the object text `fields` (without braces) and writes the line.
    void write(const std::string& type, const std::string& fields);

    std::string path_;
    SessionLogContext context_;
    mutable std::mutex mutex_;
    std::unique_ptr<Writer> writer_;
    long long seq_ = 0;
    Status status_;
    double startS_ = 0.0;  // device time at the session's start
};

// ---- reading ----------------------------------------------------------------------------

struct LoggedCalibration {
    std::string source;          // "simulate", "ideal", a file path, "given"
    bool ok = true;
    std::string reason;          // the refusal when !ok
    ToolCalibration tool;
    StageCalibration stage;
    std::string createdUtc;      // when the calibrations were made
    std::string method;
    std::string devices;
    std::optional<double> pivotRmsErrorMm;
    std::optional<double> spinErrorDeg;
    std::optional<double> stageResidualRmsMm;
    double simTimeS = 0.0;
};

struct LoggedSample {
    int event = 0;
    TrackerSample sample;
    SampleUse use = SampleUse::Used;
};
struct LoggedReading {
    int event = 0;
    double timeS = 0.0;
    TrackerReading reading;
};
struct LoggedMotion {
    int event = 0;
    SessionMotion motion;
};
struct LoggedDecision {
    int event = 0;
    int number = 0;
    double timeS = 0.0;
    std::string phase;
    WorkflowRequest request;
    double heuristicValue = 0.0;  // NaN when none
    double computeMs = 0.0;
};
struct LoggedStep {
    int event = 0;
    StepEvent step;
    bool haveJoints = false;
    JointValues trueJoints;
};
struct LoggedOperator {
    int event = 0;
    double timeS = 0.0;
    OperatorAction action = OperatorAction::Stop;
    std::string detail;
};
// An event of a type this reader does not know (a later minor version's): kept as it was.
struct LoggedOther {
    int event = 0;
    std::string type;
    std::string json;  // the whole line
};

struct SessionLog {
    std::string path;
    int major = 0, minor = 0;
    std::string createdUtc, program, version;
    std::optional<Scenario> scenario;
    std::string scenarioName;
    std::optional<SessionDevices> devices;
    std::optional<Plan> plan;
    std::optional<SessionRegistration> registration;
    std::optional<RunParameters> params;  // as the run used them
    // As the run was asked for them: `params` with the recorded "requested" values (1.1; the
    // resolved ones), the parameters a re-run on other devices or calibrations starts from.
    std::optional<RunParameters> requestedParams;
    std::vector<std::string> unknownParameters;  // recorded keys today's controller lacks
    std::optional<LoggedCalibration> calibration;
    std::optional<SessionStart> start;
    std::vector<LoggedSample> samples;
    std::vector<LoggedReading> readings;
    std::vector<LoggedMotion> motions;
    std::vector<LoggedDecision> decisions;
    std::vector<LoggedStep> steps;
    std::vector<LoggedOperator> operators;
    std::vector<LoggedOther> others;
    std::optional<RunResult> result;

    // Every event in log order: its type and its index in the vector of that type.
    enum class Kind { Header, Scenario, Devices, Plan, Parameters, Calibration, Start, Sample, Reading,
                      Motion, Decision, Step, Operator, Result, Other };
    struct Entry {
        Kind kind;
        int index;  // into the vector of its kind (0 for the single ones)
    };
    std::vector<Entry> order;  // order[k] is the event with seq k

    int lines = 0;             // lines read (the truncated one included)
    bool truncated = false;    // the last line did not parse and was dropped
    std::string truncation;    // what was wrong with it
};

// BadInput naming the file and line for content (not a session log, a newer major version,
// a malformed line before the last, an event out of sequence); Io when it cannot be read.
Result<SessionLog> readSessionLog(const std::string& path);
// The same from text already read (plain JSON Lines); `origin` names it in messages.
Result<SessionLog> parseSessionLog(const std::string& text, const std::string& origin);

// A request as the log writes it ("decision" and "motion" events): one JSON object.
std::string requestJson(const WorkflowRequest& q);

// The run's contract metrics as `vrcm run --json` prints them (the log's result event and the
// CLI share this one form).
std::string runResultJson(const RunResult& r);

}  // namespace vrcm
