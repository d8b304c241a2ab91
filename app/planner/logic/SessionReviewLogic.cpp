#include "app/planner/logic/SessionReviewLogic.h"

#include <QTimer>

#include <cstdio>

#include "app/planner/logic/PlanningLogic.h"

namespace vrcm {

namespace {
constexpr int kTickMs = 33;  // the display rate while playing
}

SessionReviewLogic::SessionReviewLogic(QObject* parent)
    : QObject(parent), planning_(std::make_unique<PlanningLogic>()) {
    timer_ = new QTimer(this);
    timer_->setInterval(kTickMs);
    connect(timer_, &QTimer::timeout, this, [this] { tick(); });
}

SessionReviewLogic::~SessionReviewLogic() = default;

Status SessionReviewLogic::open(const std::string& path) {
    Result<SessionLog> log = readSessionLog(path);
    if (!log.ok()) return Status::failure(log.error());
    if (active()) close();
    path_ = path;
    player_ = std::make_unique<SessionPlayer>(std::move(log.value()));
    const SessionLog& l = player_->log();
    planning_ = std::make_unique<PlanningLogic>();
    Plan plan;
    if (l.plan) plan = *l.plan;
    if (l.scenario) {
        planning_->setScenario(*l.scenario);
        if (l.plan)
            planning_->setPlan(*l.plan);
        else
            plan = planning_->plan();
    } else if (l.plan) {
        planning_->setPlan(*l.plan);
    }
    restartProgress(plan, l.params.value_or(RunParameters{}));
    player_->seekFrame(-1);
    emit opened();
    emit cursorMoved();
    return {};
}

void SessionReviewLogic::close() {
    if (!active()) return;
    const bool wasPlaying = playing();
    timer_->stop();
    player_.reset();
    path_.clear();
    progress_ = RunProgress{};
    applied_ = -1;
    pending_ = Updates{};
    if (wasPlaying) emit playingChanged(false);
    emit closed();
}

bool SessionReviewLogic::truncated() const { return active() && player_->log().truncated; }

void SessionReviewLogic::restartProgress(const Plan& plan, const RunParameters& params) {
    progress_ = RunProgress{};
    progress_.begin(plan, params);
    const Eigen::Vector2d start = player_->startAnglesDeg();
    progress_.setStart(start.x(), start.y());
    applied_ = -1;
    pending_ = Updates{};
    pending_.reset = true;
}

void SessionReviewLogic::moveCursor(const std::function<void(SessionPlayer&)>& move) {
    if (!active()) return;
    const bool wasPlaying = playing();
    const int frameBefore = player_->frame();
    const double timeBefore = player_->timeS();
    move(*player_);
    if (wasPlaying && !player_->playing()) {  // a step paused it, or playback reached the end
        timer_->stop();
        emit playingChanged(false);
    }
    const int f = player_->frame();
    if (f < applied_) {
        // Back in time: the drawing is rebuilt from the session's start.
        const Plan plan = progress_.plan();
        const RunParameters params = progress_.parameters();
        restartProgress(plan, params);
    }
    for (int k = applied_ + 1; k <= f; ++k)
        pending_.updates.push_back(
            progress_.apply(player_->log().steps[static_cast<std::size_t>(k)].step));
    applied_ = f;
    if (f != frameBefore || player_->timeS() != timeBefore) emit cursorMoved();
}

void SessionReviewLogic::seekFrame(int k) {
    moveCursor([k](SessionPlayer& p) { p.seekFrame(k); });
}

void SessionReviewLogic::seekTime(double tS) {
    moveCursor([tS](SessionPlayer& p) { p.seekTime(tS); });
}

void SessionReviewLogic::stepForward() {
    moveCursor([](SessionPlayer& p) { p.stepForward(); });  // pauses
}

void SessionReviewLogic::stepBack() {
    moveCursor([](SessionPlayer& p) { p.stepBack(); });  // pauses
}

void SessionReviewLogic::play(double speed) {
    if (!active() || player_->frames() == 0) return;
    if (speed > 0.0) speed_ = speed;
    moveCursor([this](SessionPlayer& p) { p.play(speed_); });  // from the start when at the end
    wall_.restart();
    timer_->start();
    emit playingChanged(true);
}

void SessionReviewLogic::pause() {
    if (!playing()) return;
    player_->pause();
    timer_->stop();
    emit playingChanged(false);
}

void SessionReviewLogic::setSpeed(double speed) {
    if (!(speed > 0.0)) return;
    speed_ = speed;
    if (playing()) {
        tick();  // the time so far at the old speed
        if (playing()) player_->play(speed_);
    }
}

void SessionReviewLogic::tick() {
    if (!playing()) return;
    const double wallS = static_cast<double>(wall_.nsecsElapsed()) / 1e9;
    wall_.restart();
    moveCursor([wallS](SessionPlayer& p) { p.advance(wallS); });  // stops at the end
}

SessionReviewLogic::Updates SessionReviewLogic::takeUpdates() {
    Updates out = std::move(pending_);
    pending_ = Updates{};
    return out;
}

std::optional<PlayerNeedle> SessionReviewLogic::needle() const {
    if (!active()) return std::nullopt;
    return player_->needle();
}

std::string SessionReviewLogic::positionText() const {
    if (!active()) return {};
    char buf[160];
    std::snprintf(buf, sizeof buf, "Frame %d of %d · t = %.2f s of %.2f s", player_->frame() + 1,
                  player_->frames(), player_->timeS(), player_->durationS());
    return buf;
}

std::string SessionReviewLogic::descriptionText() const {
    if (!active()) return {};
    const SessionLog& l = player_->log();
    const RunParameters& p = progress_.parameters();
    std::string s = std::string(toString(p.workflow)) + " / " + toString(p.strategy) + " / " +
                    toString(p.heuristic);
    if (!l.scenarioName.empty())
        s += " on " + l.scenarioName;
    else if (l.scenario)
        s += " on " + l.scenario->name;
    char buf[160];
    if (l.result) {
        std::snprintf(buf, sizeof buf, ": %s, %.2f s, %d steps", toString(l.result->status),
                      l.result->simTimeS, player_->frames());
    } else {
        std::snprintf(buf, sizeof buf, ": no result (cut short), %d steps", player_->frames());
    }
    s += buf;
    if (l.truncated) s += " · last line cut (" + l.truncation + ")";
    return s;
}

std::vector<std::string> SessionReviewLogic::operatorLines() const {
    std::vector<std::string> out;
    if (!active()) return out;
    const double t0 = player_->log().start ? player_->log().start->timeS : 0.0;
    for (const LoggedOperator& o : player_->operatorsUpTo()) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "t = %.2f s: %s", o.timeS - t0, toString(o.action));
        out.push_back(o.detail.empty() ? std::string(buf)
                                       : std::string(buf) + " (" + o.detail + ")");
    }
    return out;
}

}  // namespace vrcm
