// Looking up the laws of a crystal (see contact_laws.h).
#include "dem/contact_laws.h"

namespace softcrystal
{
  LawSet LawSet::from_table(const ContactTable &table, const Crystal &crystal, const Plane plane)
  {
    LawSet     set;
    const auto add = [&](const ContactKind &kind) {
      for (std::size_t i = 0; i < set.labels.size(); ++i)
        if (set.labels[i] == kind.label())
          return static_cast<int>(i);
      const ContactRow row = table.lookup(kind, plane, crystal.thickness);
      set.laws.push_back(row.law);
      set.labels.push_back(kind.label());
      set.sources.push_back(row.source);
      return static_cast<int>(set.laws.size() - 1);
    };
    std::vector<int> present;
    for (const int s : {0, 1})
      if (crystal.count(static_cast<Species>(s)) > 0)
        present.push_back(s);
    for (const int a : present)
      {
        for (const int b : present)
          set.pair_law[a][b] = add(ContactKind::pair(crystal.material[a], crystal.radius[a],
                                                     crystal.material[b], crystal.radius[b]));
        set.wall_law[a] = add(ContactKind::wall(crystal.material[a], crystal.radius[a]));
      }
    return set;
  }
} // namespace softcrystal
