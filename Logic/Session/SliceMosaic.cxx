#include "SliceMosaic.h"

#include "InputError.h"

#include <Eigen/Geometry>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkUnsignedCharArray.h>
#include <vtkPointData.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace neuroglow
{

SliceMosaic::SliceMosaic(const Volume& t1, int slices, int columns)
  : T1Grid(t1.GetGeometry())
{
  if (t1.Empty() || slices < 1 || columns < 1)
  {
    throw InputError("slice mosaic: no T1 (or no slices asked for)");
  }
  const float top = RobustMaximum(t1.Data());
  const float head = 0.1f * top;
  Eigen::Vector3d low = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
  Eigen::Vector3d high = -low;
  const auto& d = this->T1Grid.dims;
  const Eigen::Matrix4d toWorld = this->T1Grid.IndexToWorld();
  for (int k = 0; k < d[2]; ++k)
  {
    for (int j = 0; j < d[1]; ++j)
    {
      for (int i = 0; i < d[0]; ++i)
      {
        if (top > 0.0f && t1.At(i, j, k) > head)
        {
          const Eigen::Vector3d w = (toWorld * Eigen::Vector4d(i, j, k, 1.0)).head<3>();
          low = low.cwiseMin(w);
          high = high.cwiseMax(w);
        }
      }
    }
  }
  if (!(low.x() <= high.x()))
  {
    throw InputError("slice mosaic: the T1 has no voxel brighter than a tenth of its 98th percentile");
  }
  this->Pixel = *std::min_element(this->T1Grid.spacing.begin(), this->T1Grid.spacing.end());
  this->Columns = std::min(columns, slices);
  this->Rows = (slices + this->Columns - 1) / this->Columns;
  this->TileWidth = static_cast<int>(std::ceil((high.x() - low.x()) / this->Pixel)) + 1;
  this->TileHeight = static_cast<int>(std::ceil((high.y() - low.y()) / this->Pixel)) + 1;
  this->LeftX = high.x(); // radiological: the patient's right (+x) on the left
  this->TopY = high.y();  // anterior up
  const double dz = (high.z() - low.z()) / slices;
  for (int s = 0; s < slices; ++s)
  {
    this->SliceZ.push_back(low.z() + (s + 0.5) * dz);
  }

  this->Grey.assign(static_cast<std::size_t>(this->Width()) * this->Height(), 0);
  const Eigen::Matrix4d toIndex = this->T1Grid.WorldToIndex();
  for (int y = 0; y < this->Height(); ++y)
  {
    for (int x = 0; x < this->Width(); ++x)
    {
      if (const auto w = this->WorldAt(x, y))
      {
        const Eigen::Vector3d ijk = (toIndex * w->homogeneous()).head<3>();
        const double g = 255.0 * t1.SampleIndex(ijk) / top;
        this->Grey[static_cast<std::size_t>(y) * this->Width() + x] =
          static_cast<std::uint8_t>(std::clamp(g, 0.0, 255.0));
      }
    }
  }
}

std::optional<Eigen::Vector3d> SliceMosaic::WorldAt(int x, int y) const
{
  if (x < 0 || y < 0 || x >= this->Width() || y >= this->Height())
  {
    return std::nullopt;
  }
  const int column = x / (this->TileWidth + Gap), row = y / (this->TileHeight + Gap);
  const int u = x - column * (this->TileWidth + Gap), v = y - row * (this->TileHeight + Gap);
  const int s = row * this->Columns + column;
  if (u >= this->TileWidth || v >= this->TileHeight || s >= this->Slices())
  {
    return std::nullopt;
  }
  return Eigen::Vector3d(this->LeftX - u * this->Pixel, this->TopY - v * this->Pixel, this->SliceZ[s]);
}

std::optional<std::array<int, 2>> SliceMosaic::PixelAt(const Eigen::Vector3d& world) const
{
  const double dz = this->Slices() > 1 ? this->SliceZ[1] - this->SliceZ[0] : 2.0 * this->Pixel;
  const int s = static_cast<int>(std::lround((world.z() - this->SliceZ[0]) / dz));
  const int u = static_cast<int>(std::lround((this->LeftX - world.x()) / this->Pixel));
  const int v = static_cast<int>(std::lround((this->TopY - world.y()) / this->Pixel));
  if (s < 0 || s >= this->Slices() || u < 0 || v < 0 || u >= this->TileWidth || v >= this->TileHeight)
  {
    return std::nullopt;
  }
  const int column = s % this->Columns, row = s / this->Columns;
  return std::array<int, 2>{ column * (this->TileWidth + Gap) + u, row * (this->TileHeight + Gap) + v };
}

MosaicImage SliceMosaic::Compose(const Volume* shown, const Eigen::Matrix4d& fmriToT1) const
{
  MosaicImage image;
  image.width = this->Width();
  image.height = this->Height();
  image.rgb.resize(this->Grey.size() * 3);
  for (std::size_t p = 0; p < this->Grey.size(); ++p)
  {
    std::fill_n(image.rgb.begin() + 3 * p, 3, this->Grey[p]);
  }
  if (!shown || shown->Empty())
  {
    return image;
  }
  // Colour from the smallest |value| shown (the threshold) to the largest.
  float lowest = std::numeric_limits<float>::max(), highest = 0.0f;
  for (float v : shown->Data())
  {
    if (v != 0.0f && std::isfinite(v))
    {
      lowest = std::min(lowest, std::abs(v));
      highest = std::max(highest, std::abs(v));
    }
  }
  if (highest == 0.0f)
  {
    return image;
  }
  const float span = highest > lowest ? highest - lowest : 1.0f;
  const Eigen::Matrix4d t1ToFmriIndex = shown->GetGeometry().WorldToIndex() * fmriToT1.inverse();
  for (int y = 0; y < image.height; ++y)
  {
    for (int x = 0; x < image.width; ++x)
    {
      const auto w = this->WorldAt(x, y);
      if (!w)
      {
        continue;
      }
      const float v = shown->NearestIndex((t1ToFmriIndex * w->homogeneous()).head<3>());
      if (v == 0.0f || !std::isfinite(v))
      {
        continue;
      }
      const auto f = static_cast<std::uint8_t>(255.0f * std::clamp((std::abs(v) - lowest) / span, 0.0f, 1.0f));
      std::uint8_t* rgb = &image.rgb[3 * (static_cast<std::size_t>(y) * image.width + x)];
      rgb[0] = v > 0.0f ? 255 : 0;
      rgb[1] = f;
      rgb[2] = v > 0.0f ? 0 : 255;
    }
  }
  return image;
}

void WritePng(const std::string& path, const MosaicImage& image)
{
  vtkNew<vtkImageData> data;
  data->SetDimensions(image.width, image.height, 1);
  vtkNew<vtkUnsignedCharArray> rgb;
  rgb->SetNumberOfComponents(3);
  rgb->SetNumberOfTuples(static_cast<vtkIdType>(image.width) * image.height);
  for (int y = 0; y < image.height; ++y) // VTK's rows run from the bottom
  {
    std::copy_n(&image.rgb[3 * static_cast<std::size_t>(image.height - 1 - y) * image.width], 3 * image.width,
      rgb->GetPointer(3 * static_cast<vtkIdType>(y) * image.width));
  }
  data->GetPointData()->SetScalars(rgb);
  vtkNew<vtkPNGWriter> writer;
  writer->SetFileName(path.c_str());
  writer->SetInputData(data);
  writer->Write();
  if (writer->GetErrorCode() != 0)
  {
    throw std::runtime_error(path + ": cannot write the PNG");
  }
}

} // namespace neuroglow
