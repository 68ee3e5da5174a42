#include "DicomStructure.h"

#include "DicomTags.h"
#include "DicomValues.h"
#include "InputError.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>

namespace neuroglow
{
namespace
{
// Transfer syntax UIDs (PS3.6 Annex A) that change how the data set after the meta
// information is encoded; every other one is explicit VR little endian.
const std::string ImplicitVrLittleEndian = "1.2.840.10008.1.2";
const std::string ExplicitVrBigEndian = "1.2.840.10008.1.2.2";
const std::string DeflatedExplicitVrLittleEndian = "1.2.840.10008.1.2.1.99";

constexpr std::uint32_t UndefinedLength = 0xFFFFFFFF;

// GDCM reads an element without a valid VR as implicit (a 32-bit length), so its length
// would not be the one checked here: such a file is refused (found by fuzzing: GDCM then
// allocated a 2 GB value).
bool IsKnownVr(const std::string& vr)
{
  static const std::string vrs = "AE AS AT CS DA DS DT FL FD IS LO LT OB OD OF OL OV OW PN SH SL SQ SS ST SV TM "
                                 "UC UI UL UN UR US UT UV";
  return !(vr[0] < 'A' || vr[0] > 'Z' || vr[1] < 'A' || vr[1] > 'Z' || vrs.find(vr) == std::string::npos);
}

// The VRs whose explicit header has 2 reserved bytes and a 32-bit length (PS3.5 7.1.2).
bool HasLongLength(const std::string& vr)
{
  static const char* longForms[] = { "OB", "OD", "OF", "OL", "OV", "OW", "SQ", "UC", "UN", "UR", "UT", "SV", "UV" };
  return std::any_of(std::begin(longForms), std::end(longForms), [&](const char* v) { return vr == v; });
}

// What an element's header says about its value.
struct ElementHeader
{
  std::uint32_t length = 0;
  bool sequence = false;        // the value is items: SQ, or undefined-length UN/OB/OW (implicit: undefined)
  bool itemsExplicitVr = false; // the contents of an undefined-length UN are implicit VR little endian
};

// Walks the element structure of a DICOM Part 10 byte string and checks that every element,
// item and sequence ends inside it. Nothing reaches GDCM before this has passed.
class StructureWalk
{
public:
  StructureWalk(const std::vector<char>& bytes, const std::string& what)
    : Bytes(reinterpret_cast<const unsigned char*>(bytes.data()))
    , Size(bytes.size())
    , End(bytes.size())
    , What(what)
  {
  }

  void Run()
  {
    if (this->Size < 132 || std::memcmp(this->Bytes + 128, "DICM", 4) != 0)
    {
      throw InputError(this->What + ": not a DICOM file (no DICM marker)");
    }
    std::size_t at = 132;
    // File meta information: always explicit VR little endian.
    std::string syntax;
    while (at + 4 <= this->Size && this->U16(at, false) == Tags::FileMetaInformationGroup)
    {
      const std::size_t start = at;
      const std::size_t length = this->Element(at, true, false, 0);
      if (this->IsTagAt(start, false, Tags::TransferSyntaxUID))
      {
        syntax = TrimPadding(std::string(reinterpret_cast<const char*>(this->Bytes) + at - length, length));
      }
    }
    if (syntax.empty())
    {
      throw InputError(this->What + ": no transfer syntax in the file meta information");
    }
    if (syntax == DeflatedExplicitVrLittleEndian)
    {
      throw InputError(this->What + ": deflated transfer syntax is not accepted");
    }
    const bool explicitVr = syntax != ImplicitVrLittleEndian;
    const bool big = syntax == ExplicitVrBigEndian;
    this->Walk(at, explicitVr, big, false, 0);
  }

private:
  [[noreturn]] void Truncated(std::size_t at) const
  {
    throw InputError(this->What + ": truncated (an element at byte " + std::to_string(at) + " runs past the end of " +
      (this->End < this->Size ? "its sequence" : "the " + std::to_string(this->Size) + "-byte file") + ")");
  }
  std::uint16_t U16(std::size_t at, bool big) const
  {
    if (at + 2 > this->End)
    {
      this->Truncated(at);
    }
    return big ? std::uint16_t(this->Bytes[at] << 8 | this->Bytes[at + 1])
               : std::uint16_t(this->Bytes[at] | this->Bytes[at + 1] << 8);
  }
  std::uint32_t U32(std::size_t at, bool big) const
  {
    const std::uint16_t a = this->U16(at, big), b = this->U16(at + 2, big);
    return big ? (std::uint32_t(a) << 16 | b) : (std::uint32_t(b) << 16 | a);
  }
  std::size_t Left(std::size_t at) const { return this->End - std::min(at, this->End); }
  // The element number is read only when the group matches (a file may end between them).
  bool IsTagAt(std::size_t at, bool big, DicomTag tag) const
  {
    return this->U16(at, big) == tag.group && this->U16(at + 2, big) == tag.element;
  }

