#pragma once
// The subject's window: a separate top-level window, meant for the display the subject sees
// in the scanner (a head-mounted display or a projector), on the screen the operator picks,
// full screen. It holds a view the host gives it (ParaView's render view of the glowing
// brain) inside a wide border that is the paradigm cue: green during task blocks, red during
// rest (as in the paper), black when no cue is shown. Blank shows black only. With
// neurofeedback on, a thermometer beside the view shows the subject's feedback value against
// the target level they are asked to reach. Qt only.

#include <QPointer>
#include <QWidget>

#include <optional>

namespace neuroglow
{

enum class SubjectCue
{
  None,
  Task,
  Rest
};

/// The thermometer's reading, in the feedback's unit (% signal change, or the map's statistic).
struct FeedbackBar
{
  double value = 0.0;
  double low = -1.0, high = 3.0; // the bar's range (empty at low, full at high)
  double target = 1.0;           // the level the subject is asked to reach (a white line)
  bool held = false;             // the value is held (a censored or missing volume): drawn grey
};

class SubjectDisplay : public QWidget
{
  Q_OBJECT

public:
  explicit SubjectDisplay(QWidget* parent = nullptr);
  /// Gives the view widget back to no parent: the host owns it (ParaView deletes its views' widgets).
  ~SubjectDisplay() override;
  SubjectDisplay(const SubjectDisplay&) = delete;
  SubjectDisplay& operator=(const SubjectDisplay&) = delete;

  /// The widget to show inside the border (the host keeps ownership).
  void SetView(QWidget* view);
  QWidget* View() const { return this->Shown; }
  void SetCue(SubjectCue cue);
  SubjectCue Cue() const { return this->Current; }
  /// Black instead of the view (the cue border stays).
  void SetBlank(bool blank);
  bool Blank() const { return this->Blanked; }
  /// Shows the thermometer with this reading, or hides it (nullopt).
  void SetFeedback(const std::optional<FeedbackBar>& bar);
  const std::optional<FeedbackBar>& Feedback() const { return this->Bar; }
  /// Where the thermometer is drawn (empty when hidden), and how full it is (0..1).
  QRect ThermometerRect() const;
  static double FillFraction(const FeedbackBar& bar);
  /// Moves to screen `screen` (0-based; the primary one if it does not exist), full screen or in a window.
  void ShowOn(int screen, bool fullScreen);
  /// The border's width, pixels.
  int CueWidth() const;

protected:
  void paintEvent(QPaintEvent* event) override;
  void resizeEvent(QResizeEvent* event) override;

private:
  void Place();
  QPointer<QWidget> Shown;
  SubjectCue Current = SubjectCue::None;
  bool Blanked = false;
  std::optional<FeedbackBar> Bar;
};

} // namespace neuroglow
