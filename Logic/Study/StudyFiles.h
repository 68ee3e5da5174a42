#pragma once
// Small file pieces the study's readers and writers share: whole text files and tab-separated
// rows; the durable writes are Core's (DurableFiles.h).

#include "DurableFiles.h"

#include <string>
#include <vector>

namespace neuroglow
{

/// The whole file; throws InputError naming it when it cannot be read.
std::string ReadTextFile(const std::string& path);

/// Fields of one tab-separated line (no trailing newline; a '\r' at its end is dropped).
std::vector<std::string> SplitTabs(const std::string& line);

} // namespace neuroglow
