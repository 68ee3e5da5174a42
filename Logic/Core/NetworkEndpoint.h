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

} // namespace neuroglow
