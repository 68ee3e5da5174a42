#include "SessionOutputs.h"

#include "GlowLight.h"
#include "LiveSession.h"
#include "VolumeImageData.h"
#include "vtkNeuroGlowMap.h"

#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkSmartPointer.h"
#include "vtkStringArray.h"
#include "vtkTable.h"
#include "vtkUnsignedCharArray.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

namespace neuroglow
{
namespace
{
vtkSmartPointer<vtkDoubleArray> NamedArray(const char* name, const std::vector<double>& values)
{
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetName(name);
  for (const double v : values)
  {
    a->InsertNextValue(v);
  }
  return a;
}

std::vector<double> RowMajor(const Eigen::Matrix4d& m)
{
  std::vector<double> values;
  for (int r = 0; r < 4; ++r)
  {
    for (int c = 0; c < 4; ++c)
    {
      values.push_back(m(r, c));
    }
  }
  return values;
}

// The one-row status table's columns, added in order.
class StatusRow
{
public:
  explicit StatusRow(vtkTable* table)
    : Table(table)
  {
  }
  void Number(const char* name, double value)
  {
    vtkNew<vtkDoubleArray> a;
    a->SetName(name);
    a->InsertNextValue(value);
    this->Table->AddColumn(a);
  }
  void Text(const char* name, const std::string& value)
  {
    vtkNew<vtkStringArray> a;
    a->SetName(name);
    a->InsertNextValue(value);
    this->Table->AddColumn(a);
  }

private:
  vtkTable* Table;
};

std::string Joined(const std::vector<std::string>& words)
{
  std::string text;
  for (const std::string& w : words)
  {
    text += (text.empty() ? "" : ",") + w;
  }
  return text;
}
// What the operator's panel shows beyond the counts: the glow's legend, warnings, the
// feedback, the followed voxel and where the mosaic shows it.
void AddPanelColumns(StatusRow& row, const SessionStatus& status, long mosaicVersion, const std::string& where)
{
  row.Number("log_lines", status.logLines);
  row.Text("glow_legend", status.glowLegend);
  row.Text("patient_mismatch", status.patientMismatch);
  row.Number("fd_threshold_mm", status.fdThresholdMm);
  row.Number("mosaic_version", mosaicVersion);
  row.Text("session_folder", where);
  const auto nan = std::nan("");
  const FeedbackValue* f = status.feedback ? &*status.feedback : nullptr;
  row.Number("feedback_index", f ? f->index : -1);
  row.Number("feedback_value", f ? f->value : nan);
  row.Number("feedback_raw", f ? f->raw : nan);
  row.Number("feedback_latency_ms", f ? 1e3 * (f->sentS - f->arrivalS) : nan);
  row.Text("feedback_flags", f ? Joined(f->flags) : std::string());
  // The followed voxel: the picked one or the map's peak (-1 before the first map), where the
  // mosaic shows it (-1: on no slice), and its map value.
  const VoxelTimeCourse& probe = status.probe;
  row.Number("probe_picked", probe.picked ? 1 : 0);
  for (int a = 0; a < 3; ++a)
  {
    const char* voxel[] = { "probe_i", "probe_j", "probe_k" };
    const char* world[] = { "probe_x_mm", "probe_y_mm", "probe_z_mm" };
    row.Number(voxel[a], probe.voxel[a]);
    row.Number(world[a], probe.t1WorldMm[a]);
  }
  row.Number("probe_map", probe.mapValue);
  row.Number("probe_exact_from", probe.mapExactFrom);
  std::array<int, 2> marker{ -1, -1 };
  if (status.mosaicLayout && probe.voxel[0] >= 0)
  {
    marker = status.mosaicLayout->PixelAt(probe.t1WorldMm).value_or(marker);
  }
  row.Number("marker_x", marker[0]); // mosaic pixel, rows from the top
  row.Number("marker_y", marker[1]);
}

// The panel's lists: the log, the followed voxel's time course, the task blocks, the matrix.
void AddPanelFieldData(vtkFieldData* field, const SessionStatus& status)
{
  const VoxelTimeCourse& probe = status.probe;
  vtkNew<vtkStringArray> log;
  log->SetName("log"); // the newest lines, newest last
  for (const std::string& line : status.log)
  {
    log->InsertNextValue(line);
  }
  field->AddArray(log);
  field->AddArray(NamedArray("fmri_to_t1", RowMajor(status.fmriToT1)));
  field->AddArray(NamedArray("probe_time_s", probe.timeS));
  field->AddArray(NamedArray("probe_value", std::vector<double>(probe.value.begin(), probe.value.end())));
  // The task blocks (positively weighted conditions) over the time course, s.
  std::vector<double> onsets, offsets;
  if (!probe.timeS.empty())
  {
    const std::vector<double> weights = status.design.Weights(status.contrast);
    for (const DesignEvent& e : status.design.Events(probe.timeS.front(), probe.timeS.back()))
    {
      if (weights[e.condition] > 0.0)
      {
        onsets.push_back(e.onsetS);
        offsets.push_back(e.onsetS + std::max(e.durationS, 1.0));
      }
    }
  }
  field->AddArray(NamedArray("task_onset_s", onsets));
  field->AddArray(NamedArray("task_offset_s", offsets));
}

} // namespace

void FillMap(vtkNeuroGlowMap* image, const SessionStatus* status)
{
  // The map ("activity", with "pvalue"), fMRI world -> T1 world as field data "fmri_to_t1"
  // (row-major), and the session's lighting for a view in this process.
  if (status && status->shown)
  {
    ToImageData(*status->shown, "activity", image);
    if (status->map)
    {
      vtkSmartPointer<vtkImageData> p = ToImageData(status->map->pvalue, "pvalue");
      image->GetPointData()->AddArray(p->GetPointData()->GetArray("pvalue"));
    }
    image->GetPointData()->SetActiveScalars("activity");
    image->GetFieldData()->AddArray(NamedArray("fmri_to_t1", RowMajor(status->fmriToT1)));
  }
  if (status)
  {
    image->SetLight(status->light); // the views draw the session's lighting, not their own
    image->SetShownT1(status->t1);  // and in the T1 it was lit on (the brain alone, extracted)
  }
}

void FillMotionTable(vtkTable* motion, const SessionStatus* status)
{
  // Translations mm, rotations radians, FD mm, the flags as text and, as numbers, whether the
  // run's quality check censors the volume (FD) or finds a spike (DVARS): the motion plot's marks.
  const char* names[] = { "acquisition", "volumes_since_first", "tx_mm", "ty_mm", "tz_mm", "rx_rad", "ry_rad", "rz_rad",
    "fd_mm", "censored", "spike" };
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
  if (!status)
  {
    return;
  }
  for (std::size_t n = 0; n < status->motion.size(); ++n)
  {
    const auto& [index, e] = status->motion[n];
    const auto& r = e.parameters;
    const bool censored = n < status->quality.size() && status->quality[n].highMotion;
    const bool spike = n < status->quality.size() && status->quality[n].spike;
    const double values[] = { double(index), double(index - status->motion.front().first), r.translationMm[0],
      r.translationMm[1], r.translationMm[2], r.rotationRad[0], r.rotationRad[1], r.rotationRad[2], e.fdMm,
      censored ? 1.0 : 0.0, spike ? 1.0 : 0.0 };
    for (std::size_t c = 0; c < columns.size(); ++c)
    {
      columns[c]->InsertNextValue(values[c]);
    }
    flags->InsertNextValue(MotionFlagNames(e.flags));
  }
}

void FillStatusTable(
  vtkTable* table, const SessionStatus& status, bool drained, long mosaicVersion, const std::string& where)
{
  StatusRow row(table);
  row.Text("phase", PhaseName(status.phase));
  row.Text("step", status.step);
  row.Number("step_fraction", status.stepFraction);
  row.Number("received", status.received);
  row.Number("recorded", status.recorded);
  row.Number("not_recorded", status.notRecorded);
  row.Number("processed", status.processed);
  row.Number("skipped", status.skipped);
  row.Number("flagged", status.flagged);
  row.Number("maps", status.maps);
  row.Number("queued", status.queued);
  row.Number("refilled", status.refilled);
  row.Number("processing_ms", status.lastProcessingMs);
  row.Number("latency_ms", status.lastLatencyMs); // arrival -> displayed, the last map shown
  row.Number("shown_map", status.lastShownMap);
  row.Number("lit_map", status.light ? status.light->mapId : -1);
  row.Number("light_version", status.light ? status.light->lightVersion + status.light->glowVersion : 0);
  row.Number("light_fraction", status.lightFraction);
  row.Number("brain_fraction", status.brainFraction); // < 1 while the brain is being extracted
  row.Number("drained", drained ? 1 : 0);
  row.Text("last_log", status.log.empty() ? std::string() : status.log.back());
  AddPanelColumns(row, status, mosaicVersion, where);
  AddPanelFieldData(table->GetFieldData(), status);
}

void FillMosaic(vtkImageData* image, const SessionStatus* status)
{
  if (!status || !status->mosaic || status->mosaic->width <= 0)
  {
    return;
  }
  const MosaicImage& m = *status->mosaic;
  image->SetExtent(0, m.width - 1, 0, m.height - 1, 0, 0);
  vtkNew<vtkUnsignedCharArray> rgb;
  rgb->SetName("rgb");
  rgb->SetNumberOfComponents(3);
  rgb->SetNumberOfTuples(static_cast<vtkIdType>(m.width) * m.height);
  const std::size_t rowBytes = 3 * static_cast<std::size_t>(m.width);
  for (int y = 0; y < m.height; ++y) // MosaicImage rows run from the top, VTK's from the bottom
  {
    std::memcpy(rgb->GetPointer(0) + rowBytes * static_cast<std::size_t>(m.height - 1 - y),
      m.rgb.data() + rowBytes * static_cast<std::size_t>(y), rowBytes);
  }
  image->GetPointData()->SetScalars(rgb);
}
} // namespace neuroglow
