#include "DicomWorkerWire.h"

#include <array>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <type_traits>

namespace neuroglow
{
namespace
{
// Appends values as their bytes, texts as their length and bytes.
class WireWriter
{
public:
  template <typename T>
  void Put(const T& value)
  {
    static_assert(std::is_trivially_copyable_v<T>);
    const char* p = reinterpret_cast<const char*>(&value);
    this->Bytes.insert(this->Bytes.end(), p, p + sizeof(T));
  }
  void PutText(const std::string& text)
  {
    this->Put<std::uint64_t>(text.size());
    this->Bytes.insert(this->Bytes.end(), text.begin(), text.end());
  }
  void PutRaw(const void* data, std::size_t size)
  {
    const char* p = static_cast<const char*>(data);
    this->Bytes.insert(this->Bytes.end(), p, p + size);
  }
  std::vector<char> Bytes;
};

// Reads what WireWriter wrote; a short or inconsistent reply is a fault of ours (logic_error).
class WireReader
{
public:
  explicit WireReader(const std::vector<char>& bytes)
    : Bytes(bytes)
  {
  }
  template <typename T>
  T Get()
  {
    T value;
    std::memcpy(&value, this->Take(sizeof(T)), sizeof(T));
    return value;
  }
  std::string GetText()
  {
    const auto size = this->Get<std::uint64_t>();
    const char* p = this->Take(size);
    return std::string(p, p + size);
  }
  const char* Take(std::uint64_t size)
  {
    if (size > this->Bytes.size() - this->At)
    {
      throw std::logic_error("the DICOM decoder process sent back a short reply");
    }
    const char* p = this->Bytes.data() + this->At;
    this->At += size;
    return p;
  }
  bool AtEnd() const { return this->At == this->Bytes.size(); }

private:
  const std::vector<char>& Bytes;
  std::size_t At = 0;
};
} // namespace

std::vector<char> DecodeRequestToWire(const std::vector<char>& bytes, const std::string& path)
{
  WireWriter w;
  w.Bytes.reserve(sizeof(std::uint64_t) + path.size() + bytes.size());
  w.PutText(path);
  w.PutRaw(bytes.data(), bytes.size());
  return std::move(w.Bytes);
}

DicomDecodeRequest DecodeRequestFromWire(const std::vector<char>& request)
{
  WireReader r(request);
  DicomDecodeRequest decode;
  decode.path = r.GetText();
  const std::size_t pathBytes = sizeof(std::uint64_t) + decode.path.size();
  decode.bytes = request.data() + pathBytes;
  decode.size = request.size() - pathBytes;
  return decode;
}

std::vector<char> DicomImageToWire(const DicomImage& image)
{
  WireWriter w;
  std::size_t voxels = 0;
  for (const Volume& v : image.volumes)
  {
    voxels += v.Data().size();
  }
  w.Bytes.reserve(voxels * sizeof(float) + image.volumes.size() * 128 + 256); // one allocation
  w.Put(static_cast<std::int32_t>(image.layout));
  w.PutText(image.seriesUid);
  w.PutText(image.seriesDescription);
  for (const long n :
    { image.acquisitionNumber, image.instanceNumber, image.temporalPosition, image.imagesInAcquisition })
  {
    w.Put<std::int64_t>(n);
  }
  w.Put(image.trSeconds);
  w.PutText(image.storedType);
  w.Put<std::uint64_t>(image.volumes.size());
  for (const Volume& v : image.volumes)
  {
    const Geometry& g = v.GetGeometry();
    w.Put(g.dims);
    w.Put(g.spacing);
    w.Put(g.origin);
    w.PutRaw(g.direction.data(), 9 * sizeof(double));
    w.Put<std::int32_t>(v.GetComponents());
    w.Put<std::uint64_t>(v.Data().size());
    w.PutRaw(v.Data().data(), v.Data().size() * sizeof(float));
  }
  w.Put<std::uint64_t>(image.temporalIndices.size());
  for (const long t : image.temporalIndices)
  {
    w.Put<std::int64_t>(t);
  }
  return std::move(w.Bytes);
}

DicomImage DicomImageFromWire(const std::vector<char>& bytes)
{
  WireReader r(bytes);
  DicomImage image;
  image.layout = static_cast<DicomImage::Layout>(r.Get<std::int32_t>());
  image.seriesUid = r.GetText();
  image.seriesDescription = r.GetText();
  for (long* n :
    { &image.acquisitionNumber, &image.instanceNumber, &image.temporalPosition, &image.imagesInAcquisition })
  {
    *n = static_cast<long>(r.Get<std::int64_t>());
  }
  image.trSeconds = r.Get<double>();
  image.storedType = r.GetText();
  const auto volumes = r.Get<std::uint64_t>();
  for (std::uint64_t n = 0; n < volumes; ++n)
  {
    Geometry g;
    g.dims = r.Get<std::array<int, 3>>();
    g.spacing = r.Get<std::array<double, 3>>();
    g.origin = r.Get<std::array<double, 3>>();
    std::memcpy(g.direction.data(), r.Take(9 * sizeof(double)), 9 * sizeof(double));
    const auto components = r.Get<std::int32_t>();
    const auto count = r.Get<std::uint64_t>();
    Volume v(g, components);
    if (count != v.Data().size())
    {
      throw std::logic_error("the DICOM decoder process sent back a volume that does not fill its grid");
    }
    std::memcpy(v.Data().data(), r.Take(count * sizeof(float)), count * sizeof(float));
    image.volumes.push_back(std::move(v));
  }
  const auto indices = r.Get<std::uint64_t>();
  for (std::uint64_t n = 0; n < indices; ++n)
  {
    image.temporalIndices.push_back(static_cast<long>(r.Get<std::int64_t>()));
  }
  if (!r.AtEnd())
  {
    throw std::logic_error("the DICOM decoder process sent back more than an image");
  }
  return image;
}

} // namespace neuroglow
