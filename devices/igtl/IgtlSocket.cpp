#include "devices/igtl/IgtlSocket.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>

namespace vrcm {

namespace {

std::string errnoText(int e) { return std::strerror(e); }

int pollMs(double seconds) {
    if (!(seconds > 0.0)) return 0;
    const double ms = std::ceil(seconds * 1000.0);
    return ms > 2.0e9 ? 2000000000 : static_cast<int>(ms);
}

// Polls one fd for `events`, restarting on EINTR, until the deadline. Returns revents (0 on
// timeout).
short pollUntil(int fd, short events, Deadline deadline) {
    for (;;) {
        pollfd p{fd, events, 0};
        const int r = ::poll(&p, 1, pollMs(secondsUntil(deadline)));
        if (r > 0) return p.revents;
        if (r == 0) return 0;
        if (errno != EINTR) return POLLERR;
    }
}

sockaddr_in resolveIpv4(const std::string& host, int port) {
    if (port < 0 || port > 65535) throw Failure(ErrorKind::Network, "port " + std::to_string(port) + " is out of range");
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<uint16_t>(port));
    if (::inet_pton(AF_INET, host.c_str(), &addr.sin_addr) == 1) return addr;
    addrinfo hints{};
    hints.ai_family = AF_INET;
    hints.ai_socktype = SOCK_STREAM;
    addrinfo* res = nullptr;
    const int rc = ::getaddrinfo(host.c_str(), nullptr, &hints, &res);
    if (rc != 0 || res == nullptr) {
        throw Failure(ErrorKind::Network, "cannot resolve host '" + host + "': " + ::gai_strerror(rc));
    }
    addr.sin_addr = reinterpret_cast<sockaddr_in*>(res->ai_addr)->sin_addr;
    ::freeaddrinfo(res);
    return addr;
}

std::string endpointText(const sockaddr_in& a) {
    char buf[INET_ADDRSTRLEN] = {0};
    ::inet_ntop(AF_INET, &a.sin_addr, buf, sizeof buf);
    return std::string(buf) + ":" + std::to_string(ntohs(a.sin_port));
}

void setNonBlocking(int fd) {
    const int flags = ::fcntl(fd, F_GETFL, 0);
    ::fcntl(fd, F_SETFL, flags | O_NONBLOCK);
}

}  // namespace

Deadline deadlineIn(double seconds) {
    if (!(seconds > 0.0)) return SteadyClock::now();
    const double capped = seconds > 1.0e6 ? 1.0e6 : seconds;
    return SteadyClock::now() +
           std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(capped));
}

double secondsUntil(Deadline d) {
    return std::chrono::duration<double>(d - SteadyClock::now()).count();
}

bool isLoopbackHost(const std::string& host) {
    const sockaddr_in a = resolveIpv4(host, 0);
    return (ntohl(a.sin_addr.s_addr) >> 24) == 127;
}

// ---- TcpConnection ------------------------------------------------------------------------

TcpConnection::TcpConnection(int fd, std::string peer) : fd_(fd), peer_(std::move(peer)) {
    if (fd_ >= 0) {
        setNonBlocking(fd_);
        int one = 1;
        ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    }
}

TcpConnection::~TcpConnection() { close(); }

TcpConnection::TcpConnection(TcpConnection&& o) noexcept : fd_(o.fd_), peer_(std::move(o.peer_)) {
    o.fd_ = -1;
}

TcpConnection& TcpConnection::operator=(TcpConnection&& o) noexcept {
    if (this != &o) {
        close();
        fd_ = o.fd_;
        peer_ = std::move(o.peer_);
        o.fd_ = -1;
    }
    return *this;
}

TcpConnection TcpConnection::connect(const std::string& host, int port, double timeoutS) {
    const std::string where = host + ":" + std::to_string(port);
    sockaddr_in addr{};
    try {
        addr = resolveIpv4(host, port);
    } catch (const Failure& e) {
        throw Failure(ErrorKind::Network, "cannot connect to " + where + ": " + e.what());
    }
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) throw Failure(ErrorKind::Network, "cannot create a socket: " + errnoText(errno));
    setNonBlocking(fd);
    const Deadline deadline = deadlineIn(timeoutS);
    int rc = ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
    if (rc != 0 && errno != EINPROGRESS) {
        const int e = errno;
        ::close(fd);
        throw Failure(ErrorKind::Network, "cannot connect to " + where + ": " + errnoText(e));
    }
    if (rc != 0) {
        const short ev = pollUntil(fd, POLLOUT, deadline);
        if (ev == 0) {
            ::close(fd);
            throw Failure(ErrorKind::Network, "cannot connect to " + where + ": no answer within " +
                           std::to_string(timeoutS) + " s");
        }
        int err = 0;
        socklen_t len = sizeof err;
        ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
        if (err != 0) {
            ::close(fd);
            throw Failure(ErrorKind::Network, "cannot connect to " + where + ": " + errnoText(err));
        }
    }
    return TcpConnection(fd, endpointText(addr));
}

