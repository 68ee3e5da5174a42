#include "FeedbackSender.h"

#include "InputError.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <map>

namespace neuroglow
{
namespace
{
constexpr int PollMs = 100;
constexpr int MaxClients = 8;

nlohmann::json Number(double v)
{
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

sockaddr_in Address(const NetworkEndpoint& e)
{
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(e.port));
  inet_pton(AF_INET, e.host.c_str(), &a.sin_addr);
  return a;
}

class UdpFeedbackSender final : public FeedbackSender
{
public:
  explicit UdpFeedbackSender(const NetworkEndpoint& destination)
    : Destination(destination)
    , To(Address(destination))
  {
    this->Socket = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (this->Socket < 0)
    {
      throw InputError(this->Describe() + ": cannot create a socket (" + std::strerror(errno) + ")");
    }
  }
  ~UdpFeedbackSender() override { close(this->Socket); }

  void Send(const std::string& line) override
  {
    const std::string datagram = line + "\n";
    const bool sent = sendto(this->Socket, datagram.data(), datagram.size(), MSG_NOSIGNAL,
                        reinterpret_cast<const sockaddr*>(&this->To), sizeof(this->To)) >= 0;
    // Nobody listening on loopback gives ECONNREFUSED on every other send: said once until a
    // send goes through again.
    if (!sent && !this->Failing)
    {
      this->Problem(this->Describe() + ": values are not being received (" + std::strerror(errno) + ")");
    }
    this->Failing = !sent;
  }
  std::string Describe() const override
  {
    return "udp://" + this->Destination.host + ":" + std::to_string(this->Destination.port);
  }
  int Port() const override { return this->Destination.port; }

private:
  NetworkEndpoint Destination;
  sockaddr_in To;
  int Socket = -1;
  bool Failing = false;
};

class TcpFeedbackSender final : public FeedbackSender
{
public:
  TcpFeedbackSender(const NetworkEndpoint& bind, std::set<std::string> allowed)
    : Host(bind.host)
    , Allowed(std::move(allowed))
  {
    this->Listener =
      ListenTcp(bind, MaxClients, "tcp://" + bind.host + ":" + std::to_string(bind.port), this->BoundPort);
    this->Acceptor = std::thread([this] { this->Accept(); });
  }
  ~TcpFeedbackSender() override
  {
    this->Running = false;
    this->Acceptor.join();
    close(this->Listener);
    for (const auto& [socket, peer] : this->Clients)
    {
      close(socket);
    }
  }

  void Send(const std::string& line) override
  {
    const std::string text = line + "\n";
    std::lock_guard<std::mutex> lock(this->ClientsMutex);
    for (auto c = this->Clients.begin(); c != this->Clients.end();)
    {
      const ssize_t n = send(c->first, text.data(), text.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
      if (n != static_cast<ssize_t>(text.size()))
      {
        // Closed, or its buffer is full: a partial line would corrupt the stream.
        this->Problem(this->Describe() + ": client " + c->second + " dropped (" +
          (n < 0 ? std::strerror(errno) : "not reading") + ")");
        close(c->first);
        c = this->Clients.erase(c);
        continue;
      }
      ++c;
    }
  }
  std::string Describe() const override { return "tcp://" + this->Host + ":" + std::to_string(this->BoundPort); }
  int Port() const override { return this->BoundPort; }

private:
  void Accept()
  {
    while (this->Running)
    {
      const AcceptedClient accepted = AcceptWithin(this->Listener, PollMs);
      if (accepted.socket < 0)
      {
        continue;
      }
      const int client = accepted.socket;
      const std::string& peer = accepted.peer;
      std::lock_guard<std::mutex> lock(this->ClientsMutex);
      if ((!this->Allowed.empty() && !this->Allowed.count(accepted.ip)) || this->Clients.size() >= MaxClients)
      {
        this->Problem(this->Describe() + ": connection from " + peer + " refused (" +
          (this->Clients.size() >= MaxClients ? "too many clients" : "not in the allow list") + ")");
        close(client);
        continue;
      }
      this->Clients.emplace(client, peer);
    }
  }

  std::string Host;
  std::set<std::string> Allowed;
  int Listener = -1, BoundPort = 0;
  std::atomic<bool> Running{ true };
  std::mutex ClientsMutex;
  std::map<int, std::string> Clients; // socket -> peer
  std::thread Acceptor;
};
} // namespace

std::string FeedbackJsonLine(
  const FeedbackValue& value, const std::string& run, double arrivalS, double sentS, double sentUnixS)
{
  nlohmann::json line;
  line["run"] = run;
  line["index"] = value.index;
  line["acquisition_s"] = Number(value.acquisitionS);
  line["value"] = Number(value.value);
  line["raw"] = Number(value.raw);
  line["target"] = Number(value.target);
  line["reference"] = Number(value.reference);
  line["flags"] = value.flags;
  line["arrival_s"] = Number(arrivalS);
  line["sent_s"] = Number(sentS);
  line["sent_unix_s"] = Number(sentUnixS);
  return line.dump();
}

std::vector<std::string> FeedbackSender::TakeProblems()
{
  std::lock_guard<std::mutex> lock(this->ProblemsMutex);
  return std::exchange(this->Problems, {});
}

void FeedbackSender::Problem(std::string what)
{
  std::lock_guard<std::mutex> lock(this->ProblemsMutex);
  if (this->Problems.size() < 100)
  {
    this->Problems.push_back(std::move(what));
  }
}

std::unique_ptr<FeedbackSender> FeedbackSender::Open(const std::string& uri)
{
  const auto scheme = uri.find("://");
  const std::string kind = scheme == std::string::npos ? "" : uri.substr(0, scheme);
  if (kind != "udp" && kind != "tcp")
  {
    throw InputError("feedback '" + uri + "': expected udp://HOST:PORT or tcp://HOST:PORT");
  }
  std::string rest = uri.substr(scheme + 3);
  std::set<std::string> allowed;
  const auto question = rest.find('?');
  if (question != std::string::npos)
  {
    const std::string option = rest.substr(question + 1);
    if (option.rfind("allow=", 0) != 0)
    {
      throw InputError("feedback '" + uri + "': the only option is allow=IP,IP");
    }
    allowed = ParseAllowList(option.substr(6), "feedback '" + uri + "'");
    rest = rest.substr(0, question);
  }
  const NetworkEndpoint endpoint = ParseEndpoint(rest, 0, "feedback '" + uri + "'");
  if (kind == "tcp")
  {
    return std::make_unique<TcpFeedbackSender>(endpoint, std::move(allowed));
  }
  if (endpoint.port == 0)
  {
    throw InputError("feedback '" + uri + "': a UDP destination needs a port");
  }
  if (!IsLoopback(endpoint.host) && !allowed.count(endpoint.host))
  {
    throw InputError("feedback '" + uri + "': " + endpoint.host +
      " is not this machine; name it in allow=" + endpoint.host + " to send values there");
  }
  return std::make_unique<UdpFeedbackSender>(endpoint);
}

} // namespace neuroglow
