// The contact laws a crystal uses, looked up once from the contact table:
// one law per pair of species present and one per species against a wall.
// Only the kinds the crystal can have are looked up, so a table needs no
// rows for materials the scene does not use.
#pragma once

#include "dem/multi_contact.h"
#include "fit/contact_table.h"
#include "geometry/crystal.h"

#include <array>
#include <string>
#include <vector>

namespace softcrystal
{
  struct LawSet
  {
    using Law = PowerLawContact; ///< the contact law of the DEM (fit/contact_law.h)
    std::vector<Law>                  laws;
    std::vector<std::string>          labels;  ///< contact kind per law
    std::vector<std::string>          sources; ///< the table row's source
    std::array<std::array<int, 2>, 2> pair_law{{{0, 0}, {0, 0}}};
    std::array<int, 2>                wall_law{{0, 0}};
    /// The multi-contact model on top of the pair laws (off: the pair laws alone).
    MultiContactSettings multi_contact;

    static LawSet from_table(const ContactTable &table, const Crystal &crystal, Plane plane);

    /// One line naming the contact model in use (provenance, the report).
    std::string model_description() const
    {
      if (!multi_contact.enabled)
        return "pair: each contact its pair law at its own overlap";
      return "multi-contact: the pair laws coupled through each disk's rim compliance "
             "(dem/multi_contact.h), kappa = " +
             short_string(multi_contact.kappa) +
             (multi_contact.saturation > 0
                  ? ", coupling saturation " + short_string(multi_contact.saturation) +
                        (multi_contact.saturation_source.empty()
                             ? std::string()
                             : " " + multi_contact.saturation_source)
                  : std::string()) +
             ", kernel frame " +
             (multi_contact.frame == KernelFrame::centre ? "centre" : "opposite support") +
             ", reach " + short_string(multi_contact.reach) + " mm" + rigid_description();
    }
    /// The species the coupling takes rigid, if any.
    std::string rigid_description() const
    {
      std::string names;
      for (int s = 0; s < 2; ++s)
        if (multi_contact.rigid[s])
          names += (names.empty() ? "" : " and ") + multi_contact.species_name[s];
      return names.empty() ? std::string()
                           : ", " + names + " disks rigid (the table's rule: no couplings)";
    }

    const Law &pair(int species_a, int species_b) const
    {
      return laws[pair_law[species_a][species_b]];
    }
    const Law &wall(int species) const { return laws[wall_law[species]]; }
  };
} // namespace softcrystal
