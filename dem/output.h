// Output of DEM and minimiser runs: stress-strain rows (CSV), particle
// snapshots (CSV for the pipeline, VTU for ParaView, PNG for people).
//
// Snapshot CSV columns: id,x_mm,y_mm,radius_mm,material.  VTU: one vertex
// per disk with radius, velocity, force and material id.  PNG: the disks
// drawn to scale inside the box, coloured by material.  In a periodic
// domain the positions are written wrapped into the period.
#pragma once

#include "dem/dem_run.h"
#include "geometry/crystal.h"
#include "dem/particles.h"

#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace softcrystal
{
  /// Header of stress_strain.csv of the DEM.
  std::string dem_row_header();
  std::string dem_row_line(const DemRow &row);

  struct SnapshotData
  {
    std::vector<double>        x, y, radius, vx, vy, fx, fy;
    std::vector<int>           species;
    std::array<std::string, 2> material;
    Domain                     domain; ///< walls and periods (positions above wrapped into them)
  };

  SnapshotData snapshot_of(const Particles &particles, const Domain &walls,
                           const std::array<std::string, 2> &material);

  std::string snapshot_csv(const SnapshotData &snapshot);
  std::string snapshot_vtu(const SnapshotData &snapshot);
  /// PNG bytes, `pixels` along the longer side of the box.
  std::string snapshot_png(const SnapshotData &snapshot, int pixels = 800);

  /// Writes <folder>/snapshots/<label>.{csv,vtu,png} atomically.
  void write_snapshot(const std::filesystem::path &folder, const std::string &label,
                      const SnapshotData &snapshot, bool pictures);

  /// A .pvd collection of the snapshot VTU files, for ParaView.
  void write_snapshot_collection(const std::filesystem::path    &folder,
                                 const std::vector<std::string> &labels);
} // namespace softcrystal
