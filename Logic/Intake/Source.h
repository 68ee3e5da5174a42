#pragma once
// The one interface for live fMRI input. A Source runs on its own thread between Start() and
// Stop() and hands complete volumes to a VolumeSink. A URI chooses it:
//   replay:PATH[?speed=N&tr=S]   a 4D NIfTI, a folder of 3D NIfTI files, or a recorded session
//                                folder, paced at TR (N times faster; speed=0: no pacing)
//   folder:DIR[?poll=1&gap_wait=S&settle=S&slices=N]
//                                a scanner's real-time export folder (DICOM, NIfTI)
//   igtl://HOST:PORT[?max_mb=M&allow=IP,IP]
//                                an OpenIGTLink IMAGE server (HOST must be an address to bind)

#include "AcquiredVolume.h"

#include <atomic>
#include <map>
#include <memory>
#include <string>
#include <thread>

namespace neuroglow
{

class Source
{
public:
  virtual ~Source() = default;
  Source() = default;
  Source(const Source&) = delete;
  Source& operator=(const Source&) = delete;

  /// Starts the source's thread. Throws InputError when it cannot start (a missing folder,
  /// a port in use). The sink must outlive Stop().
  virtual void Start(VolumeSink& sink) = 0;
  /// Stops and joins the thread; nothing is delivered after it returns. Idempotent.
  virtual void Stop() = 0;
  /// True once a finite source (a replay) has delivered everything.
  virtual bool Finished() const { return false; }
  /// The URI it was opened from.
  virtual std::string Describe() const = 0;
};

/// A Source whose work runs on one thread: Start() prepares (and may refuse), then runs
/// Run() on the thread until Stop() clears KeepRunning() and joins it. Derived classes call
/// Stop() in their own destructor, before their members go.
class ThreadedSource : public Source
{
public:
  void Start(VolumeSink& sink) final;
  void Stop() final;

protected:
  /// Called by Start() before the thread starts; throws InputError to refuse.
  virtual void Prepare() {}
  /// The thread's work; returns when KeepRunning() turns false (or when finished).
  virtual void Run(VolumeSink& sink) = 0;
  /// Called by Stop() after the thread has been joined.
  virtual void Finish() {}
  bool KeepRunning() const { return this->Running; }
  const std::atomic<bool>& RunningFlag() const { return this->Running; }

private:
  std::atomic<bool> Running{ false };
  std::thread Worker;
};

/// A parsed source URI: scheme, the part before '?', and its key=value options.
struct SourceUri
{
  std::string scheme; // "replay", "folder", "igtl"
  std::string target; // path, or HOST:PORT
  std::map<std::string, std::string> options;

  /// Throws InputError on an unknown scheme or a malformed option.
  static SourceUri Parse(const std::string& uri);
  /// The option as a number; `fallback` when absent. Throws InputError when not a number.
  double Number(const std::string& key, double fallback) const;
  /// Throws InputError naming any option not in `known`.
  void RequireOnly(std::initializer_list<const char*> known) const;
};

/// Opens the source a URI names (not yet started). Throws InputError on a bad URI.
std::unique_ptr<Source> OpenSource(const std::string& uri);

} // namespace neuroglow
