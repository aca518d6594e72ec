// Verification of the FE multi-contact cell (fem/multi_contact_cell.h), the
// reference the multi-contact model (dem/multi_contact.h) is checked
// against (issue #21):
//  - two opposite moving indenters are the pair contact cell against the
//    same rigid disk (a quarter disk with mirror symmetry there, a pinned
//    whole disk here): the same forces, equal on both sides, no pin load;
//    two opposite deformable indenters (half disks, their cuts moved) are
//    the pair cell of the two deformable disks, and PTFE indenters (2600 x
//    stiffer) carry the forces of rigid ones;
//  - in the linear regime four indenters at 90 degrees differ from the
//    pair by the rim's cross-compliance only, and that is Michell's
//    kernel: (D(F4) - delta) E t / F4 = -2 g(90) within 1 %, D the FE
//    pair law's inverse (least squares over 0.001-0.012 R);
//  - the model itself (the pair law fitted to the 2-indenter cell,
//    coupled by the kernel, kappa = 1) gives the 4-indenter FE forces
//    within 1 % there; for rigid disks, for walls (a disk in a square box:
//    wide, flat contacts) and for deformable disks (the pair law then holds
//    both disks' deformation, the coupling the cell's disk's only);
//  - at larger overlaps the FE carries the excess an independent FE found
//    (32 % at 0.05 R, 42 % at 0.1 R);
//  - to 0.2 R the linear coupling overshoots the FE by more than 5 %, the
//    saturated one (Contact/coupling saturation = 1) stays within 2.5 %,
//    four moving indenters and a moving pair with two held ones alike;
//    four rubber indenters carry 15-32 % more than the rubber pair law at
//    0.2 R, and the saturated model gives their forces within 2.5 %;
//  - held indenters at 90 degrees from a moving pair are pressed by the
//    disk's bulge, symmetrically;
//  - bad settings are refused with the value named.
#include "dem/disk_compliance.h"
#include "dem/multi_contact.h"
#include "fem/contact_cell.h"
#include "fem/multi_contact_cell.h"
#include "fit/contact_fit.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

using namespace softcrystal;

namespace
{
  const Material   rubber{"rubber", 0.0609, 6.05, 1.05e-9};
  constexpr double disk_radius = 5.1, indenter_radius = 2.7;

  Indenter rigid_disk(const double radius = indenter_radius)
  {
    Indenter indenter;
    indenter.shape = RigidObstacle{radius};
    return indenter;
  }
  Indenter wall() { return rigid_disk(INFINITY); }
  Indenter deformable_disk(const Material &material, const double radius)
  {
    Indenter indenter = rigid_disk(radius);
    indenter.material = material;
    return indenter;
  }

  /// The crystal's rubber disk and indenters like `prototype` (default:
  /// rigid r = 2.7 mm disks) at these angles [degrees], the mesh fine at
  /// the contacts.
  MultiContactCellSettings cell(const std::vector<double> &degrees, const double delta_max,
                                const unsigned points, const std::vector<bool> &held = {},
                                const Indenter &prototype = rigid_disk())
  {
    MultiContactCellSettings s;
    s.body      = rubber;
    s.radius    = disk_radius;
    s.delta_max = delta_max;
    s.points    = points;
    for (std::size_t k = 0; k < degrees.size(); ++k)
      {
        Indenter indenter = prototype;
        indenter.angle    = degrees[k] * M_PI / 180;
        indenter.held     = k < held.size() && held[k];
        s.indenters.push_back(indenter);
      }
    s.mesh.contact_size  = 0.005;
    s.mesh.boundary_size = 0.05;
    s.mesh.centre_size   = 0.25;
    s.mesh.grading       = 0.2;
    return s;
  }

  MultiContactCurve run(const MultiContactCellSettings &s)
  {
    MultiContactCurve curve = run_multi_contact_cell(s);
    EXPECT_EQ(curve.failure, "");
    EXPECT_EQ(curve.points.size(), s.points);
    return curve;
  }

  /// The overlap at which the FE pair curve carries `force` (log-log
  /// interpolation between its points; the force is within the curve).
  double pair_overlap(const MultiContactCurve &pair, const double force)
  {
    for (std::size_t k = 1; k < pair.points.size(); ++k)
      {
        const auto &a = pair.points[k - 1], &b = pair.points[k];
        if (force <= b.force_N[0])
          {
            const double x = std::log(force / a.force_N[0]) / std::log(b.force_N[0] / a.force_N[0]);
            return a.overlap_mm * std::pow(b.overlap_mm / a.overlap_mm, x);
          }
      }
    ADD_FAILURE() << "force " << force << " N beyond the pair curve";
    return NAN;
  }

