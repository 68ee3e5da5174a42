#include "IntakeFixtures.h"

#include "DicomFile.h"
#include "TestData.h"

#include <gtest/gtest.h>

#include <gdcmFileMetaInformation.h>
#include <gdcmReader.h>
#include <gdcmSequenceOfItems.h>
#include <gdcmWriter.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <stdexcept>

namespace neuroglow::testing
{

void ExpectSameDicomImage(const DicomImage& got, const DicomImage& expected)
{
  EXPECT_EQ(got.layout, expected.layout);
  EXPECT_EQ(got.seriesUid, expected.seriesUid);
  EXPECT_EQ(got.seriesDescription, expected.seriesDescription);
  EXPECT_EQ(got.acquisitionNumber, expected.acquisitionNumber);
  EXPECT_EQ(got.instanceNumber, expected.instanceNumber);
  EXPECT_EQ(got.temporalPosition, expected.temporalPosition);
  EXPECT_EQ(got.imagesInAcquisition, expected.imagesInAcquisition);
  EXPECT_EQ(got.trSeconds, expected.trSeconds);
  EXPECT_EQ(got.storedType, expected.storedType);
  EXPECT_EQ(got.temporalIndices, expected.temporalIndices);
  ASSERT_EQ(got.volumes.size(), expected.volumes.size());
  for (std::size_t n = 0; n < expected.volumes.size(); ++n)
  {
    const Geometry& a = got.volumes[n].GetGeometry();
    const Geometry& b = expected.volumes[n].GetGeometry();
    EXPECT_EQ(a.dims, b.dims);
    EXPECT_EQ(a.spacing, b.spacing);
    EXPECT_EQ(a.origin, b.origin);
    EXPECT_EQ(a.direction, b.direction);
    EXPECT_EQ(got.volumes[n].GetComponents(), expected.volumes[n].GetComponents());
    EXPECT_EQ(got.volumes[n].Data(), expected.volumes[n].Data());
  }
}

std::string MosaicTemplate()
{
  return DataFile("axasc35.dcm");
}

namespace
{
void SetText(gdcm::DataSet& ds, const gdcm::Tag& tag, const gdcm::VR& vr, std::string value)
{
  if (value.size() % 2)
  {
    value += vr == gdcm::VR::UI ? '\0' : ' ';
  }
  gdcm::DataElement de(tag);
  de.SetVR(vr);
  de.SetByteValue(value.data(), static_cast<std::uint32_t>(value.size()));
  ds.Replace(de);
}
} // namespace

namespace
{
// The template mosaic as acquisition (and instance) `acquisition` in series `seriesUid` (empty:
// the template's), its pixels (uint16, row by row) changed by `change` before it is written.
void WriteTemplate(const std::string& path, long acquisition, const std::string& seriesUid,
  const std::function<void(std::vector<std::uint16_t>&)>& change)
{
  gdcm::Reader reader;
  reader.SetFileName(MosaicTemplate().c_str());
  if (!reader.Read())
  {
    throw std::runtime_error("cannot read " + MosaicTemplate());
  }
  gdcm::File& file = reader.GetFile();
  gdcm::DataSet& ds = file.GetDataSet();
  SetText(ds, gdcm::Tag(0x0020, 0x0012), gdcm::VR::IS, std::to_string(acquisition));
  SetText(ds, gdcm::Tag(0x0020, 0x0013), gdcm::VR::IS, std::to_string(acquisition));
  if (!seriesUid.empty())
  {
    SetText(ds, gdcm::Tag(0x0020, 0x000e), gdcm::VR::UI, seriesUid);
  }
  if (change)
  {
    gdcm::DataElement pixels = ds.GetDataElement(gdcm::Tag(0x7fe0, 0x0010));
    const gdcm::ByteValue* bv = pixels.GetByteValue();
    std::vector<std::uint16_t> values(bv->GetLength() / 2);
    std::memcpy(values.data(), bv->GetPointer(), values.size() * 2);
    change(values);
    pixels.SetByteValue(reinterpret_cast<const char*>(values.data()), static_cast<std::uint32_t>(values.size() * 2));
    ds.Replace(pixels);
  }
  gdcm::Writer writer;
  writer.SetFile(file);
  writer.SetFileName(path.c_str());
  if (!writer.Write())
  {
    throw std::runtime_error("cannot write " + path);
  }
}
} // namespace

void WriteMosaic(const std::string& path, long acquisition, int offset, const std::string& seriesUid)
{
  WriteTemplate(
    path, acquisition, seriesUid,
    offset == 0 ? std::function<void(std::vector<std::uint16_t>&)>() : [offset](std::vector<std::uint16_t>& values) {
      for (auto& v : values)
      {
        v = static_cast<std::uint16_t>(v + offset);
      }
    });
}

MosaicWriter::MosaicWriter(const std::string& scratchFolder)
{
  // Two mosaics whose pixels hold their column and their row: decoded, each voxel says which
  // mosaic pixel it came from, whatever the decoder's tiling and flips.
  std::size_t columns = 0;
  std::vector<Volume> codes;
  for (int axis = 0; axis < 2; ++axis)
  {
    const std::string path = scratchFolder + "/code" + std::to_string(axis) + ".dcm";
    WriteTemplate(path, 1, "", [&](std::vector<std::uint16_t>& values) {
      columns = static_cast<std::size_t>(std::lround(std::sqrt(static_cast<double>(values.size())))); // square mosaic
      for (std::size_t p = 0; p < values.size(); ++p)
      {
        values[p] = static_cast<std::uint16_t>(axis == 0 ? p % columns : p / columns);
      }
    });
    DicomImage image = ReadDicomInThisProcess(path);
    codes.push_back(std::move(image.volumes.front()));
  }
  this->Grid = codes[0].GetGeometry();
  this->PixelOfVoxel.resize(codes[0].Data().size());
  for (std::size_t v = 0; v < this->PixelOfVoxel.size(); ++v)
  {
    this->PixelOfVoxel[v] =
      static_cast<std::size_t>(codes[1].Data()[v]) * columns + static_cast<std::size_t>(codes[0].Data()[v]);
  }
}

void MosaicWriter::Write(const std::string& path, long acquisition, const Volume& volume) const
{
  if (volume.GetGeometry().dims != this->Grid.dims)
  {
    throw std::runtime_error("MosaicWriter: the volume is not on the mosaic's grid");
  }
  WriteTemplate(path, acquisition, "", [&](std::vector<std::uint16_t>& values) {
    std::fill(values.begin(), values.end(), 0);
    for (std::size_t v = 0; v < this->PixelOfVoxel.size(); ++v)
    {
      values[this->PixelOfVoxel[v]] = static_cast<std::uint16_t>(std::clamp(std::lround(volume.Data()[v]), 0L, 65535L));
    }
  });
}

void RewriteDicom(const std::string& from, const std::string& to, const std::vector<DicomText>& values)
{
  gdcm::Reader reader;
  reader.SetFileName(from.c_str());
  if (!reader.Read())
  {
    throw std::runtime_error("cannot read " + from);
  }
  for (const DicomText& v : values)
  {
    SetText(
      reader.GetFile().GetDataSet(), gdcm::Tag(v.tag.group, v.tag.element), gdcm::VR::GetVRType(v.vr.c_str()), v.value);
  }
  gdcm::Writer writer;
  writer.SetFile(reader.GetFile());
  writer.SetFileName(to.c_str());
  if (!writer.Write())
  {
    throw std::runtime_error("cannot write " + to);
  }
}

void WriteDicomDirectory(const std::string& path, const std::vector<std::string>& fileIds)
{
  auto sq = gdcm::SequenceOfItems::New();
  sq->SetLengthToUndefined();
  auto addRecord = [&](const std::string& type, const std::string& fileId) {
    gdcm::Item item;
    item.SetVLToUndefined();
    SetText(item.GetNestedDataSet(), gdcm::Tag(Tags::DirectoryRecordType.group, Tags::DirectoryRecordType.element),
      gdcm::VR::CS, type);
    if (!fileId.empty())
    {
      SetText(item.GetNestedDataSet(), gdcm::Tag(Tags::ReferencedFileID.group, Tags::ReferencedFileID.element),
        gdcm::VR::CS, fileId);
    }
    sq->AddItem(item);
  };
  for (const char* level : { "PATIENT", "STUDY", "SERIES" })
  {
    addRecord(level, "");
  }
  for (const std::string& id : fileIds)
  {
    addRecord("IMAGE", id);
  }
  gdcm::Writer writer;
  gdcm::File& file = writer.GetFile();
  gdcm::DataElement records(gdcm::Tag(Tags::DirectoryRecordSequence.group, Tags::DirectoryRecordSequence.element));
  records.SetVR(gdcm::VR::SQ);
  records.SetValue(*sq);
  records.SetVLToUndefined();
  file.GetDataSet().Insert(records);
  gdcm::FileMetaInformation& meta = file.GetHeader();
  meta.SetDataSetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
  SetText(meta, gdcm::Tag(0x0002, 0x0002), gdcm::VR::UI, "1.2.840.10008.1.3.10"); // Media Storage Directory
  SetText(meta, gdcm::Tag(0x0002, 0x0003), gdcm::VR::UI, "1.2.826.0.1.3680043.2.1125.1.99");
  writer.SetFileName(path.c_str());
  if (!writer.Write())
  {
    throw std::runtime_error("cannot write " + path);
  }
}

std::vector<char> FileBytes(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), {});
}

