// Reading, writing and looking up contact tables (see contact_table.h).
#include "fit/contact_table.h"

#include "common/files.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace softcrystal
{
  bool same_radius(const double a, const double b)
  {
    if (std::isinf(a) || std::isinf(b))
      return a == b;
    return std::abs(a - b) <= 1e-9 * std::max({1.0, std::abs(a), std::abs(b)});
  }

  ContactKind ContactKind::wall(const std::string &material, const double radius)
  {
    return {material, radius, wall_name, std::numeric_limits<double>::infinity()};
  }

  ContactKind ContactKind::pair(const std::string &material_a, const double radius_a,
                                const std::string &material_b, const double radius_b)
  {
    return ContactKind{material_a, radius_a, material_b, radius_b}.normalised();
  }

  ContactKind ContactKind::normalised() const
  {
    const bool a_is_wall = material_a == wall_name;
    const bool swap =
        a_is_wall ||
        (!is_wall() &&
         (material_a > material_b ||
          (material_a == material_b && radius_a > radius_b && !same_radius(radius_a, radius_b))));
    if (!swap)
      return *this;
    return {material_b, radius_b, material_a, radius_a};
  }

  bool ContactKind::same_as(const ContactKind &other) const
  {
    const ContactKind a = normalised();
    const ContactKind b = other.normalised();
    return a.material_a == b.material_a && a.material_b == b.material_b &&
           same_radius(a.radius_a, b.radius_a) && same_radius(a.radius_b, b.radius_b);
  }

  std::string ContactKind::label() const
  {
    const ContactKind  k = normalised();
    std::ostringstream out;
    out << k.material_a << ':' << k.radius_a << '-' << k.material_b;
    if (!k.is_wall())
      out << ':' << k.radius_b;
    return out.str();
  }

  bool ContactRow::fits(const Plane wanted_plane, const double wanted_thickness_mm) const
  {
    if (plane && *plane != wanted_plane)
      return false;
    if (thickness_mm && !same_radius(*thickness_mm, wanted_thickness_mm))
      return false;
    return true;
  }

  const char *ContactTable::header_line() { return "# softcrystal contact table, schema 1"; }

  const char *ContactTable::column_line()
  {
    return "material_a,radius_a_mm,material_b,radius_b_mm,k1,k2,alpha,"
           "delta_min_mm,delta_max_mm,rms_rel_error,plane,thickness_mm,source";
  }

  namespace
  {
    std::optional<double> optional_number(const std::string &field, const std::string &where,
                                          const std::string &name)
    {
      if (field.empty())
        return std::nullopt;
      return parse_double(field, where, name);
    }

    std::string optional_text(const std::optional<double> &value)
    {
      return value ? exact_string(*value) : "";
    }

    bool same_key(const ContactRow &a, const ContactRow &b)
    {
      const auto same_optional = [](const auto &x, const auto &y) {
        return x.has_value() == y.has_value() && (!x || *x == *y);
      };
      return a.kind.same_as(b.kind) && same_optional(a.plane, b.plane) &&
             same_optional(a.thickness_mm, b.thickness_mm);
    }

    /// Bounds of a table law's coefficients (see parse_row).
    constexpr double max_k1 = 1e10, max_k2 = 1e15;

    ContactRow parse_row(const std::string &line, const std::string &where)
    {
      const auto fields = split_csv_line(line);
      if (fields.size() != 13)
        throw InputError(where, "expected 13 columns, found " + std::to_string(fields.size()),
                         ContactTable::column_line());
      ContactRow row;
      row.kind.material_a = fields[0];
      row.kind.radius_a   = parse_double(fields[1], where, "radius_a_mm");
      row.kind.material_b = fields[2];
      row.kind.radius_b   = parse_double(fields[3], where, "radius_b_mm");
      if (row.kind.material_a.empty() || row.kind.material_b.empty())
        throw InputError(where, "empty material name", "a material or 'wall'");
      if (row.kind.material_a == ContactKind::wall_name)
        throw InputError(where, "material_a = wall", "a wall only as material_b");
      if (!(row.kind.radius_a > 0) || std::isinf(row.kind.radius_a))
        throw InputError(where, "radius_a_mm = " + fields[1], "> 0 and finite");
      if (row.kind.is_wall() != std::isinf(row.kind.radius_b) || !(row.kind.radius_b > 0))
        throw InputError(where, "radius_b_mm = " + fields[3],
                         "> 0 for a disk, inf for material_b = wall");
      const double k1    = parse_double(fields[4], where, "k1");
      const double k2    = parse_double(fields[5], where, "k2");
      const double alpha = parse_double(fields[6], where, "alpha");
      try
        {
          row.law = PowerLawContact(k1, k2, alpha);
        }
      catch (const InputError &e)
        {
          // Re-anchor the law's message at the file and line.
          throw InputError(where, e.what());
        }
      // Every stage reads its laws through here: a law that does not push
      // would let disks pass through each other (and the DEM divide by 0).
      // Stiffer than steel cylinders (line-contact stiffness ~ E t ~ 1e6
      // N/mm) by orders of magnitude is a unit slip, and overflows forces.
      if (!(k1 <= max_k1) || !(k2 <= max_k2))
        throw InputError(where, "k1 = " + fields[4] + ", k2 = " + fields[5],
                         "k1 <= " + short_string(max_k1) +
                             " N/mm and k2 <= " + short_string(max_k2) + " N/mm^alpha");
      if (!row.law.repels())
        throw InputError(where, "k1 = " + fields[4] + " and k2 = " + fields[5] + ": no repulsion",
                         "k1 > 0 or k2 > 0");
      row.delta_min_mm  = optional_number(fields[7], where, "delta_min_mm");
      row.delta_max_mm  = optional_number(fields[8], where, "delta_max_mm");
      row.rms_rel_error = optional_number(fields[9], where, "rms_rel_error");
      if (!fields[10].empty())
        row.plane = plane_from_string(fields[10], where);
      row.thickness_mm = optional_number(fields[11], where, "thickness_mm");
      if (row.thickness_mm && !(*row.thickness_mm > 0))
        throw InputError(where, "thickness_mm = " + fields[11], "> 0");
      if (row.delta_min_mm && row.delta_max_mm &&
          !(*row.delta_min_mm >= 0 && *row.delta_max_mm > *row.delta_min_mm))
        throw InputError(where, "delta range [" + fields[7] + ", " + fields[8] + "]",
                         "0 <= delta_min_mm < delta_max_mm");
      if (row.rms_rel_error && !(*row.rms_rel_error >= 0))
        throw InputError(where, "rms_rel_error = " + fields[9], ">= 0");
      row.source = fields[12];
      row.kind   = row.kind.normalised();
      return row;
    }
  } // namespace

  ContactTable ContactTable::read(const std::filesystem::path &path)
  {
    return parse(read_file(path), path.string());
  }

  ContactTable ContactTable::parse(const std::string &text, const std::string &where)
  {
    ContactTable       table;
    std::istringstream in(text);
    std::string        line;
    int                line_number  = 0;
    bool               seen_header  = false;
    bool               seen_columns = false;
    while (std::getline(in, line))
      {
        ++line_number;
        const std::string here    = where + ":" + std::to_string(line_number);
        const std::string content = trim(line);
        if (!seen_header)
          {
            if (content != header_line())
              throw InputError(here, "first line '" + content + "' is not the schema line",
                               header_line());
            seen_header = true;
            continue;
          }
        if (content.empty())
          continue;
        if (content[0] == '#')
          {
            // Comments are the rows' provenance: kept, where they stand.
            table.comments_.push_back({seen_columns, table.rows_.size(), line});
            continue;
          }
        if (!seen_columns)
          {
            if (content != column_line())
              throw InputError(here, "unexpected column header", column_line());
            seen_columns = true;
            continue;
          }
        ContactRow row = parse_row(content, here);
        for (const auto &existing : table.rows_)
          if (same_key(existing, row))
            throw InputError(here, "duplicate row for " + row.kind.label(),
                             "one row per contact kind, plane and thickness");
        table.rows_.push_back(std::move(row));
      }
    if (!seen_header)
      throw InputError(where, "empty table file", header_line());
    if (!seen_columns)
      throw InputError(where, "no column header", column_line());
    table.origin_ = where;
    return table;
  }

  std::string ContactTable::to_csv() const
  {
    std::ostringstream out;
    out << header_line() << '\n';
    const auto comments_at = [&](const bool after_columns, const std::size_t row) {
      for (const Comment &c : comments_)
        if (c.after_columns == after_columns && (!after_columns || c.before_row == row))
          out << c.text << '\n';
    };
    comments_at(false, 0);
    out << column_line() << '\n';
    for (std::size_t r = 0; r <= rows_.size(); ++r)
      {
        comments_at(true, r);
        if (r == rows_.size())
          break;
        const ContactRow  &row = rows_[r];
        const ContactKind &k   = row.kind;
        out << k.material_a << ',' << exact_string(k.radius_a) << ',' << k.material_b << ','
            << exact_string(k.radius_b) << ',' << exact_string(row.law.k1()) << ','
            << exact_string(row.law.k2()) << ',' << exact_string(row.law.alpha()) << ','
            << optional_text(row.delta_min_mm) << ',' << optional_text(row.delta_max_mm) << ','
            << optional_text(row.rms_rel_error) << ',' << (row.plane ? to_string(*row.plane) : "")
            << ',' << optional_text(row.thickness_mm) << ',' << row.source << '\n';
      }
    return out.str();
  }

  void ContactTable::write(const std::filesystem::path &path) const
  {
    write_file_atomically(path, to_csv());
  }

  void ContactTable::set_max_approximation_error(const double fraction)
  {
    if (!(fraction >= 0) || !std::isfinite(fraction))
      throw InputError(origin_, "max approximation error " + short_string(fraction),
                       ">= 0 and finite");
    max_approximation_error_ = fraction;
  }

  void ContactTable::add(const ContactRow &row)
  {
    ContactRow normal = row;
    normal.kind       = row.kind.normalised();
    for (const auto &existing : rows_)
      if (same_key(existing, normal))
        throw InputError(origin_, "duplicate row for " + normal.kind.label(),
                         "one row per contact kind, plane and thickness");
    rows_.push_back(normal);
  }

  void ContactTable::add_or_replace(const ContactRow &row)
  {
    ContactRow normal = row;
    normal.kind       = row.kind.normalised();
    for (auto &existing : rows_)
      if (same_key(existing, normal))
        {
          existing = normal;
          return;
        }
    rows_.push_back(normal);
  }

  std::optional<ContactRow> ContactTable::find(const ContactKind &kind, const Plane plane,
                                               const double thickness_mm) const
  {
    for (const auto &row : rows_)
      if (row.kind.same_as(kind) && row.fits(plane, thickness_mm))
        return row;
    return std::nullopt;
  }

  ContactRow ContactTable::lookup(const ContactKind &kind, const Plane plane,
                                  const double thickness_mm) const
  {
    if (auto row = find(kind, plane, thickness_mm))
      return *row;
    for (const auto &rule : rules_)
      if (auto row = rule(*this, kind, plane, thickness_mm))
        return *row;
    // Say why a same-kind row did not serve, if there is one.
    std::string reason = "no row for " + kind.label();
    for (const auto &row : rows_)
      if (row.kind.same_as(kind))
        reason = "row for " + kind.label() + " is for plane " +
                 (row.plane ? to_string(*row.plane) : "?") + ", thickness " +
                 (row.thickness_mm ? short_string(*row.thickness_mm) : "?") + " mm";
    throw InputError(origin_, reason,
                     "a row with plane " + to_string(plane) + ", thickness " +
                         short_string(thickness_mm) + " mm, or one a scaling rule can serve");
  }

  std::optional<ContactRow> wall_from_identical_pair(const ContactTable &table,
                                                     const ContactKind &kind, const Plane plane,
                                                     const double thickness_mm)
  {
    if (!kind.is_wall())
      return std::nullopt;
    const ContactKind pair_kind =
        ContactKind::pair(kind.material_a, kind.radius_a, kind.material_a, kind.radius_a);
    std::optional<ContactRow> pair;
    try
      {
        pair = table.lookup(pair_kind, plane, thickness_mm); // may itself be scaled
      }
    catch (const InputError &)
      {
        return std::nullopt;
      }
    ContactRow row = transformed_row(*pair, kind, 1.0, 0.5);
    row.source = "derived:wall(d)=pair(2d) from " + pair_kind.label() + " [" + pair->source + "]";
    return row;
  }
} // namespace softcrystal

