#pragma once
// What the experimenter chooses before a participant's part of the user study (issue #22),
// from the plugin's menu: the study folder (made by `neuroglow study make`), the participant's
// label, the order of the conditions ("slices-first", "dvr-first", or a list "a,b,c"), and the
// screen the participant sees, full screen or in a window. Plain values out; Qt only.

#include <QDialog>
#include <QString>

class QCheckBox;
class QComboBox;
class QLineEdit;

namespace neuroglow
{

struct StudySetup
{
  QString studyFolder, participant;
  QString order = "slices-first";
  int screen = 0; // 0-based, as QGuiApplication::screens()
  bool fullScreen = true;
};

class StudySetupDialog : public QDialog
{
  Q_OBJECT

public:
  explicit StudySetupDialog(const StudySetup& initial, QWidget* parent = nullptr);
  StudySetup Setup() const;

private:
  void Check();
  QLineEdit* Folder = nullptr;
  QLineEdit* Participant = nullptr;
  QComboBox* Order = nullptr;
  QComboBox* Screen = nullptr;
  QCheckBox* FullScreen = nullptr;
  QWidget* Ok = nullptr;
};

} // namespace neuroglow
