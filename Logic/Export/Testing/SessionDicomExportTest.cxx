// A session folder exported as DICOM: the UIDs shared with a DICOM T1 (new ones for a NIfTI
// T1, said), the maps on the T1 grid equal a brute-force resampling, the thresholded map is
// exactly the voxels a brute-force Benjamini-Hochberg passes, every file in the manifest with
// its digest, and an existing export never overwritten.
#include "AnatomyReader.h"
#include "DicomIdentity.h"
#include "DicomManifest.h"
#include "DicomSeriesWriter.h"
#include "ExportFixtures.h"
#include "InputError.h"
#include "SessionDicomExport.h"
#include "SessionResult.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

namespace neuroglow
{
namespace
{
// Trilinear by its definition: every source voxel weighted by the tent (1 - |d|) per axis.
double BruteForceTrilinear(const Volume& source, const Eigen::Vector3d& ijk)
{
  const auto& d = source.GetGeometry().dims;
  for (int a = 0; a < 3; ++a)
  {
    if (ijk[a] < 0.0 || ijk[a] > d[a] - 1)
    {
      return 0.0;
    }
  }
  double sum = 0.0;
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < d[1]; ++j)
      for (int i = 0; i < d[0]; ++i)
      {
        const double w = std::max(0.0, 1.0 - std::abs(ijk[0] - i)) * std::max(0.0, 1.0 - std::abs(ijk[1] - j)) *
          std::max(0.0, 1.0 - std::abs(ijk[2] - k));
        sum += w * source.At(i, j, k);
      }
  return sum;
}

// Benjamini-Hochberg from its statement: the largest p(k) <= k q / m over the brain (p < 1).
double BruteForceFdr(const Volume& pvalue, double q)
{
  std::vector<double> p;
  for (float v : pvalue.Data())
  {
    if (v < 1.0f)
    {
      p.push_back(v);
    }
  }
  std::sort(p.begin(), p.end());
  double threshold = 0.0;
  for (std::size_t k = 0; k < p.size(); ++k)
  {
    if (p[k] <= (k + 1) * q / p.size())
    {
      threshold = p[k];
    }
  }
  return threshold;
}

// Voxel (i, j, k) of the series read back, in the fMRI grid's continuous index.
Eigen::Vector3d FmriIndexOf(const Geometry& t1Grid, const testing::SessionFolderFixture& f, int i, int j, int k)
{
  const Eigen::Vector4d world = t1Grid.IndexToWorld() * Eigen::Vector4d(i, j, k, 1.0);
  return (f.activity.GetGeometry().WorldToIndex() * f.fmriToT1.inverse() * world).head<3>();
}
} // namespace

TEST(SessionDicomExport, SharesTheDicomT1sStudyAndFrameOfReferenceWithNewSeriesUids)
{
  const std::string root = testing::TestFolder();
  const auto f = testing::MakeSessionFolder(root, true);
  DicomExportOptions options;
  options.captures3d = false; // no display in the unit tests; the CLI test renders them
  const DicomExportReport report = ExportSessionDicom(f.folder, root + "/dicom", options);
  EXPECT_TRUE(report.problems.empty()) << report.problems.front();
  EXPECT_TRUE(report.notes.empty());
  const DicomManifest manifest = ReadManifest(root + "/dicom");
  EXPECT_EQ(manifest.about["study_instance_uid"], f.t1Identity.studyInstanceUid);
  EXPECT_EQ(manifest.about["frame_of_reference_uid"], f.t1Identity.frameOfReferenceUid);
  EXPECT_TRUE(manifest.about["shares_t1_frame_of_reference"].get<bool>());
  const int slices = f.t1.GetGeometry().dims[2];
  ASSERT_EQ(manifest.files.size(), static_cast<std::size_t>(3 * slices + 1)); // 2 maps, fusion, mosaic
  std::set<std::string> series, instances;
  for (const ManifestFile& file : manifest.files)
  {
    const std::string path = root + "/dicom/" + file.file;
    const DicomIdentity identity = ReadDicomIdentity(path);
    EXPECT_EQ(identity.studyInstanceUid, f.t1Identity.studyInstanceUid);
    EXPECT_EQ(identity.frameOfReferenceUid, f.t1Identity.frameOfReferenceUid);
    EXPECT_EQ(identity.patientId, "NG-42");
    EXPECT_EQ(identity.seriesInstanceUid, file.seriesInstanceUid);
    EXPECT_NE(identity.seriesInstanceUid, f.t1Identity.seriesInstanceUid);
    EXPECT_EQ(FileSha256(path), file.sha256);
    EXPECT_NE(identity.seriesDescription.find("- not for diagnosis alone"), std::string::npos);
    EXPECT_LE(identity.seriesDescription.size(), 64u);
    EXPECT_GE(identity.seriesNumber, 701);
    series.insert(file.seriesInstanceUid);
    instances.insert(file.sopInstanceUid);
  }
  EXPECT_EQ(series.size(), 4u);
  EXPECT_EQ(instances.size(), manifest.files.size());
}

