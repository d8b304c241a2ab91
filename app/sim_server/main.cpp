// vrcm-sim-server: a scenario's simulated world served as "real" devices over OpenIGTLink, so
// the planner and `vrcm run` can drive it across process boundaries exactly as they drive a
// PlusServer tracker and a networked robot:
//   tracker: TRANSFORM "NeedleToTracker" with PLUS's status metadata (IgtlTrackerServer),
//   robot:   the vrcm robot protocol with the simulator extension (IgtlRobotServer).
// Binds 127.0.0.1 unless told otherwise. Two paces: realtime (the tracker streams at its rate
// and motions take their step time, in wall-clock time scaled by --speed) and lockstep (the
// world advances only when asked: each GET_TRANS yields the next sample, each motion completes
// at once; a run through it is the in-process run, sample for sample).
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "devices/CalibrationSimulated.h"
#include "devices/IgtlPacer.h"
#include "devices/IgtlRobotProtocol.h"
#include "devices/IgtlRobotServer.h"
#include "devices/IgtlSimulator.h"
#include "devices/IgtlTrackerServer.h"
#include "devices/IgtlWire.h"
#include "devices/ScenarioFile.h"
#include "devices/SimulatedWorld.h"

namespace {

using namespace vrcm;

std::atomic<bool> g_quit{false};
void onSignal(int) { g_quit = true; }

struct Options {
    std::string scenario;
    std::optional<unsigned long long> seed;
    std::string bind = "127.0.0.1";
    int trackerPort = 18944;
    int robotPort = robotproto::kDefaultPort;
    std::string tool = "NeedleToTracker";
    bool lockstep = false;
    double speed = 1.0;
    int headerVersion = 2;
    std::string portFile;
    bool quiet = false;
};

void help() {
    std::printf(
        "Usage: vrcm-sim-server --scenario NAME|FILE [options]\n\n"
        "Serves a scenario's simulated tracker and robot over OpenIGTLink.\n\n"
        "Options:\n"
        "  --scenario S          built-in scenario name or scenario file (required)\n"
        "  --seed N              seed of the simulated world (default: the scenario's)\n"
        "  --bind HOST           address to listen on (default 127.0.0.1)\n"
        "  --tracker-port P      tracker port (default 18944; 0 picks a free one)\n"
        "  --robot-port P        robot port (default 18946; 0 picks a free one)\n"
        "  --tool NAME           TRANSFORM device name (default NeedleToTracker)\n"
        "  --pace realtime|lockstep\n"
        "                        realtime (default): stream at the tracker's rate, motions take\n"
        "                        their step time; lockstep: one sample per GET_TRANS, motions at\n"
        "                        once (use the tracker URL with ?mode=poll)\n"
        "  --speed X             realtime only: play X times faster than real time (default 1)\n"
        "  --header-version 1|2  OpenIGTLink header of the tracker stream (default 2, with\n"
        "                        TransformStatus metadata; 1 sends valid poses only)\n"
        "  --port-file FILE      write 'tracker=P' and 'robot=P' lines once listening\n"
        "  --quiet               no connection log on stderr\n\n"
        "Stops on SIGINT or SIGTERM. Exit codes: 0 stopped, 2 bad input or cannot listen.\n");
}

int parsePort(const std::string& flag, const std::string& v) {
    char* end = nullptr;
    const long p = std::strtol(v.c_str(), &end, 10);
    if (v.empty() || *end != '\0' || p < 0 || p > 65535) {
        throw std::invalid_argument(flag + ": '" + v + "' is not a port (0..65535)");
    }
    return static_cast<int>(p);
}

Options parseArgs(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string f = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) throw std::invalid_argument(f + " needs a value");
            return argv[++i];
        };
        if (f == "--help" || f == "-h") {
            help();
            std::exit(0);
        } else if (f == "--scenario") {
            o.scenario = value();
        } else if (f == "--seed") {
            const std::string v = value();
            char* end = nullptr;
            errno = 0;
            const unsigned long long s = std::strtoull(v.c_str(), &end, 10);
            if (v.empty() || *end != '\0' || v[0] == '-' || errno == ERANGE) {
                throw std::invalid_argument("--seed: '" + v + "' is not a non-negative integer");
            }
            o.seed = s;
        } else if (f == "--bind") {
            o.bind = value();
        } else if (f == "--tracker-port") {
            o.trackerPort = parsePort(f, value());
        } else if (f == "--robot-port") {
            o.robotPort = parsePort(f, value());
        } else if (f == "--tool") {
            o.tool = value();
            if (o.tool.empty() || o.tool.size() > 20) {
                throw std::invalid_argument("--tool: a device name has 1 to 20 characters");
            }
        } else if (f == "--pace") {
            const std::string v = value();
            if (v != "realtime" && v != "lockstep") {
                throw std::invalid_argument("--pace: '" + v + "' is not realtime or lockstep");
            }
            o.lockstep = v == "lockstep";
        } else if (f == "--speed") {
            const std::string v = value();
            if (!parseNumber(v, o.speed) || !(o.speed > 0.0)) {
                throw std::invalid_argument("--speed: '" + v + "' is not a positive number");
            }
        } else if (f == "--header-version") {
            const std::string v = value();
            if (v != "1" && v != "2") throw std::invalid_argument("--header-version: 1 or 2");
            o.headerVersion = v == "1" ? 1 : 2;
        } else if (f == "--port-file") {
            o.portFile = value();
        } else if (f == "--quiet") {
            o.quiet = true;
        } else {
            throw std::invalid_argument("unknown option '" + f + "' (see --help)");
        }
    }
    if (o.scenario.empty()) throw std::invalid_argument("--scenario is required");
    return o;
}

