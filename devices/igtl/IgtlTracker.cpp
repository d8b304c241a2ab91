#include "devices/igtl/IgtlTracker.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>

#include "control/core/Text.h"
#include "devices/Clock.h"
#include "devices/igtl/IgtlWire.h"

namespace vrcm {

namespace {

double wallClockS() {
    return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
        .count();
}

double secondsBetween(SteadyClock::time_point a, SteadyClock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
}

SteadyClock::time_point plusSeconds(SteadyClock::time_point t, double s) {
    return t + std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(s));
}

// A PLUS tool status string (igsioCommon::ConvertToolStatusToString: OK, MISSING,
// OUT_OF_VIEW, OUT_OF_VOLUME, INVALID, REQ_TIMEOUT, PATH_NOT_FOUND, UNKNOWN, SWITCH*_IS_ON;
// older PLUS writes TOOL_MISSING and so on), compared without case as PLUS does.
ToolStatus toolStatusOf(std::string v) {
    for (char& c : v) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    if (v.rfind("TOOL_", 0) == 0) v.erase(0, 5);
    if (v == "OK") return ToolStatus::Ok;
    if (v == "MISSING") return ToolStatus::Missing;
    if (v == "OUT_OF_VIEW") return ToolStatus::OutOfView;
    if (v == "OUT_OF_VOLUME") return ToolStatus::OutOfVolume;
    return ToolStatus::Invalid;  // INVALID, REQ_TIMEOUT, UNKNOWN, switch states, anything else
}

// The status of one tool in a message: PLUS's per-tool key "<tool>Status" (TDATA: one key per
// element, the name as the element carries it), then the message's "TransformStatus", then
// "TransformValid" (Slicer's), and without any of them OK, as PLUS reads a message without
// status metadata.
ToolStatus statusFromMetadata(const IgtlMetadata& md, const std::string& tool) {
    auto it = md.find(tool + "Status");
    if (it != md.end()) return toolStatusOf(it->second);
    it = md.find(kMetaTransformStatus);
    if (it != md.end()) return toolStatusOf(it->second);
    it = md.find(kMetaTransformValid);
    if (it != md.end()) {
        const std::string& v = it->second;
        return (v == "true" || v == "TRUE" || v == "True" || v == "1") ? ToolStatus::Ok
                                                                         : ToolStatus::Invalid;
    }
    return ToolStatus::Ok;
}

bool isKnownIgtlType(const std::string& t) {
    static const char* known[] = {"TRANSFORM", "POSITION", "QTRANS",   "IMAGE",   "STATUS",
                                  "CAPABILITY", "IMGMETA", "LBMETA",   "COLORT",  "POINT",
                                  "TRAJ",       "TDATA",   "QTDATA",   "SENSOR",  "STRING",
                                  "NDARRAY",    "BIND",    "POLYDATA", "VIDEO",   "VIDEOMETA",
                                  "COMMAND",    "CAPABIL", "TRAJECTORY"};
    for (const char* k : known)
        if (t == k) return true;
    for (const char* prefix : {"GET_", "STT_", "STP_", "RTS_"})
        if (t.rfind(prefix, 0) == 0 && t.size() > 4) return true;
    return false;
}

}  // namespace

IgtlTrackerClient::IgtlTrackerClient(IgtlTrackerConfig cfg) : LifecycleDevice("tracker"), cfg_(std::move(cfg)) {}

IgtlTrackerClient::~IgtlTrackerClient() { stopReader(); }

Status IgtlTrackerClient::lastProblem() const {
    std::lock_guard<std::mutex> lk(mu_);
    return problem_ ? Status::failure(*problem_) : Status::success();
}

void IgtlTrackerClient::setProblem(const Error& e) {
    std::lock_guard<std::mutex> lk(mu_);
    problem_ = e;
}

namespace {
// The kind of a failure caught as std::exception: a Failure's own, Network otherwise.
ErrorKind kindOf(const std::exception& e) {
    const auto* f = dynamic_cast<const Failure*>(&e);
    return f ? f->kind() : ErrorKind::Network;
}
}  // namespace

std::uint64_t IgtlTrackerClient::messagesSkipped() const {
    std::lock_guard<std::mutex> lk(mu_);
    return skippedUnknown_;
}

std::string IgtlTrackerClient::lastSkippedType() const {
    std::lock_guard<std::mutex> lk(mu_);
    return lastSkippedType_;
}

double IgtlTrackerClient::measuredRateHz() const {
    std::lock_guard<std::mutex> lk(mu_);
    if (arrivalIntervals_.size() < 3) return 0.0;
    std::vector<double> v = arrivalIntervals_;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    const double median = v[v.size() / 2];
    return median > 0.0 ? 1.0 / median : 0.0;
}

double IgtlTrackerClient::validityPeriodS() const {
    std::lock_guard<std::mutex> lk(mu_);
    return validityLocked();
}