namespace softcrystal
{
  namespace
  {
    /// The row scaled by s in size (F_new(d) = s F(d / s)).
    ContactRow scaled(const ContactRow &row, const ContactKind &kind, const double s)
    {
      return transformed_row(row, kind, s, s);
    }

    /// Radius of material_a's body over that of material_b's body, with
    /// both bodies named in a fixed order (a row may store them swapped).
    double ratio_in(const ContactKind &row, const ContactKind &wanted, double &radius_a)
    {
      const bool same_order = row.material_a == wanted.material_a &&
                              (row.material_a != row.material_b || row.radius_a <= row.radius_b);
      radius_a              = same_order ? row.radius_a : row.radius_b;
      const double radius_b = same_order ? row.radius_b : row.radius_a;
      return radius_b / radius_a;
    }

    bool same_materials(const ContactKind &a, const ContactKind &b)
    {
      return !a.is_wall() && !b.is_wall() &&
             ((a.material_a == b.material_a && a.material_b == b.material_b) ||
              (a.material_a == b.material_b && a.material_b == b.material_a));
    }
  } // namespace

  std::optional<ContactRow> similar_pair(const ContactTable &table, const ContactKind &kind,
                                         const Plane plane, const double thickness_mm)
  {
    if (kind.is_wall())
      return std::nullopt;
    const ContactKind         wanted       = kind.normalised();
    double                    wanted_a     = 0;
    const double              wanted_ratio = ratio_in(wanted, wanted, wanted_a);
    std::optional<ContactRow> best;
    double                    best_change = INFINITY;
    for (const auto &row : table.rows())
      {
        if (!same_materials(row.kind, wanted) || !row.fits(plane, thickness_mm))
          continue;
        double       row_a = 0;
        const double ratio = ratio_in(row.kind, wanted, row_a);
        if (std::abs(ratio - wanted_ratio) > 1e-9 * wanted_ratio)
          continue;
        const double s = wanted_a / row_a;
        if (std::abs(std::log(s)) < best_change)
          {
            best_change  = std::abs(std::log(s));
            best         = scaled(row, wanted, s);
            best->source = "scaled:similarity x" + short_string(s) + " from " + row.kind.label() +
                           " [" + row.source + "]";
          }
      }
    return best;
  }

