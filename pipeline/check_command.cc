// `softcrystal check SCENE.prm`: validates a scene and its contact table and
// prints what the scene is (particles, box, chi) and, for every contact kind
// it needs, whether the table holds a row (or a rule can serve one).
#include "pipeline/commands.h"
#include "common/files.h"
#include "pipeline/scene.h"

#include <filesystem>
#include <iomanip>
#include <iostream>

namespace softcrystal
{
  void add_check_command(CLI::App &app, Action &action)
  {
    auto *cmd = app.add_subcommand("check", "validate a scene and its table; print a summary");
    auto  scene_file = std::make_shared<std::string>();
    auto  print      = std::make_shared<bool>(false);
    cmd->add_option("scene", *scene_file, "scene .prm file");
    cmd->add_flag("--print-parameters", *print,
                  "print every scene parameter with its default and range");
    cmd->callback([&action, scene_file, print] {
      action = [scene_file, print] {
        if (*print)
          {
            std::cout << describe_scene_parameters();
            return 0;
          }
        if (scene_file->empty())
          throw InputError("check", "no scene file given", "softcrystal check SCENE.prm");
        const Scene   scene   = read_scene(*scene_file);
        const Crystal crystal = build_crystal(scene.crystal);
        std::cout << std::setprecision(6);
        std::cout << "scene: " << scene.name << " (" << scene.file.string() << ")\n";
        std::cout << "particles: " << crystal.disks.size() << " (" << crystal.count(Species::large)
                  << " large " << crystal.material[0] << " R=" << crystal.radius[0] << " mm, "
                  << crystal.count(Species::small) << " small " << crystal.material[1]
                  << " r=" << crystal.radius[1] << " mm)\n";
        std::cout << std::fixed << std::setprecision(2) << "box_mm: " << crystal.box.width << " x "
                  << crystal.box.height << '\n';
        std::cout << std::setprecision(4) << "chi: " << scene.crystal.chi() << '\n'
                  << "lattice_constant_mm: " << crystal.lattice_constant << '\n';
        std::cout.unsetf(std::ios::floatfield);
        std::cout << "plane: " << to_string(scene.contact.plane)
                  << ", thickness_mm: " << scene.crystal.thickness << '\n';
        const auto   kinds      = contact_kinds_needed(crystal);
        const bool   have_table = std::filesystem::exists(scene.contact.table);
        ContactTable table;
        if (have_table)
          table = scene.contact_table();
        std::cout << "table: " << scene.contact.table.string()
                  << (have_table ? "" : " (not there yet)") << '\n';
        std::cout << "contact kinds: " << kinds.size() << '\n';
        int missing = 0;
        for (const auto &kind : kinds)
          {
            std::cout << "contact " << kind.label() << ": ";
            try
              {
                if (!have_table)
                  throw InputError("", "no table");
                const auto stored = table.find(kind, scene.contact.plane, scene.crystal.thickness);
                const ContactRow row =
                    stored ? *stored
                           : table.lookup(kind, scene.contact.plane, scene.crystal.thickness);
                std::cout << (stored ? "in table (" : "served by a rule (") << row.source << ")\n";
              }
            catch (const InputError &)
              {
                ++missing;
                std::cout << "missing\n";
              }
          }
        std::cout << "missing rows: " << missing << '\n';
        return 0;
      };
    });
  }
} // namespace softcrystal
