#include "devices/session/RunSession.h"

#include "control/sensing/PoseAverage.h"
#include "control/workflow/WorkflowPhases.h"
#include "devices/Clock.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace vrcm {

ControllerKnowledge knowledgeFrom(const ToolCalibration& tool, const StageCalibration& stage) {
    ControllerKnowledge k;
    k.tipInSensorMm = tool.tipInSensorMm;
    k.baseInSensorMm = tool.baseInSensorMm;
    k.stageMatrix = stage.matrix;
    return k;
}

double angleErrorDeg(const Vector3d& axis, const Plan& plan) {
    return angleBetweenDeg(axis, plan.targetMm - plan.entryMm);
}

double predictedTargetDisplacementMm(const Vector3d& axis, const Plan& plan) {
    const double D = (plan.targetMm - plan.entryMm).norm();
    return (plan.entryMm + D * axis.normalized() - plan.targetMm).norm();
}

namespace {

enum StopKind : int { kNoStop = 0, kUserStop = 1, kEmergency = 2 };


}  // namespace

struct RunSession::Impl {
    Tracker& tracker;
    Robot& robot;
    Plan plan;
    Plan truthPlan;  // the plan in the undistorted world: what the metrics measure against
    ToolCalibration tool;  // the controller's, for the point of the skin the tip rests on
    RunParameters params;
    const GroundTruth* truth;
    const Clock* clock;
    std::unique_ptr<Workflow> workflow;
    std::unique_ptr<SafetySupervisor> safety;
    SafetyReading safetyReading;  // the last reading with its samples, for the supervisor
    RunResult result;
    StepEvent last;
    std::atomic<int> stop{kNoStop};
    bool started = false;
    bool finished = false;
    bool snapped = false;
    WorkflowRequest request;
    double t0 = 0.0;
    // Without a device Clock the time base is this machine's monotonic clock, from here.
    const double monoStart = monotonicNowS();
    // The tracker's clock offset onto that base: the least (arrival - acquisition) seen, an
    // upper bound that tightens to offset + the least transport delay (issue 12, defect 5).
    double trackerOffsetS = std::numeric_limits<double>::infinity();
    // Samples acquired before the last motion completed show the pose from before it (tracker
    // latency); they are skipped.
    double freshAfter = -std::numeric_limits<double>::infinity();
    double computeS = 0.0;
    int samples = 0;
    int index = 0;
    int decisions = 0;
    bool resultSent = false;
    std::vector<SessionObserver*> observers;
    SessionStart start;

    Impl(Tracker& t, Robot& r, const Plan& p, const RunParameters& prm, const GroundTruth* g,
         const Clock* c)
        : tracker(t), robot(r), plan(p), truthPlan(p), params(prm), truth(g), clock(c) {}

    // One time base: the devices' Clock (the simulator's) when they share one, else this
    // machine's monotonic clock. Safe from any thread.
    double now() const { return clock ? clock->nowS() : monotonicNowS() - monoStart; }

    // A sample's acquisition on the time base: as stamped with a Clock; else the tracker's
    // own stamp moved by the estimated offset (arrival stamped by the link, or now).
    double acquiredOnBase(const TrackerSample& s) {
        if (clock) return s.acquiredAtS;
        const double arrived = std::isfinite(s.receivedAtS) ? s.receivedAtS - monoStart : now();
        trackerOffsetS = std::min(trackerOffsetS, arrived - s.acquiredAtS);
        return s.acquiredAtS + trackerOffsetS;
    }

    WorkflowRequest timedStep(const WorkflowOutcome& o) {
        const auto a = std::chrono::steady_clock::now();
        WorkflowRequest q = workflow->step(o);
        const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
        computeS += dt;
        measureInitial();
        if (!snapped && workflow->progress().alignmentEnded) snapEntry();
        if (!observers.empty()) {
            SessionDecision d;
            d.number = decisions;
            d.timeS = now();
            d.request = q;
            d.progress = workflow->progress();
            d.computeMs = dt * 1e3;
            for (SessionObserver* ob : observers) ob->onDecision(d);
        }
        ++decisions;
        return q;
    }

