#include "GlowLightingWorker.h"

#include <chrono>
#include <exception>

namespace neuroglow
{
namespace
{
/// Thrown from AL's progress to abandon it for newer work.
struct Abandoned
{
};
} // namespace

GlowLightingWorker::GlowLightingWorker()
  : Published(std::make_shared<const GlowLight>())
{
}

std::shared_ptr<GlowLightingWorker> GlowLightingWorker::Start(const std::optional<GlowRequest>& initial)
{
  std::shared_ptr<GlowLightingWorker> worker(new GlowLightingWorker());
  auto first = std::make_shared<GlowLight>();
  first->feedback = worker;
  worker->Published = std::move(first);
  worker->Next.request = initial;
  worker->Thread = std::thread([raw = worker.get()] { raw->Run(); });
  return worker;
}

GlowLightingWorker::~GlowLightingWorker()
{
  this->Stop();
}

void GlowLightingWorker::Stop()
{
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    this->Stopping = true;
  }
  this->Changed.notify_all();
  if (this->Thread.joinable())
  {
    this->Thread.join();
  }
}

void GlowLightingWorker::SetObserver(Observer observer)
{
  std::lock_guard<std::recursive_mutex> lock(this->ObserverMutex);
  this->Told = std::move(observer);
}

void GlowLightingWorker::SetAnatomy(std::shared_ptr<const Volume> t1)
{
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    this->Next.anatomy = std::move(t1);
  }
  this->Changed.notify_all();
}

void GlowLightingWorker::SetActivity(std::shared_ptr<const Volume> map, const Eigen::Matrix4d& fmriToT1, long mapId)
{
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    this->Next.haveMap = true;
    this->Next.map = std::move(map);
    this->Next.fmriToT1 = fmriToT1;
    this->Next.mapId = mapId;
  }
  this->Changed.notify_all();
}

void GlowLightingWorker::Request(const GlowRequest& request)
{
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    this->Next.request = request;
  }
  this->Changed.notify_all();
  std::lock_guard<std::recursive_mutex> lock(this->ObserverMutex);
  if (this->Told.requested)
  {
    this->Told.requested();
  }
}

void GlowLightingWorker::Displayed(long mapId, Clock::time_point uploaded, Clock::time_point frameDone)
{
  std::lock_guard<std::recursive_mutex> lock(this->ObserverMutex);
  if (this->Told.displayed)
  {
    this->Told.displayed(mapId, uploaded, frameDone);
  }
}

std::shared_ptr<const GlowLight> GlowLightingWorker::Current() const
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  return this->Published;
}

bool GlowLightingWorker::Idle() const
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  return !this->Busy && this->Next.Empty();
}

bool GlowLightingWorker::WaitUntilIdle(double seconds) const
{
  std::unique_lock<std::mutex> lock(this->Mutex);
  return this->Changed.wait_for(
    lock, std::chrono::duration<double>(seconds), [this] { return !this->Busy && this->Next.Empty(); });
}

int GlowLightingWorker::AmbientLightComputations() const
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  return this->LightComputations;
}

void GlowLightingWorker::Tell(const std::string& problem)
{
  std::lock_guard<std::recursive_mutex> lock(this->ObserverMutex);
  if (this->Told.problem)
  {
    this->Told.problem(problem);
  }
}

void GlowLightingWorker::Publish(double glowMs)
{
  auto light = std::make_shared<GlowLight>(this->Lighting.Result());
  light->feedback = this->weak_from_this();
  std::shared_ptr<const GlowLight> frozen = std::move(light);
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    this->Published = frozen;
    this->LightComputations = this->Lighting.AmbientLightComputations();
  }
  std::lock_guard<std::recursive_mutex> lock(this->ObserverMutex);
  if (this->Told.published)
  {
    this->Told.published(frozen, glowMs);
  }
}

bool GlowLightingWorker::TakeWork()
{
  Waiting work;
  {
    std::unique_lock<std::mutex> lock(this->Mutex);
    this->Busy = false;
    this->Changed.notify_all(); // WaitUntilIdle
    this->Changed.wait(lock, [this] {
      return this->Stopping || !this->Next.Empty() || this->Lighting.LightPending() || this->Lighting.GlowPending();
    });
    if (this->Stopping)
    {
      return false;
    }
    work = std::move(this->Next);
    this->Next = Waiting();
    this->Busy = true;
  }
  try
  {
    if (work.anatomy)
    {
      this->Lighting.SetAnatomy(std::move(work.anatomy));
    }
    if (work.request)
    {
      const GlowLighting::Work redo = this->Lighting.Apply(*work.request);
      std::lock_guard<std::recursive_mutex> lock(this->ObserverMutex);
      if (!redo.why.empty() && this->Told.relighting)
      {
        this->Told.relighting("a view draws with other " + redo.why + " than the lighting had: " +
          (redo.light ? "AL and the glow are" : "the glow is") + " recomputed in the background");
      }
    }
    if (work.haveMap)
    {
      this->Lighting.SetActivity(std::move(work.map), work.fmriToT1, work.mapId);
    }
  }
  catch (const std::exception& e)
  {
    this->Tell(std::string("lighting: ") + e.what());
  }
  return true;
}

void GlowLightingWorker::Run()
{
  while (this->TakeWork())
  {
    try
    {
      if (this->Lighting.GlowPending())
      {
        this->Lighting.UpdateGlow();
        this->Publish(this->Lighting.LastGlowMs());
      }
      if (this->Lighting.LightPending())
      {
        this->Lighting.UpdateAmbientLight([this](double fraction) {
          {
            std::lock_guard<std::mutex> lock(this->Mutex);
            if (this->Stopping || this->Next.request || this->Next.anatomy)
            {
              throw Abandoned(); // newer inputs: start again from them
            }
          }
          std::lock_guard<std::recursive_mutex> lock(this->ObserverMutex);
          if (this->Told.lightProgress)
          {
            this->Told.lightProgress(fraction);
          }
        });
        this->Publish(0.0);
      }
    }
    catch (const Abandoned&)
    {
    }
    catch (const std::exception& e)
    {
      this->Lighting.SkipPending(); // not again until the inputs change
      this->Tell(std::string("lighting: ") + e.what());
    }
  }
}

} // namespace neuroglow
