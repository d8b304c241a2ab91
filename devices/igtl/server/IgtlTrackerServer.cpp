#include "devices/igtl/server/IgtlTrackerServer.h"

#include <algorithm>
#include <chrono>

#include "control/core/Text.h"
#include "devices/igtl/IgtlWire.h"

namespace vrcm {

namespace {
std::int64_t steadyNs() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(SteadyClock::now().time_since_epoch()).count();
}
}  // namespace

void IgtlTrackerServer::Client::touch() { lastActivityNs = steadyNs(); }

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

std::vector<IgtlTrackerClientStats> IgtlTrackerServer::clientStats() const {
    std::lock_guard<std::mutex> lk(clientsMu_);
    std::vector<IgtlTrackerClientStats> out;
    for (const auto& c : clients_) {
        if (c->done.load()) continue;
        std::lock_guard<std::mutex> cl(c->mu);
        out.push_back(IgtlTrackerClientStats{c->conn.peer(), c->sent, c->dropped, c.get() == driver_});
    }
    return out;
}

void IgtlTrackerServer::start() {
    if (cfg_.headerVersion != 1 && cfg_.headerVersion != 2) {
        throw Failure(ErrorKind::Network, "tracker server: header version must be 1 or 2");
    }
    if (cfg_.queueLength == 0 || cfg_.maxClients == 0) {
        throw Failure(ErrorKind::BadInput, "tracker server: queue length and client limit must be at least 1");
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
    lastCv_.notify_all();
    std::list<std::unique_ptr<Client>> clients;
    {
        std::lock_guard<std::mutex> lk(clientsMu_);
        clients.swap(clients_);
        driver_ = nullptr;
    }
    for (auto& c : clients) {
        finish(c.get());
        if (c->reader.joinable()) c->reader.join();
        if (c->writer.joinable()) c->writer.join();
    }
    listener_.close();
}

// Ends a client's session: both of its threads see it and leave.
void IgtlTrackerServer::finish(Client* c) {
    c->done = true;
    c->conn.shutdown();
    {
        std::lock_guard<std::mutex> lk(c->mu);
    }
    c->cv.notify_all();
}

IgtlMessage IgtlTrackerServer::messageFor(const TrackerSample& s) const {
    const bool ok = s.status == ToolStatus::Ok;
    IgtlMessage m = makeTransform(cfg_.deviceName, ok ? s.sensorToTracker : Pose::Identity());
    const double t = s.acquiredAtS + cfg_.clockOffsetS;
    m.setTimestampS(t);
    m.headerVersion = cfg_.headerVersion;
    if (cfg_.headerVersion == 2) {
        m.metadata[kMetaTransformStatus] = toString(s.status);
        m.metadata[kMetaTransformValid] = ok ? "true" : "false";
        if (cfg_.exactValues) {
            m.metadata[kMetaVrcmTime] = shortest(t);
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

// Never blocks on a socket: the client's writer sends; a full queue loses its oldest message.
void IgtlTrackerServer::enqueue(Client* c, std::shared_ptr<const std::vector<std::uint8_t>> bytes) {
    {
        std::lock_guard<std::mutex> lk(c->mu);
        if (c->outbox.size() >= cfg_.queueLength) {
            c->outbox.pop_front();
            ++c->dropped;
        }
        c->outbox.push_back(std::move(bytes));
    }
    c->cv.notify_all();
}

void IgtlTrackerServer::writerLoop(Client* c) {
    std::string why;
    for (;;) {
        std::shared_ptr<const std::vector<std::uint8_t>> next;
        {
            std::unique_lock<std::mutex> lk(c->mu);
            c->cv.wait(lk, [&] { return !c->outbox.empty() || c->done.load() || stop_.load(); });
            if (c->done.load() || stop_.load()) return;
            next = std::move(c->outbox.front());
            c->outbox.pop_front();
        }
        try {
            // A message must be taken whole within stallTimeoutS: a client that reads nothing
            // for that long is gone for our purposes.
            c->conn.sendAll(next->data(), next->size(), deadlineIn(cfg_.stallTimeoutS));
        } catch (const std::exception& e) {
            if (!c->done.load()) {
                emit("tracker: dropping client " + c->conn.peer() + ": took nothing for " +
                     shortest(cfg_.stallTimeoutS) + " s (" + e.what() + ")");
            }
            finish(c);
            return;
        }
        c->touch();
        ++sent_;
        std::lock_guard<std::mutex> lk(c->mu);
        ++c->sent;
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
        const auto bytes = std::make_shared<const std::vector<std::uint8_t>>(encodeIgtl(messageFor(*s)));
        std::lock_guard<std::mutex> lk(clientsMu_);
        for (auto& c : clients_)
            if (!c->done.load()) enqueue(c.get(), bytes);
    }
}

// Lockstep: every client but the driver gets its own copy of the driver's sample.
void IgtlTrackerServer::offerCopies(const Client* from, const TrackerSample& s) {
    std::lock_guard<std::mutex> lk(clientsMu_);
    for (auto& c : clients_) {
        if (c.get() == from || c->done.load()) continue;
        {
            std::lock_guard<std::mutex> cl(c->mu);
            if (c->copies.size() >= cfg_.queueLength) {
                c->copies.pop_front();
                ++c->dropped;
            }
            c->copies.push_back(s);
        }
        c->cv.notify_all();
    }
}

std::list<std::unique_ptr<IgtlTrackerServer::Client>> IgtlTrackerServer::takeFinished() {
    std::list<std::unique_ptr<Client>> gone;
    for (auto it = clients_.begin(); it != clients_.end();) {
        auto next = std::next(it);
        if ((*it)->done.load()) {
            if (it->get() == driver_) driver_ = nullptr;
            gone.splice(gone.end(), clients_, it);
        }
        it = next;
    }
    return gone;
}

void IgtlTrackerServer::join(std::list<std::unique_ptr<Client>>& gone) {
    for (auto& c : gone) {
        finish(c.get());
        if (c->reader.joinable()) c->reader.join();
        if (c->writer.joinable()) c->writer.join();
    }
    gone.clear();
}

void IgtlTrackerServer::acceptLoop() {
    while (!stop_.load()) {
        std::optional<TcpConnection> c = listener_.accept(0.1);
        std::unique_lock<std::mutex> lk(clientsMu_);
        std::list<std::unique_ptr<Client>> gone = takeFinished();
        if (c && clients_.size() >= cfg_.maxClients) {
            // Every slot taken: the client idle longest makes room if it has been idle long
            // enough; a flood of newcomers can never push out clients that are being served.
            Client* idlest = nullptr;
            for (auto& k : clients_)
                if (!idlest || k->lastActivityNs.load() < idlest->lastActivityNs.load()) idlest = k.get();
            const double idleS = static_cast<double>(steadyNs() - idlest->lastActivityNs.load()) * 1e-9;
            if (idleS < cfg_.idleEvictS) {
                lk.unlock();
                join(gone);
                emit("tracker: refusing " + c->peer() + ": " + std::to_string(cfg_.maxClients) +
                     " clients, none idle for " + shortest(cfg_.idleEvictS) + " s");
                continue;
            }
            emit("tracker: evicting client " + idlest->conn.peer() + " (idle " + fixed(idleS, 1) + " s) for " +
                 c->peer());
            ++evicted_;
            idlest->done = true;
            gone.splice(gone.end(), takeFinished());
        }
        Client* raw = nullptr;
        if (c) {
            auto client = std::make_unique<Client>();
            client->conn = std::move(*c);
            client->conn.setSendBufferBytes(cfg_.socketSendBufferBytes);
            client->touch();
            raw = client.get();
            clients_.push_back(std::move(client));
            raw->reader = std::thread([this, raw] { clientLoop(raw); });
            raw->writer = std::thread([this, raw] { writerLoop(raw); });
        }
        lk.unlock();
        join(gone);  // outside the lock: a leaving reader takes it once more
        if (raw) emit("tracker: client " + raw->conn.peer() + " connected");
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
                why = c->done.load() ? "dropped" : "closed the connection";
                break;
            }
            c->touch();
            if (m.type != "GET_TRANS" && m.type != "GET_TRANSFOR" && m.type != "GET_TRANSFORM") {
                continue;  // other queries and data (STT_*, GET_CAPABIL, STATUS...) are ignored
            }
            if (!m.deviceName.empty() && m.deviceName != cfg_.deviceName) {
                IgtlStatus st{4, 0, "NOT_FOUND", "no transform named '" + m.deviceName + "'"};
                enqueue(c, std::make_shared<const std::vector<std::uint8_t>>(encodeIgtl(makeStatus(m.deviceName, st))));
                continue;
            }
            double timeout = cfg_.sampleTimeoutS;
            auto it = m.metadata.find(kMetaVrcmTimeout);
            const bool vrcmPoll = it != m.metadata.end();
            if (vrcmPoll) {
                double t = 0.0;
                if (!parseNumber(it->second, t) || t < 0.0) {
                    throw Failure(ErrorKind::Protocol, "GET_TRANS: malformed " + std::string(kMetaVrcmTimeout) +
                                    " '" + it->second + "'");
                }
                timeout = t;
            }
            // Waits in wall-clock time (scaled by the pacer) are capped: a request never holds a
            // thread for long.
            const double speed = pacer_ ? pacer_->speed() : 1.0;
            const auto wallWait = std::chrono::duration<double>(std::min(timeout / speed, 60.0));
            std::optional<TrackerSample> s;
            if (cfg_.pace == IgtlTrackerServerConfig::Pace::Lockstep) {
                bool drives = false;
                {
                    std::lock_guard<std::mutex> lk(clientsMu_);
                    if (!driver_ && vrcmPoll) driver_ = c;
                    drives = driver_ == c;
                }
                if (drives) {
                    s = sampleLocked(timeout);
                    if (s) offerCopies(c, *s);
                } else {
                    // Its own copy of the driver's samples, the oldest it has not had.
                    std::unique_lock<std::mutex> lk(c->mu);
                    c->cv.wait_for(lk, wallWait,
                                   [&] { return !c->copies.empty() || c->done.load() || stop_.load(); });
                    if (!c->copies.empty()) {
                        s = c->copies.front();
                        c->copies.pop_front();
                    }
                }
            } else {
                // Never the same sample twice: wait for one this client has not had.
                std::unique_lock<std::mutex> lk(lastMu_);
                lastCv_.wait_for(lk, wallWait, [&] { return lastSerial_ > served || stop_.load(); });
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
                reply.setTimestampS(s->acquiredAtS + cfg_.clockOffsetS);
            } else {
                IgtlStatus st{7, 0, "TIME_OUT", "no sample within the timeout"};
                reply = makeStatus(cfg_.deviceName, st);
            }
            enqueue(c, std::make_shared<const std::vector<std::uint8_t>>(encodeIgtl(reply)));
        }
    } catch (const std::exception& e) {
        why = e.what();
    }
    if (!stop_.load()) emit("tracker: client " + c->conn.peer() + " left: " + why);
    {
        std::lock_guard<std::mutex> lk(clientsMu_);
        if (driver_ == c) driver_ = nullptr;
    }
    finish(c);
}

}  // namespace vrcm
