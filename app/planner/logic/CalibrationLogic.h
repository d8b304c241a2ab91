#pragma once
// The Calibration module's logic: the three calibrations the method needs (pivot: the needle
// tip in the sensor frame; spin: the needle axis; stage: the Cartesian stage axes in tracker
// coordinates), each run on the worker against the connected devices
// (devices/session/CalibrationProcedures.h; the simulated person moves the tool where the
// devices offer one, the operator does with real devices), its result awaiting review (with
// the error against the ground truth where the devices offer one), accepted or discarded;
// calibration files (devices/files/CalibrationFile.h, with their provenance); and, where the
// devices offer a ground truth, the ideal (true) calibration instead. A run may start only
// when ready(). QtCore only.
#include <QObject>
#include <QString>
#include <optional>
#include <string>

#include "app/planner/logic/CalibrationStore.h"
#include "app/planner/logic/PlannerLog.h"
#include "control/core/Error.h"
#include "devices/session/Station.h"

namespace vrcm {

class RunController;
class DevicesLogic;

// In the order the method needs them (and the Calibration panel shows them).
enum class CalibrationKind { Pivot = 0, Spin = 1, Stage = 2 };
const char* toString(CalibrationKind kind);  // "pivot", "spin", "stage"

class CalibrationLogic : public QObject {
    Q_OBJECT
public:
    CalibrationLogic(RunController& jobs, DevicesLogic& devices, LogSink log, QObject* parent = nullptr);
    ~CalibrationLogic() override;

    // Starts a calibration on the worker; finished() reports it. Refused while a job is
    // under way (Refused), without devices, and for the spin calibration without a pivot
    // result (BadInput, with the message the panel shows).
    Status run(CalibrationKind kind);
    // The calibration under way, and its progress (tracker samples collected out of those
    // expected, 0..99).
    std::optional<CalibrationKind> running() const { return running_; }
    int progressPercent() const;

    // The result under review becomes the accepted one (no-op without one).
    void accept(CalibrationKind kind);
    // Forgets the result under review and the accepted one (no-op without either).
    void discard(CalibrationKind kind);
    // A new scenario: nothing calibrated (the choice of the ideal calibration stays).
    void reset();

    // The ideal calibration: the simulator's true tool and stage (refused without a truth).
    Status setIdealSelected(bool ideal);
    bool idealSelected() const { return ideal_; }
    bool idealAvailable() const;

    // Ideal selected (with a truth), or all three accepted.
    bool ready() const;
    // Why not ready (names what is missing), or "".
    std::string missingText() const;
    // Where the controller's calibration comes from for a run (requires ready()): the ideal
    // one (the station builder reads the truth) or the accepted ones; its name in the results
    // ("ideal" or "calibrated").
    CalibrationSource sourceForRun() const;
    std::string nameForRun() const { return ideal_ ? "ideal" : "calibrated"; }

    // Calibration files: what a file holds counts as accepted (Io or BadInput errors naming the
    // file and field). Saving needs something accepted; the file says when, how, on what
    // devices and how well the calibrations were made.
    Status load(const std::string& path);
    // The same for a calibration already read (a scene file's); `source` names it in the log
    // and the panel ("scene.json").
    void accept(const CalibrationFile& file, const std::string& source);
    // The accepted parts as a calibration file (the scene file holds them); nullopt when none.
    std::optional<CalibrationFile> acceptedFile() const;
    Status save(const std::string& path) const;

    const CalibrationStore& store() const { return store_; }
    // What the panel shows for an accepted part that was not reviewed here (a loaded file).
    std::string acceptedHtml(CalibrationKind kind) const;

signals:
    void started(vrcm::CalibrationKind kind);
    // A calibration ended: its report (rich text) and whether it may be accepted.
    void finished(vrcm::CalibrationKind kind, bool ok, const QString& reportHtml);
    // The worker failed (an exception): nothing to review.
    void failed(vrcm::CalibrationKind kind, const QString& why);
    void accepted(vrcm::CalibrationKind kind);
    void discarded(vrcm::CalibrationKind kind);
    // A file was loaded: the parts it held are accepted.
    void loaded();
    void idealChanged(bool ideal);
    // ready() or what the controller would use may have changed.
    void changed();

private:
    RunController& jobs_;
    DevicesLogic& devices_;
    LogSink log_;
    CalibrationStore store_;
    bool ideal_ = false;
    std::optional<CalibrationKind> running_;
    long long samples0_ = 0;
    int expected_ = 1;
};

}  // namespace vrcm

Q_DECLARE_METATYPE(vrcm::CalibrationKind)