double IgtlTrackerClient::validityLocked() const {
    double interval = 0.0;
    if (cfg_.nominalRateHz > 0.0) {
        interval = 1.0 / cfg_.nominalRateHz;
    } else if (arrivalIntervals_.size() >= 3) {
        std::vector<double> v = arrivalIntervals_;
        std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
        interval = v[v.size() / 2];
    }
    if (!(interval > 0.0)) return cfg_.initialValidityS;
    return std::clamp(cfg_.validityFactor * interval, 0.02, 10.0);
}

// Called with mu_ held, for every update of our tool (OK or not).
void IgtlTrackerClient::noteArrival() {
    const auto now = SteadyClock::now();
    if (lastArrival_ != SteadyClock::time_point{} && received_.load() > 0) {
        const double dt = secondsBetween(lastArrival_, now);
        arrivalIntervals_.push_back(dt);
        if (arrivalIntervals_.size() > 15) arrivalIntervals_.erase(arrivalIntervals_.begin());
    }
    lastArrival_ = now;
    nextStaleAt_ = plusSeconds(now, validityLocked());
}

Status IgtlTrackerClient::onRequest(DeviceRequest r, DeviceState, DeviceState to) {
    switch (r) {
        case DeviceRequest::Connect: {
            TcpConnection c;
            try {
                c = TcpConnection::connect(cfg_.host, cfg_.port, cfg_.connectTimeoutS);
                if (cfg_.mode == IgtlTrackerConfig::Mode::Stream && cfg_.startTdataStream) {
                    sendIgtl(c,
                             makeStartTrackingData(cfg_.toolName, cfg_.tdataResolutionMs, ""),
                             cfg_.messageTimeoutS);
                }
            } catch (const Failure& e) {
                const Error why{e.kind(), std::string("tracker: ") + e.what()};
                setProblem(why);
                return Status::failure(why);
            }
            {
                std::lock_guard<std::mutex> lk(mu_);
                conn_ = std::make_unique<TcpConnection>(std::move(c));
                queue_.clear();
                arrivalIntervals_.clear();
                received_ = 0;
                haveDeviceTime_ = false;
                lastArrival_ = SteadyClock::now();
                nextStaleAt_ = plusSeconds(lastArrival_, validityLocked());
                problem_.reset();
            }
            linkUp_ = true;
            if (cfg_.mode == IgtlTrackerConfig::Mode::Stream) {
                stopReader_ = false;
                reader_ = std::thread([this] { readerLoop(); });
            }
            return {};
        }
        case DeviceRequest::Enable:
        case DeviceRequest::Disable:
            return {};
        case DeviceRequest::Disconnect:
        case DeviceRequest::Fault:
        case DeviceRequest::Reset: {
            stopReader();
            std::lock_guard<std::mutex> lk(mu_);
            if (conn_) conn_->close();
            conn_.reset();
            linkUp_ = false;
            queue_.clear();
            setState(to);  // now, so that a nextSample() waiting for a sample sees it at once
            cv_.notify_all();
            return {};
        }
    }
    return Status::fault("tracker: unknown request");
}

void IgtlTrackerClient::stopReader() {
    {
        std::lock_guard<std::mutex> lk(mu_);
        stopReader_ = true;
        if (conn_) conn_->shutdown();
        cv_.notify_all();
    }
    if (reader_.joinable()) reader_.join();
}

