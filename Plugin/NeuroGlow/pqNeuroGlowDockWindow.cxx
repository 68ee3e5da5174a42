#include "pqNeuroGlowDockWindow.h"

#include "LiveSession.h"
#include "SessionPanel.h"
#include "vtkNeuroGlowSession.h"

#include <pqActiveObjects.h>
#include <pqApplicationCore.h>
#include <pqDataRepresentation.h>
#include <pqObjectBuilder.h>
#include <pqPipelineSource.h>
#include <pqServerManagerModel.h>
#include <pqView.h>
#include <vtkDataObject.h>
#include <vtkPVDataInformation.h>
#include <vtkSMPVRepresentationProxy.h>
#include <vtkSMPropertyHelper.h>
#include <vtkSMSourceProxy.h>
#include <vtkSMTransferFunctionManager.h>
#include <vtkSMTransferFunctionPresets.h>
#include <vtkSMTransferFunctionProxy.h>
#include <vtkSMSessionProxyManager.h>
#include <vtkSMViewProxy.h>

#include <QDateTime>
#include <QDir>
#include <QSet>
#include <QTimer>

#include <cmath>

namespace
{
constexpr double Degrees = 180.0 / 3.14159265358979323846;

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
} // namespace

pqNeuroGlowDockWindow::pqNeuroGlowDockWindow(QWidget* parent)
  : Superclass(parent)
  , Panel(new neuroglow::SessionPanel(this))
  , Timer(new QTimer(this))
{
  this->setWindowTitle(tr("Real-time fMRI"));
  this->setWidget(this->Panel);
  connect(this->Panel, &neuroglow::SessionPanel::StartRequested, this, &pqNeuroGlowDockWindow::Start);
  connect(this->Panel, &neuroglow::SessionPanel::StopRequested, this, &pqNeuroGlowDockWindow::Stop);
  connect(this->Timer, &QTimer::timeout, this, &pqNeuroGlowDockWindow::Poll);
  this->Timer->start(250);
}

pqNeuroGlowDockWindow::~pqNeuroGlowDockWindow() = default;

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
  pqObjectBuilder* builder = pqApplicationCore::instance()->getObjectBuilder();
  pqPipelineSource* t1 = builder->createReader("sources", "NeuroGlowReader", { r.t1 }, server);
  vtkSMSourceProxy::SafeDownCast(t1->getProxy())->UpdatePipeline();
  if (t1->getSourceProxy()->GetDataInformation()->GetNumberOfPoints() == 0)
  {
    builder->destroy(t1);
    this->Panel->ShowError(tr("Not started: %1 is not a readable T1 (see the output messages).").arg(r.t1));
    return;
  }
  pqPipelineSource* session = builder->createSource("sources", "NeuroGlowSession", server);
  vtkSMProxy* proxy = session->getProxy();
  vtkSMPropertyHelper(proxy, "Source").Set(r.source.toUtf8().constData());
  vtkSMPropertyHelper(proxy, "T1FileName").Set(r.t1.toUtf8().constData());
  // The session folder holds one session: each start records into a new subfolder.
  const QString folder = QDir(r.outputFolder).filePath(
    QStringLiteral("session-%1").arg(QDateTime::currentDateTime().toString("yyyyMMdd-HHmmss")));
  vtkSMPropertyHelper(proxy, "OutputFolder").Set(folder.toUtf8().constData());
  vtkSMPropertyHelper(proxy, "Period").Set(r.periodS);
  vtkSMPropertyHelper(proxy, "Window").Set(r.windowS);
  vtkSMPropertyHelper(proxy, "Method").Set(r.glm ? 1 : 0);
  vtkSMPropertyHelper(proxy, "TaskFirst").Set(r.taskFirst ? 1 : 0);
  vtkSMPropertyHelper(proxy, "Illumination").Set(0); // the view's glow mapper lights the map itself
  proxy->UpdateVTKObjects();
  vtkSMPropertyHelper(proxy, "Running").Set(1);
  proxy->UpdateVTKObjects();
  if (auto* s = ClientSide(session); !s || !s->GetRunning())
  {
    this->Panel->ShowError(tr("Not started: %1").arg(s ? s->GetLastError() : "no session source"));
    builder->destroy(session);
    builder->destroy(t1);
    return;
  }

  // The scene: the T1 as a NeuroGlow Volume, the session's map glowing in it.
  pqDataRepresentation* rep = builder->createDataRepresentation(t1->getOutputPort(0), view);
  vtkSMProxy* repProxy = rep->getProxy();
  vtkSMPVRepresentationProxy::SafeDownCast(repProxy)->SetRepresentationType("NeuroGlow Volume");
  vtkSMPVRepresentationProxy::SetScalarColoring(repProxy, "intensity", vtkDataObject::POINT);
  vtkNew<vtkSMTransferFunctionManager> functions;
  vtkSMSessionProxyManager* pxm = proxy->GetSessionProxyManager();
  ApplyPreset(functions->GetColorTransferFunction("intensity", pxm),
    functions->GetOpacityTransferFunction("intensity", pxm), "T1Brain.json", "NeuroGlow T1 Brain");
  vtkSMProxy* emission = functions->GetColorTransferFunction("NeuroGlowEmission", pxm);
  ApplyPreset(emission, functions->GetOpacityTransferFunction("NeuroGlowEmission", pxm), "EmissionRamp.json",
    "NeuroGlow Emission");
  vtkSMPropertyHelper(repProxy, "ScalarOpacityUnitDistance").Set(1.0);
  vtkSMPropertyHelper(repProxy, "Activity").Set(proxy, 0);
  vtkSMPropertyHelper(repProxy, "EmissionLookupTable").Set(emission);
  repProxy->UpdateVTKObjects();
  view->resetDisplay();
  view->render();
  this->Session = session;
  std::fill(std::begin(this->LastMatrix), std::end(this->LastMatrix), 0.0);
  this->LastMaps = -1;
  this->Panel->SetRunning(true);
  this->Panel->SetStatus(tr("Session starting: recording into %1").arg(folder));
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

