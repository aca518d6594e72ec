// The load path of a uniaxial compression, shared by the DEM, the
// minimiser and the FE crystal: the driven wall goes from nominal strain 0
// to max_strain and, when `unload`, back to 0.  Snapshots are labelled at
// every multiple of snapshot_step on the way down ("eps05", "eps10", ...),
// plus "initial" before the first step and "unloaded" at the end, so the
// three stages' snapshot folders hold the same states and can be compared
// file by file.  Strains are nominal (wall displacement / initial gap).
#pragma once

#include <string>
#include <vector>

namespace softcrystal
{
  struct SnapshotMark
  {
    double      strain; ///< nominal strain at which it is taken
    std::string label;  ///< "eps05" for 0.05
  };

  struct LoadPath
  {
    double max_strain    = 0.25;
    bool   unload        = true;
    double snapshot_step = 0.05; ///< strain between labelled snapshots

    /// The equal increments of about `increment` that reach max_strain:
    /// max(1, round(max_strain / increment)) of them (a quasi-static
    /// schedule lands on max_strain exactly).
    unsigned increments(double increment) const;

    /// The labelled strains k * snapshot_step, k >= 1, up to max_strain.
    std::vector<SnapshotMark> snapshot_marks() const;

    /// The label of the mark at `strain` (within `tolerance`), or empty: for
    /// a solver that lands on its schedule's strains exactly.
    std::string label_at(double strain, double tolerance) const;
  };

  /// Walks the marks of a load path as the strain grows: `due(strain)` is
  /// the label of the next mark once `strain` has reached it (within
  /// `tolerance`), and then moves on; empty otherwise.
  class SnapshotSchedule
  {
  public:
    SnapshotSchedule(const LoadPath &path, double tolerance);
    std::string due(double strain);

  private:
    std::vector<SnapshotMark> marks_;
    std::size_t               next_ = 0;
    double                    tolerance_;
  };
} // namespace softcrystal
