#include "devices/sim/SimulatedWorld.h"

#include "control/core/Text.h"

#include <algorithm>
#include <cmath>

#include "devices/files/ScenarioFile.h"

namespace vrcm {

// ---- kinematics --------------------------------------------------------------------------

Matrix3d simStageMatrix(const RobotSpec& r) {
    Matrix3d S;
    for (int i = 0; i < 3; ++i) S.col(i) = r.stage.scale[i] * r.stage.axes[static_cast<std::size_t>(i)];
    return r.baseToTracker.linear() * S;
}

Pose simRcmToTracker(const RobotSpec& r, const JointValues& j) {
    Matrix3d S;
    for (int i = 0; i < 3; ++i) S.col(i) = r.stage.scale[i] * r.stage.axes[static_cast<std::size_t>(i)];
    Pose stage = Pose::Identity();
    stage.translation() = S * j.stageMm;
    Pose rot = Pose::Identity();
    rot.linear() = rotX(degToRad(j.alphaDeg)) * rotY(degToRad(j.betaDeg));
    return r.baseToTracker * stage * r.rcmToCarriage * rot;
}

Pose simSensorToTracker(const RobotSpec& r, const JointValues& j) {
    return simRcmToTracker(r, j) * r.sensorToRcm;
}

Vector3d simAxisInRcm(const RobotSpec& r) { return (r.needle.tipMm - r.needle.baseMm).normalized(); }

Vector3d simTipInRcm(const RobotSpec& r, double depthMm) {
    return r.needle.tipMm + depthMm * simAxisInRcm(r);
}

Vector3d simBaseInRcm(const RobotSpec& r, double depthMm) {
    return r.needle.baseMm + depthMm * simAxisInRcm(r);
}

JointValues simStartJoints(const RobotSpec& r) {
    JointValues j;
    j.stageMm = r.stage.startMm;
    j.alphaDeg = r.rotationStage.startAlphaDeg;
    j.betaDeg = r.rotationStage.startBetaDeg;
    j.depthMm = 0.0;
    return j;
}

NeedleMeasurement simNeedleAt(const RobotSpec& r, double alphaDeg, double betaDeg) {
    JointValues j = simStartJoints(r);
    j.alphaDeg = alphaDeg;
    j.betaDeg = betaDeg;
    const Pose rcm = simRcmToTracker(r, j);
    NeedleMeasurement n;
    n.tipMm = rcm * simTipInRcm(r, 0.0);
    n.baseMm = rcm * simBaseInRcm(r, 0.0);
    return n;
}

namespace {

std::uint64_t splitmix64(std::uint64_t x) {
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

// Independent stream for (seed, stream id).
std::mt19937_64 makeStream(unsigned long long seed, std::uint64_t stream) {
    std::seed_seq seq{static_cast<std::uint32_t>(splitmix64(seed) & 0xffffffffu),
                      static_cast<std::uint32_t>(splitmix64(seed) >> 32),
                      static_cast<std::uint32_t>(splitmix64(stream ^ 0x5EEDull)),
                      static_cast<std::uint32_t>(stream)};
    return std::mt19937_64(seq);
}

Matrix3d expRotation(const Vector3d& w) {
    const double a = w.norm();
    if (a == 0.0) return Matrix3d::Identity();
    return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

// The ranges a scenario file is held to (docs/scenario-format.md) bound every count and cast
// of the simulator (and the distortion field built from them); a scenario built in code is held
// to them too, before anything is built from it.
const Scenario& withinRanges(const Scenario& s) {
    checkScenarioRanges(s).orThrow();
    return s;
}

}  // namespace

// ---- world -------------------------------------------------------------------------------

SimulatedWorld::SimulatedWorld(const Scenario& scenario, std::optional<unsigned long long> seed)
    : scenario_(withinRanges(scenario)),
      seed_(seed ? *seed : scenario.seed),
      tracker_(*this),
      robot_(*this),
      noiseRng_(makeStream(seed_, 1)),
      dropoutRng_(makeStream(seed_, 2)),
      executionRng_(makeStream(seed_, 3)),
      handRng_(makeStream(seed_, 4)),
      touchRng_(makeStream(seed_, 6)),
      distortion_(scenario_.tracker,
                  scenario_.tracker.distortion
                      ? makeStream(scenario_.tracker.distortion->seed.value_or(seed_), 5)
                      : std::mt19937_64()) {
    if (scenario_.tracker.jitterCorrelationS > 0)
        jitterRho_ = std::exp(-1.0 / (scenario_.tracker.rateHz * scenario_.tracker.jitterCorrelationS));
    Epoch e;
    e.tS = 0.0;
    e.joints = simStartJoints(scenario_.robot);
    history_.push_back(e);
}

SimulatedWorld::~SimulatedWorld() = default;

void SimulatedWorld::connectAndEnable() {
    (void)tracker_.request(DeviceRequest::Connect);
    (void)tracker_.request(DeviceRequest::Enable);
    (void)robot_.request(DeviceRequest::Connect);
    (void)robot_.request(DeviceRequest::Enable);
}

const SimulatedWorld::Epoch& SimulatedWorld::epochAt(double tS) const {
    for (auto it = history_.rbegin(); it != history_.rend(); ++it)
        if (it->tS <= tS) return *it;
    return history_.front();
}

void SimulatedWorld::pushEpoch(const Epoch& e) {
    // Several changes at the same instant: the last one wins.
    if (!history_.empty() && history_.back().tS == e.tS) history_.pop_back();
    history_.push_back(e);
    prune();
}

void SimulatedWorld::prune() {
    // The next sample returned is acquired at or after max(nextDraw_ / rate, now - latency)
    // (skipped samples only draw their random numbers): keep the last epoch in effect then
    // and everything after it, so the history stays short however long nobody reads.
    const double tOldest = std::max(static_cast<double>(nextDraw_) / scenario_.tracker.rateHz,
                                    clock_.nowS() - scenario_.tracker.latencyMs / 1000.0 - 1e-6);
    while (history_.size() > 1 && history_[1].tS <= tOldest) history_.pop_front();
}

SimulatedWorld::Epoch SimulatedWorld::handHeldEpoch(Mode mode, double rangeDeg) const {
    Epoch e = history_.back();
    e.tS = clock_.nowS();
    const ToolCalibration tool = [&] {
        ToolCalibration t;
        const RobotSpec& r = scenario_.robot;
        const Pose rcmToSensor = r.sensorToRcm.inverse();
        t.tipInSensorMm = rcmToSensor * simTipInRcm(r, e.joints.depthMm);
        t.baseInSensorMm = rcmToSensor * simBaseInRcm(r, e.joints.depthMm);
        return t;
    }();
    // A hand motion that follows another one starts from the tool's mounted pose.
    e.handCenter = simSensorToTracker(scenario_.robot, e.joints);
    e.tipInSensor = tool.tipInSensorMm;
    e.axisInSensor = tool.axisInSensor();
    e.mode = mode;
    e.handRangeDeg = rangeDeg;
    e.handSweep = false;
    e.handMinTiltDeg = 0.0;
    e.handTwistDeg = 0.0;
    return e;
}

void SimulatedWorld::beginHandHeld(Mode mode, double rangeDeg, const HandHeldPivotMotion* pivot) {
    std::lock_guard<std::mutex> lock(mutex_);
    Epoch e = handHeldEpoch(mode, rangeDeg);
    if (pivot && (pivot->minTiltDeg > 0.0 || pivot->maxTwistDeg > 0.0)) {
        e.handSweep = true;
        e.handMinTiltDeg = std::clamp(pivot->minTiltDeg, 0.0, std::max(pivot->maxTiltDeg, 0.0));
        e.handTwistDeg = std::clamp(pivot->maxTwistDeg, 0.0, 180.0);
    }
    if (mode == Mode::Pivot) divot_ = e.handCenter * e.tipInSensor;
    pushEpoch(e);
}

void SimulatedWorld::beginHandHeldPivot(const HandHeldPivotMotion& m) {
    beginHandHeld(Mode::Pivot, m.maxTiltDeg, &m);
}
void SimulatedWorld::beginHandHeldSpin(const HandHeldSpinMotion& m) { beginHandHeld(Mode::Spin, m.maxSpinDeg); }

void SimulatedWorld::beginHandHeldTouch(const HandHeldTouchMotion& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    Epoch e = handHeldEpoch(Mode::Touch, 0.0);
    // The same 10 draws for every touch, whatever its values (negative or non-finite amounts
    // count as 0), so one touch's values do not change the next one's numbers.
    std::normal_distribution<double> normal(0.0, 1.0);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    Vector3d offset, tiltAxis, driftDir;
    for (int a = 0; a < 3; ++a) offset[a] = normal(touchRng_);
    for (int a = 0; a < 3; ++a) tiltAxis[a] = normal(touchRng_);
    const double tiltU = uniform(touchRng_);
    for (int a = 0; a < 3; ++a) driftDir[a] = normal(touchRng_);
    const auto amount = [](double v) { return std::isfinite(v) && v > 0.0 ? v : 0.0; };
    const double tiltRad = degToRad(std::min(amount(m.maxTiltDeg), 180.0)) * std::cbrt(tiltU);
    const Vector3d axis = tiltAxis.norm() > 0 ? Vector3d(tiltAxis.normalized()) : Vector3d::UnitZ();
    e.touchRotation = expRotation(tiltRad * axis) * e.handCenter.linear();
    e.touchTip = m.pointMm + amount(m.touchErrorRmsMm) / std::sqrt(3.0) * offset;
    e.tremorSigmaMm = amount(m.tremorMm) / std::sqrt(3.0);
    e.driftMmPerS = amount(m.driftMmPerS) *
                    (driftDir.norm() > 0 ? Vector3d(driftDir.normalized()) : Vector3d::UnitX());
    touchTip_ = e.touchTip;
    pushEpoch(e);
}

void SimulatedWorld::endHandHeld() {
    std::lock_guard<std::mutex> lock(mutex_);
    Epoch e = history_.back();
    e.tS = clock_.nowS();
    e.mode = Mode::Robot;
    pushEpoch(e);
}

bool SimulatedWorld::handHeld() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return history_.back().mode != Mode::Robot;
}

Vector3d SimulatedWorld::divotPointMm() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return divot_;
}

Vector3d SimulatedWorld::touchTipMm() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return touchTip_;
}

