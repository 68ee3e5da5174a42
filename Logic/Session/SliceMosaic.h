#pragma once
// The conventional 2D display the paper compares the glow with: axial slices of the T1 in a
// grid, the shown activity map over it (red to yellow where positive, blue to cyan where
// negative, nearest fMRI voxel, so that what is coloured is exactly what passed the
// threshold). Radiological convention as at the scanner console: the patient's right on the
// left of each tile, anterior up; slices run from inferior (top left) to superior.
// Pixels are square, at the T1's finest spacing (mm). The layout is fixed when made, so a
// pixel always names the same RAS point (WorldAt): the GUI picks voxels with it.

#include "Volume.h"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace neuroglow
{

/// An RGB image, 3 bytes per pixel, rows from the top.
struct MosaicImage
{
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
};

class SliceMosaic
{
public:
  /// Lays out `slices` axial slices evenly through the head (the T1 above a tenth of its 98th
  /// percentile), `columns` per row. Throws InputError on an empty T1 or no head in it.
  explicit SliceMosaic(const Volume& t1, int slices = 24, int columns = 6);

  int Width() const { return this->Columns * this->TileWidth + (this->Columns - 1) * Gap; }
  int Height() const { return this->Rows * this->TileHeight + (this->Rows - 1) * Gap; }
  int Slices() const { return static_cast<int>(this->SliceZ.size()); }
  double PixelMm() const { return this->Pixel; }
  /// RAS z (mm) of slice s.
  double SliceZMm(int s) const { return this->SliceZ[static_cast<std::size_t>(s)]; }

  /// The T1 in grey with `shown` (a map on the fMRI grid, 0 where nothing is shown) coloured
  /// over it; `fmriToT1` maps fMRI world to T1 world (RAS mm). Without a map, the T1 alone.
  MosaicImage Compose(const Volume* shown, const Eigen::Matrix4d& fmriToT1) const;

  /// The RAS point (T1 world, mm) pixel (x, y) shows; empty between and beyond the tiles.
  std::optional<Eigen::Vector3d> WorldAt(int x, int y) const;
  /// The pixel of the slice nearest to a RAS point; empty when no slice is within half a slice gap.
  std::optional<std::array<int, 2>> PixelAt(const Eigen::Vector3d& world) const;

private:
  static constexpr int Gap = 2; // black pixels between tiles
  Geometry T1Grid;
  int Columns = 1, Rows = 1, TileWidth = 0, TileHeight = 0;
  double Pixel = 1.0;             // mm
  double LeftX = 0.0, TopY = 0.0; // RAS of each tile's top-left pixel: the patient's right, anterior
  std::vector<double> SliceZ;
  std::vector<std::uint8_t> Grey; // the T1, Width() x Height(), computed once
};

/// Writes the image as PNG; throws std::runtime_error naming the path when it cannot.
void WritePng(const std::string& path, const MosaicImage& image);

} // namespace neuroglow
