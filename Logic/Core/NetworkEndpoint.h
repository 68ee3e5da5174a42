#pragma once
// HOST:PORT as NeuroGlow's network ends take it (the OpenIGTLink server, the feedback
// output): IPv4 addresses only, 127.0.0.1 when HOST is empty or "localhost", so that nothing
// listens on, or sends to, the scanner network unless the operator writes its address; and
// the `allow=IP,IP` list that further limits who may connect (or, for a sender, where to).

#include <set>
#include <string>

namespace neuroglow
{

struct NetworkEndpoint
{
  std::string host = "127.0.0.1"; // IPv4, dotted
  int port = 0;                   // 0-65535 (0: any free port, for a listener)
};

/// Parses "HOST:PORT", "HOST" or ":PORT" (`defaultPort` when no port is given). `what` names
/// the item in the InputError thrown for a host that is not IPv4 or a port out of range.
NetworkEndpoint ParseEndpoint(const std::string& target, int defaultPort, const std::string& what);

/// Parses "IP,IP,...". Throws InputError naming an entry that is not an IPv4 address.
std::set<std::string> ParseAllowList(const std::string& list, const std::string& what);

/// 127.0.0.0/8.
bool IsLoopback(const std::string& ipv4);

/// A TCP socket listening on `endpoint` (SO_REUSEADDR, close-on-exec); `boundPort` gets the
/// port it took (useful with port 0). Throws InputError "<what>: cannot listen (reason)".
int ListenTcp(const NetworkEndpoint& endpoint, int backlog, const std::string& what, int& boundPort);

/// A client of `listener` that connected within `pollMs` ms (socket -1 when none did).
struct AcceptedClient
{
  int socket = -1;
  std::string ip;   // dotted IPv4, for an allow list
  std::string peer; // "IP:port", for the log
};
AcceptedClient AcceptWithin(int listener, int pollMs);

} // namespace neuroglow
