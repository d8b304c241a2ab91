#include "devices/igtl/IgtlSimulator.h"

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "control/core/Text.h"
#include "devices/igtl/IgtlWire.h"

namespace vrcm {

using robotproto::Command;
using robotproto::Outcome;
using robotproto::Reply;
using robotproto::Verb;

namespace {

std::vector<std::string> words(const std::string& s) {
    std::vector<std::string> out;
    std::istringstream in(s);
    std::string w;
    while (in >> w) out.push_back(w);
    return out;
}

// Reads "key n1 ... nk" groups in order; throws a Protocol Failure naming the key.
class GroupReader {
public:
    explicit GroupReader(const std::string& text) : w_(words(text)) {}
    std::vector<double> read(const char* key, std::size_t n) {
        if (i_ >= w_.size() || w_[i_] != key) throw Failure(ErrorKind::Protocol, std::string("expected '") + key + "'");
        ++i_;
        std::vector<double> out;
        for (std::size_t k = 0; k < n; ++k, ++i_) {
            double v = 0.0;
            if (i_ >= w_.size() || !parseNumber(w_[i_], v)) {
                throw Failure(ErrorKind::Protocol, std::string("'") + key + "' needs " + std::to_string(n) + " numbers");
            }
            out.push_back(v);
        }
        return out;
    }
    Pose readPose(const char* key) {
        Pose p;
        if (!poseFromNumbers(read(key, 12), p)) {
            throw Failure(ErrorKind::Protocol, std::string("'") + key + "' is not a rigid transform");
        }
        return p;
    }
    bool more() const { return i_ < w_.size(); }
    void finish() const {
        if (i_ != w_.size()) throw Failure(ErrorKind::Protocol, "trailing words");
    }

private:
    std::vector<std::string> w_;
    std::size_t i_ = 0;
};

Vector3d vec(const std::vector<double>& v, std::size_t at = 0) {
    return Vector3d(v[at], v[at + 1], v[at + 2]);
}

std::vector<double> rowMajor(const Matrix3d& m) {
    std::vector<double> v;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) v.push_back(m(r, c));
    return v;
}

Matrix3d fromRowMajor(const std::vector<double>& v) {
    Matrix3d m;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m(r, c) = v[r * 3 + c];
    return m;
}

std::vector<double> cat(std::initializer_list<Vector3d> vs) {
    std::vector<double> out;
    for (const Vector3d& v : vs) out.insert(out.end(), {v.x(), v.y(), v.z()});
    return out;
}

}  // namespace

std::optional<SimulatorHello> parseSimulatorHello(const std::string& helloText) {
    const std::vector<std::string> w = words(helloText);
    if (w.size() < 2 || w[0] != robotproto::kProtocol || w[1] != "vrcm-sim") return std::nullopt;
    SimulatorHello h;
    h.robotName = w[1];
    bool haveSeed = false;
    for (std::size_t i = 2; i < w.size(); ++i) {
        const std::size_t eq = w[i].find('=');
        if (eq == std::string::npos) continue;
        const std::string k = w[i].substr(0, eq);
        const std::string v = w[i].substr(eq + 1);
        if (k == "scenario") h.scenario = v;
        if (k == "scenario_hash") h.scenarioHash = v;
        if (k == "pace") h.pace = v;
        if (k == "seed") {
            char* end = nullptr;
            h.seed = std::strtoull(v.c_str(), &end, 10);
            haveSeed = end && *end == '\0' && !v.empty();
        }
    }
    if (!haveSeed || h.scenarioHash.empty()) return std::nullopt;
    return h;
}

std::string IgtlSimulatorLink::formatSnapshot(const Snapshot& s) {
    const JointValues& j = s.joints;
    return "sensor " + shortest(poseNumbers(s.sensorToTracker)) + " rcm " +
           shortest(poseNumbers(s.rcmToTracker)) + " tip " + shortest(cat({s.tip})) +
           " base " + shortest(cat({s.base})) + " axis " + shortest(cat({s.axis})) +
           " joints " +
           shortest({j.stageMm.x(), j.stageMm.y(), j.stageMm.z(), j.alphaDeg, j.betaDeg,
                          j.depthMm}) +
           " stage " + shortest(rowMajor(s.stage)) + " tool " +
           shortest(cat({s.tool.tipInSensorMm, s.tool.baseInSensorMm}));
}

Result<IgtlSimulatorLink::Snapshot> IgtlSimulatorLink::parseSnapshot(const std::string& text) {
    try {
        GroupReader r(text);
        Snapshot s;
        s.sensorToTracker = r.readPose("sensor");
        s.rcmToTracker = r.readPose("rcm");
        s.tip = vec(r.read("tip", 3));
        s.base = vec(r.read("base", 3));
        s.axis = vec(r.read("axis", 3));
        const std::vector<double> j = r.read("joints", 6);
        s.joints.stageMm = vec(j);
        s.joints.alphaDeg = j[3];
        s.joints.betaDeg = j[4];
        s.joints.depthMm = j[5];
        s.stage = fromRowMajor(r.read("stage", 9));
        const std::vector<double> tool = r.read("tool", 6);
        s.tool.tipInSensorMm = vec(tool, 0);
        s.tool.baseInSensorMm = vec(tool, 3);
        r.finish();
        return s;
    } catch (const Failure& f) {
        return f.error();
    }
}

IgtlSimulatorLink::IgtlSimulatorLink(IgtlRobotClient& robot) : robot_(robot) {
    const auto h = parseSimulatorHello(robot.robotHello());
    if (!h) {
        throw Failure(ErrorKind::BadInput,
                      "the robot at " + robot.config().host + ":" + std::to_string(robot.config().port) +
                          " is not a vrcm-sim-server (it says '" + robot.robotHello() + "')");
    }
    hello_ = *h;
}