bool IgtlTrackerClient::handleMessage(const IgtlMessage& m, TrackerSample& out) {
    // A well-framed message (its header, size and CRC checked by the reader) that is not our
    // tool's TRANSFORM or a TDATA is skipped whole, as OpenIGTLink peers do: another tool, an
    // IMAGE, a PLUS TRACKEDFRAME, a type this client does not know.
    if (!isKnownIgtlType(m.type)) {
        std::lock_guard<std::mutex> lk(mu_);
        ++skippedUnknown_;
        lastSkippedType_ = m.type;
        return false;
    }
    bool ours = false;
    ToolStatus status = ToolStatus::Ok;
    Pose pose = Pose::Identity();
    std::string contentError;
    if (m.type == "TRANSFORM" && m.deviceName == cfg_.toolName) {
        status = statusFromMetadata(m.metadata, m.deviceName);
        if (m.content.size() != 48) {
            throw Failure(ErrorKind::Protocol, "TRANSFORM '" + m.deviceName + "': content is " +
                            std::to_string(m.content.size()) + " bytes, a TRANSFORM has 48");
        }
        ours = true;
        if (status == ToolStatus::Ok) {
            try {
                pose = transformOf(m);
            } catch (const Failure& e) {
                contentError = e.what();
                status = ToolStatus::Invalid;
            }
        }
    } else if (m.type == "TDATA") {
        // Framing errors in TDATA (size not a multiple of 70) close the connection.
        if (m.content.size() % 70 != 0) {
            throw Failure(ErrorKind::Protocol, "TDATA '" + m.deviceName + "': content is not whole 70-byte elements");
        }
        for (const auto& e : trackingDataOf(m)) {
            if (e.name != cfg_.toolName) continue;
            ours = true;
            status = statusFromMetadata(m.metadata, e.name);  // PLUS: "<element>Status"
            if (!e.problem.empty()) {
                contentError = e.problem;
                if (status == ToolStatus::Ok) status = ToolStatus::Invalid;
            } else {
                pose = e.pose;
            }
        }
    }
    if (!ours) return false;

    // vrcm's exact-value extension, used only when consistent with the standard content.
    if (status == ToolStatus::Ok) {
        auto it = m.metadata.find(kMetaVrcmPose);
        if (it != m.metadata.end()) {
            std::vector<double> v;
            Pose exact;
            if (parseNumbers(it->second, v) && poseFromNumbers(v, exact) &&
                (exact.translation() - pose.translation()).cwiseAbs().maxCoeff() <=
                    1e-3 + 1e-6 * pose.translation().cwiseAbs().maxCoeff() &&
                (exact.linear() - pose.linear()).cwiseAbs().maxCoeff() <= 1e-5) {
                pose = exact;
            } else {
                contentError = m.type + " '" + m.deviceName + "': " + kMetaVrcmPose +
                               " is malformed or disagrees with the content; ignored";
            }
        }
    }
    // The message's timestamp is the acquisition time (an unset one, 0, means "now").
    double t = m.hasTimestamp() ? m.timestampS() : wallClockS();
    auto it = m.metadata.find(kMetaVrcmTime);
    if (it != m.metadata.end()) {
        // The exact device time, when it agrees with the header's (or the header has none).
        double exactT = 0.0;
        if (parseNumber(it->second, exactT) &&
            (!m.hasTimestamp() ? exactT < 2.5e-10 : std::abs(exactT - t) < 1e-6)) {
            t = exactT;
        }
    }
    out.acquiredAtS = t;
    out.receivedAtS = monotonicNowS();  // the arrival, on this machine's clock (devices/Clock.h)
    out.status = status;
    out.sensorToTracker = status == ToolStatus::Ok ? pose : Pose::Identity();
    std::lock_guard<std::mutex> lk(mu_);
    if (!contentError.empty()) problem_ = Error{ErrorKind::Protocol, contentError};
    noteArrival();
    lastDeviceTimeS_ = t;
    haveDeviceTime_ = true;
    ++received_;
    return true;
}

void IgtlTrackerClient::readerLoop() {
    double backoff = cfg_.reconnectMinS;
    TcpConnection* c = nullptr;
    {
        std::lock_guard<std::mutex> lk(mu_);
        c = conn_.get();
    }
    while (!stopReader_.load()) {
        if (c == nullptr) {
            {
                std::unique_lock<std::mutex> lk(mu_);
                cv_.wait_for(lk, std::chrono::duration<double>(backoff),
                             [this] { return stopReader_.load(); });
            }
            if (stopReader_.load()) break;
            try {
                TcpConnection fresh =
                    TcpConnection::connect(cfg_.host, cfg_.port, cfg_.connectTimeoutS);
                if (cfg_.startTdataStream) {
                    sendIgtl(fresh,
                             makeStartTrackingData(cfg_.toolName, cfg_.tdataResolutionMs, ""),
                             cfg_.messageTimeoutS);
                }
                std::lock_guard<std::mutex> lk(mu_);
                if (stopReader_.load()) break;
                conn_ = std::make_unique<TcpConnection>(std::move(fresh));
                c = conn_.get();
                linkUp_ = true;
                ++reconnects_;
                backoff = cfg_.reconnectMinS;
            } catch (const std::exception& e) {
                setProblem(Error{kindOf(e), std::string("tracker: reconnecting: ") + e.what()});
                backoff = std::min(backoff * 2.0, cfg_.reconnectMaxS);
            }
            continue;
        }
        std::optional<Error> failure;
        try {
            IgtlMessage m;
            const IgtlRead r = readIgtl(*c, 0.1, cfg_.messageTimeoutS, cfg_.maxBodyBytes, m);
            if (r == IgtlRead::Idle) continue;
            if (r == IgtlRead::Closed) {
                failure = Error{ErrorKind::Network, "tracker: the server closed the connection"};
            } else {
                TrackerSample s;
                if (handleMessage(m, s)) {
                    std::lock_guard<std::mutex> lk(mu_);
                    queue_.push_back(s);
                    if (queue_.size() > 10000) queue_.pop_front();
                    cv_.notify_all();
                }
                continue;
            }
        } catch (const std::exception& e) {
            failure = Error{kindOf(e), std::string("tracker: ") + e.what()};
        }
        if (stopReader_.load()) break;
        // Drop the connection; the samples already queued stay valid.
        std::lock_guard<std::mutex> lk(mu_);
        problem_ = failure;
        conn_->close();
        conn_.reset();
        c = nullptr;
        linkUp_ = false;
        cv_.notify_all();
    }
}

