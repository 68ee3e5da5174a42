#include "vtkNeuroGlowSession.h"

#include "GlowLight.h"
#include "HtmlReportWriter.h"
#include "InputError.h"
#include "LiveSession.h"
#include "ParallelBackend.h"
#include "SessionOptions.h"
#include "SessionOutputs.h"
#include "VolumeImageData.h"
#include "vtkNeuroGlowMap.h"

#include "vtkDemandDrivenPipeline.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMultiProcessController.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkStringArray.h"
#include "vtkTable.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <vector>

#include <unistd.h>

vtkStandardNewMacro(vtkNeuroGlowSession);

namespace
{
// Sets an option from its property; a change modifies the source (the next start uses it).
template <typename Option, typename Value>
void SetOption(vtkObject* source, Option& option, const Value& value)
{
  if (!(option == static_cast<Option>(value)))
  {
    option = static_cast<Option>(value);
    source->Modified();
  }
}

std::string TextOf(const char* property)
{
  return property ? property : "";
}

// The property names, for the refusals to name what the operator set.
neuroglow::OptionNames PropertyNames()
{
  neuroglow::OptionNames names;
  names.period = "Period";
  names.window = "Window";
  names.source = "Source";
  names.t1 = "T1FileName";
  names.outputFolder = "OutputFolder";
  names.showAbove = "ShowAbove";
  names.pBelow = "PBelow";
  names.fdrQ = "Fdr";
  names.censorFd = "CensorFd";
  return names;
}

// With an MPI pvserver every process has this source. One session records into one folder, so
// the first process alone runs it; the others' outputs stay empty, as a reader's that ParaView
// cannot split, and ParaView delivers the first's data to the client and the views.
bool IsFirstServerProcess()
{
  vtkMultiProcessController* controller = vtkMultiProcessController::GetGlobalController();
  return !controller || controller->GetLocalProcessId() == 0;
}

int ServerProcesses()
{
  vtkMultiProcessController* controller = vtkMultiProcessController::GetGlobalController();
  return controller ? controller->GetNumberOfProcesses() : 1;
}
} // namespace

vtkNeuroGlowSession::vtkNeuroGlowSession()
  : Options(std::make_unique<neuroglow::SessionOptions>())
{
  neuroglow::EnableParallelBackend(); // ParaView's VTK runs vtkSMPTools on one core by default
  this->SetNumberOfInputPorts(0);
  this->SetNumberOfOutputPorts(5);
}

vtkNeuroGlowSession::~vtkNeuroGlowSession()
{
  this->SetRunning(0);
}

void vtkNeuroGlowSession::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Source: " << this->Options->source << "\n" << indent << "Running: " << this->Running << "\n";
}

void vtkNeuroGlowSession::SetSource(const char* uri)
{
  SetOption(this, this->Options->source, TextOf(uri));
}

const char* vtkNeuroGlowSession::GetSource()
{
  return this->Options->source.c_str();
}

void vtkNeuroGlowSession::SetT1FileName(const char* path)
{
  SetOption(this, this->Options->t1Path, TextOf(path));
}

const char* vtkNeuroGlowSession::GetT1FileName()
{
  return this->Options->t1Path.c_str();
}

void vtkNeuroGlowSession::SetOutputFolder(const char* path)
{
  SetOption(this, this->Options->outputFolder, TextOf(path));
}

const char* vtkNeuroGlowSession::GetOutputFolder()
{
  return this->Options->outputFolder.c_str();
}

void vtkNeuroGlowSession::SetEventsFile(const char* path)
{
  SetOption(this, this->Options->analysis.eventsFile, TextOf(path));
}

const char* vtkNeuroGlowSession::GetEventsFile()
{
  return this->Options->analysis.eventsFile.c_str();
}

void vtkNeuroGlowSession::SetContrast(const char* contrast)
{
  SetOption(this, this->Options->analysis.contrast, TextOf(contrast));
}

const char* vtkNeuroGlowSession::GetContrast()
{
  return this->Options->analysis.contrast.c_str();
}

void vtkNeuroGlowSession::SetPeriod(double periodS)
{
  SetOption(this, this->Options->analysis.periodS, periodS);
}

double vtkNeuroGlowSession::GetPeriod()
{
  return this->Options->analysis.periodS;
}

void vtkNeuroGlowSession::SetWindow(double windowS)
{
  SetOption(this, this->Options->analysis.windowS, windowS);
}

double vtkNeuroGlowSession::GetWindow()
{
  return this->Options->analysis.windowS;
}

