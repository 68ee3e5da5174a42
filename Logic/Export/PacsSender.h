#pragma once
// C-STORE of an export (DicomManifest.h) to a PACS node, with DCMTK's DcmSCU. What the PACS
// acknowledged (status success or warning) is recorded in EXPORT/sent.json, per node
// ("AET@HOST:PORT"), after the association: a resend sends only what that node has not
// acknowledged, so nothing is sent twice and nothing is lost. A file whose SHA-256 is no
// longer the manifest's is not sent (said). The export's files are only ever read; sent.json
// is rewritten (through a rename) only when something new was acknowledged.
// Every failure to reach the node is one line, "PACS AET@HOST:PORT not reachable: <reason>",
// the reason a person can act on: connection refused, association rejected (the called and
// calling AE titles to check), no answer within the timeout, an unknown host.

#include "InputError.h"

#include <string>
#include <vector>

namespace neuroglow
{

struct PacsNode
{
  std::string aeTitle, host;
  int port = 104;
  std::string Name() const; // AET@HOST:PORT
};

/// "AET@HOST:PORT" (AE title 1..16 characters, no backslash; port 1..65535), or InputError.
PacsNode ParsePacsNode(const std::string& text);

struct PacsSettings
{
  std::string callingAeTitle = "NEUROGLOW";
  int timeoutS = 10; // connecting, the association's answers and each C-STORE's answer, s
};

/// The PACS could not be reached or stopped answering: one line as above.
class PacsError : public InputError
{
public:
  using InputError::InputError;
};

struct SendReport
{
  long files = 0;                  // in the manifest
  long sent = 0;                   // acknowledged now
  long alreadySent = 0;            // acknowledged by an earlier send to this node
  std::vector<std::string> failed; // one line per file not acknowledged, and why
  double seconds = 0.0;
  bool Complete() const { return this->sent + this->alreadySent == this->files; }
};

constexpr const char* SentRecordName = "sent.json";

class PacsSender
{
public:
  PacsSender(PacsNode node, PacsSettings settings);

  /// C-ECHO on an association of its own. Throws PacsError when the node cannot be reached.
  void Echo() const;

  /// Sends what `node` has not acknowledged of the export in `exportFolder`, after a C-ECHO on
  /// the same association. Throws PacsError when the node cannot be reached at all (nothing
  /// is changed on disk then); a file refused, or a connection lost half way, is in `failed`.
  SendReport Send(const std::string& exportFolder) const;

  const PacsNode& Node() const { return this->Peer; }

private:
  PacsNode Peer;
  PacsSettings Settings;
};

} // namespace neuroglow