void WriteBytes(const std::string& path, const char* data, std::size_t size, bool append)
{
  std::ofstream out(path, std::ios::binary | (append ? std::ios::app : std::ios::trunc));
  out.write(data, static_cast<std::streamsize>(size));
}

Volume PatternVolume(int nx, int ny, int nz, float base)
{
  Geometry g;
  g.dims = { nx, ny, nz };
  g.spacing = { 3.0, 3.0, 4.0 };
  g.origin = { -90.0, -100.0, -20.0 };
  Volume v(g);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        v.At(i, j, k) = base + static_cast<float>((i * 7 + j * 13 + k * 29) % 200);
  return v;
}

void Gunzip(const std::string& from, const std::string& to)
{
  gzFile in = gzopen(from.c_str(), "rb");
  if (!in)
  {
    throw std::runtime_error("cannot open " + from);
  }
  std::ofstream out(to, std::ios::binary);
  char buffer[65536];
  int n = 0;
  while ((n = gzread(in, buffer, sizeof(buffer))) > 0)
  {
    out.write(buffer, n);
  }
  gzclose(in);
}

void CollectingSink::Deliver(AcquiredVolume volume)
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  this->Delivered.push_back(std::move(volume));
  this->Changed.notify_all();
}

void CollectingSink::Report(LogLevel level, const std::string& message)
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  this->Lines.push_back(std::string(LogLevelName(level)) + ": " + message);
  this->Changed.notify_all();
}

bool CollectingSink::WaitFor(std::size_t count, double seconds)
{
  std::unique_lock<std::mutex> lock(this->Mutex);
  return this->Changed.wait_for(
    lock, std::chrono::duration<double>(seconds), [&] { return this->Delivered.size() >= count; });
}

bool CollectingSink::WaitForMessage(const std::string& text, double seconds)
{
  std::unique_lock<std::mutex> lock(this->Mutex);
  return this->Changed.wait_for(lock, std::chrono::duration<double>(seconds), [&] {
    for (const auto& l : this->Lines)
    {
      if (l.find(text) != std::string::npos)
      {
        return true;
      }
    }
    return false;
  });
}

std::vector<AcquiredVolume> CollectingSink::Volumes()
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  return this->Delivered;
}

std::vector<std::string> CollectingSink::Messages()
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  return this->Lines;
}

std::size_t CollectingSink::CountMessages(const std::string& text)
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  std::size_t n = 0;
  for (const auto& l : this->Lines)
  {
    n += l.find(text) != std::string::npos ? 1 : 0;
  }
  return n;
}

} // namespace neuroglow::testing
