#pragma once
// A Tracker that reads one tool's pose from an OpenIGTLink server (PlusServer, a tracker's
// own server, or vrcm-sim-server). Poses are sensorToTracker as the server sends them:
// TRANSFORM messages whose device name is the tool name (e.g. "NeedleToTracker"), or the
// element of that name in TDATA messages.
//
// Stream mode (default, what PlusServer does): a reader thread receives every message,
// honours PLUS's TransformStatus / TransformValid metadata (header version 2), keeps each
// message's timestamp as the acquisition time, and reconnects with exponential backoff when
// the link drops. When updates stop for longer than the validity period (validityFactor
// update intervals, the interval measured from the arrivals unless a nominal rate is given),
// nextSample reports the tool OUT_OF_VIEW (MISSING while the link is down), once per
// validity period, and never repeats an old pose.
// Poll mode: each nextSample sends GET_TRANS and waits for that one reply; vrcm-sim-server's
// lockstep pace answers it with the simulator's next sample, so a run across processes is
// sample-for-sample the in-process run.
//
// The tool's status is PLUS's: a TDATA element's own "<tool>Status" metadata key (what
// PlusServer writes), else the message's "TransformStatus", else "TransformValid", else OK;
// a MISSING, OUT_OF_VIEW or INVALID tool's matrix is never used. Well-framed messages this
// client does not need (other tools, other devices' names in any bytes, IMAGE, a PLUS
// TRACKEDFRAME, types it does not know) are skipped whole and the link stays open.
// Malformed input (bad CRC, truncated or oversized messages, a TRANSFORM of the wrong size)
// closes the connection, and lastProblem() says why (Protocol; a lost or refused connection is
// Network); a TRANSFORM whose matrix is not a rotation is reported as an INVALID sample. The
// lifecycle is the devices' one (devices/DeviceLifecycle.h): a connection that cannot be made
// is refused with a Network error; the tracker never enters Fault on its own (it reconnects).
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "devices/igtl/IgtlSocket.h"
#include "devices/DeviceLifecycle.h"
#include "devices/Tracker.h"

namespace vrcm {

struct IgtlMessage;

struct IgtlTrackerConfig {
    enum class Mode { Stream, Poll };
    std::string host = "127.0.0.1";
    int port = 18944;
    std::string toolName = "NeedleToTracker";
    Mode mode = Mode::Stream;
    bool startTdataStream = false;  // send STT_TDATA on connecting (servers that wait for it)
    int tdataResolutionMs = 10;     // the STT_TDATA resolution asked for
    double connectTimeoutS = 2.0;
    double nominalRateHz = 0.0;     // > 0: validity from this rate instead of the measured one
    double validityFactor = 3.0;    // out of view after this many update intervals without one
    double initialValidityS = 1.0;  // validity before the rate has been measured
    double reconnectMinS = 0.1;     // backoff doubles from here...
    double reconnectMaxS = 2.0;     // ...up to here
    double pollReplyTimeoutS = 5.0; // poll mode: a missing reply drops the connection
    double messageTimeoutS = 2.0;   // a message begun must be complete within this
    std::uint64_t maxBodyBytes = 16u << 20;
};

class IgtlTrackerClient : public LifecycleDevice<Tracker> {
public:
    explicit IgtlTrackerClient(IgtlTrackerConfig cfg);
    ~IgtlTrackerClient() override;

    std::string toolName() const override { return cfg_.toolName; }
    std::optional<TrackerSample> nextSample(double timeoutS) override;

    const IgtlTrackerConfig& config() const { return cfg_; }
    bool linkUp() const { return linkUp_.load(); }
    // The last problem the link met since connecting (a refused message, a lost connection, a
    // failed reconnection); ok when none.
    Status lastProblem() const override;
    double measuredRateHz() const;        // 0 until measured
    double validityPeriodS() const;
    std::uint64_t samplesReceived() const { return received_.load(); }
    std::uint64_t reconnects() const { return reconnects_.load(); }
    // Well-framed messages of a type this client does not know (a PLUS TRACKEDFRAME, a
    // vendor's own type), skipped whole on an open link; the last such type.
    std::uint64_t messagesSkipped() const;
    std::string lastSkippedType() const;

  private:
    void readerLoop();
    bool handleMessage(const IgtlMessage& m, TrackerSample& out);
    Status onRequest(DeviceRequest r, DeviceState from, DeviceState to) override;
    void setProblem(const Error& e);
    void noteArrival();
    double validityLocked() const;
    void stopReader();
    std::optional<TrackerSample> pollSample(double timeoutS);

    IgtlTrackerConfig cfg_;
    mutable std::mutex mu_;
    std::condition_variable cv_;
    std::unique_ptr<TcpConnection> conn_;  // stream: owned by the reader thread once started
    std::thread reader_;
    std::atomic<bool> stopReader_{false};
    std::atomic<bool> linkUp_{false};
    std::atomic<std::uint64_t> received_{0};
    std::atomic<std::uint64_t> reconnects_{0};
    std::deque<TrackerSample> queue_;
    std::optional<Error> problem_;
    std::uint64_t skippedUnknown_ = 0;
    std::string lastSkippedType_;
    std::vector<double> arrivalIntervals_;   // recent update intervals (s), local clock
    SteadyClock::time_point lastArrival_{};  // local time of the last update (or connect)
    double lastDeviceTimeS_ = 0.0;           // device time of the last update
    bool haveDeviceTime_ = false;
    SteadyClock::time_point nextStaleAt_{};  // when the next out-of-view report is due
};

}  // namespace vrcm
