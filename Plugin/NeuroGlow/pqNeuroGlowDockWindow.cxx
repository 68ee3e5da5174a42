#include "pqNeuroGlowDockWindow.h"

#include "SessionPanel.h"

pqNeuroGlowDockWindow::pqNeuroGlowDockWindow(QWidget* parent)
  : Superclass(parent)
{
  this->setWindowTitle(tr("Real-time fMRI"));
  this->setWidget(new neuroglow::SessionPanel(this));
}