long long SimulatedWorld::samplesDrawn() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return nextDraw_;
}

// ---- ground truth ------------------------------------------------------------------------

Pose SimulatedWorld::sensorToTracker() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return simSensorToTracker(scenario_.robot, history_.back().joints);
}

Pose SimulatedWorld::rcmToTracker() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return simRcmToTracker(scenario_.robot, history_.back().joints);
}

Vector3d SimulatedWorld::tipInTracker() const {
    std::lock_guard<std::mutex> lock(mutex_);
    const JointValues& j = history_.back().joints;
    return simRcmToTracker(scenario_.robot, j) * simTipInRcm(scenario_.robot, j.depthMm);
}

Vector3d SimulatedWorld::baseInTracker() const {
    std::lock_guard<std::mutex> lock(mutex_);
    const JointValues& j = history_.back().joints;
    return simRcmToTracker(scenario_.robot, j) * simBaseInRcm(scenario_.robot, j.depthMm);
}

Vector3d SimulatedWorld::axisInTracker() const {
    std::lock_guard<std::mutex> lock(mutex_);
    const JointValues& j = history_.back().joints;
    return simRcmToTracker(scenario_.robot, j).linear() * simAxisInRcm(scenario_.robot);
}

JointValues SimulatedWorld::joints() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return history_.back().joints;
}

