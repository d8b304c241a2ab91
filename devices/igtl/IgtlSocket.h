#pragma once
// TCP transport for the OpenIGTLink devices: a connection whose every blocking call has a
// deadline (poll-based), and a listener bound to ONE address (127.0.0.1 unless told
// otherwise; port 0 picks a free port). The OpenIGTLink library's own sockets bind every
// address and block without bound, so the library does the message codec and this does the
// bytes. Nothing here throws on a peer's behaviour except a Failure of kind Network
// (control/core/Error.h) with a readable message.
#include <chrono>
#include <cstddef>
#include <optional>
#include <string>

#include "control/core/Error.h"

namespace vrcm {

using SteadyClock = std::chrono::steady_clock;
using Deadline = SteadyClock::time_point;
Deadline deadlineIn(double seconds);
double secondsUntil(Deadline d);  // negative once passed

enum class ReadStatus { Ok, Timeout, Closed };

// The host resolves to a loopback address (127.0.0.0/8): a server bound there is reachable
// from this machine only. Throws a Network Failure when the host does not resolve.
bool isLoopbackHost(const std::string& host);

class TcpConnection {
public:
    TcpConnection() = default;
    explicit TcpConnection(int fd, std::string peer);
    ~TcpConnection();
    TcpConnection(TcpConnection&& o) noexcept;
    TcpConnection& operator=(TcpConnection&& o) noexcept;
    TcpConnection(const TcpConnection&) = delete;
    TcpConnection& operator=(const TcpConnection&) = delete;

    // Connects to host:port (numeric IPv4 or a name resolving to IPv4) within timeoutS.
    static TcpConnection connect(const std::string& host, int port, double timeoutS);

    bool isOpen() const { return fd_ >= 0; }
    const std::string& peer() const { return peer_; }

    // Sends every byte before the deadline or throws a Network Failure (peer gone, timeout).
    void sendAll(const void* data, std::size_t n, Deadline deadline);
    // Reads exactly n bytes. Ok: all read. Timeout: deadline passed (got says how many came).
    // Closed: the peer closed the stream (got says how many came before).
    ReadStatus readExact(void* buf, std::size_t n, Deadline deadline, std::size_t& got);
    // True when at least one byte (or EOF) can be read before timeoutS.
    bool waitReadable(double timeoutS);
    // True when the peer has closed its end (or the connection is gone), seen at once without
    // reading: what it sent before may still wait to be read.
    bool peerHungUp() const;
    // Caps the kernel's send buffer (a server that must notice a peer that does not read
    // soon, and keep what it queues for it short).
    void setSendBufferBytes(int bytes);
    // Wakes any thread blocked on this connection (it sees Closed) without freeing the fd.
    void shutdown();
    void close();

private:
    int fd_ = -1;
    std::string peer_;
};

class TcpListener {
public:
    TcpListener() = default;
    ~TcpListener();
    TcpListener(TcpListener&& o) noexcept;
    TcpListener& operator=(TcpListener&& o) noexcept;
    TcpListener(const TcpListener&) = delete;
    TcpListener& operator=(const TcpListener&) = delete;

    // Binds host:port (port 0: the system picks a free one) and listens.
    static TcpListener bind(const std::string& host, int port);
    bool isOpen() const { return fd_ >= 0; }
    int port() const { return port_; }
    const std::string& host() const { return host_; }
    // Waits at most timeoutS for a client.
    std::optional<TcpConnection> accept(double timeoutS);
    void close();

private:
    int fd_ = -1;
    int port_ = 0;
    std::string host_;
};

}  // namespace vrcm
