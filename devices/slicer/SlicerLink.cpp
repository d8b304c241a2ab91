#include "devices/slicer/SlicerLink.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "devices/igtl/IgtlWire.h"

namespace vrcm {

SlicerLinkConfig slicerLinkConfig(const std::string& hostPort) {
    SlicerLinkConfig c;
    std::string rest = hostPort;
    if (rest.size() >= 3 && rest.compare(rest.size() - 3, 3, "/v1") == 0) {
        c.headerVersion = 1;  // a peer older than OpenIGTLink 3
        rest.resize(rest.size() - 3);
    }
    std::string port = rest;
    if (const std::size_t colon = rest.rfind(':'); colon != std::string::npos) {
        c.host = rest.substr(0, colon);
        port = rest.substr(colon + 1);
        if (c.host.empty()) throw Failure(ErrorKind::BadInput, "--slicer-link '" + hostPort + "': no host");
    }
    bool digits = !port.empty() && port.size() <= 5;
    for (char ch : port) digits = digits && ch >= '0' && ch <= '9';
    const int p = digits ? std::stoi(port) : -1;
    if (p < 0 || p > 65535) {
        throw Failure(ErrorKind::BadInput, "--slicer-link '" + hostPort + "': port '" + port +
                                    "' is not in 0..65535");
    }
    c.port = p;
    return c;
}

SlicerLink::SlicerLink(SlicerLinkConfig cfg) : cfg_(std::move(cfg)) {}

SlicerLink::~SlicerLink() { stop(); }

void SlicerLink::logLine(const std::string& line) {
    std::lock_guard<std::mutex> lk(logMu_);
    if (log) log(line);
}

std::size_t SlicerLink::clientCount() const {
    std::lock_guard<std::mutex> lk(mu_);
    std::size_t n = 0;
    for (const auto& c : clients_)
        if (!c->done.load()) ++n;
    return n;
}

void SlicerLink::start() {
    if (running_.load()) return;
    if (cfg_.headerVersion != 1 && cfg_.headerVersion != 2) {
        throw Failure(ErrorKind::BadInput, "Slicer link: header version must be 1 or 2");
    }
    for (const std::string* n : {&cfg_.needleName, &cfg_.entryName, &cfg_.targetName,
                                 &cfg_.statusName, &cfg_.registrationName, &cfg_.commandName}) {
        if (n->empty() || n->size() > 20) {
            throw Failure(ErrorKind::BadInput, "Slicer link: device name '" + *n + "' must have 1 to 20 characters");
        }
    }
    listener_ = TcpListener::bind(cfg_.host, cfg_.port);
    port_ = listener_.port();
    stop_ = false;
    running_ = true;
    acceptThread_ = std::thread([this] { acceptLoop(); });
    senderThread_ = std::thread([this] { senderLoop(); });
    logLine("Slicer link: listening on " + listener_.host() + ":" + std::to_string(port_));
}

void SlicerLink::stop() {
    if (!running_.load()) return;
    {
        // Deliver what was published last (a run's final status) before closing: wait, at
        // most a second, until every connected client has been sent the latest of each item.
        std::unique_lock<std::mutex> lk(mu_);
        auto delivered = [&] {
            for (const auto& c : clients_) {
                if (c->done.load()) continue;
                for (const auto& [key, item] : latest_) {
                    auto it = c->sentVersion.find(key);
                    if (it == c->sentVersion.end() || it->second < item.version) return false;
                }
            }
            return true;
        };
        cv_.notify_all();
        flushed_.wait_for(lk, std::chrono::seconds(1), delivered);
        stop_ = true;
        cv_.notify_all();
    }
    if (acceptThread_.joinable()) acceptThread_.join();
    if (senderThread_.joinable()) senderThread_.join();
    std::list<std::unique_ptr<Client>> clients;
    {
        std::lock_guard<std::mutex> lk(mu_);
        clients.swap(clients_);
    }
    for (auto& c : clients) {
        c->conn.shutdown();
        if (c->reader.joinable()) c->reader.join();
    }
    listener_.close();
    running_ = false;
}

void SlicerLink::put(const std::string& key, std::vector<std::uint8_t> bytes) {
    std::lock_guard<std::mutex> lk(mu_);
    Item& it = latest_[key];
    it.bytes = std::move(bytes);
    it.version = ++version_;
    cv_.notify_all();
}

void SlicerLink::publishNeedle(const Pose& needleToTracker, ToolStatus status, double timeS) {
    const bool ok = status == ToolStatus::Ok;
    if (!ok && cfg_.headerVersion == 1) return;  // never send an invalid pose as if valid
    IgtlMessage m = makeTransform(cfg_.needleName, ok ? needleToTracker : Pose::Identity());
    m.setTimestampS(timeS);
    m.headerVersion = cfg_.headerVersion;
    if (cfg_.headerVersion == 2) {
        m.metadata[kMetaTransformStatus] = toString(status);
        m.metadata[kMetaTransformValid] = ok ? "true" : "false";
    }
    put("TRANSFORM/" + cfg_.needleName, encodeIgtl(m));
}

void SlicerLink::publishPlan(const Vector3d& entryMm, const Vector3d& targetMm) {
    auto point = [](const std::string& name, const Vector3d& p, std::uint8_t r, std::uint8_t g,
                    std::uint8_t b) {
        IgtlPoint pt;
        pt.name = name;
        pt.group = "Plan";
        pt.rgba[0] = r;
        pt.rgba[1] = g;
        pt.rgba[2] = b;
        pt.rgba[3] = 255;
        pt.positionMm = p;
        pt.radiusMm = 2.0;
        pt.owner = "Tracker";
        return pt;
    };
    IgtlMessage e = makePoints(cfg_.entryName, {point(cfg_.entryName, entryMm, 0, 255, 0)});
    IgtlMessage t = makePoints(cfg_.targetName, {point(cfg_.targetName, targetMm, 255, 0, 0)});
    e.headerVersion = t.headerVersion = cfg_.headerVersion;
    const double now = wallClockS();
    e.setTimestampS(now);
    t.setTimestampS(now);
    put("POINT/" + cfg_.entryName, encodeIgtl(e));
    put("POINT/" + cfg_.targetName, encodeIgtl(t));
}

void SlicerLink::publishStatus(const std::string& phase, const std::string& detail, bool ok) {
    IgtlMessage s = makeString(cfg_.statusName, detail.empty() ? phase : phase + ": " + detail);
    IgtlStatus st;
    st.code = ok ? 1 : 2;  // STATUS_OK / STATUS_UNKNOWN_ERROR
    st.errorName = phase.substr(0, 20);
    st.text = detail;
    IgtlMessage t = makeStatus(cfg_.statusName, st);
    s.headerVersion = t.headerVersion = cfg_.headerVersion;
    const double now = wallClockS();
    s.setTimestampS(now);
    t.setTimestampS(now);
    put("STRING/" + cfg_.statusName, encodeIgtl(s));
    put("STATUS/" + cfg_.statusName, encodeIgtl(t));
}

double SlicerLink::wallClockS() {
    using namespace std::chrono;
    return duration<double>(system_clock::now().time_since_epoch()).count();
}

Pose SlicerLink::needleFrame(const Vector3d& tipMm, const Vector3d& direction) {
    const Vector3d d = direction.normalized();
    const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), d);
    return makePose(q.toRotationMatrix(), tipMm);
}

