#pragma once
// The session player (File > Open session), in the manner of 3D Slicer's sequence browser
// toolbar: the session's name, step back, play/pause, step forward, a time slider over the
// run's device time, the cursor's position ("Frame 12 of 57 · t = 3.42 s of 11.40 s"), the
// playback speed and Close. A view only: it says what the user asked (signals) and shows what
// it is told; the planner's session logic moves the cursor.
#include <QWidget>

class QComboBox;
class QLabel;
class QSlider;
class QToolButton;

namespace vrcm {

class SessionPlayerBar : public QWidget {
    Q_OBJECT
  public:
    explicit SessionPlayerBar(QWidget* parent = nullptr);

    // A session opened: its name (shown), its one-line description (tool tip), its duration.
    void setSession(const QString& name, const QString& description, double durationS, int frames);
    // The cursor: the slider follows without reporting a seek.
    void setPosition(double timeS, int frame, const QString& text);
    void setPlaying(bool playing);
    double speed() const;

    QSlider* slider() const { return slider_; }
    QToolButton* playButton() const { return play_; }
    QToolButton* stepBackButton() const { return back_; }
    QToolButton* stepForwardButton() const { return forward_; }
    QComboBox* speedCombo() const { return speed_; }
    QToolButton* closeButton() const { return close_; }
    QString positionText() const;

  signals:
    void seekRequested(double timeS);
    void stepBackRequested();
    void stepForwardRequested();
    void playPauseRequested();
    void speedChanged(double speed);
    void closeRequested();

  private:
    QLabel* name_;
    QToolButton* back_;
    QToolButton* play_;
    QToolButton* forward_;
    QSlider* slider_;
    QLabel* position_;
    QComboBox* speed_;
    QToolButton* close_;
    bool playing_ = false;
    int frames_ = 0;
};

}  // namespace vrcm
