#pragma once
// The atlas label at an activation's peak: the AAL atlas on the Colin27 template (MRIcron's
// aal.nii.gz with its aal.nii.txt names, and ch2.nii.gz, the template itself), looked up
// through the T1's registration to that template (RAS mm, T1 world -> template world).
// Debian's mricron-data installs them in DefaultAtlasFolder; the test data cache has them too.

#include "Volume.h"

#include <Eigen/Geometry>

#include <map>
#include <optional>
#include <string>

namespace neuroglow
{

constexpr const char* DefaultAtlasFolder = "/usr/share/mricron/templates";

class AtlasLookup
{
public:
  /// Reads FOLDER/aal.nii.gz and its names; empty, with the reason in `whyNot`, when they
  /// are missing or unreadable.
  static std::optional<AtlasLookup> Open(const std::string& folder, std::string& whyNot);

  /// The region at a point of the template world (RAS mm): its name, or "outside the atlas's
  /// regions" (label 0 or beyond the grid).
  std::string LabelAt(const Eigen::Vector3d& templateMm) const;

private:
  Volume Labels;
  std::map<int, std::string> Names;
};

/// T1 world -> template world (RAS mm): the session folder's t1_to_template.txt when there is
/// one, the identity when the T1 is the template itself (on the grid of FOLDER/ch2.nii.gz);
/// otherwise empty, with the reason in `whyNot`.
std::optional<Eigen::Matrix4d> T1ToTemplate(
  const std::string& sessionFolder, const Geometry& t1Grid, const std::string& atlasFolder, std::string& whyNot);

} // namespace neuroglow