void vtkNeuroGlowSession::SetMethod(int method)
{
  SetOption(this, this->Options->analysis.method,
    method == 1 ? neuroglow::ActivityMethod::Glm : neuroglow::ActivityMethod::Cca);
}

int vtkNeuroGlowSession::GetMethod()
{
  return this->Options->analysis.method == neuroglow::ActivityMethod::Glm ? 1 : 0;
}

void vtkNeuroGlowSession::SetTaskFirst(int taskFirst)
{
  SetOption(this, this->Options->analysis.taskFirst, taskFirst != 0);
}

int vtkNeuroGlowSession::GetTaskFirst()
{
  return this->Options->analysis.taskFirst ? 1 : 0;
}

void vtkNeuroGlowSession::SetRunStart(int index)
{
  SetOption(this, this->Options->runStart, index);
}

int vtkNeuroGlowSession::GetRunStart()
{
  return static_cast<int>(this->Options->runStart);
}

void vtkNeuroGlowSession::SetTriggerOffset(double offsetS)
{
  SetOption(this, this->Options->triggerOffsetS, offsetS);
}

double vtkNeuroGlowSession::GetTriggerOffset()
{
  return this->Options->triggerOffsetS;
}

void vtkNeuroGlowSession::SetFdr(double q)
{
  SetOption(this, this->Options->fdrQ, q);
}

double vtkNeuroGlowSession::GetFdr()
{
  return this->Options->fdrQ;
}

void vtkNeuroGlowSession::SetPBelow(double p)
{
  SetOption(this, this->Options->pBelow, p);
}

double vtkNeuroGlowSession::GetPBelow()
{
  return this->Options->pBelow;
}

void vtkNeuroGlowSession::SetShowAbove(double statistic)
{
  SetOption(this, this->Options->showAbove, statistic);
}

double vtkNeuroGlowSession::GetShowAbove()
{
  return this->Options->showAbove;
}

void vtkNeuroGlowSession::SetCensorFd(double fdMm)
{
  SetOption(this, this->Options->censorFdMm, fdMm);
}

double vtkNeuroGlowSession::GetCensorFd()
{
  return this->Options->censorFdMm;
}

void vtkNeuroGlowSession::SetMotionRegressors(int on)
{
  SetOption(this, this->Options->analysis.motionRegressors, on != 0);
}

int vtkNeuroGlowSession::GetMotionRegressors()
{
  return this->Options->analysis.motionRegressors ? 1 : 0;
}

void vtkNeuroGlowSession::SetMotionDerivatives(int on)
{
  SetOption(this, this->Options->analysis.motionDerivatives, on != 0);
}

int vtkNeuroGlowSession::GetMotionDerivatives()
{
  return this->Options->analysis.motionDerivatives ? 1 : 0;
}

void vtkNeuroGlowSession::SetPolynomialDrift(int on)
{
  SetOption(this, this->Options->analysis.polynomialDrift, on != 0);
}

int vtkNeuroGlowSession::GetPolynomialDrift()
{
  return this->Options->analysis.polynomialDrift ? 1 : 0;
}

void vtkNeuroGlowSession::SetIllumination(int illumination)
{
  SetOption(this, this->Options->illumination, illumination != 0);
}

int vtkNeuroGlowSession::GetIllumination()
{
  return this->Options->illumination ? 1 : 0;
}

void vtkNeuroGlowSession::SetResume(int resume)
{
  SetOption(this, this->Options->resume, resume != 0);
}

int vtkNeuroGlowSession::GetResume()
{
  return this->Options->resume ? 1 : 0;
}

void vtkNeuroGlowSession::SetBrainExtraction(int on)
{
  SetOption(this, this->Options->brain, std::string(on ? "auto" : "off"));
}

int vtkNeuroGlowSession::GetBrainExtraction()
{
  return this->Options->brain == "auto" ? 1 : 0;
}

void vtkNeuroGlowSession::SetBrainTemplate(const char* folder)
{
  SetOption(this, this->Options->brainTemplate, TextOf(folder));
}

const char* vtkNeuroGlowSession::GetBrainTemplate()
{
  return this->Options->brainTemplate.c_str();
}

void vtkNeuroGlowSession::SetFeedbackRegions()
{
  std::vector<neuroglow::RoiSpec> regions;
  try
  {
    for (const std::string* spec : { &this->FeedbackRegion, &this->FeedbackReference })
    {
      if (!spec->empty() && (spec == &this->FeedbackRegion || !regions.empty()))
      {
        regions.push_back(neuroglow::ParseRoiSpec(*spec));
      }
    }
  }
  catch (const neuroglow::InputError& e)
  {
    vtkErrorMacro(<< e.what());
    return;
  }
  if (regions.size() != this->Options->feedback.regions.size() ||
    !std::equal(regions.begin(), regions.end(), this->Options->feedback.regions.begin(),
      [](
        const neuroglow::RoiSpec& a, const neuroglow::RoiSpec& b) { return a.source == b.source && a.name == b.name; }))
  {
    this->Options->feedback.regions = std::move(regions);
    this->Modified();
  }
}

