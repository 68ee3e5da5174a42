#pragma once
// A NeuroGlowSession proxy as the operator's panel reads it, wherever the session runs (in the
// GUI's own process, or on a pvserver, with MPI or not): its information properties (one round
// trip each, cheap enough to poll) and its status, motion and mosaic outputs delivered to the
// client the way pvpython's Fetch delivers data (ParaView's ReductionFilter, passing the first
// server process's data, then ClientServerMoveData). Nothing here touches the session's
// server-side object, which a client connected to a server does not have.

#include <vtkSmartPointer.h>

#include <string>

class vtkDataObject;
class vtkImageData;
class vtkSMSourceProxy;
class vtkTable;

/// A number of the delivered one-row status table, or `fallback` when it has no such column.
double StatusNumber(vtkTable* status, const char* name, double fallback = 0.0);

class SessionProxyOutputs
{
public:
  explicit SessionProxyOutputs(vtkSMSourceProxy* session);
  ~SessionProxyOutputs();
  SessionProxyOutputs(const SessionProxyOutputs&) = delete;
  SessionProxyOutputs& operator=(const SessionProxyOutputs&) = delete;

  vtkSMSourceProxy* Session() const { return this->Source; }

  // The information properties, each read from the server now.
  int SnapshotVersion() const;
  bool Running() const;
  std::string LastError() const;
  int Cue() const; // 0 none, 1 task, 2 rest

  /// Updates the session's pipeline and delivers the status (output 2) and motion (output 1)
  /// tables, and the mosaic (output 4) when the status's "mosaic_version" says it is new.
  /// The delivered objects are copies, the client's until the next Fetch.
  void Fetch();
  vtkTable* Status() const { return this->StatusTable; }
  vtkTable* Motion() const { return this->MotionTable; }
  vtkImageData* Mosaic() const { return this->MosaicImage; }
  /// The last Fetch delivered a new mosaic.
  bool NewMosaic() const { return this->MosaicChanged; }

private:
  /// A copy, on the client, of output `port` (a VTK_TABLE or VTK_IMAGE_DATA) as it is now.
  vtkSmartPointer<vtkDataObject> Deliver(int port, int dataType);

  vtkSMSourceProxy* Source; // the pipeline's: the panel holds a pqPipelineSource for it
  vtkSmartPointer<vtkTable> StatusTable, MotionTable;
  vtkSmartPointer<vtkImageData> MosaicImage;
  long MosaicVersion = -1;
  bool MosaicChanged = false;
};
