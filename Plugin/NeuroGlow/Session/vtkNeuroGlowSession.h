#ifndef vtkNeuroGlowSession_h
#define vtkNeuroGlowSession_h
// ParaView-facing live session (glue over Logic/Session's LiveSession). Its properties map
// onto neuroglow::SessionOptions, which build the session's settings as the CLI's do;
// `Running` starts (1) and stops (0) it. Each update hands out
// the latest immutable snapshot and never waits for processing:
//   output 0: the activity map as shown (where significant), fMRI grid, RAS world, array
//             "activity", with "pvalue"; empty before the first map
//   output 1: the motion table (acquisition, time_s, tx ty tz mm, rx ry rz rad, fd_mm, flags)
//   output 2: the status (one row: phase, counts, processing ms, latency ms, last log line)
//   output 3: the T1 as the session shows and lights it, array "intensity", T1 grid: the brain
//             alone once extracted (BrainExtraction on), else the whole T1; empty before a
//             session starts. A view draws the glow in this one (the session's AL is lit on it).
//   output 4: the slice mosaic (RGB "rgb", pixels; the T1 alone before the first map)
// The status table also carries, as field data, what the operator's panel shows (the log, the
// followed voxel's time course, the task blocks, the fMRI->T1 matrix; SessionOutputs.h), and
// information properties tell a client what changed: the panel reads a session through its
// proxy alone, builtin or on a pvserver. With an MPI pvserver the first process runs the
// session and the others' outputs are empty.
// With `Resume`, starting continues the session recorded in the output folder: its recorded
// volumes refill the window first (LiveSession, RecordingStart::Resume).
// The GUI polls it (the Real-time fMRI panel, or a script calling UpdatePipeline()).

#include "NeuroGlowSessionSourceModule.h"
#include "vtkAlgorithm.h"

#include "vtkSmartPointer.h"

class vtkImageData;

#include <memory>
#include <string>

namespace neuroglow
{
class LiveSession;
class Volume;
struct SessionOptions;
struct SessionStatus;
} // namespace neuroglow

