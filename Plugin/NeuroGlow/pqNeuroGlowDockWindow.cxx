#include "pqNeuroGlowDockWindow.h"

#include "DicomIdentity.h"
#include "FolderSource.h"
#include "InputError.h"
#include "LiveSession.h"
#include "PanelDesign.h"
#include "SessionOptions.h"
#include "SessionPanel.h"
#include "SubjectDisplay.h"
#include "vtkNeuroGlowSession.h"
#include "vtkNeuroGlowVolumeRepresentation.h"

#include <pqActiveObjects.h>
#include <pqApplicationCore.h>
#include <pqDataRepresentation.h>
#include <pqEventDispatcher.h>
#include <pqObjectBuilder.h>
#include <pqPipelineSource.h>
#include <pqRenderView.h>
#include <pqServerManagerModel.h>
#include <pqView.h>
#include <vtkCompositeRepresentation.h>
#include <vtkDataObject.h>
#include <vtkPVDataInformation.h>
#include <vtkSMPVRepresentationProxy.h>
#include <vtkSMProperty.h>
#include <vtkSMPropertyHelper.h>
#include <vtkSMSourceProxy.h>
#include <vtkSMTransferFunctionManager.h>
#include <vtkSMTransferFunctionPresets.h>
#include <vtkSMTransferFunctionProxy.h>
#include <vtkSMSessionProxyManager.h>
#include <vtkSMRenderViewProxy.h>
#include <vtkSMViewLayoutProxy.h>
#include <vtkSMViewProxy.h>

#include <QDateTime>
#include <QFile>
#include <QImage>
#include <QDir>
#include <QSet>
#include <QTimer>

#include <chrono>
#include <cmath>
#include <optional>
#include <vector>

