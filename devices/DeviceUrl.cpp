#include "devices/DeviceUrl.h"

#include <cctype>
#include <cstdlib>

#include "control/core/Text.h"
#include "devices/igtl/IgtlSimulator.h"
#include "devices/igtl/IgtlWire.h"
#include "devices/session/RunSession.h"
#include "devices/files/ScenarioFile.h"

namespace vrcm {

namespace {

[[noreturn]] void fail(const std::string& what, const std::string& url, const std::string& why) {
    throw DeviceUrlError(what + " URL '" + url + "': " + why);
}

DeviceUrl parseUrl(const std::string& url, const char* what, int defaultPort, bool allowName,
                   const std::vector<std::string>& optionNames) {
    DeviceUrl u;
    u.text = url;
    if (url == "sim" || url == "sim://") {
        u.kind = DeviceUrl::Kind::Simulator;
        return u;
    }
    const std::string scheme = "igtl://";
    if (url.rfind(scheme, 0) != 0) fail(what, url, "expected 'sim' or igtl://HOST[:PORT]...");
    u.kind = DeviceUrl::Kind::Igtl;
    std::string rest = url.substr(scheme.size());
    std::string query;
    if (const std::size_t q = rest.find('?'); q != std::string::npos) {
        query = rest.substr(q + 1);
        rest = rest.substr(0, q);
    }
    std::string path;
    if (const std::size_t s = rest.find('/'); s != std::string::npos) {
        path = rest.substr(s + 1);
        rest = rest.substr(0, s);
    }
    std::string host = rest;
    u.port = defaultPort;
    if (const std::size_t c = rest.rfind(':'); c != std::string::npos) {
        host = rest.substr(0, c);
        const std::string p = rest.substr(c + 1);
        bool digits = !p.empty() && p.size() <= 5;
        for (char ch : p) digits = digits && std::isdigit(static_cast<unsigned char>(ch));
        const int port = digits ? std::atoi(p.c_str()) : -1;
        if (port < 1 || port > 65535) fail(what, url, "port '" + p + "' is not in 1..65535");
        u.port = port;
    }
    if (host.empty()) fail(what, url, "no host");
    for (char ch : host) {
        if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '.' || ch == '-' || ch == '_')) {
            fail(what, url, "host '" + host + "' has a character that is not allowed");
        }
    }
    u.host = host;
    if (!path.empty() && !allowName) fail(what, url, "a robot URL has no path");
    if (allowName) {
        u.name = path.empty() ? "NeedleToTracker" : path;
        if (u.name.size() > 20) fail(what, url, "tool name longer than 20 characters");
        for (char ch : u.name) {
            if (ch < 0x20 || ch > 0x7e || ch == '/') {
                fail(what, url, "tool name '" + u.name + "' is not printable ASCII");
            }
        }
    }
    std::size_t i = 0;
    while (i < query.size()) {
        std::size_t amp = query.find('&', i);
        if (amp == std::string::npos) amp = query.size();
        const std::string kv = query.substr(i, amp - i);
        i = amp + 1;
        if (kv.empty()) continue;
        const std::size_t eq = kv.find('=');
        if (eq == std::string::npos) fail(what, url, "option '" + kv + "' has no value");
        const std::string k = kv.substr(0, eq);
        bool known = false;
        for (const auto& n : optionNames) known = known || n == k;
        if (!known) {
            std::string list;
            for (const auto& n : optionNames) list += (list.empty() ? "" : ", ") + n;
            fail(what, url, "unknown option '" + k + "' (known: " + list + ")");
        }
        u.options[k] = kv.substr(eq + 1);
    }
    return u;
}

double positiveOption(const DeviceUrl& u, const char* what, const std::string& key, double def) {
    auto it = u.options.find(key);
    if (it == u.options.end()) return def;
    double v = 0.0;
    if (!parseNumber(it->second, v) || !(v > 0.0)) {
        fail(what, u.text, "option " + key + "='" + it->second + "' is not a positive number");
    }
    return v;
}

}  // namespace

