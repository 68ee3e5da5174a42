#pragma once
// The panel's neurofeedback group (Qt only): the target region (a mask file, or aal:LABEL),
// an optional reference region, where the values go (udp:// or tcp://), which value, and the
// subject's thermometer (its range and the target level). It shows the newest value sent.
// What the settings mean is Logic's (docs/feedback.md); the group only collects them.

#include <QGroupBox>
#include <QString>

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;

namespace neuroglow
{

struct FeedbackRequest
{
  QString region;       // empty: no feedback
  QString reference;    // a second region (the difference's), or empty
  QString destination;  // udp://HOST:PORT or tcp://HOST:PORT; empty: record and show only
  QString kind = "psc"; // psc, stat or difference
};

/// The subject's thermometer as the operator set it (the value's unit: % or the statistic).
struct ThermometerSettings
{
  bool shown = false;
  double low = -1.0, high = 3.0, target = 1.0;
};

class FeedbackControls : public QGroupBox
{
  Q_OBJECT

public:
  explicit FeedbackControls(QWidget* parent = nullptr);

  FeedbackRequest Request() const;
  void SetRequest(const FeedbackRequest& request);
  ThermometerSettings Thermometer() const;
  /// The newest value sent ("" before the first), e.g. "+1.23 at acquisition 57 (censored)".
  void ShowValue(const QString& value);
  QString ShownValue() const;
  /// The region, destination and kind are fixed while a session runs; the thermometer is not.
  void SetSessionRunning(bool running);

Q_SIGNALS:
  void ThermometerChanged(const neuroglow::ThermometerSettings& settings);

private:
  QLineEdit *RegionEdit, *ReferenceEdit, *DestinationEdit;
  QComboBox* KindBox;
  QCheckBox* ThermometerBox;
  QDoubleSpinBox *LowBox, *HighBox, *TargetBox;
  QLabel* ValueLabel;
};

} // namespace neuroglow
