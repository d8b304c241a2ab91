#pragma once
// The session's history of runs, as the Results panel shows it and as it is exported. A record
// is the run's own RunResult (control/workflow/RunTypes.h, the contract's metrics) plus what
// the station adds: the run's number in the session, the local time it ended, the calibration
// the controller used ("calibrated" or "ideal") and the plan it ran. Exports:
//   CSV   one row per run (columns named in the header line; true errors empty without truth);
//   JSON  {"runs": [...]}, each run in the shape `vrcm run --json` prints (../shared/
//         contract.md) plus heuristic, calibration, time, message and plan; "initial" and
//         "final" only when the run had a ground truth.
// Plain C++.
#include <string>
#include <vector>

#include "control/core/Error.h"
#include "control/workflow/RunTypes.h"

namespace vrcm {

struct RunRecord {
    int number = 0;            // 1, 2, ... within the session
    RunResult result;
    std::string when;          // local time the run ended, "14:03:27"
    std::string calibration;   // "calibrated" or "ideal"
    Plan plan;
    std::string sessionLog;  // the run's session log (docs/session-log.md), "" when none
};

// The present local time as "HH:MM:SS".
std::string localTimeOfDay();

class ResultsLogic {
public:
    void add(RunRecord record);
    // Forgets the history, keeping it for restoreCleared() until the next clear(); returns how
    // many runs it removed.
    std::size_t clear();
    // Brings the runs of the last clear() back, before any run added since (numbers are the
    // session's, so the order stays by number); returns how many.
    std::size_t restoreCleared();
    bool canRestore() const { return !cleared_.empty(); }
    const std::vector<RunRecord>& records() const { return records_; }
    bool empty() const { return records_.empty(); }

    static std::string toCsv(const std::vector<RunRecord>& records);
    static std::string toJson(const std::vector<RunRecord>& records);
    // Writes the history (an Io error naming the path, and no file, on failure).
    Status writeCsv(const std::string& path) const;
    Status writeJson(const std::string& path) const;

private:
    std::vector<RunRecord> records_;
    std::vector<RunRecord> cleared_;
};

}  // namespace vrcm
