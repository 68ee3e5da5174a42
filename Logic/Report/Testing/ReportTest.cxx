// The report's parts on small inputs with known answers, and the AAL lookup on the real atlas.
#include "ActivatedClusters.h"
#include "AtlasLookup.h"
#include "HtmlReportWriter.h"
#include "InputError.h"
#include "ReportImages.h"
#include "ReportTables.h"
#include "SessionReport.h"
#include "SvgChart.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <random>

namespace neuroglow
{
namespace
{
namespace fs = std::filesystem;

Geometry Grid(int n, double spacing)
{
  Geometry g;
  g.dims = { n, n, n };
  g.spacing = { spacing, spacing, spacing };
  g.origin = { -10.0, 20.0, 5.0 };
  return g;
}

std::string Lower(std::string s)
{
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// A folder that is removed with the test.
struct TemporaryFolder
{
  TemporaryFolder()
    : path(fs::temp_directory_path() / ("neuroglow-report-" + std::to_string(std::random_device{}())))
  {
    fs::create_directories(this->path);
  }
  ~TemporaryFolder() { fs::remove_all(this->path); }
  fs::path path;
};

// Benjamini-Hochberg written out: the largest sorted p_(k) with p_(k) <= k q / m.
double BhReference(std::vector<double> p, double q)
{
  std::sort(p.begin(), p.end());
  double threshold = 0.0;
  for (std::size_t k = 1; k <= p.size(); ++k)
  {
    if (p[k - 1] <= q * k / p.size())
    {
      threshold = p[k - 1];
    }
  }
  return threshold;
}
} // namespace

TEST(HtmlReport, EscapesMarkupInEveryStringFromTheFolder)
{
  EXPECT_EQ(EscapeMarkup("<b>\"A&B\"</b> 'c'"), "&lt;b&gt;&quot;A&amp;B&quot;&lt;/b&gt; &#39;c&#39;");
  SessionReport report;
  DicomIdentity identity;
  identity.patientName = "<script>alert('owned')</script>";
  identity.seriesDescription = "T1 <img src=x onerror=alert(1)>";
  identity.seriesNumber = 3;
  report.identity = identity;
  report.settings = { { "t1", "/data/<script>x</script>.nii" } };
  report.options.t1Path = "/data/<script>x</script>.nii";
  report.missing.push_back("timings.jsonl: <b>gone</b>");
  report.events.push_back({ 0.0, 20.0, "<i>task</i>" });
  const std::string html = HtmlReportWriter(report).Html();
  EXPECT_EQ(Lower(html).find("<script"), std::string::npos);
  EXPECT_EQ(Lower(html).find("<img src=x"), std::string::npos);
  EXPECT_EQ(html.find("<i>task"), std::string::npos);
  EXPECT_NE(html.find("&lt;script&gt;alert(&#39;owned&#39;)&lt;/script&gt;"), std::string::npos);
  EXPECT_NE(html.find("Not for diagnosis alone"), std::string::npos);
}

TEST(HtmlReport, SaysWhatIsMissingInsteadOfFailing)
{
  TemporaryFolder folder;
  SessionOptions options;
  options.source = "replay:/nowhere/run.nii.gz";
  options.t1Path = "/nowhere/t1.nii.gz";
  std::ofstream(folder.path / "session_command.json") << SessionOptionsJson(options) << "\n";
  ReportInputs inputs;
  inputs.views = false;
  const SessionReport report = SessionReport::Read(folder.path.string(), inputs);
  const auto named = [&](const std::string& part) {
    return std::any_of(
      report.missing.begin(), report.missing.end(), [&](const std::string& m) { return m.rfind(part, 0) == 0; });
  };
  EXPECT_TRUE(named("timings.jsonl"));
  EXPECT_TRUE(named("fd.tsv"));
  EXPECT_TRUE(named("final map"));
  EXPECT_TRUE(named("T1"));
  const std::string html = HtmlReportWriter(report).Html();
  EXPECT_NE(html.find("No latency statistics"), std::string::npos);
  EXPECT_NE(html.find("id=\"missing\""), std::string::npos);
}

TEST(HtmlReport, RefusesAFolderThatIsNotASessionInOneLine)
{
  TemporaryFolder folder;
  try
  {
    SessionReport::Read(folder.path.string(), ReportInputs{});
    FAIL() << "no exception";
  }
  catch (const InputError& e)
  {
    const std::string message = e.what();
    EXPECT_NE(message.find("is not a session folder"), std::string::npos);
    EXPECT_EQ(message.find('\n'), std::string::npos);
  }
}

TEST(ActivatedClusters, FaceNeighboursMakeOneClusterAndADiagonalTouchDoesNot)
{
  const Geometry g = Grid(6, 2.0);
  std::vector<char> in(g.VoxelCount(), 0);
  const auto at = [&](int i, int j, int k) { return static_cast<std::size_t>(i + 6 * (j + 6 * k)); };
  in[at(1, 1, 1)] = in[at(2, 1, 1)] = in[at(2, 2, 1)] = in[at(2, 2, 2)] = 1; // four, face to face
  in[at(3, 3, 3)] = 1;                                                       // touches only at a corner
  in[at(5, 5, 0)] = in[at(5, 5, 1)] = 1;                                     // two at the grid's edge
  auto components = ConnectedComponents(g, in);
  std::vector<std::size_t> sizes;
  for (const auto& c : components)
  {
    sizes.push_back(c.size());
  }
  std::sort(sizes.begin(), sizes.end());
  EXPECT_EQ(sizes, (std::vector<std::size_t>{ 1, 2, 4 }));
}

TEST(ActivatedClusters, PeakIsTheLargestStatisticInRasMmOfBothWorlds)
{
  const Geometry g = Grid(8, 3.0);
  Volume value(g), pvalue(g);
  std::fill(pvalue.Data().begin(), pvalue.Data().end(), 1.0f);
  const auto set = [&](int i, int j, int k, float v, float p) {
    value.At(i, j, k) = v;
    pvalue.At(i, j, k) = p;
  };
  set(2, 3, 4, 0.6f, 1e-4f);
  set(3, 3, 4, 0.8f, 1e-6f); // the peak
  set(4, 3, 4, 0.5f, 1e-3f);
  set(6, 6, 6, 0.7f, 1e-5f);
  std::vector<char> mask(g.VoxelCount(), 1);
  const auto passing = FindPassingVoxels(value, pvalue, mask, { ThresholdKind::P, 0.01 }, ActivityMethod::Cca);
  EXPECT_EQ(passing.count, 4);
  Eigen::Matrix4d fmriToT1 = Eigen::Matrix4d::Identity();
  fmriToT1.block<3, 1>(0, 3) = Eigen::Vector3d(1.0, -2.0, 3.0);
  const auto clusters = FindActivatedClusters(value, pvalue, passing, fmriToT1);
  ASSERT_EQ(clusters.size(), 2u);
  EXPECT_EQ(clusters[0].voxels, 3);
  EXPECT_DOUBLE_EQ(clusters[0].volumeMm3, 3 * 27.0);
  EXPECT_FLOAT_EQ(clusters[0].peakStatistic, 0.8f);
  EXPECT_EQ(clusters[0].peakIndex, (std::array<int, 3>{ 3, 3, 4 }));
  EXPECT_TRUE(clusters[0].peakFmriMm.isApprox(Eigen::Vector3d(-10.0 + 9.0, 20.0 + 9.0, 5.0 + 12.0)));
  EXPECT_TRUE(clusters[0].peakT1Mm.isApprox(clusters[0].peakFmriMm + Eigen::Vector3d(1.0, -2.0, 3.0)));
  EXPECT_EQ(clusters[1].voxels, 1);
}

TEST(ActivatedClusters, FdrRuleIsBenjaminiHochbergOverTheMaskAndPositiveOnly)
{
  const Geometry g = Grid(10, 2.0);
  Volume value(g), pvalue(g);
  std::mt19937 random(7);
  std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
  std::vector<char> mask(g.VoxelCount(), 0);
  std::vector<double> inMask;
  for (std::size_t v = 0; v < g.VoxelCount(); ++v)
  {
    mask[v] = v % 3 != 0;
    const bool active = v % 17 == 0;
    pvalue.Data()[v] = active ? 1e-5f * uniform(random) : uniform(random);
    value.Data()[v] = (v % 34 == 17) ? -0.9f : 0.1f + uniform(random); // some significant but negative
    if (mask[v])
    {
      inMask.push_back(pvalue.Data()[v]);
    }
  }
  const auto passing = FindPassingVoxels(value, pvalue, mask, { ThresholdKind::Fdr, 0.05 }, ActivityMethod::Cca);
  const double reference = BhReference(inMask, 0.05);
  EXPECT_GT(reference, 0.0);
  EXPECT_FLOAT_EQ(static_cast<float>(passing.pThreshold), static_cast<float>(reference));
  long expected = 0;
  for (std::size_t v = 0; v < g.VoxelCount(); ++v)
  {
    expected += mask[v] && value.Data()[v] > 0.0f && pvalue.Data()[v] <= reference;
  }
  EXPECT_EQ(passing.count, expected);
}

TEST(ReportTables, QuantileInterpolatesBetweenOrderStatisticsAsNumPyDoes)
{
  const std::vector<double> v = { 4.0, 1.0, 3.0, 2.0 };
  EXPECT_DOUBLE_EQ(Quantile(v, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.9), 3.7);
  EXPECT_DOUBLE_EQ(Quantile(v, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(Quantile({}, 0.5), 0.0);
}

TEST(ReportImages, Base64IsRfc4648)
{
  const auto bytes = [](const std::string& s) { return std::vector<std::uint8_t>(s.begin(), s.end()); };
  EXPECT_EQ(Base64(bytes("Man")), "TWFu");
  EXPECT_EQ(Base64(bytes("Ma")), "TWE=");
  EXPECT_EQ(Base64(bytes("M")), "TQ==");
  EXPECT_EQ(Base64(bytes("foobar")), "Zm9vYmFy");
  MosaicImage image;
  image.width = 2;
  image.height = 1;
  image.rgb = { 255, 0, 0, 0, 0, 255 };
  const auto png = EncodePng(image);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(std::string(png.begin() + 1, png.begin() + 4), "PNG");
}

TEST(SvgChart, LinesCarryTheirExactValuesAndMarksTheirPoints)
{
  SvgChart chart("fd-plot", "FD <mm>", "volume", "mm");
  chart.AddLine("FD", "#333333", { 0, 1, 2 }, { 0.0, 0.529042, 1.25 });
  chart.AddLevel(0.9, "#d62728", "censoring 0.9 mm");
  chart.AddMarks("censored", "#d62728", { 2 }, { 1.25 });
  const std::string svg = chart.Svg();
  EXPECT_NE(svg.find("data-values=\"0 0.529042 1.25\""), std::string::npos);
  EXPECT_NE(svg.find("class=\"censored\""), std::string::npos);
  EXPECT_NE(svg.find("FD &lt;mm&gt;"), std::string::npos);
}

TEST(AtlasLookup, NamesThePrecentralGyriOfColin27)
{
  std::string whyNot;
  const auto atlas = AtlasLookup::Open(NEUROGLOW_DATA_DIR, whyNot);
  ASSERT_TRUE(atlas) << whyNot;
  EXPECT_EQ(atlas->LabelAt({ -38.0, -20.0, 56.0 }), "Precentral_L");
  EXPECT_EQ(atlas->LabelAt({ 38.0, -20.0, 56.0 }), "Precentral_R");
  EXPECT_EQ(atlas->LabelAt({ 0.0, 0.0, 200.0 }), "outside the atlas's regions");
  EXPECT_FALSE(AtlasLookup::Open("/nonexistent", whyNot));
  EXPECT_NE(whyNot.find("no AAL atlas"), std::string::npos);
}

} // namespace neuroglow

namespace neuroglow
{

TEST(HtmlReport, NamesThePatientAndSeriesOfADicomT1)
{
  const std::string t1 = std::string(NEUROGLOW_DATA_DIR) + "/MR_small.dcm";
  const DicomIdentity expected = ReadDicomIdentity(t1);
  ASSERT_FALSE(expected.patientName.empty());
  TemporaryFolder folder;
  SessionOptions options;
  options.source = "replay:/nowhere/run.nii.gz";
  options.t1Path = t1;
  std::ofstream(folder.path / "session_command.json") << SessionOptionsJson(options) << "\n";
  ReportInputs inputs;
  inputs.views = false;
  const SessionReport report = SessionReport::Read(folder.path.string(), inputs);
  ASSERT_TRUE(report.identity);
  EXPECT_EQ(report.identity->patientName, expected.patientName);
  const std::string html = HtmlReportWriter(report).Html();
  EXPECT_NE(html.find("<td>Patient name</td><td>" + EscapeMarkup(expected.patientName) + "</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>Patient ID</td><td>" + EscapeMarkup(expected.patientId) + "</td>"), std::string::npos);
  EXPECT_NE(html.find(EscapeMarkup(SeriesName(expected))), std::string::npos);
  EXPECT_EQ(html.find("no patient identity"), std::string::npos);
}

} // namespace neuroglow
