#include "DicomLayouts.h"

#include "DicomSliceStack.h"
#include "DicomTags.h"
#include "DicomValues.h"
#include "InputError.h"

#include <gdcmDataSet.h>
#include <gdcmSequenceOfItems.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace neuroglow
{
namespace
{
// DICOM LPS <-> NIfTI RAS: negate x and y.
Eigen::Vector3d LpsToRas(const Eigen::Vector3d& v)
{
  return Eigen::Vector3d(-v[0], -v[1], v[2]);
}

struct Orientation
{
  Eigen::Vector3d rowLps;    // direction of increasing column index (i)
  Eigen::Vector3d columnLps; // direction of increasing row index (j)
};

Orientation ParseOrientation(const std::vector<double>& iop, const std::string& path)
{
  if (iop.size() != 6)
  {
    throw InputError(path + ": no usable Image Orientation (Patient)");
  }
  Orientation o{ Eigen::Vector3d(iop[0], iop[1], iop[2]), Eigen::Vector3d(iop[3], iop[4], iop[5]) };
  if (std::abs(o.rowLps.norm() - 1.0) > 1e-3 || std::abs(o.columnLps.norm() - 1.0) > 1e-3 ||
    std::abs(o.rowLps.dot(o.columnLps)) > 1e-3)
  {
    throw InputError(path + ": Image Orientation (Patient) is not two orthonormal directions");
  }
  o.rowLps.normalize();
  o.columnLps.normalize();
  return o;
}

Geometry SliceGeometry(const Orientation& o, const Eigen::Vector3d& firstLps, const Eigen::Vector3d& normalLps,
  const std::vector<double>& pixelSpacing, double sliceSpacing, int columns, int rows, int slices)
{
  Geometry g;
  g.dims = { columns, rows, slices };
  // Pixel Spacing is (row spacing, column spacing): [1] between columns, along i.
  g.spacing = { pixelSpacing[1], pixelSpacing[0], sliceSpacing };
  g.direction.col(0) = LpsToRas(o.rowLps);
  g.direction.col(1) = LpsToRas(o.columnLps);
  g.direction.col(2) = LpsToRas(normalLps.normalized());
  const Eigen::Vector3d origin = LpsToRas(firstLps);
  g.origin = { origin[0], origin[1], origin[2] };
  return g;
}

std::vector<double> RequiredSpacing(std::vector<double> spacing, const std::string& path)
{
  if (spacing.size() != 2 || !(spacing[0] > 0.0) || !(spacing[1] > 0.0))
  {
    throw InputError(path + ": no usable Pixel Spacing");
  }
  return spacing;
}

// A slice's thickness (mm) when the file gives a positive one, else 1 mm.
double ThicknessOr1(const std::vector<double>& thickness)
{
  return thickness.size() == 1 && thickness[0] > 0.0 ? thickness[0] : 1.0;
}

// ----------------------------------------------------------------------------- mosaic

// The mosaic's slice normal (LPS): the CSA header's SliceNormalVector when it has one, which
// must then agree with the image orientation; else the orientation's own normal.
Eigen::Vector3d MosaicNormal(const CsaElements& csa, const Orientation& o, const std::string& path)
{
  const auto normal = CsaNumbers(csa, "SliceNormalVector");
  Eigen::Vector3d n = o.rowLps.cross(o.columnLps);
  if (normal.size() == 3)
  {
    n = Eigen::Vector3d(normal[0], normal[1], normal[2]);
    if (std::abs(n.norm() - 1.0) > 1e-2 || std::abs(n.dot(o.rowLps.cross(o.columnLps))) < 0.99)
    {
      throw InputError(path + ": CSA SliceNormalVector is not normal to the image orientation");
    }
  }
  return n;
}

// The distance between the mosaic's slices (mm): Spacing Between Slices, else Slice Thickness.
double MosaicSliceSpacing(const gdcm::DataSet& ds, const std::string& path)
{
  const auto between = NumberValues(ds, Tags::SpacingBetweenSlices);
  const auto thickness = NumberValues(ds, Tags::SliceThickness);
  if (between.size() == 1 && between[0] > 0.0)
  {
    return between[0];
  }
  if (thickness.size() == 1 && thickness[0] > 0.0)
  {
    return thickness[0];
  }
  throw InputError(path + ": mosaic without Spacing Between Slices or Slice Thickness");
}

// ----------------------------------------------------------------------------- multi-frame

// One frame of an enhanced image: where its first voxel is (mm, LPS), when it was acquired.
struct Frame
{
  Eigen::Vector3d positionLps;
  long temporal = 0;
  unsigned index = 0;
};

// The in-plane grid every frame must share, as the functional groups give it.
struct FrameGrid
{
  std::vector<double> orientation; // Image Orientation (Patient), 6 numbers when usable
  std::vector<double> spacing;     // Pixel Spacing (mm)
};

// Each frame's position and temporal index; throws unless all frames share one grid.
std::vector<Frame> ReadFrames(const gdcm::SequenceOfItems& perFrame, const gdcm::DataSet* shared, unsigned count,
  const std::string& path, FrameGrid& grid)
{
  std::vector<Frame> frames(count);
  for (unsigned f = 0; f < count; ++f)
  {
    const gdcm::DataSet& item = perFrame.GetItem(f + 1).GetNestedDataSet();
    const auto ipp = FunctionalGroupNumbers(&item, shared, Tags::PlanePositionSequence, Tags::ImagePositionPatient);
    const auto iop =
      FunctionalGroupNumbers(&item, shared, Tags::PlaneOrientationSequence, Tags::ImageOrientationPatient);
    const auto spacing = FunctionalGroupNumbers(&item, shared, Tags::PixelMeasuresSequence, Tags::PixelSpacing);
    if (ipp.size() != 3)
    {
      throw InputError(path + ": frame " + std::to_string(f + 1) + " has no plane position");
    }
    if (f == 0)
    {
      grid = { iop, spacing };
    }
    else if (iop.size() != grid.orientation.size() || spacing != grid.spacing ||
      !std::equal(grid.orientation.begin(), grid.orientation.end(), iop.begin(),
        [](double a, double b) { return std::abs(a - b) < 1e-4; }))
    {
      throw InputError(path + ": frames differ in orientation or pixel spacing (not one grid)");
    }
    frames[f].positionLps = Eigen::Vector3d(ipp[0], ipp[1], ipp[2]);
    frames[f].index = f;
    const auto temporal =
      FunctionalGroupNumbers(&item, nullptr, Tags::FrameContentSequence, Tags::TemporalPositionIndex);
    frames[f].temporal = temporal.size() == 1 ? static_cast<long>(temporal[0]) : 0;
  }
  return frames;
}

// The frames' temporal indices, ascending, each once.
std::vector<long> TemporalPositions(const std::vector<Frame>& frames)
{
  std::vector<long> positions;
  for (const Frame& f : frames)
  {
    positions.push_back(f.temporal);
  }
  std::sort(positions.begin(), positions.end());
  positions.erase(std::unique(positions.begin(), positions.end()), positions.end());
  return positions;
}

// Where the frames of one temporal position go: their common grid in LPS.
struct FramePlacement
{
  Orientation orientation;
  Eigen::Vector3d normalLps;
  std::vector<double> spacing; // mm
  double sliceThickness;       // mm
};

// The frames of temporal position `t`, each a one-slice volume, stacked along the normal.
Volume StackTemporalPosition(
  const std::vector<Frame>& frames, long t, const DicomPixels& px, const FramePlacement& place, const std::string& path)
{
  const std::size_t frameVoxels = std::size_t(px.columns) * px.rows;
  std::vector<Volume> slices;
  for (const Frame& f : frames)
  {
    if (f.temporal == t)
    {
      Volume slice(SliceGeometry(place.orientation, f.positionLps, place.normalLps, place.spacing, place.sliceThickness,
        static_cast<int>(px.columns), static_cast<int>(px.rows), 1));
      const float* frame = px.values.data() + frameVoxels * f.index;
      std::copy(frame, frame + frameVoxels, slice.Data().begin());
      slices.push_back(std::move(slice));
    }
  }
  return StackSlices(std::move(slices), path);
}
} // namespace

std::vector<double> CsaNumbers(const CsaElements& csa, const char* name)
{
  const auto element = csa.find(name);
  if (element == csa.end())
  {
    return {};
  }
  std::vector<double> values;
  for (const std::string& item : element->second)
  {
    const std::vector<double> v = ParseDecimals(item);
    if (v.size() != 1)
    {
      return {};
    }
    values.push_back(v[0]);
  }
  return values;
}

void ReadMosaic(const gdcm::DataSet& ds, const DicomPixels& px, long tiles, const CsaElements& csa,
  const std::string& path, DicomImage& out)
{
  const Orientation o = ParseOrientation(NumberValues(ds, Tags::ImageOrientationPatient), path);
  const auto ipp = NumberValues(ds, Tags::ImagePositionPatient);
  if (ipp.size() != 3)
  {
    throw InputError(path + ": mosaic without Image Position (Patient)");
  }
  const auto spacing = RequiredSpacing(NumberValues(ds, Tags::PixelSpacing), path);
  const int perRow = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(tiles))));
  if (tiles < 1 || px.frames != 1 || px.columns % perRow != 0 || px.rows % perRow != 0)
  {
    throw InputError(path + ": mosaic of " + std::to_string(px.columns) + "x" + std::to_string(px.rows) +
      " cannot hold " + std::to_string(tiles) + " equal tiles");
  }
  const int tileColumns = static_cast<int>(px.columns) / perRow;
  const int tileRows = static_cast<int>(px.rows) / perRow;
  const Eigen::Vector3d n = MosaicNormal(csa, o, path);
  const double sliceSpacing = MosaicSliceSpacing(ds, path);
  // Image Position is the corner of the whole mosaic as if it were one big image; the first
  // tile's first voxel sits half the difference between mosaic and tile size further in.
  const Eigen::Vector3d ippLps(ipp[0], ipp[1], ipp[2]);
  const Eigen::Vector3d firstLps = ippLps + o.rowLps * spacing[1] * 0.5 * (px.columns - tileColumns) +
    o.columnLps * spacing[0] * 0.5 * (px.rows - tileRows);

  Volume v(SliceGeometry(o, firstLps, n, spacing, sliceSpacing, tileColumns, tileRows, static_cast<int>(tiles)));
  for (int k = 0; k < tiles; ++k)
  {
    const int tileRow = k / perRow, tileColumn = k % perRow;
    for (int j = 0; j < tileRows; ++j)
    {
      const float* row = px.values.data() + (static_cast<std::size_t>(tileRow) * tileRows + j) * px.columns +
        static_cast<std::size_t>(tileColumn) * tileColumns;
      std::copy(row, row + tileColumns, &v.At(0, j, k));
    }
  }
  out.layout = DicomImage::Layout::Mosaic;
  out.volumes.push_back(std::move(v));
}