  std::optional<ContactRow> nearest_ratio_pair(const ContactTable &table, const ContactKind &kind,
                                               const Plane plane, const double thickness_mm)
  {
    if (kind.is_wall())
      return std::nullopt;
    const ContactKind wanted       = kind.normalised();
    double            wanted_a     = 0;
    const double      wanted_ratio = ratio_in(wanted, wanted, wanted_a);
    const double      size         = std::max(wanted.radius_a, wanted.radius_b);
    struct Candidate
    {
      ContactRow row; // scaled to the wanted size
      double     ratio;
    };
    std::vector<Candidate> candidates;
    for (const auto &row : table.rows())
      {
        if (!same_materials(row.kind, wanted) || !row.fits(plane, thickness_mm))
          continue;
        double       row_a = 0;
        const double ratio = ratio_in(row.kind, wanted, row_a);
        const double s     = size / std::max(row.kind.radius_a, row.kind.radius_b);
        candidates.push_back({scaled(row, wanted, s), ratio});
      }
    std::sort(candidates.begin(), candidates.end(), [&](const Candidate &a, const Candidate &b) {
      return std::abs(a.ratio - wanted_ratio) < std::abs(b.ratio - wanted_ratio);
    });
    // Two distinct ratios are needed for an error estimate.
    const Candidate *other = nullptr;
    for (std::size_t k = 1; k < candidates.size() && !other; ++k)
      if (std::abs(candidates[k].ratio - candidates[0].ratio) > 1e-6)
        other = &candidates[k];
    if (candidates.empty() || !other)
      return std::nullopt;
    const Candidate &near  = candidates[0];
    const double     d     = 0.1 * size;
    const double     slope = std::abs(near.row.law.force(d) - other->row.law.force(d)) /
                         near.row.law.force(d) / std::abs(near.ratio - other->ratio);
    const double error = slope * std::abs(wanted_ratio - near.ratio);
    if (!(error <= table.max_approximation_error()))
      throw InputError(table.origin(),
                       "no row for " + wanted.label() +
                           "; the nearest-ratio approximation's "
                           "estimated error is " +
                           short_string(100 * error) + " %",
                       "at most Contact/max approximation error = " +
                           short_string(100 * table.max_approximation_error()) +
                           " %: compute the row with `softcrystal table SCENE`");
    ContactRow row = near.row;
    row.source     = "approx:nearest radius ratio " + short_string(near.ratio) + " (wanted " +
                 short_string(wanted_ratio) + ") scaled to " + short_string(size) +
                 " mm, est. error " + short_string(100 * error) + " % at d=0.1R [" +
                 near.row.source + "]";
    return row;
  }
} // namespace softcrystal

namespace softcrystal
{
  ContactRow transformed_row(const ContactRow &row, const ContactKind &kind,
                             const double force_factor, const double overlap_factor)
  {
    ContactRow   out   = row;
    const double alpha = row.law.alpha();
    out.kind           = kind.normalised();
    out.law =
        PowerLawContact(force_factor * row.law.k1() / overlap_factor,
                        force_factor * row.law.k2() * std::pow(overlap_factor, -alpha), alpha);
    if (row.delta_min_mm)
      out.delta_min_mm = *row.delta_min_mm * overlap_factor;
    if (row.delta_max_mm)
      out.delta_max_mm = *row.delta_max_mm * overlap_factor;
    return out;
  }
} // namespace softcrystal
