#ifndef vtkNeuroGlowSession_h
#define vtkNeuroGlowSession_h
// ParaView-facing live session (glue over Logic/Session's LiveSession). Its properties map
// onto the session's settings; `Running` starts (1) and stops (0) it. Each update hands out
// the latest immutable snapshot and never waits for processing:
//   output 0: the activity map as shown (where significant), fMRI grid, RAS world, array
//             "activity", with "pvalue"; empty before the first map
//   output 1: the motion table (acquisition, time_s, tx ty tz mm, rx ry rz rad, fd_mm, flags)
//   output 2: the status (one row: phase, counts, processing ms, latency ms, last log line)
// With `Resume`, starting continues the session recorded in the output folder: its recorded
// volumes refill the window first (LiveSession, RecordingStart::Resume).
// The GUI polls it (the Real-time fMRI panel, or a script calling UpdatePipeline()).

#include "NeuroGlowSessionSourceModule.h"
#include "vtkAlgorithm.h"

#include <memory>
#include <string>

namespace neuroglow
{
class LiveSession;
struct SessionStatus;
} // namespace neuroglow

class NEUROGLOWSESSIONSOURCE_EXPORT vtkNeuroGlowSession : public vtkAlgorithm
{
public:
  static vtkNeuroGlowSession* New();
  vtkTypeMacro(vtkNeuroGlowSession, vtkAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  vtkSetStdStringFromCharMacro(Source); // replay:..., folder:..., igtl://...
  vtkGetCharFromStdStringMacro(Source);
  vtkSetStdStringFromCharMacro(T1FileName);
  vtkGetCharFromStdStringMacro(T1FileName);
  vtkSetStdStringFromCharMacro(OutputFolder); // session folder (recording, exports)
  vtkGetCharFromStdStringMacro(OutputFolder);
  vtkSetStdStringFromCharMacro(EventsFile); // task design: events.tsv or .prt ("": the blocks of Period)
  vtkGetCharFromStdStringMacro(EventsFile);
  vtkSetStdStringFromCharMacro(Contrast); // e.g. "finger-foot" ("": every condition +1)
  vtkGetCharFromStdStringMacro(Contrast);
  vtkSetMacro(Period, double); // task + rest, s
  vtkGetMacro(Period, double);
  vtkSetMacro(Window, double); // s
  vtkGetMacro(Window, double);
  vtkSetMacro(Method, int); // 0 CCA, 1 GLM
  vtkGetMacro(Method, int);
  vtkSetMacro(TaskFirst, int);
  vtkGetMacro(TaskFirst, int);
  vtkSetMacro(RunStart, int); // the run's first acquisition number (-1: the source's)
  vtkGetMacro(RunStart, int);
  vtkSetMacro(TriggerOffset, double); // s from the paradigm's start to that acquisition
  vtkGetMacro(TriggerOffset, double);
  // Where the glow shows (neuroglow::ChooseGlowThreshold): FDR q, else an uncorrected p, else a statistic.
  vtkSetMacro(Fdr, double); // q (0: not by FDR)
  vtkGetMacro(Fdr, double);
  vtkSetMacro(PBelow, double); // uncorrected p (0: not by p)
  vtkGetMacro(PBelow, double);
  vtkSetMacro(CensorFd, double); // mm: volumes moving more are left out of the maps (0: off)
  vtkGetMacro(CensorFd, double);
  vtkSetMacro(ShowAbove, double); // rho or t (0: the method's default when neither above)
  vtkGetMacro(ShowAbove, double);
  vtkSetMacro(Illumination, int); // AL and AE (the glow)
  vtkGetMacro(Illumination, int);
  vtkSetMacro(Resume, int); // 1: continue the session recorded in OutputFolder
  vtkGetMacro(Resume, int); //    (after a crash) instead of starting one there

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

  std::string Source, T1FileName, OutputFolder, EventsFile, Contrast, LastError;
  double Period = 40.0, Window = 80.0, ShowAbove = 0.0, Fdr = 0.0, PBelow = 0.0, CensorFd = 0.0, TriggerOffset = 0.0;
  int Method = 0, TaskFirst = 1, Illumination = 1, Resume = 0, Running = 0, RunStart = -1;
  std::unique_ptr<neuroglow::LiveSession> Session;
  std::shared_ptr<const neuroglow::SessionStatus> Seen; // the snapshot the outputs show
  bool SeenDrained = false;                             // and whether the source had ended
  vtkTimeStamp SnapshotTime;
};

#endif
