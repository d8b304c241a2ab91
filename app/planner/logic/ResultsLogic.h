#pragma once
// The session's history of runs, as the Results panel shows it and as it is exported. A record
// is the run's own RunResult (control/workflow/RunTypes.h, the contract's metrics) plus what
// the station adds: the run's number in the session, the local time it ended, the calibration
// the controller used ("calibrated" or "ideal"), the plan it ran and the seed its simulated
// world restarted with. Exports:
//   CSV   one row per run (columns named in the header line; true errors empty without truth,
//         the seed empty when the run's world did not restart with one);
//   JSON  {"runs": [...]}, each run in the shape `vrcm run --json` prints (../shared/
//         contract.md) plus heuristic, calibration, time, message, plan and seed (null when
//         none); "initial" and "final" only when the run had a ground truth.
// Numbers are written to 9 significant digits (sub-micrometre for any plan in a tracker's
// volume), so a figure reads 0.118034, not its binary neighbour 0.11803399999999999.
// Plain C++.
#include <optional>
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
    // The seed the simulated world restarted with for this run (Devices: "restart each run",
    // where the devices offer a simulator); none when the world went on or is not simulated.
    std::optional<unsigned long long> seed;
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