// The current world, replaceable by SIM_RESET. The servers hold the forwarding devices below;
// every call but stop() runs with the world mutex held, so a reset never races a call.
class WorldHolder {
public:
    WorldHolder(Scenario s, std::optional<unsigned long long> seed) : scenario_(std::move(s)) {
        reset(seed);
    }
    void reset(std::optional<unsigned long long> seed) {
        auto w = std::make_shared<SimulatedWorld>(scenario_, seed);
        w->connectAndEnable();  // as `vrcm run` does in process
        std::lock_guard<std::mutex> lk(mu_);
        world_ = std::move(w);
    }
    std::shared_ptr<SimulatedWorld> world() const {
        std::lock_guard<std::mutex> lk(mu_);
        return world_;
    }
    const Scenario& scenario() const { return scenario_; }

private:
    Scenario scenario_;
    mutable std::mutex mu_;
    std::shared_ptr<SimulatedWorld> world_;
};

class ForwardingTracker : public Tracker {
public:
    explicit ForwardingTracker(WorldHolder& h) : h_(h) {}
    DeviceState state() const override { return h_.world()->tracker().state(); }
    DeviceAnswer request(DeviceRequest r) override { return h_.world()->tracker().request(r); }
    std::string toolName() const override { return h_.world()->tracker().toolName(); }
    std::optional<TrackerSample> nextSample(double timeoutS) override {
        return h_.world()->tracker().nextSample(timeoutS);
    }

private:
    WorldHolder& h_;
};

class ForwardingRobot : public Robot {
public:
    explicit ForwardingRobot(WorldHolder& h) : h_(h) {}
    DeviceState state() const override { return h_.world()->robot().state(); }
    DeviceAnswer request(DeviceRequest r) override { return h_.world()->robot().request(r); }
    MotionResult moveStage(const Vector3d& dq) override { return h_.world()->robot().moveStage(dq); }
    MotionResult rotate(double a, double b) override { return h_.world()->robot().rotate(a, b); }
    MotionResult insert(double d) override { return h_.world()->robot().insert(d); }
    void stop() override { h_.world()->robot().stop(); }

private:
    WorldHolder& h_;
};

std::string wordSafe(std::string s) {
    for (char& c : s)
        if (c == ' ' || c == '\t' || c == '=') c = '_';
    return s.empty() ? "unnamed" : s;
}

robotproto::Result simulatorCommand(const robotproto::Command& c, WorldHolder& holder,
                                    DevicePacer* pacer, unsigned long long& seed) {
    using robotproto::Outcome;
    using robotproto::Result;
    if (c.verb == robotproto::Verb::SimReset) {
        if (!c.text.empty()) {
            errno = 0;
            const unsigned long long s = std::strtoull(c.text.c_str(), nullptr, 10);
            if (errno == ERANGE) return Result{Outcome::BadCommand, std::nullopt, "seed too large"};
            seed = s;
        }
        holder.reset(seed);
        if (pacer) pacer->reanchor(holder.world()->clock().nowS());
        return Result{Outcome::Completed, holder.world()->clock().nowS(),
                      "seed=" + std::to_string(seed)};
    }
    std::shared_ptr<SimulatedWorld> w = holder.world();
    if (c.verb == robotproto::Verb::SimTruth) {
        IgtlSimulatorLink::Snapshot s;
        s.sensorToTracker = w->sensorToTracker();
        s.rcmToTracker = w->rcmToTracker();
        s.tip = w->tipInTracker();
        s.base = w->baseInTracker();
        s.axis = w->axisInTracker();
        s.joints = w->joints();
        s.stage = w->stageMatrix();
        s.tool = w->trueTool();
        return Result{Outcome::Completed, w->clock().nowS(), IgtlSimulatorLink::formatSnapshot(s)};
    }
    // SIM_CALIBRATE simulate|ideal
    const double t0 = w->clock().nowS();
    CalibrationSet cal;
    if (c.text == "simulate") {
        const SimulatedCalibrationReport rep = runSimulatedCalibrations(*w);
        if (!rep.ok) return Result{Outcome::Refused, w->clock().nowS(), rep.reason};
        cal = rep.calibration;
    } else {
        cal = idealCalibrations(*w);
    }
    const Matrix3d& m = cal.stage.matrix;
    std::vector<double> stage;
    for (int r = 0; r < 3; ++r)
        for (int col = 0; col < 3; ++col) stage.push_back(m(r, col));
    const std::string text =
        "tool " +
        formatNumbers({cal.tool.tipInSensorMm.x(), cal.tool.tipInSensorMm.y(),
                       cal.tool.tipInSensorMm.z(), cal.tool.baseInSensorMm.x(),
                       cal.tool.baseInSensorMm.y(), cal.tool.baseInSensorMm.z()}) +
        " stage " + formatNumbers(stage) + " simtime " + formatNumber(w->clock().nowS() - t0);
    return Result{Outcome::Completed, w->clock().nowS(), text};
}

}  // namespace