class NEUROGLOWSESSIONSOURCE_EXPORT vtkNeuroGlowSession : public vtkAlgorithm
{
public:
  static vtkNeuroGlowSession* New();
  vtkTypeMacro(vtkNeuroGlowSession, vtkAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // The properties (NeuroGlowSession.xml), each setting one neuroglow::SessionOptions field;
  // their defaults are the options'.
  void SetSource(const char* uri); // replay:..., folder:..., igtl://...
  const char* GetSource();
  void SetT1FileName(const char* path);
  const char* GetT1FileName();
  void SetOutputFolder(const char* path); // session folder (recording, exports)
  const char* GetOutputFolder();
  void SetEventsFile(const char* path); // task design: events.tsv or .prt ("": the blocks of Period)
  const char* GetEventsFile();
  void SetContrast(const char* contrast); // e.g. "finger-foot" ("": every condition +1)
  const char* GetContrast();
  void SetPeriod(double periodS); // task + rest, s
  double GetPeriod();
  void SetWindow(double windowS); // s
  double GetWindow();
  void SetMethod(int method); // 0 CCA, 1 GLM
  int GetMethod();
  void SetTaskFirst(int taskFirst);
  int GetTaskFirst();
  void SetRunStart(int index); // the run's first acquisition number (-1: the source's)
  int GetRunStart();
  void SetTriggerOffset(double offsetS); // s from the paradigm's start to that acquisition
  double GetTriggerOffset();
  // Where the glow shows (neuroglow::ChooseGlowThreshold): a statistic, else an uncorrected p, else FDR q.
  void SetFdr(double q); // 0: not by FDR
  double GetFdr();
  void SetPBelow(double p); // 0: not by p
  double GetPBelow();
  void SetShowAbove(double statistic); // rho or t (0: the method's default when neither above)
  double GetShowAbove();
  void SetCensorFd(double fdMm); // volumes moving more are left out of the maps (0: off)
  double GetCensorFd();
  void SetMotionRegressors(int on); // the 6 realignment parameters regressed out of the statistic
  int GetMotionRegressors();
  void SetMotionDerivatives(int on); // and their change per volume
  int GetMotionDerivatives();
  void SetPolynomialDrift(int on); // drift beyond the linear (ActivitySettings::polynomialDrift)
  int GetPolynomialDrift();
  void SetIllumination(int illumination); // AL and AE (the glow)
  int GetIllumination();
  void SetBrainExtraction(int on); // 1: show and light the brain alone (SessionOptions::brain "auto"), 0: the whole T1
  int GetBrainExtraction();
  void SetBrainTemplate(const char* folder); // ch2.nii.gz + ch2bet.nii.gz ("": the default folder)
  const char* GetBrainTemplate();
  /// Neurofeedback (docs/feedback.md): the target region (a mask, or aal:LABEL; "": none), a
  /// reference region, where the values go (udp:// or tcp://; "": recorded and shown only),
  /// the value (0 percent signal change, 1 the map's mean, 2 target minus reference).
  void SetFeedbackRegion(const char* region);
  const char* GetFeedbackRegion();
  void SetFeedbackReference(const char* region);
  const char* GetFeedbackReference();
  void SetFeedbackDestination(const char* uri);
  const char* GetFeedbackDestination();
  void SetFeedbackKind(int kind);
  int GetFeedbackKind();
  /// A scanner trigger pulse now (the trigger key): the running session's timings count from it.
  void PulseTrigger();
  void SetResume(int resume); // 1: continue the session recorded in OutputFolder
  int GetResume();            //    (after a crash) instead of starting one there

  /// 1 starts the session with the current properties, 0 stops it (the exports are written).
  void SetRunning(int running);
  vtkGetMacro(Running, int);

  /// One line: the last failure to start, or empty.
  const char* GetLastError() const { return this->LastError.c_str(); }
  /// True once a finite source (a replay) has been processed to its end.
  bool IsDrained() const;

  /// The status's time course follows the voxel at this T1 point (RAS mm) ...
  void FollowVoxelAt(double x, double y, double z);
  /// ... or the map's most active voxel (the default).
  void FollowPeak();
  /// Follows the voxel the slice mosaic (output 4) shows at pixel (x, y), rows from the top;
  /// between the slices, the peak again.
  void FollowMosaicPixel(int x, int y);
  /// Counts the snapshots taken in (and the end of a finite source): a client compares it
  /// with the last it saw before updating and fetching the outputs.
  int GetSnapshotVersion();
  /// The subject's cue now, on the acquisition clock of this process: 0 none, 1 task, 2 rest.
  int GetCue();

#ifndef __VTK_WRAP__
  /// The newest snapshot (null before a session started), for the operator panel (builtin).
  std::shared_ptr<const neuroglow::SessionStatus> GetSnapshot() const;
#endif

  vtkTypeBool ProcessRequest(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  /// Includes the time of the newest snapshot, so that an update after it re-executes.
  vtkMTimeType GetMTime() override;

protected:
  vtkNeuroGlowSession();
  ~vtkNeuroGlowSession() override;
  int FillOutputPortInformation(int port, vtkInformation* info) override;

private:
  vtkNeuroGlowSession(const vtkNeuroGlowSession&) = delete;
  void operator=(const vtkNeuroGlowSession&) = delete;
  int RequestData(vtkInformationVector* outputs);
  /// report.html in the session folder (Logic/Report), once the session has stopped.
  void WriteReport();
  /// Output 3 from the snapshot's displayed T1 (converted once per T1, shared after).
  void FillShownT1(vtkImageData* output, const neuroglow::SessionStatus* status);

  std::unique_ptr<neuroglow::SessionOptions> Options; // what the properties set
  std::string FeedbackRegion, FeedbackReference;      // as given: Options->feedback.regions from them
  void SetFeedbackRegions();
  std::string LastError;
  int Running = 0;
  std::unique_ptr<neuroglow::LiveSession> Session;
  std::shared_ptr<const neuroglow::SessionStatus> Seen; // the snapshot the outputs show
  bool SeenDrained = false;                             // and whether the source had ended
  vtkTimeStamp SnapshotTime;
  long SnapshotVersion = 0, MosaicVersion = 0;
  /// The session folder with this host's name: "host:/folder".
  std::string Where() const;
  /// Output 3's image, remade only when the session's displayed T1 changes (not per map), so
  /// that a view does not upload the T1 again with every map.
  std::shared_ptr<const neuroglow::Volume> ShownT1Source;
  vtkSmartPointer<vtkImageData> ShownT1;
};

#endif
