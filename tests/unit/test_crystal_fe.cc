// Verification of the FE crystal (fem/crystal_fe.h) on crystals with an
// exact counterpart:
//  - one disk between the bottom and the top wall (side walls out of
//    reach) is, by the mirror symmetry about its horizontal diameter, the
//    wall contact cell at overlap delta = top-wall displacement / 2: the
//    wall force must be the cell's (fem/contact_cell.h) within 1 %;
//  - equilibrium: top-wall force = bottom-wall force;
//  - energy: the work of the top wall (trapezoid) = stored elastic energy
//    + the stabilisation's work, and the latter is a small fraction;
//  - graded rims (fine only at the contact points of the crystal as
//    built) reach that cell with a coarse rim elsewhere;
//  - friction: a disk in a box as wide as it slides down the side walls,
//    which then carry mu x their normal force (top - bottom wall force);
//  - rigid disks (the much stiffer species, not meshed) carry the states
//    of the same disks meshed with PTFE's modulus, meeting rubber and each
//    other, and a rigid disk near a wall is refused;
//  - bad settings are refused with a one-line InputError.
#include "fem/contact_cell.h"
#include "fem/crystal_fe.h"
#include "common/errors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

using namespace softcrystal;

namespace
{
  const Material rubber{"rubber", 0.0609, 6.05, 1.05e-9};
  const Material ptfe{"ptfe", 168, 1670, 2.15e-9};

  FeCrystalSettings one_disk(const double radius, const double max_strain, const unsigned points)
  {
    FeCrystalSettings s;
    Crystal          &c = s.crystal;
    c.disks             = {Disk{2 * radius, radius, radius, Species::large}};
    c.box               = {4 * radius, 2 * radius}; // the side walls stay a radius away
    c.material          = {"rubber", "rubber"};
    c.radius            = {radius, radius};
    c.thickness         = 9;
    s.materials         = {rubber, rubber};
    s.max_strain        = max_strain;
    s.unload            = false;
    s.strain_step       = max_strain / points;
    s.snapshot_step     = 1;
    s.boundary_size     = 0.04; // the contact cell's resolution near the contact
    s.centre_size       = 0.3;
    return s;
  }

  /// The wall contact cell of that disk at overlaps up to max_strain R.
  ContactCurve wall_cell(const double radius, const double max_strain, const unsigned points)
  {
    ContactCellSettings cell;
    cell.body      = rubber;
    cell.radius    = radius;
    cell.delta_max = max_strain * radius;
    cell.points    = points;
    return run_contact_cell(cell);
  }
} // namespace

TEST(FeCrystal, OneDiskBetweenTwoWallsIsTheWallContactCell)
{
  const double          R = 5, max_strain = 0.2; // delta up to 0.2 R
  const unsigned        points  = 10;            // the work integral is a trapezoid over them
  const FeCrystalResult crystal = run_fe_crystal(one_disk(R, max_strain, points));
  ASSERT_TRUE(crystal.failure.empty()) << crystal.failure;
  ASSERT_EQ(crystal.states.size(), points + 1);

  const ContactCurve curve = wall_cell(R, max_strain, points);
  ASSERT_TRUE(curve.failure.empty()) << curve.failure;

  for (unsigned k = 1; k <= points; ++k)
    {
      const FeCrystalState &state = crystal.states[k];
      EXPECT_NEAR(state.strain * 2 * R / 2, curve.points[k - 1].overlap_mm, 1e-12);
      EXPECT_NEAR(state.top_force_N / curve.points[k - 1].force_N, 1, 0.01)
          << "strain " << state.strain;
      EXPECT_NEAR(state.bottom_force_N / state.top_force_N, 1, 1e-3) << "strain " << state.strain;
      EXPECT_LT(std::abs(state.side_force_N), 1e-9 * state.top_force_N);
      // (The trapezoid overestimates the first interval, F ~ delta^1.16.)
      if (state.strain >= 0.1)
        {
          EXPECT_NEAR((state.elastic_energy_mJ + state.dissipated_mJ) / state.wall_work_mJ, 1,
                      0.015)
              << "strain " << state.strain;
        }
      EXPECT_LT(state.stabilisation_energy_fraction(), 0.01);
      // The disk's centroid sits half-way between the walls.
      EXPECT_NEAR(state.centroid_y[0], R * (1 - state.strain), 1e-3 * R);
      EXPECT_NEAR(state.centroid_x[0], 2 * R, 1e-3 * R);
    }
}

