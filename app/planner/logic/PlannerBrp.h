#pragma once
// The planner as a ProstateBRP robot (`vrcm-planner --serve-brp [HOST:]PORT`; docs/brp.md, "In
// the planner"): the protocol of devices/brp (BrpProtocol, BrpServer) with the station's own
// logic as its robot side, so that navigation software drives the robot the operator watches,
// with everything the station shows and guards (the view, the Workflow panel's choice, the
// insertion question, Pause, Stop, E-STOP, the results and the log).
//   START_UP        connects the Devices panel's devices when they are not connected, then
//                   requires the calibrations the station would run with (the Calibration
//                   panel's accepted ones, or the ideal one): the operator makes and reviews
//                   them; the navigation software cannot accept them. The STATUS names what is
//                   missing.
//   MOVE_TO_TARGET  the target becomes the station's plan (logged, shown, in the Slicer link)
//                   and the Workflow panel's run starts (RunLogic::start(), with all its
//                   checks); its steps stream as CURRENT_POSITION; its end is the STATUS.
//   STOP            the run's Stop; EMERGENCY the station's E-STOP (the robot halted from the
//                   connection's thread at once, then the run's emergency stop).
// An E-STOP pressed at the station also holds the endpoint: no MOVE_TO_TARGET until the next
// START_UP, as after EMERGENCY.
// Threads: the protocol's worker (startUp, place) and reader (the rest) never touch the logic:
// they post to the GUI thread and wait, or read what the GUI thread left for them (the robot
// model, the needle). Every wait ends when the endpoint shuts down, so closing the window
// never waits for a navigation client.
#include <QObject>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "devices/brp/BrpProtocol.h"
#include "devices/brp/BrpServer.h"
#include "devices/files/Scenario.h"

namespace vrcm {

class PlannerLogic;
class Robot;
struct StepEvent;

class PlannerBrp : public QObject, public BrpBackend {
    Q_OBJECT
  public:
    // depthMm: the entry's distance back from a target sent without ENT_.
    PlannerBrp(PlannerLogic& logic, BrpServerConfig cfg, double depthMm);
    ~PlannerBrp() override;

    void start();  // listens (throws a Network Failure)
    int port() const;

    // GUI thread: the run's steps (the station's step observer), the needle while idle, the
    // scenario's robot (the reach check's model), the station's E-STOP.
    void onStep(const StepEvent& e);
    void setIdleNeedle(const std::optional<Pose>& needleToTracker);
    void setRobotModel(const RobotSpec& robot);
    void onStationEmergencyStop();

    // BrpBackend (the protocol's threads)
    Status startUp() override;
    std::string reachProblem(const Plan& plan) const override;
    RunResult place(const Plan& plan, const std::function<void(const Pose&)>& onNeedle) override;
    void clearStop() override;
    void requestStop() override;
    void emergencyStop() override;
    std::optional<Pose> needlePose() override;

  private:
    // Runs `f` on the GUI thread and waits for it; nullopt when the endpoint shuts down first.
    template <typename T>
    std::optional<T> onGui(std::function<T()> f);
    // The run of MOVE_TO_TARGET ended (number 0: the run under way, whichever it is).
    void onRunEnded(int number, const RunResult& r);

    PlannerLogic& logic_;
    std::unique_ptr<BrpProtocol> protocol_;
    std::unique_ptr<BrpServer> server_;

    mutable std::mutex mu_;
    std::condition_variable cv_;
    bool shutdown_ = false;
    bool estop_ = false;  // EMERGENCY or the station's E-STOP: held until START_UP
    bool stop_ = false;
    std::optional<RobotSpec> robot_;
    std::optional<Pose> needle_;
    // The run started for MOVE_TO_TARGET: its number, its needle poses not yet sent, its end.
    int runNumber_ = 0;
    std::deque<Pose> pending_;
    std::optional<RunResult> ended_;
    Robot* runRobot_ = nullptr;  // its robot, for EMERGENCY from the connection's thread
};

}  // namespace vrcm
