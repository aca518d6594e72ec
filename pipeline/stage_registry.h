// The pipeline's stages as values, read from pipeline/stages.registry (the
// build turns it into the table behind stage_registry()).  A stage is its
// name, what it reads from the scene, the stages it consumes, who runs it
// under MPI and its `run`; the pipeline (pipeline.h), the report, `study`
// and the Output/stages parameter all walk this one list.
//
// A keyed stage's key is derived, never written by hand: the canonical text
// of every scene entry it reads (Scene::entries), the keys of the stages it
// consumes (keys chain: a new table row reruns the DEM), and the hash of
// its code (cmake/version.cmake).  Forgetting nothing is then structural: an
// entry added to a subsection a stage reads is in its key.
#pragma once

#include "pipeline/scene.h"
#include "pipeline/stages.h"

#include <mpi.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace softcrystal
{
  /// What a stage's `run` is given.
  struct StageContext
  {
    const Scene          &scene;
    std::filesystem::path out; ///< the run's output folder
    bool                  pictures = true;
    MPI_Comm              comm     = MPI_COMM_SELF;
    /// The run's flags that `when = option:<name>` stages ask for:
    /// "update-table", "convergence".
    std::map<std::string, bool> options;
  };

  /// What a stage's `run` did: `ran` false when it found its work done
  /// (the FE table with every row valid); the note for the stage summary.
  struct StageOutcome
  {
    bool        ran = true;
    std::string note;
  };

  using StageRun = StageOutcome (*)(const StageContext &, const std::filesystem::path &folder);

  enum class StageKind
  {
    keyed, ///< its own folder <out>/<name>, skipped while its key holds
    always ///< cheap, rerun by every run, writes where it says
  };

  struct StageDefinition
  {
    std::string name, title;
    StageKind   kind = StageKind::keyed;
    /// always | selected | with:<stage> | section:<name> | option:<name> |
    /// pair-law-beside:<stage> (stages.registry)
    std::string              when;
    std::vector<std::string> consumes;
    StageRanks               ranks  = StageRanks::root;
    bool                     curves = false; ///< writes stress_strain.csv and snapshots/
    std::vector<std::string> code;           ///< source globs beside the shared ones
    std::vector<std::string> reads;          ///< scene entries (see stages.registry)
    StageRun                 run = nullptr;
  };

  /// Every stage, in the order `softcrystal run` runs them.
  const std::vector<StageDefinition> &stage_registry();

  /// The stage called `name`; std::logic_error if there is none.
  const StageDefinition &find_stage(const std::string &name);

  /// The stages an Output/stages entry may list (when = selected).
  std::vector<std::string> selectable_stages();

  /// The stages that write stress-strain curves (the report's sections,
  /// `study`'s measures), in registry order.
  std::vector<std::string> curve_stages();

  /// Whether the scene and the run's options call for `stage`.
  bool stage_wanted(const StageDefinition &stage, const Scene &scene,
                    const std::map<std::string, bool> &options);

  /// The canonical text a keyed stage's key hashes: its reads, the keys of
  /// the stages it consumes (`keys` must hold them) and its code hash.
  std::string stage_inputs(const StageDefinition &stage, const Scene &scene,
                           const std::map<std::string, std::string> &keys);

  /// content_hash(stage_inputs(...)): the key of one keyed stage.
  std::string stage_key(const StageDefinition &stage, const Scene &scene,
                        const std::map<std::string, std::string> &keys);

  /// The key of every keyed stage of the registry for `scene` (wanted or
  /// not), each chained to the keys of what it consumes.
  std::map<std::string, std::string> stage_keys(const Scene &scene);

  /// The scene entries one `reads` item covers, as (path, value): a whole
  /// subsection, one entry, or the crystal's materials.  "table rows" is not
  /// an entry: it gives nothing here.  std::logic_error for an item that
  /// names nothing the scene declares.
  std::vector<std::pair<std::string, std::string>> entries_read(const std::string &item,
                                                                const Scene       &scene);
} // namespace softcrystal
