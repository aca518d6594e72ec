// The calibration of the multi-contact model's coupling saturation beta
// (issue #21; scene `Contact/coupling saturation = fe`), a step of the table
// stage: FE multi-contact cells of the crystal's contact kinds, fitted with
// NLopt like the pair laws.
//
// For each disk species the table's rule does not take rigid against the
// other species, and each kind of contact it has (a wall; a disk of either
// species, as a rigid disk where the rule takes that one rigid), two cells
// of fem/multi_contact_cell.h on one mesh: two opposite indenters (the
// pair; its curve fitted with the pair-law fit, fit/contact_fit.h) and four
// at 90 degrees.  The model (dem/multi_contact.h) with that pair law gives
// the four-indenter force F_model(delta; beta) at each overlap of the cell
// (only the cell's disk couples: each indenter's other load is the pair
// cell's mirror contact), and beta minimises
//
//   sum over the cells and their overlaps of (F_model / F_FE - 1)^2
//
// (NLopt, global then local, over log beta in [beta_min, beta_max]; one beta
// for the crystal, F0_p = beta E'_p t R_p per body).  Written beside the
// table as <table stem>-coupling.csv (atomically): the fit and each cell's
// error at it, with fe:<hash> of every input (materials, radii, plane,
// thickness, the cells' FE settings, kappa, the kernel frame); the curves
// in <table stem>-curves/<cell>-x2.csv and -x4.csv, each reused while its
// own hash holds (an interrupted stage resumes from the cells it finished).
// The DEM and the minimiser read beta from there (Scene::laws), and refuse a
// file missing or computed for other inputs.  Units: mm, N.
#pragma once

#include "dem/multi_contact.h"
#include "fem/multi_contact_cell.h"
#include "fit/contact_law.h"

#include <filesystem>
#include <string>
#include <vector>

namespace softcrystal
{
  struct Scene;

  /// One calibration cell: a disk and the kind of its four indenters.
  struct CouplingCellPlan
  {
    std::string              label; ///< e.g. rubber5.1-rigid2.7
    MultiContactCellSettings four;  ///< four indenters at 0, 90, 180, 270 degrees
    MultiContactCellSettings pair;  ///< the same, two at 0 and 180
    std::string              hash;  ///< of every input of its two curves
  };

  /// A cell's curves: the overlaps, the pair's force and the four's (each indenter's).
  struct CouplingCellCurves
  {
    std::string         label;
    std::vector<double> pair_overlap, pair_force;
    std::vector<double> four_overlap, four_force;
  };

  /// What the fit needs of a cell: the model of its disk and its FE forces.
  struct CouplingFitCell
  {
    std::string          label;
    PowerLawContact      law{1, 0, 1}; ///< the pair's fitted law
    MultiContactSettings model;        ///< the disk's compliance, t, kappa, frame, R
    std::vector<double>  overlap, four_force;
  };

  struct CouplingFitError
  {
    std::string label; ///< "all" for the whole fit
    double      rms_rel_error = 0, max_rel_error = 0;
    unsigned    points = 0;
  };

  struct CouplingCalibration
  {
    double                        beta = 0;
    std::vector<CouplingFitError> errors; ///< the whole fit first, then each cell
    std::string                   hash;   ///< of every input (fe:<hash> in the file)
    unsigned                      evaluations = 0;
    bool                          fitted_now  = false; ///< by this update, not read from the file
  };

  /// Bounds of beta, and the largest rms error the fit may have.
  struct CouplingFitOptions
  {
    double beta_min          = 0.02;
    double beta_max          = 50;
    double max_rms_rel_error = 0.05;
  };

  /// The four-indenter force of `cell`'s model at saturation beta, per
  /// overlap [N] (NumericalError where the model has no solution).
  std::vector<double> coupled_four_forces(const CouplingFitCell &cell, double beta);

  /// The least-squares beta over `cells`; NumericalError when the model
  /// cannot fit them within options.max_rms_rel_error.
  CouplingCalibration fit_coupling_saturation(const std::vector<CouplingFitCell> &cells,
                                              const CouplingFitOptions           &options = {});

  /// The cells the scene's crystal needs (no FE run) and the hash of all
  /// inputs of its calibration.
  std::vector<CouplingCellPlan> coupling_cell_plans(const Scene &scene);
  std::string                   coupling_calibration_hash(const Scene &scene);

  /// <table stem>-coupling.csv beside `table_file`.
  std::filesystem::path coupling_calibration_file(const std::filesystem::path &table_file);

  /// Brings the calibration file up to date (collective over MPI: each FE
  /// cell runs on all ranks, rank 0 writes); returns it and how many FE
  /// cells ran.  Throws NumericalError when a cell or the fit fails.
  CouplingCalibration update_coupling_calibration(const Scene                 &scene,
                                                  const std::filesystem::path &table_file,
                                                  unsigned                    &fe_runs);

  /// The scene's calibration from its file beside `table_file`; InputError
  /// when the file is missing, unreadable or computed for other inputs.
  CouplingCalibration read_coupling_calibration(const Scene                 &scene,
                                                const std::filesystem::path &table_file);
} // namespace softcrystal
