#include "vtkNeuroGlowSession.h"

#include "DesignFiles.h"
#include "GlowLight.h"
#include "InputError.h"
#include "LiveSession.h"
#include "ParallelBackend.h"
#include "VolumeImageData.h"
#include "vtkNeuroGlowMap.h"

#include "vtkDemandDrivenPipeline.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkStringArray.h"
#include "vtkTable.h"

vtkStandardNewMacro(vtkNeuroGlowSession);

vtkNeuroGlowSession::vtkNeuroGlowSession()
{
  neuroglow::EnableParallelBackend(); // ParaView's VTK runs vtkSMPTools on one core by default
  this->SetNumberOfInputPorts(0);
  this->SetNumberOfOutputPorts(3);
}

vtkNeuroGlowSession::~vtkNeuroGlowSession()
{
  this->SetRunning(0);
}

void vtkNeuroGlowSession::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Source: " << this->Source << "\n" << indent << "Running: " << this->Running << "\n";
}

int vtkNeuroGlowSession::FillOutputPortInformation(int port, vtkInformation* info)
{
  info->Set(vtkDataObject::DATA_TYPE_NAME(), port == 0 ? "vtkImageData" : "vtkTable");
  return 1;
}

void vtkNeuroGlowSession::SetRunning(int running)
{
  running = running ? 1 : 0;
  if (running == this->Running)
  {
    return;
  }
  if (!running)
  {
    if (this->Session)
    {
      this->Session->Stop(); // writes the exports; the last snapshot stays readable
    }
    this->Running = 0;
    this->Modified();
    return;
  }
  try
  {
    neuroglow::SessionSettings s;
    s.t1Path = this->T1FileName;
    s.t1TransferFunction = std::string(NEUROGLOW_PRESET_DIR) + "/T1Brain.json";
    s.emissionTransferFunction = std::string(NEUROGLOW_PRESET_DIR) + "/EmissionRamp.json";
    s.illumination = this->Illumination != 0;
    s.glowThreshold = neuroglow::ChooseGlowThreshold(this->ShowAbove, this->PBelow, this->Fdr);
    if (this->CensorFd > 0.0)
    {
      s.censorHighMotion = true;
      s.motion.fdThresholdMm = this->CensorFd;
    }
    s.activity.method = this->Method == 1 ? neuroglow::ActivityMethod::Glm : neuroglow::ActivityMethod::Cca;
    s.activity.windowS = this->Window;
    s.activity.trS = 0.0;
    s.runStartIndex = this->RunStart;
    s.triggerOffsetS = this->TriggerOffset;
    if (!(this->Period > 0.0) || !(this->Window > 0.0))
    {
      throw neuroglow::InputError("Period and Window must be positive seconds");
    }
    s.activity.design = this->EventsFile.empty()
      ? neuroglow::TaskDesign::Periodic({ this->Period, 0.5 * this->Period, this->TaskFirst != 0 })
      : neuroglow::ReadDesign(this->EventsFile, 0.0);
    s.activity.contrast = s.activity.design.Contrast(this->Contrast);
    if (this->OutputFolder.empty())
    {
      throw neuroglow::InputError("no output folder for the session");
    }
    this->Session.reset(); // a stopped session's snapshot goes with it
    this->Session = std::make_unique<neuroglow::LiveSession>(s, this->Source, this->OutputFolder,
      this->Resume ? neuroglow::RecordingStart::Resume : neuroglow::RecordingStart::New);
    this->Session->Start();
    this->LastError.clear();
    this->Running = 1;
  }
  catch (const std::exception& e)
  {
    this->Session.reset(); // nothing started: the status says why
    this->Seen.reset();
    this->LastError = e.what();
    vtkErrorMacro(<< "NeuroGlow session not started: " << e.what());
  }
  this->Modified();
}

std::shared_ptr<const neuroglow::SessionStatus> vtkNeuroGlowSession::GetSnapshot() const
{
  return this->Session ? this->Session->Status() : nullptr;
}

void vtkNeuroGlowSession::FollowVoxelAt(double x, double y, double z)
{
  if (this->Session)
  {
    this->Session->SetProbe(Eigen::Vector3d(x, y, z));
  }
}

void vtkNeuroGlowSession::FollowPeak()
{
  if (this->Session)
  {
    this->Session->SetProbe(std::nullopt);
  }
}

bool vtkNeuroGlowSession::IsDrained() const
{
  return this->Session && this->Session->Drained();
}

vtkMTimeType vtkNeuroGlowSession::GetMTime()
{
  // A new snapshot is a change of this source's output: the next update re-executes. So is
  // the end of a finite source: it comes with no snapshot of its own (a resumed replay's
  // last volumes are ones recorded before, which change nothing), and the status's
  // "drained" must not wait for a snapshot that may never come.
  if (this->Session)
  {
    auto status = this->Session->Status();
    const bool drained = this->IsDrained();
    if (status != this->Seen || drained != this->SeenDrained)
    {
      this->Seen = std::move(status);
      this->SeenDrained = drained;
      this->SnapshotTime.Modified();
    }
  }
  return std::max(this->Superclass::GetMTime(), this->SnapshotTime.GetMTime());
}

