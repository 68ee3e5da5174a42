#include "ExportFixtures.h"

#include "DicomSeriesWriter.h"
#include "NiftiIO.h"
#include "SessionOptions.h"
#include "TransformFiles.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace neuroglow::testing
{

std::string TestFolder()
{
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path folder =
    std::filesystem::temp_directory_path() / (std::string("neuroglow-export-") + info->name());
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  return folder.string();
}

namespace
{
Volume ObliqueT1()
{
  Geometry g;
  g.dims = { 14, 12, 10 };
  g.spacing = { 1.5, 1.25, 2.0 };
  g.direction = Eigen::AngleAxisd(0.35, Eigen::Vector3d(0.2, 0.3, 1.0).normalized()).toRotationMatrix();
  g.origin = { -9.0, -8.0, -9.5 };
  Volume t1(g);
  for (int k = 0; k < g.dims[2]; ++k)
    for (int j = 0; j < g.dims[1]; ++j)
      for (int i = 0; i < g.dims[0]; ++i)
        t1.At(i, j, k) = static_cast<float>(100 + 7 * i + 3 * j * j + 11 * k);
  return t1;
}

// A map with positive and negative values; p-values falling with the value, 1 outside the brain.
void FmriMaps(SessionFolderFixture& f)
{
  Geometry g;
  g.dims = { 7, 6, 5 };
  g.spacing = { 3.0, 3.0, 3.5 };
  g.origin = { -9.0, -7.5, -7.0 };
  f.activity = Volume(g);
  f.pvalue = Volume(g);
  for (int k = 0; k < g.dims[2]; ++k)
    for (int j = 0; j < g.dims[1]; ++j)
      for (int i = 0; i < g.dims[0]; ++i)
      {
        const bool brain = i > 0 && j > 0 && i + 1 < g.dims[0];
        const float rho = static_cast<float>(std::sin(0.9 * i + 0.7 * j - 0.5 * k));
        f.activity.At(i, j, k) = brain ? rho : 0.0f;
        f.pvalue.At(i, j, k) = brain ? static_cast<float>(std::pow(10.0, -6.0 * std::abs(rho)) * 0.9) : 1.0f;
      }
}
} // namespace

SessionFolderFixture MakeSessionFolder(const std::string& root, bool dicomT1, double fdrQ)
{
  SessionFolderFixture f;
  f.folder = root + "/session";
  std::filesystem::create_directories(f.folder);
  f.t1 = ObliqueT1();
  FmriMaps(f);
  Eigen::Affine3d xfm = Eigen::Translation3d(1.2, -0.7, 0.5) * Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX());
  f.fmriToT1 = xfm.matrix();
  if (dicomT1)
  {
    f.t1Path = root + "/t1_dicom";
    f.t1Identity.patientName = "Test^Patient";
    f.t1Identity.patientId = "NG-42";
    f.t1Identity.studyInstanceUid = NewDicomUid();
    f.t1Identity.frameOfReferenceUid = NewDicomUid();
    f.t1Identity.studyDate = "20240101";
    DerivedSeries series{ f.t1Identity, NewDicomUid(), 7, "T1 MPRAGE", "test T1" };
    f.t1Identity.seriesInstanceUid = series.seriesInstanceUid;
    f.t1Identity.seriesNumber = 7;
    DicomSeriesWriter(series, f.t1Path).WriteMap(f.t1);
  }
  else
  {
    f.t1Path = root + "/t1.nii.gz";
    WriteNifti(f.t1Path, f.t1);
  }
  WriteNifti(f.folder + "/activity_whole_run.nii.gz", f.activity);
  WriteNifti(f.folder + "/pvalue_whole_run.nii.gz", f.pvalue);
  WriteMatrixFile(f.folder + "/fmri_to_t1.txt", f.fmriToT1);
  SessionOptions o;
  o.source = "replay:run.nii.gz";
  o.t1Path = f.t1Path;
  o.outputFolder = f.folder;
  o.fdrQ = fdrQ;
  o.t1TransferFunction = std::string(NEUROGLOW_PRESET_DIR) + "/T1Brain.json";
  o.emissionTransferFunction = std::string(NEUROGLOW_PRESET_DIR) + "/EmissionRamp.json";
  std::ofstream(f.folder + "/session_command.json") << SessionOptionsJson(o) << "\n";
  return f;
}

} // namespace neuroglow::testing
