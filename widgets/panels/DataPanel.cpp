#include "widgets/panels/DataPanel.h"

#include <QBrush>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QMap>
#include <QPalette>
#include <QPushButton>
#include <QTreeWidget>
#include <QVBoxLayout>

#include <utility>

namespace vrcm {

namespace {
constexpr int kIdRole = Qt::UserRole + 1;
constexpr int kNameRole = Qt::UserRole + 2;
constexpr int kDrawnRole = Qt::UserRole + 3;

// A view as tall as its rows: the module panel scrolls, the view inside it does not.
void fitHeight(QAbstractItemView* v) {
    v->setSizeAdjustPolicy(QAbstractScrollArea::AdjustToContents);
    v->setSizePolicy(QSizePolicy::Preferred, QSizePolicy::Fixed);
    v->setVerticalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    v->updateGeometry();
}
}  // namespace

struct DataPanel::Impl {
    QTreeWidget* scene = nullptr;
    QMap<int, QTreeWidgetItem*> sceneItems;
    bool filling = false;  // itemChanged from the owner's updates is not the user's
};

DataPanel::DataPanel(QWidget* parent) : QWidget(parent), d(std::make_unique<Impl>()) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(6, 6, 6, 6);

    auto* sceneBox = new QGroupBox("Scene (what the 3D view draws)");
    auto* sl = new QVBoxLayout(sceneBox);
    d->scene = new QTreeWidget;
    d->scene->setObjectName("dataTree");
    d->scene->setHeaderHidden(true);
    d->scene->setColumnCount(1);
    d->scene->setRootIsDecorated(false);
    d->scene->setUniformRowHeights(true);
    d->scene->setSelectionMode(QAbstractItemView::NoSelection);
    d->scene->setFocusPolicy(Qt::TabFocus);
    d->scene->setVerticalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    d->scene->setToolTip(
        "Tick or untick an item to show or hide it in the 3D view. Hidden items "
        "stay hidden while runs redraw.");
    connect(d->scene, &QTreeWidget::itemChanged, this, [this](QTreeWidgetItem* item, int column) {
        if (d->filling || column != 0) return;
        emit visibilityToggled(item->data(0, kIdRole).toInt(), item->checkState(0) == Qt::Checked);
    });
    auto* hint =
        new QLabel("Untick to hide in the 3D view; hidden items stay hidden through runs.");
    hint->setWordWrap(true);
    hint->setStyleSheet("QLabel { color: #555; }");
    sl->addWidget(hint);
    sl->addWidget(d->scene);
    auto* all = new QHBoxLayout;
    auto* showAll = new QPushButton("Show all");
    showAll->setObjectName("showAllItems");
    showAll->setToolTip("Show every item in the 3D view");
    auto* hideAll = new QPushButton("Hide all");
    hideAll->setObjectName("hideAllItems");
    hideAll->setToolTip("Hide every item in the 3D view (then tick what you want to see)");
    for (auto [button, on] : {std::pair{showAll, true}, std::pair{hideAll, false}})
        connect(button, &QPushButton::clicked, this, [this, on = on] {
            for (int id : d->sceneItems.keys()) setSceneItemChecked(id, on);
        });
    all->addWidget(showAll);
    all->addWidget(hideAll);
    all->addStretch(1);
    sl->addLayout(all);
    layout->addWidget(sceneBox);
    layout->addStretch(1);
}

DataPanel::~DataPanel() = default;

void DataPanel::showEvent(QShowEvent* event) {
    QWidget::showEvent(event);
    emit shown();
}

void DataPanel::setSceneRows(const QVector<SceneRow>& rows) {
    d->filling = true;
    d->scene->clear();
    d->sceneItems.clear();
    for (const SceneRow& r : rows) {
        auto* item = new QTreeWidgetItem(d->scene, {r.name});
        item->setFlags(Qt::ItemIsEnabled | Qt::ItemIsUserCheckable);
        item->setData(0, kIdRole, r.id);
        item->setData(0, kNameRole, r.name);
        item->setToolTip(0, r.toolTip);
        item->setCheckState(0, Qt::Checked);
        d->sceneItems[r.id] = item;
    }
    fitHeight(d->scene);
    d->filling = false;
}

QTreeWidgetItem* DataPanel::sceneItem(int id) const { return d->sceneItems.value(id, nullptr); }

void DataPanel::updateSceneItem(int id, bool drawn, bool visible) {
    QTreeWidgetItem* item = sceneItem(id);
    if (!item) return;
    d->filling = true;
    const QString name = item->data(0, kNameRole).toString();
    item->setText(0, drawn ? name : name + "  (not drawn)");
    item->setForeground(0, drawn ? palette().brush(QPalette::Text)
                                 : palette().brush(QPalette::Disabled, QPalette::Text));
    item->setData(0, kDrawnRole, drawn);
    item->setCheckState(0, visible ? Qt::Checked : Qt::Unchecked);
    d->filling = false;
}

bool DataPanel::sceneItemChecked(int id) const {
    const QTreeWidgetItem* item = sceneItem(id);
    return item && item->checkState(0) == Qt::Checked;
}

bool DataPanel::sceneItemDrawn(int id) const {
    const QTreeWidgetItem* item = sceneItem(id);
    return item && item->data(0, kDrawnRole).toBool();
}

void DataPanel::setSceneItemChecked(int id, bool checked) {
    if (QTreeWidgetItem* item = sceneItem(id))
        item->setCheckState(0, checked ? Qt::Checked : Qt::Unchecked);
}

QTreeWidget* DataPanel::sceneTree() const { return d->scene; }

}  // namespace vrcm