void pqNeuroGlowDockWindow::Poll()
{
  pqPipelineSource* session = this->WatchedSession();
  vtkNeuroGlowSession* source = ClientSide(session);
  const auto status = source ? source->GetSnapshot() : nullptr;
  if (!status)
  {
    return;
  }
  vtkSMSourceProxy::SafeDownCast(session->getProxy())->UpdatePipeline(); // the newest snapshot
  neuroglow::SessionView v;
  v.phase = neuroglow::PhaseName(status->phase);
  v.step = QString::fromStdString(status->step);
  v.stepFraction = status->stepFraction;
  v.received = status->received;
  v.recorded = status->recorded;
  v.notRecorded = status->notRecorded;
  v.processed = status->processed;
  v.flagged = status->flagged;
  v.processingMs = status->lastProcessingMs;
  v.latencyMs = status->lastLatencyMs;
  for (const std::string& line : status->log)
  {
    v.log.push_back(QString::fromStdString(line));
  }
  v.logLines = status->logLines;
  this->Panel->ShowStatus(v);
  QVector<neuroglow::MotionRow> rows;
  for (const auto& [index, e] : status->motion)
  {
    neuroglow::MotionRow row;
    for (int a = 0; a < 3; ++a)
    {
      row.t[a] = e.parameters.translationMm[a];
      row.rDeg[a] = e.parameters.rotationRad[a] * Degrees;
    }
    row.fdMm = e.fdMm;
    rows.push_back(row);
  }
  this->Panel->ShowMotion(rows);
  // The NeuroGlow Volumes lit by this session: the matrix once co-registered, the new map.
  double matrix[16];
  bool matrixChanged = false;
  for (int n = 0; n < 16; ++n)
  {
    matrix[n] = status->fmriToT1(n / 4, n % 4);
    matrixChanged = matrixChanged || matrix[n] != this->LastMatrix[n];
  }
  std::copy(matrix, matrix + 16, this->LastMatrix);
  const bool newMap = status->maps != this->LastMaps || static_cast<int>(status->phase) != this->LastPhase;
  this->LastMaps = status->maps;
  this->LastPhase = static_cast<int>(status->phase);
  if (newMap || matrixChanged)
  {
    QSet<pqView*> views;
    auto* model = pqApplicationCore::instance()->getServerManagerModel();
    for (pqDataRepresentation* rep : model->findItems<pqDataRepresentation*>())
    {
      vtkSMProxy* repProxy = rep->getProxy();
      if (!repProxy->GetProperty("Activity") ||
        vtkSMPropertyHelper(repProxy, "Activity").GetAsProxy() != session->getProxy())
      {
        continue;
      }
      if (matrixChanged)
      {
        vtkSMPropertyHelper(repProxy, "FmriToT1Matrix").Set(matrix, 16);
        repProxy->UpdateVTKObjects();
      }
      views.insert(rep->getView());
    }
    // The source's output changed without a property change: tell the server manager, so
    // that its consumers re-execute (MarkDirtyFromProducer) and the views update, then draw now.
    session->getProxy()->MarkDirty(session->getProxy());
    for (pqView* view : views)
    {
      if (view)
      {
        view->forceRender();
      }
    }
  }
  if (status->phase == neuroglow::SessionStatus::Phase::Stopped)
  {
    this->Panel->SetRunning(false);
  }
}
