// Stage comparison: the FE crystal's stress-strain curve against the DEM's
// and the minimiser's, from their folders (comparison.h).
#include "pipeline/comparison.h"
#include "pipeline/stage_registry.h"

namespace softcrystal
{
  StageOutcome run_comparison_stage(const StageContext &context, const std::filesystem::path &)
  {
    std::set<std::string> wanted;
    for (const StageDefinition &stage : stage_registry())
      if (stage_wanted(stage, context.scene, context.options))
        wanted.insert(stage.name);
    write_comparison(context.out, wanted, context.pictures);
    return {};
  }
} // namespace softcrystal
