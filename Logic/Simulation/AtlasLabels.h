#pragma once
// Choosing regions of a label atlas (e.g. AAL, Brodmann) by number or by name.
// Names come from the atlas's text sidecar as MRIcron ships it: `aal.nii.txt` next to
// `aal.nii.gz`, one "number name [code]" per line.

#include "Volume.h"

#include <map>
#include <string>
#include <vector>

namespace neuroglow
{

/// Sorted unique non-zero labels (voxel values rounded to integers) of a label volume.
std::vector<int> LabelsPresent(const Volume& atlas);

/// Reads "number name ..." lines from the sidecar of `atlasPath`, if there is one.
std::map<std::string, int> ReadLabelNames(const std::string& atlasPath);

/// Resolves "1,2" or "Precentral_L,Precentral_R" (names case-insensitive) into label numbers.
/// Throws InputError for a name not in the sidecar or a number not present in the atlas.
std::vector<int> ResolveLabels(const std::string& spec, const std::string& atlasPath, const std::vector<int>& present);

/// 1 where the atlas label is in `labels`, else 0, on the atlas grid.
Volume LabelMask(const Volume& atlas, const std::vector<int>& labels);

} // namespace neuroglow