void vtkNeuroGlowSession::SetFeedbackRegion(const char* region)
{
  this->FeedbackRegion = TextOf(region);
  this->SetFeedbackRegions();
}

const char* vtkNeuroGlowSession::GetFeedbackRegion()
{
  return this->FeedbackRegion.c_str();
}

void vtkNeuroGlowSession::SetFeedbackReference(const char* region)
{
  this->FeedbackReference = TextOf(region);
  this->SetFeedbackRegions();
}

const char* vtkNeuroGlowSession::GetFeedbackReference()
{
  return this->FeedbackReference.c_str();
}

void vtkNeuroGlowSession::SetFeedbackDestination(const char* uri)
{
  SetOption(this, this->Options->feedback.destination, TextOf(uri));
}

const char* vtkNeuroGlowSession::GetFeedbackDestination()
{
  return this->Options->feedback.destination.c_str();
}

void vtkNeuroGlowSession::SetFeedbackKind(int kind)
{
  const neuroglow::FeedbackKind k = kind == 1 ? neuroglow::FeedbackKind::MapMean
    : kind == 2                               ? neuroglow::FeedbackKind::Difference
                                              : neuroglow::FeedbackKind::PercentSignalChange;
  SetOption(this, this->Options->feedback.settings.kind, k);
}

int vtkNeuroGlowSession::GetFeedbackKind()
{
  switch (this->Options->feedback.settings.kind)
  {
    case neuroglow::FeedbackKind::MapMean: return 1;
    case neuroglow::FeedbackKind::Difference: return 2;
    case neuroglow::FeedbackKind::PercentSignalChange: break;
  }
  return 0;
}

void vtkNeuroGlowSession::WriteReport()
{
  // The session report (report.html), as `neuroglow session` writes it at its stop, without
  // the two 3D views: drawing them would need an OpenGL context of its own beside ParaView's;
  // `neuroglow report DIR` adds them. A report that cannot be written costs the report only.
  try
  {
    neuroglow::ReportInputs inputs;
    inputs.views = false;
    std::vector<std::string> missing;
    neuroglow::WriteSessionReport(this->Options->outputFolder, inputs, missing);
  }
  catch (const std::exception& e)
  {
    vtkWarningMacro(<< "no session report: " << e.what());
  }
}

void vtkNeuroGlowSession::PulseTrigger()
{
  if (this->Session)
  {
    this->Session->PulseTrigger();
  }
}

int vtkNeuroGlowSession::FillOutputPortInformation(int port, vtkInformation* info)
{
  info->Set(vtkDataObject::DATA_TYPE_NAME(), port == 1 || port == 2 ? "vtkTable" : "vtkImageData");
  return 1;
}