namespace
{
constexpr double Degrees = 180.0 / 3.14159265358979323846;
// What the subject's camera takes from the operator's in "mirror my camera".
constexpr const char* MirroredCamera[] = { "CameraPosition", "CameraFocalPoint", "CameraViewUp", "CameraViewAngle",
  "CameraParallelScale" };

vtkNeuroGlowSession* ClientSide(pqPipelineSource* source)
{
  return source ? vtkNeuroGlowSession::SafeDownCast(source->getProxy()->GetClientSideObject()) : nullptr;
}

// Colours a representation's array with a preset from the project's preset folder.
void ApplyPreset(vtkSMProxy* lut, vtkSMProxy* opacity, const char* file, const char* name)
{
  auto* presets = vtkSMTransferFunctionPresets::GetInstance();
  if (!presets->HasPreset(name))
  {
    presets->ImportPresets((QString(NEUROGLOW_PRESET_DIR) + "/" + file).toUtf8().constData());
  }
  const Json::Value& preset = presets->GetFirstPresetWithName(name);
  vtkSMTransferFunctionProxy::ApplyPreset(lut, preset, false);
  if (opacity)
  {
    vtkSMTransferFunctionProxy::ApplyPreset(opacity, preset, false);
  }
}

// The representations (in any view) that glow with `session`'s map: its Activity.
std::vector<pqDataRepresentation*> LitBy(pqPipelineSource* session)
{
  std::vector<pqDataRepresentation*> lit;
  auto* model = pqApplicationCore::instance()->getServerManagerModel();
  for (pqDataRepresentation* rep : model->findItems<pqDataRepresentation*>())
  {
    vtkSMProxy* repProxy = rep->getProxy();
    if (session && repProxy->GetProperty("Activity") &&
      vtkSMPropertyHelper(repProxy, "Activity").GetAsProxy() == session->getProxy())
    {
      lit.push_back(rep);
    }
  }
  return lit;
}

// Where a start records: the session folder holds one session, so each start records into
// a new subfolder, and a resume continues the session folder it is given.
QString RecordingFolder(const neuroglow::SessionRequest& r)
{
  return r.resume
    ? r.outputFolder
    : QDir(r.outputFolder)
        .filePath(QStringLiteral("session-%1").arg(QDateTime::currentDateTime().toString("yyyyMMdd-HHmmss")));
}

// The chosen T1's patient and series, read as the session will read the T1 (AnatomyIdentity).
neuroglow::T1IdentityView ReadT1Identity(const QString& t1)
{
  neuroglow::T1IdentityView view;
  try
  {
    if (const auto id = neuroglow::AnatomyIdentity(t1.toStdString()))
    {
      view.patientName = QString::fromStdString(id->patientName);
      view.patientId = QString::fromStdString(id->patientId);
      view.seriesDescription = QString::fromStdString(id->seriesDescription);
      view.seriesNumber = id->seriesNumber;
    }
  }
  catch (const neuroglow::InputError& e)
  {
    view.error = QString::fromStdString(e.what());
  }
  return view;
}

// The panel's names of the FeedbackKind property's values, in its order.
const QStringList FeedbackKinds{ "psc", "stat", "difference" };

// The request as the NeuroGlowSession's properties, recording into `folder`. The chosen
// series goes into the source's URI (folder:DIR?series=N), where the folder source takes it.
void SetSessionProperties(vtkSMProxy* proxy, const neuroglow::SessionRequest& r, const QString& folder)
{
  const std::string source = neuroglow::ChooseSeriesInUri(r.source.toStdString(), r.series.toStdString());
  vtkSMPropertyHelper(proxy, "Source").Set(source.c_str());
  vtkSMPropertyHelper(proxy, "T1FileName").Set(r.t1.toUtf8().constData());
  vtkSMPropertyHelper(proxy, "OutputFolder").Set(folder.toUtf8().constData());
  vtkSMPropertyHelper(proxy, "Resume").Set(r.resume ? 1 : 0);
  vtkSMPropertyHelper(proxy, "EventsFile").Set(r.eventsFile.toUtf8().constData());
  vtkSMPropertyHelper(proxy, "Contrast").Set(r.contrast.toUtf8().constData());
  vtkSMPropertyHelper(proxy, "Period").Set(r.periodS);
  vtkSMPropertyHelper(proxy, "Window").Set(r.windowS);
  vtkSMPropertyHelper(proxy, "Method").Set(r.glm ? 1 : 0);
  vtkSMPropertyHelper(proxy, "TaskFirst").Set(r.taskFirst ? 1 : 0);
  vtkSMPropertyHelper(proxy, "BrainExtraction").Set(r.brainExtraction ? 1 : 0);
  vtkSMPropertyHelper(proxy, "FeedbackRegion").Set(r.feedback.region.toUtf8().constData());
  vtkSMPropertyHelper(proxy, "FeedbackReference").Set(r.feedback.reference.toUtf8().constData());
  vtkSMPropertyHelper(proxy, "FeedbackDestination").Set(r.feedback.destination.toUtf8().constData());
  vtkSMPropertyHelper(proxy, "FeedbackKind")
    .Set(FeedbackKinds.indexOf(r.feedback.kind) < 0 ? 0 : FeedbackKinds.indexOf(r.feedback.kind));
  proxy->UpdateVTKObjects();
}

// The session's defaults (SessionOptions, their one source), as the panel first shows them.
neuroglow::SessionRequest DefaultRequest()
{
  const neuroglow::SessionOptions defaults;
  neuroglow::SessionRequest r;
  r.source = QString::fromStdString(defaults.source);
  r.eventsFile = QString::fromStdString(defaults.analysis.eventsFile);
  r.contrast = QString::fromStdString(defaults.analysis.contrast);
  r.periodS = defaults.analysis.periodS;
  r.windowS = defaults.analysis.windowS;
  r.glm = defaults.analysis.method == neuroglow::ActivityMethod::Glm;
  r.taskFirst = defaults.analysis.taskFirst;
  r.resume = defaults.resume;
  r.brainExtraction = defaults.brain == "auto";
  return r;
}

// What a NeuroGlowSession (one a script made, say) was asked for, as the panel shows it.
neuroglow::SessionRequest RequestOf(vtkSMProxy* proxy)
{
  neuroglow::SessionRequest shown;
  shown.source = QString::fromUtf8(vtkSMPropertyHelper(proxy, "Source").GetAsString());
  shown.t1 = QString::fromUtf8(vtkSMPropertyHelper(proxy, "T1FileName").GetAsString());
  shown.outputFolder = QString::fromUtf8(vtkSMPropertyHelper(proxy, "OutputFolder").GetAsString());
  shown.eventsFile = QString::fromUtf8(vtkSMPropertyHelper(proxy, "EventsFile").GetAsString());
  shown.contrast = QString::fromUtf8(vtkSMPropertyHelper(proxy, "Contrast").GetAsString());
  shown.periodS = vtkSMPropertyHelper(proxy, "Period").GetAsDouble();
  shown.windowS = vtkSMPropertyHelper(proxy, "Window").GetAsDouble();
  shown.glm = vtkSMPropertyHelper(proxy, "Method").GetAsInt() == 1;
  shown.taskFirst = vtkSMPropertyHelper(proxy, "TaskFirst").GetAsInt() != 0;
  shown.resume = vtkSMPropertyHelper(proxy, "Resume").GetAsInt() != 0;
  shown.brainExtraction = vtkSMPropertyHelper(proxy, "BrainExtraction").GetAsInt() != 0;
  shown.feedback.region = QString::fromUtf8(vtkSMPropertyHelper(proxy, "FeedbackRegion").GetAsString());
  shown.feedback.reference = QString::fromUtf8(vtkSMPropertyHelper(proxy, "FeedbackReference").GetAsString());
  shown.feedback.destination = QString::fromUtf8(vtkSMPropertyHelper(proxy, "FeedbackDestination").GetAsString());
  shown.feedback.kind = FeedbackKinds.value(vtkSMPropertyHelper(proxy, "FeedbackKind").GetAsInt(), "psc");
  return shown;
}

// The subject's view: black, without orientation axes, and in no layout (the subject's
// window is its only place).
void PrepareSubjectView(vtkSMViewProxy* viewProxy)
{
  if (vtkSMViewLayoutProxy* layout = vtkSMViewLayoutProxy::FindLayout(viewProxy))
  {
    layout->RemoveView(viewProxy);
  }
  if (viewProxy->GetProperty("UseColorPaletteForBackground"))
  {
    vtkSMPropertyHelper(viewProxy, "UseColorPaletteForBackground").Set(0);
  }
  const double black[3] = { 0.0, 0.0, 0.0 };
  vtkSMPropertyHelper(viewProxy, "Background").Set(black, 3);
  vtkSMPropertyHelper(viewProxy, "OrientationAxesVisibility").Set(0);
  viewProxy->UpdateVTKObjects();
}
} // namespace

