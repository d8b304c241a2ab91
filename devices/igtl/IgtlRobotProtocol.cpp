#include "devices/igtl/IgtlRobotProtocol.h"

#include <cctype>

#include "control/core/Text.h"
#include "devices/igtl/IgtlWire.h"

namespace vrcm::robotproto {

namespace {

std::vector<std::string> splitWords(const std::string& s) {
    std::vector<std::string> out;
    std::size_t i = 0;
    while (i < s.size()) {
        while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
        std::size_t j = i;
        while (j < s.size() && !std::isspace(static_cast<unsigned char>(s[j]))) ++j;
        if (j > i) out.push_back(s.substr(i, j - i));
        i = j;
    }
    return out;
}

// A peer's word quoted in a reply: printable ASCII, at most 32 characters.
std::string quoted(const std::string& w) {
    std::string s;
    for (char ch : w) {
        if (s.size() >= 32) return "'" + s + "...'";
        const unsigned char u = static_cast<unsigned char>(ch);
        s += (u >= 0x20 && u < 0x7f) ? ch : '?';
    }
    return "'" + s + "'";
}

int argCount(Verb v) {
    switch (v) {
        case Verb::MoveStage: return 3;
        case Verb::Rotate: return 2;
        case Verb::Insert: return 1;
        default: return 0;
    }
}

// "t=<time> <reason>" -> time and reason.
void splitTimeAndReason(const std::string& text, std::optional<double>& t, std::string& reason) {
    t.reset();
    reason = text;
    if (text.rfind("t=", 0) != 0) return;
    const std::size_t sp = text.find(' ');
    const std::string num = text.substr(2, sp == std::string::npos ? std::string::npos : sp - 2);
    double v = 0.0;
    if (!parseNumber(num, v)) throw Failure(ErrorKind::Protocol, "malformed time '" + num + "' in robot reply");
    t = v;
    reason = sp == std::string::npos ? std::string() : text.substr(sp + 1);
}

}  // namespace

const char* verbName(Verb v) {
    switch (v) {
        case Verb::Hello: return "HELLO";
        case Verb::Enable: return "ENABLE";
        case Verb::Disable: return "DISABLE";
        case Verb::MoveStage: return "MOVE_STAGE";
        case Verb::Rotate: return "ROTATE";
        case Verb::Insert: return "INSERT";
        case Verb::Stop: return "STOP";
        case Verb::Status: return "STATUS";
        case Verb::SimReset: return "SIM_RESET";
        case Verb::SimTruth: return "SIM_TRUTH";
        case Verb::SimCalibrate: return "SIM_CALIBRATE";
        case Verb::Auth: return "AUTH";
    }
    return "?";
}

namespace {
Error bad(std::string why) { return Error{ErrorKind::BadInput, std::move(why)}; }
}  // namespace

std::string formatCommand(const Command& c) {
    std::string s = verbName(c.verb);
    if ((c.verb == Verb::Hello || c.verb == Verb::SimReset || c.verb == Verb::SimCalibrate ||
         c.verb == Verb::Auth) &&
        !c.text.empty()) {
        s += " " + c.text;
    }
    if (!c.args.empty()) s += " " + shortest(c.args);
    return s;
}

Result<Command> parseCommand(const std::string& text) {
    const std::vector<std::string> words = splitWords(text);
    if (words.empty()) {
        return bad("empty command");
    }
    static const Verb verbs[] = {Verb::Hello,    Verb::Enable,   Verb::Disable,
                                 Verb::MoveStage, Verb::Rotate,  Verb::Insert,
                                 Verb::Stop,     Verb::Status,   Verb::SimReset,
                                 Verb::SimTruth, Verb::SimCalibrate, Verb::Auth};
    std::optional<Verb> verb;
    for (Verb v : verbs)
        if (words[0] == verbName(v)) verb = v;
    if (!verb) {
        return bad("unknown command " + quoted(words[0]));
    }
    Command c;
    c.verb = *verb;
    if (c.verb == Verb::Hello) {
        for (std::size_t i = 1; i < words.size(); ++i) c.text += (i > 1 ? " " : "") + words[i];
        return c;
    }
    if (c.verb == Verb::SimCalibrate) {
        if (words.size() != 2 || (words[1] != "simulate" && words[1] != "ideal")) {
            return bad("SIM_CALIBRATE takes one argument, simulate or ideal");
        }
        c.text = words[1];
        return c;
    }
    if (c.verb == Verb::Auth) {
        bool hex = words.size() == 2 && words[1].size() == 64;
        if (hex)
            for (char ch : words[1]) hex = hex && std::isxdigit(static_cast<unsigned char>(ch));
        if (!hex) return bad("AUTH takes one argument, the proof (64 hexadecimal digits)");
        c.text = words[1];
        return c;
    }
    if (c.verb == Verb::SimReset) {
        if (words.size() > 2) {
            return bad("SIM_RESET takes at most one argument, the seed");
        }
        if (words.size() == 2) {
            const std::string& w = words[1];
            bool digits = !w.empty() && w.size() <= 20;
            for (char ch : w) digits = digits && std::isdigit(static_cast<unsigned char>(ch));
            if (!digits) {
                return bad("SIM_RESET: seed " + quoted(w) + " is not a non-negative integer");
            }
            c.text = w;
        }
        return c;
    }
    const int n = argCount(c.verb);
    if (static_cast<int>(words.size()) - 1 != n) {
        return bad(std::string(verbName(c.verb)) + " takes " + std::to_string(n) + " argument" +
                (n == 1 ? "" : "s") + ", got " + std::to_string(words.size() - 1));
    }
    for (int i = 1; i <= n; ++i) {
        double v = 0.0;
        if (!parseNumber(words[i], v)) {
            return bad(std::string(verbName(c.verb)) + ": argument " + std::to_string(i) + " " +
                    quoted(words[i]) + " is not a finite number");
        }
        c.args.push_back(v);
    }
    return c;
}

std::string deviceFor(const char* prefix, std::uint32_t id) {
    return std::string(prefix) + std::to_string(id);
}

std::optional<std::uint32_t> idFrom(const std::string& device, const char* prefix) {
    const std::string p(prefix);
    if (device.rfind(p, 0) != 0 || device.size() == p.size() || device.size() > p.size() + 10) {
        return std::nullopt;
    }
    std::uint64_t v = 0;
    for (std::size_t i = p.size(); i < device.size(); ++i) {
        if (!std::isdigit(static_cast<unsigned char>(device[i]))) return std::nullopt;
        v = v * 10 + static_cast<std::uint64_t>(device[i] - '0');
    }
    if (v == 0 || v > 0xffffffffULL) return std::nullopt;
    return static_cast<std::uint32_t>(v);
}

const char* outcomeName(Outcome o) {
    switch (o) {
        case Outcome::Completed: return "completed";
        case Outcome::Limit: return "limit";
        case Outcome::NotEnabled: return "not-enabled";
        case Outcome::Fault: return "fault";
        case Outcome::Stopped: return "stopped";
        case Outcome::BadCommand: return "bad-command";
        case Outcome::Busy: return "busy";
        case Outcome::Refused: return "refused";
    }
    return "?";
}

std::optional<Outcome> outcomeFromName(const std::string& s) {
    for (Outcome o : {Outcome::Completed, Outcome::Limit, Outcome::NotEnabled, Outcome::Fault,
                      Outcome::Stopped, Outcome::BadCommand, Outcome::Busy, Outcome::Refused}) {
        if (s == outcomeName(o)) return o;
    }
    return std::nullopt;
}

int statusCodeFor(Outcome o) {
    switch (o) {
        case Outcome::Completed: return 1;    // STATUS_OK
        case Outcome::Limit: return 8;        // STATUS_OVERFLOW ("can't be reached")
        case Outcome::NotEnabled: return 15;  // STATUS_DISABLED
        case Outcome::Fault: return 18;       // STATUS_HARDWARE_FAILURE
        case Outcome::Stopped: return 3;      // STATUS_PANICK_MODE (emergency stop)
        case Outcome::BadCommand: return 12;  // STATUS_UNKNOWN_INSTRUCTION
        case Outcome::Busy: return 6;         // STATUS_BUSY
        case Outcome::Refused: return 5;      // STATUS_ACCESS_DENIED
    }
    return 2;
}

MotionOutcome motionOutcomeFor(Outcome o) {
    switch (o) {
        case Outcome::Completed: return MotionOutcome::Completed;
        case Outcome::Limit: return MotionOutcome::RefusedLimit;
        case Outcome::NotEnabled: return MotionOutcome::RefusedNotEnabled;
        case Outcome::Stopped: return MotionOutcome::Stopped;
        default: return MotionOutcome::RefusedFault;
    }
}

Outcome outcomeFor(MotionOutcome o) {
    switch (o) {
        case MotionOutcome::Completed: return Outcome::Completed;
        case MotionOutcome::RefusedLimit: return Outcome::Limit;
        case MotionOutcome::RefusedNotEnabled: return Outcome::NotEnabled;
        case MotionOutcome::RefusedFault: return Outcome::Fault;
        case MotionOutcome::Stopped: return Outcome::Stopped;
    }
    return Outcome::Fault;
}

Outcome outcomeFor(ErrorKind k) {
    return k == ErrorKind::Refused || k == ErrorKind::BadInput ? Outcome::Refused : Outcome::Fault;
}

ErrorKind errorKindFor(Outcome o) {
    switch (o) {
        case Outcome::Fault: return ErrorKind::Fault;
        case Outcome::BadCommand: return ErrorKind::Protocol;
        case Outcome::Completed:
        case Outcome::Limit:
        case Outcome::NotEnabled:
        case Outcome::Stopped:
        case Outcome::Busy:
        case Outcome::Refused: return ErrorKind::Refused;
    }
    return ErrorKind::Fault;
}

IgtlStatus encodeReply(const Reply& r) {
    IgtlStatus s;
    s.code = statusCodeFor(r.outcome);
    s.errorName = outcomeName(r.outcome);
    if (r.deviceTimeS) {
        s.text = "t=" + shortest(*r.deviceTimeS);
        if (!r.reason.empty()) s.text += " " + r.reason;
    } else {
        s.text = r.reason;
    }
    return s;
}

Reply decodeReply(const IgtlStatus& s) {
    Reply r;
    const auto o = outcomeFromName(s.errorName);
    if (!o) throw Failure(ErrorKind::Protocol, "robot reply with unknown outcome '" + s.errorName + "'");
    if (statusCodeFor(*o) != s.code) {
        throw Failure(ErrorKind::Protocol, "robot reply '" + s.errorName + "' with inconsistent status code " +
                        std::to_string(s.code));
    }
    r.outcome = *o;
    splitTimeAndReason(s.text, r.deviceTimeS, r.reason);
    return r;
}

std::optional<DeviceState> stateFromName(const std::string& s) {
    for (DeviceState d : {DeviceState::Disconnected, DeviceState::Connected, DeviceState::Enabled,
                          DeviceState::Fault}) {
        if (s == toString(d)) return d;
    }
    return std::nullopt;
}

IgtlStatus encodeState(const StateReport& s) {
    IgtlStatus st;
    st.code = s.state == DeviceState::Fault ? 18 : 1;
    st.errorName = toString(s.state);
    st.text = s.reason;
    return st;
}

StateReport decodeState(const IgtlStatus& s) {
    const auto d = stateFromName(s.errorName);
    if (!d) throw Failure(ErrorKind::Protocol, "robot STATE report with unknown state '" + s.errorName + "'");
    return StateReport{*d, s.text};
}

}  // namespace vrcm::robotproto
