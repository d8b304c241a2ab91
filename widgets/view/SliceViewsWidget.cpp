#include "widgets/view/SliceViewsWidget.h"

#include <QCheckBox>
#include <QComboBox>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QVBoxLayout>

#include <array>

namespace vrcm {

struct SliceViewsWidget::Impl {
    std::array<SliceViewWidget*, kViewCount> views{};
    QComboBox* preset = nullptr;
    QComboBox* pathKind = nullptr;
    QCheckBox* pathShown = nullptr;
    PickMode pickMode = PickMode::None;
    QGridLayout* grid = nullptr;
    Arrangement arrangement = Arrangement::Grid;
    template <class F>
    void each(F f) {
        for (SliceViewWidget* v : views) f(*v);
    }
};

void SliceViewsWidget::setArrangement(Arrangement a) {
    d->arrangement = a;
    for (SliceViewWidget* v : d->views) d->grid->removeWidget(v);
    for (int i = 0; i < kViewCount; ++i) {
        if (a == Arrangement::Row)
            d->grid->addWidget(d->views[std::size_t(i)], 0, i);
        else
            d->grid->addWidget(d->views[std::size_t(i)], i / 2, i % 2);
    }
}

SliceViewsWidget::Arrangement SliceViewsWidget::arrangement() const { return d->arrangement; }

std::pair<double, double> SliceViewsWidget::windowLevel() const {
    const SliceScene& s = d->views[0]->scene();
    return {s.window(), s.level()};
}

SliceViewsWidget::SliceViewsWidget(QWidget* parent) : QWidget(parent), d(std::make_unique<Impl>()) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    layout->setSpacing(2);

    auto* bar = new QHBoxLayout;
    bar->setContentsMargins(4, 2, 4, 2);
    bar->addWidget(new QLabel(tr("Window/level:"), this));
    d->preset = new QComboBox(this);
    d->preset->setObjectName("windowPreset");
    for (WindowPreset p : {WindowPreset::CtSoftTissue, WindowPreset::CtBone, WindowPreset::CtLung,
                           WindowPreset::Auto})
        d->preset->addItem(toString(p), int(p));
    d->preset->setToolTip(
        tr("3D Slicer's presets: CT-Abdomen 350/40, CT-Bone 1000/400, "
           "CT-Lung 1400/-500; Auto: 1st to 99th percentile"));
    bar->addWidget(d->preset);
    bar->addSpacing(12);
    auto* rotate = new QCheckBox(tr("Rotate to volume plane"), this);
    rotate->setObjectName("rotateToVolumePlane");
    rotate->setToolTip(tr("Show an oblique acquisition in its own planes (3D Slicer's option)"));
    bar->addWidget(rotate);
    connect(rotate, &QCheckBox::toggled, this, [this](bool on) {
        for (int i = 0; i < 3; ++i) {
            d->views[std::size_t(i)]->scene().setRotateToVolumePlane(on);
            d->views[std::size_t(i)]->scene().setCrosshair(d->views[0]->scene().crosshair());
            d->views[std::size_t(i)]->sceneChanged();
        }
    });
    bar->addSpacing(12);
    d->pathShown = new QCheckBox(tr("Path view:"), this);
    d->pathShown->setObjectName("pathViewShown");
    bar->addWidget(d->pathShown);
    d->pathKind = new QComboBox(this);
    d->pathKind->setObjectName("pathViewKind");
    d->pathKind->addItem(toString(SliceOrientation::AlongPath), int(SliceOrientation::AlongPath));
    d->pathKind->addItem(toString(SliceOrientation::AcrossPath), int(SliceOrientation::AcrossPath));
    bar->addWidget(d->pathKind);
    bar->addStretch(1);
    layout->addLayout(bar);

    auto* grid = d->grid = new QGridLayout;
    grid->setContentsMargins(0, 0, 0, 0);
    grid->setSpacing(2);
    d->views[0] = new SliceViewWidget(SliceOrientation::Axial, "#f34a33", this);
    d->views[1] = new SliceViewWidget(SliceOrientation::Sagittal, "#edd54c", this);
    d->views[2] = new SliceViewWidget(SliceOrientation::Coronal, "#6ebe49", this);
    d->views[3] = new SliceViewWidget(SliceOrientation::AlongPath, "#b0b0b0", this);
    const char* names[kViewCount] = {"sliceAxial", "sliceSagittal", "sliceCoronal", "slicePath"};
    for (int i = 0; i < kViewCount; ++i) {
        d->views[std::size_t(i)]->setObjectName(names[i]);
        grid->addWidget(d->views[std::size_t(i)], i / 2, i % 2);
    }
    d->views[3]->setVisible(false);
    layout->addLayout(grid, 1);