void vtkNeuroGlowSession::SetRunning(int running)
{
  running = running ? 1 : 0;
  if (running == this->Running)
  {
    return;
  }
  if (!IsFirstServerProcess())
  {
    this->Running = running; // the first process runs the session; this one only mirrors its state
    this->Modified();
    return;
  }
  if (!running)
  {
    if (this->Session)
    {
      this->Session->Stop(); // writes the exports; the last snapshot stays readable
      this->WriteReport();
    }
    this->Running = 0;
    this->Modified();
    return;
  }
  try
  {
    const neuroglow::SessionSettings settings = neuroglow::SessionSettingsFrom(*this->Options, PropertyNames());
    this->Session.reset(); // a stopped session's snapshot goes with it
    this->Session =
      std::make_unique<neuroglow::LiveSession>(settings, this->Options->source, this->Options->outputFolder,
        this->Options->resume ? neuroglow::RecordingStart::Resume : neuroglow::RecordingStart::New);
    if (!this->Options->resume)
    {
      // What ran, as `neuroglow session` keeps it: the report and the DICOM export read it.
      std::ofstream((std::filesystem::path(this->Options->outputFolder) / "session_command.json").string())
        << neuroglow::SessionOptionsJson(*this->Options) << "\n";
    }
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

void vtkNeuroGlowSession::FollowMosaicPixel(int x, int y)
{
  const auto status = this->GetSnapshot();
  if (!status || !status->mosaicLayout)
  {
    return;
  }
  if (const auto world = status->mosaicLayout->WorldAt(x, y))
  {
    this->FollowVoxelAt(world->x(), world->y(), world->z());
  }
  else
  {
    this->FollowPeak(); // a click between the slices: back to the most active voxel
  }
}

int vtkNeuroGlowSession::GetSnapshotVersion()
{
  this->GetMTime(); // takes in the newest snapshot
  return static_cast<int>(this->SnapshotVersion);
}

int vtkNeuroGlowSession::GetCue()
{
  const auto status = this->GetSnapshot();
  switch (status ? neuroglow::ParadigmCue(*status, std::chrono::steady_clock::now()) : neuroglow::Cue::None)
  {
    case neuroglow::Cue::Task: return 1;
    case neuroglow::Cue::Rest: return 2;
    case neuroglow::Cue::None: break;
  }
  return 0;
}

std::string vtkNeuroGlowSession::Where() const
{
  char host[256] = {};
  if (gethostname(host, sizeof(host) - 1) != 0)
  {
    host[0] = '\0';
  }
  return std::string(host) + ":" + this->Options->outputFolder;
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
      if (status && (!this->Seen || status->mosaic != this->Seen->mosaic))
      {
        ++this->MosaicVersion;
      }
      this->Seen = std::move(status);
      this->SeenDrained = drained;
      this->SnapshotTime.Modified();
      ++this->SnapshotVersion;
    }
  }
  if (ServerProcesses() > 1)
  {
    // With several server processes only the first has the snapshots, but ParaView updates
    // and delivers the outputs collectively (its reduction gathers from every process): each
    // process must re-execute at every update alike, or the first waits for the others forever.
    this->SnapshotTime.Modified();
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
    int t1Extent[6] = { 0, -1, 0, -1, 0, -1 };
    if (this->Seen && this->Seen->t1)
    {
      const auto& d = this->Seen->t1->GetGeometry().dims;
      t1Extent[1] = d[0] - 1;
      t1Extent[3] = d[1] - 1;
      t1Extent[5] = d[2] - 1;
    }
    outputs->GetInformationObject(3)->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), t1Extent, 6);
    int mosaicExtent[6] = { 0, -1, 0, -1, 0, -1 };
    if (this->Seen && this->Seen->mosaic)
    {
      mosaicExtent[1] = this->Seen->mosaic->width - 1;
      mosaicExtent[3] = this->Seen->mosaic->height - 1;
      mosaicExtent[5] = 0;
    }
    outputs->GetInformationObject(4)->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), mosaicExtent, 6);
    return 1;
  }
  if (request->Has(vtkDemandDrivenPipeline::REQUEST_DATA_NOT_GENERATED()))
  {
    // Output 3 keeps its data object while the displayed T1 is the same: a new map does not
    // make the view take the T1 again.
    const bool same = this->Seen && this->Seen->t1 == this->ShownT1Source && this->ShownT1;
    if (same)
    {
      outputs->GetInformationObject(3)->Set(vtkDemandDrivenPipeline::DATA_NOT_GENERATED(), 1);
    }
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
  neuroglow::FillMap(image, status.get());
  neuroglow::FillMotionTable(motion, status.get());
  if (vtkImageData* mosaic = vtkImageData::GetData(outputs, 4))
  {
    mosaic->Initialize();
    neuroglow::FillMosaic(mosaic, status.get());
  }
  if (!outputs->GetInformationObject(3)->Has(vtkDemandDrivenPipeline::DATA_NOT_GENERATED()))
  {
    this->FillShownT1(vtkImageData::GetData(outputs, 3), status.get());
  }
  if (status && this->Session)
  {
    neuroglow::FillStatusTable(table, *status, this->SeenDrained, this->MosaicVersion, this->Where());
  }
  else
  {
    if (IsFirstServerProcess()) // the others' outputs stay empty: the first process has the session
    {
      vtkNew<vtkStringArray> phase;
      phase->SetName("phase");
      phase->InsertNextValue(this->LastError.empty() ? "not started" : "failed: " + this->LastError);
      table->AddColumn(phase);
    }
  }
  return 1;
}

void vtkNeuroGlowSession::FillShownT1(vtkImageData* output, const neuroglow::SessionStatus* status)
{
  if (!output)
  {
    return;
  }
  const std::shared_ptr<const neuroglow::Volume> t1 = status ? status->t1 : nullptr;
  if (t1 != this->ShownT1Source)
  {
    this->ShownT1Source = t1;
    this->ShownT1 = t1 ? neuroglow::ToImageData(*t1, "intensity") : nullptr;
  }
  output->Initialize();
  if (this->ShownT1)
  {
    output->ShallowCopy(this->ShownT1);
  }
}
