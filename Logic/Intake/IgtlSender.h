#pragma once
// The scanner side of OpenIGTLink, for demos, tests and benchmarks: connects to a server and
// sends volumes as IMAGE messages (encoded by libopenigtlink, see IgtlImageCodec). Plain
// POSIX sockets, like the server: libopenigtlink's socket classes print debug text on
// failures, and a closed peer must be an error message, not SIGPIPE.

#include "Volume.h"

#include <string>
#include <vector>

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
  int Socket = -1;
  std::string Peer;
};

} // namespace neuroglow
