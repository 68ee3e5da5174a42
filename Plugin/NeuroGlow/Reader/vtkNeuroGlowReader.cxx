#include "vtkNeuroGlowReader.h"

#include "AnatomyReader.h"
#include "DicomIdentity.h"
#include "DicomStructure.h"
#include "InputError.h"
#include "NiftiHeader.h"
#include "NiftiIO.h"
#include "VolumeImageData.h"

#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkIntArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkStringArray.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

vtkStandardNewMacro(vtkNeuroGlowReader);

namespace
{
// A DICOM T1 rather than NIfTI: a folder, a DICOMDIR, or a file starting like DICOM Part 10.
bool IsDicomT1(const std::string& name)
{
  std::error_code ec;
  return std::filesystem::is_directory(name, ec) || neuroglow::LooksLikeDicom(name);
}

void AddText(vtkFieldData* fields, const char* name, const std::string& value)
{
  vtkNew<vtkStringArray> array;
  array->SetName(name);
  array->InsertNextValue(value);
  fields->AddArray(array);
}
} // namespace

struct vtkNeuroGlowReader::Loaded
{
  std::vector<std::string> names;
  neuroglow::VolumeSeries series;    // one volume per time step
  neuroglow::DicomIdentity identity; // a DICOM T1's; empty for NIfTI

  /// Seconds between time steps: the TR, or 1 for a list of 3D files without one.
  double StepSeconds() const { return this->series.trSeconds > 0 ? this->series.trSeconds : 1.0; }
};

vtkNeuroGlowReader::vtkNeuroGlowReader()
{
  this->SetNumberOfInputPorts(0);
}

vtkNeuroGlowReader::~vtkNeuroGlowReader() = default;

void vtkNeuroGlowReader::AddFileName(const char* name)
{
  if (name && *name)
  {
    this->FileNames.emplace_back(name);
    this->Modified();
  }
}

void vtkNeuroGlowReader::RemoveAllFileNames()
{
  if (!this->FileNames.empty())
  {
    this->FileNames.clear();
    this->Modified();
  }
}

void vtkNeuroGlowReader::SetFileName(const char* name)
{
  this->FileNames.clear();
  this->AddFileName(name);
  this->Modified();
}

int vtkNeuroGlowReader::GetNumberOfFileNames() const
{
  return static_cast<int>(this->FileNames.size());
}

const char* vtkNeuroGlowReader::GetFileName(int i) const
{
  return i >= 0 && i < this->GetNumberOfFileNames() ? this->FileNames[i].c_str() : nullptr;
}

int vtkNeuroGlowReader::CanReadFile(const char* name)
{
  if (name && neuroglow::LooksLikeDicom(name))
  {
    return 1;
  }
  try
  {
    neuroglow::ReadNiftiHeader(name ? name : "");
    return 1;
  }
  catch (const neuroglow::InputError&)
  {
    return 0;
  }
}

bool vtkNeuroGlowReader::Load()
{
  if (this->Cache && this->Cache->names == this->FileNames)
  {
    return true;
  }
  if (!this->LastError.empty() && this->FailedNames == this->FileNames)
  {
    return false; // already reported for these files
  }
  this->Cache.reset();
  this->FailedNames = this->FileNames;
  if (this->FileNames.empty())
  {
    this->LastError = "no file name given";
    vtkErrorMacro(<< this->LastError);
    return false;
  }
  try
  {
    auto loaded = std::make_unique<Loaded>();
    loaded->names = this->FileNames;
    if (IsDicomT1(this->FileNames.front()))
    {
      this->LoadDicom(*loaded);
    }
    else
    {
      this->LoadNifti(*loaded);
    }
    this->Cache = std::move(loaded);
    this->LastError.clear();
    this->FailedNames.clear();
    return true;
  }
  catch (const neuroglow::InputError& e)
  {
    this->LastError = e.what();
    vtkErrorMacro(<< this->LastError);
    return false;
  }
}

void vtkNeuroGlowReader::LoadDicom(Loaded& loaded) const
{
  // Every name is a file of one series (ReadAnatomy reads the series from the first one's
  // folder); the T1 is one volume.
  const std::string& first = this->FileNames.front();
  loaded.series.volumes.push_back(neuroglow::ReadAnatomy(first));
  loaded.series.geometry = loaded.series.volumes.front().GetGeometry();
  loaded.identity = neuroglow::AnatomyIdentity(first).value_or(neuroglow::DicomIdentity());
  for (const std::string& name : this->FileNames)
  {
    if (name != first &&
      (!neuroglow::LooksLikeDicom(name) ||
        neuroglow::ReadDicomIdentity(name).seriesInstanceUid != loaded.identity.seriesInstanceUid))
    {
      throw neuroglow::InputError(name + ": not a file of the DICOM series of " + first +
        "; open one file of a series (or its DICOMDIR) to read it as one T1");
    }
  }
}

