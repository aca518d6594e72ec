// The contact table: one fitted law f = k1 d + k2 d^alpha per contact kind.
//
// File format (CSV, N and mm):
//   # softcrystal contact table, schema 1
//   material_a,radius_a_mm,material_b,radius_b_mm,k1,k2,alpha,delta_min_mm,
//   delta_max_mm,rms_rel_error,plane,thickness_mm,source
// A wall is material_b = wall, radius_b_mm = inf.  delta_min/max, rms,
// plane and thickness may be empty (published rows: not recorded).  Rows
// are compared by the force they give at given overlaps, never by k1 alone:
// a 2D contact has no finite initial stiffness, so k1 depends on the range.
//
// Lookup is symmetric in (a, b).  A missed lookup may be served by a
// documented rule (see ScalingRule); otherwise it throws an InputError that
// names the pair and the table file.
#pragma once

#include "common/plane.h"
#include "fit/contact_law.h"

#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace softcrystal
{
  /// A contact kind: two (material, radius) bodies, or one body and a wall.
  struct ContactKind
  {
    std::string material_a;
    double      radius_a = 0;
    std::string material_b;
    double      radius_b = 0;

    static constexpr const char *wall_name = "wall";

    static ContactKind wall(const std::string &material, double radius);
    static ContactKind pair(const std::string &material_a, double radius_a,
                            const std::string &material_b, double radius_b);

    bool is_wall() const { return material_b == wall_name; }
    /// (a, b) in a canonical order: wall last, else by (material, radius).
    ContactKind normalised() const;
    bool        same_as(const ContactKind &other) const;
    /// "rubber:5.1-ptfe:2.7" or "rubber:5.1-wall".
    std::string label() const;
  };

  struct ContactRow
  {
    ContactKind           kind;
    PowerLawContact       law{1, 0, 1}; ///< set by whoever makes the row
    std::optional<double> delta_min_mm;
    std::optional<double> delta_max_mm;
    std::optional<double> rms_rel_error;
    std::optional<Plane>  plane;
    std::optional<double> thickness_mm;
    std::string           source;

    /// Plane and thickness agree with a request (an unrecorded one agrees).
    bool fits(Plane wanted_plane, double wanted_thickness_mm) const;
  };

  class ContactTable;

  /// The row of `kind` whose force is F(d) = force_factor F_row(d / overlap_factor):
  /// k1 f / o, k2 f o^-alpha, same alpha, overlap range times o.  Every exact
  /// rule is one: size similarity (f = o = s), a wall from identical disks
  /// (f = 1, o = 1/2), identical disks from a wall (f = 1, o = 2), a
  /// material of the same K/c1 (f = c1 ratio, o = 1).
  ContactRow transformed_row(const ContactRow &row, const ContactKind &kind, double force_factor,
                             double overlap_factor);

  /// A rule that serves a row the table does not hold, from rows it does.
  using ScalingRule = std::function<std::optional<ContactRow>(const ContactTable &,
                                                              const ContactKind &, Plane, double)>;

  /// Exact for frictionless identical disks: F_wall(d) = F_pair(2 d), so a
  /// wall row follows from the row of two disks like this one:
  /// k1_wall = 2 k1, k2_wall = 2^alpha k2, same alpha, range halved.
  std::optional<ContactRow> wall_from_identical_pair(const ContactTable &, const ContactKind &,
                                                     Plane, double);

  /// Exact in the continuum: for the same materials and the same radius
  /// ratio, F(d) = c1 t R g(d / R), so a row at radius R_row serves radius
  /// R = s R_row as F_new(d) = s F_row(d / s): k1 unchanged,
  /// k2_new = k2 s^(1 - alpha), overlap range times s.  Of several rows the
  /// one needing the smallest scale change serves.
  std::optional<ContactRow> similar_pair(const ContactTable &, const ContactKind &, Plane, double);

  /// An approximation, for pairs of the same materials whose radius ratio
  /// has no row: the row with the nearest ratio, scaled by similarity to
  /// the larger radius.  Its error is estimated from how much the force at
  /// d = 0.1 R changes between the two rows of different ratios nearest to
  /// the wanted one (linear in the ratio), and written into `source`
  /// ("approx: ... est. error X %").  No estimate (a single ratio): no row.
  /// An estimate above the table's max_approximation_error() throws
  /// InputError naming it and `softcrystal table`, which computes the row.
  std::optional<ContactRow> nearest_ratio_pair(const ContactTable &, const ContactKind &, Plane,
                                               double);

  class ContactTable
  {
  public:
    static constexpr int schema_version = 1;
    static const char   *header_line();
    static const char   *column_line();

    ContactTable() = default;

    /// Reads and validates a table file; errors name file and line.
    static ContactTable read(const std::filesystem::path &path);
    /// Parses table text; `where` names it in errors.
    static ContactTable parse(const std::string &text, const std::string &where);

    /// The file text: schema line, the comments read with the table where
    /// they stood, the column line and the rows.
    std::string to_csv() const;
    /// Atomic write (temp file + rename).
    void write(const std::filesystem::path &path) const;

    /// Adds a row; throws on a duplicate (same kind, plane and thickness).
    void add(const ContactRow &row);
    /// Replaces the row of the same key, or adds it.
    void add_or_replace(const ContactRow &row);

    const std::vector<ContactRow> &rows() const { return rows_; }
    const std::string             &origin() const { return origin_; }

    /// The stored row for this kind, plane and thickness, if any.
    std::optional<ContactRow> find(const ContactKind &kind, Plane plane, double thickness_mm) const;

    /// find(), then the scaling rules; throws InputError on a miss.
    ContactRow lookup(const ContactKind &kind, Plane plane, double thickness_mm) const;

    /// Rules tried in order by lookup() (default: wall_from_identical_pair,
    /// similar_pair, nearest_ratio_pair).
    void set_rules(std::vector<ScalingRule> rules) { rules_ = std::move(rules); }

    /// The largest estimated error an approximation (nearest_ratio_pair) may
    /// have; above it that rule refuses with InputError.
    void   set_max_approximation_error(double fraction);
    double max_approximation_error() const { return max_approximation_error_; }

  private:
    /// A comment line of the file, rewritten where it stood.
    struct Comment
    {
      bool        after_columns = false; ///< below the column line
      std::size_t before_row    = 0;     ///< the row it precedes (rows_.size(): last)
      std::string text;
    };

    std::vector<ContactRow>  rows_;
    std::vector<Comment>     comments_;
    std::string              origin_                  = "(in memory)";
    double                   max_approximation_error_ = 0.03;
    std::vector<ScalingRule> rules_ = {wall_from_identical_pair, similar_pair, nearest_ratio_pair};
  };

  /// Equal radii up to rounding in the file (relative 1e-9).
  bool same_radius(double a, double b);
} // namespace softcrystal
