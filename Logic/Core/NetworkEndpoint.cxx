#include "NetworkEndpoint.h"

#include "InputError.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <cstdlib>
#include <sstream>

namespace neuroglow
{

NetworkEndpoint ParseEndpoint(const std::string& target, int defaultPort, const std::string& what)
{
  NetworkEndpoint e;
  const auto colon = target.rfind(':');
  const std::string host = colon == std::string::npos ? target : target.substr(0, colon);
  e.host = host.empty() || host == "localhost" ? "127.0.0.1" : host;
  in_addr address{};
  if (inet_pton(AF_INET, e.host.c_str(), &address) != 1)
  {
    throw InputError(what + ": HOST must be an IPv4 address (127.0.0.1, 0.0.0.0, ...)");
  }
  e.port = defaultPort;
  if (colon != std::string::npos)
  {
    const std::string port = target.substr(colon + 1);
    char* end = nullptr;
    const long p = std::strtol(port.c_str(), &end, 10);
    if (port.empty() || *end != '\0' || p < 0 || p > 65535)
    {
      throw InputError(what + ": port '" + port + "' is not 0-65535");
    }
    e.port = static_cast<int>(p);
  }
  return e;
}

std::set<std::string> ParseAllowList(const std::string& list, const std::string& what)
{
  std::set<std::string> allowed;
  std::stringstream entries(list);
  std::string ip;
  while (std::getline(entries, ip, ','))
  {
    in_addr a{};
    if (inet_pton(AF_INET, ip.c_str(), &a) != 1)
    {
      throw InputError(what + ": allow list entry '" + ip + "' is not an IPv4 address");
    }
    allowed.insert(ip);
  }
  return allowed;
}

int ListenTcp(const NetworkEndpoint& endpoint, int backlog, const std::string& what, int& boundPort)
{
  const int listener = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (listener < 0)
  {
    throw InputError(what + ": cannot create a socket (" + std::strerror(errno) + ")");
  }
  const int yes = 1;
  setsockopt(listener, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(endpoint.port));
  inet_pton(AF_INET, endpoint.host.c_str(), &address.sin_addr);
  if (bind(listener, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0 || listen(listener, backlog) != 0)
  {
    const std::string reason = std::strerror(errno);
    close(listener);
    throw InputError(what + ": cannot listen (" + reason + ")");
  }
  socklen_t length = sizeof(address);
  getsockname(listener, reinterpret_cast<sockaddr*>(&address), &length);
  boundPort = ntohs(address.sin_port);
  return listener;
}

AcceptedClient AcceptWithin(int listener, int pollMs)
{
  AcceptedClient client;
  pollfd p{ listener, POLLIN, 0 };
  if (poll(&p, 1, pollMs) <= 0)
  {
    return client;
  }
  sockaddr_in peerAddress{};
  socklen_t length = sizeof(peerAddress);
  client.socket = accept4(listener, reinterpret_cast<sockaddr*>(&peerAddress), &length, SOCK_CLOEXEC);
  if (client.socket < 0)
  {
    return client;
  }
  char ip[INET_ADDRSTRLEN] = {};
  inet_ntop(AF_INET, &peerAddress.sin_addr, ip, sizeof(ip));
  client.ip = ip;
  client.peer = client.ip + ":" + std::to_string(ntohs(peerAddress.sin_port));
  return client;
}

bool IsLoopback(const std::string& ipv4)
{
  in_addr a{};
  return inet_pton(AF_INET, ipv4.c_str(), &a) == 1 && (ntohl(a.s_addr) >> 24) == 127;
}

} // namespace neuroglow
