#pragma once
// One-slice volumes (classic DICOM slices, or the frames of one temporal position of an
// enhanced image) stacked into one volume along their slice normal. The slices come from
// files, so their geometry is checked, not trusted: one in-plane grid, evenly spaced.

#include "Volume.h"

#include <string>
#include <vector>

namespace neuroglow
{

/// Stacks one-slice volumes of one in-plane grid into a volume, ordered along the slice
/// normal. Throws InputError (naming `what`) unless they are evenly spaced along the normal
/// (within 1%) with no in-plane offset.
Volume StackSlices(std::vector<Volume> slices, const std::string& what);

} // namespace neuroglow
