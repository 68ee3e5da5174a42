#include "SiemensCsaHeader.h"

#include "InputError.h"

#include <algorithm>
#include <cstdint>
#include <cstring>

namespace neuroglow
{
namespace
{
constexpr std::size_t ElementHeaderBytes = 64 + 4 + 4 + 4 + 4 + 4; // name, VM, VR, SyngoDT, items, 77
constexpr std::size_t ItemHeaderBytes = 16;                        // four uint32, the 2nd the length
constexpr std::uint32_t MaxElements = 4096;                        // real headers hold about 100

class CsaCursor
{
public:
  CsaCursor(const unsigned char* bytes, std::size_t size, const std::string& what)
    : Bytes(bytes)
    , Size(size)
    , What(what)
  {
  }
  std::size_t Left() const { return this->Size - this->At; }
  void Need(std::size_t n) const
  {
    if (n > this->Left())
    {
      throw InputError(this->What + ": malformed Siemens CSA header (ends inside an element at byte " +
        std::to_string(this->At) + " of " + std::to_string(this->Size) + ")");
    }
  }
  std::uint32_t U32() // little endian, as Siemens writes it
  {
    this->Need(4);
    const unsigned char* p = this->Bytes + this->At;
    this->At += 4;
    return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
  }
  std::string Text(std::size_t n) // up to the first NUL
  {
    this->Need(n);
    const char* p = reinterpret_cast<const char*>(this->Bytes + this->At);
    this->At += n;
    return std::string(p, std::find(p, p + n, '\0'));
  }
  void Skip(std::size_t n)
  {
    this->Need(n);
    this->At += n;
  }
  bool StartsWith(const char* magic, std::size_t n) const
  {
    return this->Left() >= n && std::memcmp(this->Bytes + this->At, magic, n) == 0;
  }

private:
  const unsigned char* Bytes;
  std::size_t Size;
  std::size_t At = 0;
  const std::string& What;
};
} // namespace

CsaElements ReadSiemensCsaHeader(const unsigned char* bytes, std::size_t size, const std::string& what)
{
  CsaCursor in(bytes, size, what);
  if (in.StartsWith("SV10", 4))
  {
    in.Skip(8); // "SV10" and its "\4\3\2\1"
  }
  const std::uint32_t count = in.U32();
  if (in.U32() != 77)
  {
    throw InputError(what + ": not a Siemens CSA header (no 77 after its element count)");
  }
  if (count > MaxElements || count > in.Left() / ElementHeaderBytes)
  {
    throw InputError(what + ": malformed Siemens CSA header (" + std::to_string(count) + " elements claimed in " +
      std::to_string(size) + " bytes)");
  }
  CsaElements elements;
  for (std::uint32_t e = 0; e < count; ++e)
  {
    const std::string name = in.Text(64);
    in.Skip(4 + 4 + 4); // VM, VR, SyngoDT: the items' text says what we need
    const std::uint32_t items = in.U32();
    in.Skip(4); // 77 or 205
    if (items > in.Left() / ItemHeaderBytes)
    {
      throw InputError(
        what + ": malformed Siemens CSA header (element '" + name + "' claims " + std::to_string(items) + " items)");
    }
    std::vector<std::string>& values = elements[name];
    for (std::uint32_t i = 0; i < items; ++i)
    {
      in.Skip(4);
      const std::uint32_t length = in.U32();
      in.Skip(8);
      const std::size_t padded = (std::size_t(length) + 3) / 4 * 4;
      in.Need(padded);
      std::string value = in.Text(length);
      value.erase(0, value.find_first_not_of(' '));
      value.erase(value.find_last_not_of(' ') + 1);
      if (!value.empty())
      {
        values.push_back(std::move(value));
      }
      in.Skip(padded - length);
    }
  }
  return elements;
}

} // namespace neuroglow
