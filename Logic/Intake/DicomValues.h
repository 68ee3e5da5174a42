#pragma once
// Values of DICOM elements, read from GDCM's data set of a file that passed the structure
// walk (DicomStructure.h). Nothing in a value is trusted: an absent element, a value of the
// wrong size or text that is not numbers reads as empty (or -1), and the caller decides
// whether that refuses the file.

#include "DicomTags.h"

#include <string>
#include <vector>

namespace gdcm
{
class DataElement;
class DataSet;
} // namespace gdcm

namespace neuroglow
{

/// Text without DICOM's padding: trailing spaces and NULs, leading spaces.
std::string TrimPadding(std::string text);

/// Backslash-separated decimal strings (DS, IS); empty when not all of them are finite numbers.
std::vector<double> ParseDecimals(const std::string& text);

/// The element, or nullptr when the data set has none.
const gdcm::DataElement* FindElement(const gdcm::DataSet& ds, DicomTag tag);

/// True when GDCM read the element's value as a sequence of items.
bool IsSequence(const gdcm::DataElement& element);

/// The element's value as text without padding; empty when absent.
std::string TextValue(const gdcm::DataSet& ds, DicomTag tag);

/// The element's decimal strings (ParseDecimals); empty when absent.
std::vector<double> NumberValues(const gdcm::DataSet& ds, DicomTag tag);

/// The element's one integer string, rounded; -1 when absent or not one number.
long IntegerValue(const gdcm::DataSet& ds, DicomTag tag);

/// A binary US element (little endian, as the encapsulated syntaxes are), or -1.
long Unsigned16Value(const gdcm::DataSet& ds, DicomTag tag);

/// The data set of a sequence's first item, or nullptr.
const gdcm::DataSet* FirstItemOf(const gdcm::DataSet& ds, DicomTag sequence);

/// A value looked up in a functional group (`sequence` inside a functional groups item): the
/// frame's own item first, then the shared one; either may be nullptr. Empty when neither has it.
std::vector<double> FunctionalGroupNumbers(
  const gdcm::DataSet* frame, const gdcm::DataSet* shared, DicomTag sequence, DicomTag tag);

} // namespace neuroglow
