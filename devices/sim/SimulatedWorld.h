#pragma once
// The simulated world of ../shared/contract.md: a robot with exactly the contract's kinematics,
//
//   T_tracker_sensor = T_base * Trans(S q) * T_arm * Rx(alpha) * Ry(beta) * T_rcm_sensor,
//
// a tracker with the scenario's noise, rate, latency and dropouts, a simulated clock, and the
// ground truth. SimulatedWorld owns everything; SimulatedTracker and SimulatedRobot are its
// two device faces (the same Tracker and Robot interfaces as real devices), GroundTruth its
// hidden face for metrics and tests.
//
// Frames: every pose and point reported is in the tracker frame unless named otherwise.
// Joints (GroundTruth::joints()) are TRUE values: q in nominal mm (commanded increments
// accumulated with their execution errors), alpha/beta in true degrees, depth in true mm.
// Limits are checked against the true value a motion would reach; a motion that would leave a
// range is refused and nothing moves (not clipped).
//
// Time: a motion takes robot.step_time_s of simulated time and its effect is instantaneous at
// its completion time (the joints are piecewise constant in time). The tracker acquires sample
// k at t_k = k / rate_hz and delivers it at t_k + latency, reporting the pose in effect at t_k.
// nextSample() returns the first sample not yet returned whose delivery time is at or after
// the present, advancing the clock to that delivery time. A dropped sample is reported as
// OUT_OF_VIEW with no pose.
//
// Tracker errors: the reported pose is the true pose seen through the tracker's static
// distortion (field and metal, devices/sim/TrackerDistortion.h; none by default), then the
// jitter: (R_d Exp(sigma_r e_r), t_d + sigma_t e_t). The jitter e = (e_t, e_r) is white, e_k
// = w_k, or with tracker.jitter_correlation_s = tau > 0 first-order autoregressive per sample
// index, e_0 = w_0, e_k = rho e_{k-1} + sqrt(1 - rho^2) w_k, rho = exp(-1 / (rate_hz tau)):
// unit variance, lag-1 correlation rho, from the same white draws w_k.
//
// Randomness: one seed drives everything through separate std::mt19937_64 streams (tracker
// noise, dropouts, execution errors, hand-held motions, the touches' per-touch draws (10 per
// touch: offset, tilt, drift direction, whatever the motion's values); the distortion field's
// coefficients, drawn once from the field seed, when there is a field). Every sample index draws
// the same numbers (1 dropout, 6 noise, 4 hand-motion) whether it is returned or skipped, so sample
// k's noise depends only on the seed and k (and, with AR(1) jitter, on the draws before it); the
// error-model extensions draw nothing per sample, so with them off every stream is exactly
// as before they existed. The same scenario, seed and sequence of calls give bit-identical
// results. (A read after more than 2^17 unread samples restarts the sample streams from the
// seed and the sample index, and the AR(1) jitter from a fresh draw, instead of drawing them
// all: bounded work.) The constructor holds the scenario to the ranges of
// docs/scenario-format.md (a Failure of kind BadInput otherwise), so no value can make a count
// or a cast overflow.
//
// Threads: one controlling thread drives the devices; stop(), lifecycle requests, clock reads
// and GroundTruth reads are safe from any other thread.
#include <atomic>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <random>

#include "control/heuristic/Heuristic.h"
#include "devices/Clock.h"
#include "devices/DeviceLifecycle.h"
#include "devices/GroundTruth.h"
#include "devices/HandHeldMotion.h"
#include "devices/Robot.h"
#include "devices/files/Scenario.h"
#include "devices/sim/TrackerDistortion.h"
#include "devices/Tracker.h"