    void sample(const TrackerSample& s, SampleUse use) {
        for (SessionObserver* ob : observers) ob->onSample(s, use);
    }

    void snapEntry() {
        snapped = true;
        if (truth) {
            result.finalEntryErrorMm = (truth->tipInTracker() - truthPlan.entryMm).norm();
        } else if (const WorkflowProgress g = workflow->progress(); g.haveMeasurement) {
            result.finalEntryErrorMm = (g.measuredTipMm - plan.entryMm).norm();
        }
    }

    // Without ground truth the figures are the controller's own view: the first reading for
    // the initial ones, the last for the final ones (the tip carried along the needle by the
    // commanded depth: the sensor rides on the holder).
    bool measuredInitial = false;
    void measureInitial() {
        if (truth || measuredInitial) return;
        const WorkflowProgress g = workflow->progress();
        if (!g.haveMeasurement) return;
        measuredInitial = true;
        result.initialAngleErrorDeg = angleErrorDeg(g.measuredDirection, plan);
        result.initialTargetDisplacementMm =
            predictedTargetDisplacementMm(g.measuredDirection, plan);
    }

    TrackerReading read(const WorkflowRequest& q) {
        TrackerReading r;
        // Correlated jitter: the standard errors (and so the early stop) use the effective
        // sample size (control/sensing/PoseAverage.h); a negative correlation time (the
        // parameter's "from the tracker model", resolved by the station) counts as none.
        SampleCorrelation corr;
        corr.correlationTimeS = std::max(0.0, params.sensing.jitterCorrelationS);
        corr.estimate = params.sensing.estimateCorrelation != 0;
        PoseAverage avg(corr);
        safetyReading = SafetyReading{};
        double lastOk = now();
        while (avg.count() < q.samples) {
            if (stop.load() != kNoStop) break;
            const double asked = now();
            const double remaining = q.timeoutS - (asked - lastOk);
            if (remaining <= 0.0) break;
            std::optional<TrackerSample> s = tracker.nextSample(remaining);
            if (!s) break;
            ++samples;
            const double acquired = acquiredOnBase(*s);
            if (s->status != ToolStatus::Ok) {
                sample(*s, SampleUse::NotOk);
                continue;
            }
            // Stale: acquired before the last motion ended, or (on a shared clock) after the
            // clock's present, which no sample of this world can be: one queued before a
            // simulator's reset started a new world (and its clock) at zero. A streamed tracker
            // connected before the reset (the planner's) holds a backlog of them.
            if (acquired <= freshAfter || (clock && acquired > asked && acquired > now() + 1e-9)) {
                sample(*s, SampleUse::Stale);
                continue;
            }
            if (!s->sensorToTracker.matrix().allFinite()) {
                ++safetyReading.nonFinite;
                sample(*s, SampleUse::NonFinite);
                continue;
            }
            sample(*s, SampleUse::Used);
            safetyReading.samples.push_back(s->sensorToTracker);
            avg.add(s->sensorToTracker, s->acquiredAtS);
            lastOk = now();
            if (avg.count() >= std::max(2, q.minSamples) && avg.positionStdErrMm() <= q.targetStdErrMm &&
                avg.rotationStdErrDeg() <= q.targetStdErrDeg)
                break;
        }
        // Partial averages are not used: a reading that could not collect its samples within
        // the timeout means the tool is not reliably visible.
        if (avg.count() == 0 || (avg.count() < q.samples && !(avg.count() >= std::max(2, q.minSamples) &&
                                                  avg.positionStdErrMm() <= q.targetStdErrMm &&
                                                  avg.rotationStdErrDeg() <= q.targetStdErrDeg))) {
            r.ok = false;
            return r;
        }
        r.ok = true;
        r.sensorToTracker = avg.mean();
        r.samplesUsed = avg.count();
        r.positionStdErrMm = avg.positionStdErrMm();
        r.rotationStdErrDeg = avg.rotationStdErrDeg();
        safetyReading.reading = r;
        return r;
    }

    // The supervisor halted the run: nothing moves any more.
    void halt(const std::string& action) {
        robot.stop();
        finish(safety->status(), false, safety->message());
        last = makeEvent(action);
        published(last);
    }

