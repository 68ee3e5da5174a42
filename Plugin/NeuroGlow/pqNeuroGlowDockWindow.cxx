#include "pqNeuroGlowDockWindow.h"

#include "DicomIdentity.h"
#include "FolderSource.h"
#include "InputError.h"
#include "LiveSession.h"
#include "PanelDesign.h"
#include "SessionOptions.h"
#include "SessionPanel.h"
#include "SessionProxyOutputs.h"
#include "SubjectDisplay.h"
#include "vtkNeuroGlowRenderingInformation.h"

#include <pqActiveObjects.h>
#include <pqApplicationCore.h>
#include <pqDataRepresentation.h>
#include <pqEventDispatcher.h>
#include <pqObjectBuilder.h>
#include <pqPipelineSource.h>
#include <pqRenderView.h>
#include <pqServer.h>
#include <pqServerManagerModel.h>
#include <pqServerResource.h>
#include <pqView.h>
#include <vtkDataArray.h>
#include <vtkDataObject.h>
#include <vtkFieldData.h>
#include <vtkImageData.h>
#include <vtkPVDataInformation.h>
#include <vtkPVSession.h>
#include <vtkPointData.h>
#include <vtkStringArray.h>
#include <vtkTable.h>
#include <vtkUnsignedCharArray.h>
#include <vtkSMPVRepresentationProxy.h>
#include <vtkSMProperty.h>
#include <vtkSMPropertyHelper.h>
#include <vtkSMSourceProxy.h>
#include <vtkSMTransferFunctionManager.h>
#include <vtkSMTransferFunctionPresets.h>
#include <vtkSMTransferFunctionProxy.h>
#include <vtkSMSession.h>
#include <vtkSMSessionClient.h>
#include <vtkSMSessionProxyManager.h>
#include <vtkSMRenderViewProxy.h>
#include <vtkSMViewLayoutProxy.h>
#include <vtkSMViewProxy.h>

#include <QDateTime>
#include <QFile>
#include <QImage>
#include <QDir>
#include <QScopedValueRollback>
#include <QSet>
#include <QTimer>

#include <chrono>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <vector>

