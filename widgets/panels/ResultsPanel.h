#pragma once
// The Results section: a summary of the last run and the history of every run of the
// session in a table, exportable as CSV and as JSON (each run in the shape of
// `vrcm run --json`, see ../shared/contract.md). Rows come in through addResult().
#include <QString>
#include <QVector>
#include <QWidget>
#include <memory>

class QTableWidget;

namespace vrcm {

struct ResultRow {
    QString when;          // local time the run ended, e.g. "14:03:27"
    QString scenario;
    QString workflow;      // contract names: "hybrid", ...
    QString strategy;
    QString heuristic;
    QString calibration;   // "calibrated", "ideal", or a file name
    QString status;        // "ok", "estop", ...
    QString message;
    bool converged = false;
    int rotation = 0, translation = 0, insertion = 0, coarseRotation = 0;
    bool haveTruth = false;
    double initialAngleErrorDeg = 0, initialTargetDisplacementMm = 0;
    double angleErrorDeg = 0, entryErrorMm = 0, targetDisplacementMm = 0;
    double simTimeS = 0, computeTimeMs = 0;
};

class ResultsPanel : public QWidget {
    Q_OBJECT
public:
    explicit ResultsPanel(QWidget* parent = nullptr);
    ~ResultsPanel() override;

    void addResult(const ResultRow& row);
    void clearHistory();
    const QVector<ResultRow>& rows() const;
    QTableWidget* table() const;
    QString summaryText() const;

    static QString toCsv(const QVector<ResultRow>& rows);
    static QByteArray toJson(const QVector<ResultRow>& rows);
    // Writes the history; on failure returns false with `error` set and leaves no file.
    bool writeCsv(const QString& path, QString* error) const;
    bool writeJson(const QString& path, QString* error) const;

signals:
    void exportCsvRequested();
    void exportJsonRequested();

private:
    struct Impl;
    std::unique_ptr<Impl> d;
};

}  // namespace vrcm