  double plane_stress_modulus() { return DiskCompliance::of(rubber, Plane::stress).modulus; }
} // namespace

TEST(MultiContactCell, TwoOppositeIndentersAreThePairCell)
{
  const MultiContactCurve two = run(cell({0, 180}, 0.1 * disk_radius, 5));

  ContactCellSettings pair;
  pair.body                    = rubber;
  pair.radius                  = disk_radius;
  pair.obstacle.radius         = indenter_radius;
  pair.delta_max               = 0.1 * disk_radius;
  pair.points                  = 5;
  pair.mesh.contact_size       = 0.01;
  pair.mesh.far_size           = 0.1;
  pair.mesh.grading            = 0.3;
  const ContactCurve reference = run_contact_cell(pair);
  ASSERT_EQ(reference.failure, "");
  ASSERT_EQ(reference.points.size(), two.points.size());
  for (std::size_t k = 0; k < two.points.size(); ++k)
    {
      const MultiContactPoint &p = two.points[k];
      EXPECT_NEAR(p.overlap_mm, reference.points[k].overlap_mm, 1e-12);
      EXPECT_NEAR(p.force_N[0] / reference.points[k].force_N, 1, 5e-3) << "at " << p.overlap_mm;
      EXPECT_NEAR(p.force_N[1] / p.force_N[0], 1, 1e-3) << "at " << p.overlap_mm;
      EXPECT_LT(p.pin_force_N, 2e-3 * p.force_N[0]) << "at " << p.overlap_mm;
      EXPECT_GT(p.elastic_energy_mJ, 0);
    }
}

namespace
{
  /// In the linear regime (to 0.015 R) four indenters of this shape at 90
  /// degrees differ from the pair (two opposite ones) by Michell's
  /// cross-compliance -2 g(90) F / (E t) (least squares, within 1 %), and
  /// the model with the pair law fitted to the pair cell, kappa = 1, gives
  /// the four-indenter FE forces within 1 %.
  void check_linear_regime(const Indenter &prototype)
  {
    const double                   delta_max = 0.015 * disk_radius;
    const MultiContactCellSettings two_cell  = cell({0, 180}, delta_max, 15, {}, prototype);
    const MultiContactCurve        two       = run(two_cell);
    const MultiContactCurve four = run(cell({0, 90, 180, 270}, 0.8 * delta_max, 12, {}, prototype));
    // D(F4) - delta = c F4 / (E t): c by least squares through the origin.
    const double E = plane_stress_modulus(), t = two_cell.thickness;
    double       xy = 0, xx = 0;
    for (const MultiContactPoint &p : four.points)
      {
        for (const double f : p.force_N)
          EXPECT_NEAR(f / p.force_N[0], 1, 5e-3)
              << "at " << p.overlap_mm; // the mesh is not symmetric
        const double x = p.force_N[0] / (E * t);
        const double y = pair_overlap(two, p.force_N[0]) - p.overlap_mm;
        xy += x * y;
        xx += x * x;
      }
    const DiskCompliance disk = DiskCompliance::of(rubber, Plane::stress);
    EXPECT_NEAR((xy / xx) / (-2 * disk.kernel(M_PI / 2)), 1, 0.01);
    ::testing::Test::RecordProperty("cross_compliance_over_kernel",
                                    std::to_string((xy / xx) / (-2 * disk.kernel(M_PI / 2))));

    // The model with the pair law fitted to the 2-indenter cell.
    ForceOverlapCurve curve;
    for (const MultiContactPoint &p : two.points)
      {
        curve.overlap_mm.push_back(p.overlap_mm);
        curve.force_N.push_back(p.force_N[0]);
      }
    const PowerLawContact law = fit_contact_law(curve).law;
    MultiContactSettings  settings;
    settings.enabled   = true;
    settings.disk      = {disk, disk};
    settings.thickness = t;
    MultiContactSolver solver(settings);
    double             worst = 0;
    for (const MultiContactPoint &p : four.points)
      {
        solver.begin();
        for (int w = 0; w < 4; ++w) // the disk is the only coupled body (an indenter's
                                    // other load is the pair cell's own)
          solver.add(0, -1 - w, p.overlap_mm, w * M_PI / 2, &law);
        solver.solve({0});
        for (std::size_t k = 0; k < 4; ++k)
          {
            EXPECT_NEAR(solver.response(k).force / p.force_N[k], 1, 0.01) << "at " << p.overlap_mm;
            worst = std::max(worst, std::abs(solver.response(k).force / p.force_N[k] - 1));
          }
      }
    ::testing::Test::RecordProperty("model_worst_relative_difference", std::to_string(worst));
  }
} // namespace

