#include "devices/brp/BrpServer.h"

#include <chrono>
#include <cstdio>

#include "control/core/Text.h"

namespace vrcm {

BrpServerConfig brpServerConfig(const std::string& hostPort, const std::string& option) {
    BrpServerConfig c;
    std::string port = hostPort;
    if (const std::size_t colon = hostPort.rfind(':'); colon != std::string::npos) {
        c.host = hostPort.substr(0, colon);
        port = hostPort.substr(colon + 1);
        if (c.host.empty())
            throw Failure(ErrorKind::BadInput, option + " '" + hostPort + "': no host before ':'");
    }
    bool digits = !port.empty() && port.size() <= 5;
    for (char ch : port) digits = digits && ch >= '0' && ch <= '9';
    const int p = digits ? std::stoi(port) : -1;
    if (p < 0 || p > 65535) {
        throw Failure(ErrorKind::BadInput,
                      option + " '" + hostPort + "': port '" + port + "' is not in 0..65535");
    }
    c.port = p;
    return c;
}

BrpServer::BrpServer(BrpProtocol& protocol, BrpServerConfig cfg)
    : protocol_(protocol), cfg_(std::move(cfg)) {}

BrpServer::~BrpServer() { stop(); }

void BrpServer::logLine(const std::string& line) {
    std::lock_guard<std::mutex> lk(logMu_);
    if (log) log(line);
}

bool BrpServer::clientConnected() const {
    std::lock_guard<std::mutex> lk(clientMu_);
    return liveClient() != nullptr;
}

std::string BrpServer::describe(const IgtlMessage& m) {
    std::string s = m.type + " " + m.deviceName;
    try {
        if (m.type == "STRING") {
            s += " '" + stringOf(m) + "'";
        } else if (m.type == "STATUS") {
            const IgtlStatus st = statusOf(m);
            s += format(" %d:%lld", st.code, static_cast<long long>(st.subCode));
            if (!st.errorName.empty()) s += " " + st.errorName;
            if (!st.text.empty()) s += " '" + st.text + "'";
        } else if (m.type == "TRANSFORM") {
            const Pose p = transformOf(m);
            const Vector3d t = p.translation(), z = p.linear().col(2);
            s += format(" t=(%.2f, %.2f, %.2f) z=(%.3f, %.3f, %.3f)", t.x(), t.y(), t.z(), z.x(),
                        z.y(), z.z());
        }
    } catch (const std::exception& e) {
        s += " (" + std::string(e.what()) + ")";
    }
    return s;
}

void BrpServer::start() {
    if (running_.load()) return;
    listener_ = TcpListener::bind(cfg_.host, cfg_.port);
    port_ = listener_.port();
    stop_ = false;
    running_ = true;
    workerThread_ = std::thread([this] { workerLoop(); });
    acceptThread_ = std::thread([this] { acceptLoop(); });
    logLine("BRP: listening on " + listener_.host() + ":" + std::to_string(port_));
}

void BrpServer::stop() {
    if (!running_.load()) return;
    for (const std::string& l : protocol_.clientLost()) logLine(l);
    stop_ = true;
    if (acceptThread_.joinable()) acceptThread_.join();
    std::unique_ptr<Client> c;
    {
        std::lock_guard<std::mutex> ls(sendMu_);
        std::lock_guard<std::mutex> lc(clientMu_);
        c = std::move(client_);
    }
    if (c) {
        c->conn.shutdown();
        if (c->reader.joinable()) c->reader.join();
    }
    {
        std::lock_guard<std::mutex> lk(jobMu_);
        jobs_.clear();  // the job under way (a stopped motion) ends; none after it starts
    }
    jobCv_.notify_all();
    if (workerThread_.joinable()) workerThread_.join();
    listener_.close();
    running_ = false;
}

void BrpServer::acceptLoop() {
    while (!stop_.load()) {
        std::optional<TcpConnection> conn = listener_.accept(0.1);
        if (!conn) continue;
        std::unique_ptr<Client> old;
        Client* hungUp = nullptr;
        {
            std::lock_guard<std::mutex> lk(clientMu_);
            Client* live = liveClient();
            if (live && live->conn.peerHungUp()) {
                // A client that closed its end is gone, though its reader may not have seen
                // the end yet: a navigation program that reconnects at once is not refused.
                hungUp = live;
            } else if (live) {
                ++refused_;
                logLine("BRP: refusing " + conn->peer() + ": a navigation client (" +
                        live->conn.peer() + ") is connected");
                conn->close();
                continue;
            }
        }
        // Its reader answers what it sent before closing, then ends.
        if (hungUp && hungUp->reader.joinable()) hungUp->reader.join();
        {
            std::lock_guard<std::mutex> ls(sendMu_);
            std::lock_guard<std::mutex> lc(clientMu_);
            old = std::move(client_);
        }
        if (old && old->reader.joinable()) old->reader.join();
        auto client = std::make_unique<Client>();
        client->conn = std::move(*conn);
        Client* raw = client.get();
        logLine("BRP: navigation client " + raw->conn.peer() + " connected");
        std::lock_guard<std::mutex> ls(sendMu_);
        std::lock_guard<std::mutex> lc(clientMu_);
        client_ = std::move(client);
        raw->reader = std::thread([this, raw] { readerLoop(raw); });
    }
}

void BrpServer::send(const IgtlMessage& m) {
    std::lock_guard<std::mutex> ls(sendMu_);
    Client* c = nullptr;
    {
        std::lock_guard<std::mutex> lc(clientMu_);
        c = liveClient();
    }
    if (!c) {
        logLine("BRP: not sent (no client): " + describe(m));
        return;
    }
    try {
        sendIgtl(c->conn, m, cfg_.sendTimeoutS);
        logLine("BRP -> " + describe(m));
    } catch (const std::exception& e) {
        logLine("BRP: dropping client " + c->conn.peer() + ": " + e.what());
        c->done = true;
        c->conn.shutdown();
    }
}

void BrpServer::readerLoop(Client* c) {
    std::string why = "server stopping";
    try {
        while (!stop_.load() && !c->done.load()) {
            IgtlMessage m;
            const IgtlRead r = readIgtl(c->conn, 0.1, cfg_.messageTimeoutS, cfg_.maxBodyBytes, m);
            if (r == IgtlRead::Closed) {
                why = "closed the connection";
                break;
            }
            if (r != IgtlRead::Message) continue;
            logLine("BRP <- " + describe(m));
            BrpReply reply = protocol_.handle(m);
            for (const IgtlMessage& out : reply.messages) send(out);
            for (const std::string& l : reply.log) logLine(l);
            if (!reply.jobs.empty()) {
                std::lock_guard<std::mutex> lk(jobMu_);
                for (BrpJob& j : reply.jobs) jobs_.push_back(std::move(j));
                jobCv_.notify_all();
            }
        }
    } catch (const std::exception& e) {
        why = e.what();
    }
    c->done = true;
    c->conn.shutdown();
    if (!stop_.load()) {
        logLine("BRP: navigation client " + c->conn.peer() + " left: " + why);
        for (const std::string& l : protocol_.clientLost()) logLine(l);
    }
}

void BrpServer::workerLoop() {
    const BrpEmit emit = [this](const IgtlMessage& m) { send(m); };
    std::unique_lock<std::mutex> lk(jobMu_);
    for (;;) {
        jobCv_.wait(lk, [this] { return stop_.load() || !jobs_.empty(); });
        if (jobs_.empty()) return;  // stopping, nothing left
        BrpJob job = std::move(jobs_.front());
        jobs_.pop_front();
        lk.unlock();
        try {
            job(emit);
        } catch (const std::exception& e) {
            logLine(std::string("BRP: a job failed: ") + e.what());
        }
        lk.lock();
    }
}

}  // namespace vrcm