TEST(SessionDicomExport, ANiftiT1GetsANewStudyAndFrameOfReferenceAndSaysSo)
{
  const std::string root = testing::TestFolder();
  const auto f = testing::MakeSessionFolder(root, false);
  DicomExportOptions options;
  options.captures3d = false;
  options.patientId = "ID-9";
  const DicomExportReport report = ExportSessionDicom(f.folder, root + "/dicom", options);
  ASSERT_EQ(report.notes.size(), 1u);
  EXPECT_NE(report.notes[0].find("does not share the T1's frame of reference"), std::string::npos);
  const DicomManifest manifest = ReadManifest(root + "/dicom");
  EXPECT_FALSE(manifest.about["shares_t1_frame_of_reference"].get<bool>());
  const DicomIdentity identity = ReadDicomIdentity(root + "/dicom/" + manifest.files.front().file);
  EXPECT_EQ(identity.patientId, "ID-9");
  EXPECT_EQ(identity.studyInstanceUid, manifest.about["study_instance_uid"]);
  EXPECT_FALSE(identity.frameOfReferenceUid.empty());
  EXPECT_EQ(identity.seriesNumber, 9001);
}

TEST(SessionDicomExport, MapsOnTheT1GridEqualABruteForceResamplingAndFdr)
{
  const std::string root = testing::TestFolder();
  const auto f = testing::MakeSessionFolder(root, false, 0.2);
  DicomExportOptions options;
  options.captures3d = false;
  ExportSessionDicom(f.folder, root + "/dicom", options);
  const Volume activity = ReadAnatomy(root + "/dicom/01_activity");
  const Volume thresholded = ReadAnatomy(root + "/dicom/02_thresholded");
  ASSERT_TRUE(activity.GetGeometry().SameGrid(DisplayOriented(f.t1).GetGeometry(), 1e-4));
  ASSERT_TRUE(thresholded.GetGeometry().SameGrid(activity.GetGeometry(), 1e-4));
  const double below = BruteForceFdr(f.pvalue, 0.2);
  ASSERT_GT(below, 0.0);
  const double quantum = 1.0 / 32000.0 + 1e-6; // |rho| <= 1: half the slope is at most this
  long passing = 0, inside = 0;
  const auto& d = activity.GetGeometry().dims;
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < d[1]; ++j)
      for (int i = 0; i < d[0]; ++i)
      {
        const Eigen::Vector3d ijk = FmriIndexOf(activity.GetGeometry(), f, i, j, k);
        ASSERT_NEAR(activity.At(i, j, k), BruteForceTrilinear(f.activity, ijk), quantum);
        const Eigen::Vector3d nearest = ijk.array().round();
        const float rho = f.activity.NearestIndex(nearest), p = f.pvalue.NearestIndex(nearest, 0, 1.0f);
        const bool passes = rho > 0.0f && p < 1.0f && p <= below;
        ASSERT_NEAR(thresholded.At(i, j, k), passes ? rho : 0.0f, quantum);
        passing += passes;
        inside += activity.At(i, j, k) != 0.0f;
      }
  EXPECT_GT(passing, 10);
  EXPECT_GT(inside, passing);
}

TEST(SessionDicomExport, AnExistingExportIsNeverOverwrittenAndAMissingPartIsNamed)
{
  const std::string root = testing::TestFolder();
  const auto f = testing::MakeSessionFolder(root, false);
  DicomExportOptions options;
  options.captures3d = false;
  ExportSessionDicom(f.folder, root + "/dicom", options);
  const std::string before = FileSha256(root + "/dicom/manifest.json");
  EXPECT_THROW(ExportSessionDicom(f.folder, root + "/dicom", options), InputError);
  EXPECT_EQ(FileSha256(root + "/dicom/manifest.json"), before);
  std::filesystem::remove(f.folder + "/fmri_to_t1.txt");
  try
  {
    ExportSessionDicom(f.folder, root + "/dicom2", options);
    FAIL() << "a session without its co-registration was exported";
  }
  catch (const InputError& e)
  {
    EXPECT_NE(std::string(e.what()).find("fmri_to_t1.txt"), std::string::npos) << e.what();
  }
}

} // namespace neuroglow