TEST(MultiContactCell, LinearRegimeCrossComplianceIsMichellsKernel)
{
  check_linear_regime(rigid_disk());
}

TEST(MultiContactCell, FourWallsCoupleAsLinearElasticityInTheLinearRegime)
{
  // Walls (a disk in a square box): wide, flat contacts, the same kernel.
  check_linear_regime(wall());
}

TEST(MultiContactCell, DeformableIndentersCoupleAsLinearElasticityInTheLinearRegime)
{
  // Four rubber disks of the disk's size, as in the crystal's rubber
  // lattice: the pair law (two opposite indenters) holds both disks'
  // deformation, so the excess of four is the cell disk's cross-compliance.
  check_linear_regime(deformable_disk(rubber, disk_radius));
}

TEST(MultiContactCell, TwoOppositeDeformableIndentersAreThePairCellOfTheTwoDisks)
{
  // The same rubber disk twice: the pair cell (two quarter disks, mirror
  // symmetric) against two half-disk indenters on a whole disk, to 0.3 R
  // (measured: within 0.23 %).
  auto two = cell({0, 180}, 0.3 * disk_radius, 6, {}, deformable_disk(rubber, disk_radius));
  two.mesh.contact_size         = 0.02;
  two.force_tolerance           = 1e-4; // wide contacts: the active set's edge chatters below
  const MultiContactCurve multi = run(two);

  ContactCellSettings pair;
  pair.body                    = rubber;
  pair.radius                  = disk_radius;
  pair.counter_body            = rubber;
  pair.counter_radius          = disk_radius;
  pair.delta_max               = 0.3 * disk_radius;
  pair.points                  = 6;
  const ContactCurve reference = run_contact_cell(pair);
  ASSERT_EQ(reference.failure, "");
  ASSERT_EQ(reference.points.size(), multi.points.size());
  for (std::size_t k = 0; k < multi.points.size(); ++k)
    {
      const MultiContactPoint &p = multi.points[k];
      EXPECT_NEAR(p.force_N[0] / reference.points[k].force_N, 1, 5e-3) << "at " << p.overlap_mm;
      EXPECT_NEAR(p.force_N[1] / p.force_N[0], 1, 1e-3) << "at " << p.overlap_mm;
      EXPECT_LT(p.pin_force_N, 2e-3 * p.force_N[0]) << "at " << p.overlap_mm;
    }
}

TEST(MultiContactCell, DeformableIndentersTheTableTakesRigidAreRigidDisks)
{
  // PTFE against the rubber (3 E_rubber / E_ptfe = 0.12 % < 0.5 %): the
  // table stage's rule, so the same forces as rigid disks, and said so.
  const Material          ptfe{"ptfe", 168, 1670, 2.15e-9}; // scenes/materials.prm
  const MultiContactCurve rigid = run(cell({0, 90, 180, 270}, 0.02 * disk_radius, 2));
  const MultiContactCurve stiff =
      run(cell({0, 90, 180, 270}, 0.02 * disk_radius, 2, {}, deformable_disk(ptfe, 2.7)));
  EXPECT_EQ(stiff.taken_rigid, (std::vector<unsigned>{0, 1, 2, 3}));
  EXPECT_TRUE(rigid.taken_rigid.empty());
  EXPECT_EQ(stiff.dofs, rigid.dofs);
  for (std::size_t k = 0; k < rigid.points.size(); ++k)
    EXPECT_EQ(stiff.points[k].force_N, rigid.points[k].force_N);
}

TEST(MultiContactCell, FourIndentersCarryTheExcessOfAnIndependentFE)
{
  // 18 % (0.005 R), 32 % (0.05 R), 42 % (0.1 R) more per contact than the
  // pair at the same overlap (issue #21's independent plane-stress FE).
  const std::vector<double> overlaps = {0.05 * disk_radius, 0.1 * disk_radius};
  const std::vector<double> excess   = {0.32, 0.42};
  for (std::size_t k = 0; k < overlaps.size(); ++k)
    {
      auto two_cell              = cell({0, 180}, overlaps[k], 4),
           four_cell             = cell({0, 90, 180, 270}, overlaps[k], 4);
      two_cell.mesh.contact_size = four_cell.mesh.contact_size = 0.02;
      const double two  = run(two_cell).points.back().force_N[0];
      const double four = run(four_cell).points.back().force_N[0];
      EXPECT_NEAR(four / two - 1, excess[k], 0.015) << "at " << overlaps[k] / disk_radius << " R";
      RecordProperty("excess_at_" + std::to_string(k), std::to_string(four / two - 1));
    }
}

