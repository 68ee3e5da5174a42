#pragma once
// The scanner side of OpenIGTLink, for demos, tests and benchmarks: connects to a server and
// sends volumes as IMAGE messages (libopenigtlink's client socket).

#include "Volume.h"

#include <memory>
#include <string>
#include <vector>

namespace igtl
{
class ClientSocket;
}

namespace neuroglow
{

class IgtlSender
{
public:
  /// Connects; throws InputError when the server cannot be reached.
  IgtlSender(const std::string& host, int port);
  ~IgtlSender();
  IgtlSender(const IgtlSender&) = delete;
  IgtlSender& operator=(const IgtlSender&) = delete;

  /// Sends one volume as `storedType`; throws InputError when the connection is lost.
  void Send(const Volume& volume, const std::string& storedType, const std::string& device);
  /// Sends raw bytes as they are (tests use it to send broken messages).
  void SendBytes(const std::vector<unsigned char>& bytes);

private:
  struct Connection;
  std::unique_ptr<Connection> Socket;
  std::string Peer;
};

} // namespace neuroglow
