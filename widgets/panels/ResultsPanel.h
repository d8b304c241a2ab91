#pragma once
// The Results section: a summary of the last run and the history of the session's runs in a
// table, each shown from the run's own RunResult (control/workflow/RunTypes.h) plus the local
// time it ended. Export, Clear and Undo clear are left to the owner (signals): the history
// itself (and its CSV and JSON) is the owner's, and so is the question before clearing it.
#include <QString>
#include <QWidget>
#include <memory>

#include "control/workflow/RunTypes.h"

class QTableWidget;

namespace vrcm {

class ResultsPanel : public QWidget {
    Q_OBJECT
public:
    explicit ResultsPanel(QWidget* parent = nullptr);
    ~ResultsPanel() override;

    // Appends a run with its number in the session (numbers go on after a Clear, as the log's
    // do) and shows it as the last run.
    void addResult(const RunResult& result, const QString& when, int number);
    void clearHistory();
    // Whether Undo clear has something to bring back.
    void setUndoClearEnabled(bool enabled);
    int runCount() const;
    QTableWidget* table() const;
    QString summaryText() const;

signals:
    void exportCsvRequested();
    void exportJsonRequested();
    // Clear was pressed (nothing is cleared yet: the owner asks first), Undo clear was pressed.
    void clearRequested();
    void undoClearRequested();
    // Review (or a double click on a row): play that run's session log back (File > Open session).
    void reviewRequested(int row);

  private:
    struct Impl;
    std::unique_ptr<Impl> d;
};

}  // namespace vrcm
