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

#include "devices/igtl/server/IgtlPacer.h"
#include "control/core/Error.h"
#include "control/core/Text.h"
#include "devices/igtl/server/IgtlRobotServer.h"
#include "devices/igtl/IgtlSimulator.h"
#include "devices/igtl/server/ServedSimulation.h"
#include "devices/igtl/server/IgtlTrackerServer.h"
#include "devices/igtl/IgtlWire.h"
#include "devices/igtl/SharedSecret.h"
#include "devices/files/ScenarioFile.h"
#include "devices/sim/SimulatedWorld.h"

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
    std::string secretFile;
    bool quiet = false;
    bool asHardware = false;
    double trackerClockOffsetS = 0.0;
    double robotClockOffsetS = 0.0;
};

void help() {
    std::printf(
        "Usage: vrcm-sim-server --scenario NAME|FILE [options]\n\n"
        "Serves a scenario's simulated tracker and robot over OpenIGTLink.\n\n"
        "Options:\n"
        "  --scenario S          built-in scenario name or scenario file (required)\n"
        "  --seed N              seed of the simulated world (default: the scenario's)\n"
        "  --bind HOST           address to listen on (default 127.0.0.1; any other address\n"
        "                        needs --secret-file)\n"
        "  --secret-file FILE    the robot's shared secret (first line, 16+ characters, a file\n"
        "                        only its owner can read); controllers must prove it (AUTH)\n"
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
        "  --tracker-clock-offset S, --robot-clock-offset S\n"
        "                        add S >= 0 seconds to every tracker timestamp / robot device\n"
        "                        time sent: devices on clocks of their own (with --as-hardware)\n"
        "  --as-hardware         serve the devices as real ones are: the robot's HELLO names no\n"
        "                        scenario and SIM_ commands are refused, so a client gets no\n"
        "                        ground truth, no shared clock and no world reset (realtime pace\n"
        "                        at speed 1 only)\n"
        "  --quiet               no connection log on stderr\n\n"
        "Stops on SIGINT or SIGTERM. Exit codes: 0 stopped, 2 bad input or cannot listen.\n");
}

int parsePort(const std::string& flag, const std::string& v) {
    char* end = nullptr;
    const long p = std::strtol(v.c_str(), &end, 10);
    if (v.empty() || *end != '\0' || p < 0 || p > 65535) {
        throw Failure(ErrorKind::BadInput, flag + ": '" + v + "' is not a port (0..65535)");
    }
    return static_cast<int>(p);
}

