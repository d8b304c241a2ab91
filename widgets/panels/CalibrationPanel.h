#pragma once
// The Calibration section: the three calibrations the method needs (pivot: the needle tip
// in the sensor frame; spin: the needle axis; stage: the Cartesian stage axes in tracker
// coordinates), each run against the connected devices with progress, its result and errors
// shown (and the truth, in simulation) for the user to accept or discard; saving and loading
// accepted calibrations; and, in simulation only, the explicit choice of the ideal (true)
// calibration instead. A workflow may start only when isReady().
#include <QWidget>
#include <memory>

class QPushButton;

namespace vrcm {

class CalibrationPanel : public QWidget {
    Q_OBJECT
public:
    enum Kind { Pivot = 0, Spin = 1, Stage = 2 };
    enum class State { NotRun, Running, Pending, Accepted };

    explicit CalibrationPanel(QWidget* parent = nullptr);
    ~CalibrationPanel() override;

    void setRunning(Kind kind, bool running);
    void setProgress(Kind kind, int percent);
    // A finished calibration: its result (rich text) awaits Accept or Discard. A refused one
    // (acceptable = false) can only be discarded. Where the panel sits in a scroll area, the
    // result and its buttons are scrolled into view.
    void setResult(Kind kind, const QString& html, bool acceptable);
    // A calibration accepted without review (e.g. loaded from a file).
    void setAccepted(Kind kind, const QString& html);
    void accept(Kind kind);
    void discard(Kind kind);
    void resetAll();
    State state(Kind kind) const;
    QString resultText(Kind kind) const;

    // Ideal calibration is offered only in simulation.
    void setIdealAvailable(bool available);
    bool idealSelected() const;
    void setIdealSelected(bool ideal);
    // Ideal selected, or all three accepted.
    bool isReady() const;
    // Why not ready (names what is missing), or "" when ready.
    QString missingText() const;
    void setEditingEnabled(bool enabled);
    QPushButton* runButton(Kind kind) const;
    QPushButton* acceptButton(Kind kind) const;

    static QString kindName(Kind kind);

signals:
    void runRequested(vrcm::CalibrationPanel::Kind kind);
    void accepted(vrcm::CalibrationPanel::Kind kind);
    void discarded(vrcm::CalibrationPanel::Kind kind);
    void idealChanged(bool ideal);
    void readinessChanged(bool ready);
    void saveRequested();
    void loadRequested();

private:
    void refresh();
    void revealResult(Kind kind);
    struct Impl;
    std::unique_ptr<Impl> d;
};

}  // namespace vrcm