pqNeuroGlowDockWindow::pqNeuroGlowDockWindow(QWidget* parent)
  : Superclass(parent)
  , Panel(new neuroglow::SessionPanel(this))
  , Timer(new QTimer(this))
  , CueTimer(new QTimer(this))
{
  this->setWindowTitle(tr("Real-time fMRI"));
  this->setWidget(this->Panel);
  // The panel plots the events file the operator picks, read as the session will read it
  // (before the session, no TR is known: the session's default, 0).
  this->Panel->SetDesignReader([trS = neuroglow::SessionOptions().analysis.trS](const QString& file,
                                 const QString& contrast) { return neuroglow::ReadPanelDesign(file, contrast, trS); });
  this->Panel->SetT1IdentityReader(ReadT1Identity);
  this->Panel->ShowRequest(DefaultRequest());
  connect(this->Panel, &neuroglow::SessionPanel::StartRequested, this, &pqNeuroGlowDockWindow::Start);
  connect(this->Panel, &neuroglow::SessionPanel::StopRequested, this, &pqNeuroGlowDockWindow::Stop);
  connect(this->Panel, &neuroglow::SessionPanel::VoxelPicked, this, &pqNeuroGlowDockWindow::FollowVoxel);
  connect(
    this->Panel, &neuroglow::SessionPanel::SubjectDisplayChanged, this, &pqNeuroGlowDockWindow::ShowSubjectDisplay);
  connect(this->Timer, &QTimer::timeout, this, &pqNeuroGlowDockWindow::Poll);
  // Often, and cheap when nothing changed: a new map's glow is drawn within 50 ms of being lit.
  this->Timer->start(50);
  // The cue changes on the acquisition clock, not when a volume is processed: its own, faster timer.
  connect(this->CueTimer, &QTimer::timeout, this, &pqNeuroGlowDockWindow::ShowCue);
  this->CueTimer->start(40);
  // In a Qt test playback, registered timers fire between the played events (GUI tests).
  pqEventDispatcher::registerTimer(this->Timer);
  pqEventDispatcher::registerTimer(this->CueTimer);
}

pqNeuroGlowDockWindow::~pqNeuroGlowDockWindow() = default;