void SlicerLink::publishStep(const StepEvent& e) {
    const bool trackerLost = e.finished && e.status == RunStatus::TrackerLost;
    // A run that ended because the tracker was lost carries its last (stale) measurement: the
    // needle goes out MISSING only, never first as a valid pose a client could read and keep.
    if (e.haveMeasurement && !trackerLost) {
        // The sensor rides on the tool holder, not on the needle: the measured tip is where
        // the needle's tip would be at depth 0; the inserted depth carries it along the
        // needle, as the planner draws it (issue 12, defect 6).
        const Vector3d tip =
            e.measuredTipMm + e.depthCommandedMm * e.measuredDirection.normalized();
        publishNeedle(needleFrame(tip, e.measuredDirection), ToolStatus::Ok, wallClockS());
    }
    if (trackerLost) {
        publishNeedle(Pose::Identity(), ToolStatus::Missing, wallClockS());  // v2: the tool is lost
    }
    char buf[256];
    if (e.finished) {
        std::snprintf(buf, sizeof buf, "%s after %d rotation, %d translation, %d insertion steps%s%s",
                      toString(e.status), e.steps.rotation, e.steps.translation, e.steps.insertion,
                      e.message.empty() ? "" : ": ", e.message.c_str());
        publishStatus("done", buf, e.status == RunStatus::Ok);
        return;
    }
    if (std::isfinite(e.heuristicValue)) {
        std::snprintf(buf, sizeof buf, "step %d (%s): rotation %d, translation %d, heuristic %.4g",
                      e.index, e.action.c_str(), e.steps.rotation, e.steps.translation,
                      e.heuristicValue);
    } else {
        std::snprintf(buf, sizeof buf, "step %d (%s): rotation %d, translation %d", e.index,
                      e.action.c_str(), e.steps.rotation, e.steps.translation);
    }
    publishStatus(e.phase, buf, true);
}

