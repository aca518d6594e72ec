// The rows of a curve file (stress_strain.csv of the DEM, the minimiser and
// the FE crystal): one writer for all three, which refuses to write a value
// that is not finite.
//
// A column has a name and a printf format ("%.9g" for a double, "%ld" for
// an integer count, "%s" for a word).  row() formats one line; a NaN or an
// infinity in any numeric column throws NumericalError naming the file, the
// column and the row's first value (the strain or time), so that no stage
// ever writes, and no later stage reads, a non-finite result.
#pragma once

#include <string>
#include <variant>
#include <vector>

namespace softcrystal
{
  class CurveRows
  {
  public:
    struct Column
    {
      std::string name;
      std::string format;
    };
    using Value = std::variant<double, long, std::string>;

    CurveRows(std::string file_name, std::vector<Column> columns);

    /// The header line, without a line break.
    std::string header() const;
    /// One line, without a line break; values in column order.
    std::string row(const std::vector<Value> &values) const;

  private:
    std::string         file_name_;
    std::vector<Column> columns_;
  };
} // namespace softcrystal
