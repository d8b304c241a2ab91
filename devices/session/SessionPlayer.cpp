#include "devices/session/SessionPlayer.h"

#include <algorithm>

namespace vrcm {

SessionPlayer::SessionPlayer(SessionLog log) : log_(std::move(log)) {
    int sample = -1;
    std::size_t next = 0;
    for (const LoggedStep& s : log_.steps) {
        times_.push_back(std::max(s.step.simTimeS, times_.empty() ? 0.0 : times_.back()));
        // Samples drawn before this step's event in the log are what the view had by then.
        while (next < log_.samples.size() && log_.samples[next].event < s.event) {
            if (log_.samples[next].sample.status == ToolStatus::Ok) sample = static_cast<int>(next);
            ++next;
        }
        lastOkSample_.push_back(sample);
    }
    if (log_.scenario) {
        const NeedleSpec& n = log_.scenario->robot.needle;
        needleLengthMm_ = (n.tipMm - n.baseMm).norm();
    } else if (log_.calibration && log_.calibration->ok) {
        needleLengthMm_ = (log_.calibration->tool.tipInSensorMm - log_.calibration->tool.baseInSensorMm).norm();
    }
}

double SessionPlayer::frameTimeS(int k) const {
    if (k < 0 || times_.empty()) return 0.0;
    return times_[static_cast<std::size_t>(std::min(k, frames() - 1))];
}

double SessionPlayer::durationS() const { return times_.empty() ? 0.0 : times_.back(); }

void SessionPlayer::seekFrame(int k) {
    frame_ = std::clamp(k, -1, frames() - 1);
    timeS_ = frameTimeS(frame_);
}

void SessionPlayer::seekTime(double tS) {
    timeS_ = std::clamp(tS, 0.0, durationS());
    // The last frame at or before t (frames share a time when a step took none).
    const auto it = std::upper_bound(times_.begin(), times_.end(), timeS_ + 1e-12);
    frame_ = static_cast<int>(it - times_.begin()) - 1;
}

bool SessionPlayer::stepForward() {
    playing_ = false;
    if (frame_ + 1 >= frames()) return false;
    seekFrame(frame_ + 1);
    return true;
}

bool SessionPlayer::stepBack() {
    playing_ = false;
    if (frame_ < 0) return false;
    seekFrame(frame_ - 1);
    return true;
}

void SessionPlayer::play(double speed) {
    if (frames() == 0) return;
    speed_ = speed > 0.0 ? speed : 1.0;
    if (frame_ + 1 >= frames()) seekFrame(-1);  // at the end: play from the start
    playing_ = true;
}

bool SessionPlayer::advance(double wallS) {
    if (!playing_ || wallS <= 0.0) return false;
    const int before = frame_;
    const double t = timeS_ + wallS * speed_;
    if (t >= durationS()) {
        seekFrame(frames() - 1);
        playing_ = false;
    } else {
        seekTime(t);
    }
    return frame_ != before;
}

const StepEvent* SessionPlayer::step() const {
    return frame_ < 0 ? nullptr : &log_.steps[static_cast<std::size_t>(frame_)].step;
}

std::vector<StepEvent> SessionPlayer::stepsUpTo() const {
    std::vector<StepEvent> out;
    for (int k = 0; k <= frame_; ++k) out.push_back(log_.steps[static_cast<std::size_t>(k)].step);
    return out;
}

Eigen::Vector2d SessionPlayer::startAnglesDeg() const {
    if (log_.start && log_.start->haveTruth) return {log_.start->joints.alphaDeg, log_.start->joints.betaDeg};
    if (log_.scenario)
        return {log_.scenario->robot.rotationStage.startAlphaDeg, log_.scenario->robot.rotationStage.startBetaDeg};
    return Eigen::Vector2d::Zero();
}

std::optional<PlayerNeedle> SessionPlayer::needle() const {
    PlayerNeedle n;
    const StepEvent* e = step();
    if (e && e->haveTruth) {
        n.truth = true;
        n.tipMm = e->trueTipMm;
        n.baseMm = e->trueTipMm - needleLengthMm_ * e->trueDirection;
    } else if (e && e->haveMeasurement) {
        n.tipMm = e->measuredTipMm;
        n.baseMm = e->measuredTipMm - needleLengthMm_ * e->measuredDirection;
    } else if (log_.start && log_.start->haveTruth) {
        n.truth = true;
        n.tipMm = log_.start->tipMm;
        n.baseMm = log_.start->tipMm - needleLengthMm_ * log_.start->direction;
    } else {
        return std::nullopt;
    }
    if (frame_ >= 0) {
        const int s = lastOkSample_[static_cast<std::size_t>(frame_)];
        if (s >= 0) n.sensorToTracker = log_.samples[static_cast<std::size_t>(s)].sample.sensorToTracker;
    }
    return n;
}

std::vector<LoggedOperator> SessionPlayer::operatorsUpTo() const {
    std::vector<LoggedOperator> out;
    const double t0 = log_.start ? log_.start->timeS : 0.0;
    const int lastEvent = frame_ < 0 ? -1 : log_.steps[static_cast<std::size_t>(frame_)].event;
    for (const LoggedOperator& o : log_.operators)
        if (o.event <= lastEvent || (frame_ >= 0 && o.timeS - t0 <= timeS_)) out.push_back(o);
    return out;
}

}  // namespace vrcm
