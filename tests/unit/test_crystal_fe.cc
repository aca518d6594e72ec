// Verification of the FE crystal (fem/crystal_fe.h) on crystals with an
// exact counterpart:
//  - one disk between the bottom and the top wall (side walls out of
//    reach) is, by the mirror symmetry about its horizontal diameter, the
//    wall contact cell at overlap delta = top-wall displacement / 2: the
//    wall force must be the cell's (fem/contact_cell.h) within 1 %;
//  - equilibrium: top-wall force = bottom-wall force;
//  - energy: the work of the top wall (trapezoid) = stored elastic energy
//    + the stabilisation's work, and the latter is a small fraction;
//  - bad settings are refused with a one-line InputError.
#include "fem/contact_cell.h"
#include "fem/crystal_fe.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace softcrystal;

namespace
{
  const Material rubber{"rubber", 0.0609, 6.05, 1.05e-9};

  FeCrystalSettings one_disk(const double radius, const double max_strain, const unsigned points)
  {
    FeCrystalSettings s;
    Crystal          &c = s.crystal;
    c.disks     = {Disk{2 * radius, radius, radius, Species::large}};
    c.box       = {4 * radius, 2 * radius}; // the side walls stay a radius away
    c.material  = {"rubber", "rubber"};
    c.radius    = {radius, radius};
    c.thickness = 9;
    s.materials = {rubber, rubber};
    s.max_strain    = max_strain;
    s.unload        = false;
    s.strain_step   = max_strain / points;
    s.snapshot_step = 1;
    s.boundary_size = 0.04; // the contact cell's resolution near the contact
    s.centre_size   = 0.3;
    return s;
  }
} // namespace

TEST(FeCrystal, OneDiskBetweenTwoWallsIsTheWallContactCell)
{
  const double      R = 5, max_strain = 0.2; // delta up to 0.2 R
  const unsigned    points = 10; // the work integral is a trapezoid over them
  const FeCrystalResult crystal = run_fe_crystal(one_disk(R, max_strain, points));
  ASSERT_TRUE(crystal.failure.empty()) << crystal.failure;
  ASSERT_EQ(crystal.states.size(), points + 1);

  ContactCellSettings cell;
  cell.body      = rubber;
  cell.radius    = R;
  cell.delta_max = max_strain * R;
  cell.points    = points;
  const ContactCurve curve = run_contact_cell(cell);
  ASSERT_TRUE(curve.failure.empty()) << curve.failure;

  for (unsigned k = 1; k <= points; ++k)
    {
      const FeCrystalState &state = crystal.states[k];
      EXPECT_NEAR(state.strain * 2 * R / 2, curve.points[k - 1].overlap_mm, 1e-12);
      EXPECT_NEAR(state.top_force_N / curve.points[k - 1].force_N, 1, 0.01) << "strain " << state.strain;
      EXPECT_NEAR(state.bottom_force_N / state.top_force_N, 1, 1e-3) << "strain " << state.strain;
      EXPECT_LT(std::abs(state.side_force_N), 1e-9 * state.top_force_N);
      // (The trapezoid overestimates the first interval, F ~ delta^1.16.)
      if (state.strain >= 0.1)
        {
          EXPECT_NEAR((state.elastic_energy_mJ + state.dissipated_mJ) / state.wall_work_mJ, 1, 0.015)
            << "strain " << state.strain;
        }
      EXPECT_LT(state.stabilisation_energy_fraction(), 0.01);
      // The disk's centroid sits half-way between the walls.
      EXPECT_NEAR(state.centroid_y[0], R * (1 - state.strain), 1e-3 * R);
      EXPECT_NEAR(state.centroid_x[0], 2 * R, 1e-3 * R);
    }
}

TEST(FeCrystal, RefusesBadSettings)
{
  FeCrystalSettings s = one_disk(5, 0.1, 2);
  s.max_strain        = 0.9;
  EXPECT_THROW(run_fe_crystal(s), InputError);
  s               = one_disk(5, 0.1, 2);
  s.stabilisation = -1;
  EXPECT_THROW(run_fe_crystal(s), InputError);
  s = one_disk(5, 0.1, 2);
  s.crystal.disks.clear();
  EXPECT_THROW(run_fe_crystal(s), InputError);
}
