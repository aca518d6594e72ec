// File helpers shared by every stage: atomic writes, content hashes, CSV.
//
// Files that another stage reads are written to a temporary file beside the
// target and renamed into place, so a reader (or a resumed run) never sees a
// half-written file.  Content hashes (64-bit FNV-1a, hex) key the stage cache.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace softcrystal
{
  /// Writes `content` to `path` atomically (temp file + fsync + rename).
  /// Creates missing parent folders. Throws InputError if the folder is not
  /// writable.
  void write_file_atomically(const std::filesystem::path &path, std::string_view content);

  /// Reads a whole text file, less a leading UTF-8 byte-order mark; throws
  /// InputError naming the path for a directory, a missing or unreadable file.
  std::string read_file(const std::filesystem::path &path);

  /// 64-bit FNV-1a hash of the bytes, as 16 hex digits.
  std::string content_hash(std::string_view bytes);

  /// Incremental hash for several inputs (file contents, settings, version).
  class Hasher
  {
  public:
    Hasher     &add(std::string_view bytes);
    Hasher     &add(double value);
    std::string hex() const;

  private:
    std::uint64_t state_ = 1469598103934665603ULL;
  };

  /// Splits one CSV line on commas (no quoting: our files never need it).
  std::vector<std::string> split_csv_line(const std::string &line);

  /// A CSV file with a header line: blank lines and lines starting with '#'
  /// are skipped; every row has the header's number of fields.
  struct CsvRows
  {
    struct Row
    {
      std::string              where; ///< "<file>:<line>", for errors
      std::vector<std::string> fields;
    };
    std::string              header_where;
    std::string              header_line;
    std::vector<std::string> header;
    std::vector<Row>         rows;

    /// Index of a column, or -1.
    long column(const std::string &name) const;
  };

  /// Throws InputError (with file and line) for a missing header or a row
  /// with the wrong number of fields.
  CsvRows parse_csv(const std::string &text, const std::string &where);

  /// Trims white space at both ends.
  std::string trim(std::string_view text);

  /// Parses a whole field as a double (accepts inf); throws InputError with
  /// `where` and the field's name if it is not a number.
  double parse_double(const std::string &field, const std::string &where, const std::string &name);
} // namespace softcrystal
