// One writer for the curve files' rows (see curve_rows.h).
#include "common/curve_rows.h"

#include "common/errors.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace softcrystal
{
  CurveRows::CurveRows(std::string file_name, std::vector<Column> columns)
    : file_name_(std::move(file_name))
    , columns_(std::move(columns))
  {
  }

  std::string CurveRows::header() const
  {
    std::string line;
    for (const Column &c : columns_)
      line += (line.empty() ? "" : ",") + c.name;
    return line;
  }

  std::string CurveRows::row(const std::vector<Value> &values) const
  {
    if (values.size() != columns_.size())
      throw std::logic_error(file_name_ + ": " + std::to_string(values.size()) + " values for " +
                             std::to_string(columns_.size()) + " columns");
    std::string line;
    char        cell[64];
    for (std::size_t k = 0; k < values.size(); ++k)
      {
        const char *format = columns_[k].format.c_str();
        if (const double *number = std::get_if<double>(&values[k]))
          {
            if (!std::isfinite(*number))
              {
                const double *first = std::get_if<double>(&values[0]);
                throw NumericalError(file_name_ + ": " + columns_[k].name + " = " +
                                     short_string(*number) + " at " + columns_[0].name + " = " +
                                     (first ? short_string(*first) : std::string("?")) +
                                     " (not finite: nothing written)");
              }
            std::snprintf(cell, sizeof cell, format, *number);
          }
        else if (const long *count = std::get_if<long>(&values[k]))
          std::snprintf(cell, sizeof cell, format, *count);
        else
          std::snprintf(cell, sizeof cell, format, std::get<std::string>(values[k]).c_str());
        line += (k == 0 ? "" : ",") + std::string(cell);
      }
    return line;
  }
} // namespace softcrystal