int main(int argc, char** argv) {
    Options o;
    Scenario scenario;
    try {
        o = parseArgs(argc, argv);
        scenario = loadScenario(o.scenario);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vrcm-sim-server: %s\n", e.what());
        return 2;
    }
    unsigned long long seed = o.seed.value_or(scenario.seed);
    WorldHolder holder(scenario, seed);
    ForwardingTracker tracker(holder);
    ForwardingRobot robot(holder);
    std::mutex worldMu;
    std::unique_ptr<DevicePacer> pacer;
    if (!o.lockstep) {
        pacer = std::make_unique<DevicePacer>(o.speed);
        pacer->anchor(holder.world()->clock().nowS());
    }
    const std::string hash = scenarioHash(scenarioToJson(scenario));
    std::mutex logMu;
    auto log = [&](const std::string& line) {
        if (o.quiet) return;
        std::lock_guard<std::mutex> lk(logMu);
        std::fprintf(stderr, "vrcm-sim-server: %s\n", line.c_str());
    };

    IgtlTrackerServerConfig tcfg;
    tcfg.host = o.bind;
    tcfg.port = o.trackerPort;
    tcfg.deviceName = o.tool;
    tcfg.pace = o.lockstep ? IgtlTrackerServerConfig::Pace::Lockstep
                           : IgtlTrackerServerConfig::Pace::Stream;
    tcfg.headerVersion = static_cast<std::uint16_t>(o.headerVersion);
    IgtlTrackerServer trackerServer(tracker, tcfg, &worldMu, pacer.get());
    trackerServer.log = log;

    IgtlRobotServerConfig rcfg;
    rcfg.host = o.bind;
    rcfg.port = o.robotPort;
    rcfg.robotName = "vrcm-sim";
    IgtlRobotServer robotServer(robot, rcfg, &worldMu, pacer.get());
    robotServer.log = log;
    robotServer.helloDetails = [&] {
        return "scenario=" + wordSafe(scenario.name) + " scenario_hash=" + hash +
               " seed=" + std::to_string(seed) + " pace=" + (o.lockstep ? "lockstep" : "realtime");
    };
    robotServer.simulator = [&](const robotproto::Command& c) {
        return simulatorCommand(c, holder, pacer.get(), seed);
    };

    try {
        trackerServer.start();
        robotServer.start();
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vrcm-sim-server: %s\n", e.what());
        return 2;
    }
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    std::signal(SIGPIPE, SIG_IGN);

    const std::string host = o.bind == "0.0.0.0" ? "127.0.0.1" : o.bind;
    std::printf("vrcm-sim-server: scenario %s, seed %llu, pace %s\n", scenario.name.c_str(), seed,
                o.lockstep ? "lockstep" : "realtime");
    std::printf("  tracker igtl://%s:%d/%s%s\n", host.c_str(), trackerServer.port(),
                o.tool.c_str(), o.lockstep ? "?mode=poll" : "");
    std::printf("  robot   igtl://%s:%d\n", host.c_str(), robotServer.port());
    std::fflush(stdout);
    if (!o.portFile.empty()) {
        // Written whole under a temporary name, then renamed: a reader never sees half of it.
        const std::string tmp = o.portFile + ".tmp";
        {
            std::ofstream f(tmp);
            f << "tracker=" << trackerServer.port() << "\nrobot=" << robotServer.port() << "\n";
        }
        if (std::rename(tmp.c_str(), o.portFile.c_str()) != 0) {
            std::fprintf(stderr, "vrcm-sim-server: cannot write --port-file %s\n",
                         o.portFile.c_str());
            return 2;
        }
    }
    while (!g_quit.load()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    log("stopping");
    if (pacer) pacer->cancel();
    robotServer.stop();
    trackerServer.stop();
    return 0;
}