void SlicerLink::acceptLoop() {
    while (!stop_.load()) {
        std::optional<TcpConnection> c = listener_.accept(0.1);
        if (!c) continue;
        if (clientCount() >= cfg_.maxClients) {
            logLine("Slicer link: refusing " + c->peer() + ": too many clients");
            continue;
        }
        auto client = std::make_unique<Client>();
        client->conn = std::move(*c);
        Client* raw = client.get();
        logLine("Slicer link: client " + raw->conn.peer() + " connected");
        std::lock_guard<std::mutex> lk(mu_);
        clients_.push_back(std::move(client));
        raw->reader = std::thread([this, raw] { readerLoop(raw); });
        cv_.notify_all();
    }
}

SlicerInboundRecord SlicerLink::inbound() const {
    std::lock_guard<std::mutex> lk(inboundMu_);
    return inbound_;
}

SlicerLink::InboundRead SlicerLink::readInbound(Client* c, IgtlMessage& m, std::string& skipped) {
    // readIgtl's checks, except that a well-framed message vrcm does not use is read past whole
    // instead of ending the connection (Slicer may send images or other nodes to every client).
    TcpConnection& conn = c->conn;
    if (!conn.waitReadable(0.1)) return InboundRead::Idle;
    std::uint8_t header[kIgtlHeaderSize];
    std::size_t got = 0;
    const Deadline headerBy = deadlineIn(2.0);
    ReadStatus st = conn.readExact(header, kIgtlHeaderSize, headerBy, got);
    if (st == ReadStatus::Closed && got == 0) return InboundRead::Closed;
    if (st == ReadStatus::Timeout && got == 0) return InboundRead::Idle;
    if (st != ReadStatus::Ok) {
        throw Failure(ErrorKind::Protocol,
                      "truncated OpenIGTLink header: " + std::to_string(got) + " of 58 bytes");
    }
    const IgtlHeaderInfo h = decodeIgtlHeader(header, cfg_.maxSkipBody);
    const bool used = h.type == "POINT" || h.type == "TRANSFORM" || h.type == "STRING";
    // The body within 2 s plus 1 s for every 10 MB (a large image on a slow link).
    const Deadline bodyBy = deadlineIn(2.0 + static_cast<double>(h.bodySize) / 10e6);
    const std::string what = h.type + " '" + h.deviceName + "'";
    if (!used || h.bodySize > cfg_.maxInboundBody) {
        std::vector<std::uint8_t> scratch(64u << 10);
        std::uint64_t left = h.bodySize;
        while (left > 0) {
            const std::size_t n =
                static_cast<std::size_t>(std::min<std::uint64_t>(left, scratch.size()));
            if (conn.readExact(scratch.data(), n, bodyBy, got) != ReadStatus::Ok) {
                throw Failure(ErrorKind::Protocol, "truncated " + what);
            }
            left -= n;
        }
        skipped = "not used: " + what + ": " +
                  (used ? "body of " + std::to_string(h.bodySize) + " bytes is beyond " +
                              std::to_string(cfg_.maxInboundBody)
                        : std::string("not a message vrcm uses"));
        m.type = h.type;
        m.deviceName = h.deviceName;
        return InboundRead::Skipped;
    }
    std::vector<std::uint8_t> body(static_cast<std::size_t>(h.bodySize));
    if (!body.empty() && conn.readExact(body.data(), body.size(), bodyBy, got) != ReadStatus::Ok) {
        throw Failure(ErrorKind::Protocol, "truncated " + what + ": " + std::to_string(got) +
                                               " of " + std::to_string(h.bodySize) + " body bytes");
    }
    try {
        m = decodeIgtlBody(h, std::move(body));
    } catch (const Failure& f) {  // e.g. a CRC mismatch: the frame is whole, the content is not
        skipped = std::string("not used: ") + f.what();
        m.type = h.type;
        m.deviceName = h.deviceName;
        return InboundRead::Skipped;
    }
    return InboundRead::Message;
}

