// OpenIGTLink: the IMAGE codec against libopenigtlink's own packing, and the server against
// libopenigtlink's client socket, with broken, hostile and vanishing clients.
#include "IgtlImageCodec.h"
#include "IgtlSender.h"
#include "IgtlServerSource.h"
#include "InputError.h"
#include "IntakeFixtures.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <thread>

using namespace neuroglow;
using namespace neuroglow::testing;

namespace
{
Volume TiltedVolume(float base)
{
  Volume v = PatternVolume(10, 9, 7, base);
  Geometry g = v.GetGeometry();
  g.direction = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  g.spacing = { 2.5, 2.5, 3.5 };
  g.origin = { -80.25, 12.5, -30.0 };
  Volume tilted(g);
  tilted.Data() = v.Data();
  return tilted;
}

// Peak resident memory of this process so far (kB): a 4 GB allocation would show.
long PeakResidentKb()
{
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

std::unique_ptr<IgtlServerSource> StartServer(CollectingSink& sink, const std::string& options = "")
{
  auto server = std::make_unique<IgtlServerSource>(SourceUri::Parse("igtl://127.0.0.1:0" + options));
  server->Start(sink);
  return server;
}
} // namespace

TEST(IgtlImageCodec, RoundTripsVoxelsBitForBitAndGeometryToFloatPrecision)
{
  for (const char* type : { "uint8", "int16", "uint16", "float32" })
  {
    SCOPED_TRACE(type);
    const Volume v = TiltedVolume(std::string(type) == "float32" ? -3.25f : 10.0f);
    const std::vector<unsigned char> message = EncodeIgtlImage(v, type, "run-1");
    const IgtlHeader header = ParseIgtlHeader(message.data());
    EXPECT_EQ(header.type, "IMAGE");
    EXPECT_EQ(header.device, "run-1");
    EXPECT_EQ(header.bodyBytes, message.size() - IgtlHeaderBytes);
    const IgtlImage back = DecodeIgtlImage(message);
    EXPECT_EQ(back.storedType, type);
    EXPECT_EQ(back.device, "run-1");
    EXPECT_EQ(back.volume.Data(), v.Data());
    EXPECT_TRUE(back.volume.GetGeometry().SameGrid(v.GetGeometry(), 1e-4));
  }
}

TEST(IgtlImageCodec, RefusesACorruptedBodyAndSizesThatDisagree)
{
  std::vector<unsigned char> message = EncodeIgtlImage(TiltedVolume(0), "int16", "run");
  std::vector<unsigned char> corrupt = message;
  corrupt[IgtlHeaderBytes + 200] ^= 0x5a;
  try
  {
    DecodeIgtlImage(corrupt);
    FAIL() << "a corrupted body was accepted";
  }
  catch (const InputError& e)
  {
    EXPECT_NE(std::string(e.what()).find("CRC"), std::string::npos) << e.what();
  }
  std::vector<unsigned char> shorter(message.begin(), message.end() - 10);
  EXPECT_THROW(DecodeIgtlImage(shorter), InputError);
  EXPECT_THROW(EncodeIgtlImage(TiltedVolume(0.5f), "int16", "run"), InputError); // 0.5 is no int16
}

TEST(IgtlServer, RecordsWhatTwoClientsSendInArrivalOrderBitForBit)
{
  CollectingSink sink;
  auto server = StartServer(sink);
  EXPECT_EQ(server->Describe().rfind("igtl://127.0.0.1:", 0), 0u);
  {
    IgtlSender first("127.0.0.1", server->Port());
    first.Send(TiltedVolume(0), "int16", "epi");
    first.Send(TiltedVolume(1), "int16", "epi");
    ASSERT_TRUE(sink.WaitFor(2, 10.0));
  }
  IgtlSender second("127.0.0.1", server->Port()); // the sender reconnects
  second.Send(TiltedVolume(2), "int16", "epi");
  ASSERT_TRUE(sink.WaitFor(3, 10.0));
  server->Stop();
  const auto volumes = sink.Volumes();
  for (int n = 0; n < 3; ++n)
  {
    EXPECT_EQ(volumes[n].index, n);
    EXPECT_EQ(volumes[n].series, "epi");
    EXPECT_EQ(volumes[n].storedType, "int16");
    EXPECT_EQ(volumes[n].volume.Data(), TiltedVolume(static_cast<float>(n)).Data());
  }
}

TEST(IgtlServer, DropsABrokenConnectionWithOneLineAndKeepsServing)
{
  CollectingSink sink;
  auto server = StartServer(sink);
  const std::vector<unsigned char> good = EncodeIgtlImage(TiltedVolume(0), "uint16", "epi");
  {
    // A corrupted body: CRC mismatch.
    IgtlSender s("127.0.0.1", server->Port());
    std::vector<unsigned char> corrupt = good;
    corrupt.back() ^= 1;
    s.SendBytes(corrupt);
    ASSERT_TRUE(sink.WaitForMessage("CRC mismatch", 10.0));
  }
  {
    // A header claiming a 4 GB body: refused before anything is allocated.
    IgtlSender s("127.0.0.1", server->Port());
    std::vector<unsigned char> huge(good.begin(), good.begin() + IgtlHeaderBytes);
    const std::uint64_t claim = std::uint64_t(4) << 30;
    for (int b = 0; b < 8; ++b)
    {
      huge[42 + b] = static_cast<unsigned char>(claim >> (8 * (7 - b)));
    }
    const long before = PeakResidentKb();
    s.SendBytes(huge);
    ASSERT_TRUE(sink.WaitForMessage("over the limit", 10.0));
    EXPECT_LT(PeakResidentKb() - before, 64 * 1024) << "the claim was allocated";
  }
  {
    // A client that goes away in the middle of a message.
    IgtlSender s("127.0.0.1", server->Port());
    s.SendBytes(std::vector<unsigned char>(good.begin(), good.begin() + good.size() / 2));
  }
  ASSERT_TRUE(sink.WaitForMessage("disconnected in the middle of a IMAGE message", 10.0));
  {
    // A header whose type is not text.
    IgtlSender s("127.0.0.1", server->Port());
    std::vector<unsigned char> junk(IgtlHeaderBytes, 0x01);
    s.SendBytes(junk);
    ASSERT_TRUE(sink.WaitForMessage("not printable", 10.0));
  }
  IgtlSender after("127.0.0.1", server->Port());
  after.Send(TiltedVolume(5), "uint16", "epi");
  ASSERT_TRUE(sink.WaitFor(1, 10.0));
  server->Stop();
  ASSERT_EQ(sink.Volumes().size(), 1u);
  EXPECT_EQ(sink.Volumes()[0].volume.Data(), TiltedVolume(5).Data());
  EXPECT_EQ(sink.CountMessages("CRC mismatch"), 1u);
}

TEST(IgtlServer, IgnoresAnotherDeviceAndAChangedGrid)
{
  CollectingSink sink;
  auto server = StartServer(sink);
  IgtlSender s("127.0.0.1", server->Port());
  s.Send(TiltedVolume(0), "int16", "epi");
  s.Send(TiltedVolume(0), "int16", "localizer");
  s.Send(PatternVolume(10, 9, 8, 0), "int16", "epi");
  s.Send(TiltedVolume(1), "int16", "epi");
  ASSERT_TRUE(sink.WaitFor(2, 10.0));
  ASSERT_TRUE(sink.WaitForMessage("differs from the run's", 5.0));
  server->Stop();
  EXPECT_EQ(sink.Volumes().size(), 2u);
  EXPECT_EQ(sink.CountMessages("another series (localizer"), 1u);
}

TEST(IgtlServer, BindsToLoopbackByDefaultAndHonoursTheAllowList)
{
  CollectingSink sink;
  // Bound to 127.0.0.1 only: even 127.0.0.2, another address of this very machine, cannot
  // reach it (a server bound to every address would accept there).
  {
    auto loopback = StartServer(sink);
    EXPECT_THROW(IgtlSender("127.0.0.2", loopback->Port()), InputError);
    IgtlServerSource everywhere(SourceUri::Parse("igtl://0.0.0.0:0"));
    everywhere.Start(sink);
    EXPECT_NO_THROW(IgtlSender("127.0.0.2", everywhere.Port()));
  }
  auto server = StartServer(sink, "?allow=10.1.2.3");
  try
  {
    IgtlSender s("127.0.0.1", server->Port());
    s.Send(TiltedVolume(0), "int16", "epi");
  }
  catch (const InputError&)
  {
    // the server may close before the send completes
  }
  ASSERT_TRUE(sink.WaitForMessage("not in the allow list", 10.0));
  server->Stop();
  EXPECT_TRUE(sink.Volumes().empty());
  EXPECT_THROW(IgtlServerSource(SourceUri::Parse("igtl://scanner.example:18944")), InputError);
  EXPECT_THROW(IgtlServerSource(SourceUri::Parse("igtl://127.0.0.1:99999")), InputError);
  EXPECT_THROW(IgtlServerSource(SourceUri::Parse("igtl://127.0.0.1:18944?allow=everyone")), InputError);
}

TEST(IgtlServer, RefusesAPortInUse)
{
  CollectingSink sink;
  auto server = StartServer(sink);
  IgtlServerSource second(SourceUri::Parse("igtl://127.0.0.1:" + std::to_string(server->Port())));
  EXPECT_THROW(second.Start(sink), InputError);
}