DeviceUrl parseTrackerUrl(const std::string& url) {
    DeviceUrl u = parseUrl(url, "tracker", 18944, true,
                           {"mode", "rate", "validity", "tdata", "timeout"});
    if (u.kind == DeviceUrl::Kind::Igtl) trackerConfigFor(u);  // validates the option values
    return u;
}

DeviceUrl parseRobotUrl(const std::string& url) {
    DeviceUrl u = parseUrl(url, "robot", robotproto::kDefaultPort, false,
                           {"ack_timeout", "result_timeout", "timeout"});
    if (u.kind == DeviceUrl::Kind::Igtl) robotConfigFor(u);
    return u;
}

IgtlTrackerConfig trackerConfigFor(const DeviceUrl& u) {
    if (u.kind != DeviceUrl::Kind::Igtl) fail("tracker", u.text, "not an igtl:// URL");
    IgtlTrackerConfig c;
    c.host = u.host;
    c.port = u.port;
    c.toolName = u.name.empty() ? "NeedleToTracker" : u.name;
    if (auto it = u.options.find("mode"); it != u.options.end()) {
        if (it->second == "stream") {
            c.mode = IgtlTrackerConfig::Mode::Stream;
        } else if (it->second == "poll") {
            c.mode = IgtlTrackerConfig::Mode::Poll;
        } else {
            fail("tracker", u.text, "option mode='" + it->second + "' is not stream or poll");
        }
    }
    if (auto it = u.options.find("tdata"); it != u.options.end()) {
        if (it->second != "0" && it->second != "1") {
            fail("tracker", u.text, "option tdata='" + it->second + "' is not 0 or 1");
        }
        c.startTdataStream = it->second == "1";
    }
    c.nominalRateHz = positiveOption(u, "tracker", "rate", 0.0);
    c.validityFactor = positiveOption(u, "tracker", "validity", c.validityFactor);
    c.connectTimeoutS = positiveOption(u, "tracker", "timeout", c.connectTimeoutS);
    return c;
}

IgtlRobotConfig robotConfigFor(const DeviceUrl& u) {
    if (u.kind != DeviceUrl::Kind::Igtl) fail("robot", u.text, "not an igtl:// URL");
    IgtlRobotConfig c;
    c.host = u.host;
    c.port = u.port;
    c.ackTimeoutS = positiveOption(u, "robot", "ack_timeout", c.ackTimeoutS);
    c.resultTimeoutS = positiveOption(u, "robot", "result_timeout", c.resultTimeoutS);
    c.connectTimeoutS = positiveOption(u, "robot", "timeout", c.connectTimeoutS);
    return c;
}

std::string trackerUrlFor(const IgtlTrackerConfig& c) {
    std::string s = "igtl://" + c.host + ":" + std::to_string(c.port) + "/" + c.toolName;
    std::string q;
    auto add = [&](const std::string& kv) { q += (q.empty() ? "?" : "&") + kv; };
    if (c.mode == IgtlTrackerConfig::Mode::Poll) add("mode=poll");
    if (c.nominalRateHz > 0) add("rate=" + shortest(c.nominalRateHz));
    if (c.startTdataStream) add("tdata=1");
    return s + q;
}

std::string robotUrlFor(const IgtlRobotConfig& c) {
    return "igtl://" + c.host + ":" + std::to_string(c.port);
}

std::unique_ptr<Tracker> makeTracker(const DeviceUrl& u) {
    return std::make_unique<IgtlTrackerClient>(trackerConfigFor(u));
}

std::unique_ptr<Robot> makeRobot(const DeviceUrl& u) {
    return std::make_unique<IgtlRobotClient>(robotConfigFor(u));
}