    WorkflowOutcome execute(const WorkflowRequest& q) {
        MotionResult m;
        const double sentAt = now();
        switch (q.kind) {
            case RequestKind::ReadTracker: {
                const TrackerReading r = read(q);
                const int k = static_cast<int>(q.purpose);
                result.time.readingS[k] += now() - sentAt;
                ++result.time.readings[k];
                result.time.samples[k] += r.ok ? r.samplesUsed : 0;
                for (SessionObserver* ob : observers) ob->onReading(r, now());
                return WorkflowOutcome::of(r);
            }
            case RequestKind::MoveStage: m = robot.moveStage(q.dqMm); break;
            case RequestKind::Rotate: m = robot.rotate(q.dAlphaDeg, q.dBetaDeg); break;
            case RequestKind::Insert: m = robot.insert(q.dDepthMm); break;
            case RequestKind::Finished: return WorkflowOutcome::start();
        }
        // Samples acquired before the motion ended show the pose from before it. With a shared
        // Clock the robot's completion stamp says when; without, the reply's arrival (now), on
        // the same base as the samples: the robot's clock never meets the tracker's.
        if (m.ok()) freshAfter = clock ? m.completedAtS : now();
        const double took = now() - sentAt;
        if (q.kind == RequestKind::Rotate) result.time.rotationS += took;
        if (q.kind == RequestKind::MoveStage) result.time.translationS += took;
        if (q.kind == RequestKind::Insert) result.time.insertionS += took;
        if (!observers.empty()) {
            SessionMotion sm;
            sm.command = q;
            sm.sentAtS = sentAt;
            sm.result = m;
            for (SessionObserver* ob : observers) ob->onMotion(sm);
        }
        return WorkflowOutcome::of(m.outcome, m.reason, m.started);
    }

    // After each step: the step's event, and the result once the run is over.
    void published(const StepEvent& e) {
        if (observers.empty()) return;
        JointValues j;
        if (truth) j = truth->joints();
        for (SessionObserver* ob : observers) ob->onStep(e, truth ? &j : nullptr);
        if (finished && !resultSent) {
            resultSent = true;
            for (SessionObserver* ob : observers) ob->onResult(result);
        }
    }

    void fillTruth(StepEvent& e) const {
        if (!truth) return;
        e.haveTruth = true;
        e.trueTipMm = truth->tipInTracker();
        e.trueDirection = truth->axisInTracker();
        e.trueAngleErrorDeg = angleErrorDeg(e.trueDirection, truthPlan);
        e.trueTipToEntryMm = (e.trueTipMm - truthPlan.entryMm).norm();
    }

    StepEvent makeEvent(const std::string& action) {
        const WorkflowProgress g = workflow->progress();
        StepEvent e;
        e.index = index++;
        e.phase = g.phase;
        e.action = action;
        e.steps = g.steps;
        e.steps.samples = samples;
        e.heuristic = g.heuristic;
        e.heuristicValue = g.heuristicValue;
        e.haveMeasurement = g.haveMeasurement;
        e.measuredTipMm = g.measuredTipMm;
        e.measuredDirection = g.measuredDirection;
        e.alphaCommandedDeg = g.alphaCommandedDeg;
        e.betaCommandedDeg = g.betaCommandedDeg;
        e.depthCommandedMm = g.depthCommandedMm;
        e.simTimeS = now() - t0;
        e.computeTimeMs = computeS * 1e3;
        fillTruth(e);
        e.finished = finished;
        e.status = finished ? result.status : RunStatus::Running;
        e.message = finished ? result.message : std::string();
        return e;
    }