namespace vrcm {

// ---- the contract's forward kinematics (pure functions of the robot spec) -------------------
// R_base * S: tracker mm per commanded mm.
Matrix3d simStageMatrix(const RobotSpec& r);
// T_base * Trans(S q) * T_arm * Rx(alpha) * Ry(beta).
Pose simRcmToTracker(const RobotSpec& r, const JointValues& j);
// T_tracker_sensor.
Pose simSensorToTracker(const RobotSpec& r, const JointValues& j);
// Needle tip / base in the RCM frame at depth d: tip + d u, base + d u.
Vector3d simTipInRcm(const RobotSpec& r, double depthMm);
Vector3d simBaseInRcm(const RobotSpec& r, double depthMm);
// Unit needle axis u = (tip - base) / |tip - base| in the RCM frame.
Vector3d simAxisInRcm(const RobotSpec& r);
// Scenario start joints (start_mm, start_deg, depth 0).
JointValues simStartJoints(const RobotSpec& r);
// The true needle (tip and base, tracker frame, depth 0) at rotation-stage angles (deg), the
// Cartesian stage at its start: the needle model of control/heuristic/HeuristicMap.h.
NeedleMeasurement simNeedleAt(const RobotSpec& r, double alphaDeg, double betaDeg);

class SimulatedWorld;

// The tracker face: reports the sensor on the tool holder (tool "NeedleToTracker").
// Readable when Connected or Enabled; nextSample() returns nullopt when Disconnected/Fault.
class SimulatedTracker : public LifecycleDevice<Tracker> {
public:
    std::string toolName() const override { return "NeedleToTracker"; }
    std::optional<TrackerSample> nextSample(double timeoutS) override;

private:
    friend class SimulatedWorld;
    explicit SimulatedTracker(SimulatedWorld& w) : LifecycleDevice("tracker"), world_(w) {}
    Status onRequest(DeviceRequest, DeviceState, DeviceState) override { return {}; }
    SimulatedWorld& world_;
};

// The robot face: relative motions, refused unless Enabled, refused at the limits.
class SimulatedRobot : public LifecycleDevice<Robot> {
public:
    MotionResult moveStage(const Vector3d& dqMm) override;
    MotionResult rotate(double dAlphaDeg, double dBetaDeg) override;
    MotionResult insert(double dDepthMm) override;
    void stop() override;

private:
    friend class SimulatedWorld;
    explicit SimulatedRobot(SimulatedWorld& w) : LifecycleDevice("robot"), world_(w) {}
    Status onRequest(DeviceRequest r, DeviceState from, DeviceState to) override;
    SimulatedWorld& world_;
    std::atomic<unsigned> stopGeneration_{0};
};

class SimulatedWorld : public GroundTruth, public HandHeldMotion {
public:
    // seed overrides scenario.seed when given.
    explicit SimulatedWorld(const Scenario& scenario,
                            std::optional<unsigned long long> seed = std::nullopt);
    SimulatedWorld(const SimulatedWorld&) = delete;
    SimulatedWorld& operator=(const SimulatedWorld&) = delete;
    ~SimulatedWorld() override;

    const Scenario& scenario() const { return scenario_; }
    unsigned long long seed() const { return seed_; }
    SimClock& clock() { return clock_; }
    const SimClock& clock() const { return clock_; }
    SimulatedTracker& tracker() { return tracker_; }
    SimulatedRobot& robot() { return robot_; }

    // Convenience: connect both devices and enable the robot (and the tracker).
    void connectAndEnable();

    // HandHeldMotion (devices/HandHeldMotion.h): the simulated person. A motion starts now and
    // lasts until endHandHeld(), which puts the tool back on the robot exactly as it was
    // mounted; each tracker sample acquired meanwhile sees a new random pose of the tool (a
    // touch: the pose fixed when it began, with the sample's tremor and the drift so far).
    void beginHandHeldPivot(const HandHeldPivotMotion& m = {}) override;
    void beginHandHeldSpin(const HandHeldSpinMotion& m = {}) override;
    void beginHandHeldTouch(const HandHeldTouchMotion& m) override;
    void endHandHeld() override;
    bool handHeld() const;
    // The divot point of the present (or last) hand-held pivot motion, tracker frame.
    Vector3d divotPointMm() const;
    // Where the tip of the present (or last) touch truly rests when it begins (pointMm plus the
    // touch error; tremor and drift come on top), tracker frame.
    Vector3d touchTipMm() const;

    // Number of tracker samples drawn so far (returned or skipped).
    long long samplesDrawn() const;