TEST(FeCrystal, GradedRimsReachTheWallContactCellWithACoarseRimElsewhere)
{
  // The same disk with rims of 0.3 R, fine (the cell's 0.04 R) only at the
  // two contact points the walls make in the crystal as built: within
  // 0.5 % of the cell, with under a third of the dofs of fine rims all
  // round, and under a third of the uniform coarse rim's error at every
  // state (measured: graded 0.02-0.16 %, coarse 0.4-1.1 %, 1378 against
  // 5138 dofs).
  const double   R = 5, max_strain = 0.1;
  const unsigned points = 4;

  const ContactCurve curve = wall_cell(R, max_strain, points);
  ASSERT_TRUE(curve.failure.empty()) << curve.failure;

  FeCrystalSettings fine   = one_disk(R, max_strain, points);
  FeCrystalSettings graded = fine, coarse = fine;
  coarse.boundary_size = graded.boundary_size = 0.3;
  graded.contact_size                         = fine.boundary_size;
  const FeCrystalResult graded_run = run_fe_crystal(graded), coarse_run = run_fe_crystal(coarse),
                        fine_run = run_fe_crystal(fine);
  for (const FeCrystalResult *run : {&graded_run, &coarse_run, &fine_run})
    ASSERT_TRUE(run->failure.empty()) << run->failure;
  EXPECT_LT(graded_run.dofs, fine_run.dofs / 3);
  for (unsigned k = 1; k <= points; ++k)
    {
      const double exact        = curve.points[k - 1].force_N;
      const double graded_error = std::abs(graded_run.states[k].top_force_N / exact - 1),
                   coarse_error = std::abs(coarse_run.states[k].top_force_N / exact - 1);
      const double strain       = graded_run.states[k].strain;
      EXPECT_LT(graded_error, 0.005) << "strain " << strain;
      EXPECT_LT(3 * graded_error, coarse_error) << "strain " << strain;
      EXPECT_NEAR(graded_run.states[k].bottom_force_N / graded_run.states[k].top_force_N, 1, 1e-3);
    }
}

TEST(FeCrystal, SideWallFrictionCarriesMuTimesTheSideWallForce)
{
  // One disk in a box as wide as it: compressed from the top, it bulges
  // into the side walls and slides down along them (its centre moves at
  // half the top wall's speed), so with friction the side walls carry
  // mu x their normal force upwards and the top wall must push that much
  // harder than the bottom one: F_top - F_bottom = mu (F_left + F_right).
  // Frictionless, the two are equal.
  const double R = 5, mu = 0.2;
  const auto   snug = [&](const double friction) {
    FeCrystalSettings s  = one_disk(R, 0.12, 4);
    s.crystal.box        = {2 * R, 2 * R};
    s.crystal.disks[0].x = R;
    s.boundary_size      = 0.1;
    s.friction           = friction;
    return run_fe_crystal(s);
  };
  const FeCrystalResult frictionless = snug(0), sliding = snug(mu);
  ASSERT_TRUE(frictionless.failure.empty()) << frictionless.failure;
  ASSERT_TRUE(sliding.failure.empty()) << sliding.failure;
  ASSERT_EQ(sliding.states.size(), frictionless.states.size());
  for (std::size_t k = 2; k < sliding.states.size(); ++k)
    {
      const FeCrystalState &f = frictionless.states[k], &s = sliding.states[k];
      ASSERT_GT(s.side_force_N, 0.1 * s.top_force_N) << "the disk must press on the side walls";
      EXPECT_NEAR(f.bottom_force_N / f.top_force_N, 1, 1e-3) << "strain " << f.strain;
      EXPECT_NEAR((s.top_force_N - s.bottom_force_N) / (mu * s.side_force_N), 1, 0.01)
          << "strain " << s.strain;
      EXPECT_NEAR(s.side_friction_N / (mu * s.side_force_N), 1, 1e-3)
          << "strain " << s.strain; // all sliding
      EXPECT_EQ(f.side_friction_N, 0.0);
      EXPECT_GT(s.top_force_N, f.top_force_N) << "strain " << s.strain;
      EXPECT_EQ(f.friction_mJ, 0.0);
      EXPECT_GT(s.friction_mJ, 0.0);
      // Energy: the top wall's work = strain energy + stabilisation + friction
      // (measured: the identity above within 0.3 %, the energy within 0.4 %).
      EXPECT_NEAR((s.elastic_energy_mJ + s.dissipated_mJ + s.friction_mJ) / s.wall_work_mJ, 1, 0.01)
          << "strain " << s.strain;
    }
}

