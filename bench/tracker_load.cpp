// tracker_load: a bounded load test of the OpenIGTLink tracker server on 127.0.0.1 (issue 11,
// "Load"). A simulated tracker streams at --rate Hz in real time to --clients reading clients
// while --stuck clients connect and never read; after --seconds it prints, per reading client,
// the samples received, lost (its own oldest, dropped by its queue) and the longest wall-clock
// gap, and one summary line: the load held. Exit code 0 when every reading client received its
// samples in order without a duplicate, 1 otherwise, 2 for bad arguments. Speed is printed,
// never judged: the CTest entry (igtl.tracker_load_correct) runs a small load for correctness.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "control/core/Text.h"
#include "devices/files/ScenarioFile.h"
#include "devices/igtl/IgtlWire.h"
#include "devices/igtl/server/IgtlPacer.h"
#include "devices/igtl/server/IgtlTrackerServer.h"
#include "devices/sim/SimulatedWorld.h"

using namespace vrcm;

namespace {

struct Reader {
    long long received = 0, lost = 0, outOfOrder = 0;
    double maxGapS = 0.0;
};

int usage() {
    std::fprintf(stderr, "usage: tracker_load [--clients N] [--stuck K] [--rate HZ] [--seconds S]\n");
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    int clients = 8, stuck = 2;
    double rate = 1000.0, seconds = 10.0;
    for (int i = 1; i < argc; ++i) {
        const std::string f = argv[i];
        if (i + 1 >= argc) return usage();
        double v = 0;
        if (!parseNumber(argv[++i], v)) return usage();
        if (f == "--clients") clients = static_cast<int>(v);
        else if (f == "--stuck") stuck = static_cast<int>(v);
        else if (f == "--rate") rate = v;
        else if (f == "--seconds") seconds = v;
        else return usage();
    }
    if (clients < 1 || clients > 200 || stuck < 0 || stuck > 200 || !(seconds > 0 && seconds <= 600)) return usage();

    Scenario sc = loadScenario("default");
    sc.tracker.preset = "ideal";
    sc.tracker.positionRmsMm = 0.0;
    sc.tracker.orientationRmsDeg = 0.0;
    sc.tracker.rateHz = rate;
    try {
        checkScenarioRanges(sc).orThrow();
    } catch (const Failure& f) {
        std::fprintf(stderr, "tracker_load: %s\n", f.what());
        return 2;
    }
    SimulatedWorld world(sc, 1);
    world.connectAndEnable();
    std::mutex worldMu;
    DevicePacer pacer(1.0);
    IgtlTrackerServerConfig cfg;
    cfg.port = 0;
    cfg.maxClients = static_cast<std::size_t>(clients + stuck);
    cfg.stallTimeoutS = 2 * seconds + 10;  // the stuck clients stay for the whole test
    cfg.idleEvictS = 1e6;
    IgtlTrackerServer server(world.tracker(), cfg, &worldMu, &pacer);
    server.start();

    std::vector<TcpConnection> stuckConns;
    for (int i = 0; i < stuck; ++i) stuckConns.push_back(TcpConnection::connect("127.0.0.1", server.port(), 2.0));
    std::vector<Reader> readers(static_cast<std::size_t>(clients));
    std::atomic<bool> quit{false};
    std::vector<std::thread> threads;
    for (int i = 0; i < clients; ++i) {
        threads.emplace_back([&, i] {
            Reader& r = readers[static_cast<std::size_t>(i)];
            TcpConnection c = TcpConnection::connect("127.0.0.1", server.port(), 2.0);
            long long lastIndex = -1;
            auto lastAt = std::chrono::steady_clock::now();
            while (!quit.load()) {
                IgtlMessage m;
                try {
                    if (readIgtl(c, 0.1, 5.0, 1u << 20, m) != IgtlRead::Message) continue;
                } catch (const Failure&) {
                    return;
                }
                const auto now = std::chrono::steady_clock::now();
                if (r.received > 0) r.maxGapS = std::max(r.maxGapS, std::chrono::duration<double>(now - lastAt).count());
                lastAt = now;
                double t = m.timestampS();
                if (const auto it = m.metadata.find(kMetaVrcmTime); it != m.metadata.end()) parseNumber(it->second, t);
                const long long k = std::llround(t * rate);
                if (lastIndex >= 0 && k <= lastIndex) ++r.outOfOrder;
                if (lastIndex >= 0 && k > lastIndex + 1) r.lost += k - lastIndex - 1;
                lastIndex = std::max(lastIndex, k);
                ++r.received;
            }
        });
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    quit = true;
    for (auto& t : threads) t.join();
    const std::vector<IgtlTrackerClientStats> stats = server.clientStats();
    server.stop();

    long long minReceived = -1, lost = 0, bad = 0;
    double maxGap = 0;
    for (std::size_t i = 0; i < readers.size(); ++i) {
        const Reader& r = readers[i];
        std::printf("client %2zu: %lld samples, %lld lost, %lld out of order, longest gap %.1f ms\n", i + 1, r.received,
                    r.lost, r.outOfOrder, r.maxGapS * 1e3);
        minReceived = minReceived < 0 ? r.received : std::min(minReceived, r.received);
        lost += r.lost;
        bad += r.outOfOrder + (r.received == 0 ? 1 : 0);
        maxGap = std::max(maxGap, r.maxGapS);
    }
    std::uint64_t stuckDropped = 0;
    for (const auto& s : stats) stuckDropped += s.dropped;
    std::printf("held: %d reading clients at %s Hz for %s s beside %d clients that never read: "
                "at least %lld samples each (%s expected), %lld lost in all, longest gap %.1f ms; "
                "%llu messages dropped from the queues of clients that fell behind\n",
                clients, shortest(rate).c_str(), shortest(seconds).c_str(), stuck, minReceived,
                shortest(std::floor(rate * seconds)).c_str(), lost, maxGap * 1e3,
                static_cast<unsigned long long>(stuckDropped));
    return bad == 0 ? 0 : 1;
}