std::optional<TrackerSample> IgtlTrackerClient::nextSample(double timeoutS) {
    if (cfg_.mode == IgtlTrackerConfig::Mode::Poll) return pollSample(timeoutS);
    std::unique_lock<std::mutex> lk(mu_);
    const auto deadline = plusSeconds(SteadyClock::now(), std::max(0.0, timeoutS));
    for (;;) {
        const DeviceState st = state();
        if (st != DeviceState::Connected && st != DeviceState::Enabled) return std::nullopt;
        if (!queue_.empty()) {
            TrackerSample s = queue_.front();
            queue_.pop_front();
            return s;
        }
        const auto now = SteadyClock::now();
        if (now >= nextStaleAt_) {
            // No update within the validity period: the tool is out of view (or, with the link
            // down, missing). Reported once per validity period, never with a pose.
            TrackerSample s;
            s.status = linkUp_.load() ? ToolStatus::OutOfView : ToolStatus::Missing;
            s.acquiredAtS = haveDeviceTime_
                                ? lastDeviceTimeS_ + secondsBetween(lastArrival_, now)
                                : wallClockS();
            s.receivedAtS = monotonicNowS();
            nextStaleAt_ = plusSeconds(now, validityLocked());
            return s;
        }
        if (now >= deadline) return std::nullopt;
        cv_.wait_until(lk, std::min(deadline, nextStaleAt_));
    }
}

std::optional<TrackerSample> IgtlTrackerClient::pollSample(double timeoutS) {
    TcpConnection* c = nullptr;
    {
        std::lock_guard<std::mutex> lk(mu_);
        const DeviceState st = state();
        if (st != DeviceState::Connected && st != DeviceState::Enabled) return std::nullopt;
        c = conn_.get();
    }
    if (c == nullptr) {
        try {
            TcpConnection fresh =
                TcpConnection::connect(cfg_.host, cfg_.port, cfg_.connectTimeoutS);
            std::lock_guard<std::mutex> lk(mu_);
            conn_ = std::make_unique<TcpConnection>(std::move(fresh));
            c = conn_.get();
            linkUp_ = true;
            ++reconnects_;
        } catch (const std::exception& e) {
            setProblem(Error{kindOf(e), std::string("tracker: reconnecting: ") + e.what()});
            return std::nullopt;
        }
    }
    Error failure{ErrorKind::Network, ""};
    try {
        IgtlMessage req = makeGetTransform(cfg_.toolName);
        req.headerVersion = 2;
        req.metadata[kMetaVrcmTimeout] = shortest(std::max(0.0, timeoutS));
        sendIgtl(*c, req, cfg_.messageTimeoutS);
        const Deadline deadline = deadlineIn(cfg_.pollReplyTimeoutS);
        for (;;) {
            const double left = secondsUntil(deadline);
            if (left <= 0.0) {
                failure.message = "tracker: no reply to GET_TRANS '" + cfg_.toolName + "' within " +
                                  shortest(cfg_.pollReplyTimeoutS) + " s";
                break;
            }
            IgtlMessage m;
            const IgtlRead r = readIgtl(*c, left, cfg_.messageTimeoutS, cfg_.maxBodyBytes, m);
            if (r == IgtlRead::Idle) continue;
            if (r == IgtlRead::Closed) {
                failure.message = "tracker: the server closed the connection";
                break;
            }
            if (m.type == "STATUS" && m.deviceName == cfg_.toolName) {
                const IgtlStatus st = statusOf(m);
                if (st.code == 7) return std::nullopt;  // STATUS_TIME_OUT: no sample in time
                TrackerSample s;
                s.status = st.code == 4 ? ToolStatus::Missing : ToolStatus::Invalid;
                s.acquiredAtS = m.hasTimestamp() ? m.timestampS() : wallClockS();
                s.receivedAtS = monotonicNowS();
                return s;
            }
            TrackerSample s;
            if (handleMessage(m, s)) {
                std::lock_guard<std::mutex> lk(mu_);
                nextStaleAt_ = plusSeconds(SteadyClock::now(), 1e6);  // poll mode: never stale
                return s;
            }
        }
    } catch (const std::exception& e) {
        failure = Error{kindOf(e), std::string("tracker: ") + e.what()};
    }
    std::lock_guard<std::mutex> lk(mu_);
    problem_ = failure;
    if (conn_) conn_->close();
    conn_.reset();
    linkUp_ = false;
    return std::nullopt;
}

}  // namespace vrcm
