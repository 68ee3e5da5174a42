#pragma once
// The first look at a file's bytes, before GDCM sees any of them: is it DICOM Part 10, and
// does every element, item and sequence end inside the bytes? GDCM (as Debian builds it)
// aborts on some truncated or malformed files instead of failing, and a file still being
// written is truncated. Trusts nothing in the bytes; knows no GDCM.

#include <string>
#include <vector>

namespace neuroglow
{

/// Checks that a DICOM Part 10 byte string is structurally complete: the DICM marker, the
/// file meta information with a transfer syntax, and every element, item and sequence ending
/// inside the bytes. Throws InputError ("truncated", "malformed") naming `what`.
void CheckDicomStructure(const std::vector<char>& bytes, const std::string& what);

/// True when the file starts like DICOM Part 10 (the "DICM" magic after the 128-byte preamble).
bool LooksLikeDicom(const std::string& path);

} // namespace neuroglow
