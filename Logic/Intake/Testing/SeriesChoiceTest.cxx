// Which series a watched folder takes: the scanner's derived series (motion-corrected copies,
// phase images), localisers left out unless chosen, by number or description; on identities
// made here, and on a real folder of mosaics (an EPI series, its MOCO copy and a localiser).
#include "DicomIdentity.h"
#include "FolderSource.h"
#include "InputError.h"
#include "IntakeFixtures.h"
#include "Recorder.h"
#include "SeriesGuard.h"
#include "TestData.h"

#include <gtest/gtest.h>

#include <filesystem>

using namespace neuroglow;
using namespace neuroglow::testing;
namespace fs = std::filesystem;

namespace
{
DicomIdentity Series(long number, const std::string& description, std::vector<std::string> imageType)
{
  DicomIdentity id;
  id.seriesNumber = number;
  id.seriesDescription = description;
  id.seriesInstanceUid = "1.2.3." + std::to_string(number);
  id.imageType = std::move(imageType);
  return id;
}

// Writes acquisitions 1..count of a mosaic series into `folder` as `prefix`N.dcm.
void WriteSeries(const std::string& folder, const std::string& prefix, int count, const std::string& uid, long number,
  const std::string& description, const std::string& imageType)
{
  for (int a = 1; a <= count; ++a)
  {
    const std::string staged = (fs::path(folder).parent_path() / (prefix + "staged.dcm")).string();
    WriteMosaic(staged, a, 10 * a, uid);
    RewriteDicom(staged, (fs::path(folder) / (prefix + std::to_string(a) + ".dcm")).string(),
      { { Tags::SeriesNumber, "IS", std::to_string(number) }, { Tags::SeriesDescription, "LO", description },
        { Tags::ImageType, "CS", imageType } });
  }
}
} // namespace

TEST(SeriesChoice, LeavesOutTheScannersDerivedPhaseAndLocaliserSeriesUnlessChosen)
{
  const DicomIdentity epi = Series(5, "ep2d_bold", { "ORIGINAL", "PRIMARY", "M", "ND", "MOSAIC" });
  const DicomIdentity moco = Series(6, "MoCoSeries", { "DERIVED", "PRIMARY", "M", "ND", "MOSAIC", "MOCO" });
  const DicomIdentity derived = Series(7, "ep2d_bold_TTEST", { "DERIVED", "SECONDARY" });
  const DicomIdentity phase = Series(8, "gre_field_map", { "ORIGINAL", "PRIMARY", "P", "ND" });
  const DicomIdentity localiserType = Series(1, "3pl", { "ORIGINAL", "PRIMARY", "LOCALIZER" });
  const DicomIdentity scout = Series(2, "AAHScout_32ch", { "ORIGINAL", "PRIMARY", "M", "ND" });
  const DicomIdentity localizer = Series(3, "3-Plane Localizer", {});

  const SeriesChoice none;
  EXPECT_EQ(none.Refusal(epi), "");
  EXPECT_NE(
    none.Refusal(moco).find("the scanner's motion-corrected copy (ImageType DERIVED\\PRIMARY"), std::string::npos);
  EXPECT_NE(none.Refusal(derived).find("a series the scanner derived"), std::string::npos);
  EXPECT_NE(none.Refusal(phase).find("phase images"), std::string::npos);
  EXPECT_NE(none.Refusal(localiserType).find("a localiser (ImageType"), std::string::npos);
  EXPECT_NE(none.Refusal(scout).find("a localiser (\"AAHScout_32ch\")"), std::string::npos);
  EXPECT_NE(none.Refusal(localizer).find("a localiser"), std::string::npos);
  EXPECT_EQ(DerivedSeriesReason(epi), "");
  EXPECT_EQ(DerivedSeriesReason(Series(9, "t1_mprage", { "ORIGINAL", "PRIMARY", "M", "NORM", "DIS2D" })), "");

  // Chosen by number or by description (any case): that series only, whatever its kind.
  const SeriesChoice six("6");
  EXPECT_EQ(six.Refusal(moco), "");
  EXPECT_EQ(six.Refusal(epi), "not the chosen series (6)");
  const SeriesChoice byName(" MOCOSERIES ");
  EXPECT_EQ(byName.Refusal(moco), "");
  EXPECT_EQ(byName.Refusal(epi), "not the chosen series (MOCOSERIES)");
}

