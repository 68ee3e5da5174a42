#include "FolderWatcher.h"

#include <poll.h>
#include <sys/inotify.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <thread>

namespace neuroglow
{

FolderWatcher::FolderWatcher(std::string folder, bool poll)
  : Folder(std::move(folder))
  , ForcePoll(poll)
{
  if (!poll)
  {
    this->Fd = inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
    this->Rewatch();
  }
}

FolderWatcher::~FolderWatcher()
{
  if (this->Fd >= 0)
  {
    close(this->Fd);
  }
}

bool FolderWatcher::Rewatch()
{
  if (this->ForcePoll || this->Fd < 0)
  {
    return false;
  }
  this->Watch = inotify_add_watch(
    this->Fd, this->Folder.c_str(), IN_CLOSE_WRITE | IN_MOVED_TO | IN_DELETE_SELF | IN_MOVE_SELF | IN_ONLYDIR);
  return this->Watch >= 0;
}

std::vector<std::string> FolderWatcher::Wait(int timeoutMs, bool& folderGone)
{
  std::vector<std::string> names;
  if (this->Fd < 0 || this->Watch < 0)
  {
    std::this_thread::sleep_for(std::chrono::milliseconds(timeoutMs));
    return names;
  }
  pollfd p{ this->Fd, POLLIN, 0 };
  if (poll(&p, 1, timeoutMs) <= 0)
  {
    return names;
  }
  alignas(inotify_event) std::array<char, 64 * 1024> buffer;
  for (;;)
  {
    const ssize_t n = read(this->Fd, buffer.data(), buffer.size());
    if (n <= 0)
    {
      break;
    }
    for (ssize_t at = 0; at < n;)
    {
      const auto* e = reinterpret_cast<const inotify_event*>(buffer.data() + at);
      if (e->mask & (IN_DELETE_SELF | IN_MOVE_SELF | IN_IGNORED))
      {
        folderGone = true;
        inotify_rm_watch(this->Fd, this->Watch);
        this->Watch = -1;
      }
      else if (e->len > 0 && (e->mask & (IN_CLOSE_WRITE | IN_MOVED_TO)))
      {
        names.emplace_back(e->name);
      }
      at += static_cast<ssize_t>(sizeof(inotify_event) + e->len);
    }
  }
  return names;
}

} // namespace neuroglow
