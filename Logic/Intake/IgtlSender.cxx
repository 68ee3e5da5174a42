#include "IgtlSender.h"

#include "IgtlImageCodec.h"
#include "InputError.h"

#include <igtlClientSocket.h>

namespace neuroglow
{

struct IgtlSender::Connection
{
  igtl::ClientSocket::Pointer socket = igtl::ClientSocket::New();
};

IgtlSender::IgtlSender(const std::string& host, int port)
  : Socket(std::make_unique<Connection>())
  , Peer(host + ":" + std::to_string(port))
{
  if (this->Socket->socket->ConnectToServer(host.c_str(), port) != 0)
  {
    throw InputError("igtl://" + this->Peer + ": cannot connect (is the receiver running?)");
  }
}

IgtlSender::~IgtlSender()
{
  this->Socket->socket->CloseSocket();
}

void IgtlSender::Send(const Volume& volume, const std::string& storedType, const std::string& device)
{
  this->SendBytes(EncodeIgtlImage(volume, storedType, device));
}

void IgtlSender::SendBytes(const std::vector<unsigned char>& bytes)
{
  if (this->Socket->socket->Send(bytes.data(), static_cast<int>(bytes.size())) == 0)
  {
    throw InputError("igtl://" + this->Peer + ": connection lost while sending");
  }
}

} // namespace neuroglow