pqDataRepresentation* pqNeuroGlowDockWindow::ShowGlowingT1(
  pqPipelineSource* t1, pqPipelineSource* session, pqView* view)
{
  pqObjectBuilder* builder = pqApplicationCore::instance()->getObjectBuilder();
  pqDataRepresentation* rep = builder->createDataRepresentation(t1->getOutputPort(0), view);
  vtkSMProxy* repProxy = rep->getProxy();
  vtkSMPVRepresentationProxy::SafeDownCast(repProxy)->SetRepresentationType("NeuroGlow Volume");
  vtkSMPVRepresentationProxy::SetScalarColoring(repProxy, "intensity", vtkDataObject::POINT);
  vtkNew<vtkSMTransferFunctionManager> functions;
  vtkSMSessionProxyManager* pxm = repProxy->GetSessionProxyManager();
  ApplyPreset(functions->GetColorTransferFunction("intensity", pxm),
    functions->GetOpacityTransferFunction("intensity", pxm), "T1Brain.json", "NeuroGlow T1 Brain");
  vtkSMProxy* emission = functions->GetColorTransferFunction("NeuroGlowEmission", pxm);
  ApplyPreset(emission, functions->GetOpacityTransferFunction("NeuroGlowEmission", pxm), "EmissionRamp.json",
    "NeuroGlow Emission");
  vtkSMPropertyHelper(repProxy, "ScalarOpacityUnitDistance").Set(1.0);
  vtkSMPropertyHelper(repProxy, "Activity").Set(session->getProxy(), 0);
  vtkSMPropertyHelper(repProxy, "EmissionLookupTable").Set(emission);
  if (auto* s = ClientSide(session); s && s->GetSnapshot())
  {
    double matrix[16];
    for (int n = 0; n < 16; ++n)
    {
      matrix[n] = s->GetSnapshot()->fmriToT1(n / 4, n % 4);
    }
    vtkSMPropertyHelper(repProxy, "FmriToT1Matrix").Set(matrix, 16);
  }
  repProxy->UpdateVTKObjects();
  return rep;
}

pqPipelineSource* pqNeuroGlowDockWindow::LitT1()
{
  for (pqDataRepresentation* rep : LitBy(this->Session))
  {
    if (rep->getView() != this->SubjectView)
    {
      return rep->getInput();
    }
  }
  return nullptr;
}

void pqNeuroGlowDockWindow::ShowSubjectDisplay(const neuroglow::SubjectDisplaySettings& settings)
{
  using Camera = neuroglow::SubjectDisplaySettings::Camera;
  this->CueShown = settings.cue;
  this->Thermometer = settings.thermometer;
  if (!settings.shown)
  {
    if (this->Subject)
    {
      this->Subject->hide();
    }
    QObject::disconnect(this->Mirror);
    return;
  }
  if (!this->SubjectView)
  {
    this->CreateSubjectView();
  }
  if (!this->SubjectView)
  {
    this->Panel->ShowError(tr("No subject display: ParaView has no server."));
    return;
  }
  if (!this->Subject)
  {
    this->Subject = std::make_unique<neuroglow::SubjectDisplay>();
    this->Subject->SetView(this->SubjectView->widget());
  }
  QObject::disconnect(this->Mirror);
  if (settings.camera == Camera::Mirror)
  {
    this->MirrorOperatorCamera();
  }
  this->Subject->SetBlank(settings.camera == Camera::Blank);
  this->Subject->ShowOn(settings.screen, settings.fullScreen);
  this->SubjectView->render();
  this->ShowCue();
  if (this->LastStatus)
  {
    this->ShowFeedback(*this->LastStatus);
  }
}

void pqNeuroGlowDockWindow::CreateSubjectView()
{
  pqServer* server = pqActiveObjects::instance().activeServer();
  if (!server)
  {
    return;
  }
  // A render view of its own, in no layout: the subject's window is its only place.
  pqObjectBuilder* builder = pqApplicationCore::instance()->getObjectBuilder();
  pqView* operatorView = pqActiveObjects::instance().activeView();
  this->SubjectView = builder->createView(pqRenderView::renderViewType(), server);
  // A new view becomes the active one; the operator's stays where the operator works.
  pqActiveObjects::instance().setActiveView(operatorView);
  if (!this->OperatorView)
  {
    this->OperatorView = operatorView;
  }
  PrepareSubjectView(this->SubjectView->getViewProxy());
  if (pqPipelineSource* t1 = this->LitT1())
  {
    this->ShowGlowingT1(t1, this->Session, this->SubjectView);
  }
}

void pqNeuroGlowDockWindow::MirrorOperatorCamera()
{
  if (!this->OperatorView)
  {
    this->OperatorView = pqActiveObjects::instance().activeView();
  }
  if (this->OperatorView)
  {
    this->Mirror = connect(this->OperatorView, &pqView::endRender, this, &pqNeuroGlowDockWindow::MirrorCamera);
  }
  this->MirroredValues.clear();
  this->MirrorCamera();
}

