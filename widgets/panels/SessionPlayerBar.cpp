#include "widgets/panels/SessionPlayerBar.h"

#include <QComboBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QSignalBlocker>
#include <QSlider>
#include <QStyle>
#include <QToolButton>

#include <cmath>

namespace vrcm {

namespace {
constexpr double kSliderUnitS = 0.001;  // the slider counts milliseconds of device time
}

SessionPlayerBar::SessionPlayerBar(QWidget* parent) : QWidget(parent) {
    auto* row = new QHBoxLayout(this);
    row->setContentsMargins(4, 2, 4, 2);
    row->setSpacing(4);
    const auto button = [this, row](const char* name, QStyle::StandardPixmap icon,
                                    const QString& tip) {
        auto* b = new QToolButton(this);
        b->setObjectName(name);
        b->setIcon(style()->standardIcon(icon));
        b->setToolTip(tip);
        b->setAutoRaise(true);
        row->addWidget(b);
        return b;
    };
    name_ = new QLabel(this);
    name_->setObjectName("sessionName");
    name_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    row->addWidget(name_);
    back_ = button("sessionStepBack", QStyle::SP_MediaSkipBackward, "One step back");
    play_ = button("sessionPlay", QStyle::SP_MediaPlay, "Play the session");
    forward_ = button("sessionStepForward", QStyle::SP_MediaSkipForward, "One step forward");
    slider_ = new QSlider(Qt::Horizontal, this);
    slider_->setObjectName("sessionSlider");
    slider_->setToolTip("The session's device time: drag to any moment of the run");
    slider_->setMinimumWidth(160);
    row->addWidget(slider_, 1);
    position_ = new QLabel(this);
    position_->setObjectName("sessionPosition");
    position_->setMinimumWidth(
        position_->fontMetrics().horizontalAdvance("Frame 000 of 000 · t = 000.00 s of 000.00 s"));
    row->addWidget(position_);
    speed_ = new QComboBox(this);
    speed_->setObjectName("sessionSpeed");
    speed_->setToolTip("Playback speed (times real time)");
    for (double s : {0.25, 0.5, 1.0, 2.0, 5.0, 10.0}) speed_->addItem(QString("%1×").arg(s), s);
    speed_->setCurrentIndex(2);
    row->addWidget(speed_);
    close_ = button("sessionClose", QStyle::SP_DialogCloseButton,
                    "Close the session: back to the live station");

    connect(back_, &QToolButton::clicked, this, &SessionPlayerBar::stepBackRequested);
    connect(forward_, &QToolButton::clicked, this, &SessionPlayerBar::stepForwardRequested);
    connect(play_, &QToolButton::clicked, this, &SessionPlayerBar::playPauseRequested);
    connect(close_, &QToolButton::clicked, this, &SessionPlayerBar::closeRequested);
    connect(slider_, &QSlider::valueChanged, this,
            [this](int v) { emit seekRequested(v * kSliderUnitS); });
    connect(speed_, qOverload<int>(&QComboBox::currentIndexChanged), this,
            [this](int) { emit speedChanged(speed()); });
}

void SessionPlayerBar::setSession(const QString& name, const QString& description, double durationS,
                                  int frames) {
    name_->setText(QString("<b>%1</b>").arg(name.toHtmlEscaped()));
    name_->setToolTip(description);
    setToolTip(description);
    frames_ = frames;
    const QSignalBlocker block(slider_);
    slider_->setRange(0, static_cast<int>(std::lround(durationS / kSliderUnitS)));
    slider_->setSingleStep(
        std::max(1, static_cast<int>(std::lround(0.1 / kSliderUnitS))));                   // 0.1 s
    slider_->setPageStep(std::max(1, static_cast<int>(std::lround(1.0 / kSliderUnitS))));  // 1 s
    slider_->setValue(0);
    slider_->setEnabled(frames > 0);
    play_->setEnabled(frames > 0);
}

void SessionPlayerBar::setPosition(double timeS, int frame, const QString& text) {
    {
        const QSignalBlocker block(slider_);
        if (!slider_->isSliderDown())
            slider_->setValue(static_cast<int>(std::lround(timeS / kSliderUnitS)));
    }
    position_->setText(text);
    back_->setEnabled(frame >= 0);
    forward_->setEnabled(frame + 1 < frames_);
}

void SessionPlayerBar::setPlaying(bool playing) {
    playing_ = playing;
    play_->setIcon(style()->standardIcon(playing ? QStyle::SP_MediaPause : QStyle::SP_MediaPlay));
    play_->setToolTip(playing ? "Pause the session" : "Play the session");
}

double SessionPlayerBar::speed() const { return speed_->currentData().toDouble(); }

QString SessionPlayerBar::positionText() const { return position_->text(); }

}  // namespace vrcm
