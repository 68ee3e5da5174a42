#pragma once
// `igtl://HOST:PORT`: an OpenIGTLink server receiving IMAGE messages (3D Slicer's way of
// streaming images; a scanner bridge or `neuroglow send-igtl` sends them). It binds to HOST
// only — an address, 127.0.0.1 unless told otherwise — so that the scanner network cannot
// reach it by accident; `allow=IP,IP` further limits who may connect. Several clients at a
// time (a sender that reconnects); each message is checked (header fields, body size limit
// `max_mb`, CRC, sizes) before use, and a malformed or oversized one drops that connection
// with a log line while the server keeps serving. The device name is the series; volumes
// are numbered in arrival order. Other message types are read and ignored.

#include "Source.h"

#include <list>
#include <mutex>
#include <set>
#include <thread>

namespace neuroglow
{

class SeriesGuard;

class IgtlServerSource final : public ThreadedSource
{
public:
  /// Throws InputError on a malformed HOST:PORT or unknown options.
  explicit IgtlServerSource(const SourceUri& uri);
  ~IgtlServerSource() override;

  std::string Describe() const override;
  /// The bound port (useful with port 0: any free port).
  int Port() const { return this->BoundPort; }

private:
  /// Binds and listens; throws InputError when the address cannot be bound (port in use).
  void Prepare() override;
  /// Accepts clients, one thread each, until stopped; then joins them.
  void Run(VolumeSink& sink) override;
  void Finish() override;
  void Serve(int socket, std::string peer, VolumeSink& sink);
  void Take(std::vector<unsigned char> message, const std::string& peer, VolumeSink& sink);

  std::string Host;
  int RequestedPort = 18944, BoundPort = 0;
  std::uint64_t MaxBodyBytes = 0;
  std::set<std::string> Allowed; // empty: anyone who can reach HOST
  int Listener = -1;
  std::mutex ClientsMutex;
  std::list<std::thread> Clients;
  std::mutex DeliverMutex; // one delivery at a time, in arrival order
  std::unique_ptr<SeriesGuard> Guard;
  long NextIndex = 0;
};

} // namespace neuroglow
