#pragma once
// The Results section: a summary of the last run and the history of the session's runs in a
// table, each shown from the run's own RunResult (control/workflow/RunTypes.h) plus the local
// time it ended. Export buttons and Clear are left to the owner (signals); the history itself
// (and its CSV and JSON) is the owner's.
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

    // Appends a run (numbered in order) and shows it as the last run.
    void addResult(const RunResult& result, const QString& when);
    void clearHistory();
    int runCount() const;
    QTableWidget* table() const;
    QString summaryText() const;

signals:
    void exportCsvRequested();
    void exportJsonRequested();
    // Clear was pressed: the table is empty.
    void historyCleared();

private:
    struct Impl;
    std::unique_ptr<Impl> d;
};

}  // namespace vrcm
