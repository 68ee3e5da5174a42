#include "PacsSender.h"

#include "DicomManifest.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmnet/diutil.h>
#include <dcmtk/dcmnet/scu.h>
#include <dcmtk/oflog/oflog.h>

#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

namespace neuroglow
{
namespace
{
// DCMTK logs to stderr on its own; what matters is said in our one line instead. Debian's
// DCMTK leaves Nagle's algorithm on unless TCP_NODELAY=1 is in the environment (read when a
// connection opens): each small C-STORE command then waits for the peer's delayed ACK
// (Testing/Benchmarks/dicom_export: the same switch on Orthanc's side takes a store from
// about 50 ms to a few). An operator's own TCP_NODELAY is kept.
void QuietDcmtk()
{
  static const bool quiet = [] {
    OFLog::configure(OFLogger::FATAL_LOG_LEVEL);
    setenv("TCP_NODELAY", "1", 0);
    return true;
  }();
  (void)quiet;
}

// Why an association failed, as a person can act on it.
std::string Reason(const OFCondition& condition, const PacsNode& node, int timeoutS)
{
  const std::string text = condition.text();
  if (condition == DUL_ASSOCIATIONREJECTED)
  {
    return "association rejected (" + text + "; is the PACS's AE title " + node.aeTitle +
      " and does it accept this calling AE title?)";
  }
  if (condition == DUL_READTIMEOUT || condition == DIMSE_NODATAAVAILABLE ||
    text.find("timed out") != std::string::npos || text.find("imeout") != std::string::npos)
  {
    return "no answer within " + std::to_string(timeoutS) + " s (timed out: " + text + ")";
  }
  if (text.find("refused") != std::string::npos)
  {
    return "connection refused (nothing listens on " + node.host + ":" + std::to_string(node.port) + ")";
  }
  return text;
}

bool Stored(Uint16 status)
{
  // Success, and the warnings under which the PACS still keeps the instance (PS3.4 B.2.3).
  return status == STATUS_Success || status == STATUS_STORE_Warning_CoercionOfDataElements ||
    status == STATUS_STORE_Warning_DataSetDoesNotMatchSOPClass || status == STATUS_STORE_Warning_ElementsDiscarded;
}

std::string Timestamp()
{
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof(text), "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

nlohmann::json ReadSentRecord(const std::string& exportFolder)
{
  std::ifstream in((std::filesystem::path(exportFolder) / SentRecordName).string());
  if (!in)
  {
    return nlohmann::json::object();
  }
  try
  {
    return nlohmann::json::parse(in);
  }
  catch (const nlohmann::json::exception& e)
  {
    throw InputError("dicom send: " + exportFolder + "/" + SentRecordName + " is not JSON (" + e.what() + ")");
  }
}

// An association with the presentation contexts for `sopClasses` and C-ECHO.
class Association
{
public:
  Association(const PacsNode& node, const PacsSettings& settings, const std::set<std::string>& sopClasses)
    : Node(node)
    , TimeoutS(settings.timeoutS)
  {
    QuietDcmtk();
    this->Scu.setAETitle(settings.callingAeTitle.c_str());
    this->Scu.setPeerAETitle(node.aeTitle.c_str());
    this->Scu.setPeerHostName(node.host.c_str());
    this->Scu.setPeerPort(static_cast<Uint16>(node.port));
    this->Scu.setConnectionTimeout(settings.timeoutS);
    this->Scu.setACSETimeout(static_cast<Uint32>(settings.timeoutS));
    this->Scu.setDIMSETimeout(static_cast<Uint32>(settings.timeoutS));
    this->Scu.setDIMSEBlockingMode(DIMSE_NONBLOCKING);
    OFList<OFString> syntaxes;
    syntaxes.push_back(UID_LittleEndianExplicitTransferSyntax);
    syntaxes.push_back(UID_LittleEndianImplicitTransferSyntax);
    this->Scu.addPresentationContext(UID_VerificationSOPClass, syntaxes);
    for (const std::string& sopClass : sopClasses)
    {
      this->Scu.addPresentationContext(sopClass.c_str(), syntaxes);
    }
    this->Check(this->Scu.initNetwork());
    this->Check(this->Scu.negotiateAssociation());
    this->Check(this->Scu.sendECHORequest(0));
  }
  ~Association()
  {
    if (this->Scu.isConnected())
    {
      this->Scu.releaseAssociation();
    }
  }
  Association(const Association&) = delete;
  Association& operator=(const Association&) = delete;

  /// The C-STORE of one file: "" when stored, otherwise why not. `lost` when the association ended.
  std::string Store(const std::string& file, bool& lost)
  {
    Uint16 status = 0;
    const OFCondition c = this->Scu.sendSTORERequest(0, OFFilename(file.c_str()), nullptr, status);
    if (c.bad())
    {
      lost = !this->Scu.isConnected() || c == DUL_READTIMEOUT || c == DIMSE_NODATAAVAILABLE;
      return Reason(c, this->Node, this->TimeoutS);
    }
    if (!Stored(status))
    {
      char text[64];
      std::snprintf(text, sizeof(text), "the PACS refused it (C-STORE status 0x%04x)", status);
      return text;
    }
    return "";
  }

private:
  void Check(const OFCondition& c) const
  {
    if (c.bad())
    {
      throw PacsError("PACS " + this->Node.Name() + " not reachable: " + Reason(c, this->Node, this->TimeoutS));
    }
  }

  PacsNode Node;
  int TimeoutS;
  DcmSCU Scu;
};
} // namespace

std::string PacsNode::Name() const
{
  return this->aeTitle + "@" + this->host + ":" + std::to_string(this->port);
}

PacsNode ParsePacsNode(const std::string& text)
{
  const std::size_t at = text.find('@'), colon = text.rfind(':');
  PacsNode node;
  bool ok = at != std::string::npos && colon != std::string::npos && colon > at + 1 && at >= 1 && at <= 16;
  if (ok)
  {
    node.aeTitle = text.substr(0, at);
    node.host = text.substr(at + 1, colon - at - 1);
    const std::string port = text.substr(colon + 1);
    ok = !port.empty() && port.size() <= 5 && port.find_first_not_of("0123456789") == std::string::npos &&
      node.aeTitle.find('\\') == std::string::npos;
    node.port = ok ? std::stoi(port) : 0;
    ok = ok && node.port >= 1 && node.port <= 65535;
  }
  if (!ok)
  {
    throw InputError(
      "--pacs must be AET@HOST:PORT (AE title of 1 to 16 characters, port 1..65535; got \"" + text + "\")");
  }
  return node;
}

PacsSender::PacsSender(PacsNode node, PacsSettings settings)
  : Peer(std::move(node))
  , Settings(std::move(settings))
{
}

void PacsSender::Echo() const
{
  const Association association(this->Peer, this->Settings, {});
}

SendReport PacsSender::Send(const std::string& exportFolder) const
{
  const auto start = std::chrono::steady_clock::now();
  const DicomManifest manifest = ReadManifest(exportFolder);
  nlohmann::json record = ReadSentRecord(exportFolder);
  nlohmann::json& acknowledged = record[this->Peer.Name()];
  SendReport report;
  report.files = static_cast<long>(manifest.files.size());
  std::vector<const ManifestFile*> pending;
  std::set<std::string> sopClasses;
  for (const ManifestFile& f : manifest.files)
  {
    if (acknowledged.is_object() && acknowledged.contains(f.sopInstanceUid))
    {
      ++report.alreadySent;
      continue;
    }
    const std::string path = (std::filesystem::path(exportFolder) / f.file).string();
    std::string digest;
    try
    {
      digest = FileSha256(path);
    }
    catch (const std::exception&)
    {
    }
    if (digest != f.sha256)
    {
      report.failed.push_back(f.file + ": not sent (" + (digest.empty() ? "missing" : "changed since the export") +
        ": its SHA-256 is not the manifest's)");
      continue;
    }
    pending.push_back(&f);
    sopClasses.insert(f.sopClassUid);
  }
  if (!pending.empty())
  {
    Association association(this->Peer, this->Settings, sopClasses);
    bool lost = false;
    for (const ManifestFile* f : pending)
    {
      const std::string why = lost ? "not sent (the association ended)"
                                   : association.Store((std::filesystem::path(exportFolder) / f->file).string(), lost);
      if (why.empty())
      {
        acknowledged[f->sopInstanceUid] = { { "file", f->file }, { "sha256", f->sha256 }, { "at", Timestamp() } };
        ++report.sent;
      }
      else
      {
        report.failed.push_back(f->file + ": " + why);
      }
    }
  }
  if (report.sent > 0)
  {
    WriteJsonFileAtomically((std::filesystem::path(exportFolder) / SentRecordName).string(), record);
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

} // namespace neuroglow
