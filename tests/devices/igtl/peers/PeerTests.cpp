// Our OpenIGTLink code against real peers nobody here wrote: the upstream example programs
// shipped by Debian's openigtlink-examples (built into the build tree by the
// igtl.build_examples fixture; $VRCM_IGTL_EXAMPLES points there).
//
// Safety: the example servers listen on every address. Before any test runs, main() moves this
// process into a new, private network namespace (unshare(CLONE_NEWNET), as `unshare --net`
// does; with a user namespace when not root), brings its loopback interface up and checks that
// loopback is the only interface; the examples it starts inherit that namespace. If no private
// namespace can be made, the tests are skipped, never run on the host's network. Every example
// runs under `timeout` and is ended by its own process id.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <ifaddrs.h>
#include <net/if.h>
#include <sched.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "devices/igtl/IgtlSocket.h"
#include "devices/igtl/IgtlTracker.h"
#include "devices/slicer/SlicerLink.h"

using namespace vrcm;

namespace {

std::string g_netnsProblem;  // non-empty: no private namespace, tests are skipped

bool writeFile(const char* path, const std::string& text) {
    const int fd = ::open(path, O_WRONLY);
    if (fd < 0) return false;
    const bool ok = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
    ::close(fd);
    return ok;
}

std::string enterPrivateNetworkNamespace() {
    if (::unshare(CLONE_NEWNET) != 0) {
        const int first = errno;
        // Not root: a user namespace in which we are root may create the network namespace.
        const uid_t uid = ::getuid();
        const gid_t gid = ::getgid();
        if (::unshare(CLONE_NEWUSER | CLONE_NEWNET) != 0) {
            return std::string("unshare(CLONE_NEWNET) failed: ") + std::strerror(first) +
                   "; with a user namespace: " + std::strerror(errno);
        }
        writeFile("/proc/self/setgroups", "deny");
        if (!writeFile("/proc/self/uid_map", "0 " + std::to_string(uid) + " 1") ||
            !writeFile("/proc/self/gid_map", "0 " + std::to_string(gid) + " 1")) {
            return "cannot map the user namespace's ids";
        }
    }
    // Bring loopback up (a new namespace starts with it down), as `ip link set lo up` does.
    const int s = ::socket(AF_INET, SOCK_DGRAM, 0);
    if (s < 0) return std::string("socket: ") + std::strerror(errno);
    ifreq ifr{};
    std::strncpy(ifr.ifr_name, "lo", IFNAMSIZ - 1);
    if (::ioctl(s, SIOCGIFFLAGS, &ifr) != 0) {
        ::close(s);
        return std::string("SIOCGIFFLAGS lo: ") + std::strerror(errno);
    }
    ifr.ifr_flags |= IFF_UP;
    const int rc = ::ioctl(s, SIOCSIFFLAGS, &ifr);
    const int e = errno;
    ::close(s);
    if (rc != 0) return std::string("cannot bring lo up: ") + std::strerror(e);
    // The only interface must be loopback.
    ifaddrs* list = nullptr;
    if (::getifaddrs(&list) != 0) return "getifaddrs failed";
    std::set<std::string> names;
    for (ifaddrs* a = list; a; a = a->ifa_next) names.insert(a->ifa_name);
    ::freeifaddrs(list);
    for (const std::string& n : names) {
        if (n != "lo") return "interface '" + n + "' is visible: not a private namespace";
    }
    return "";
}

std::string examplesDir() {
    const char* d = std::getenv("VRCM_IGTL_EXAMPLES");
    return d ? d : VRCM_BINARY_DIR "/igtl-examples";
}

// A started example program: `timeout LIMIT stdbuf -oL -eL PROGRAM ARGS...`, output to a file.
class Example {
public:
    Example(const std::string& program, const std::vector<std::string>& args, int limitS,
            const std::string& outputFile)
        : output_(outputFile) {
        std::vector<std::string> argv = {"timeout", std::to_string(limitS), "stdbuf", "-oL",
                                         "-eL", program};
        argv.insert(argv.end(), args.begin(), args.end());
        pid_ = ::fork();
        if (pid_ == 0) {
            const int fd = ::open(outputFile.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
            ::dup2(fd, 1);
            ::dup2(fd, 2);
            std::vector<char*> cargv;
            for (auto& a : argv) cargv.push_back(a.data());
            cargv.push_back(nullptr);
            ::execvp("timeout", cargv.data());
            ::_exit(127);
        }
    }
    ~Example() { stop(); }
    // Waits for the program to end by itself (bounded by its timeout); its exit status.
    int wait() {
        if (pid_ <= 0) return -1;
        int st = 0;
        ::waitpid(pid_, &st, 0);
        pid_ = -1;
        return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    }
    void stop() {
        if (pid_ <= 0) return;
        ::kill(pid_, SIGTERM);  // `timeout` passes it on to the example
        int st = 0;
        ::waitpid(pid_, &st, 0);
        pid_ = -1;
    }
    std::string output() const {
        std::ifstream f(output_);
        std::stringstream ss;
        ss << f.rdbuf();
        return ss.str();
    }

private:
    pid_t pid_ = -1;
    std::string output_;
};

int freeLoopbackPort() {
    TcpListener l = TcpListener::bind("127.0.0.1", 0);
    return l.port();
}

std::string tempFile(const std::string& name) {
    return std::string(VRCM_BINARY_DIR) + "/igtl-peer-" + name + "-" + std::to_string(::getpid()) +
           ".txt";
}

// igtl::PrintMatrix blocks: "=============", four rows "a, b, c, d", "=============".
std::vector<Eigen::Matrix4d> printedMatrices(const std::string& text) {
    std::vector<Eigen::Matrix4d> out;
    std::istringstream in(text);
    std::string line;
    std::vector<std::vector<double>> rows;
    while (std::getline(in, line)) {
        if (line.rfind("=====", 0) == 0) {
            if (rows.size() == 4) {
                Eigen::Matrix4d m;
                for (int r = 0; r < 4; ++r)
                    for (int c = 0; c < 4; ++c) m(r, c) = rows[r][c];
                out.push_back(m);
            }
            rows.clear();
            continue;
        }
        std::vector<double> v;
        std::string cell;
        std::istringstream ls(line);
        while (std::getline(ls, cell, ',')) v.push_back(std::strtod(cell.c_str(), nullptr));
        if (v.size() == 4) rows.push_back(v);
    }
    return out;
}

// Connects a tracker client, retrying while the example server is still starting.
bool connectWithRetry(IgtlTrackerClient& t, double forS) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(forS);
    while (std::chrono::steady_clock::now() < until) {
        if (t.request(DeviceRequest::Connect).ok()) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
}

}  // namespace

#define REQUIRE_NETNS()                                                             \
    do {                                                                            \
        if (!g_netnsProblem.empty()) GTEST_SKIP() << "no private network namespace: " \
                                                  << g_netnsProblem;               \
    } while (0)

// The example TrackerServer streams TRANSFORM "Tracker" (100 per connection, no timestamps)
// and prints each matrix it sends; our client must receive exactly those poses, in order.
TEST(IgtlPeers, TrackerServerStream) {
    REQUIRE_NETNS();
    const int port = freeLoopbackPort();
    Example server(examplesDir() + "/Tracker/TrackerServer", {std::to_string(port), "50"}, 30,
                   tempFile("trackerserver"));
    IgtlTrackerConfig cfg;
    cfg.port = port;
    cfg.toolName = "Tracker";
    IgtlTrackerClient tracker(cfg);
    ASSERT_TRUE(connectWithRetry(tracker, 5.0)) << tracker.lastProblem().message();
    std::vector<TrackerSample> got;
    int stale = 0;
    while (got.size() < 40) {
        const auto s = tracker.nextSample(5.0);
        ASSERT_TRUE(s) << "no sample; " << tracker.lastProblem().message();
        // A stream held up by a loaded machine is reported as out of view (never as a stale
        // pose); such reports carry no pose and are not among the server's messages.
        if (s->status == ToolStatus::OutOfView) {
            ASSERT_LT(++stale, 100) << "the stream kept stalling; " << tracker.lastProblem().message();
            continue;
        }
        ASSERT_EQ(s->status, ToolStatus::Ok) << tracker.lastProblem().message();
        got.push_back(*s);
    }
    // 50 fps nominal: the measured rate is in a broad band around it (never asserted on
    // timing precisely; this only shows the rate estimate is a rate).
    EXPECT_GT(tracker.measuredRateHz(), 5.0);
    (void)tracker.request(DeviceRequest::Disconnect);
    server.stop();
    const std::vector<Eigen::Matrix4d> sent = printedMatrices(server.output());
    ASSERT_GE(sent.size(), got.size());
    for (std::size_t i = 0; i < got.size(); ++i) {
        const Eigen::Matrix4d& m = sent[i];
        const Pose& p = got[i].sensorToTracker;
        // The server prints 6 significant digits: |error| <= 5e-6 relative, plus float32.
        for (int r = 0; r < 3; ++r) {
            EXPECT_NEAR(p.translation()(r), m(r, 3), 1e-5 * std::max(1.0, std::abs(m(r, 3))))
                << "sample " << i;
            for (int c = 0; c < 3; ++c)
                EXPECT_NEAR(p.linear()(r, c), m(r, c), 2e-6) << "sample " << i;
        }
        // No timestamp in the messages: the reception time (wall clock) is used, increasing.
        if (i > 0) {
            EXPECT_GE(got[i].acquiredAtS, got[i - 1].acquiredAtS);
        }
    }
}

// The example TrackingDataServer streams TDATA only after STT_TDATA; three channels whose
// positions are 50 (cos phi, sin phi, cos phi).
TEST(IgtlPeers, TrackingDataServerStream) {
    REQUIRE_NETNS();
    const int port = freeLoopbackPort();
    Example server(examplesDir() + "/TrackingData/TrackingDataServer", {std::to_string(port)}, 30,
                   tempFile("trackingdataserver"));
    IgtlTrackerConfig cfg;
    cfg.port = port;
    cfg.toolName = "Channel 1";
    cfg.startTdataStream = true;
    cfg.tdataResolutionMs = 20;
    IgtlTrackerClient tracker(cfg);
    ASSERT_TRUE(connectWithRetry(tracker, 5.0)) << tracker.lastProblem().message();
    int stale = 0;
    for (int i = 0; i < 20; ++i) {
        const auto s = tracker.nextSample(5.0);
        ASSERT_TRUE(s) << tracker.lastProblem().message();
        if (s->status == ToolStatus::OutOfView) {  // stalled by machine load, as above
            ASSERT_LT(++stale, 100) << "the stream kept stalling; " << tracker.lastProblem().message();
            --i;
            continue;
        }
        ASSERT_EQ(s->status, ToolStatus::Ok) << tracker.lastProblem().message();
        const Vector3d t = s->sensorToTracker.translation();
        EXPECT_NEAR(t.x(), t.z(), 1e-5);
        EXPECT_NEAR(std::hypot(t.x(), t.y()), 50.0, 1e-4);
    }
    (void)tracker.request(DeviceRequest::Disconnect);
    server.stop();
    EXPECT_NE(server.output().find("Received a STT_TDATA message."), std::string::npos)
        << server.output();
}

// The example ReceiveClient connects to our Slicer link and prints what it decodes (only what
// passes its CRC check): the needle TRANSFORM, both POINTs, the STRING and the STATUS.
TEST(IgtlPeers, ReceiveClientReadsSlicerLink) {
    REQUIRE_NETNS();
    SlicerLinkConfig cfg;
    cfg.port = 0;
    cfg.headerVersion =
        1;  // the example reads header version 1 only: an old peer (--slicer-link P/v1)
    SlicerLink link(cfg);
    link.start();
    link.publishPlan(Vector3d(10.5, -20.25, 30), Vector3d(40, 50.5, -60.75));
    link.publishStatus("aligning", "step 3, angle error 4.5 deg");
    const Pose needle =
        makePose(rotationFromAxisAngleDeg(Vector3d::UnitZ(), 90.0), Vector3d(1.5, 2.5, 3.5));
    link.publishNeedle(needle, ToolStatus::Ok, 12.25);
    Example client(examplesDir() + "/Receiver/ReceiveClient",
                   {"127.0.0.1", std::to_string(link.port())}, 20, tempFile("receiveclient"));
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (link.messagesSent() < 5 && std::chrono::steady_clock::now() < until) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ASSERT_GE(link.messagesSent(), 5u);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    link.stop();  // the client sees the connection close and exits 0
    EXPECT_EQ(client.wait(), 0);
    const std::string out = client.output();
    EXPECT_NE(out.find("Receiving TRANSFORM data type."), std::string::npos) << out;
    EXPECT_NE(out.find("Time stamp: 12.250000000"), std::string::npos) << out;
    const std::vector<Eigen::Matrix4d> m = printedMatrices(out);
    ASSERT_EQ(m.size(), 1u) << out;
    EXPECT_NEAR(m[0](0, 3), 1.5, 1e-6);
    EXPECT_NEAR(m[0](1, 3), 2.5, 1e-6);
    EXPECT_NEAR(m[0](2, 3), 3.5, 1e-6);
    EXPECT_NEAR(m[0](1, 0), 1.0, 1e-6);   // Rz(90): x axis -> y
    EXPECT_NEAR(m[0](0, 1), -1.0, 1e-6);
    EXPECT_NE(out.find(" Name      : Entry"), std::string::npos) << out;
    EXPECT_NE(out.find(" Position  : ( 10.500000, -20.250000, 30.000000 )"), std::string::npos)
        << out;
    EXPECT_NE(out.find(" RGBA      : ( 0, 255, 0, 255 )"), std::string::npos) << out;
    EXPECT_NE(out.find(" Name      : Target"), std::string::npos) << out;
    EXPECT_NE(out.find(" Position  : ( 40.000000, 50.500000, -60.750000 )"), std::string::npos)
        << out;
    EXPECT_NE(out.find("String: aligning: step 3, angle error 4.5 deg"), std::string::npos) << out;
    EXPECT_NE(out.find(" Error Name: aligning"), std::string::npos) << out;
    EXPECT_NE(out.find(" Status    : step 3, angle error 4.5 deg"), std::string::npos) << out;
}

int main(int argc, char** argv) {
    // Before gtest starts threads: unshare with a user namespace needs a single thread.
    g_netnsProblem = enterPrivateNetworkNamespace();
    if (!g_netnsProblem.empty()) std::fprintf(stderr, "peer tests: %s\n", g_netnsProblem.c_str());
    ::testing::InitGoogleTest(&argc, argv);
    return RUN_ALL_TESTS();
}