void pqNeuroGlowDockWindow::MirrorCamera()
{
  auto* from = this->OperatorView ? vtkSMRenderViewProxy::SafeDownCast(this->OperatorView->getProxy()) : nullptr;
  vtkSMProxy* to = this->SubjectView ? this->SubjectView->getProxy() : nullptr;
  if (!from || !to || !this->Subject || !this->Subject->isVisible())
  {
    return;
  }
  from->SynchronizeCameraProperties();
  // Only a camera that moved since it was last copied is copied and drawn: on llvmpipe a
  // frame costs ~0.5 s, and the operator's view is redrawn on every new map (the subject's
  // view is redrawn then anyway).
  std::vector<double> camera;
  for (const char* name : MirroredCamera)
  {
    vtkSMPropertyHelper source(from, name);
    for (unsigned int n = 0; n < source.GetNumberOfElements(); ++n)
    {
      camera.push_back(source.GetAsDouble(n));
    }
  }
  if (camera == this->MirroredValues)
  {
    return;
  }
  this->MirroredValues = camera;
  for (const char* name : MirroredCamera)
  {
    to->GetProperty(name)->Copy(from->GetProperty(name));
  }
  to->UpdateVTKObjects();
  this->SubjectView->render();
}

void pqNeuroGlowDockWindow::ShowCue()
{
  if (!this->Subject || !this->Subject->isVisible())
  {
    return;
  }
  auto* source = ClientSide(this->Session);
  const auto status = source ? source->GetSnapshot() : nullptr;
  const neuroglow::Cue cue =
    status && this->CueShown ? neuroglow::ParadigmCue(*status, std::chrono::steady_clock::now()) : neuroglow::Cue::None;
  this->Subject->SetCue(cue == neuroglow::Cue::Task ? neuroglow::SubjectCue::Task
      : cue == neuroglow::Cue::Rest                 ? neuroglow::SubjectCue::Rest
                                                    : neuroglow::SubjectCue::None);
}

void pqNeuroGlowDockWindow::ShowFeedback(const neuroglow::SessionStatus& status)
{
  if (!this->Subject)
  {
    return;
  }
  if (!this->Thermometer.shown || !status.feedback)
  {
    this->Subject->SetFeedback(std::nullopt);
    return;
  }
  neuroglow::FeedbackBar bar;
  bar.value = status.feedback->value;
  bar.low = this->Thermometer.low;
  bar.high = this->Thermometer.high;
  bar.target = this->Thermometer.target;
  bar.held = !std::isfinite(status.feedback->raw); // censored, spike, missing: the last value again
  this->Subject->SetFeedback(bar);
}

void pqNeuroGlowDockWindow::FollowVoxel(QPoint pixel)
{
  auto* source = ClientSide(this->Session);
  const auto status = source ? source->GetSnapshot() : nullptr;
  if (!status || !status->mosaicLayout)
  {
    return;
  }
  if (const auto world = status->mosaicLayout->WorldAt(pixel.x(), pixel.y()))
  {
    source->FollowVoxelAt(world->x(), world->y(), world->z());
  }
  else
  {
    source->FollowPeak(); // a click between the slices: back to the most active voxel
  }
  this->LastMosaic = nullptr; // redraw the marker
}

pqPipelineSource* pqNeuroGlowDockWindow::WatchedSession()
{
  if (this->Session)
  {
    return this->Session;
  }
  auto* model = pqApplicationCore::instance()->getServerManagerModel();
  for (pqPipelineSource* source : model->findItems<pqPipelineSource*>())
  {
    if (auto* s = ClientSide(source); s && s->GetRunning())
    {
      this->Session = source; // one a script started (the live demo): followed, and Stop stops it
      this->Panel->ShowRequest(RequestOf(source->getProxy()));
      this->Panel->SetRunning(true);
      return source;
    }
  }
  return nullptr;
}

void pqNeuroGlowDockWindow::Start(const neuroglow::SessionRequest& r)
{
  pqServer* server = pqActiveObjects::instance().activeServer();
  pqView* view = pqActiveObjects::instance().activeView();
  if (view && view == this->SubjectView) // never the subject's: the operator's scene goes in the operator's view
  {
    view = this->OperatorView;
  }
  if (!server || !view)
  {
    this->Panel->ShowError(tr("Not started: ParaView has no active server or render view."));
    return;
  }
  if (!QDir(r.outputFolder).exists() && !QDir().mkpath(r.outputFolder))
  {
    this->Panel->ShowError(tr("Not started: cannot create the session folder %1.").arg(r.outputFolder));
    return;
  }
  pqPipelineSource* t1 = this->ReadT1(r.t1, server);
  if (!t1)
  {
    return;
  }
  const QString folder = RecordingFolder(r);
  pqPipelineSource* session = this->StartSession(r, folder, server);
  if (!session)
  {
    pqApplicationCore::instance()->getObjectBuilder()->destroy(t1);
    return;
  }
  this->ShowScene(t1, session, view);
  this->Session = session;
  std::fill(std::begin(this->LastMatrix), std::end(this->LastMatrix), 0.0);
  this->LastMaps = -1;
  this->LastMosaic = nullptr;
  this->Panel->SetRunning(true);
  this->Panel->SetStatus(tr("Session starting: recording into %1").arg(folder));
}

