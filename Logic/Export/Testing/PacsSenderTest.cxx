// The sender's refusals without a PACS, each one line: a malformed node, a refused
// connection, a listener that never answers (the timeout), a file changed since the export.
// Nothing on disk changes on a failed send. Sending to a real PACS (Orthanc) and the resend
// after it comes back: Testing/CLI/dicom_export_test.py.
#include "DicomManifest.h"
#include "DicomSeriesWriter.h"
#include "ExportFixtures.h"
#include "PacsSender.h"

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>

namespace neuroglow
{
namespace
{
// A loopback TCP socket on a free port; listening (connections wait in its backlog, never
// answered) or closed again (the port refuses).
class LoopbackPort
{
public:
  explicit LoopbackPort(bool listening)
  {
    this->Socket = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    bind(this->Socket, reinterpret_cast<sockaddr*>(&address), sizeof(address));
    socklen_t length = sizeof(address);
    getsockname(this->Socket, reinterpret_cast<sockaddr*>(&address), &length);
    this->Number = ntohs(address.sin_port);
    if (listening)
    {
      listen(this->Socket, 4);
    }
    else
    {
      close(this->Socket);
      this->Socket = -1;
    }
  }
  ~LoopbackPort()
  {
    if (this->Socket >= 0)
    {
      close(this->Socket);
    }
  }
  LoopbackPort(const LoopbackPort&) = delete;
  LoopbackPort& operator=(const LoopbackPort&) = delete;
  int Number = 0;

private:
  int Socket = -1;
};

// An export of one capture, written as the export writes it.
std::string OneFileExport()
{
  const std::string folder = testing::TestFolder() + "/dicom";
  DicomIdentity study;
  study.studyInstanceUid = NewDicomUid();
  study.frameOfReferenceUid = NewDicomUid();
  const DicomSeriesWriter writer({ study, NewDicomUid(), 1, "test", "test" }, folder + "/04_captures");
  MosaicImage picture;
  picture.width = picture.height = 4;
  picture.rgb.assign(48, 128);
  const WrittenInstance w = writer.WriteCapture(picture, "mosaic.dcm");
  DicomManifest manifest;
  manifest.files.push_back({ "04_captures/mosaic.dcm", "1.2.3", w.sopClassUid, w.sopInstanceUid, FileSha256(w.file) });
  WriteManifest(folder, manifest);
  return folder;
}

std::string FailureOf(const PacsSender& sender, const std::string& folder)
{
  try
  {
    sender.Send(folder);
  }
  catch (const PacsError& e)
  {
    return e.what();
  }
  return "";
}
} // namespace

TEST(PacsSender, ParsesAetHostPortAndRefusesAnythingElseInOneLine)
{
  const PacsNode node = ParsePacsNode("ORTHANC@127.0.0.1:4242");
  EXPECT_EQ(node.aeTitle, "ORTHANC");
  EXPECT_EQ(node.host, "127.0.0.1");
  EXPECT_EQ(node.port, 4242);
  EXPECT_EQ(node.Name(), "ORTHANC@127.0.0.1:4242");
  for (const char* bad :
    { "ORTHANC", "@host:104", "A@host", "A@host:0", "A@host:70000", "A@:104", "SEVENTEENCHARSAET@h:104", "A@host:1x4" })
  {
    EXPECT_THROW(ParsePacsNode(bad), InputError) << bad;
  }
}

TEST(PacsSender, ARefusedConnectionIsOneClearLineAndChangesNothing)
{
  const std::string folder = OneFileExport();
  const LoopbackPort closed(false);
  const PacsSender sender(ParsePacsNode("PACS@127.0.0.1:" + std::to_string(closed.Number)), {});
  const std::string manifest = FileSha256(folder + "/manifest.json");
  const std::string message = FailureOf(sender, folder);
  EXPECT_EQ(message.rfind("PACS PACS@127.0.0.1:" + std::to_string(closed.Number) + " not reachable: ", 0), 0u)
    << message;
  EXPECT_NE(message.find("connection refused"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(folder + "/" + SentRecordName));
  EXPECT_EQ(FileSha256(folder + "/manifest.json"), manifest);
}

TEST(PacsSender, APacsThatNeverAnswersTimesOutAfterTheConfiguredSeconds)
{
  const std::string folder = OneFileExport();
  const LoopbackPort silent(true);
  PacsSettings settings;
  settings.timeoutS = 1;
  const PacsSender sender(ParsePacsNode("PACS@127.0.0.1:" + std::to_string(silent.Number)), settings);
  const auto start = std::chrono::steady_clock::now();
  const std::string message = FailureOf(sender, folder);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_NE(message.find("not reachable: no answer within 1 s"), std::string::npos) << message;
  EXPECT_LT(seconds, 10.0);
  EXPECT_FALSE(std::filesystem::exists(folder + "/" + SentRecordName));
}

TEST(PacsSender, AFileChangedSinceTheExportIsNotSentAndSaysWhy)
{
  const std::string folder = OneFileExport();
  std::ofstream(folder + "/04_captures/mosaic.dcm", std::ios::app) << "tampered";
  const LoopbackPort closed(false);
  const PacsSender sender(ParsePacsNode("PACS@127.0.0.1:" + std::to_string(closed.Number)), {});
  const SendReport report = sender.Send(folder); // nothing left to send: no association tried
  ASSERT_EQ(report.failed.size(), 1u);
  EXPECT_NE(report.failed[0].find("changed since the export"), std::string::npos) << report.failed[0];
  EXPECT_FALSE(report.Complete());
  EXPECT_EQ(report.sent, 0);
}

} // namespace neuroglow

namespace neuroglow
{

TEST(PacsSender, WhatANodeAcknowledgedIsNotSentToItAgainButIsToAnotherNode)
{
  const std::string folder = OneFileExport();
  const LoopbackPort closed(false);
  const PacsNode node = ParsePacsNode("PACS@127.0.0.1:" + std::to_string(closed.Number));
  const DicomManifest manifest = ReadManifest(folder);
  nlohmann::json record;
  record[node.Name()][manifest.files[0].sopInstanceUid] = { { "file", manifest.files[0].file } };
  WriteJsonFileAtomically(folder + "/" + SentRecordName, record);
  const std::string before = FileSha256(folder + "/" + SentRecordName);
  const SendReport report = PacsSender(node, {}).Send(folder); // acknowledged: no association needed
  EXPECT_TRUE(report.Complete());
  EXPECT_EQ(report.alreadySent, 1);
  EXPECT_EQ(report.sent, 0);
  const PacsSender other(ParsePacsNode("OTHER@127.0.0.1:" + std::to_string(closed.Number)), {});
  EXPECT_NE(FailureOf(other, folder).find("not reachable: connection refused"), std::string::npos);
  EXPECT_EQ(FileSha256(folder + "/" + SentRecordName), before);
}

} // namespace neuroglow