void ReadMultiFrame(const gdcm::DataSet& ds, const DicomPixels& px, const std::string& path, DicomImage& out)
{
  const gdcm::DataElement* perFrameElement = FindElement(ds, Tags::PerFrameFunctionalGroupsSequence);
  gdcm::SmartPointer<gdcm::SequenceOfItems> perFrame;
  if (perFrameElement) // always: the caller found it
  {
    perFrame = perFrameElement->GetValueAsSQ();
  }
  const gdcm::DataSet* shared = FirstItemOf(ds, Tags::SharedFunctionalGroupsSequence);
  if (!perFrame || perFrame->GetNumberOfItems() != px.frames)
  {
    throw InputError(path + ": multi-frame image with " + std::to_string(px.frames) + " frames but " +
      std::to_string(perFrame ? perFrame->GetNumberOfItems() : 0) + " per-frame functional groups");
  }
  FrameGrid grid;
  const std::vector<Frame> frames = ReadFrames(*perFrame, shared, px.frames, path, grid);
  FramePlacement place;
  place.orientation = ParseOrientation(grid.orientation, path);
  place.spacing = RequiredSpacing(grid.spacing, path);
  place.sliceThickness =
    ThicknessOr1(FunctionalGroupNumbers(nullptr, shared, Tags::PixelMeasuresSequence, Tags::SliceThickness));
  place.normalLps = place.orientation.rowLps.cross(place.orientation.columnLps);

  for (const long t : TemporalPositions(frames))
  {
    Volume v = StackTemporalPosition(frames, t, px, place, path);
    if (!out.volumes.empty() && v.GetGeometry().dims != out.volumes.front().GetGeometry().dims)
    {
      throw InputError(path + ": temporal positions hold different numbers of frames");
    }
    out.volumes.push_back(std::move(v));
    out.temporalIndices.push_back(t);
  }
  out.layout = DicomImage::Layout::MultiFrame;
}

void ReadSlice(const gdcm::DataSet& ds, const DicomPixels& px, const std::string& path, DicomImage& out)
{
  const Orientation o = ParseOrientation(NumberValues(ds, Tags::ImageOrientationPatient), path);
  const auto ipp = NumberValues(ds, Tags::ImagePositionPatient);
  if (ipp.size() != 3)
  {
    throw InputError(path + ": slice without Image Position (Patient)");
  }
  const auto spacing = RequiredSpacing(NumberValues(ds, Tags::PixelSpacing), path);
  const double thickness = ThicknessOr1(NumberValues(ds, Tags::SliceThickness));
  Volume v(SliceGeometry(o, Eigen::Vector3d(ipp[0], ipp[1], ipp[2]), o.rowLps.cross(o.columnLps), spacing, thickness,
    static_cast<int>(px.columns), static_cast<int>(px.rows), 1));
  std::copy(px.values.begin(), px.values.begin() + v.Data().size(), v.Data().begin());
  out.layout = DicomImage::Layout::Slice;
  out.volumes.push_back(std::move(v));
}

} // namespace neuroglow
