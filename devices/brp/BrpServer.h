#pragma once
// The ProstateBRP robot endpoint: an OpenIGTLink server (devices/igtl/IgtlSocket.h, bound to
// one address, 127.0.0.1 unless told otherwise) for ONE navigation client at a time, speaking
// the protocol of devices/brp/BrpProtocol.h. A second client is refused while one is
// connected (its connection is closed at once, and logged): two navigators must never command
// one robot. A client that leaves during a motion stops it (requestStop: the placement ends
// "stopped"); anything malformed it sends drops it, never the server.
// Threads: an accept thread; a reader thread per client, which answers at once (the ACK never
// waits behind a motion) and hands START_UP and MOVE_TO_TARGET to one worker thread; every send
// is serialised on the connection, each bounded by sendTimeoutS.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "devices/brp/BrpProtocol.h"
#include "devices/igtl/IgtlSocket.h"

namespace vrcm {

struct BrpServerConfig {
    std::string host = "127.0.0.1";
    int port = 18944;              // 0: any free port (see port())
    double sendTimeoutS = 1.0;     // a client that takes no data for this long is dropped
    double messageTimeoutS = 2.0;  // a message, once begun, must arrive whole within this
    std::uint64_t maxBodyBytes = 1u << 20;
};

// "[HOST:]PORT" (host 127.0.0.1 when absent; port 0 picks a free one), as --serve-brp takes it;
// throws a BadInput Failure naming the text.
BrpServerConfig brpServerConfig(const std::string& hostPort,
                                const std::string& option = "--serve-brp");

class BrpServer {
  public:
    BrpServer(BrpProtocol& protocol, BrpServerConfig cfg = {});
    ~BrpServer();
    BrpServer(const BrpServer&) = delete;
    BrpServer& operator=(const BrpServer&) = delete;

    void start();  // binds and serves in the background; throws a Network Failure
    // Stops a motion under way, waits for the worker's job to end, closes everything.
    void stop();
    bool running() const { return running_.load(); }
    int port() const { return port_; }
    bool clientConnected() const;
    std::uint64_t clientsRefused() const { return refused_.load(); }

    // Every message in and out and every phase, one line each (any thread; serialised).
    std::function<void(const std::string&)> log;

    // "STRING CMD_0001 'START_UP'", "STATUS TARGET 10:3 unreachable 'why'", ...
    static std::string describe(const IgtlMessage& m);

  private:
    struct Client {
        TcpConnection conn;
        std::thread reader;
        std::atomic<bool> done{false};
    };
    void acceptLoop();
    void readerLoop(Client* c);
    void workerLoop();
    void send(const IgtlMessage& m);
    void logLine(const std::string& line);
    // The connected client whose reader has not ended, or null; clientMu_ held.
    Client* liveClient() const {
        return client_ && !client_->done.load() ? client_.get() : nullptr;
    }

    BrpProtocol& protocol_;
    BrpServerConfig cfg_;
    TcpListener listener_;
    int port_ = 0;
    std::atomic<bool> running_{false};
    std::atomic<bool> stop_{false};
    std::atomic<std::uint64_t> refused_{0};
    std::thread acceptThread_;
    std::thread workerThread_;
    mutable std::mutex clientMu_;  // client_ itself
    std::unique_ptr<Client> client_;
    std::mutex sendMu_;  // one message at a time on the connection
    std::mutex jobMu_;
    std::condition_variable jobCv_;
    std::deque<BrpJob> jobs_;
    std::mutex logMu_;
};

}  // namespace vrcm
