// The session's feedback record: one line per acquisition index, in order, through gaps and
// unusable volumes, as a UDP client on loopback receives them too.
#include "LiveFeedback.h"

#include "TestData.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace neuroglow
{

TEST(LiveFeedback, SendsAndRecordsEveryIndexOnceThroughGapsAndUnusableVolumes)
{
  const int receiver = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
  ASSERT_EQ(bind(receiver, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
  socklen_t length = sizeof(a);
  getsockname(receiver, reinterpret_cast<sockaddr*>(&a), &length);

  const auto record = std::filesystem::temp_directory_path() / ("ng_feedback_" + std::to_string(getpid()) + ".jsonl");
  std::filesystem::remove(record);
  const TaskDesign design = TaskDesign::Periodic(BlockParadigm::EqualBlocks(40.0, false));
  {
    LiveFeedback live(FeedbackSignal({}, design, {}, RegionOfInterest{ "v", { 0 } }),
      FeedbackSender::Open("udp://127.0.0.1:" + std::to_string(ntohs(a.sin_port))), record.string(), "run-01",
      LiveFeedback::Clock::now(), 2.0);
    const std::vector<float> voxels{ 100.0f };
    for (const long index : { 0L, 1L, 4L, 6L }) // 2, 3 and 5 never come; 6 cannot be used
    {
      FeedbackInput in;
      in.index = index;
      in.acquisitionS = 2.0 * index;
      in.voxels = voxels.data();
      if (index == 6)
        live.DeliverUnusable(6, 12.0, LiveFeedback::Clock::now());
      else
        live.Deliver(in, LiveFeedback::Clock::now());
    }
  }
  std::vector<long> indices;
  std::vector<std::string> firstFlags;
  std::ifstream in(record);
  std::string line;
  while (std::getline(in, line))
  {
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j["run"], "run-01");
    indices.push_back(j["index"].get<long>());
    firstFlags.push_back(j["flags"].empty() ? "" : j["flags"][0].get<std::string>());
  }
  EXPECT_EQ(indices, (std::vector<long>{ 0, 1, 2, 3, 4, 5, 6 }));
  EXPECT_EQ(firstFlags, (std::vector<std::string>{ "", "", "missing", "missing", "", "missing", "unusable" }));
  // The client got the same lines, in the same order.
  char buffer[2048];
  for (const long expected : indices)
  {
    pollfd p{ receiver, POLLIN, 0 };
    ASSERT_GT(poll(&p, 1, 2000), 0);
    const ssize_t got = recv(receiver, buffer, sizeof(buffer), 0);
    ASSERT_GT(got, 1);
    EXPECT_EQ(nlohmann::json::parse(std::string(buffer, static_cast<std::size_t>(got - 1)))["index"], expected);
  }
  close(receiver);
  std::filesystem::remove(record);
}

} // namespace neuroglow

namespace neuroglow
{

TEST(LiveFeedback, ShamShowsTheRecordedSessionsValuesAndKeepsTheSubjectsOwn)
{
  const auto dir = std::filesystem::temp_directory_path();
  const auto recorded = dir / ("ng_sham_" + std::to_string(getpid()) + ".jsonl");
  const auto record = dir / ("ng_sham_out_" + std::to_string(getpid()) + ".jsonl");
  {
    std::ofstream out(recorded);
    out << "{\"index\":0,\"value\":0.5}\n{\"index\":1,\"value\":null}\n{\"index\":2,\"value\":1.5}\n";
  }
  std::filesystem::remove(record);
  const TaskDesign design = TaskDesign::Periodic(BlockParadigm::EqualBlocks(40.0, false));
  LiveFeedback live(FeedbackSignal({}, design, {}, RegionOfInterest{ "v", { 0 } }), nullptr, record.string(), "sham",
    LiveFeedback::Clock::now(), 2.0);
  live.UseSham(recorded.string());
  const std::vector<float> voxels{ 100.0f };
  std::vector<double> shown;
  for (long index = 0; index < 4; ++index)
  {
    FeedbackInput in;
    in.index = index;
    in.acquisitionS = 2.0 * index;
    in.voxels = voxels.data();
    const FeedbackValue v = live.Deliver(in, LiveFeedback::Clock::now());
    shown.push_back(v.value);
    EXPECT_EQ(v.flags.back(), "sham");
    EXPECT_EQ(v.target, 100.0); // the subject's own signal
  }
  // Index 1 has no value there: the one before it; past the end: the last.
  EXPECT_EQ(shown, (std::vector<double>{ 0.5, 0.5, 1.5, 1.5 }));
  {
    std::ofstream bad(recorded);
    bad << "not json\n";
  }
  EXPECT_NE(testing::InputErrorOf([&] { live.UseSham(recorded.string()); }).find("line 1"), std::string::npos);
  std::filesystem::remove(recorded);
  std::filesystem::remove(record);
}

} // namespace neuroglow
