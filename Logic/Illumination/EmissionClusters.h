#pragma once
// The emitting clusters of an emission field: the boxes AE is swept in, one per cluster, so
// that two separate activations (both precentral gyri, or motor and visual cortex) each cost
// their own neighbourhood rather than the box around both. A cluster is a connected group of
// voxels with non-zero emission (in any channel; face neighbours); clusters whose boxes
// overlap are merged (a box must hold all the emission inside it, or the sweep of another
// box would count it twice), and so are clusters whose reach boxes overlap so much that one
// sweep of their joint box costs no more than two.

#include "IndexBox.h"
#include "ShearedRayLao.h"
#include "Volume.h"

#include <vector>

namespace neuroglow
{

/// The clusters of non-zero emission of `rgb` (3 components) within `within`, as disjoint
/// bounding boxes; boxes are merged while their reach (`reach` around them, clipped to the
/// grid) together holds no more voxels than apart. Empty when nothing emits.
std::vector<IndexBox> EmittingClusters(const Volume& rgb, const IndexBox& within, const EmissionReach& reach);
/// The same within several boxes (where the emission may be non-zero).
std::vector<IndexBox> EmittingClusters(
  const Volume& rgb, const std::vector<IndexBox>& within, const EmissionReach& reach);

/// The smallest box holding all of `boxes` (empty for none).
IndexBox BoundingBox(const std::vector<IndexBox>& boxes);

} // namespace neuroglow
