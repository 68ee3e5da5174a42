#include "StudySetupDialog.h"

#include "BrowseField.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QFormLayout>
#include <QGuiApplication>
#include <QLineEdit>
#include <QPushButton>
#include <QRegularExpression>
#include <QRegularExpressionValidator>
#include <QScreen>

namespace neuroglow
{

StudySetupDialog::StudySetupDialog(const StudySetup& initial, QWidget* parent)
  : QDialog(parent)
{
  this->setObjectName("NeuroGlowStudySetup");
  this->setWindowTitle(tr("User study"));
  auto* form = new QFormLayout(this);
  this->Folder = new QLineEdit(initial.studyFolder, this);
  this->Folder->setObjectName("StudyFolder");
  this->Folder->setToolTip(tr("The folder `neuroglow study make` wrote (it holds study.json)"));
  form->addRow(tr("Study folder"), WithBrowse(this->Folder, BrowseFor(tr("Study folder"), QString()), this));
  this->Participant = new QLineEdit(initial.participant, this);
  this->Participant->setObjectName("StudyParticipant");
  this->Participant->setValidator( // BIDS labels: letters and digits only
    new QRegularExpressionValidator(QRegularExpression("[A-Za-z0-9]+"), this->Participant));
  this->Participant->setPlaceholderText("01");
  form->addRow(tr("Participant"), this->Participant);
  this->Order = new QComboBox(this);
  this->Order->setObjectName("StudyOrder");
  this->Order->setEditable(true); // a list "a,b,c" for studies with more conditions
  this->Order->addItems({ "slices-first", "dvr-first" });
  this->Order->setCurrentText(initial.order);
  this->Order->setToolTip(tr("Half the participants start with slices, half with DVR"));
  form->addRow(tr("Order"), this->Order);
  this->Screen = new QComboBox(this);
  this->Screen->setObjectName("StudyScreen");
  const auto screens = QGuiApplication::screens();
  for (int i = 0; i < screens.size(); ++i)
  {
    const QRect g = screens[i]->geometry();
    this->Screen->addItem(QString("%1: %2 (%3 x %4)").arg(i).arg(screens[i]->name()).arg(g.width()).arg(g.height()));
  }
  this->Screen->setCurrentIndex(std::max(0, std::min(initial.screen, static_cast<int>(screens.size()) - 1)));
  form->addRow(tr("Participant's screen"), this->Screen);
  this->FullScreen = new QCheckBox(tr("Full screen"), this);
  this->FullScreen->setObjectName("StudyFullScreen");
  this->FullScreen->setChecked(initial.fullScreen);
  form->addRow(QString(), this->FullScreen);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
  buttons->setObjectName("StudyButtons");
  buttons->button(QDialogButtonBox::Ok)->setText(tr("Start"));
  buttons->button(QDialogButtonBox::Ok)->setObjectName("StudyStart"); // stable paths for GUI test scripts
  buttons->button(QDialogButtonBox::Cancel)->setObjectName("StudyCancel");
  this->Ok = buttons->button(QDialogButtonBox::Ok);
  QObject::connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
  QObject::connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
  form->addRow(buttons);
  QObject::connect(this->Folder, &QLineEdit::textChanged, this, &StudySetupDialog::Check);
  QObject::connect(this->Participant, &QLineEdit::textChanged, this, &StudySetupDialog::Check);
  QObject::connect(this->Order, &QComboBox::currentTextChanged, this, &StudySetupDialog::Check);
  this->Check();
}

// Start only with every field given (what they mean is checked when the study is read).
void StudySetupDialog::Check()
{
  this->Ok->setEnabled(!this->Folder->text().trimmed().isEmpty() && !this->Participant->text().isEmpty() &&
    !this->Order->currentText().trimmed().isEmpty());
}

StudySetup StudySetupDialog::Setup() const
{
  StudySetup setup;
  setup.studyFolder = this->Folder->text().trimmed();
  setup.participant = this->Participant->text();
  setup.order = this->Order->currentText().trimmed();
  setup.screen = std::max(0, this->Screen->currentIndex());
  setup.fullScreen = this->FullScreen->isChecked();
  return setup;
}

} // namespace neuroglow
