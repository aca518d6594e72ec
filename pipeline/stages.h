// The staged pipeline of `softcrystal run` (DESIGN.md): each stage reads
// files and settings, writes a folder, and is skipped when its inputs have
// not changed.
//
// A stage's key is a content hash of exactly what it reads: the scene
// settings it uses (not the whole file, so changing the loading rate reruns
// the DEM but not the minimiser), the contact-table rows it uses, and the
// code version; stage_registry.h derives it from the stage's definition.  A stage writes into <out>/<stage>.partial/ and renames it
// to <out>/<stage>/ only when done, with its key in <stage>/stage.key and
// the hashes of its result files in <stage>/stage.files: an
// interrupted run leaves no folder that looks finished, and the next run
// resumes at the first stage whose key is missing or different or whose
// result files are missing or changed.
#pragma once

#include "common/output_lock.h"
#include "pipeline/scene.h"

#include <mpi.h>

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace softcrystal
{
  /// The table rows the scene's crystal uses, with their sources (the
  /// "table rows" a stage reads, stage_registry.h).
  std::string table_stage_inputs(const Scene &scene);

  struct StageReport
  {
    std::string name;
    bool        ran     = false;
    double      seconds = 0;
    std::string note;
  };

  /// "<content hash> <relative path>" of every file under a stage folder
  /// (less stage.key and stage.files), by path: stage.files, written with
  /// the key, so that a stage is trusted only while its results are intact.
  std::string result_listing(const std::filesystem::path &folder);

  /// The number after "key:" in a stage's timing.txt (NaN if absent).
  double timing_value(const std::filesystem::path &timing_file, const std::string &key);

  /// Who runs a stage under mpirun: every rank of the communicator (the
  /// FE solvers), or its rank 0 alone (DEM, minimiser) while the others wait.
  enum class StageRanks
  {
    all,
    root
  };

  /// Runs `work(folder)` into <out>/<name>.partial and renames it into
  /// place, unless <out>/<name>/stage.key holds `key` already.  Collective
  /// over `comm`: rank 0 keeps the folders; an error on one rank ends the
  /// stage on all (the others throw PeerFailure).
  StageReport run_stage(const std::string &name, const std::filesystem::path &out,
                        const std::string                                        &key,
                        const std::function<void(const std::filesystem::path &)> &work,
                        MPI_Comm comm = MPI_COMM_SELF, StageRanks ranks = StageRanks::root);

  /// `work()` on rank 0 of `comm` alone, the other ranks waiting; an error
  /// there is rethrown on rank 0 and ends the others with PeerFailure.
  void on_root(MPI_Comm comm, const std::function<void()> &work);

  /// The output folder's lock (common/output_lock.h), taken by rank 0 of
  /// `comm`, which does the writing; the other ranks hold nothing.  A refusal
  /// on rank 0 ends the others with PeerFailure.
  std::unique_ptr<OutputLock> lock_on_root(MPI_Comm comm, const std::filesystem::path &folder);

  /// `work()` on every rank of `comm`; an error on any rank is rethrown
  /// there and ends the others with PeerFailure (no rank is left waiting).
  void on_every_rank(MPI_Comm comm, const std::function<void()> &work);
} // namespace softcrystal
