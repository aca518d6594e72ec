// Reading force-overlap curves (see curve.h).
#include "fit/curve.h"

#include "common/errors.h"
#include "common/files.h"

#include <algorithm>
#include <cmath>

namespace softcrystal
{
  ForceOverlapCurve read_curve(const std::filesystem::path &file)
  {
    return parse_curve(read_file(file), file.string());
  }

  ForceOverlapCurve parse_curve(const std::string &text, const std::string &where)
  {
    const std::string needed = "a CSV header with columns overlap_mm,force_N";
    if (trim(text).empty())
      throw InputError(where, "no header line", needed);
    const CsvRows csv            = parse_csv(text, where);
    const long    overlap_column = csv.column("overlap_mm");
    const long    force_column   = csv.column("force_N");
    if (overlap_column < 0 || force_column < 0)
      throw InputError(csv.header_where,
                       "header '" + csv.header_line + "' lacks overlap_mm or force_N", needed);
    ForceOverlapCurve curve;
    curve.origin = where;
    for (const auto &row : csv.rows)
      {
        curve.overlap_mm.push_back(
            parse_double(row.fields[overlap_column], row.where, "overlap_mm"));
        curve.force_N.push_back(parse_double(row.fields[force_column], row.where, "force_N"));
      }
    validate(curve);
    return curve;
  }

  void validate(const ForceOverlapCurve &curve)
  {
    for (std::size_t i = 0; i < curve.overlap_mm.size(); ++i)
      {
        const std::string point = curve.origin + ": point " + std::to_string(i + 1);
        const double      d     = curve.overlap_mm[i];
        const double      f     = curve.force_N[i];
        if (!std::isfinite(d) || d < 0)
          throw InputError(point, "overlap_mm = " + short_string(d), ">= 0 and finite");
        if (!std::isfinite(f) || f < 0)
          throw InputError(point, "force_N = " + short_string(f), ">= 0 and finite");
        if (i > 0 && !(d > curve.overlap_mm[i - 1]))
          throw InputError(point,
                           "overlap_mm = " + short_string(d) + " after " +
                               short_string(curve.overlap_mm[i - 1]),
                           "strictly increasing overlaps");
      }
  }
} // namespace softcrystal
