#pragma once
// ParaView dock window "Real-time fMRI": glue between the Qt SessionPanel (Widgets/) and
// ParaView's proxies, wherever the session runs (in ParaView's own process or on a pvserver:
// it reads the session through its proxy's outputs and information alone). Start builds the scene (the T1 through the
// NeuroGlow reader as a "NeuroGlow Volume" in the active view, lit by a NeuroGlowSession source as its activity) and
// sets the session running; a timer then takes the session's newest snapshot into the panel (status, log, motion plot)
// and the views (the map with its finished lighting, the fMRI->T1 matrix) without ever waiting for processing or
// lighting. A NeuroGlow Volume lit by its own representation (no session) is redrawn when its lighting is done. A
// NeuroGlowSession made by a script is watched the same way. The subject display is a second render view, in no layout,
// inside the SubjectDisplay window; its camera mirrors the operator's view, stays fixed, or the window goes blank, and
// a fast timer sets its paradigm cue from the session's acquisition clock.

#include "FeedbackControls.h"

#include <QDockWidget>
#include <QMetaObject>
#include <QPoint>
#include <QPointer>
#include <QString>

#include <chrono>
#include <memory>
#include <vector>

class QTimer;
class SessionProxyOutputs;
class vtkTable;
class pqDataRepresentation;
class pqPipelineSource;
class pqServer;
class pqView;

namespace neuroglow
{
class SessionPanel;
class SubjectDisplay;
struct MosaicImage;
struct SessionStatus;
struct SessionRequest;
struct SubjectDisplaySettings;
} // namespace neuroglow

class pqNeuroGlowDockWindow : public QDockWidget
{
  Q_OBJECT
  typedef QDockWidget Superclass;

public:
  explicit pqNeuroGlowDockWindow(QWidget* parent = nullptr);
  ~pqNeuroGlowDockWindow() override;

private:
  void Start(const neuroglow::SessionRequest& request);
  /// The T1 through the NeuroGlow reader, or null (and the panel says why) when it has no voxels.
  pqPipelineSource* ReadT1(const QString& path, pqServer* server);
  /// A NeuroGlowSession recording into `folder`, running, or null (and the panel says why).
  pqPipelineSource* StartSession(const neuroglow::SessionRequest& request, const QString& folder, pqServer* server);
  /// The T1 glowing with the session's map in the operator's `view` (and the subject's), the
  /// previous session's scene hidden.
  void ShowScene(pqPipelineSource* t1, pqPipelineSource* session, pqView* view);
  void Stop();
  void Poll();
  /// From here on the panel follows `session` (its outputs delivered: SessionProxyOutputs).
  void Follow(pqPipelineSource* session);
  /// The delivered status (one row, with field data) and motion tables in the panel.
  void ShowInPanel(vtkTable* status, vtkTable* motion);
  void ShowMosaicAndTimeCourse(vtkTable* status);
  /// Notes what of a new snapshot the views must draw (a new lighting, map or matrix).
  void TakeLighting(vtkTable* status, pqPipelineSource* session);
  /// Draws the session's views when something new waits and the last frame's time has passed.
  void RenderSessionViews(pqPipelineSource* session);
  void RenderNewOwnLighting();
  void ShowRenderingNote(const QString& note);
  void RecordShownCounts();
  void ShowCue();
  /// The newest feedback value on the subject's thermometer (when it is shown).
  void ShowFeedback();
  void FollowVoxel(QPoint mosaicPixel);
  void ShowSubjectDisplay(const neuroglow::SubjectDisplaySettings& settings);
  /// The subject's render view (when ParaView has a server), showing the lit T1 if there is one.
  void CreateSubjectView();
  /// From now on the subject's camera follows the operator's view.
  void MirrorOperatorCamera();
  void MirrorCamera();
  pqPipelineSource* WatchedSession();
  /// The T1 `t1` as a NeuroGlow Volume in `view`, glowing with `session`'s map.
  pqDataRepresentation* ShowGlowingT1(pqPipelineSource* t1, pqPipelineSource* session, pqView* view);
  /// The T1 the watched session lights (from a representation in the operator's views).
  pqPipelineSource* LitT1();

  neuroglow::SessionPanel* Panel; // owned by the Qt parent-child tree
  QTimer* Timer;
  QTimer* CueTimer;
  QPointer<pqPipelineSource> Session;
  std::unique_ptr<SessionProxyOutputs> Outputs;       // the followed session's, as delivered
  QPointer<pqView> OperatorView;                      // where the session was started (the active view then)
  QPointer<pqView> SubjectView;                       // the subject's render view, shown in Subject
  std::unique_ptr<neuroglow::SubjectDisplay> Subject; // a top-level window of its own
  QMetaObject::Connection Mirror;                     // operator view rendered -> subject camera
  std::vector<double> MirroredValues;                 // the camera last copied to the subject
  bool CueShown = true;
  neuroglow::ThermometerSettings Thermometer; // as the panel set it
  QPoint LastMarker{ -2, -2 };                // the followed voxel's pixel last drawn on the mosaic
  double LastMatrix[16] = { 0 };
  int LastVersion = -1;       // the session's SnapshotVersion last shown
  long LastMaps = -1;         // of the snapshot last drawn
  double LastLight = -1;      // the lighting last drawn (its map and version)
  QString LastCounts;         // the panel's counts line last recorded
  bool RenderPending = false; // a new lighting, map or matrix not drawn yet
  std::chrono::steady_clock::time_point LastRenderEnd{};
  std::chrono::steady_clock::duration LastRenderTook{};
  std::chrono::steady_clock::time_point LastOwnLightingAsk{};
  QString LastPhase;
  QString LastRenderingNote;
  bool Polling = false;
};
