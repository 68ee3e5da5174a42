#include "SessionPanel.h"

#include <QLabel>
#include <QVBoxLayout>

namespace neuroglow
{

SessionPanel::SessionPanel(QWidget* parent)
  : QWidget(parent)
  , StatusLabel(new QLabel(this))
{
  this->setObjectName("NeuroGlowSessionPanel");
  auto* layout = new QVBoxLayout(this);
  auto* title = new QLabel(tr("<b>NeuroGlow real-time fMRI</b>"), this);
  title->setObjectName("TitleLabel");
  this->StatusLabel->setObjectName("StatusLabel");
  this->StatusLabel->setWordWrap(true);
  layout->addWidget(title);
  layout->addWidget(this->StatusLabel);
  layout->addStretch(1);
  this->SetStatus(tr("No session running"));
}

SessionPanel::~SessionPanel() = default;

void SessionPanel::SetStatus(const QString& status)
{
  this->StatusLabel->setText(status);
}

QString SessionPanel::Status() const
{
  return this->StatusLabel->text();
}

} // namespace neuroglow
