#pragma once
// A BRP navigation peer, written from the protocol page (NA-MIC "ProstateBRP OpenIGTLink
// Communication June 2013", Quality Assurance Protocol, and the ProstateBRP QA programs): what
// the tests of vrcm's endpoints (`vrcm serve-brp`: tests/devices/brp/BrpQaTest.cpp; the
// planner's --serve-brp: tests/app/planner/logic/test_planner_brp.cpp) send and check. Under
// the sanitizers the ACK bound is 1 s (slower code, not a slower protocol).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include "devices/files/Scenario.h"
#include "devices/igtl/IgtlSocket.h"
#include "devices/igtl/IgtlWire.h"
#include "devices/slicer/SlicerLink.h"

namespace vrcm::brptest {

#if defined(__SANITIZE_ADDRESS__)
constexpr double kAckLimitS = 1.0;
#else
constexpr double kAckLimitS = 0.100;  // the QA protocol's bound
#endif
constexpr double kStatusLimitS = 10.0;

// The navigation side: sends, and reads with the QA program's checks and deadlines.
struct Navigation {
    TcpConnection conn;
    std::vector<double> ackLatenciesS;

    explicit Navigation(int port) : conn(TcpConnection::connect("127.0.0.1", port, 2.0)) {}

    void send(const IgtlMessage& m) { sendIgtl(conn, m, 1.0); }

    // The next message within timeoutS (fails the test when none comes).
    IgtlMessage next(double timeoutS) {
        IgtlMessage m;
        const IgtlRead r = readIgtl(conn, timeoutS, 2.0, 1u << 20, m);
        EXPECT_EQ(r, IgtlRead::Message) << "no message within " << timeoutS << " s";
        return m;
    }
    // A command: its STRING ACK within the ACK limit, then CURRENT_STATUS naming the phase.
    void command(const std::string& id, const std::string& phase) {
        const auto t0 = std::chrono::steady_clock::now();
        send(makeString("CMD_" + id, phase));
        const IgtlMessage ack = next(kStatusLimitS);
        const double dt =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        ackLatenciesS.push_back(dt);
        EXPECT_EQ(ack.type, "STRING");
        EXPECT_EQ(ack.deviceName, "ACK_" + id);
        if (ack.type == "STRING") {
            EXPECT_EQ(stringOf(ack), phase);
        }
        EXPECT_LE(dt, kAckLimitS) << "ACK_" << id << " took " << dt * 1000 << " ms";
        expectStatus(next(kStatusLimitS), "CURRENT_STATUS", 1, phase);
    }
    // A transform: its TRANSFORM ACK (the same matrix) within the ACK limit.
    void transform(const std::string& name, const Pose& p) {
        const IgtlMessage m = makeTransform(name, p);
        const auto t0 = std::chrono::steady_clock::now();
        send(m);
        const IgtlMessage ack = next(kStatusLimitS);
        const double dt =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        ackLatenciesS.push_back(dt);
        EXPECT_EQ(ack.type, "TRANSFORM");
        EXPECT_EQ(ack.deviceName, "ACK_" + name.substr(4));
        EXPECT_EQ(ack.content, m.content) << "matrix1 != matrix2";
        EXPECT_LE(dt, kAckLimitS);
    }
    IgtlStatus expectStatus(const IgtlMessage& m, const std::string& device, int code,
                            const std::string& errorName = "*") {
        EXPECT_EQ(m.type, "STATUS") << m.deviceName;
        EXPECT_EQ(m.deviceName, device);
        if (m.type != "STATUS") return {};
        const IgtlStatus s = statusOf(m);
        EXPECT_EQ(s.code, code) << device << ": " << s.errorName << " " << s.text;
        if (errorName != "*") {
            EXPECT_EQ(s.errorName, errorName);
        }
        return s;
    }
    double maxAckS() const {
        double m = 0;
        for (double x : ackLatenciesS) m = std::max(m, x);
        return m;
    }
};

// trackerToImage: the registration the navigation sends (any rigid transform).
inline Pose registration() {
    return makePose(Matrix3d(Eigen::AngleAxisd(0.4, Vector3d(0.3, -1, 0.2).normalized())),
                    Vector3d(-30, 120, 45));
}

// The scenario's plan as the navigation sends it: target pose in image coordinates, z along the
// path.
inline Pose targetInImage(const Scenario& s) {
    const Plan plan{s.plan.entryMm, s.plan.targetMm};
    return registration() * SlicerLink::needleFrame(plan.targetMm, plan.direction());
}

// CALIBRATION + CLB, TARGETING + TGT (accepted, echoed as REACHABLE_TARGET), as the QA
// sequence does.
inline void registerAndTarget(Navigation& nav, const Scenario& s) {
    nav.command("0003", "CALIBRATION");
    nav.transform("CLB_0004", registration());
    nav.expectStatus(nav.next(kStatusLimitS), "CALIBRATION", 1);
    nav.command("0005", "TARGETING");
    nav.expectStatus(nav.next(kStatusLimitS), "TARGETING", 1);
    nav.transform("TGT_0006", targetInImage(s));
    nav.expectStatus(nav.next(kStatusLimitS), "TARGET", 1);
    const IgtlMessage reach = nav.next(kStatusLimitS);
    EXPECT_EQ(reach.type, "TRANSFORM");
    EXPECT_EQ(reach.deviceName, "REACHABLE_TARGET");
    EXPECT_EQ(reach.content, makeTransform("x", targetInImage(s)).content);
}

// START_UP (its STATUS within startUpLimitS: it may calibrate or connect), PLANNING, then
// registerAndTarget().
inline void upToTarget(Navigation& nav, const Scenario& s, double startUpLimitS = kStatusLimitS) {
    nav.command("0001", "START_UP");
    nav.expectStatus(nav.next(startUpLimitS), "START_UP", 1);
    nav.command("0002", "PLANNING");
    registerAndTarget(nav, s);
}

}  // namespace vrcm::brptest