void TcpConnection::sendAll(const void* data, std::size_t n, Deadline deadline) {
    if (fd_ < 0) throw Failure(ErrorKind::Network, "send on a closed connection");
    const auto* p = static_cast<const unsigned char*>(data);
    std::size_t sent = 0;
    while (sent < n) {
        const ssize_t r = ::send(fd_, p + sent, n - sent, MSG_NOSIGNAL);
        if (r > 0) {
            sent += static_cast<std::size_t>(r);
            continue;
        }
        if (r < 0 && errno == EINTR) continue;
        if (r < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
            const short ev = pollUntil(fd_, POLLOUT, deadline);
            if (ev == 0) throw Failure(ErrorKind::Network, "send to " + peer_ + " timed out (peer not reading)");
            if (ev & (POLLERR | POLLNVAL)) throw Failure(ErrorKind::Network, "send to " + peer_ + " failed");
            continue;
        }
        throw Failure(ErrorKind::Network, "send to " + peer_ + " failed: " + errnoText(errno));
    }
}

ReadStatus TcpConnection::readExact(void* buf, std::size_t n, Deadline deadline,
                                    std::size_t& got) {
    got = 0;
    if (fd_ < 0) return ReadStatus::Closed;
    auto* p = static_cast<unsigned char*>(buf);
    while (got < n) {
        const ssize_t r = ::recv(fd_, p + got, n - got, 0);
        if (r > 0) {
            got += static_cast<std::size_t>(r);
            continue;
        }
        if (r == 0) return ReadStatus::Closed;
        if (errno == EINTR) continue;
        if (errno == EAGAIN || errno == EWOULDBLOCK) {
            const short ev = pollUntil(fd_, POLLIN, deadline);
            if (ev == 0) return ReadStatus::Timeout;
            if ((ev & (POLLERR | POLLNVAL)) && !(ev & POLLIN)) return ReadStatus::Closed;
            continue;
        }
        return ReadStatus::Closed;  // ECONNRESET and the like: the peer is gone
    }
    return ReadStatus::Ok;
}

bool TcpConnection::waitReadable(double timeoutS) {
    if (fd_ < 0) return true;  // a read will report Closed at once
    const short ev = pollUntil(fd_, POLLIN, deadlineIn(timeoutS));
    return ev != 0;
}

bool TcpConnection::peerHungUp() const {
    if (fd_ < 0) return true;
    pollfd p{fd_, static_cast<short>(POLLRDHUP), 0};
    const int r = ::poll(&p, 1, 0);
    return r > 0 && (p.revents & (POLLRDHUP | POLLHUP | POLLERR)) != 0;
}

void TcpConnection::setSendBufferBytes(int bytes) {
    if (fd_ >= 0) ::setsockopt(fd_, SOL_SOCKET, SO_SNDBUF, &bytes, sizeof bytes);
}

void TcpConnection::shutdown() {
    if (fd_ >= 0) ::shutdown(fd_, SHUT_RDWR);
}

void TcpConnection::close() {
    if (fd_ >= 0) {
        ::close(fd_);
        fd_ = -1;
    }
}

// ---- TcpListener --------------------------------------------------------------------------

TcpListener::~TcpListener() { close(); }

TcpListener::TcpListener(TcpListener&& o) noexcept
    : fd_(o.fd_), port_(o.port_), host_(std::move(o.host_)) {
    o.fd_ = -1;
}

TcpListener& TcpListener::operator=(TcpListener&& o) noexcept {
    if (this != &o) {
        close();
        fd_ = o.fd_;
        port_ = o.port_;
        host_ = std::move(o.host_);
        o.fd_ = -1;
    }
    return *this;
}

TcpListener TcpListener::bind(const std::string& host, int port) {
    const std::string where = host + ":" + std::to_string(port);
    sockaddr_in addr{};
    try {
        addr = resolveIpv4(host, port);
    } catch (const Failure& e) {
        throw Failure(ErrorKind::Network, "cannot listen on " + where + ": " + e.what());
    }
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) throw Failure(ErrorKind::Network, "cannot create a socket: " + errnoText(errno));
    int one = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
        const int e = errno;
        ::close(fd);
        throw Failure(ErrorKind::Network, "cannot listen on " + where + ": " + errnoText(e));
    }
    if (::listen(fd, 8) != 0) {
        const int e = errno;
        ::close(fd);
        throw Failure(ErrorKind::Network, "cannot listen on " + where + ": " + errnoText(e));
    }
    setNonBlocking(fd);
    sockaddr_in bound{};
    socklen_t len = sizeof bound;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &len);
    TcpListener l;
    l.fd_ = fd;
    l.port_ = ntohs(bound.sin_port);
    char buf[INET_ADDRSTRLEN] = {0};
    ::inet_ntop(AF_INET, &bound.sin_addr, buf, sizeof buf);
    l.host_ = buf;
    return l;
}

std::optional<TcpConnection> TcpListener::accept(double timeoutS) {
    if (fd_ < 0) return std::nullopt;
    const short ev = pollUntil(fd_, POLLIN, deadlineIn(timeoutS));
    if (ev == 0 || !(ev & POLLIN)) return std::nullopt;
    sockaddr_in peer{};
    socklen_t len = sizeof peer;
    const int fd = ::accept4(fd_, reinterpret_cast<sockaddr*>(&peer), &len, SOCK_CLOEXEC);
    if (fd < 0) return std::nullopt;
    return TcpConnection(fd, endpointText(peer));
}

void TcpListener::close() {
    if (fd_ >= 0) {
        ::close(fd_);
        fd_ = -1;
    }
}

}  // namespace vrcm
