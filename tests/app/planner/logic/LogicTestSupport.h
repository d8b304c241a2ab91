#pragma once
// Shared by the planner logic's headless tests: an event loop turned until a condition holds
// (a safety net against hangs, never a timing assertion), the log collected, the scenarios.
#include <QCoreApplication>
#include <QElapsedTimer>
#include <QThread>
#include <functional>
#include <string>
#include <vector>

#include "app/planner/logic/PlannerLogic.h"

namespace vrcm::testing {

constexpr int kTimeoutMs = 120000;

inline bool waitFor(const std::function<bool()>& done, int timeoutMs = kTimeoutMs) {
    QElapsedTimer t;
    t.start();
    while (!done()) {
        if (t.elapsed() > timeoutMs) return false;
        QCoreApplication::processEvents(QEventLoop::AllEvents, 20);
        QThread::msleep(1);
    }
    return true;
}

// Turns the event loop for a while (lets queued work run) without waiting for anything.
inline void spin(int ms = 50) {
    QElapsedTimer t;
    t.start();
    while (t.elapsed() < ms) QCoreApplication::processEvents(QEventLoop::AllEvents, 10);
}

struct LogLines {
    std::vector<std::pair<LogLevel, std::string>> lines;
    explicit LogLines(PlannerLogic& logic) {
        QObject::connect(&logic, &PlannerLogic::logged,
                         [this](LogLevel l, const QString& s) { lines.emplace_back(l, s.toStdString()); });
    }
    bool contains(const std::string& text) const {
        for (const auto& l : lines)
            if (l.second.find(text) != std::string::npos) return true;
        return false;
    }
};

}  // namespace vrcm::testing
