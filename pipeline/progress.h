// Progress lines for long runs: on a terminal only (never in CI or when
// stderr is a file), at most twice a second, overwritten in place.
#pragma once

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <unistd.h>

namespace softcrystal
{
  class Progress
  {
  public:
    explicit Progress(std::string label)
      : label_(std::move(label))
      , enabled_(isatty(STDERR_FILENO) && std::getenv("CI") == nullptr)
      , start_(std::chrono::steady_clock::now())
    {
    }

    ~Progress()
    {
      if (shown_)
        std::fprintf(stderr, "\n");
    }

    /// fraction in [0, 1]; text: what to show (step, strain, dt...).
    void update(const double fraction, const std::string &text)
    {
      if (!enabled_)
        return;
      const auto   now     = std::chrono::steady_clock::now();
      const double elapsed = std::chrono::duration<double>(now - start_).count();
      if (shown_ && std::chrono::duration<double>(now - last_).count() < 0.5)
        return;
      last_            = now;
      shown_           = true;
      const double eta = fraction > 1e-6 ? elapsed * (1 - fraction) / fraction : 0;
      std::fprintf(stderr, "\r[%s] %5.1f %% %s  elapsed %.0f s  ETA %.0f s   ", label_.c_str(),
                   100 * fraction, text.c_str(), elapsed, eta);
      std::fflush(stderr);
    }

  private:
    std::string                           label_;
    bool                                  enabled_;
    bool                                  shown_ = false;
    std::chrono::steady_clock::time_point start_, last_;
  };
} // namespace softcrystal