vtkTypeBool vtkNeuroGlowSession::ProcessRequest(
  vtkInformation* request, vtkInformationVector** inputs, vtkInformationVector* outputs)
{
  if (request->Has(vtkDemandDrivenPipeline::REQUEST_DATA_OBJECT()))
  {
    // Output 0 is an image that also carries the map's lighting (vtkNeuroGlowMap).
    vtkInformation* info = outputs->GetInformationObject(0);
    if (!vtkNeuroGlowMap::SafeDownCast(info->Get(vtkDataObject::DATA_OBJECT())))
    {
      vtkNew<vtkNeuroGlowMap> map;
      info->Set(vtkDataObject::DATA_OBJECT(), map);
    }
    return 1; // the tables of outputs 1 and 2 are made by the executive from their type names
  }
  if (request->Has(vtkStreamingDemandDrivenPipeline::REQUEST_INFORMATION()))
  {
    int extent[6] = { 0, -1, 0, -1, 0, -1 };
    if (this->Seen && this->Seen->shown)
    {
      const auto& d = this->Seen->shown->GetGeometry().dims;
      extent[1] = d[0] - 1;
      extent[3] = d[1] - 1;
      extent[5] = d[2] - 1;
    }
    outputs->GetInformationObject(0)->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent, 6);
    return 1;
  }
  if (request->Has(vtkDemandDrivenPipeline::REQUEST_DATA()))
  {
    return this->RequestData(outputs);
  }
  return this->Superclass::ProcessRequest(request, inputs, outputs);
}

int vtkNeuroGlowSession::RequestData(vtkInformationVector* outputs)
{
  const auto status = this->Seen;
  auto* image = vtkNeuroGlowMap::SafeDownCast(vtkImageData::GetData(outputs, 0));
  auto* motion = vtkTable::GetData(outputs, 1);
  auto* table = vtkTable::GetData(outputs, 2);
  if (!image)
  {
    vtkErrorMacro(<< "NeuroGlow session: output 0 is not a vtkNeuroGlowMap");
    return 0;
  }
  image->Initialize();
  motion->Initialize();
  table->Initialize();
  if (status && status->shown)
  {
    neuroglow::ToImageData(*status->shown, "activity", image);
    if (status->map)
    {
      vtkSmartPointer<vtkImageData> p = neuroglow::ToImageData(status->map->pvalue, "pvalue");
      image->GetPointData()->AddArray(p->GetPointData()->GetArray("pvalue"));
    }
    image->GetPointData()->SetActiveScalars("activity");
    vtkNew<vtkDoubleArray> matrix; // fMRI world -> T1 world, row-major, for the representation
    matrix->SetName("fmri_to_t1");
    for (int r = 0; r < 4; ++r)
    {
      for (int c = 0; c < 4; ++c)
      {
        matrix->InsertNextValue(status->fmriToT1(r, c));
      }
    }
    image->GetFieldData()->AddArray(matrix);
  }
  if (status && image)
  {
    image->SetLight(status->light); // the views draw the session's lighting, not their own
  }
  // Motion table, one row per processed volume.
  const char* names[] = { "acquisition", "volumes_since_first", "tx_mm", "ty_mm", "tz_mm", "rx_rad", "ry_rad", "rz_rad",
    "fd_mm" };
  std::vector<vtkSmartPointer<vtkDoubleArray>> columns;
  for (const char* name : names)
  {
    columns.push_back(vtkSmartPointer<vtkDoubleArray>::New());
    columns.back()->SetName(name);
    motion->AddColumn(columns.back());
  }
  vtkNew<vtkStringArray> flags;
  flags->SetName("flags");
  motion->AddColumn(flags);
  if (status)
  {
    for (const auto& [index, e] : status->motion)
    {
      const auto& r = e.parameters;
      const double values[] = { double(index), double(index - status->motion.front().first), r.translationMm[0],
        r.translationMm[1], r.translationMm[2], r.rotationRad[0], r.rotationRad[1], r.rotationRad[2], e.fdMm };
      for (std::size_t c = 0; c < columns.size(); ++c)
      {
        columns[c]->InsertNextValue(values[c]);
      }
      flags->InsertNextValue(neuroglow::MotionFlagNames(e.flags));
    }
  }
  // Status, one row.
  auto addNumber = [&](const char* name, double value) {
    vtkNew<vtkDoubleArray> a;
    a->SetName(name);
    a->InsertNextValue(value);
    table->AddColumn(a);
  };
  auto addText = [&](const char* name, const std::string& value) {
    vtkNew<vtkStringArray> a;
    a->SetName(name);
    a->InsertNextValue(value);
    table->AddColumn(a);
  };
  if (status && this->Session)
  {
    addText("phase", neuroglow::PhaseName(status->phase));
    addText("step", status->step);
    addNumber("step_fraction", status->stepFraction);
    addNumber("received", status->received);
    addNumber("recorded", status->recorded);
    addNumber("not_recorded", status->notRecorded);
    addNumber("processed", status->processed);
    addNumber("skipped", status->skipped);
    addNumber("flagged", status->flagged);
    addNumber("maps", status->maps);
    addNumber("queued", status->queued);
    addNumber("refilled", status->refilled);
    addNumber("processing_ms", status->lastProcessingMs);
    addNumber("latency_ms", status->lastLatencyMs); // arrival -> displayed, the last map shown
    addNumber("shown_map", status->lastShownMap);
    addNumber("lit_map", status->light ? status->light->mapId : -1);
    addNumber("light_version", status->light ? status->light->lightVersion + status->light->glowVersion : 0);
    addNumber("light_fraction", status->lightFraction);
    addNumber("drained", this->SeenDrained ? 1 : 0);
    addText("last_log", status->log.empty() ? std::string() : status->log.back());
  }
  else
  {
    addText("phase", this->LastError.empty() ? "not started" : "failed: " + this->LastError);
  }
  return 1;
}
