#pragma once
// ParaView dock window "Real-time fMRI": hosts the Qt SessionPanel from Widgets/.

#include <QDockWidget>

class pqNeuroGlowDockWindow : public QDockWidget
{
  Q_OBJECT
  typedef QDockWidget Superclass;

public:
  explicit pqNeuroGlowDockWindow(QWidget* parent = nullptr);
  ~pqNeuroGlowDockWindow() override = default;
};