    void finish(RunStatus s, bool converged, const std::string& why) {
        finished = true;
        const int k = stop.load();
        if (k == kEmergency) {
            s = RunStatus::Estop;
        } else if (k == kUserStop) {
            s = RunStatus::Stopped;
        }
        result.status = s;
        result.converged = converged;
        result.message = why;
        if (s == RunStatus::TrackerLost) {
            // The link's own account of why nothing came (a refused message, a lost connection).
            if (const Status p = tracker.lastProblem(); !p)
                result.message += "; the tracker link: " + p.message();
        }
        if (!snapped) snapEntry();
        const WorkflowProgress g = workflow->progress();
        result.steps = g.steps;
        result.steps.samples = samples;
        result.maxEstimatedExcursionMm = g.maxEstimatedExcursionMm;
        result.simTimeS = now() - t0;
        result.time.otherS =
            result.simTimeS - result.time.readingTotalS() - result.time.motionTotalS();
        result.computeTimeMs = computeS * 1e3;
        if (truth) {
            result.finalAngleErrorDeg = angleErrorDeg(truth->axisInTracker(), truthPlan);
            result.finalTargetDisplacementMm = (truth->tipInTracker() - truthPlan.targetMm).norm();
        } else if (g.haveMeasurement) {
            const Vector3d u = g.measuredDirection.normalized();
            result.finalAngleErrorDeg = angleErrorDeg(u, plan);
            result.finalTargetDisplacementMm =
                (g.measuredTipMm + g.depthCommandedMm * u - plan.targetMm).norm();
        }
    }
};

RunSession::RunSession(Tracker& tracker, Robot& robot, const Plan& plan, const ToolCalibration& tool,
                       const StageCalibration& stage, const RunParameters& params,
                       const GroundTruth* truth, const Clock* clock, std::string scenarioName,
                       std::optional<Plan> truthPlan, std::optional<SafetyModel> safety)
    : d_(std::make_unique<Impl>(tracker, robot, plan, params, truth, clock)) {
    if (truthPlan) d_->truthPlan = *truthPlan;
    d_->tool = tool;
    d_->safety = std::make_unique<SafetySupervisor>(
        safety ? *safety : safetyModelFor(plan, knowledgeFrom(tool, stage), params));
    d_->workflow = makeWorkflow(plan, knowledgeFrom(tool, stage), params);  // Failure: BadInput
    RunResult& r = d_->result;
    r.scenario = std::move(scenarioName);
    r.workflow = params.workflow;
    r.strategy = params.strategy;
    r.heuristic = params.heuristic;
    r.status = RunStatus::Running;
    r.haveTruth = truth != nullptr;
    r.excursionBoundMm = params.excursionBoundMm;
    for (const WorkflowPhase& ph : workflowPhases(params.workflow, params, 0.0))
        if (ph.kind == WorkflowPhase::Kind::Align && !ph.freeSpace) r.haveVirtualRcm = true;
    if (truth) {
        const Vector3d u0 = truth->axisInTracker();
        r.initialAngleErrorDeg = angleErrorDeg(u0, d_->truthPlan);
        r.initialTargetDisplacementMm = predictedTargetDisplacementMm(u0, d_->truthPlan);
        SessionStart& s = d_->start;
        s.haveTruth = true;
        s.initialAngleErrorDeg = r.initialAngleErrorDeg;
        s.initialTargetDisplacementMm = r.initialTargetDisplacementMm;
        s.tipMm = truth->tipInTracker();
        s.direction = u0;
        s.joints = truth->joints();
    }
    d_->t0 = d_->now();
    d_->start.timeS = d_->t0;
    d_->last = d_->makeEvent("start");
    d_->index = 0;
}

RunSession::~RunSession() = default;

bool RunSession::finished() const { return d_->finished; }
const RunParameters& RunSession::parameters() const { return d_->params; }
const SafetySupervisor& RunSession::safety() const { return *d_->safety; }
RunResult RunSession::result() const {
    RunResult r = d_->result;
    if (!d_->finished) {
        const WorkflowProgress g = d_->workflow->progress();
        r.steps = g.steps;
        r.steps.samples = d_->samples;
        r.maxEstimatedExcursionMm = g.maxEstimatedExcursionMm;
        r.simTimeS = d_->now() - d_->t0;
        r.time.otherS = r.simTimeS - r.time.readingTotalS() - r.time.motionTotalS();
        r.computeTimeMs = d_->computeS * 1e3;
    }
    return r;
}

void RunSession::requestStop() {
    int expected = kNoStop;
    d_->stop.compare_exchange_strong(expected, kUserStop);
    d_->robot.stop();
    noteOperator(OperatorAction::Stop);
}

void RunSession::emergencyStop() {
    d_->stop.store(kEmergency);
    d_->robot.stop();
    noteOperator(OperatorAction::EmergencyStop);
}