TEST(FeCrystal, AFrozenActiveSetReachesTheStatesOfOneDecidedPerEvaluation)
{
  // The frozen active set (contact_set.h) changes how Newton gets to a
  // state, not the state: the disk pressed into the side walls (four
  // contacts, the side ones opening and closing along their arcs) gives
  // the same wall forces as the set decided at every evaluation, within
  // the hysteresis (a node may pull up to the smoothing pressure x0 =
  // 1e-3 E' at the edge of its contact).
  const double R       = 5;
  const auto   pressed = [&](const bool frozen) {
    FeCrystalSettings s  = one_disk(R, 0.12, 4);
    s.crystal.box        = {2 * R, 2 * R};
    s.crystal.disks[0].x = R;
    s.boundary_size      = 0.1;
    s.friction           = 0.2;
    s.freeze_active_set  = frozen;
    return run_fe_crystal(s);
  };
  const FeCrystalResult per_evaluation = pressed(false), frozen = pressed(true);
  ASSERT_TRUE(per_evaluation.failure.empty()) << per_evaluation.failure;
  ASSERT_TRUE(frozen.failure.empty()) << frozen.failure;
  ASSERT_EQ(frozen.states.size(), per_evaluation.states.size());
  for (std::size_t k = 1; k < frozen.states.size(); ++k)
    {
      const FeCrystalState &a = per_evaluation.states[k], &b = frozen.states[k];
      EXPECT_NEAR(b.top_force_N / a.top_force_N, 1, 2e-3) << "strain " << a.strain;
      EXPECT_NEAR(b.side_force_N / a.side_force_N, 1, 2e-3) << "strain " << a.strain;
      EXPECT_NEAR(b.bottom_force_N / b.top_force_N, a.bottom_force_N / a.top_force_N, 2e-3);
    }
}

