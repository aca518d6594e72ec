// One writer per output folder at a time.
//
// Two runs into the same folder would each remove the other's
// <stage>.partial/ and both report success with files lost.  A run holds an
// exclusive flock(2) on <folder>/.softcrystal.lock for as long as it writes;
// a second run is refused at once with the holder's pid and start time.  The
// kernel drops the lock when the holder exits, however it exits (kill -9
// included), so a killed run never blocks the run that resumes it.  A folder
// the lock created and nothing else wrote into is removed again when the
// lock is released, so a run refused for its input leaves nothing behind.
#pragma once

#include <filesystem>

namespace softcrystal
{
  class OutputLock
  {
  public:
    /// Creates the folder if needed and takes the lock; throws InputError
    /// naming the holder if another process has it.
    explicit OutputLock(const std::filesystem::path &folder);
    ~OutputLock();
    OutputLock(const OutputLock &)            = delete;
    OutputLock &operator=(const OutputLock &) = delete;

  private:
    int                   descriptor_ = -1;
    std::filesystem::path lock_file_;
    std::filesystem::path created_; ///< the outermost folder this lock created, or empty
  };
} // namespace softcrystal
