#pragma once
// A small finished session folder with known answers for the export's tests: a T1 on an
// oblique grid (NIfTI, or written as a DICOM series), a whole-run map with p-values on a
// coarser fMRI grid, a rigid fMRI -> T1 transform, and the session's options.

#include "DicomIdentity.h"
#include "Volume.h"

#include <Eigen/Core>

#include <string>

namespace neuroglow::testing
{

struct SessionFolderFixture
{
  std::string folder; // the session folder
  std::string t1Path; // NIfTI or the DICOM series folder
  Volume t1, activity, pvalue;
  Eigen::Matrix4d fmriToT1;
  DicomIdentity t1Identity; // what the DICOM T1 was written with (empty for NIfTI)
};

/// Writes the session folder under `root`; `dicomT1`: the T1 as a DICOM series.
SessionFolderFixture MakeSessionFolder(const std::string& root, bool dicomT1, double fdrQ = 0.05);

/// A fresh temporary folder named after the running test.
std::string TestFolder();

} // namespace neuroglow::testing
