#pragma once
// Serves any Tracker (the simulator in vrcm-sim-server) as an OpenIGTLink tracking server in
// the manner of PlusServer: TRANSFORM messages named for the tool (e.g. "NeedleToTracker"),
// timestamped with the device clock, with TransformStatus / TransformValid metadata (header
// version 2; with header version 1 only valid poses are sent, as PlusServer does with
// SendValidTransformsOnly). Two paces:
//   Stream: every sample is offered to every client as the tracker produces it (at its
//     rate, played in wall-clock time by the pacer when one is given).
//     A GET_TRANS is answered with the next sample the client has not been given yet.
//   Lockstep: nothing is sent unprompted. The first client whose GET_TRANS carries vrcm's
//     vrcm.TimeoutS (a vrcm poll client) drives the world for as long as it stays: each of its
//     GET_TRANS is answered with the tracker's next sample (or STATUS TIME_OUT when none comes
//     within the timeout), so the simulation advances exactly as that controller asks, as it
//     does in process. Every other client gets its own copies of the samples the driver drew
//     (the oldest it has not had) and never advances the world: a second client cannot change
//     a deterministic run.
// Load: each client has its own bounded queue and its own writer thread. A client that falls
// behind loses its own oldest messages (counted in clientStats()); one whose socket takes
// nothing for stallTimeoutS (it does not read) is dropped; none of it ever stalls another
// client or the stream. With every slot taken, a newcomer evicts the client idle longest (no
// request and nothing taken from its socket) if it has been idle idleEvictS, else it is refused.
// Clients' messages are checked like any peer's; a malformed one drops that client only.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "devices/igtl/server/IgtlPacer.h"
#include "devices/igtl/IgtlSocket.h"
#include "devices/Tracker.h"

namespace vrcm {

struct IgtlMessage;

struct IgtlTrackerServerConfig {
    enum class Pace { Stream, Lockstep };
    std::string host = "127.0.0.1";
    int port = 18944;                       // 0: any free port (see port())
    std::string deviceName = "NeedleToTracker";
    Pace pace = Pace::Stream;
    std::uint16_t headerVersion = 2;        // 2: status metadata; 1: valid poses only
    bool exactValues = true;                // add vrcm.PoseF64 / vrcm.TimeS (version 2 only)
    double sampleTimeoutS = 1.0;            // device-clock wait for one sample
    double messageTimeoutS = 2.0;
    std::size_t maxClients = 8;
    std::uint64_t maxBodyBytes = 1u << 20;
    std::size_t queueLength = 64;           // messages waiting per client; more drop its oldest
    double stallTimeoutS = 5.0;             // a client whose socket takes nothing this long is dropped
    double idleEvictS = 10.0;               // a full server evicts a client idle this long
    int socketSendBufferBytes = 32 * 1024;  // per client: bounds what the kernel holds for it
    double clockOffsetS = 0.0;  // added to every timestamp sent (a tracker on its own clock)
};

// One client as the server sees it (for tests and the load study).
struct IgtlTrackerClientStats {
    std::string peer;
    std::uint64_t sent = 0;     // messages written to its socket
    std::uint64_t dropped = 0;  // its own oldest messages or samples dropped because it fell behind
    bool driver = false;        // lockstep: this client drives the world
};

class IgtlTrackerServer {
public:
    // `tracker` must outlive the server; `worldMutex` and `pacer` as for IgtlRobotServer.
    IgtlTrackerServer(Tracker& tracker, IgtlTrackerServerConfig cfg,
                      std::mutex* worldMutex = nullptr, DevicePacer* pacer = nullptr);
    ~IgtlTrackerServer();
    IgtlTrackerServer(const IgtlTrackerServer&) = delete;
    IgtlTrackerServer& operator=(const IgtlTrackerServer&) = delete;

    void start();  // throws a Network Failure
    void stop();
    int port() const { return port_; }
    std::uint64_t samplesSent() const { return sent_.load(); }
    std::size_t clientCount() const;
    std::vector<IgtlTrackerClientStats> clientStats() const;
    std::uint64_t clientsEvicted() const { return evicted_.load(); }
    std::function<void(const std::string&)> log;

    // The message a sample becomes (public so tests can check the encoding).
    IgtlMessage messageFor(const TrackerSample& s) const;

private:
    struct Client {
        TcpConnection conn;
        std::thread reader, writer;
        std::atomic<bool> done{false};
        std::atomic<std::int64_t> lastActivityNs{0};  // steady clock: a request, or bytes taken
        std::mutex mu;                                // guards the rest
        std::condition_variable cv;
        std::deque<std::shared_ptr<const std::vector<std::uint8_t>>> outbox;  // encoded, to send
        std::deque<TrackerSample> copies;  // lockstep: samples the driver drew, not yet given
        std::uint64_t sent = 0, dropped = 0;
        void touch();
    };
    void acceptLoop();
    void streamLoop();
    void clientLoop(Client* c);
    void writerLoop(Client* c);
    void enqueue(Client* c, std::shared_ptr<const std::vector<std::uint8_t>> bytes);
    void offerCopies(const Client* from, const TrackerSample& s);
    std::list<std::unique_ptr<Client>> takeFinished();  // clientsMu_ held
    void join(std::list<std::unique_ptr<Client>>& gone);  // clientsMu_ not held
    void finish(Client* c);
    void emit(const std::string& line);
    std::optional<TrackerSample> sampleLocked(double timeoutS);

    Tracker& tracker_;
    IgtlTrackerServerConfig cfg_;
    std::mutex* worldMutex_;
    DevicePacer* pacer_;
    TcpListener listener_;
    int port_ = 0;
    std::thread acceptThread_;
    std::thread streamThread_;
    std::atomic<bool> stop_{false};
    std::atomic<std::uint64_t> sent_{0};
    std::atomic<std::uint64_t> evicted_{0};
    mutable std::mutex clientsMu_;
    std::list<std::unique_ptr<Client>> clients_;
    const Client* driver_ = nullptr;  // lockstep; clientsMu_
    std::mutex lastMu_;
    std::condition_variable lastCv_;
    std::optional<TrackerSample> last_;
    std::uint64_t lastSerial_ = 0;  // counts samples produced (stream pace)
    std::mutex logMu_;
};

}  // namespace vrcm
