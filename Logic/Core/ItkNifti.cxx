// The one translation unit that instantiates ITK's image I/O templates (see ItkNifti.h).
#include "ItkNifti.h"

#include "InputError.h"

#include <itkImageFileReader.h>
#include <itkImageFileWriter.h>
#include <itkNiftiImageIO.h>
#include <itkVectorImage.h>

#include <algorithm>
#include <fstream>
#include <type_traits>
#include <sstream>

namespace neuroglow::itkbridge
{
namespace
{
using Image4 = itk::VectorImage<float, 4>;

// ITK's exception text spans several lines with source locations; keep the one line that
// says what is wrong.
std::string Reason(const itk::ExceptionObject& e)
{
  std::istringstream in(e.GetDescription());
  std::string line;
  while (std::getline(in, line))
  {
    const auto start = line.find_first_not_of(" \t");
    if (start != std::string::npos)
    {
      return line.substr(start);
    }
  }
  return "unreadable";
}
} // namespace

RawImage ReadNifti(const std::string& path)
{
  if (!std::ifstream(path, std::ios::binary))
  {
    throw InputError(path + ": no such file or not readable");
  }
  auto io = itk::NiftiImageIO::New();
  if (!io->CanReadFile(path.c_str()))
  {
    throw InputError(path + ": not a NIfTI-1 file (.nii or .nii.gz)");
  }
  RawImage raw;
  Image4::Pointer image;
  try
  {
    io->SetFileName(path);
    io->ReadImageInformation();
    if (io->GetNumberOfDimensions() > 4)
    {
      throw InputError(path + ": " + std::to_string(io->GetNumberOfDimensions()) +
        "-dimensional NIfTI is not supported (3D or 4D only)");
    }
    auto reader = itk::ImageFileReader<Image4>::New();
    reader->SetImageIO(io);
    reader->SetFileName(path);
    reader->Update();
    image = reader->GetOutput();
  }
  catch (const itk::ExceptionObject& e)
  {
    throw InputError(path + ": cannot read NIfTI (" + Reason(e) + ")");
  }
  const auto size = image->GetLargestPossibleRegion().GetSize();
  for (unsigned a = 0; a < 4; ++a)
  {
    raw.size[a] = static_cast<int>(size[a]);
    raw.spacing[a] = image->GetSpacing()[a];
  }
  if (raw.size[3] <= 1)
  {
    raw.spacing[3] = 0.0;
  }
  for (unsigned a = 0; a < 3; ++a)
  {
    raw.originLps[a] = image->GetOrigin()[a];
    for (unsigned b = 0; b < 3; ++b)
    {
      raw.directionLps[3 * a + b] = image->GetDirection()(a, b);
    }
  }
  raw.components = static_cast<int>(image->GetNumberOfComponentsPerPixel());
  const std::size_t count = static_cast<std::size_t>(raw.components) * size[0] * size[1] * size[2] * size[3];
  raw.voxels.assign(image->GetBufferPointer(), image->GetBufferPointer() + count);
  return raw;
}

namespace
{
// Writes scalar or vector, 3D or 4D: a 3D volume must not become a 4D file with one volume,
// and a scalar must not become a one-component vector, or other tools misread it.
template <typename ImageType>
void WriteAs(const std::string& path, const RawImage& raw)
{
  constexpr unsigned Dimension = ImageType::ImageDimension;
  auto image = ImageType::New();
  typename ImageType::RegionType region;
  typename ImageType::SizeType size;
  typename ImageType::SpacingType spacing;
  typename ImageType::PointType origin;
  typename ImageType::DirectionType direction;
  direction.SetIdentity();
  for (unsigned a = 0; a < Dimension; ++a)
  {
    size[a] = static_cast<itk::SizeValueType>(raw.size[a]);
    spacing[a] = raw.spacing[a] > 0.0 ? raw.spacing[a] : 1.0;
    origin[a] = a < 3 ? raw.originLps[a] : 0.0;
  }
  for (unsigned a = 0; a < 3; ++a)
  {
    for (unsigned b = 0; b < 3; ++b)
    {
      direction(a, b) = raw.directionLps[3 * a + b];
    }
  }
  region.SetSize(size);
  image->SetRegions(region);
  if constexpr (std::is_same_v<ImageType, itk::VectorImage<float, Dimension>>)
  {
    image->SetNumberOfComponentsPerPixel(static_cast<unsigned>(raw.components));
  }
  image->SetSpacing(spacing);
  image->SetOrigin(origin);
  image->SetDirection(direction);
  image->Allocate();
  using Pixel = typename ImageType::InternalPixelType;
  std::transform(
    raw.voxels.begin(), raw.voxels.end(), image->GetBufferPointer(), [](float v) { return static_cast<Pixel>(v); });
  try
  {
    auto writer = itk::ImageFileWriter<ImageType>::New();
    writer->SetImageIO(itk::NiftiImageIO::New());
    writer->SetFileName(path);
    writer->SetInput(image);
    writer->Update();
  }
  catch (const itk::ExceptionObject& e)
  {
    throw InputError(path + ": cannot write NIfTI (" + Reason(e) + ")");
  }
}
} // namespace

void WriteNifti(const std::string& path, const RawImage& raw)
{
  const bool series = raw.size[3] > 1;
  if (raw.components == 1 && !series && raw.storedType != "float32")
  {
    if (raw.storedType == "uint8")
    {
      WriteAs<itk::Image<unsigned char, 3>>(path, raw);
    }
    else if (raw.storedType == "int16")
    {
      WriteAs<itk::Image<short, 3>>(path, raw);
    }
    else if (raw.storedType == "uint16")
    {
      WriteAs<itk::Image<unsigned short, 3>>(path, raw);
    }
    else
    {
      throw InputError(path + ": cannot write voxels as '" + raw.storedType + "'");
    }
  }
  else if (raw.components == 1)
  {
    series ? WriteAs<itk::Image<float, 4>>(path, raw) : WriteAs<itk::Image<float, 3>>(path, raw);
  }
  else
  {
    series ? WriteAs<itk::VectorImage<float, 4>>(path, raw) : WriteAs<itk::VectorImage<float, 3>>(path, raw);
  }
}

} // namespace neuroglow::itkbridge