pqPipelineSource* pqNeuroGlowDockWindow::ReadT1(const QString& path, pqServer* server)
{
  pqObjectBuilder* builder = pqApplicationCore::instance()->getObjectBuilder();
  pqPipelineSource* t1 = builder->createReader("sources", "NeuroGlowReader", { path }, server);
  vtkSMSourceProxy::SafeDownCast(t1->getProxy())->UpdatePipeline();
  if (t1->getSourceProxy()->GetDataInformation()->GetNumberOfPoints() == 0)
  {
    builder->destroy(t1);
    this->Panel->ShowError(tr("Not started: %1 is not a readable T1 (see the output messages).").arg(path));
    return nullptr;
  }
  return t1;
}

pqPipelineSource* pqNeuroGlowDockWindow::StartSession(
  const neuroglow::SessionRequest& r, const QString& folder, pqServer* server)
{
  pqObjectBuilder* builder = pqApplicationCore::instance()->getObjectBuilder();
  pqPipelineSource* session = builder->createSource("sources", "NeuroGlowSession", server);
  vtkSMProxy* proxy = session->getProxy();
  try
  {
    SetSessionProperties(proxy, r, folder);
  }
  catch (const neuroglow::InputError& e) // a series that cannot be put in the source's URI
  {
    this->Panel->ShowError(tr("Not started: %1").arg(QString::fromStdString(e.what())));
    builder->destroy(session);
    return nullptr;
  }
  vtkSMPropertyHelper(proxy, "Running").Set(1);
  proxy->UpdateVTKObjects();
  if (auto* s = ClientSide(session); !s || !s->GetRunning())
  {
    this->Panel->ShowError(tr("Not started: %1").arg(s ? s->GetLastError() : "no session source"));
    builder->destroy(session);
    return nullptr;
  }
  return session;
}

void pqNeuroGlowDockWindow::ShowScene(pqPipelineSource* t1, pqPipelineSource* session, pqView* view)
{
  // The T1 as a NeuroGlow Volume, the session's map glowing in it; the previous session's
  // scene hidden (kept in the pipeline browser, with its exports on disk).
  for (pqDataRepresentation* old : LitBy(this->Session))
  {
    vtkSMProxy* oldProxy = old->getProxy();
    vtkSMPropertyHelper(oldProxy, "Visibility").Set(0);
    oldProxy->UpdateVTKObjects();
  }
  this->ShowGlowingT1(t1, session, view);
  if (this->SubjectView)
  {
    this->ShowGlowingT1(t1, session, this->SubjectView);
    this->SubjectView->resetDisplay(); // a fixed camera starts on the whole brain; a mirrored one follows below
    this->MirroredValues.clear();
  }
  this->OperatorView = view;
  view->resetDisplay();
  view->render();
}

void pqNeuroGlowDockWindow::Stop()
{
  if (this->Session)
  {
    vtkSMProxy* proxy = this->Session->getProxy();
    vtkSMPropertyHelper(proxy, "Running").Set(0);
    proxy->UpdateVTKObjects(); // processes what is queued and writes the exports
    this->Poll();
  }
  this->Panel->SetRunning(false);
}

void pqNeuroGlowDockWindow::RecordShownCounts()
{
  // NEUROGLOW_PANEL_RECORD=FILE: each counts line the panel shows, as it changes, with the
  // monotonic time (s): what the operator saw, for tests and audits.
  static const QByteArray path = qgetenv("NEUROGLOW_PANEL_RECORD");
  const QString shown = this->Panel->ShownCounts();
  if (path.isEmpty() || shown == this->LastCounts)
  {
    return;
  }
  this->LastCounts = shown;
  QFile file(QString::fromLocal8Bit(path));
  if (file.open(QIODevice::Append | QIODevice::Text))
  {
    const double now = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    file.write(QString("%1\t%2\n").arg(now, 0, 'f', 3).arg(shown).toUtf8());
  }
}

