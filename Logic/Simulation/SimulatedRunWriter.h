#pragma once
// Writes a simulated run as a BIDS-like folder plus its ground truth:
//   DIR/run.nii.gz  DIR/run.json (RepetitionTime, TaskName, the settings)  DIR/events.tsv
//   DIR/truth/activation.nii.gz  truth/motion.tsv  truth/fmri_to_t1.txt  truth/dropped.txt
//   truth/volumes.tsv (volume, acquisition, time_s, spike slice or n/a)

#include "RunSimulator.h"

#include <string>

namespace neuroglow
{

/// Creates DIR and DIR/truth; InputError when that is not possible. Call it before the
/// (long) simulation so an unusable output folder is refused at once.
void CreateRunFolder(const std::string& directory);

void WriteSimulatedRun(const std::string& directory, const SimulatedRun& run, const SimulationSettings& settings);

} // namespace neuroglow