  // Walks elements to the end of what is walked (End), or to the item delimiter when `inItem`.
  void Walk(std::size_t& at, bool explicitVr, bool big, bool inItem, int depth)
  {
    while (at < this->End)
    {
      if (inItem && this->IsTagAt(at, big, Tags::ItemDelimitationItem))
      {
        at += 8;
        return;
      }
      this->Element(at, explicitVr, big, depth);
    }
    if (inItem)
    {
      this->Truncated(at); // the item never ended
    }
  }

  // Skips one element, descending into sequences (GDCM parses their items' data sets, so
  // their elements must be checked too: an element inside a defined-length sequence claiming
  // 2 GB was found by fuzzing); returns its value length.
  std::size_t Element(std::size_t& at, bool explicitVr, bool big, int depth)
  {
    const std::size_t start = at;
    const std::uint16_t group = this->U16(at, big);
    const bool pixelData = this->IsTagAt(start, big, Tags::PixelData);
    if (group == Tags::Item.group)
    {
      throw InputError(this->What + ": malformed (an item tag outside a sequence at byte " + std::to_string(at) + ")");
    }
    const ElementHeader header = explicitVr ? this->ExplicitHeader(at, big, pixelData) : this->ImplicitHeader(at, big);
    return this->Value(at, start, header, big, depth, pixelData);
  }

  // Reads an explicit-VR element header at `at` and moves `at` to its value.
  ElementHeader ExplicitHeader(std::size_t& at, bool big, bool pixelData)
  {
    const std::size_t start = at;
    if (at + 6 > this->End)
    {
      this->Truncated(at);
    }
    const std::string vr(reinterpret_cast<const char*>(this->Bytes) + at + 4, 2);
    if (!IsKnownVr(vr))
    {
      throw InputError(this->What + ": malformed (the element at byte " + std::to_string(start) +
        " has no valid VR in an explicit-VR file)");
    }
    ElementHeader header;
    if (HasLongLength(vr))
    {
      header.length = this->U32(at + 8, big);
      at += 12;
    }
    else
    {
      header.length = this->U16(at + 6, big);
      at += 8;
    }
    // What GDCM asserts on (aborting the process; found by fuzzing): Pixel Data as a
    // sequence, and an undefined length on OB/OW anywhere but Pixel Data (encapsulated).
    if ((pixelData && vr == "SQ") || (header.length == UndefinedLength && !pixelData && (vr == "OB" || vr == "OW")))
    {
      throw InputError(this->What + ": malformed (the element at byte " + std::to_string(start) + " is " +
        (pixelData ? "Pixel Data as a sequence" : "OB/OW of undefined length that is not Pixel Data") + ")");
    }
    header.sequence = vr == "SQ" || (header.length == UndefinedLength && (vr == "UN" || vr == "OB" || vr == "OW"));
    header.itemsExplicitVr = vr != "UN";
    return header;
  }

