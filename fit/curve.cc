// Reading force-overlap curves (see curve.h).
#include "curve.h"

#include "common/errors.h"
#include "common/files.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace softcrystal
{
  ForceOverlapCurve read_curve(const std::filesystem::path &file)
  {
    return parse_curve(read_file(file), file.string());
  }

  ForceOverlapCurve parse_curve(const std::string &text, const std::string &where)
  {
    ForceOverlapCurve  curve;
    curve.origin = where;
    std::istringstream in(text);
    std::string        line;
    int                line_number = 0;
    long               overlap_column = -1, force_column = -1;
    std::size_t        columns = 0;
    while (std::getline(in, line))
      {
        ++line_number;
        const std::string content = trim(line);
        if (content.empty() || content[0] == '#')
          continue;
        const auto        fields = split_csv_line(content);
        const std::string here   = where + ":" + std::to_string(line_number);
        if (overlap_column < 0)
          {
            for (std::size_t i = 0; i < fields.size(); ++i)
              {
                if (fields[i] == "overlap_mm")
                  overlap_column = static_cast<long>(i);
                if (fields[i] == "force_N")
                  force_column = static_cast<long>(i);
              }
            if (overlap_column < 0 || force_column < 0)
              throw InputError(here, "header '" + content +
                                       "' lacks overlap_mm or force_N",
                               "a CSV header with columns overlap_mm,force_N");
            columns = fields.size();
            continue;
          }
        if (fields.size() != columns)
          throw InputError(here,
                           std::to_string(fields.size()) + " columns, header has " +
                             std::to_string(columns));
        const double d = parse_double(fields[overlap_column], here, "overlap_mm");
        const double f = parse_double(fields[force_column], here, "force_N");
        curve.overlap_mm.push_back(d);
        curve.force_N.push_back(f);
      }
    if (overlap_column < 0)
      throw InputError(where, "no header line",
                       "a CSV header with columns overlap_mm,force_N");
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
          throw InputError(point, "overlap_mm = " + short_string(d),
                           ">= 0 and finite");
        if (!std::isfinite(f) || f < 0)
          throw InputError(point, "force_N = " + short_string(f),
                           ">= 0 and finite");
        if (i > 0 && !(d > curve.overlap_mm[i - 1]))
          throw InputError(point,
                           "overlap_mm = " + short_string(d) +
                             " after " + short_string(curve.overlap_mm[i - 1]),
                           "strictly increasing overlaps");
      }
  }
} // namespace softcrystal
