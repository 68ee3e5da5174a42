#pragma once
// Files that must survive a crash or a power cut: the recording, the study's answers and
// manifests. fsync makes the data durable; a rename of a complete, synced temporary file
// makes a file appear whole or not at all.

#include <string>

namespace neuroglow
{

/// Flushes a file's or a folder's data to the disk; false when the system says it could not.
bool SyncPath(const std::string& path, bool folder);

/// Writes `text` to `path` through `path`.tmp, fsync'ed and renamed (the folder synced after).
/// Throws std::runtime_error naming the path when it cannot.
void WriteTextFileAtomically(const std::string& path, const std::string& text);

} // namespace neuroglow