Matrix3d SimulatedWorld::stageMatrix() const { return simStageMatrix(scenario_.robot); }

ToolCalibration SimulatedWorld::trueTool() const {
    const RobotSpec& r = scenario_.robot;
    const Pose rcmToSensor = r.sensorToRcm.inverse();
    ToolCalibration t;
    t.tipInSensorMm = rcmToSensor * r.needle.tipMm;
    t.baseInSensorMm = rcmToSensor * r.needle.baseMm;
    return t;
}

Pose SimulatedWorld::sensorAsRead() const {
    const Pose truth = sensorToTracker();
    return distortion_.active() ? distortion_.apply(truth) : truth;
}

std::optional<Vector3d> SimulatedWorld::worldPointReadAs(const Vector3d& readingMm) const {
    return distortion_.worldPointReadAs(readingMm);
}

// ---- tracker -----------------------------------------------------------------------------

std::optional<TrackerSample> SimulatedWorld::nextSample(double timeoutS) {
    std::unique_lock<std::mutex> lock(mutex_);
    const TrackerSpec& ts = scenario_.tracker;
    const double rate = ts.rateHz;
    const double latency = ts.latencyMs / 1000.0;
    const double now = clock_.nowS();
    // The first sample delivered at or after now that was not returned yet. An index beyond
    // what a double counts exactly (only after 10^12 s of simulated time at the highest rate)
    // yields nothing rather than overflow the cast.
    const double kd = std::ceil((now - latency) * rate - 1e-9);
    if (!(kd < kMaxSampleIndex)) {
        lock.unlock();
        clock_.advanceTo(now + std::max(0.0, timeoutS));
        return std::nullopt;
    }
    long long k = kd > 0 ? static_cast<long long>(kd) : 0;
    if (k <= lastReturned_) k = lastReturned_ + 1;
    const double tAcquired = static_cast<double>(k) / rate;
    const double tDelivered = tAcquired + latency;
    if (tDelivered > now + std::max(0.0, timeoutS) + 1e-12) {
        lock.unlock();
        clock_.advanceTo(now + std::max(0.0, timeoutS));
        return std::nullopt;
    }

    const double sigmaT = ts.positionRmsMm / std::sqrt(3.0);
    const double sigmaR = degToRad(ts.orientationRmsDeg) / std::sqrt(3.0);
    TrackerSample sample;
    long long freshJitter = 0;  // the AR(1) jitter starts afresh (stationary) at this index
    if (k - nextDraw_ > kMaxSkippedDraws) {
        // Nobody read for more than kMaxSkippedDraws samples: rather than draw every skipped
        // sample's numbers, restart the sample streams from (seed, k). Still reproducible
        // (the same calls give the same samples); sample k's noise then depends on the seed,
        // k and this jump.
        const std::uint64_t at = splitmix64(static_cast<std::uint64_t>(k));
        noiseRng_ = makeStream(seed_ ^ at, 1);
        dropoutRng_ = makeStream(seed_ ^ at, 2);
        handRng_ = makeStream(seed_ ^ at, 4);
        noiseNormal_.reset();
        handNormal_.reset();
        dropoutUniform_.reset();
        handUniform_.reset();
        nextDraw_ = k;
        freshJitter = k;  // rho^(2^17) < 1e-56 for every correlation time the ranges allow
    }
    for (long long j = nextDraw_; j <= k; ++j) {
        // Fixed draws per sample index, whether the sample is returned or skipped.
        const bool dropped = dropoutUniform_(dropoutRng_) < ts.dropoutProbability;
        Vector3d nt, nr;
        for (int a = 0; a < 3; ++a) nt[a] = noiseNormal_(noiseRng_);
        for (int a = 0; a < 3; ++a) nr[a] = noiseNormal_(noiseRng_);
        Vector3d hw;
        for (int a = 0; a < 3; ++a) hw[a] = handNormal_(handRng_);
        const double hu = handUniform_(handRng_);
        if (jitterRho_ > 0.0) {
            // AR(1): e_0 = w_0 (and after a restart), e_j = rho e_{j-1} + sqrt(1 - rho^2) w_j (unit variance).
            if (j == freshJitter) {
                jitterT_ = nt;
                jitterR_ = nr;
            } else {
                const double innovation = std::sqrt(1.0 - jitterRho_ * jitterRho_);
                jitterT_ = jitterRho_ * jitterT_ + innovation * nt;
                jitterR_ = jitterRho_ * jitterR_ + innovation * nr;
            }
            nt = jitterT_;
            nr = jitterR_;
        }
        if (j != k) continue;
        const Epoch& e = epochAt(tAcquired);

        Pose truth;
        if (e.mode == Mode::Robot) {
            truth = simSensorToTracker(scenario_.robot, e.joints);
        } else if (e.mode == Mode::Pivot) {
            // The tip stays in the divot. Ball: random axis, angle uniform in volume up to the
            // maximum tilt. Sweep: the shaft tilted towards a uniform azimuth (from hw's first two
            // normals) by a tilt uniform in [min, max] (from the third, through the normal CDF),
            // the tool twisted about its shaft by a uniform angle (from hu).
            Matrix3d R;
            if (e.handSweep) {
                const Vector3d u = e.axisInSensor.normalized();
                const Vector3d p = (std::abs(u.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY())
                                       .cross(u)
                                       .normalized();
                const Vector3d q = u.cross(p);
                const double azimuth = std::atan2(hw[1], hw[0]);
                const double uTilt = 0.5 * std::erfc(-hw[2] / std::sqrt(2.0));
                const double tilt =
                    degToRad(e.handMinTiltDeg + (e.handRangeDeg - e.handMinTiltDeg) * uTilt);
                const double twist = degToRad(e.handTwistDeg) * (2.0 * hu - 1.0);
                const Vector3d tiltAxis = std::cos(azimuth) * p + std::sin(azimuth) * q;
                R = e.handCenter.linear() * expRotation(tilt * tiltAxis) * expRotation(twist * u);
            } else {
                const double angle = degToRad(e.handRangeDeg) * std::cbrt(hu);
                const Vector3d axis = hw.norm() > 0 ? Vector3d(hw.normalized()) : Vector3d::UnitZ();
                R = expRotation(angle * axis) * e.handCenter.linear();
            }
            const Vector3d divot = e.handCenter * e.tipInSensor;
            truth = makePose(R, divot - R * e.tipInSensor);
        } else if (e.mode == Mode::Touch) {
            // The pose fixed when the touch began, the drift since then, the sample's tremor
            // (the hand stream's three normals, drawn for every sample anyway).
            const Vector3d tip =
                e.touchTip + (tAcquired - e.tS) * e.driftMmPerS + e.tremorSigmaMm * hw;
            truth = makePose(e.touchRotation, tip - e.touchRotation * e.tipInSensor);
        } else {
            const double phi = degToRad(e.handRangeDeg) * (2.0 * hu - 1.0);
            Pose spin = Pose::Identity();
            spin.linear() = Eigen::AngleAxisd(phi, e.axisInSensor).toRotationMatrix();
            spin.translation() = e.tipInSensor - spin.linear() * e.tipInSensor;
            truth = e.handCenter * spin;
        }
        sample.acquiredAtS = tAcquired;
        if (dropped) {
            sample.status = ToolStatus::OutOfView;
            sample.sensorToTracker = Pose::Identity();
        } else {
            sample.status = ToolStatus::Ok;
            if (distortion_.active()) truth = distortion_.apply(truth);
            sample.sensorToTracker =
                makePose(truth.linear() * expRotation(sigmaR * nr), truth.translation() + sigmaT * nt);
        }
    }
    nextDraw_ = k + 1;
    lastReturned_ = k;
    prune();
    lock.unlock();
    clock_.advanceTo(tDelivered);
    return sample;
}

std::optional<TrackerSample> SimulatedTracker::nextSample(double timeoutS) {
    const DeviceState s = state();
    if (s != DeviceState::Connected && s != DeviceState::Enabled) return std::nullopt;
    return world_.nextSample(timeoutS);
}

// ---- robot -------------------------------------------------------------------------------

Status SimulatedRobot::onRequest(DeviceRequest, DeviceState from, DeviceState to) {
    // Leaving Enabled ends any motion under way.
    if (from == DeviceState::Enabled && to != DeviceState::Enabled) stopGeneration_.fetch_add(1);
    return {};
}

void SimulatedRobot::stop() {
    stopGeneration_.fetch_add(1);
    changeState(DeviceState::Enabled, DeviceState::Connected);
}

namespace {
MotionResult limitRefusal(const std::string& what, const Range& r, const char* unit, double now) {
    MotionResult m;
    m.outcome = MotionOutcome::RefusedLimit;
    m.reason = what + ": motion would leave the range [" + significant(r.min, 6) + ", " + significant(r.max, 6) + "] " + unit;
    m.completedAtS = now;
    return m;
}
MotionResult invalidCommand(double now) {
    MotionResult m;
    m.outcome = MotionOutcome::RefusedLimit;
    m.reason = "command is not a finite number";
    m.completedAtS = now;
    return m;
}
}  // namespace

MotionResult SimulatedRobot::moveStage(const Vector3d& dqMm) {
    const unsigned gen = stopGeneration_.load();
    if (state() != DeviceState::Enabled) return refusedMotion(world_.clock_.nowS());
    if (!dqMm.allFinite()) return invalidCommand(world_.clock_.nowS());
    std::unique_lock<std::mutex> lock(world_.mutex_);
    const StageSpec& st = world_.scenario_.robot.stage;
    JointValues target = world_.history_.back().joints;
    for (int i = 0; i < 3; ++i) {
        const double e = st.executionError * world_.executionNormal_(world_.executionRng_);
        target.stageMm[i] += dqMm[i] * (1.0 + e);
    }
    for (std::size_t i = 0; i < 3; ++i)
        if (!st.limitsMm[i].contains(target.stageMm[static_cast<int>(i)]))
            return limitRefusal("stage axis " + std::to_string(i + 1), st.limitsMm[i], "mm",
                                world_.clock_.nowS());
    return world_.executeMotion(lock, target, gen);
}

MotionResult SimulatedRobot::rotate(double dAlphaDeg, double dBetaDeg) {
    const unsigned gen = stopGeneration_.load();
    if (state() != DeviceState::Enabled) return refusedMotion(world_.clock_.nowS());
    if (!std::isfinite(dAlphaDeg) || !std::isfinite(dBetaDeg)) return invalidCommand(world_.clock_.nowS());
    std::unique_lock<std::mutex> lock(world_.mutex_);
    const RotationStageSpec& rs = world_.scenario_.robot.rotationStage;
    JointValues target = world_.history_.back().joints;
    const double ea = rs.executionError * world_.executionNormal_(world_.executionRng_);
    const double eb = rs.executionError * world_.executionNormal_(world_.executionRng_);
    target.alphaDeg += dAlphaDeg * rs.scale[0] * (1.0 + ea);
    target.betaDeg += dBetaDeg * rs.scale[1] * (1.0 + eb);
    if (!rs.alphaLimitsDeg.contains(target.alphaDeg))
        return limitRefusal("alpha", rs.alphaLimitsDeg, "deg", world_.clock_.nowS());
    if (!rs.betaLimitsDeg.contains(target.betaDeg))
        return limitRefusal("beta", rs.betaLimitsDeg, "deg", world_.clock_.nowS());
    return world_.executeMotion(lock, target, gen);
}

MotionResult SimulatedRobot::insert(double dDepthMm) {
    const unsigned gen = stopGeneration_.load();
    if (state() != DeviceState::Enabled) return refusedMotion(world_.clock_.nowS());
    if (!std::isfinite(dDepthMm)) return invalidCommand(world_.clock_.nowS());
    std::unique_lock<std::mutex> lock(world_.mutex_);
    const InsertionSpec& ins = world_.scenario_.robot.insertion;
    JointValues target = world_.history_.back().joints;
    target.depthMm += dDepthMm * ins.scale;
    if (!ins.limitsMm.contains(target.depthMm))
        return limitRefusal("insertion depth", ins.limitsMm, "mm", world_.clock_.nowS());
    return world_.executeMotion(lock, target, gen);
}

MotionResult SimulatedWorld::executeMotion(std::unique_lock<std::mutex>& lock, const JointValues& target,
                                           unsigned stopGeneration) {
    MotionResult m;
    const JointValues from = history_.back().joints;
    const double t0 = clock_.nowS();
    const double tEnd = t0 + scenario_.robot.stepTimeS;
    auto stopped = [&] { return robot_.stopGeneration_.load() != stopGeneration; };
    if (stopped()) {
        m.outcome = MotionOutcome::Stopped;
        m.reason = "stopped";
        m.completedAtS = t0;
        return m;
    }
    lock.unlock();
    const double reached = clock_.advanceTo(tEnd, stopped);
    lock.lock();
    Epoch e = history_.back();
    e.tS = reached;
    if (reached < tEnd) {
        // Stopped part-way (only possible with real-time pacing): the fraction of the motion
        // done by then.
        const double f = (reached - t0) / (tEnd - t0);
        e.joints.stageMm = from.stageMm + f * (target.stageMm - from.stageMm);
        e.joints.alphaDeg = from.alphaDeg + f * (target.alphaDeg - from.alphaDeg);
        e.joints.betaDeg = from.betaDeg + f * (target.betaDeg - from.betaDeg);
        e.joints.depthMm = from.depthMm + f * (target.depthMm - from.depthMm);
        m.outcome = MotionOutcome::Stopped;
        m.reason = "stopped";
    } else {
        e.joints = target;
    }
    pushEpoch(e);
    m.completedAtS = reached;
    return m;
}

}  // namespace vrcm
