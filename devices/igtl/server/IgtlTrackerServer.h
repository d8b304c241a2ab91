#pragma once
// Serves any Tracker (the simulator in vrcm-sim-server) as an OpenIGTLink tracking server in
// the manner of PlusServer: TRANSFORM messages named for the tool (e.g. "NeedleToTracker"),
// timestamped with the device clock, with TransformStatus / TransformValid metadata (header
// version 2; with header version 1 only valid poses are sent, as PlusServer does with
// SendValidTransformsOnly). Two paces:
//   Stream: every sample is broadcast to every client as the tracker produces it (at its
//     rate, played in wall-clock time by the pacer when one is given).
//     A GET_TRANS is answered with the next sample the client has not been given yet.
//   Lockstep: nothing is sent unprompted; each GET_TRANS is answered with the tracker's next
//     sample (or STATUS TIME_OUT when none comes within the timeout the request carries), so
//     the simulation advances exactly as the controller asks, as it does in process.
// Clients' messages are checked like any peer's; a malformed one drops that client only.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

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
    std::function<void(const std::string&)> log;

    // The message a sample becomes (public so tests can check the encoding).
    IgtlMessage messageFor(const TrackerSample& s) const;

private:
    struct Client {
        TcpConnection conn;
        std::mutex sendMu;
        std::thread reader;
        std::atomic<bool> done{false};
    };
    void acceptLoop();
    void streamLoop();
    void clientLoop(Client* c);
    void broadcast(const IgtlMessage& m);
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
    mutable std::mutex clientsMu_;
    std::list<std::unique_ptr<Client>> clients_;
    std::mutex lastMu_;
    std::condition_variable lastCv_;
    std::optional<TrackerSample> last_;
    std::uint64_t lastSerial_ = 0;  // counts samples produced (stream pace)
    std::mutex logMu_;
};

}  // namespace vrcm
