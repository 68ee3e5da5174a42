#include "IntakeFixtures.h"

#include "TestData.h"

#include <gdcmReader.h>
#include <gdcmWriter.h>
#include <zlib.h>

#include <cstring>
#include <fstream>
#include <stdexcept>

namespace neuroglow::testing
{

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

void WriteMosaic(const std::string& path, long acquisition, int offset, const std::string& seriesUid)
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
  if (offset != 0)
  {
    gdcm::DataElement pixels = ds.GetDataElement(gdcm::Tag(0x7fe0, 0x0010));
    const gdcm::ByteValue* bv = pixels.GetByteValue();
    std::vector<std::uint16_t> values(bv->GetLength() / 2);
    std::memcpy(values.data(), bv->GetPointer(), values.size() * 2);
    for (auto& v : values)
    {
      v = static_cast<std::uint16_t>(v + offset);
    }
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
  return this->Changed.wait_for(lock, std::chrono::duration<double>(seconds),
    [&] { return this->Delivered.size() >= count; });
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