  // Reads an implicit-VR element header at `at` (tag, 32-bit length) and moves `at` to its value.
  ElementHeader ImplicitHeader(std::size_t& at, bool big)
  {
    ElementHeader header;
    header.length = this->U32(at + 4, big);
    at += 8;
    header.sequence = header.length == UndefinedLength;
    header.itemsExplicitVr = false;
    return header;
  }

  // Skips the value of the element that starts at `start`, its header read up to `at`.
  std::size_t Value(
    std::size_t& at, std::size_t start, const ElementHeader& header, bool big, int depth, bool pixelData)
  {
    if (header.length != UndefinedLength)
    {
      if (header.length > this->Left(at))
      {
        this->Truncated(start);
      }
      if (header.sequence) // a defined-length SQ (explicit VR): its items are data sets
      {
        this->Items(at, at + header.length, header.itemsExplicitVr, big, depth, true);
      }
      else
      {
        at += header.length;
      }
      return header.length;
    }
    if (!header.sequence)
    {
      throw InputError(
        this->What + ": malformed (undefined length on a non-sequence at byte " + std::to_string(start) + ")");
    }
    // Encapsulated Pixel Data has the shape of a sequence, but its items are fragments of
    // compressed bytes, not data sets.
    this->Items(at, NoEnd, header.itemsExplicitVr, big, depth, !pixelData);
    return 0;
  }

  // The items of a sequence: to `end` (a defined length) or to the sequence delimiter (NoEnd).
  void Items(std::size_t& at, std::size_t end, bool explicitVr, bool big, int depth, bool dataSets)
  {
    if (depth > 16)
    {
      throw InputError(this->What + ": sequences nested more than 16 deep");
    }
    const std::size_t outer = this->End;
    if (end != NoEnd)
    {
      this->End = end;
    }
    while (end == NoEnd || at < end)
    {
      const DicomTag tag{ this->U16(at, big), this->U16(at + 2, big) };
      const std::uint32_t itemLength = this->U32(at + 4, big);
      if (tag.group != Tags::Item.group)
      {
        throw InputError(this->What + ": malformed sequence at byte " + std::to_string(at));
      }
      at += 8;
      if (tag == Tags::SequenceDelimitationItem)
      {
        if (end == NoEnd)
        {
          break;
        }
        continue; // a delimiter in a defined-length sequence: tolerated, as GDCM does
      }
      if (tag != Tags::Item)
      {
        throw InputError(this->What + ": malformed sequence item at byte " + std::to_string(at - 8));
      }
      if (itemLength == UndefinedLength)
      {
        if (!dataSets)
        {
          throw InputError(this->What + ": malformed (a pixel data fragment of undefined length at byte " +
            std::to_string(at - 8) + ")");
        }
        this->Walk(at, explicitVr, big, true, depth + 1);
        continue;
      }
      if (itemLength > this->Left(at))
      {
        this->Truncated(at - 8);
      }
      if (dataSets)
      {
        const std::size_t sequenceEnd = this->End;
        this->End = at + itemLength;
        this->Walk(at, explicitVr, big, false, depth + 1);
        this->End = sequenceEnd;
      }
      else
      {
        at += itemLength;
      }
    }
    this->End = outer;
  }

  static constexpr std::size_t NoEnd = ~std::size_t(0);
  const unsigned char* Bytes;
  std::size_t Size;
  std::size_t End; // of what is walked: the file, or the defined-length sequence or item inside it
  std::string What;
};
} // namespace

void CheckDicomStructure(const std::vector<char>& bytes, const std::string& what)
{
  StructureWalk(bytes, what).Run();
}

bool LooksLikeDicom(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  char magic[4] = {};
  return in.seekg(128) && in.read(magic, 4) && std::memcmp(magic, "DICM", 4) == 0;
}

} // namespace neuroglow