void vtkNeuroGlowReader::LoadNifti(Loaded& loaded) const
{
  for (const std::string& name : this->FileNames)
  {
    neuroglow::NiftiFile file = neuroglow::ReadNifti(name);
    for (const auto& note : file.notes)
    {
      vtkWarningMacro(<< note);
    }
    if (this->FileNames.size() == 1)
    {
      loaded.series = std::move(file.series);
      break;
    }
    if (file.series.volumes.size() != 1)
    {
      throw neuroglow::InputError(name + ": a list of files must hold one 3D volume each");
    }
    if (loaded.series.volumes.empty())
    {
      loaded.series.geometry = file.series.geometry;
    }
    else if (!file.series.geometry.SameGrid(loaded.series.geometry))
    {
      throw neuroglow::InputError(name + ": its grid differs from " + this->FileNames.front());
    }
    loaded.series.volumes.push_back(std::move(file.series.volumes.front()));
  }
}

const char* vtkNeuroGlowReader::GetPatientName()
{
  return this->Load() ? this->Cache->identity.patientName.c_str() : "";
}

const char* vtkNeuroGlowReader::GetPatientID()
{
  return this->Load() ? this->Cache->identity.patientId.c_str() : "";
}

const char* vtkNeuroGlowReader::GetSeriesDescription()
{
  return this->Load() ? this->Cache->identity.seriesDescription.c_str() : "";
}

int vtkNeuroGlowReader::GetSeriesNumber()
{
  return this->Load() ? static_cast<int>(this->Cache->identity.seriesNumber) : -1;
}

int vtkNeuroGlowReader::RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  if (!this->Load())
  {
    return 0;
  }
  const neuroglow::Geometry& g = this->Cache->series.geometry;
  vtkInformation* info = outputVector->GetInformationObject(0);
  const int extent[6] = { 0, g.dims[0] - 1, 0, g.dims[1] - 1, 0, g.dims[2] - 1 };
  info->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent, 6);
  info->Set(vtkDataObject::SPACING(), g.spacing.data(), 3);
  info->Set(vtkDataObject::ORIGIN(), g.origin.data(), 3);
  double direction[9];
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 3; ++c)
    {
      direction[3 * r + c] = g.direction(r, c);
    }
  }
  info->Set(vtkDataObject::DIRECTION(), direction, 9);
  vtkDataObject::SetPointDataActiveScalarInfo(info, VTK_FLOAT, this->Cache->series.volumes.front().GetComponents());

  const std::size_t steps = this->Cache->series.volumes.size();
  info->Remove(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
  info->Remove(vtkStreamingDemandDrivenPipeline::TIME_RANGE());
  if (steps > 1)
  {
    const double tr = this->Cache->StepSeconds();
    std::vector<double> times(steps);
    for (std::size_t t = 0; t < steps; ++t)
    {
      times[t] = t * tr;
    }
    info->Set(vtkStreamingDemandDrivenPipeline::TIME_STEPS(), times.data(), static_cast<int>(steps));
    const double range[2] = { times.front(), times.back() };
    info->Set(vtkStreamingDemandDrivenPipeline::TIME_RANGE(), range, 2);
  }
  return 1;
}

int vtkNeuroGlowReader::RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  if (!this->Load())
  {
    return 0;
  }
  vtkInformation* info = outputVector->GetInformationObject(0);
  vtkImageData* output = vtkImageData::GetData(info);
  const auto& volumes = this->Cache->series.volumes;
  std::size_t step = 0;
  if (volumes.size() > 1 && info->Has(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP()))
  {
    const double tr = this->Cache->StepSeconds();
    const double t = info->Get(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP());
    step = static_cast<std::size_t>(std::clamp(std::lround(t / tr), 0L, static_cast<long>(volumes.size()) - 1));
  }
  neuroglow::ToImageData(volumes[step], "intensity", output);
  const neuroglow::DicomIdentity& id = this->Cache->identity;
  if (!id.seriesInstanceUid.empty() || !id.patientId.empty())
  {
    vtkFieldData* fields = output->GetFieldData();
    AddText(fields, "PatientName", id.patientName);
    AddText(fields, "PatientID", id.patientId);
    AddText(fields, "SeriesDescription", id.seriesDescription);
    vtkNew<vtkIntArray> number;
    number->SetName("SeriesNumber");
    number->InsertNextValue(static_cast<int>(id.seriesNumber));
    fields->AddArray(number);
  }
  if (volumes.size() > 1)
  {
    const double tr = this->Cache->StepSeconds();
    output->GetInformation()->Set(vtkDataObject::DATA_TIME_STEP(), step * tr);
  }
  return 1;
}

void vtkNeuroGlowReader::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  for (const auto& name : this->FileNames)
  {
    os << indent << "FileName: " << name << "\n";
  }
}