Reply IgtlSimulatorLink::callOrThrow(const Command& c) const {
    const vrcm::Result<Reply> r = robot_.call(c);
    if (!r) throw Failure(r.error().kind, "simulator link: " + robotproto::formatCommand(c) + ": " + r.message());
    return *r;
}

SimulatorInfo IgtlSimulatorLink::info() const {
    SimulatorInfo i;
    i.scenario = hello_.scenario;
    i.scenarioHash = hello_.scenarioHash;
    i.seed = hello_.seed;
    return i;
}

Status IgtlSimulatorLink::reset(std::optional<unsigned long long> seed) {
    try {
        const Reply r =
            callOrThrow(Command{Verb::SimReset, {}, seed ? std::to_string(*seed) : std::string()});
        if (r.outcome != Outcome::Completed) {
            return Status::refused("simulator link: SIM_RESET refused: " + r.reason);
        }
    } catch (const Failure& f) {
        return Status::failure(f.error());
    }
    if (seed) hello_.seed = *seed;
    cache_.reset();
    return {};
}

Status IgtlSimulatorLink::setPlaybackSpeed(double) {
    return Status::refused("the served simulator's pace is its own (vrcm-sim-server --pace, --speed)");
}

Result<WorldCalibration> IgtlSimulatorLink::calibrate(const std::string& mode) {
    Reply r;
    try {
        r = callOrThrow(Command{Verb::SimCalibrate, {}, mode});
    } catch (const Failure& f) {
        return f.error();
    }
    cache_.reset();
    if (r.outcome == Outcome::BadCommand) return Error{ErrorKind::BadInput, "SIM_CALIBRATE: " + r.reason};
    if (r.outcome != Outcome::Completed) return Error{ErrorKind::Refused, r.reason};
    Result<WorldCalibration> c = parseCalibration(r.reason);
    if (!c) return Error{ErrorKind::Fault, "SIM_CALIBRATE reply: " + c.message()};
    return c;
}

std::string IgtlSimulatorLink::formatCalibration(const WorldCalibration& c) {
    std::string t = "tool " + shortest(cat({c.tool.tipInSensorMm, c.tool.baseInSensorMm})) +
                    " stage " + shortest(rowMajor(c.stage.matrix)) + " simtime " +
                    shortest(c.simTimeS);
    if (c.precision)
        t += " precision " + shortest(std::vector<double>{c.precision->tipStandardErrorMm,
                                                          c.precision->spinErrorDeg,
                                                          c.precision->stageMoveErrorFraction,
                                                          c.precision->stageMoveErrorBound});
    return t;
}

Result<WorldCalibration> IgtlSimulatorLink::parseCalibration(const std::string& text) {
    try {
        GroupReader g(text);
        WorldCalibration c;
        const std::vector<double> tool = g.read("tool", 6);
        c.tool.tipInSensorMm = vec(tool, 0);
        c.tool.baseInSensorMm = vec(tool, 3);
        c.stage.matrix = fromRowMajor(g.read("stage", 9));
        c.simTimeS = g.read("simtime", 1)[0];
        if (g.more()) {  // servers before 2026-12-24 send no precision
            const std::vector<double> p = g.read("precision", 4);
            c.precision = CalibrationPrecision{p[0], p[1], p[2], p[3]};
        }
        g.finish();
        return c;
    } catch (const Failure& f) {
        return f.error();
    }
}

const IgtlSimulatorLink::Snapshot& IgtlSimulatorLink::snap() const {
    if (cache_ && (lost_ || cacheChange_ == robot_.changeCount())) return *cache_;
    const std::uint64_t change = robot_.changeCount();
    std::string error;
    ErrorKind kind = ErrorKind::Protocol;
    Snapshot s;
    const vrcm::Result<Reply> r = robot_.call(Command{Verb::SimTruth, {}, {}});
    if (!r) {
        error = r.message();
        kind = r.error().kind;
    } else if (r->outcome != Outcome::Completed) {
        error = "SIM_TRUTH refused: " + r->reason;
    } else if (!r->deviceTimeS) {
        error = "SIM_TRUTH gave no time";
    } else if (Result<Snapshot> parsed = parseSnapshot(r->reason); !parsed) {
        error = "malformed SIM_TRUTH reply: " + parsed.message();
    } else {
        s = *parsed;
    }
    if (!error.empty()) {
        // The link is gone (the robot client is in fault, so the run is stopping): keep the
        // last truth for the metrics and let the clock run on in wall-clock time, so that the
        // session's device-clock timeouts still expire.
        if (!cache_) throw Failure(kind, "simulator link: " + error);
        if (!lost_) {
            lost_ = Error{kind, "simulator link: " + error};
            lostAt_ = SteadyClock::now();
        }
        return *cache_;
    }
    s.timeS = *r->deviceTimeS;
    cache_ = s;
    cacheChange_ = change;
    return *cache_;
}

Status IgtlSimulatorLink::health() const { return lost_ ? Status::failure(*lost_) : Status::success(); }

double IgtlSimulatorLink::nowS() const {
    // The clock moves with tracker samples too, so it is always fetched; the truth that comes
    // with it refreshes the cache.
    if (!lost_) cacheChange_ = ~robot_.changeCount();  // force a fetch
    const Snapshot& s = snap();
    if (lost_) return s.timeS + std::chrono::duration<double>(SteadyClock::now() - lostAt_).count();
    return s.timeS;
}

}  // namespace vrcm