namespace
{
  /// The pair law fitted to a two-indenter cell's curve.
  PowerLawContact fitted_pair_law(const MultiContactCurve &two)
  {
    ForceOverlapCurve curve;
    for (const MultiContactPoint &p : two.points)
      {
        curve.overlap_mm.push_back(p.overlap_mm);
        curve.force_N.push_back(p.force_N[0]);
      }
    const ContactFit fit = fit_contact_law(curve);
    EXPECT_LT(fit.max_rel_error, 0.01);
    return fit.law;
  }

  /// The model's forces of four contacts at 90 degrees on the cell's disk
  /// (the only coupled body), the held ones (odd) at overlap 0.
  std::vector<double> model_forces(const PowerLawContact &law, const double saturation,
                                   const double overlap, const bool with_held)
  {
    const DiskCompliance disk = DiskCompliance::of(rubber, Plane::stress);
    MultiContactSettings settings;
    settings.enabled    = true;
    settings.disk       = {disk, disk};
    settings.thickness  = MultiContactCellSettings().thickness;
    settings.saturation = saturation;
    settings.radius     = {disk_radius, disk_radius};
    settings.reach      = 0.05 * disk_radius;
    MultiContactSolver solver(settings);
    solver.begin();
    for (int w = 0; w < 4; ++w)
      solver.add(0, -1 - w, with_held && w % 2 == 1 ? 0.0 : overlap, w * M_PI / 2, &law);
    solver.solve({0});
    std::vector<double> forces;
    for (int w = 0; w < 4; ++w)
      forces.push_back(solver.response(w).force);
    return forces;
  }
} // namespace

TEST(MultiContactCell, TheSaturatedCouplingHoldsToLargeOverlaps)
{
  // Four rigid indenters to 0.2 R, and a moving pair with two held
  // indenters at 90 degrees: the linear coupling (no saturation)
  // overshoots the FE more and more as the contacts widen (and has no
  // solution from about 0.25 R); with each contact's load saturated, beta
  // = 1 (F0 = E' t R; fitted by hand to these cells; Contact/coupling
  // saturation), the model stays within 2.5 % of the FE forces, the pair
  // law fitted to the 2-indenter cell.
  auto two_cell  = cell({0, 180}, 0.3 * disk_radius, 12);
  auto four_cell = cell({0, 90, 180, 270}, 0.2 * disk_radius, 8);
  auto held_cell = cell({0, 90, 180, 270}, 0.2 * disk_radius, 8, {false, true, false, true});
  for (auto *s : {&two_cell, &four_cell, &held_cell})
    {
      s->mesh.contact_size = 0.02;
      s->force_tolerance   = 1e-4; // wide contacts: the active set's edge chatters below
    }
  const MultiContactCurve two = run(two_cell), four = run(four_cell), held = run(held_cell);
  const PowerLawContact   law   = fitted_pair_law(two);
  double                  worst = 0;
  for (std::size_t k = 0; k < four.points.size(); ++k)
    {
      const MultiContactPoint &all = four.points[k], &pair = held.points[k];
      const double all_error  = model_forces(law, 1, all.overlap_mm, false)[0] / all.force_N[0] - 1;
      const auto   with_held  = model_forces(law, 1, pair.overlap_mm, true);
      const double held_error = with_held[1] / pair.force_N[1] - 1;
      EXPECT_LT(std::abs(all_error), 0.025) << "at " << all.overlap_mm / disk_radius << " R";
      EXPECT_LT(std::abs(with_held[0] / pair.force_N[0] - 1), 0.025)
          << "at " << pair.overlap_mm / disk_radius << " R";
      if (pair.overlap_mm >= 0.1 * disk_radius) // a held contact's load is small below
        {
          EXPECT_LT(std::abs(held_error), 0.025) << "at " << pair.overlap_mm / disk_radius << " R";
        }
      worst = std::max(worst, std::abs(all_error));
    }
  const MultiContactPoint &last = four.points.back();
  EXPECT_GT(model_forces(law, 0, last.overlap_mm, false)[0] / last.force_N[0] - 1, 0.05);
  RecordProperty("saturated_worst", std::to_string(worst));
  RecordProperty(
      "linear_at_0.2R",
      std::to_string(model_forces(law, 0, last.overlap_mm, false)[0] / last.force_N[0] - 1));
}

