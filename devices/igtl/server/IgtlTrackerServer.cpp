#include "devices/igtl/server/IgtlTrackerServer.h"

#include <algorithm>
#include <chrono>

#include "control/core/Text.h"
#include "devices/igtl/IgtlWire.h"

namespace vrcm {

IgtlTrackerServer::IgtlTrackerServer(Tracker& tracker, IgtlTrackerServerConfig cfg,
                                     std::mutex* worldMutex, DevicePacer* pacer)
    : tracker_(tracker), cfg_(std::move(cfg)), worldMutex_(worldMutex), pacer_(pacer) {}

IgtlTrackerServer::~IgtlTrackerServer() { stop(); }

void IgtlTrackerServer::emit(const std::string& line) {
    std::lock_guard<std::mutex> lk(logMu_);
    if (log) log(line);
}

std::size_t IgtlTrackerServer::clientCount() const {
    std::lock_guard<std::mutex> lk(clientsMu_);
    std::size_t n = 0;
    for (const auto& c : clients_)
        if (!c->done.load()) ++n;
    return n;
}

void IgtlTrackerServer::start() {
    if (cfg_.headerVersion != 1 && cfg_.headerVersion != 2) {
        throw Failure(ErrorKind::Network, "tracker server: header version must be 1 or 2");
    }
    listener_ = TcpListener::bind(cfg_.host, cfg_.port);
    port_ = listener_.port();
    {
        std::optional<std::lock_guard<std::mutex>> lk;
        if (worldMutex_) lk.emplace(*worldMutex_);
        if (tracker_.state() == DeviceState::Disconnected) {
            const Status a = tracker_.request(DeviceRequest::Connect);
            if (!a) throw Failure(a.kind(), "tracker server: the tracker refused to connect: " + a.message());
        }
    }
    stop_ = false;
    acceptThread_ = std::thread([this] { acceptLoop(); });
    if (cfg_.pace == IgtlTrackerServerConfig::Pace::Stream) {
        streamThread_ = std::thread([this] { streamLoop(); });
    }
    emit("tracker: serving '" + cfg_.deviceName + "' on " + listener_.host() + ":" +
         std::to_string(port_) +
         (cfg_.pace == IgtlTrackerServerConfig::Pace::Stream ? " (stream)" : " (lockstep)"));
}

void IgtlTrackerServer::stop() {
    stop_ = true;
    if (acceptThread_.joinable()) acceptThread_.join();
    if (streamThread_.joinable()) streamThread_.join();
    std::list<std::unique_ptr<Client>> clients;
    {
        std::lock_guard<std::mutex> lk(clientsMu_);
        clients.swap(clients_);
    }
    for (auto& c : clients) {
        c->conn.shutdown();
        if (c->reader.joinable()) c->reader.join();
    }
    listener_.close();
}

IgtlMessage IgtlTrackerServer::messageFor(const TrackerSample& s) const {
    const bool ok = s.status == ToolStatus::Ok;
    IgtlMessage m = makeTransform(cfg_.deviceName, ok ? s.sensorToTracker : Pose::Identity());
    m.setTimestampS(s.acquiredAtS);
    m.headerVersion = cfg_.headerVersion;
    if (cfg_.headerVersion == 2) {
        m.metadata[kMetaTransformStatus] = toString(s.status);
        m.metadata[kMetaTransformValid] = ok ? "true" : "false";
        if (cfg_.exactValues) {
            m.metadata[kMetaVrcmTime] = shortest(s.acquiredAtS);
            if (ok) m.metadata[kMetaVrcmPose] = shortest(poseNumbers(s.sensorToTracker));
        }
    }
    return m;
}

std::optional<TrackerSample> IgtlTrackerServer::sampleLocked(double timeoutS) {
    std::optional<std::lock_guard<std::mutex>> lk;
    if (worldMutex_) lk.emplace(*worldMutex_);
    return tracker_.nextSample(timeoutS);
}

void IgtlTrackerServer::broadcast(const IgtlMessage& m) {
    const std::vector<std::uint8_t> bytes = encodeIgtl(m);
    std::lock_guard<std::mutex> lk(clientsMu_);
    for (auto& c : clients_) {
        if (c->done.load()) continue;
        try {
            std::lock_guard<std::mutex> sl(c->sendMu);
            c->conn.sendAll(bytes.data(), bytes.size(), deadlineIn(cfg_.messageTimeoutS));
            ++sent_;
        } catch (const std::exception& e) {
            // A client that does not read is dropped; the others keep their stream.
            emit("tracker: dropping client " + c->conn.peer() + ": " + e.what());
            c->done = true;
            c->conn.shutdown();
        }
    }
}

void IgtlTrackerServer::streamLoop() {
    while (!stop_.load()) {
        std::optional<TrackerSample> s = sampleLocked(cfg_.sampleTimeoutS);
        if (!s) {
            // A tracker that yields nothing (not connected) must not spin this thread.
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
            continue;
        }
        if (pacer_ && !pacer_->waitUntil(s->acquiredAtS, &stop_)) break;
        {
            std::lock_guard<std::mutex> lk(lastMu_);
            last_ = s;
            ++lastSerial_;
            lastCv_.notify_all();
        }
        if (cfg_.headerVersion == 1 && s->status != ToolStatus::Ok) continue;
        broadcast(messageFor(*s));
    }
}

void IgtlTrackerServer::acceptLoop() {
    while (!stop_.load()) {
        std::optional<TcpConnection> c = listener_.accept(0.1);
        {
            // Reap clients that have gone.
            std::lock_guard<std::mutex> lk(clientsMu_);
            for (auto it = clients_.begin(); it != clients_.end();) {
                if ((*it)->done.load() && (*it)->reader.joinable()) {
                    (*it)->reader.join();
                    it = clients_.erase(it);
                } else {
                    ++it;
                }
            }
        }
        if (!c) continue;
        if (clientCount() >= cfg_.maxClients) {
            emit("tracker: refusing " + c->peer() + ": too many clients");
            continue;
        }
        auto client = std::make_unique<Client>();
        client->conn = std::move(*c);
        Client* raw = client.get();
        emit("tracker: client " + raw->conn.peer() + " connected");
        std::lock_guard<std::mutex> lk(clientsMu_);
        clients_.push_back(std::move(client));
        raw->reader = std::thread([this, raw] { clientLoop(raw); });
    }
}

void IgtlTrackerServer::clientLoop(Client* c) {
    std::string why = "server stopping";
    std::uint64_t served = 0;  // stream pace: serial of the last sample given by GET_TRANS
    try {
        while (!stop_.load() && !c->done.load()) {
            IgtlMessage m;
            const IgtlRead r = readIgtl(c->conn, 0.1, cfg_.messageTimeoutS, cfg_.maxBodyBytes, m);
            if (r == IgtlRead::Idle) continue;
            if (r == IgtlRead::Closed) {
                why = "closed the connection";
                break;
            }
            if (m.type != "GET_TRANS" && m.type != "GET_TRANSFOR" && m.type != "GET_TRANSFORM") {
                continue;  // other queries and data (STT_*, GET_CAPABIL, STATUS...) are ignored
            }
            if (!m.deviceName.empty() && m.deviceName != cfg_.deviceName) {
                IgtlStatus st{4, 0, "NOT_FOUND", "no transform named '" + m.deviceName + "'"};
                IgtlMessage reply = makeStatus(m.deviceName, st);
                std::lock_guard<std::mutex> sl(c->sendMu);
                sendIgtl(c->conn, reply, cfg_.messageTimeoutS);
                continue;
            }
            double timeout = cfg_.sampleTimeoutS;
            auto it = m.metadata.find(kMetaVrcmTimeout);
            if (it != m.metadata.end()) {
                double t = 0.0;
                if (!parseNumber(it->second, t) || t < 0.0) {
                    throw Failure(ErrorKind::Protocol, "GET_TRANS: malformed " + std::string(kMetaVrcmTimeout) +
                                    " '" + it->second + "'");
                }
                timeout = t;
            }
            std::optional<TrackerSample> s;
            if (cfg_.pace == IgtlTrackerServerConfig::Pace::Lockstep) {
                s = sampleLocked(timeout);
            } else {
                // Never the same sample twice: wait (in wall-clock time, scaled by the pacer)
                // for one this client has not had.
                const double speed = pacer_ ? pacer_->speed() : 1.0;
                std::unique_lock<std::mutex> lk(lastMu_);
                lastCv_.wait_for(lk, std::chrono::duration<double>(std::min(timeout / speed, 60.0)),
                                 [&] { return lastSerial_ > served || stop_.load(); });
                if (lastSerial_ > served && last_) {
                    s = last_;
                    served = lastSerial_;
                }
            }
            IgtlMessage reply;
            if (s && (cfg_.headerVersion == 2 || s->status == ToolStatus::Ok)) {
                reply = messageFor(*s);
            } else if (s) {
                IgtlStatus st{4, 0, "NOT_FOUND", std::string("tool ") + toString(s->status)};
                reply = makeStatus(cfg_.deviceName, st);
                reply.setTimestampS(s->acquiredAtS);
            } else {
                IgtlStatus st{7, 0, "TIME_OUT", "no sample within the timeout"};
                reply = makeStatus(cfg_.deviceName, st);
            }
            std::lock_guard<std::mutex> sl(c->sendMu);
            sendIgtl(c->conn, reply, cfg_.messageTimeoutS);
            ++sent_;
        }
    } catch (const std::exception& e) {
        why = e.what();
    }
    emit("tracker: client " + c->conn.peer() + " left: " + why);
    c->done = true;
    c->conn.shutdown();
}

}  // namespace vrcm