TEST(FeCrystal, RigidDisksCarryTheStatesOfMeshedStiffDisks)
{
  // A column: bottom wall, rubber, PTFE, PTFE, rubber, top wall.  PTFE
  // against rubber, 3 E_rubber / E_ptfe = 0.12 %: the PTFE disks are rigid
  // by default (three dofs each, not meshed), pressed by the rubber's
  // nodes on the exact circle and meeting each other at one point
  // (contact_set.h); meshed (limit 0),
  // they are two neo-Hookean bodies in node-to-segment contact, whose
  // spline surfaces overlap by their distance from the circle (measured:
  // 0.0066 mm on rims of 0.2 r, 0.0003 mm at 0.1 r, where the force is
  // within 0.07 % of the rigid disks').  At 0.1 r the force through the
  // column and the PTFE disks' positions agree; the rigid pair touches
  // at exactly 2 r (its penetration within the Uzawa tolerance).
  const double      R = 5.1, r = 2.7;
  FeCrystalSettings s = one_disk(R, 0.04, 4);
  s.crystal.disks = {Disk{2 * R, R, R, Species::large}, Disk{2 * R, 2 * R + r, r, Species::small},
                     Disk{2 * R, 2 * R + 3 * r, r, Species::small},
                     Disk{2 * R, 3 * R + 4 * r, R, Species::large}};
  s.crystal.box   = {4 * R, 4 * R + 4 * r};
  s.crystal.material       = {"rubber", "ptfe"};
  s.crystal.radius         = {R, r};
  s.materials              = {rubber, ptfe};
  s.boundary_size          = 0.1;
  s.stabilisation          = 0.05;
  s.friction               = 0.01;
  FeCrystalSettings meshed = s;
  meshed.rigid_disk_limit  = 0;
  s.snapshot_step          = 0.02; // the rigid disks' VTK files at 2 and 4 %
  s.output_folder =
      std::filesystem::temp_directory_path() / ("softcrystal_rigid_" + std::to_string(::getpid()));
  const FeCrystalResult rigid_run = run_fe_crystal(s), meshed_run = run_fe_crystal(meshed);
  {
    // The rigid disks are drawn: a PolyData file per snapshot, in a PVD.
    std::ifstream     pvd(s.output_folder / "rigid_disks.pvd");
    std::ifstream     vtp(s.output_folder / "rigid_disks_eps04.vtp");
    std::stringstream pvd_text, vtp_text;
    pvd_text << pvd.rdbuf();
    vtp_text << vtp.rdbuf();
    EXPECT_NE(pvd_text.str().find("rigid_disks_eps04.vtp"), std::string::npos) << pvd_text.str();
    EXPECT_NE(vtp_text.str().find("NumberOfPolys=\"2\""), std::string::npos);
    EXPECT_NE(vtp_text.str().find("Name=\"body\" format=\"ascii\">1 2 1 2 "), std::string::npos);
    std::filesystem::remove_all(s.output_folder);
  }
  ASSERT_TRUE(rigid_run.failure.empty()) << rigid_run.failure;
  ASSERT_TRUE(meshed_run.failure.empty()) << meshed_run.failure;
  ASSERT_EQ(rigid_run.states.size(), meshed_run.states.size());
  EXPECT_LT(rigid_run.dofs, meshed_run.dofs);
  EXPECT_EQ(rigid_run.states.back().dofs, rigid_run.dofs);
  for (std::size_t k = 1; k < rigid_run.states.size(); ++k)
    {
      const FeCrystalState &a = rigid_run.states[k], &m = meshed_run.states[k];
      EXPECT_NEAR(a.elastic_energy_mJ / m.elastic_energy_mJ, 1, 4e-3) << "strain " << a.strain;
      if (a.strain >= 0.02) // the trapezoid overestimates the first interval
        EXPECT_NEAR((a.elastic_energy_mJ + a.dissipated_mJ + a.friction_mJ) / a.wall_work_mJ, 1,
                    0.02)
            << "strain " << a.strain;
      EXPECT_NEAR(a.top_force_N / m.top_force_N, 1, 2e-3) << "strain " << a.strain;
      EXPECT_NEAR(a.bottom_force_N / a.top_force_N, 1, 2e-3) << "strain " << a.strain;
      for (const unsigned b : {1u, 2u})
        EXPECT_NEAR(a.centroid_y[b], m.centroid_y[b], 1e-3) << "disk " << b;
      EXPECT_NEAR(a.centroid_y[2] - a.centroid_y[1], 2 * r, 0.01 * 0.1 * r / 2);
    }
}

TEST(FeCrystal, ARigidDiskNearAWallIsRefused)
{
  // Contact of a rigid disk with a wall is not modelled: the broad phase
  // stops the run with a message naming the disk and the wall.
  FeCrystalSettings s = one_disk(5, 0.1, 2);
  s.crystal.disks     = {Disk{5, 5, 5, Species::large}, Disk{14, 3, 2.7, Species::small}};
  s.crystal.box       = {30, 14};
  s.crystal.material  = {"rubber", "ptfe"};
  s.crystal.radius    = {5, 2.7};
  s.materials         = {rubber, ptfe};
  try
    {
      run_fe_crystal(s);
      ADD_FAILURE() << "the run must stop";
    }
  catch (const NumericalError &error)
    {
      EXPECT_NE(
          std::string(error.what()).find("rigid disk 1 comes within the contact margin of wall 2"),
          std::string::npos)
          << error.what();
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
  s          = one_disk(5, 0.1, 2);
  s.friction = -0.1;
  EXPECT_THROW(run_fe_crystal(s), InputError);
  s                           = one_disk(5, 0.1, 2);
  s.snap_stabilisation_factor = 1;
  EXPECT_THROW(run_fe_crystal(s), InputError);
  s                  = one_disk(5, 0.1, 2);
  s.rigid_disk_limit = 1;
  EXPECT_THROW(run_fe_crystal(s), InputError);
  s              = one_disk(5, 0.1, 2);
  s.contact_size = 2 * s.boundary_size; // graded rims finer at the contacts, not coarser
  EXPECT_THROW(run_fe_crystal(s), InputError);
  s                          = one_disk(5, 0.1, 2);
  s.relaxation_stabilisation = 0;
  EXPECT_THROW(run_fe_crystal(s), InputError);
  s = one_disk(5, 0.1, 2);
  s.crystal.disks.clear();
  EXPECT_THROW(run_fe_crystal(s), InputError);
}
