#pragma once
// Playing a session log (devices/session/SessionLog.h) back: the logic of the planner's
// File > Open session (issue 15; the planner's app/planner/logic/SessionReviewLogic.h): a
// cursor over the run's steps on the device clock, moved by a time slider (seek), step buttons
// (one session step at a time) and play/pause (time advances by the wall time given to
// advance(), times the speed; a display timer calls it). Plain C++, no Qt: a widget is to be a
// view of it, and the tests drive it without a display.
//
// Frames: frame k is the state after the log's step k (its "step" events, the planner's per-step
// view: what the live run showed). Frame -1 is the session's start, before any step. Times are
// device time in seconds since the session's start (0 at frame -1, StepEvent::simTimeS after).
// Every pose is in the tracker frame.
#include <optional>
#include <vector>

#include "devices/session/SessionLog.h"

namespace vrcm {

// The needle as the view draws it at the cursor: the simulator's truth when the log has it,
// else the controller's measurement; the sensor as the last OK tracker sample drew it.
struct PlayerNeedle {
    Vector3d tipMm = Vector3d::Zero();
    Vector3d baseMm = Vector3d::Zero();
    bool truth = false;
    std::optional<Pose> sensorToTracker;
};

class SessionPlayer {
public:
    explicit SessionPlayer(SessionLog log);

    const SessionLog& log() const { return log_; }
    int frames() const { return static_cast<int>(log_.steps.size()); }
    // Device time of frame k (0 for -1) and of the last frame (0 without steps).
    double frameTimeS(int k) const;
    double durationS() const;

    int frame() const { return frame_; }
    double timeS() const { return timeS_; }
    // The cursor moves to frame k (clamped to -1 .. frames()-1); playing continues from there.
    void seekFrame(int k);
    // The cursor moves to time t (clamped): the last frame at or before it.
    void seekTime(double tS);
    // One step either way; false at the end (or the start). Pauses.
    bool stepForward();
    bool stepBack();

    // Playback: device time advances `speed` times as fast as wall time. At the end it pauses.
    void play(double speed = 1.0);
    void pause() { playing_ = false; }
    bool playing() const { return playing_; }
    double speed() const { return speed_; }
    // While playing: advances by wallS of wall time; true when the frame changed.
    bool advance(double wallS);

    // The step at the cursor (null at frame -1), and every step up to it (a display is rebuilt
    // from these: RunProgress applies them in order).
    const StepEvent* step() const;
    std::vector<StepEvent> stepsUpTo() const;
    // The rotation stage's angles where the session started (truth, else the scenario's).
    Eigen::Vector2d startAnglesDeg() const;
    std::optional<PlayerNeedle> needle() const;
    // Operator actions up to the cursor's time.
    std::vector<LoggedOperator> operatorsUpTo() const;

private:
    SessionLog log_;
    std::vector<double> times_;  // per frame
    std::vector<int> lastOkSample_;  // per frame: index of the last OK sample by then, -1 none
    int frame_ = -1;
    double timeS_ = 0.0;
    bool playing_ = false;
    double speed_ = 1.0;
    double needleLengthMm_ = kNominalNeedleLengthMm;
};

}  // namespace vrcm
