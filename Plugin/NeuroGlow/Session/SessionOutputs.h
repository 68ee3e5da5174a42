#pragma once
// The NeuroGlowSession's outputs made from one status snapshot (Logic/Session's SessionStatus):
// everything the operator's panel shows travels in them, so that the panel reads a session
// the same way in a builtin session and across a client-server connection, where the
// snapshot itself never leaves the server (ParaView delivers data objects, not pointers).
//   FillMap:         output 0, the map as shown, with its lighting for a view in this process
//   FillMotionTable: output 1, one row per processed volume
//   FillStatusTable: output 2, one row of counts and text; the log, the followed voxel's time
//                    course, the task blocks and the fMRI->T1 matrix as its field data
//   FillMosaic:      output 4, the slice mosaic as an RGB image (VTK's rows: bottom first)

#include <string>

class vtkImageData;
class vtkNeuroGlowMap;
class vtkTable;

namespace neuroglow
{
struct SessionStatus;

void FillMap(vtkNeuroGlowMap* image, const SessionStatus* status);
void FillMotionTable(vtkTable* motion, const SessionStatus* status);
/// `drained`: the source has ended and everything was processed; `mosaicVersion` counts the
/// mosaic images made (the panel fetches output 4 again when it changes); `where` names the
/// session folder with its host ("host:/folder"), since the panel may run on another machine.
void FillStatusTable(
  vtkTable* table, const SessionStatus& status, bool drained, long mosaicVersion, const std::string& where);
void FillMosaic(vtkImageData* image, const SessionStatus* status);
} // namespace neuroglow
