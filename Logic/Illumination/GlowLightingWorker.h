#pragma once
// GlowLighting on a thread of its own, so that nothing that draws or acquires ever waits for
// illumination: the owner hands it the T1 and each new activity map, the views hand it what
// they draw with (GlowFeedback), and it publishes each finished GlowLight as an immutable
// snapshot. Work is coalesced: of several maps waiting only the newest is lit (AE follows the
// emission by differences, so a skipped map costs nothing later), and a newer request
// abandons an AL computation under way (the previous AL stays published meanwhile). Per
// round: the glow first (cE, AE: tens of ms), then AL (seconds), so a new map is never
// queued behind an AL started in the same round.

#include "GlowLighting.h"

#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

namespace neuroglow
{

class GlowLightingWorker final
  : public GlowFeedback
  , public std::enable_shared_from_this<GlowLightingWorker>
{
public:
  /// What the owner is told (on the worker's thread, or the view's for Displayed).
  struct Observer
  {
    /// A new lighting is published; `glowMs` is the cE + AE time when the glow changed (else 0).
    std::function<void(const std::shared_ptr<const GlowLight>&, double glowMs)> published;
    /// A view said what it draws with (GlowFeedback::Request): a view takes part.
    std::function<void()> requested;
    /// AL progress, 0..1, while it is being computed.
    std::function<void(double)> lightProgress;
    /// A view showed a map (GlowFeedback::Displayed, passed on).
    std::function<void(long, Clock::time_point, Clock::time_point)> displayed;
    /// A problem with the inputs, one line (the lighting stays as it was).
    std::function<void(const std::string&)> problem;
    /// A view's request changed the lighting: what changed and what is recomputed, one line.
    std::function<void(const std::string&)> relighting;
  };

  /// Starts the thread. `initial`: what to light for before any view says (none: wait for one).
  static std::shared_ptr<GlowLightingWorker> Start(const std::optional<GlowRequest>& initial = std::nullopt);
  ~GlowLightingWorker() override;
  GlowLightingWorker(const GlowLightingWorker&) = delete;
  GlowLightingWorker& operator=(const GlowLightingWorker&) = delete;

  /// Who is told what happens; after SetObserver({}) returns, no callback runs any more.
  void SetObserver(Observer observer);

  void SetAnatomy(std::shared_ptr<const Volume> t1);
  /// A new activity map to light (fMRI grid, scalar), its fMRI world -> T1 world matrix and id.
  void SetActivity(std::shared_ptr<const Volume> map, const Eigen::Matrix4d& fmriToT1, long mapId);
  void Request(const GlowRequest& request) override;
  void Displayed(long mapId, Clock::time_point uploaded, Clock::time_point frameDone) override;

  /// The newest published lighting (never null).
  std::shared_ptr<const GlowLight> Current() const;
  /// True when nothing is waiting or being computed.
  bool Idle() const;
  /// Waits until Idle() or `seconds` pass; true if idle.
  bool WaitUntilIdle(double seconds) const;
  int AmbientLightComputations() const;
  /// Stops the thread (work under way is abandoned). Idempotent.
  void Stop();

private:
  GlowLightingWorker();
  void Run();
  /// Takes what waits into `lighting`; false when stopping.
  bool TakeWork();
  void Publish(double glowMs);
  void Tell(const std::string& problem);

  GlowLighting Lighting; // the worker thread's alone
  struct Waiting
  {
    std::shared_ptr<const Volume> anatomy;
    std::optional<GlowRequest> request;
    bool haveMap = false;
    std::shared_ptr<const Volume> map;
    Eigen::Matrix4d fmriToT1 = Eigen::Matrix4d::Identity();
    long mapId = -1;
    bool Empty() const { return !this->anatomy && !this->request && !this->haveMap; }
  };
  mutable std::mutex Mutex;
  mutable std::condition_variable Changed;
  Waiting Next;
  bool Busy = false, Stopping = false;
  std::shared_ptr<const GlowLight> Published;
  int LightComputations = 0;
  std::recursive_mutex ObserverMutex; // held while a callback runs
  Observer Told;
  std::thread Thread;
};

} // namespace neuroglow