TEST(SeriesChoice, GoesIntoAFolderSourcesUriAndNoOtherKind)
{
  EXPECT_EQ(ChooseSeriesInUri("folder:/x", ""), "folder:/x");
  EXPECT_EQ(ChooseSeriesInUri("folder:/x", "12"), "folder:/x?series=12");
  EXPECT_EQ(ChooseSeriesInUri("folder:/x?poll=1", "ep2d bold"), "folder:/x?poll=1&series=ep2d bold");
  EXPECT_EQ(ChooseSeriesInUri("igtl://127.0.0.1:18944", "12"), "igtl://127.0.0.1:18944");
  EXPECT_THROW(ChooseSeriesInUri("folder:/x", "a&b"), InputError);
  EXPECT_NO_THROW(FolderSource(SourceUri::Parse("folder:/x?series=ep2d bold")));
}

TEST(FolderSource, TakesTheEpiSeriesIgnoringItsMocoCopyAndTheLocaliserSayingSoOnceEach)
{
  NEUROGLOW_REQUIRE_DATA(MosaicTemplate());
  ScratchDir scratch;
  const std::string folder = scratch.File("export");
  fs::create_directories(folder);
  WriteSeries(folder, "epi", 4, "1.2.3.5", 5, "ep2d_bold", "ORIGINAL\\PRIMARY\\M\\ND\\MOSAIC");
  WriteSeries(folder, "moco", 4, "1.2.3.6", 6, "MoCoSeries", "DERIVED\\PRIMARY\\M\\ND\\MOSAIC\\MOCO");
  WriteSeries(folder, "scout", 2, "1.2.3.1", 1, "AAHScout", "ORIGINAL\\PRIMARY\\M\\ND");

  for (const std::string chosen : { "", "6" })
  {
    CollectingSink sink;
    Recorder recorder(scratch.File("session" + chosen), "test", sink);
    FolderSource source(
      SourceUri::Parse(ChooseSeriesInUri("folder:" + folder + "?gap_wait=0.3&settle=0.3&interval=0.05", chosen)));
    source.Start(recorder);
    ASSERT_TRUE(sink.WaitFor(4, 20.0)) << sink.Volumes().size() << " volumes delivered";
    ASSERT_TRUE(sink.WaitForMessage(chosen.empty() ? "\"AAHScout\" ignored" : "\"ep2d_bold\" ignored", 10.0));
    ASSERT_TRUE(sink.WaitForMessage("\"AAHScout\" ignored", 10.0));
    source.Stop();
    const std::vector<AcquiredVolume> volumes = sink.Volumes();
    ASSERT_EQ(volumes.size(), 4u);
    for (long a = 1; a <= 4; ++a)
    {
      EXPECT_EQ(volumes[a - 1].index, a);
      EXPECT_EQ(volumes[a - 1].series, chosen.empty() ? "1.2.3.5" : "1.2.3.6");
    }
    if (chosen.empty())
    {
      EXPECT_EQ(sink.CountMessages("series 6 \"MoCoSeries\" ignored: the scanner's motion-corrected copy"), 1u);
      EXPECT_EQ(sink.CountMessages("series 1 \"AAHScout\" ignored: a localiser"), 1u);
      EXPECT_EQ(sink.CountMessages("ep2d_bold\" ignored"), 0u);
    }
    else
    {
      EXPECT_EQ(sink.CountMessages("series 5 \"ep2d_bold\" ignored: not the chosen series (6)"), 1u);
      EXPECT_EQ(sink.CountMessages("series 1 \"AAHScout\" ignored: not the chosen series (6)"), 1u);
      EXPECT_EQ(sink.CountMessages("MoCoSeries\" ignored"), 0u);
    }
    EXPECT_EQ(sink.CountMessages("another series"), 0u); // none reached the run's guard
  }
}
