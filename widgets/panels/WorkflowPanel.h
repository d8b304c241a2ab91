#pragma once
// The Workflow section: the workflow (Align/Move, Virtual RCM, Hybrid), the search strategy
// and the heuristic, their parameters (defaults and ranges given by the owner), whether
// insertion asks for confirmation, and the run controls Run, Pause/Resume and Stop. The
// E-STOP is not here: it is always visible above the module panel.
//
// Parameters whose key starts with "<strategy key>." (e.g. "fixed.incrementDeg") are shown
// only while that strategy is chosen; all others always.
#include <QMap>
#include <QString>
#include <QVector>
#include <QWidget>
#include <memory>

class QComboBox;
class QPushButton;
class QCheckBox;
class QDoubleSpinBox;

namespace vrcm {

struct ChoiceItem {
    QString key;      // e.g. "hybrid"
    QString label;    // e.g. "Hybrid"
    QString tooltip;
};

struct ParameterField {
    QString key;      // e.g. "sensing.samples"
    QString label;
    QString unit;
    double minValue = 0.0;
    double maxValue = 1.0;
    double defaultValue = 0.0;
    bool integer = false;
    QString help;
};

class WorkflowPanel : public QWidget {
    Q_OBJECT
public:
    enum class RunState { Idle, Running, Paused };

    explicit WorkflowPanel(QWidget* parent = nullptr);
    ~WorkflowPanel() override;

    void setWorkflows(const QVector<ChoiceItem>& items);
    void setStrategies(const QVector<ChoiceItem>& items);
    void setHeuristics(const QVector<ChoiceItem>& items);
    void setParameterFields(const QVector<ParameterField>& fields);

    QString workflow() const;
    QString strategy() const;
    QString heuristic() const;
    bool setWorkflow(const QString& key);
    bool setStrategy(const QString& key);
    bool setHeuristic(const QString& key);
    // Values of every parameter field (key -> value).
    QMap<QString, double> parameterValues() const;
    bool setParameterValue(const QString& key, double value);
    void restoreDefaults();
    QDoubleSpinBox* parameterEditor(const QString& key) const;

    // The parameter list is folded away by default.
    bool parametersShown() const;
    void setParametersShown(bool shown);

    bool confirmInsertion() const;
    void setConfirmInsertion(bool confirm);
    bool insertAfterAlignment() const;
    void setInsertAfterAlignment(bool insert);

    void setRunState(RunState state);
    RunState runState() const;
    // Shows why Run is not possible now (e.g. calibrations missing), or "" to clear.
    void setRunBlockedReason(const QString& reason);
    QPushButton* runButton() const;
    QPushButton* pauseButton() const;
    QPushButton* stopButton() const;

signals:
    void runRequested();
    void pauseRequested();
    void resumeRequested();
    void stopRequested();
    void choicesChanged();

private:
    void updateParameterVisibility();
    void takeParameterRows();
    struct Impl;
    std::unique_ptr<Impl> d;
};

}  // namespace vrcm
