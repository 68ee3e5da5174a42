#include "IgtlServerSource.h"

#include "IgtlImageCodec.h"
#include "InputError.h"
#include "NetworkEndpoint.h"
#include "SeriesGuard.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <sstream>

namespace neuroglow
{
namespace
{
constexpr int MaxClients = 8;
constexpr int PollMs = 100;
// A client that stops sending in the middle of a message for this long is dropped.
constexpr int StallSeconds = 10;

enum class ReadResult
{
  Complete,
  Closed, // the peer closed (0 bytes read)
  Stalled,
  Stopped, // the server is stopping
  Failed
};

// Reads exactly `size` bytes; `started` says whether a partial read counts as mid-message.
ReadResult ReadFully(int fd, unsigned char* data, std::size_t size, const std::atomic<bool>& running, bool idleAllowed)
{
  std::size_t got = 0;
  int idleMs = 0;
  while (got < size)
  {
    if (!running)
    {
      return ReadResult::Stopped;
    }
    pollfd p{ fd, POLLIN, 0 };
    const int ready = poll(&p, 1, PollMs);
    if (ready == 0)
    {
      idleMs += PollMs;
      if ((got > 0 || !idleAllowed) && idleMs >= StallSeconds * 1000)
      {
        return ReadResult::Stalled;
      }
      continue;
    }
    if (ready < 0 && errno != EINTR)
    {
      return ReadResult::Failed;
    }
    const ssize_t n = recv(fd, data + got, size - got, 0);
    if (n == 0)
    {
      return ReadResult::Closed;
    }
    if (n < 0)
    {
      if (errno == EINTR || errno == EAGAIN)
      {
        continue;
      }
      return ReadResult::Failed;
    }
    got += static_cast<std::size_t>(n);
    idleMs = 0;
  }
  return ReadResult::Complete;
}
} // namespace

IgtlServerSource::IgtlServerSource(const SourceUri& uri)
  : Guard(std::make_unique<SeriesGuard>())
{
  uri.RequireOnly({ "max_mb", "allow" });
  const NetworkEndpoint endpoint = ParseEndpoint(uri.target, this->RequestedPort, "igtl://" + uri.target);
  this->Host = endpoint.host;
  this->RequestedPort = endpoint.port;
  const double maxMb = uri.Number("max_mb", 256.0);
  if (!(maxMb > 0.0) || maxMb > 4096.0)
  {
    throw InputError("igtl://" + uri.target + ": max_mb must be in (0, 4096]");
  }
  this->MaxBodyBytes = static_cast<std::uint64_t>(maxMb * 1024 * 1024);
  const auto allow = uri.options.find("allow");
  if (allow != uri.options.end())
  {
    this->Allowed = ParseAllowList(allow->second, "igtl://" + uri.target);
  }
}

IgtlServerSource::~IgtlServerSource()
{
  this->Stop();
}

std::string IgtlServerSource::Describe() const
{
  return "igtl://" + this->Host + ":" + std::to_string(this->BoundPort ? this->BoundPort : this->RequestedPort);
}

void IgtlServerSource::Prepare()
{
  this->Listener = ListenTcp({ this->Host, this->RequestedPort }, MaxClients, this->Describe(), this->BoundPort);
}

void IgtlServerSource::Finish()
{
  if (this->Listener >= 0)
  {
    close(this->Listener);
    this->Listener = -1;
  }
}

void IgtlServerSource::Run(VolumeSink& sink)
{
  std::atomic<int> active{ 0 };
  while (this->KeepRunning())
  {
    const AcceptedClient accepted = AcceptWithin(this->Listener, PollMs);
    if (accepted.socket < 0)
    {
      continue;
    }
    const int client = accepted.socket;
    const std::string& peer = accepted.peer;
    if (!this->Allowed.empty() && !this->Allowed.count(accepted.ip))
    {
      sink.Report(
        LogLevel::Warning, this->Describe() + ": connection from " + peer + " refused (not in the allow list)");
      close(client);
      continue;
    }
    if (active >= MaxClients)
    {
      sink.Report(LogLevel::Warning,
        this->Describe() + ": connection from " + peer + " refused (" + std::to_string(MaxClients) +
          " clients already)");
      close(client);
      continue;
    }
    sink.Report(LogLevel::Info, this->Describe() + ": client " + peer + " connected");
    ++active;
    std::lock_guard<std::mutex> lock(this->ClientsMutex);
    this->Clients.emplace_back([this, client, peer, &sink, &active] {
      this->Serve(client, peer, sink);
      --active;
    });
  }
  // `active` lives on this stack: wait for the clients before it goes.
  std::lock_guard<std::mutex> lock(this->ClientsMutex);
  for (std::thread& t : this->Clients)
  {
    if (t.joinable())
    {
      t.join();
    }
  }
  this->Clients.clear();
}

void IgtlServerSource::Serve(int fd, std::string peer, VolumeSink& sink)
{
  const std::string who = this->Describe() + ": client " + peer;
  std::set<std::string> ignoredTypes;
  for (;;)
  {
    std::vector<unsigned char> message(IgtlHeaderBytes);
    ReadResult r = ReadFully(fd, message.data(), IgtlHeaderBytes, this->RunningFlag(), true);
    if (r == ReadResult::Closed || r == ReadResult::Stopped)
    {
      if (r == ReadResult::Closed)
      {
        sink.Report(LogLevel::Info, who + " disconnected");
      }
      break;
    }
    if (r != ReadResult::Complete)
    {
      sink.Report(LogLevel::Warning, who + " stopped in the middle of a message header; connection dropped");
      break;
    }
    IgtlHeader header;
    try
    {
      header = ParseIgtlHeader(message.data());
    }
    catch (const InputError& e)
    {
      sink.Report(LogLevel::Warning, who + ": " + e.what() + "; connection dropped");
      break;
    }
    if (header.bodyBytes > this->MaxBodyBytes)
    {
      sink.Report(LogLevel::Warning,
        who + ": message claims a body of " + std::to_string(header.bodyBytes) + " bytes, over the limit of " +
          std::to_string(this->MaxBodyBytes) + "; connection dropped");
      break;
    }
    message.resize(IgtlHeaderBytes + header.bodyBytes);
    r = ReadFully(fd, message.data() + IgtlHeaderBytes, header.bodyBytes, this->RunningFlag(), false);
    if (r == ReadResult::Stopped)
    {
      break;
    }
    if (r != ReadResult::Complete)
    {
      sink.Report(LogLevel::Warning,
        who + " disconnected in the middle of a " + header.type + " message (" + std::to_string(header.bodyBytes) +
          "-byte body); message dropped");
      break;
    }
    if (header.type != "IMAGE")
    {
      if (ignoredTypes.insert(header.type).second)
      {
        sink.Report(LogLevel::Info, who + ": " + header.type + " messages ignored (IMAGE only)");
      }
      continue;
    }
    try
    {
      this->Take(std::move(message), peer, sink);
    }
    catch (const InputError& e)
    {
      sink.Report(LogLevel::Warning, who + ": " + e.what() + "; connection dropped");
      break;
    }
  }
  close(fd);
}

void IgtlServerSource::Take(std::vector<unsigned char> message, const std::string& peer, VolumeSink& sink)
{
  IgtlImage image = DecodeIgtlImage(message);
  const SteadyTime arrival = std::chrono::steady_clock::now();
  std::lock_guard<std::mutex> lock(this->DeliverMutex);
  AcquiredVolume v;
  v.volume = std::move(image.volume);
  v.storedType = image.storedType;
  v.series = image.device;
  v.origin = "igtl " + peer;
  v.arrival = arrival;
  const std::string refusal = this->Guard->Refusal(v);
  if (!refusal.empty())
  {
    sink.Report(LogLevel::Warning, this->Describe() + ": image from " + peer + ": " + refusal);
    return;
  }
  v.index = this->NextIndex++;
  sink.Deliver(std::move(v));
}

} // namespace neuroglow
