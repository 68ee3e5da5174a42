#pragma once
// Tells which files of a folder were finished: inotify's close-after-write and rename-into
// events, or, where inotify is unavailable or `poll` is asked for, nothing (the caller then
// rescans the folder on every wait). Names only, no paths; the folder itself is not recursed.

#include <string>
#include <vector>

namespace neuroglow
{

class FolderWatcher
{
public:
  /// Watches `folder` with inotify unless `poll`; falls back to polling when inotify fails.
  FolderWatcher(std::string folder, bool poll);
  ~FolderWatcher();
  FolderWatcher(const FolderWatcher&) = delete;
  FolderWatcher& operator=(const FolderWatcher&) = delete;

  /// Waits up to `timeoutMs` for events; returns the names of files closed after writing or
  /// renamed into the folder. Sets `folderGone` when the folder was removed or moved away.
  std::vector<std::string> Wait(int timeoutMs, bool& folderGone);
  /// Watches again (after the folder came back); false when it still cannot.
  bool Rewatch();
  bool Polling() const { return this->Fd < 0; }

private:
  std::string Folder;
  int Fd = -1;
  int Watch = -1;
  bool ForcePoll = false;
};

} // namespace neuroglow
