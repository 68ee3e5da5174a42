#pragma once
// A DICOMDIR (PS3.3 F.5, the index of a CD or a PACS export): the image files it lists. The
// records are read from GDCM's data set after the structure walk (DicomStructure.h); the
// patient / study / series hierarchy is not needed, because the files' own headers say which
// series each belongs to.

#include <string>
#include <vector>

namespace neuroglow
{

/// True when the file is named DICOMDIR (in any case), as PS3.10 names the index.
bool IsDicomDirectoryName(const std::string& path);

/// The files of the IMAGE records of `dicomdir`, as paths (its Referenced File IDs below the
/// DICOMDIR's folder), in record order. Throws InputError with one line: not a DICOMDIR, no
/// image records, referenced files missing (how many, the first named).
std::vector<std::string> DicomDirectoryImageFiles(const std::string& dicomdir);

} // namespace neuroglow
