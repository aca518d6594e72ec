// Implementation of the shared file helpers (see files.h).
#include "common/files.h"

#include "common/errors.h"
#include "common/version.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <unistd.h>
#include <fcntl.h>
#include <sys/stat.h>

namespace softcrystal
{
  extern const char *const code_version_text;    // version.cc, generated per build
  extern const char *const stage_code_text[][2]; // {stage, hash}..., {nullptr, nullptr}

  void write_file_atomically(const std::filesystem::path &path, const std::string_view content)
  {
    namespace fs           = std::filesystem;
    const fs::path  folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec)
      throw InputError(folder.string(), "cannot create output folder: " + ec.message(),
                       "a writable folder");

    // A unique temp name in the same folder keeps the rename atomic.
    std::string temp = (folder / ("." + path.filename().string() + ".tmp.XXXXXX")).string();
    const int   fd   = mkstemp(temp.data());
    if (fd < 0)
      throw InputError(folder.string(), std::string("cannot write: ") + std::strerror(errno),
                       "a writable folder");
    std::size_t written = 0;
    while (written < content.size())
      {
        const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
        if (n < 0)
          {
            const std::string reason = std::strerror(errno);
            ::close(fd);
            ::unlink(temp.c_str());
            throw InputError(path.string(), "write failed: " + reason);
          }
        written += static_cast<std::size_t>(n);
      }
    ::fsync(fd);
    ::fchmod(fd, 0644);
    ::close(fd);
    if (std::rename(temp.c_str(), path.c_str()) != 0)
      {
        const std::string reason = std::strerror(errno);
        ::unlink(temp.c_str());
        throw InputError(path.string(), "rename failed: " + reason);
      }
  }

  std::string read_file(const std::filesystem::path &path)
  {
    std::error_code error;
    if (std::filesystem::is_directory(path, error))
      throw InputError(path.string(), "is a directory", "a file");
    if (!std::filesystem::exists(path, error))
      throw InputError(path.string(), "no such file", "an existing, readable file");
    std::ifstream in(path, std::ios::binary);
    if (!in)
      throw InputError(path.string(), "cannot open file", "a readable file");
    std::ostringstream buffer;
    buffer << in.rdbuf();
    if (in.bad())
      throw InputError(path.string(), "read failed", "a readable file");
    std::string text = buffer.str();
    // A UTF-8 byte-order mark (editors on some systems write one) is not
    // part of the text: every reader of scenes, tables and curves gets the
    // same bytes with or without it.
    static constexpr std::string_view bom = "\xEF\xBB\xBF";
    if (text.compare(0, bom.size(), bom) == 0)
      text.erase(0, bom.size());
    return text;
  }

  Hasher &Hasher::add(const std::string_view bytes)
  {
    for (const unsigned char c : bytes)
      {
        state_ ^= c;
        state_ *= 1099511628211ULL;
      }
    // A separator so that ("ab","c") and ("a","bc") differ.
    state_ ^= 0xff;
    state_ *= 1099511628211ULL;
    return *this;
  }

  Hasher &Hasher::add(const double value) { return add(exact_string(value)); }

  std::string Hasher::hex() const
  {
    char text[17];
    std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(state_));
    return text;
  }

  std::string content_hash(const std::string_view bytes) { return Hasher().add(bytes).hex(); }

  std::vector<std::string> split_csv_line(const std::string &line)
  {
    std::vector<std::string> fields;
    std::string              field;
    for (const char c : line)
      {
        if (c == ',')
          {
            fields.push_back(trim(field));
            field.clear();
          }
        else if (c != '\r')
          field += c;
      }
    fields.push_back(trim(field));
    return fields;
  }

  long CsvRows::column(const std::string &name) const
  {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name)
        return static_cast<long>(i);
    return -1;
  }

  CsvRows parse_csv(const std::string &text, const std::string &where)
  {
    CsvRows            csv;
    std::istringstream in(text);
    std::string        line;
    int                line_number = 0;
    bool               have_header = false;
    while (std::getline(in, line))
      {
        ++line_number;
        const std::string content = trim(line);
        if (content.empty() || content[0] == '#')
          continue;
        const std::string here   = where + ":" + std::to_string(line_number);
        auto              fields = split_csv_line(content);
        if (!have_header)
          {
            csv.header       = std::move(fields);
            csv.header_line  = content;
            csv.header_where = here;
            have_header      = true;
            continue;
          }
        if (fields.size() != csv.header.size())
          throw InputError(here, std::to_string(fields.size()) + " columns, header has " +
                                     std::to_string(csv.header.size()));
        csv.rows.push_back({here, std::move(fields)});
      }
    if (!have_header)
      throw InputError(where, "no header line", "a CSV file with a header line");
    return csv;
  }

  std::string trim(const std::string_view text)
  {
    const auto first = text.find_first_not_of(" \t\r\n");
    if (first == std::string_view::npos)
      return "";
    const auto last = text.find_last_not_of(" \t\r\n");
    return std::string(text.substr(first, last - first + 1));
  }

  double parse_double(const std::string &field, const std::string &where, const std::string &name)
  {
    double      value = 0;
    const char *begin = field.data();
    const char *end   = field.data() + field.size();
    if (!field.empty() && *begin == '+')
      ++begin;
    const auto result = std::from_chars(begin, end, value);
    if (field.empty() || result.ec != std::errc() || result.ptr != end)
      throw InputError(where, name + " = '" + field + "' is not a number", "a decimal number");
    return value;
  }

  std::string code_version() { return code_version_text; }

  std::string stage_code_version(const std::string &stage)
  {
    for (std::size_t i = 0; stage_code_text[i][0] != nullptr; ++i)
      if (stage == stage_code_text[i][0])
        return stage_code_text[i][1];
    throw std::logic_error("stage_code_version: no stage '" + stage + "' in cmake/version.cmake");
  }
} // namespace softcrystal
