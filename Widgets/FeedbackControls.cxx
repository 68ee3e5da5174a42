#include "FeedbackControls.h"

#include "BrowseField.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>

namespace neuroglow
{
namespace
{
QDoubleSpinBox* LevelBox(const QString& name, double value, QWidget* parent)
{
  auto* box = new QDoubleSpinBox(parent);
  box->setObjectName(name);
  box->setRange(-1000.0, 1000.0);
  box->setDecimals(2);
  box->setSingleStep(0.5);
  box->setValue(value);
  return box;
}
} // namespace

FeedbackControls::FeedbackControls(QWidget* parent)
  : QGroupBox(tr("Neurofeedback"), parent)
  , RegionEdit(new QLineEdit(this))
  , ReferenceEdit(new QLineEdit(this))
  , DestinationEdit(new QLineEdit(this))
  , KindBox(new QComboBox(this))
  , ThermometerBox(new QCheckBox(tr("thermometer on the subject display"), this))
  , LowBox(LevelBox("FeedbackLowBox", ThermometerSettings{}.low, this))
  , HighBox(LevelBox("FeedbackHighBox", ThermometerSettings{}.high, this))
  , TargetBox(LevelBox("FeedbackTargetBox", ThermometerSettings{}.target, this))
  , ValueLabel(new QLabel(this))
{
  this->setObjectName("FeedbackGroup");
  this->RegionEdit->setObjectName("FeedbackRegionEdit");
  this->RegionEdit->setPlaceholderText(tr("mask .nii.gz, or aal:Precentral_L (none: no feedback)"));
  this->ReferenceEdit->setObjectName("FeedbackReferenceEdit");
  this->ReferenceEdit->setPlaceholderText(tr("optional second region"));
  this->DestinationEdit->setObjectName("FeedbackDestinationEdit");
  this->DestinationEdit->setPlaceholderText(tr("udp://127.0.0.1:5005 (none: record and show only)"));
  this->KindBox->setObjectName("FeedbackKindBox");
  this->KindBox->addItem(tr("% signal change"), "psc");
  this->KindBox->addItem(tr("map statistic"), "stat");
  this->KindBox->addItem(tr("target - reference"), "difference");
  this->ThermometerBox->setObjectName("FeedbackThermometerBox");
  this->ValueLabel->setObjectName("FeedbackValueLabel");
  const QString masks = tr("Masks (*.nii *.nii.gz)");
  auto* form = new QFormLayout(this);
  form->addRow(tr("Region"), WithBrowse(this->RegionEdit, { tr("Target region"), masks }, this));
  form->addRow(tr("Reference"), WithBrowse(this->ReferenceEdit, { tr("Reference region"), masks }, this));
  form->addRow(tr("Send to"), this->DestinationEdit);
  form->addRow(tr("Value"), this->KindBox);
  auto* levels = new QWidget(this);
  auto* levelsLayout = new QHBoxLayout(levels);
  levelsLayout->setContentsMargins(0, 0, 0, 0);
  for (auto [label, box] : { std::pair{ tr("from"), this->LowBox }, std::pair{ tr("to"), this->HighBox },
         std::pair{ tr("target"), this->TargetBox } })
  {
    levelsLayout->addWidget(new QLabel(label, levels));
    levelsLayout->addWidget(box);
  }
  form->addRow(QString(), this->ThermometerBox);
  form->addRow(tr("Scale"), levels);
  form->addRow(tr("Last value"), this->ValueLabel);
  auto changed = [this] { Q_EMIT this->ThermometerChanged(this->Thermometer()); };
  connect(this->ThermometerBox, &QCheckBox::toggled, this, changed);
  for (QDoubleSpinBox* box : { this->LowBox, this->HighBox, this->TargetBox })
  {
    connect(box, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, changed);
  }
}

FeedbackRequest FeedbackControls::Request() const
{
  FeedbackRequest r;
  r.region = this->RegionEdit->text().trimmed();
  r.reference = this->ReferenceEdit->text().trimmed();
  r.destination = this->DestinationEdit->text().trimmed();
  r.kind = this->KindBox->currentData().toString();
  return r;
}

void FeedbackControls::SetRequest(const FeedbackRequest& r)
{
  this->RegionEdit->setText(r.region);
  this->ReferenceEdit->setText(r.reference);
  this->DestinationEdit->setText(r.destination);
  this->KindBox->setCurrentIndex(std::max(0, this->KindBox->findData(r.kind)));
}

ThermometerSettings FeedbackControls::Thermometer() const
{
  ThermometerSettings t;
  t.shown = this->ThermometerBox->isChecked();
  t.low = this->LowBox->value();
  t.high = this->HighBox->value();
  t.target = this->TargetBox->value();
  return t;
}

void FeedbackControls::ShowValue(const QString& value)
{
  this->ValueLabel->setText(value);
}

void FeedbackControls::SetSessionRunning(bool running)
{
  for (QWidget* w : { static_cast<QWidget*>(this->RegionEdit), static_cast<QWidget*>(this->ReferenceEdit),
         static_cast<QWidget*>(this->DestinationEdit), static_cast<QWidget*>(this->KindBox) })
  {
    w->setEnabled(!running);
  }
}

QString FeedbackControls::ShownValue() const
{
  return this->ValueLabel->text();
}

} // namespace neuroglow
