// One writer per output folder at a time (see output_lock.h).
#include "common/output_lock.h"

#include "common/errors.h"

#include <cerrno>
#include <cstring>
#include <ctime>
#include <fcntl.h>
#include <string>
#include <sys/file.h>
#include <unistd.h>

namespace softcrystal
{
  OutputLock::OutputLock(const std::filesystem::path &folder)
  {
    std::error_code error;
    for (std::filesystem::path at = std::filesystem::absolute(folder, error);
         !at.empty() && !std::filesystem::exists(at, error); at = at.parent_path())
      {
        created_ = at;
        if (at == at.parent_path())
          break;
      }
    std::filesystem::create_directories(folder, error);
    if (!std::filesystem::is_directory(folder))
      throw InputError(folder.string(), "cannot create the output folder: " + error.message(),
                       "a writable output folder");
    const std::filesystem::path file = folder / ".softcrystal.lock";
    lock_file_                       = std::filesystem::absolute(file, error);
    descriptor_                      = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (descriptor_ < 0)
      throw InputError(file.string(),
                       std::string("cannot open the lock file: ") + std::strerror(errno),
                       "a writable output folder");
    if (::flock(descriptor_, LOCK_EX | LOCK_NB) != 0)
      {
        char        holder[256] = {0};
        const int   got = static_cast<int>(::pread(descriptor_, holder, sizeof holder - 1, 0));
        std::string who = got > 0 ? std::string(holder, static_cast<std::size_t>(got)) : "";
        while (!who.empty() && (who.back() == '\n' || who.back() == ' '))
          who.pop_back();
        ::close(descriptor_);
        descriptor_ = -1;
        throw InputError(folder.string(),
                         "in use by another softcrystal run" +
                             (who.empty() ? "" : " (" + who + ")"),
                         "one run per output folder at a time: wait for it, or use --out");
      }
    // Who holds it, for the message a second run gets.
    const std::time_t now = std::time(nullptr);
    char              when[64];
    std::strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S", std::localtime(&now));
    const std::string who = "pid " + std::to_string(::getpid()) + ", since " + when + "\n";
    if (::ftruncate(descriptor_, 0) == 0)
      {
        const ssize_t written = ::pwrite(descriptor_, who.data(), who.size(), 0);
        (void)written; // the message only; the lock is what counts
      }
  }

  OutputLock::~OutputLock()
  {
    if (descriptor_ < 0)
      return;
    std::error_code error;
    if (!created_.empty())
      {
        // Nothing but the lock in what this lock created: leave no trace.
        bool only_the_lock = true;
        for (auto it = std::filesystem::recursive_directory_iterator(created_, error);
             !error && it != std::filesystem::recursive_directory_iterator(); it.increment(error))
          if (!it->is_directory() && it->path() != lock_file_)
            only_the_lock = false;
        if (only_the_lock && !error)
          std::filesystem::remove_all(created_, error);
      }
    ::close(descriptor_); // releases the lock
  }
} // namespace softcrystal
