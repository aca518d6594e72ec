// The coupling-saturation fit of the table stage (pipeline/coupling_calibration.h),
// in-process, on forces the model itself makes (the FE cells are the table
// command's tests):
//   - four-indenter forces computed with beta = 0.7 give back beta = 0.7,
//     the errors at it zero, the cells' rows listed;
//   - forces no saturation can give (twice the pair law's) are refused
//     with the best rms error, not returned;
//   - the linear limit: forces of the linear coupling drive beta to its upper bound.
#include "pipeline/coupling_calibration.h"

#include "common/errors.h"

#include <gtest/gtest.h>

#include <string>

using namespace softcrystal;

namespace
{
  /// A rubber-like disk R = 5.1, t = 9 under four indenters with a
  /// stiffening pair law, at overlaps to 0.15 R.
  CouplingFitCell cell_with(const std::string &label, const PowerLawContact &law)
  {
    CouplingFitCell cell;
    cell.label           = label;
    cell.law             = law;
    cell.model.enabled   = true;
    cell.model.disk      = {DiskCompliance{0.363, 0.49}, DiskCompliance{0.363, 0.49}};
    cell.model.thickness = 9;
    cell.model.radius    = {5.1, 5.1};
    for (int i = 1; i <= 8; ++i)
      cell.overlap.push_back(0.15 * 5.1 * i / 8);
    return cell;
  }
} // namespace

TEST(CouplingFit, RecoversTheSaturationThatMadeTheForces)
{
  std::vector<CouplingFitCell> cells = {cell_with("wall", PowerLawContact(1.38, 2.05, 1.85)),
                                        cell_with("rigid", PowerLawContact(1.09, 1.32, 1.62))};
  for (CouplingFitCell &cell : cells)
    cell.four_force = coupled_four_forces(cell, 0.7);
  EXPECT_GT(cells[0].four_force.back(), 1.2 * cells[0].law.force(cells[0].overlap.back()))
      << "the four carry more than the pair law";
  const CouplingCalibration c = fit_coupling_saturation(cells);
  EXPECT_NEAR(c.beta, 0.7, 1e-5);
  ASSERT_EQ(c.errors.size(), 3u);
  EXPECT_EQ(c.errors[0].label, "all");
  EXPECT_EQ(c.errors[1].label, "wall");
  EXPECT_EQ(c.errors[0].points, 16u);
  EXPECT_LT(c.errors[0].max_rel_error, 1e-6);
  EXPECT_GT(c.evaluations, 10u);
}

TEST(CouplingFit, RefusesForcesTheSaturatedCouplingCannotGive)
{
  CouplingFitCell cell = cell_with("wall", PowerLawContact(1.38, 2.05, 1.85));
  for (const double d : cell.overlap)
    cell.four_force.push_back(2 * cell.law.force(d));
  try
    {
      fit_coupling_saturation({cell});
      FAIL() << "twice the pair law was fitted";
    }
  catch (const NumericalError &error)
    {
      EXPECT_NE(std::string(error.what()).find("rms at best"), std::string::npos) << error.what();
    }
}

TEST(CouplingFit, TheLinearCouplingsForcesDriveBetaToItsUpperBound)
{
  CouplingFitCell cell = cell_with("rigid", PowerLawContact(1.09, 1.32, 1.62));
  cell.four_force      = coupled_four_forces(cell, 0); // 0: no saturation
  const CouplingFitOptions  options;
  const CouplingCalibration c = fit_coupling_saturation({cell}, options);
  EXPECT_GT(c.beta, 0.5 * options.beta_max);
  EXPECT_LT(c.errors[0].max_rel_error, 2e-3);
}
