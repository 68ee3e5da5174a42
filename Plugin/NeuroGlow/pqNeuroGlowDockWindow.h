#pragma once
// ParaView dock window "Real-time fMRI": glue between the Qt SessionPanel (Widgets/) and
// ParaView's proxies. Start builds the scene (the T1 through the NeuroGlow reader as a
// "NeuroGlow Volume" in the active view, lit by a NeuroGlowSession source as its activity)
// and sets the session running; a timer then takes the session's newest snapshot into the
// panel (status, log, motion plot) and the views (the map, the fMRI->T1 matrix) without
// ever waiting for processing. A NeuroGlowSession made by a script is watched the same way.

#include <QDockWidget>
#include <QPointer>

class QTimer;
class pqPipelineSource;

namespace neuroglow
{
class SessionPanel;
struct SessionRequest;
}

class pqNeuroGlowDockWindow : public QDockWidget
{
  Q_OBJECT
  typedef QDockWidget Superclass;

public:
  explicit pqNeuroGlowDockWindow(QWidget* parent = nullptr);
  ~pqNeuroGlowDockWindow() override;

private:
  void Start(const neuroglow::SessionRequest& request);
  void Stop();
  void Poll();
  pqPipelineSource* WatchedSession();

  neuroglow::SessionPanel* Panel; // owned by the Qt parent-child tree
  QTimer* Timer;
  QPointer<pqPipelineSource> Session;
  double LastMatrix[16] = { 0 };
  long LastMaps = -1; // of the snapshot last drawn
  int LastPhase = -1;
};
