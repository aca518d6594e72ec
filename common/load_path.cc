// The load path's schedules (see load_path.h).
#include "common/load_path.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace softcrystal
{
  unsigned LoadPath::increments(const double increment) const
  {
    return static_cast<unsigned>(std::max(1L, std::lround(max_strain / increment)));
  }

  std::vector<SnapshotMark> LoadPath::snapshot_marks() const
  {
    std::vector<SnapshotMark> marks;
    // The relative slack keeps a mark that max_strain reaches up to round-off.
    for (int k = 1; k * snapshot_step <= max_strain * (1 + 1e-9) + 1e-12; ++k)
      {
        const double strain = k * snapshot_step;
        char         label[32];
        std::snprintf(label, sizeof label, "eps%02ld", std::lround(100 * strain));
        marks.push_back({strain, label});
      }
    return marks;
  }

  std::string LoadPath::label_at(const double strain, const double tolerance) const
  {
    for (const SnapshotMark &mark : snapshot_marks())
      if (std::abs(strain - mark.strain) < tolerance)
        return mark.label;
    return {};
  }

  SnapshotSchedule::SnapshotSchedule(const LoadPath &path, const double tolerance)
    : marks_(path.snapshot_marks())
    , tolerance_(tolerance)
  {
  }

  std::string SnapshotSchedule::due(const double strain)
  {
    if (next_ >= marks_.size() || strain < marks_[next_].strain - tolerance_)
      return {};
    return marks_[next_++].label;
  }
} // namespace softcrystal