SlicerInboundEvent SlicerLink::takeInbound(const IgtlMessage& m) {
    SlicerInboundNames names;
    names.entry = cfg_.entryName;
    names.target = cfg_.targetName;
    names.registration = cfg_.registrationName;
    names.command = cfg_.commandName;
    std::lock_guard<std::mutex> lk(inboundMu_);
    SlicerInboundEvent e = interpretSlicerMessage(names, m, wallClockS(), inbound_);
    if (onInbound) onInbound(e);
    return e;
}

void SlicerLink::readerLoop(Client* c) {
    std::string why = "link stopping";
    // What was logged last for each type/device: a message not used is named once, a refusal
    // whenever its reason changes (Slicer resends a node on every modification); what is used
    // goes to onInbound, whose owner reports it.
    std::map<std::string, std::string> logged;
    const auto note = [&](const IgtlMessage& m, const std::string& text, bool once) {
        std::string& last = logged[m.type + "/" + m.deviceName];
        if (last == text || (once && !last.empty())) return;
        last = text;
        logLine("Slicer link: " + c->conn.peer() + ": " + text +
                (once ? " (logged once; later ones are skipped silently)" : ""));
    };
    try {
        while (!stop_.load() && !c->done.load()) {
            IgtlMessage m;
            std::string skipped;
            const InboundRead r = readInbound(c, m, skipped);
            if (r == InboundRead::Closed) {
                why = "closed the connection";
                break;
            }
            if (r == InboundRead::Idle) continue;
            if (r == InboundRead::Skipped) {
                note(m, skipped, true);
                continue;
            }
            const SlicerInboundEvent e = takeInbound(m);
            if (e.kind == SlicerInboundEvent::Kind::Skipped)
                note(m, e.text, true);
            else if (e.kind == SlicerInboundEvent::Kind::Refused)
                note(m, e.text, false);
            else
                logged.erase(m.type + "/" + m.deviceName);  // a later refusal is news again
        }
    } catch (const std::exception& e) {
        why = e.what();
    }
    if (!stop_.load()) logLine("Slicer link: client " + c->conn.peer() + " left: " + why);
    c->done = true;
    c->conn.shutdown();
}

void SlicerLink::senderLoop() {
    std::unique_lock<std::mutex> lk(mu_);
    while (!stop_.load()) {
        // Reap clients that have gone (only this thread touches clients outside mu_); their
        // readers are joined outside the lock so that publishers never wait for them.
        std::list<std::unique_ptr<Client>> gone;
        for (auto it = clients_.begin(); it != clients_.end();) {
            if ((*it)->done.load()) {
                gone.push_back(std::move(*it));
                it = clients_.erase(it);
            } else {
                ++it;
            }
        }
        if (!gone.empty()) {
            lk.unlock();
            for (auto& c : gone) {
                c->conn.shutdown();
                if (c->reader.joinable()) c->reader.join();
            }
            gone.clear();
            lk.lock();
            continue;
        }
        std::vector<std::pair<Client*, std::vector<std::vector<std::uint8_t>>>> work;
        for (auto& c : clients_) {
            std::vector<std::vector<std::uint8_t>> msgs;
            for (const auto& [key, item] : latest_) {
                std::uint64_t& seen = c->sentVersion[key];
                if (item.version > seen) {
                    msgs.push_back(item.bytes);
                    seen = item.version;
                }
            }
            if (!msgs.empty()) work.emplace_back(c.get(), std::move(msgs));
        }
        if (work.empty()) {
            flushed_.notify_all();
            cv_.wait_for(lk, std::chrono::milliseconds(100));
            continue;
        }
        lk.unlock();
        for (auto& [c, msgs] : work) {
            try {
                for (const auto& b : msgs) {
                    c->conn.sendAll(b.data(), b.size(), deadlineIn(cfg_.sendTimeoutS));
                    ++sent_;
                }
            } catch (const std::exception& e) {
                logLine("Slicer link: dropping client " + c->conn.peer() + ": " + e.what());
                c->done = true;
                c->conn.shutdown();
            }
        }
        lk.lock();
    }
}

}  // namespace vrcm