Options parseArgs(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string f = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) throw Failure(ErrorKind::BadInput, f + " needs a value");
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
                throw Failure(ErrorKind::BadInput, "--seed: '" + v + "' is not a non-negative integer");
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
                throw Failure(ErrorKind::BadInput, "--tool: a device name has 1 to 20 characters");
            }
        } else if (f == "--pace") {
            const std::string v = value();
            if (v != "realtime" && v != "lockstep") {
                throw Failure(ErrorKind::BadInput, "--pace: '" + v + "' is not realtime or lockstep");
            }
            o.lockstep = v == "lockstep";
        } else if (f == "--speed") {
            const std::string v = value();
            if (!parseNumber(v, o.speed) || !(o.speed > 0.0)) {
                throw Failure(ErrorKind::BadInput, "--speed: '" + v + "' is not a positive number");
            }
        } else if (f == "--header-version") {
            const std::string v = value();
            if (v != "1" && v != "2") throw Failure(ErrorKind::BadInput, "--header-version: 1 or 2");
            o.headerVersion = v == "1" ? 1 : 2;
        } else if (f == "--port-file") {
            o.portFile = value();
        } else if (f == "--secret-file") {
            o.secretFile = value();
        } else if (f == "--quiet") {
            o.quiet = true;
        } else if (f == "--as-hardware") {
            o.asHardware = true;
        } else if (f == "--tracker-clock-offset" || f == "--robot-clock-offset") {
            const std::string v = value();
            double s = 0.0;
            if (!parseNumber(v, s) || !(s >= 0.0 && s <= 1e9)) {
                throw Failure(ErrorKind::BadInput,
                              f + ": '" + v + "' is not a number of seconds in [0, 1e9]");
            }
            (f == "--tracker-clock-offset" ? o.trackerClockOffsetS : o.robotClockOffsetS) = s;
        } else {
            throw Failure(ErrorKind::BadInput, "unknown option '" + f + "' (see --help)");
        }
    }
    if (o.scenario.empty()) throw Failure(ErrorKind::BadInput, "--scenario is required");
    if (o.asHardware && (o.lockstep || o.speed != 1.0)) {
        // Hardware runs in real time: a client without the simulator's clock takes its own as
        // the time base, which only real time keeps in step with the devices' stamps.
        throw Failure(
            ErrorKind::BadInput,
            "--as-hardware needs --pace realtime and --speed 1 (hardware runs in real time)");
    }
    if ((o.trackerClockOffsetS != 0.0 || o.robotClockOffsetS != 0.0) && !o.asHardware) {
        // A simulator's clients take its clock as the run's time base: clocks of their own
        // are hardware's.
        throw Failure(ErrorKind::BadInput,
                      "--tracker-clock-offset and --robot-clock-offset need --as-hardware");
    }
    return o;
}

}  // namespace

int main(int argc, char** argv) {
    Options o;
    Scenario scenario;
    try {
        o = parseArgs(argc, argv);
        scenario = loadScenario(o.scenario);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vrcm-sim-server: %s\n", vrcm::oneLine(e.what()).c_str());
        return 2;
    }
    std::string secret;
    if (!o.secretFile.empty()) {
        const Result<std::string> s = readSecretFile(o.secretFile);
        if (!s) {
            std::fprintf(stderr, "vrcm-sim-server: --secret-file: %s\n", oneLine(s.message()).c_str());
            return 2;
        }
        secret = *s;
    }
    ServedSimulation sim(scenario, o.seed.value_or(scenario.seed));
    std::mutex worldMu;
    std::unique_ptr<DevicePacer> pacer;
    if (!o.lockstep) {
        pacer = std::make_unique<DevicePacer>(o.speed);
        pacer->anchor(sim.world()->clock().nowS());
    }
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
    tcfg.clockOffsetS = o.trackerClockOffsetS;
    IgtlTrackerServer trackerServer(sim.tracker(), tcfg, &worldMu, pacer.get());
    trackerServer.log = log;

    IgtlRobotServerConfig rcfg;
    rcfg.host = o.bind;
    rcfg.port = o.robotPort;
    rcfg.robotName = "vrcm-sim";
    rcfg.secret = secret;
    rcfg.clockOffsetS = o.robotClockOffsetS;
    IgtlRobotServer robotServer(sim.robot(), rcfg, &worldMu, pacer.get());
    robotServer.log = log;
    if (!o.asHardware) {
        robotServer.helloDetails = [&] {
            return sim.helloDetails(o.lockstep ? "lockstep" : "realtime");
        };
        robotServer.simulator = [&](const robotproto::Command& c) {
            return sim.handle(c, pacer.get());
        };
    }

    try {
        trackerServer.start();
        robotServer.start();
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vrcm-sim-server: %s\n", vrcm::oneLine(e.what()).c_str());
        return 2;
    }
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    std::signal(SIGPIPE, SIG_IGN);

    const std::string host = o.bind == "0.0.0.0" ? "127.0.0.1" : o.bind;
    std::printf("vrcm-sim-server: scenario %s, seed %llu, pace %s%s\n", scenario.name.c_str(),
                sim.seed(), o.lockstep ? "lockstep" : "realtime",
                o.asHardware ? ", as hardware (no ground truth)" : "");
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
