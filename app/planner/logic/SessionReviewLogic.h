#pragma once
// File > Open session (issue 15, "Replay"): a recorded run (docs/session-log.md) played back in
// the station's views, in the manner of 3D Slicer's sequence browser. The station keeps its
// devices, plan and calibrations; while a session is open the 3D view, the plots, the search
// space with its path and the status bar show the session at its cursor
// (devices/session/SessionPlayer.h) instead of the live station. The cursor moves by a time
// slider (seekTime), by one step either way, or by playing at a speed (a timer at the display
// rate advances it by the wall time that passed). Starting a run or a calibration closes the
// session first (the live views come back); opening one is refused while a job is under way.
// QtCore only: the Session player bar is a view of it, the tests drive it without a display.
#include <QElapsedTimer>
#include <QObject>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/planner/logic/RunProgress.h"
#include "control/core/Error.h"
#include "devices/session/SessionPlayer.h"

class QTimer;

namespace vrcm {

class PlanningLogic;

class SessionReviewLogic : public QObject {
    Q_OBJECT
  public:
    explicit SessionReviewLogic(QObject* parent = nullptr);
    ~SessionReviewLogic() override;

    // Reads the log (readSessionLog: BadInput naming the file and line, Io when unreadable);
    // on error the open session, if any, stays as it was. A log cut by a crash opens up to its
    // last whole line (truncated() says so). The cursor starts at the session's start (before
    // the first step), paused.
    Status open(const std::string& path);
    void close();
    bool active() const { return player_ != nullptr; }
    const std::string& path() const { return path_; }
    bool truncated() const;
    // Valid while active().
    const SessionPlayer& player() const { return *player_; }
    // The session's scenario and plan (skin, reach, search space) for the views; without a
    // recorded scenario haveScenario() is false and there is no search space to draw.
    const PlanningLogic& planning() const { return *planning_; }
    // The run's parameters as recorded (the defaults when the log has none).
    const RunParameters& parameters() const { return progress_.parameters(); }

    // The cursor (each moves it and reports cursorMoved() when the frame or time changed).
    void seekFrame(int k);
    void seekTime(double tS);
    void stepForward();
    void stepBack();
    // Playback at `speed` times real time (from the start when at the end); pause().
    void play(double speed);
    void pause();
    void setSpeed(double speed);
    double speed() const { return speed_; }
    bool playing() const { return player_ && player_->playing(); }

    // What the display must draw since the last call: with `reset`, clear what the session's
    // drawing holds and apply `updates` from the start; else append them.
    struct Updates {
        bool reset = false;
        std::vector<ProgressUpdate> updates;
    };
    Updates takeUpdates();
    // The session's progress at the cursor (status texts as during the live run).
    const RunProgress& progress() const { return progress_; }
    // The needle at the cursor (the simulator's truth when recorded, else the measurement).
    std::optional<PlayerNeedle> needle() const;
    // "Frame 12 of 57 · t = 3.42 s of 11.40 s" (a frame is one of the run's step events, as the
    // live view drew them), and the session's one-line description
    // ("hybrid / jacobian / cross on table1-set1: ok, 11.40 s, 57 steps").
    std::string positionText() const;
    std::string descriptionText() const;
    // Operator actions up to the cursor, one line each ("t = 3.10 s: pause").
    std::vector<std::string> operatorLines() const;

  signals:
    void opened();
    void closed();
    void cursorMoved();
    void playingChanged(bool playing);

  private:
    // The progress from the session's start: the display's drawing is rebuilt (reset).
    void restartProgress(const Plan& plan, const RunParameters& params);
    // Moves the player's cursor by `move`, then brings the progress to the new frame (rebuilt
    // when it went back), reports cursorMoved() when it moved and playingChanged(false) when
    // playback stopped (a step, or the end).
    void moveCursor(const std::function<void(SessionPlayer&)>& move);
    void tick();

    std::string path_;
    std::unique_ptr<SessionPlayer> player_;
    std::unique_ptr<PlanningLogic> planning_;
    RunProgress progress_;
    int applied_ = -1;  // the last frame applied to progress_
    Updates pending_;
    double speed_ = 1.0;
    QTimer* timer_ = nullptr;
    QElapsedTimer wall_;
};

}  // namespace vrcm