TEST(MultiContactCell, DeformableIndentersCoupleAsTheModelSaysToLargeOverlaps)
{
  // Four rubber disks of the disk's size to 0.2 R: they carry 10-24 % more
  // than the rubber pair law (the pair law holds both disks' deformation,
  // so less than rigid indenters' 32-42 %), and the model, the rubber pair
  // law coupled through the cell's disk with beta = 1, gives their forces
  // within 2.5 % (bench/coupling_cells --indenter rubber:5.1, finer:
  // +0.3 % to +1.4 %).
  const Indenter rubber_disk = deformable_disk(rubber, disk_radius);
  auto           two_cell    = cell({0, 180}, 0.3 * disk_radius, 9, {}, rubber_disk);
  auto           four_cell   = cell({0, 90, 180, 270}, 0.2 * disk_radius, 5, {}, rubber_disk);
  for (auto *s : {&two_cell, &four_cell})
    {
      s->mesh.contact_size  = 0.02;
      s->mesh.boundary_size = 0.1;
      s->force_tolerance    = 1e-4;
    }
  const MultiContactCurve two = run(two_cell), four = run(four_cell);
  const PowerLawContact   law   = fitted_pair_law(two);
  double                  worst = 0;
  for (const MultiContactPoint &p : four.points)
    {
      const double error = model_forces(law, 1, p.overlap_mm, false)[0] / p.force_N[0] - 1;
      EXPECT_LT(std::abs(error), 0.025) << "at " << p.overlap_mm / disk_radius << " R";
      worst = std::max(worst, std::abs(error));
    }
  const MultiContactPoint &last   = four.points.back();
  const double             excess = last.force_N[0] / two.points[5].force_N[0] - 1; // both at 0.2 R
  EXPECT_NEAR(two.points[5].overlap_mm, last.overlap_mm, 1e-12);
  EXPECT_GT(excess, 0.15);
  EXPECT_LT(excess, 0.32);
  RecordProperty("saturated_worst", std::to_string(worst));
  RecordProperty("excess_at_0.2R", std::to_string(excess));
}

TEST(MultiContactCell, HeldIndentersArePressedByTheBulge)
{
  const MultiContactCurve curve =
      run(cell({0, 90, 180, 270}, 0.05 * disk_radius, 4, {false, true, false, true}));
  for (const MultiContactPoint &p : curve.points)
    {
      EXPECT_GT(p.force_N[1], 0.01 * p.force_N[0]) << "at " << p.overlap_mm;
      EXPECT_LT(p.force_N[1], p.force_N[0]) << "at " << p.overlap_mm;
      EXPECT_NEAR(p.force_N[3] / p.force_N[1], 1, 1e-2) << "at " << p.overlap_mm;
      EXPECT_NEAR(p.force_N[2] / p.force_N[0], 1, 1e-3) << "at " << p.overlap_mm;
    }
}

TEST(MultiContactCell, BadSettingsAreRefusedWithTheValueNamed)
{
  const auto refused = [](const MultiContactCellSettings &s, const std::string &expected) {
    try
      {
        run_multi_contact_cell(s);
        ADD_FAILURE() << "accepted; expected " << expected;
      }
    catch (const InputError &error)
      {
        EXPECT_NE(std::string(error.what()).find(expected), std::string::npos) << error.what();
      }
  };
  refused(cell({0, 360}, 0.5, 2), "one indenter per angle");
  refused(cell({0, 30}, 0.5, 2), "rigid disks that do not touch each other at delta-max");
  refused(cell({0, 180}, 0.5, 2, {true, true}), "at least one moving indenter");
  refused(cell({0, 180}, 3, 2), "delta-max = 3 mm");
  refused(cell({0, 60}, 0.5, 2, {}, wall()), "walls at least 90 degrees apart");
  refused(cell({0, 180}, 0.5, 2, {}, deformable_disk(rubber, INFINITY)),
          "a deformable indenter of radius inf");
  Material unphysical = rubber;
  unphysical.c1       = -1;
  refused(cell({0, 180}, 0.5, 2, {}, deformable_disk(unphysical, disk_radius)), "c1");
  Material stiffer = rubber;
  stiffer.c1 *= 10;
  stiffer.bulk_modulus *= 10;
  refused(cell({0, 180}, 0.5, 2, {}, deformable_disk(stiffer, disk_radius)),
          "a deformable indenter 10 x stiffer than the disk");
}