    // GroundTruth
    Pose sensorToTracker() const override;
    Pose sensorAsRead() const override;
    Pose rcmToTracker() const override;
    Vector3d tipInTracker() const override;
    Vector3d baseInTracker() const override;
    Vector3d axisInTracker() const override;
    JointValues joints() const override;
    Matrix3d stageMatrix() const override;
    ToolCalibration trueTool() const override;
    std::optional<Vector3d> worldPointReadAs(const Vector3d& readingMm) const override;
    // The tracker's static distortion (inactive without a field or metal).
    const TrackerDistortion& distortion() const { return distortion_; }

private:
    friend class SimulatedTracker;
    friend class SimulatedRobot;

    enum class Mode { Robot, Pivot, Spin, Touch };
    struct Epoch {
        double tS = 0.0;         // effective from this simulated time
        JointValues joints;
        Mode mode = Mode::Robot;
        Pose handCenter = Pose::Identity();  // sensorToTracker when the hand motion began
        Vector3d tipInSensor = Vector3d::Zero();
        Vector3d axisInSensor = Vector3d::UnitZ();
        double handRangeDeg = 0.0;
        // Pivot "sweep" motion (HandHeldPivotMotion): the least tilt and the largest twist.
        bool handSweep = false;
        double handMinTiltDeg = 0.0;
        double handTwistDeg = 0.0;
        // Touch: the tool's pose when the touch began (its tip at touchTip), the per-sample
        // tremor SD per axis and the drift velocity (mm/s).
        Matrix3d touchRotation = Matrix3d::Identity();
        Vector3d touchTip = Vector3d::Zero();
        double tremorSigmaMm = 0.0;
        Vector3d driftMmPerS = Vector3d::Zero();
    };

    const Epoch& epochAt(double tS) const;       // requires mutex_
    void pushEpoch(const Epoch& e);               // requires mutex_
    void prune();                                 // requires mutex_
    // The hand-held epoch that starts now (the tool's mounted pose, its true tip), not pushed.
    Epoch handHeldEpoch(Mode mode, double rangeDeg) const;  // requires mutex_
    void beginHandHeld(Mode mode, double rangeDeg, const HandHeldPivotMotion* pivot = nullptr);
    std::optional<TrackerSample> nextSample(double timeoutS);
    // Executes a motion to `target` (already checked) over step_time_s; handles stop().
    MotionResult executeMotion(std::unique_lock<std::mutex>& lock, const JointValues& target,
                               unsigned stopGeneration);

    Scenario scenario_;
    unsigned long long seed_;
    SimClock clock_;
    SimulatedTracker tracker_;
    SimulatedRobot robot_;

    mutable std::mutex mutex_;
    std::deque<Epoch> history_;  // increasing tS; back() is the present state
    Vector3d divot_ = Vector3d::Zero();
    Vector3d touchTip_ = Vector3d::Zero();

    std::mt19937_64 noiseRng_, dropoutRng_, executionRng_, handRng_, touchRng_;
    std::normal_distribution<double> noiseNormal_{0.0, 1.0};
    std::normal_distribution<double> executionNormal_{0.0, 1.0};
    std::normal_distribution<double> handNormal_{0.0, 1.0};
    std::uniform_real_distribution<double> dropoutUniform_{0.0, 1.0};
    std::uniform_real_distribution<double> handUniform_{0.0, 1.0};

    TrackerDistortion distortion_;
    double jitterRho_ = 0.0;                       // AR(1) coefficient; 0: white jitter
    Vector3d jitterT_ = Vector3d::Zero(), jitterR_ = Vector3d::Zero();  // AR(1) state

    // More skipped samples than this restart the sample streams instead of drawing them all
    // (a minute at the highest rate a scenario may have is 60,000); indices stay below 2^52.
    static constexpr long long kMaxSkippedDraws = 1LL << 17;
    static constexpr double kMaxSampleIndex = 4503599627370496.0;
    long long nextDraw_ = 0;       // index of the next sample whose random numbers are drawn
    long long lastReturned_ = -1;  // index of the last sample returned
};

}  // namespace vrcm
