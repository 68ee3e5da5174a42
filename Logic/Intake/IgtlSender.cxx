#include "IgtlSender.h"

#include "IgtlImageCodec.h"
#include "InputError.h"

#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace neuroglow
{

IgtlSender::IgtlSender(const std::string& host, int port)
  : Peer(host + ":" + std::to_string(port))
{
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  if (getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found) != 0 || !found)
  {
    throw InputError("igtl://" + this->Peer + ": unknown host");
  }
  this->Socket = socket(found->ai_family, found->ai_socktype | SOCK_CLOEXEC, found->ai_protocol);
  const bool connected = this->Socket >= 0 && connect(this->Socket, found->ai_addr, found->ai_addrlen) == 0;
  const std::string reason = std::strerror(errno);
  freeaddrinfo(found);
  if (!connected)
  {
    if (this->Socket >= 0)
    {
      close(this->Socket);
    }
    throw InputError("igtl://" + this->Peer + ": cannot connect (" + reason + "; is the receiver running?)");
  }
  const int yes = 1; // one message per TR: send it now, do not wait to fill a segment
  setsockopt(this->Socket, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof(yes));
}

IgtlSender::~IgtlSender()
{
  close(this->Socket);
}

void IgtlSender::Send(const Volume& volume, const std::string& storedType, const std::string& device)
{
  this->SendBytes(EncodeIgtlImage(volume, storedType, device));
}

void IgtlSender::SendBytes(const std::vector<unsigned char>& bytes)
{
  std::size_t sent = 0;
  while (sent < bytes.size())
  {
    const ssize_t n = send(this->Socket, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR)
    {
      continue;
    }
    if (n <= 0)
    {
      throw InputError("igtl://" + this->Peer + ": connection lost while sending (" + std::strerror(errno) + ")");
    }
    sent += static_cast<std::size_t>(n);
  }
}

} // namespace neuroglow
