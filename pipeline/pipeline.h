// One scene through the pipeline (`softcrystal run`, and each scene of a
// study): FE table -> table rows -> DEM and/or minimiser -> report, each
// stage skipped when its inputs are unchanged (stages.h).
#pragma once

#include "pipeline/scene.h"
#include "pipeline/stages.h"

#include <mpi.h>

#include <filesystem>
#include <vector>

namespace softcrystal
{
  struct PipelineOptions
  {
    bool pictures     = true;
    bool update_table = true;  ///< false: the FE table stage ran already (studies)
    bool announce     = true;  ///< a line per stage on stdout
    bool convergence  = false; ///< also measure error against run time (convergence.h)
    /// The ranks that run this scene: the FE stages on all of them, the
    /// rest on its rank 0 (`mpirun softcrystal run`: MPI_COMM_WORLD; each
    /// scene of a study: its own rank, MPI_COMM_SELF).
    MPI_Comm comm = MPI_COMM_WORLD;
  };

  /// Runs the scene into `out`; returns what each stage did.
  std::vector<StageReport> run_pipeline(const Scene &scene, const std::filesystem::path &out,
                                        const PipelineOptions &options);
} // namespace softcrystal