namespace
{
constexpr double Degrees = 180.0 / 3.14159265358979323846;
// What the subject's camera takes from the operator's in "mirror my camera".
constexpr const char* MirroredCamera[] = { "CameraPosition", "CameraFocalPoint", "CameraViewUp", "CameraViewAngle",
  "CameraParallelScale" };

// The session's status as delivered to the client (SessionProxyOutputs): a column's value in
// the one-row status table (numbers: StatusNumber), or a field data array of it.
QString Text(vtkTable* table, const char* name)
{
  vtkAbstractArray* column = table ? table->GetColumnByName(name) : nullptr;
  return column && column->GetNumberOfTuples() > 0 ? QString::fromStdString(column->GetVariantValue(0).ToString())
                                                   : QString();
}

std::vector<double> Field(vtkTable* table, const char* name)
{
  vtkDataArray* a = table ? table->GetFieldData()->GetArray(name) : nullptr;
  std::vector<double> values;
  for (vtkIdType n = 0; a && n < a->GetNumberOfTuples(); ++n)
  {
    values.push_back(a->GetTuple1(n));
  }
  return values;
}

QStringList FieldText(vtkTable* table, const char* name)
{
  auto* a = table ? vtkStringArray::SafeDownCast(table->GetFieldData()->GetAbstractArray(name)) : nullptr;
  QStringList lines;
  for (vtkIdType n = 0; a && n < a->GetNumberOfValues(); ++n)
  {
    lines << QString::fromStdString(a->GetValue(n));
  }
  return lines;
}

// True while ParaView waits on a server: its progress events run the Qt event loop, and a
// timer's request sent then would interleave with the pending reply (the client aborts on the
// wrong tag). The next tick does the work instead.
bool ServerBusy()
{
  pqServer* server = pqActiveObjects::instance().activeServer();
  vtkSMSession* session = server ? server->session() : nullptr;
  if (!session)
  {
    return false;
  }
  auto* client = vtkSMSessionClient::SafeDownCast(session);
  return session->GetPendingProgress() || (client && !client->IsNotBusy());
}

bool IsSession(pqPipelineSource* source)
{
  return source && source->getProxy()->GetXMLName() == std::string("NeuroGlowSession");
}

bool IsRunningSession(pqPipelineSource* source)
{
  return IsSession(source) && SessionProxyOutputs(vtkSMSourceProxy::SafeDownCast(source->getProxy())).Running();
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
  if (const std::vector<double> matrix =
        Field(this->Outputs && session == this->Session ? this->Outputs->Status() : nullptr, "fmri_to_t1");
      matrix.size() == 16)
  {
    vtkSMPropertyHelper(repProxy, "FmriToT1Matrix").Set(matrix.data(), 16);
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
  this->ShowFeedback();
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
  if (!this->Subject || !this->Subject->isVisible() || ServerBusy())
  {
    return;
  }
  // Read from the session's process each time: the cue runs on its acquisition clock.
  const int cue = this->Outputs && this->CueShown ? this->Outputs->Cue() : 0;
  this->Subject->SetCue(cue == 1 ? neuroglow::SubjectCue::Task
      : cue == 2                 ? neuroglow::SubjectCue::Rest
                                 : neuroglow::SubjectCue::None);
}

void pqNeuroGlowDockWindow::ShowFeedback()
{
  if (!this->Subject)
  {
    return;
  }
  vtkTable* status = this->Outputs ? this->Outputs->Status() : nullptr;
  if (!this->Thermometer.shown || StatusNumber(status, "feedback_index", -1.0) < 0.0)
  {
    this->Subject->SetFeedback(std::nullopt);
    return;
  }
  neuroglow::FeedbackBar bar;
  bar.value = StatusNumber(status, "feedback_value");
  bar.low = this->Thermometer.low;
  bar.high = this->Thermometer.high;
  bar.target = this->Thermometer.target;
  bar.held = !std::isfinite(StatusNumber(status, "feedback_raw")); // censored, spike, missing: the last value again
  this->Subject->SetFeedback(bar);
}

void pqNeuroGlowDockWindow::FollowVoxel(QPoint pixel)
{
  if (!this->Session)
  {
    return;
  }
  // The session's process knows the mosaic's layout: it follows the voxel under the pixel, or
  // the peak again for a click between the slices.
  vtkSMProxy* proxy = this->Session->getProxy();
  const int xy[2] = { pixel.x(), pixel.y() };
  vtkSMPropertyHelper(proxy, "FollowMosaicPixel").Set(xy, 2);
  proxy->UpdateVTKObjects();
  this->LastVersion = -1; // show the new voxel's marker and time course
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
    if (IsRunningSession(source))
    {
      this->Session = source; // one a script started (the live demo): followed, and Stop stops it
      this->Follow(source);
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
  // Connected to a pvserver, the folders are the server's: the session makes them there.
  if (!server->isRemote() && !QDir(r.outputFolder).exists() && !QDir().mkpath(r.outputFolder))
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
  this->Panel->SetRunning(true);
  this->Panel->SetStatus(server->isRemote()
      ? tr("Session starting on the server %1: recording into %2 on its disk").arg(server->getResource().host(), folder)
      : tr("Session starting: recording into %1").arg(folder));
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
  this->Follow(session);
  if (!this->Outputs->Running())
  {
    this->Panel->ShowError(tr("Not started: %1").arg(QString::fromStdString(this->Outputs->LastError())));
    this->Outputs.reset();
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
  // Asked through its information property, so that a server's representation answers too
  // (each ask is a round trip there: four times a second is soon enough for a lighting that
  // takes seconds).
  using Clock = std::chrono::steady_clock;
  if (Clock::now() - this->LastOwnLightingAsk < std::chrono::milliseconds(250))
  {
    return;
  }
  this->LastOwnLightingAsk = Clock::now();
  QSet<pqView*> views;
  auto* model = pqApplicationCore::instance()->getServerManagerModel();
  for (pqDataRepresentation* rep : model->findItems<pqDataRepresentation*>())
  {
    vtkSMProxy* repProxy = rep->getProxy();
    if (!rep->getView() || !repProxy->GetProperty("Representation") ||
      vtkSMPropertyHelper(repProxy, "Representation").GetAsString() != std::string("NeuroGlow Volume"))
    {
      continue;
    }
    // Gathered from the processes that draw: the representation's information properties
    // would be answered by its client-side copy, which holds no lighting on a pvserver.
    vtkNew<vtkNeuroGlowRenderingInformation> info;
    repProxy->GatherInformation(info, vtkPVSession::RENDER_SERVER);
    this->ShowRenderingNote(QString::fromUtf8(info->GetRenderingNote()));
    if (info->GetLightingToDraw() != 0)
    {
      views.insert(rep->getView());
    }
  }
  for (pqView* view : views)
  {
    view->render();
  }
}

void pqNeuroGlowDockWindow::ShowRenderingNote(const QString& note)
{
  // How an MPI pvserver draws the glow (the first process, whole), or why it cannot (loudly):
  // said once, not per poll.
  if (!note.isEmpty() && note != this->LastRenderingNote)
  {
    const QString line = tr("NeuroGlow Volume %1").arg(note);
    note.contains("not drawn") ? this->Panel->ShowError(line) : this->Panel->ShowNote(line);
  }
  this->LastRenderingNote = note;
}

void pqNeuroGlowDockWindow::Poll()
{
  if (ServerBusy() || this->Polling) // a poll from inside a poll's own wait for the server
  {
    return;
  }
  const QScopedValueRollback<bool> polling(this->Polling, true);
  this->RenderNewOwnLighting();
  pqPipelineSource* session = this->WatchedSession();
  if (!session || !this->Outputs)
  {
    return;
  }
  // One round trip when nothing changed; on a new snapshot the session's outputs are updated
  // (the views' map too) and its status, motion and (when new) mosaic delivered to the panel.
  const int version = this->Outputs->SnapshotVersion();
  if (version != this->LastVersion)
  {
    this->LastVersion = version;
    this->Outputs->Fetch();
    vtkTable* status = this->Outputs->Status();
    if (!status || Text(status, "phase").isEmpty())
    {
      return;
    }
    this->ShowInPanel(status, this->Outputs->Motion());
    this->TakeLighting(status, session);
  }
  this->RenderSessionViews(session);
  if (Text(this->Outputs->Status(), "phase") == neuroglow::PhaseName(neuroglow::SessionStatus::Phase::Stopped))
  {
    this->Panel->SetRunning(false);
  }
}

void pqNeuroGlowDockWindow::ShowInPanel(vtkTable* status, vtkTable* motion)
{
  neuroglow::SessionView v;
  v.phase = Text(status, "phase");
  v.step = Text(status, "step");
  v.stepFraction = StatusNumber(status, "step_fraction");
  v.received = static_cast<long>(StatusNumber(status, "received"));
  v.recorded = static_cast<long>(StatusNumber(status, "recorded"));
  v.notRecorded = static_cast<long>(StatusNumber(status, "not_recorded"));
  v.processed = static_cast<long>(StatusNumber(status, "processed"));
  v.flagged = static_cast<long>(StatusNumber(status, "flagged"));
  v.processingMs = StatusNumber(status, "processing_ms");
  v.latencyMs = StatusNumber(status, "latency_ms");
  v.lightFraction = StatusNumber(status, "light_fraction", 1.0);
  v.glowLegend = Text(status, "glow_legend");
  v.patientMismatch = Text(status, "patient_mismatch");
  if (const long index = static_cast<long>(StatusNumber(status, "feedback_index", -1.0)); index >= 0)
  {
    const QString flags = Text(status, "feedback_flags");
    const double latencyMs = StatusNumber(status, "feedback_latency_ms", std::nan(""));
    v.feedback = tr("%1 at acquisition %2").arg(StatusNumber(status, "feedback_value"), 0, 'f', 2).arg(index) +
      (std::isfinite(latencyMs) ? tr(", sent %1 ms after it arrived").arg(latencyMs, 0, 'f', 0) : QString()) +
      (flags.isEmpty() ? QString() : tr(" (%1)").arg(QString(flags).replace(",", ", ")));
  }
  for (const QString& line : FieldText(status, "log"))
  {
    v.log.push_back(line);
  }
  v.logLines = static_cast<long>(StatusNumber(status, "log_lines"));
  this->Panel->ShowStatus(v);
  this->RecordShownCounts();
  QVector<neuroglow::MotionRow> rows;
  for (vtkIdType n = 0; motion && n < motion->GetNumberOfRows(); ++n)
  {
    auto value = [&](const char* name) { return motion->GetValueByName(n, name).ToDouble(); };
    neuroglow::MotionRow row;
    row.censored = value("censored") != 0.0;
    row.spike = value("spike") != 0.0;
    const char* translations[] = { "tx_mm", "ty_mm", "tz_mm" };
    const char* rotations[] = { "rx_rad", "ry_rad", "rz_rad" };
    for (int a = 0; a < 3; ++a)
    {
      row.t[a] = value(translations[a]);
      row.rDeg[a] = value(rotations[a]) * Degrees;
    }
    row.fdMm = value("fd_mm");
    rows.push_back(row);
  }
  this->Panel->ShowMotion(rows, StatusNumber(status, "fd_threshold_mm", 0.9));
  this->ShowMosaicAndTimeCourse(status);
  this->ShowFeedback();
}

void pqNeuroGlowDockWindow::ShowMosaicAndTimeCourse(vtkTable* status)
{
  // The slice mosaic (a new image per map) with the followed voxel marked, and its time course.
  vtkImageData* mosaic = this->Outputs->Mosaic();
  auto* rgb = mosaic ? vtkUnsignedCharArray::SafeDownCast(mosaic->GetPointData()->GetScalars()) : nullptr;
  const QPoint markerAt(
    static_cast<int>(StatusNumber(status, "marker_x", -1)), static_cast<int>(StatusNumber(status, "marker_y", -1)));
  if (rgb && rgb->GetNumberOfComponents() == 3 && (this->Outputs->NewMosaic() || markerAt != this->LastMarker))
  {
    this->LastMarker = markerAt;
    int dims[3];
    mosaic->GetDimensions(dims);
    QImage image(dims[0], dims[1], QImage::Format_RGB888);
    for (int y = 0; y < dims[1]; ++y) // VTK's rows run from the bottom, the picture's from the top
    {
      std::memcpy(image.scanLine(y), rgb->GetPointer(3 * static_cast<vtkIdType>(dims[0]) * (dims[1] - 1 - y)),
        3 * static_cast<std::size_t>(dims[0]));
    }
    std::optional<QPoint> marker;
    if (markerAt.x() >= 0)
    {
      marker = markerAt;
    }
    this->Panel->ShowMosaic(image, marker);
  }
  neuroglow::TimeCourseView course;
  const std::vector<double> timeS = Field(status, "probe_time_s"), value = Field(status, "probe_value");
  for (std::size_t n = 0; n < timeS.size() && n < value.size(); ++n)
  {
    course.timeS.push_back(timeS[n]);
    course.value.push_back(value[n]);
  }
  const std::vector<double> onsets = Field(status, "task_onset_s"), offsets = Field(status, "task_offset_s");
  for (std::size_t n = 0; n < onsets.size() && n < offsets.size(); ++n)
  {
    course.task.push_back({ onsets[n], offsets[n] });
  }
  if (StatusNumber(status, "probe_i", -1.0) >= 0.0)
  {
    // 0 in the live map can mean "not solved: its bound is below the display threshold".
    const double exactFrom = StatusNumber(status, "probe_exact_from");
    const QString mapValue = exactFrom > 0.0 && std::isfinite(exactFrom)
      ? tr("below %1").arg(exactFrom, 0, 'f', 2)
      : QString::number(StatusNumber(status, "probe_map"), 'f', 2);
    course.caption = tr("%1 voxel (%2, %3, %4), RAS (%5, %6, %7) mm, map %8")
                       .arg(StatusNumber(status, "probe_picked") != 0.0 ? tr("picked") : tr("most active"))
                       .arg(StatusNumber(status, "probe_i"))
                       .arg(StatusNumber(status, "probe_j"))
                       .arg(StatusNumber(status, "probe_k"))
                       .arg(StatusNumber(status, "probe_x_mm"), 0, 'f', 0)
                       .arg(StatusNumber(status, "probe_y_mm"), 0, 'f', 0)
                       .arg(StatusNumber(status, "probe_z_mm"), 0, 'f', 0)
                       .arg(mapValue);
  }
  this->Panel->ShowTimeCourse(course);
}

void pqNeuroGlowDockWindow::TakeLighting(vtkTable* status, pqPipelineSource* session)
{
  // The NeuroGlow Volumes lit by this session: the matrix once co-registered, and a new
  // lighting (AL, or a map's glow), which the session publishes when it is finished.
  const std::vector<double> matrix = Field(status, "fmri_to_t1");
  const bool matrixChanged = matrix.size() == 16 && !std::equal(matrix.begin(), matrix.end(), this->LastMatrix);
  if (matrixChanged)
  {
    std::copy(matrix.begin(), matrix.end(), this->LastMatrix);
  }
  const double light = StatusNumber(status, "light_version") + 1e6 * StatusNumber(status, "lit_map");
  const bool newLight = light != this->LastLight;
  this->LastLight = light;
  const long maps = static_cast<long>(StatusNumber(status, "maps"));
  const QString phase = Text(status, "phase");
  const bool newMap = maps != this->LastMaps || phase != this->LastPhase;
  this->LastMaps = maps;
  this->LastPhase = phase;
  if (matrixChanged)
  {
    for (pqDataRepresentation* rep : LitBy(session))
    {
      vtkSMProxy* repProxy = rep->getProxy();
      vtkSMPropertyHelper(repProxy, "FmriToT1Matrix").Set(matrix.data(), 16);
      repProxy->UpdateVTKObjects();
    }
  }
  this->RenderPending = this->RenderPending || newMap || newLight || matrixChanged;
}

void pqNeuroGlowDockWindow::Follow(pqPipelineSource* session)
{
  this->Outputs = std::make_unique<SessionProxyOutputs>(vtkSMSourceProxy::SafeDownCast(session->getProxy()));
  this->LastVersion = -1;
  this->LastMarker = QPoint(-2, -2);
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