void pqNeuroGlowDockWindow::RenderNewOwnLighting()
{
  // A NeuroGlow Volume without a session lights itself in the background: draw it when done.
  QSet<pqView*> views;
  auto* model = pqApplicationCore::instance()->getServerManagerModel();
  for (pqDataRepresentation* rep : model->findItems<pqDataRepresentation*>())
  {
    auto* composite = vtkCompositeRepresentation::SafeDownCast(rep->getProxy()->GetClientSideObject());
    auto* object =
      composite ? vtkNeuroGlowVolumeRepresentation::SafeDownCast(composite->GetActiveRepresentation()) : nullptr;
    if (object && object->GetLightingToDraw() && rep->getView())
    {
      views.insert(rep->getView());
    }
  }
  for (pqView* view : views)
  {
    view->render();
  }
}

void pqNeuroGlowDockWindow::Poll()
{
  this->RenderNewOwnLighting();
  pqPipelineSource* session = this->WatchedSession();
  vtkNeuroGlowSession* source = ClientSide(session);
  const auto status = source ? source->GetSnapshot() : nullptr;
  if (!status)
  {
    return;
  }
  if (status != this->LastStatus)
  {
    this->LastStatus = status;
    vtkSMSourceProxy::SafeDownCast(session->getProxy())->UpdatePipeline(); // the newest snapshot
    this->ShowInPanel(*status);
    this->TakeLighting(*status, session);
  }
  this->RenderSessionViews(session);
  if (status->phase == neuroglow::SessionStatus::Phase::Stopped)
  {
    this->Panel->SetRunning(false);
  }
}

void pqNeuroGlowDockWindow::ShowInPanel(const neuroglow::SessionStatus& status)
{
  neuroglow::SessionView v;
  v.phase = neuroglow::PhaseName(status.phase);
  v.step = QString::fromStdString(status.step);
  v.stepFraction = status.stepFraction;
  v.received = status.received;
  v.recorded = status.recorded;
  v.notRecorded = status.notRecorded;
  v.processed = status.processed;
  v.flagged = status.flagged;
  v.processingMs = status.lastProcessingMs;
  v.latencyMs = status.lastLatencyMs;
  v.lightFraction = status.lightFraction;
  v.glowLegend = QString::fromStdString(status.glowLegend);
  v.patientMismatch = QString::fromStdString(status.patientMismatch);
  if (status.feedback)
  {
    QStringList flags;
    for (const std::string& flag : status.feedback->flags)
    {
      flags << QString::fromStdString(flag);
    }
    const double latencyMs = 1e3 * (status.feedback->sentS - status.feedback->arrivalS);
    v.feedback = tr("%1 at acquisition %2").arg(status.feedback->value, 0, 'f', 2).arg(status.feedback->index) +
      (std::isfinite(latencyMs) ? tr(", sent %1 ms after it arrived").arg(latencyMs, 0, 'f', 0) : QString()) +
      (flags.isEmpty() ? QString() : tr(" (%1)").arg(flags.join(", ")));
  }
  for (const std::string& line : status.log)
  {
    v.log.push_back(QString::fromStdString(line));
  }
  v.logLines = status.logLines;
  this->Panel->ShowStatus(v);
  this->RecordShownCounts();
  QVector<neuroglow::MotionRow> rows;
  for (std::size_t n = 0; n < status.motion.size(); ++n)
  {
    const neuroglow::MotionEstimate& e = status.motion[n].second;
    neuroglow::MotionRow row;
    if (n < status.quality.size())
    {
      row.censored = status.quality[n].highMotion;
      row.spike = status.quality[n].spike;
    }
    for (int a = 0; a < 3; ++a)
    {
      row.t[a] = e.parameters.translationMm[a];
      row.rDeg[a] = e.parameters.rotationRad[a] * Degrees;
    }
    row.fdMm = e.fdMm;
    rows.push_back(row);
  }
  this->Panel->ShowMotion(rows, status.fdThresholdMm);
  this->ShowMosaicAndTimeCourse(status);
  this->ShowFeedback(status);
}

