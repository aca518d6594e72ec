// The registry's queries and the derived stage keys (see stage_registry.h;
// the table itself is generated from pipeline/stages.registry).
#include "pipeline/stage_registry.h"

#include "common/files.h"
#include "common/version.h"

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace softcrystal
{
  const StageDefinition &find_stage(const std::string &name)
  {
    for (const StageDefinition &stage : stage_registry())
      if (stage.name == name)
        return stage;
    throw std::logic_error("no stage '" + name + "' in pipeline/stages.registry");
  }

  std::vector<std::string> selectable_stages()
  {
    std::vector<std::string> names;
    for (const StageDefinition &stage : stage_registry())
      if (stage.when == "selected")
        names.push_back(stage.name);
    return names;
  }

  std::vector<std::string> curve_stages()
  {
    std::vector<std::string> names;
    for (const StageDefinition &stage : stage_registry())
      if (stage.curves)
        names.push_back(stage.name);
    return names;
  }

  bool stage_wanted(const StageDefinition &stage, const Scene &scene,
                    const std::map<std::string, bool> &options)
  {
    const auto selected = [&](const std::string &name) {
      return scene.output.stages.count(name) > 0;
    };
    if (stage.when == "always")
      return true;
    if (stage.when == "selected")
      return selected(stage.name);
    if (stage.when.rfind("with:", 0) == 0)
      return selected(stage.when.substr(5));
    if (stage.when.rfind("pair-law-beside:", 0) == 0)
      return scene.contact.model != ContactModel::pair && selected("fe-crystal") &&
             stage_wanted(find_stage(stage.when.substr(16)), scene, options);
    if (stage.when.rfind("section:", 0) == 0)
      return scene.sections.count(stage.when.substr(8)) > 0;
    if (stage.when.rfind("option:", 0) == 0)
      {
        const auto option = options.find(stage.when.substr(7));
        if (option == options.end())
          throw std::logic_error("stage " + stage.name + ": no run option '" + stage.when + "'");
        return option->second;
      }
    throw std::logic_error("stage " + stage.name + ": unknown when '" + stage.when + "'");
  }

  std::vector<std::pair<std::string, std::string>> entries_read(const std::string &item,
                                                                const Scene       &scene)
  {
    std::vector<std::pair<std::string, std::string>> entries;
    const auto                                       under = [&](const std::string &prefix) {
      for (const auto &entry : scene.entries)
        if (entry.first.rfind(prefix, 0) == 0)
          entries.push_back(entry);
    };
    if (item == "table rows")
      return entries;
    if (item == "Materials")
      {
        // Only the crystal's two materials: editing an unused one of the
        // library reruns nothing.
        for (const std::string &name : {scene.crystal.large_material, scene.crystal.small_material})
          under("Materials/" + name + "/");
        return entries;
      }
    for (const auto &entry : scene.entries)
      if (entry.first == item)
        entries.push_back(entry);
    if (entries.empty())
      under(item + "/");
    if (entries.empty())
      throw std::logic_error("stage reads '" + item + "', which the scene does not declare");
    return entries;
  }

  std::string stage_inputs(const StageDefinition &stage, const Scene &scene,
                           const std::map<std::string, std::string> &keys)
  {
    std::ostringstream out;
    out << "stage " << stage.name << '\n';
    for (const std::string &item : stage.reads)
      {
        if (item == "table rows")
          out << table_stage_inputs(scene);
        for (const auto &[path, value] : entries_read(item, scene))
          out << path << " = " << value << '\n';
      }
    for (const std::string &consumed : stage.consumes)
      {
        const auto key = keys.find(consumed);
        if (key == keys.end())
          throw std::logic_error("stage " + stage.name + " consumes " + consumed +
                                 ", which has no key before it");
        out << "consumes " << consumed << ' ' << key->second << '\n';
      }
    if (!stage.code.empty())
      out << "code " << stage_code_version(stage.name) << '\n';
    return out.str();
  }

  std::string stage_key(const StageDefinition &stage, const Scene &scene,
                        const std::map<std::string, std::string> &keys)
  {
    return content_hash(stage_inputs(stage, scene, keys));
  }

  std::map<std::string, std::string> stage_keys(const Scene &scene)
  {
    std::map<std::string, std::string> keys;
    for (const StageDefinition &stage : stage_registry())
      if (stage.kind == StageKind::keyed)
        keys[stage.name] = stage_key(stage, scene, keys);
    return keys;
  }
} // namespace softcrystal