    for (SliceViewWidget* v : d->views) {
        connect(v, &SliceViewWidget::pointPicked, this, &SliceViewsWidget::pointPicked);
        connect(v, &SliceViewWidget::handleDragged, this,
                [this, v](const SliceScene::Handle& h, const Eigen::Vector3d& ras) {
                    // The other views show the point moving too.
                    for (SliceViewWidget* o : d->views) {
                        if (o == v) continue;
                        SliceScene& s = o->scene();
                        if (h.kind == SliceScene::Handle::Kind::Entry)
                            s.setPlan(ras, s.planTarget());
                        else if (h.kind == SliceScene::Handle::Kind::Target)
                            s.setPlan(s.planEntry(), ras);
                        else {
                            auto f = s.fiducials();
                            if (std::size_t(h.index) < f.size())
                                f[std::size_t(h.index)].second = ras;
                            s.setFiducials(f);
                        }
                        o->sceneChanged();
                    }
                    emit handleDragged(h, ras);
                });
        connect(v, &SliceViewWidget::handleDropped, this, &SliceViewsWidget::handleDropped);
        connect(v, &SliceViewWidget::crosshairMoved, this, [this](const Eigen::Vector3d& ras) {
            setCrosshair(ras);
            emit crosshairMoved(ras);
        });
        connect(v, &SliceViewWidget::windowLevelChanged, this, [this, v](double w, double l) {
            for (SliceViewWidget* o : d->views)
                if (o != v) {
                    o->scene().setWindowLevel(w, l);
                    o->requestRender();
                }
            emit windowLevelChanged(w, l);
        });
    }
    connect(d->preset, qOverload<int>(&QComboBox::activated), this, [this](int) {
        setWindowPreset(WindowPreset(d->preset->currentData().toInt()));
        const SliceScene& s = d->views[0]->scene();
        emit windowLevelChanged(s.window(), s.level());
    });
    connect(d->pathShown, &QCheckBox::toggled, this, [this](bool on) { setPathViewVisible(on); });
    connect(d->pathKind, qOverload<int>(&QComboBox::activated), this, [this](int) {
        setPathViewOrientation(SliceOrientation(d->pathKind->currentData().toInt()));
    });
}

SliceViewsWidget::~SliceViewsWidget() = default;

SliceViewWidget& SliceViewsWidget::view(int i) { return *d->views.at(std::size_t(i)); }

void SliceViewsWidget::setVolume(std::shared_ptr<const Volume> volume) {
    d->each([&](SliceViewWidget& v) {
        v.scene().setVolume(volume);
        v.sceneChanged();
    });
}

void SliceViewsWidget::clearVolume() {
    d->each([](SliceViewWidget& v) {
        v.scene().clearVolume();
        v.sceneChanged();
    });
}

void SliceViewsWidget::setPlan(const std::optional<Vector3d>& entry,
                               const std::optional<Vector3d>& target) {
    d->each([&](SliceViewWidget& v) {
        v.scene().setPlan(entry, target);
        v.sceneChanged();
    });
}

void SliceViewsWidget::setFiducials(
    const std::vector<std::pair<std::string, Vector3d>>& labelledRas) {
    d->each([&](SliceViewWidget& v) {
        v.scene().setFiducials(labelledRas);
        v.requestRender();
    });
}

void SliceViewsWidget::setNeedle(const std::optional<std::pair<Vector3d, Vector3d>>& baseTip) {
    d->each([&](SliceViewWidget& v) {
        v.scene().setNeedle(baseTip);
        v.requestRender();
    });
}

void SliceViewsWidget::setPickMode(PickMode mode) {
    d->pickMode = mode;
    d->each([&](SliceViewWidget& v) { v.setPickMode(mode); });
}

SliceViewsWidget::PickMode SliceViewsWidget::pickMode() const { return d->pickMode; }

void SliceViewsWidget::setEditingEnabled(bool enabled) {
    d->each([&](SliceViewWidget& v) { v.setEditingEnabled(enabled); });
}

void SliceViewsWidget::setCrosshair(const Vector3d& ras) {
    d->each([&](SliceViewWidget& v) {
        v.scene().setCrosshair(ras);
        v.sceneChanged();
    });
}

Vector3d SliceViewsWidget::crosshair() const { return d->views[0]->scene().crosshair(); }

void SliceViewsWidget::setWindowLevel(double window, double level) {
    d->each([&](SliceViewWidget& v) {
        v.scene().setWindowLevel(window, level);
        v.requestRender();
    });
}

void SliceViewsWidget::setWindowPreset(WindowPreset preset) {
    const int i = d->preset->findData(int(preset));
    if (i >= 0) d->preset->setCurrentIndex(i);
    const auto [w, l] = d->views[0]->scene().presetWindowLevel(preset);
    setWindowLevel(w, l);
}

void SliceViewsWidget::setPathViewVisible(bool visible) {
    {
        const QSignalBlocker block(d->pathShown);
        d->pathShown->setChecked(visible);
    }
    d->views[3]->setVisible(visible);
    if (visible) d->views[3]->requestRender();
}

bool SliceViewsWidget::pathViewVisible() const { return !d->views[3]->isHidden(); }

void SliceViewsWidget::setPathViewOrientation(SliceOrientation o) {
    if (o != SliceOrientation::AlongPath && o != SliceOrientation::AcrossPath) return;
    const int i = d->pathKind->findData(int(o));
    if (i >= 0) d->pathKind->setCurrentIndex(i);
    d->views[3]->setOrientation(o);
}

void SliceViewsWidget::requestRender() {
    d->each([](SliceViewWidget& v) { v.requestRender(); });
}

}  // namespace vrcm