void RunSession::addObserver(SessionObserver* observer) {
    if (observer) d_->observers.push_back(observer);
}

void RunSession::noteOperator(OperatorAction action, const std::string& detail) {
    const double t = d_->now();
    for (SessionObserver* ob : d_->observers) ob->onOperator(action, detail, t);
}

void RunSession::publish(const std::string& type, const std::string& fieldsJson) {
    const double t = d_->now();
    for (SessionObserver* ob : d_->observers) ob->onEvent(type, fieldsJson, t);
}

StepEvent RunSession::step() {
    Impl& d = *d_;
    if (d.finished) return d.last;
    if (!d.started) {
        d.started = true;
        for (SessionObserver* ob : d.observers) ob->onStart(d.start);
        if (d.stop.load() == kNoStop) d.request = d.timedStep(WorkflowOutcome::start());
    }
    if (d.stop.load() != kNoStop) {
        d.finish(RunStatus::Stopped, d.request.converged, "stopped before the next step");
        d.last = d.makeEvent("finish");
        d.published(d.last);
        return d.last;
    }
    const WorkflowRequest q = d.request;
    if (q.kind == RequestKind::Finished) {
        d.finish(q.status, q.converged, q.message);
        d.last = d.makeEvent("finish");
        d.published(d.last);
        return d.last;
    }
    const bool motion = q.kind == RequestKind::MoveStage || q.kind == RequestKind::Rotate ||
                        q.kind == RequestKind::Insert;
    if (motion && !d.safety->allow(q)) {
        d.halt(toString(q.kind));
        return d.last;
    }
    // The true excursion at the skin, at the end of every motion of a phase that holds the tip
    // at the entry (after a rotation, before its compensation, is the worst moment), two ways:
    //  - X (maxExcursionMm, the contract's): the true tip's distance from the true entry;
    //  - from rest (maxExcursionFromRestMm): its distance from the point of the skin it rested
    //    on when the motion began, the true point which the tracker's static error (its field,
    //    no jitter) and the calibrated tool read as the entry at that pose. That is what the
    //    controller bounds; X adds the static errors at the entry, which no tracker reading
    //    can see. For the true tool and a tracker without a field the two are the same.
    // The simulator moves the joints linearly: in between, the tip follows an arc close to its
    // chord, along which the distance from a point is convex, so it exceeds the larger end
    // value by at most the arc's sagitta.
    const bool holding = motion && d.truth && d.workflow->progress().holdingEntry;
    Vector3d restingOn = Vector3d::Zero();
    if (holding)
        restingOn = d.plan.entryMm -
                    (d.tool.tipInTracker(d.truth->sensorAsRead()) - d.truth->tipInTracker());
    const WorkflowOutcome o = d.execute(q);
    if (holding) {
        const Vector3d tip = d.truth->tipInTracker();
        d.result.maxExcursionMm =
            std::max(d.result.maxExcursionMm, (tip - d.truthPlan.entryMm).norm());
        d.result.maxExcursionFromRestMm =
            std::max(d.result.maxExcursionFromRestMm, (tip - restingOn).norm());
    }
    if (motion) d.safety->motionEnded(o.motion);
    if (d.stop.load() == kNoStop && q.kind == RequestKind::ReadTracker &&
        (o.reading.ok || d.safetyReading.nonFinite > 0) && !d.safety->observe(d.safetyReading)) {
        d.halt(toString(q.kind));
        return d.last;
    }
    if (d.stop.load() != kNoStop) {
        d.finish(RunStatus::Stopped, false, "stopped by request");
        d.last = d.makeEvent(toString(q.kind));
        d.published(d.last);
        return d.last;
    }
    d.request = d.timedStep(o);
    if (d.request.kind == RequestKind::Finished)
        d.finish(d.request.status, d.request.converged, d.request.message);
    d.last = d.makeEvent(toString(q.kind));
    d.published(d.last);
    return d.last;
}

RunResult RunSession::run(const std::function<void(const StepEvent&)>& onEvent) {
    while (!finished()) {
        const StepEvent e = step();
        if (onEvent) onEvent(e);
    }
    return result();
}

}  // namespace vrcm