void pqNeuroGlowDockWindow::ShowMosaicAndTimeCourse(const neuroglow::SessionStatus& status)
{
  // The slice mosaic (a new image per map) with the followed voxel marked, and its time course.
  const auto& probe = status.probe;
  if (status.mosaic && status.mosaic.get() != this->LastMosaic)
  {
    this->LastMosaic = status.mosaic.get();
    const neuroglow::MosaicImage& m = *status.mosaic;
    const QImage image = QImage(m.rgb.data(), m.width, m.height, 3 * m.width, QImage::Format_RGB888).copy();
    std::optional<QPoint> marker;
    if (status.mosaicLayout && probe.voxel[0] >= 0)
    {
      if (const auto pixel = status.mosaicLayout->PixelAt(probe.t1WorldMm))
      {
        marker = QPoint((*pixel)[0], (*pixel)[1]);
      }
    }
    this->Panel->ShowMosaic(image, marker);
  }
  neuroglow::TimeCourseView course;
  for (std::size_t n = 0; n < probe.timeS.size(); ++n)
  {
    course.timeS.push_back(probe.timeS[n]);
    course.value.push_back(probe.value[n]);
  }
  if (!probe.timeS.empty())
  {
    const std::vector<double> weights = status.design.Weights(status.contrast);
    for (const neuroglow::DesignEvent& e : status.design.Events(probe.timeS.front(), probe.timeS.back()))
    {
      if (weights[e.condition] > 0.0)
      {
        course.task.push_back({ e.onsetS, e.onsetS + std::max(e.durationS, 1.0) });
      }
    }
  }
  if (probe.voxel[0] >= 0)
  {
    // 0 in the live map can mean "not solved: its bound is below the display threshold".
    const QString value = probe.mapExactFrom > 0.0 && std::isfinite(probe.mapExactFrom)
      ? tr("below %1").arg(probe.mapExactFrom, 0, 'f', 2)
      : QString::number(probe.mapValue, 'f', 2);
    course.caption = tr("%1 voxel (%2, %3, %4), RAS (%5, %6, %7) mm, map %8")
                       .arg(probe.picked ? tr("picked") : tr("most active"))
                       .arg(probe.voxel[0])
                       .arg(probe.voxel[1])
                       .arg(probe.voxel[2])
                       .arg(probe.t1WorldMm.x(), 0, 'f', 0)
                       .arg(probe.t1WorldMm.y(), 0, 'f', 0)
                       .arg(probe.t1WorldMm.z(), 0, 'f', 0)
                       .arg(value);
  }
  this->Panel->ShowTimeCourse(course);
}

void pqNeuroGlowDockWindow::TakeLighting(const neuroglow::SessionStatus& status, pqPipelineSource* session)
{
  // The NeuroGlow Volumes lit by this session: the matrix once co-registered, and a new
  // lighting (AL, or a map's glow), which the session publishes when it is finished.
  double matrix[16];
  bool matrixChanged = false;
  for (int n = 0; n < 16; ++n)
  {
    matrix[n] = status.fmriToT1(n / 4, n % 4);
    matrixChanged = matrixChanged || matrix[n] != this->LastMatrix[n];
  }
  std::copy(matrix, matrix + 16, this->LastMatrix);
  const bool newLight = status.light.get() != this->LastLight;
  this->LastLight = status.light.get();
  const bool newMap = status.maps != this->LastMaps || static_cast<int>(status.phase) != this->LastPhase;
  this->LastMaps = status.maps;
  this->LastPhase = static_cast<int>(status.phase);
  if (matrixChanged)
  {
    for (pqDataRepresentation* rep : LitBy(session))
    {
      vtkSMProxy* repProxy = rep->getProxy();
      vtkSMPropertyHelper(repProxy, "FmriToT1Matrix").Set(matrix, 16);
      repProxy->UpdateVTKObjects();
    }
  }
  this->RenderPending = this->RenderPending || newMap || newLight || matrixChanged;
}

void pqNeuroGlowDockWindow::RenderSessionViews(pqPipelineSource* session)
{
  // At most half of the machine for drawing: on a software renderer (llvmpipe) a frame takes
  // about a second of both cores, and processing must keep up with the scanner. So the next
  // frame waits at least as long as the last took; the newest lighting is drawn then. With a
  // GPU a frame takes milliseconds and this never waits.
  using Clock = std::chrono::steady_clock;
  if (!this->RenderPending || Clock::now() - this->LastRenderEnd < this->LastRenderTook)
  {
    return;
  }
  this->RenderPending = false;
  QSet<pqView*> views;
  for (pqDataRepresentation* rep : LitBy(session))
  {
    views.insert(rep->getView());
  }
  // The source's output changed without a property change: tell the server manager, so
  // that its consumers re-execute (MarkDirtyFromProducer) and the views update, then draw now.
  session->getProxy()->MarkDirty(session->getProxy());
  const Clock::time_point start = Clock::now();
  for (pqView* view : views)
  {
    if (view)
    {
      view->forceRender();
    }
  }
  this->LastRenderEnd = Clock::now();
  this->LastRenderTook = this->LastRenderEnd - start;
}
