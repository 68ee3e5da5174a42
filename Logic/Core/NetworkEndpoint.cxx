#include "NetworkEndpoint.h"

#include "InputError.h"

#include <arpa/inet.h>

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

bool IsLoopback(const std::string& ipv4)
{
  in_addr a{};
  return inet_pton(AF_INET, ipv4.c_str(), &a) == 1 && (ntohl(a.s_addr) >> 24) == 127;
}

} // namespace neuroglow
