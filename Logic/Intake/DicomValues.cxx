#include "DicomValues.h"

#include <gdcmDataSet.h>
#include <gdcmSequenceOfItems.h>

#include <cmath>
#include <sstream>

namespace neuroglow
{
namespace
{
gdcm::Tag GdcmTag(DicomTag tag)
{
  return gdcm::Tag(tag.group, tag.element);
}
} // namespace

std::string TrimPadding(std::string text)
{
  while (!text.empty() && (text.back() == ' ' || text.back() == '\0'))
  {
    text.pop_back();
  }
  const auto start = text.find_first_not_of(' ');
  return start == std::string::npos ? std::string() : text.substr(start);
}

std::vector<double> ParseDecimals(const std::string& text)
{
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, '\\'))
  {
    item = TrimPadding(item);
    if (item.empty())
    {
      continue;
    }
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (end == item.c_str() || !std::isfinite(v))
    {
      return {};
    }
    values.push_back(v);
  }
  return values;
}

const gdcm::DataElement* FindElement(const gdcm::DataSet& ds, DicomTag tag)
{
  const gdcm::Tag t = GdcmTag(tag);
  return ds.FindDataElement(t) ? &ds.GetDataElement(t) : nullptr;
}

bool IsSequence(const gdcm::DataElement& element)
{
  return !element.IsEmpty() && dynamic_cast<const gdcm::SequenceOfItems*>(&element.GetValue()) != nullptr;
}

std::string TextValue(const gdcm::DataSet& ds, DicomTag tag)
{
  const gdcm::DataElement* element = FindElement(ds, tag);
  if (!element)
  {
    return {};
  }
  const gdcm::ByteValue* bv = element->GetByteValue();
  return bv ? TrimPadding(std::string(bv->GetPointer(), bv->GetLength())) : std::string();
}

std::vector<double> NumberValues(const gdcm::DataSet& ds, DicomTag tag)
{
  return ParseDecimals(TextValue(ds, tag));
}

long IntegerValue(const gdcm::DataSet& ds, DicomTag tag)
{
  const auto v = NumberValues(ds, tag);
  return v.size() == 1 ? static_cast<long>(std::lround(v[0])) : -1;
}

long Unsigned16Value(const gdcm::DataSet& ds, DicomTag tag)
{
  const gdcm::DataElement* element = FindElement(ds, tag);
  const gdcm::ByteValue* bv = element ? element->GetByteValue() : nullptr;
  if (!bv || bv->GetLength() != 2)
  {
    return -1;
  }
  const auto* b = reinterpret_cast<const unsigned char*>(bv->GetPointer());
  return long(b[0]) | long(b[1]) << 8;
}

const gdcm::DataSet* FirstItemOf(const gdcm::DataSet& ds, DicomTag sequence)
{
  const gdcm::DataElement* element = FindElement(ds, sequence);
  if (!element)
  {
    return nullptr;
  }
  const auto sq = element->GetValueAsSQ();
  if (!sq || sq->GetNumberOfItems() < 1)
  {
    return nullptr;
  }
  return &sq->GetItem(1).GetNestedDataSet();
}

std::vector<double> FunctionalGroupNumbers(
  const gdcm::DataSet* frame, const gdcm::DataSet* shared, DicomTag sequence, DicomTag tag)
{
  for (const gdcm::DataSet* group : { frame, shared })
  {
    if (group)
    {
      if (const gdcm::DataSet* item = FirstItemOf(*group, sequence))
      {
        auto v = NumberValues(*item, tag);
        if (!v.empty())
        {
          return v;
        }
      }
    }
  }
  return {};
}

} // namespace neuroglow
