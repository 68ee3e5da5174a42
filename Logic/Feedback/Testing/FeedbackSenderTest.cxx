// The feedback transports, through real loopback sockets.
#include "FeedbackSender.h"

#include "TestData.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <thread>

namespace neuroglow
{
namespace
{
sockaddr_in Loopback(int port)
{
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
  return a;
}

// Reads what arrives on `fd` within `ms` (one recv per datagram or chunk).
std::string Receive(int fd, int ms)
{
  std::string got;
  char buffer[4096];
  for (auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
       std::chrono::steady_clock::now() < until;)
  {
    pollfd p{ fd, POLLIN, 0 };
    if (poll(&p, 1, 20) > 0)
    {
      const ssize_t n = recv(fd, buffer, sizeof(buffer), 0);
      if (n <= 0)
        break;
      got.append(buffer, static_cast<std::size_t>(n));
    }
  }
  return got;
}

FeedbackValue Value(long index, double value)
{
  FeedbackValue v;
  v.index = index;
  v.acquisitionS = 2.0 * index;
  v.value = value;
  v.raw = std::nan("");
  v.flags = { "censored" };
  return v;
}
} // namespace

TEST(FeedbackSender, JsonLineHoldsEveryFieldAndNullForNonFinite)
{
  const nlohmann::json line = nlohmann::json::parse(FeedbackJsonLine(Value(7, 1.25), "run-1", 14.1, 14.12, 1.8e9));
  EXPECT_EQ(line["run"], "run-1");
  EXPECT_EQ(line["index"], 7);
  EXPECT_EQ(line["acquisition_s"], 14.0);
  EXPECT_EQ(line["value"], 1.25);
  EXPECT_TRUE(line["raw"].is_null());
  EXPECT_EQ(line["flags"], nlohmann::json::array({ "censored" }));
  EXPECT_EQ(line["arrival_s"], 14.1);
  EXPECT_EQ(line["sent_s"], 14.12);
  EXPECT_EQ(line["sent_unix_s"], 1.8e9);
}

TEST(FeedbackSender, UdpDeliversOneDatagramPerValueOnLoopback)
{
  const int receiver = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a = Loopback(0);
  ASSERT_EQ(bind(receiver, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
  socklen_t length = sizeof(a);
  getsockname(receiver, reinterpret_cast<sockaddr*>(&a), &length);
  const int port = ntohs(a.sin_port);
  auto sender = FeedbackSender::Open("udp://127.0.0.1:" + std::to_string(port));
  EXPECT_EQ(sender->Describe(), "udp://127.0.0.1:" + std::to_string(port));
  for (long n = 0; n < 3; ++n)
  {
    sender->Send(FeedbackJsonLine(Value(n, 0.5 * n), "r", 0, 0, 0));
  }
  char buffer[1024];
  for (long n = 0; n < 3; ++n)
  {
    pollfd p{ receiver, POLLIN, 0 };
    ASSERT_GT(poll(&p, 1, 2000), 0);
    const ssize_t got = recv(receiver, buffer, sizeof(buffer), 0);
    ASSERT_GT(got, 0);
    ASSERT_EQ(buffer[got - 1], '\n');
    const auto line = nlohmann::json::parse(std::string(buffer, static_cast<std::size_t>(got - 1)));
    EXPECT_EQ(line["index"], n);
    EXPECT_EQ(line["value"], 0.5 * n);
  }
  close(receiver);
}

TEST(FeedbackSender, UdpRefusesAnotherMachineUnlessAllowed)
{
  EXPECT_NE(testing::InputErrorOf([] { FeedbackSender::Open("udp://192.168.1.20:5000"); }).find("allow=192.168.1.20"),
    std::string::npos);
  EXPECT_NO_THROW(FeedbackSender::Open("udp://192.168.1.20:5000?allow=192.168.1.20"));
  EXPECT_FALSE(testing::InputErrorOf([] { FeedbackSender::Open("http://127.0.0.1:5000"); }).empty());
  EXPECT_FALSE(testing::InputErrorOf([] { FeedbackSender::Open("udp://127.0.0.1:99999"); }).empty());
  EXPECT_FALSE(testing::InputErrorOf([] { FeedbackSender::Open("udp://127.0.0.1"); }).empty());
}

TEST(FeedbackSender, TcpSendsEveryLineToEachConnectedClient)
{
  auto sender = FeedbackSender::Open("tcp://127.0.0.1:0");
  const int port = sender->Port();
  ASSERT_GT(port, 0);
  std::vector<int> clients;
  for (int c = 0; c < 2; ++c)
  {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a = Loopback(port);
    ASSERT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
    clients.push_back(fd);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300)); // the acceptor polls every 100 ms
  sender->Send("{\"index\":0}");
  sender->Send("{\"index\":1}");
  for (const int fd : clients)
  {
    EXPECT_EQ(Receive(fd, 500), "{\"index\":0}\n{\"index\":1}\n");
    close(fd);
  }
  EXPECT_TRUE(sender->TakeProblems().empty());
}

TEST(FeedbackSender, TcpRefusesAClientNotInTheAllowList)
{
  auto sender = FeedbackSender::Open("tcp://127.0.0.1:0?allow=10.0.0.7");
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a = Loopback(sender->Port());
  ASSERT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  sender->Send("{}");
  EXPECT_EQ(Receive(fd, 300), ""); // closed without a line
  close(fd);
  const auto problems = sender->TakeProblems();
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].find("not in the allow list"), std::string::npos);
}

} // namespace neuroglow
