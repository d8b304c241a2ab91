#include "app/planner/logic/CalibrationLogic.h"

#include <algorithm>

#include "app/planner/logic/DevicesLogic.h"
#include "app/planner/logic/RunController.h"
#include "app/planner/logic/PlannerText.h"

namespace vrcm {

const char* toString(CalibrationKind kind) {
    switch (kind) {
        case CalibrationKind::Pivot: return "pivot";
        case CalibrationKind::Spin: return "spin";
        case CalibrationKind::Stage: return "stage";
    }
    return "?";
}


CalibrationLogic::CalibrationLogic(RunController& jobs, DevicesLogic& devices, LogSink log, QObject* parent)
    : QObject(parent), jobs_(jobs), devices_(devices), log_(std::move(log)) {
    qRegisterMetaType<vrcm::CalibrationKind>();
    // A background failure during a calibration (an exception on the worker).
    connect(&jobs_, &RunController::backgroundFailed, this, [this](const QString& why) {
        if (!running_) return;
        const CalibrationKind kind = *running_;
        running_.reset();
        if (log_) log_(LogLevel::Error, why.toStdString());
        emit failed(kind, why);
    });
    connect(&devices_, &DevicesLogic::connected, this, [this] {
        if (ideal_ && !idealAvailable()) (void)setIdealSelected(false);
        emit changed();
    });
    connect(&devices_, &DevicesLogic::disconnected, this, [this] {
        if (ideal_) (void)setIdealSelected(false);
        emit changed();
    });
    connect(&devices_, &DevicesLogic::connectFailed, this, [this] {
        if (ideal_) (void)setIdealSelected(false);
        emit changed();
    });
}

CalibrationLogic::~CalibrationLogic() = default;

Status CalibrationLogic::run(CalibrationKind kind) {
    if (jobs_.busy()) return Status::refused("a run or calibration is under way");
    if (!devices_.isConnected()) return Status::refused("Connect the devices first (Devices panel).");
    if (kind == CalibrationKind::Spin && !store_.tipForSpin())
        return Status::badInput("Run the pivot calibration first: the spin calibration orients the axis with the tip.");
    DeviceHub& hub = devices_.hub();
    // The monitored devices: the panel's status and progress follow the samples.
    MonitoredTracker* tracker = hub.tracker();
    GuardedRobot* robot = hub.robot();
    if (robot->state() == DeviceState::Connected) (void)robot->request(DeviceRequest::Enable);
    // What the devices offer: a simulated person (else a person moves the tool), the
    // tracker's nominal accuracy (the pivot threshold), the truth (the review's errors).
    HandHeldMotion* hand = hub.handHeld();
    const TrackerSpec* model = hub.trackerModel();
    const GroundTruth* truth = hub.truth();
    const CalibrationOptions opts;
    running_ = kind;
    samples0_ = devices_.samplesDrawn();
    expected_ = kind == CalibrationKind::Pivot ? opts.pivotPoses
                : kind == CalibrationKind::Spin ? opts.spinPoses
                                                : 7 * opts.stage.samplesPerStation;
    if (log_) log_(LogLevel::Info, std::string(toString(kind)) + " calibration started.");
    emit started(kind);
    const Vector3d tip = store_.tipForSpin().value_or(Vector3d::Zero());
    // Runs on the GUI thread once the worker is done: keep the result for review.
    auto finish = [this, kind](std::string html, bool ok, std::function<void()> keep) {
        return [this, kind, html, ok, keep] {
            running_.reset();
            if (ok) keep();
            if (log_)
                log_(LogLevel::Info, std::string(toString(kind)) + " calibration " +
                                         (ok ? "done: review and accept it" : "refused") + ".");
            emit finished(kind, ok, QString::fromStdString(html));
        };
    };
    jobs_.startBackground(
        [=]() -> std::function<void()> {
            if (kind == CalibrationKind::Pivot) {
                const PivotProcedureResult r = pivotCalibration(*tracker, hand, opts, model);
                return finish(pivotReportHtml(r, truth), r.fit.ok(), [this, r] {
                    store_.pendingTip = r.fit.tipInSensorMm;
                    store_.pendingPivotRmsMm = r.fit.rmsErrorMm;
                });
            }
            if (kind == CalibrationKind::Spin) {
                const SpinProcedureResult r = spinCalibration(*tracker, hand, tip, opts);
                return finish(spinReportHtml(r, truth), r.fit.ok(), [this, r] {
                    store_.pendingAxis = r.fit.axisInSensor;
                    store_.pendingSpinErrorDeg = r.fit.errorDeg;
                });
            }
            const StageProcedureResult r = stageCalibration(*tracker, *robot, opts);
            return finish(stageReportHtml(r, truth), r.fit.ok(), [this, r] {
                store_.pendingStage = makeStageCalibration(r.fit);
                store_.pendingStageResidualMm = r.fit.residualRmsMm;
            });
        },
        robot);
    return {};
}

int CalibrationLogic::progressPercent() const {
    if (!running_) return 0;
    const long long n = devices_.samplesDrawn() - samples0_;
    return int(std::clamp<long long>(100 * n / std::max(1, expected_), 0, 99));
}

void CalibrationLogic::accept(CalibrationKind kind) {
    // The result under review, and how well it was made, become the accepted ones.
    const auto take = [](auto& accepted, auto& pending, auto& quality, auto& pendingQuality, std::string& from) {
        if (!pending) return false;
        accepted = pending;
        quality = pendingQuality;
        from.clear();
        pending.reset();
        pendingQuality.reset();
        return true;
    };
    CalibrationStore& s = store_;
    const bool changedAny =
        kind == CalibrationKind::Pivot  ? take(s.tip, s.pendingTip, s.pivotRmsMm, s.pendingPivotRmsMm, s.tipFrom)
        : kind == CalibrationKind::Spin ? take(s.axis, s.pendingAxis, s.spinErrorDeg, s.pendingSpinErrorDeg, s.axisFrom)
                                        : take(s.stage, s.pendingStage, s.stageResidualMm, s.pendingStageResidualMm, s.stageFrom);
    if (!changedAny) return;
    if (log_) log_(LogLevel::Info, std::string(toString(kind)) + " calibration accepted.");
    emit accepted(kind);
    emit changed();
}

void CalibrationLogic::discard(CalibrationKind kind) {
    const bool have = kind == CalibrationKind::Pivot  ? store_.tip || store_.pendingTip
                      : kind == CalibrationKind::Spin ? store_.axis || store_.pendingAxis
                                                      : store_.stage || store_.pendingStage;
    if (!have) return;
    if (kind == CalibrationKind::Pivot) store_.tip = store_.pendingTip = std::nullopt;
    if (kind == CalibrationKind::Spin) store_.axis = store_.pendingAxis = std::nullopt;
    if (kind == CalibrationKind::Stage) store_.stage = store_.pendingStage = std::nullopt;
    if (log_) log_(LogLevel::Info, std::string(toString(kind)) + " calibration discarded.");
    emit discarded(kind);
    emit changed();
}

void CalibrationLogic::reset() {
    store_.clear();
    emit changed();
}

bool CalibrationLogic::idealAvailable() const { return devices_.hub().truth() != nullptr; }

Status CalibrationLogic::setIdealSelected(bool ideal) {
    if (ideal && !idealAvailable()) return Status::refused("the ideal calibration needs the simulator (sim devices)");
    if (ideal == ideal_) return {};
    ideal_ = ideal;
    emit idealChanged(ideal);
    emit changed();
    return {};
}

bool CalibrationLogic::ready() const { return missingText().empty(); }

std::string CalibrationLogic::missingText() const {
    if (ideal_ && idealAvailable()) return {};
    std::string missing;
    const auto add = [&](bool have, CalibrationKind k) {
        if (!have) missing += (missing.empty() ? "" : ", ") + std::string(toString(k));
    };
    add(store_.tip.has_value(), CalibrationKind::Pivot);
    add(store_.axis.has_value(), CalibrationKind::Spin);
    add(store_.stage.has_value(), CalibrationKind::Stage);
    if (missing.empty()) return {};
    return "Not calibrated: " + missing +
           " (run and accept them, load a calibration file, or choose the ideal calibration in simulation).";
}

CalibrationSource CalibrationLogic::sourceForRun() const {
    if (ideal_ && idealAvailable()) return CalibrationSource::ideal();
    CalibrationSet set;
    set.tool = store_.tool();
    set.stage = *store_.stage;
    return CalibrationSource::givenSet(set);
}

Status CalibrationLogic::load(const std::string& path) {
    const Result<CalibrationFile> file = loadCalibrationFile(path);
    if (!file) {
        if (log_) log_(LogLevel::Error, file.message());
        return file.status();
    }
    accept(*file, fileNameOf(path));
    if (log_) log_(LogLevel::Info, "Calibration loaded from " + path);
    return {};
}

void CalibrationLogic::accept(const CalibrationFile& file, const std::string& source) {
    store_.acceptFile(file, source);
    if (ideal_) {
        ideal_ = false;
        emit idealChanged(false);
    }
    emit loaded();
    emit changed();
}

std::optional<CalibrationFile> CalibrationLogic::acceptedFile() const {
    if (!store_.anyAccepted()) return std::nullopt;
    return store_.toFile(devices_.hub().description());
}

Status CalibrationLogic::save(const std::string& path) const {
    if (!store_.anyAccepted()) return Status::refused("No accepted calibration to save.");
    const Status s = saveCalibrationFile(path, store_.toFile(devices_.hub().description()));
    if (log_) log_(s ? LogLevel::Info : LogLevel::Error, s ? "Calibration saved to " + path : s.message());
    return s;
}

std::string CalibrationLogic::acceptedHtml(CalibrationKind kind) const {
    if (kind == CalibrationKind::Stage)
        return store_.stage ? acceptedStageHtml(*store_.stage, devices_.hub().truth()) : std::string();
    return acceptedToolHtml(store_);
}

}  // namespace vrcm