SimulatedRun runOnDeviceUrls(const Scenario& scenario, const RunParameters& params,
                             CalibrationMode calibration, std::optional<unsigned long long> seed,
                             const std::string& trackerUrl, const std::string& robotUrl,
                             const std::function<void(const StepEvent&)>& onEvent) {
    const DeviceUrl tu = parseTrackerUrl(trackerUrl);
    const DeviceUrl ru = parseRobotUrl(robotUrl);
    if (tu.kind != ru.kind) {
        throw DeviceUrlError("--tracker " + trackerUrl + " and --robot " + robotUrl +
                             ": use 'sim' for both or igtl:// for both (one simulated world)");
    }
    if (tu.kind == DeviceUrl::Kind::Simulator) {
        return runSimulated(scenario, params, calibration, seed, onEvent);
    }
    const std::string bad = validate(params);
    if (!bad.empty()) throw std::invalid_argument(bad);

    IgtlRobotClient robot(robotConfigFor(ru));
    if (const DeviceAnswer a = robot.request(DeviceRequest::Connect); !a.ok) {
        throw DeviceUrlError("--robot " + robotUrl + ": " + a.reason);
    }
    std::unique_ptr<IgtlSimulatorLink> sim;
    try {
        sim = std::make_unique<IgtlSimulatorLink>(robot);
    } catch (const std::exception& e) {
        throw DeviceUrlError("--robot " + robotUrl + ": " + e.what() +
                             "; vrcm run reports metrics from a simulator's ground truth");
    }
    const std::string want = scenarioHash(scenarioToJson(scenario));
    if (sim->hello().scenarioHash != want) {
        throw DeviceUrlError("--robot " + robotUrl + ": the simulator serves scenario '" +
                             sim->hello().scenario + "' (hash " + sim->hello().scenarioHash +
                             "), not the --scenario given (hash " + want + ")");
    }
    IgtlTrackerConfig tcfg = trackerConfigFor(tu);
    if (sim->hello().pace == "lockstep" && tcfg.mode != IgtlTrackerConfig::Mode::Poll) {
        throw DeviceUrlError("--tracker " + trackerUrl +
                             ": the simulator runs in lockstep, which sends a sample only when "
                             "asked: add ?mode=poll");
    }
    sim->reset(seed.value_or(scenario.seed));
    if (const DeviceAnswer a = robot.request(DeviceRequest::Enable); !a.ok) {
        throw DeviceUrlError("--robot " + robotUrl + ": " + a.reason);
    }
    Plan plan;
    plan.entryMm = scenario.plan.entryMm;
    plan.targetMm = scenario.plan.targetMm;
    SimulatedRun out;
    const SimulatorCalibration cal =
        sim->calibrate(calibration == CalibrationMode::Simulate ? "simulate" : "ideal");
    out.calibrationSimTimeS = cal.simTimeS;
    // The tracker connects after the calibrations, so a streamed run starts with samples
    // taken after them (in process, the calibrations consume the samples of their time).
    IgtlTrackerClient tracker(tcfg);
    if (const DeviceAnswer a = tracker.request(DeviceRequest::Connect); !a.ok) {
        throw DeviceUrlError("--tracker " + trackerUrl + ": " + a.reason);
    }
    if (!cal.ok) {
        // As runSimulated reports a refused calibration: metrics of the untouched needle.
        RunResult& r = out.result;
        r.scenario = scenario.name;
        r.workflow = params.workflow;
        r.strategy = params.strategy;
        r.heuristic = params.heuristic;
        r.status = RunStatus::CalibrationFailed;
        r.message = cal.reason;
        r.haveTruth = true;
        r.initialAngleErrorDeg = angleErrorDeg(sim->axisInTracker(), plan);
        r.initialTargetDisplacementMm = predictedTargetDisplacementMm(sim->axisInTracker(), plan);
        r.finalAngleErrorDeg = r.initialAngleErrorDeg;
        r.finalEntryErrorMm = (sim->tipInTracker() - plan.entryMm).norm();
        r.finalTargetDisplacementMm = (sim->tipInTracker() - plan.targetMm).norm();
    } else {
        RunSession session(tracker, robot, plan, cal.tool, cal.stage, params, sim.get(), sim.get(),
                           scenario.name);
        out.result = session.run(onEvent);
    }
    tracker.request(DeviceRequest::Disconnect);
    robot.request(DeviceRequest::Disconnect);
    return out;
}

}  // namespace vrcm
