// The text of a .prm file before deal.II reads it (see prm_text.h).
#include "common/prm_text.h"

#include "common/errors.h"
#include "common/files.h"

#include <map>
#include <sstream>

namespace softcrystal
{
  namespace
  {
    /// One line of a .prm text, classified.
    struct PrmLine
    {
      enum Kind
      {
        other,
        subsection,
        end,
        entry
      } kind = other;
      std::string name; ///< subsection name or entry key
    };

    PrmLine classify(const std::string &raw)
    {
      std::string line = raw.substr(0, raw.find('#'));
      line             = trim(line);
      PrmLine    result;
      const auto word = [&](const std::string &w) {
        return line.size() > w.size() && line.compare(0, w.size(), w) == 0 &&
               std::isspace(static_cast<unsigned char>(line[w.size()]));
      };
      if (line == "end")
        result.kind = PrmLine::end;
      else if (word("subsection"))
        {
          result.kind = PrmLine::subsection;
          result.name = trim(line.substr(10));
        }
      else if (word("set"))
        {
          result.kind   = PrmLine::entry;
          const auto eq = line.find('=');
          result.name = trim(line.substr(3, eq == std::string::npos ? std::string::npos : eq - 3));
        }
      return result;
    }

    std::vector<std::string> split_lines(const std::string &text)
    {
      std::vector<std::string> lines;
      std::istringstream       in(text);
      for (std::string line; std::getline(in, line);)
        lines.push_back(line);
      return lines;
    }

    std::string joined(const std::vector<std::string> &path)
    {
      std::string text;
      for (const auto &part : path)
        text += (text.empty() ? "" : "/") + part;
      return text;
    }

    std::vector<std::string> split_path(const std::string &path)
    {
      std::vector<std::string> parts;
      std::stringstream        in(path);
      for (std::string part; std::getline(in, part, '/');)
        parts.push_back(trim(part));
      return parts;
    }
  } // namespace

  void check_prm_text(const std::string &text, const std::string &where)
  {
    const std::vector<std::string>     lines = split_lines(text);
    std::vector<std::string>           path;
    std::vector<std::size_t>           opened; ///< line of each open subsection
    std::map<std::string, std::size_t> subsections, entries;
    for (std::size_t k = 0; k < lines.size(); ++k)
      {
        const PrmLine     line = classify(lines[k]);
        const std::string here = where + ":" + std::to_string(k + 1);
        if (line.kind == PrmLine::subsection)
          {
            path.push_back(line.name);
            opened.push_back(k + 1);
            const auto [at, fresh] = subsections.emplace(joined(path), k + 1);
            if (!fresh)
              throw InputError(here,
                               "subsection '" + joined(path) + "' repeats line " +
                                   std::to_string(at->second),
                               "each subsection once: put its entries together");
          }
        else if (line.kind == PrmLine::end)
          {
            if (path.empty())
              throw InputError(here, "'end' without a subsection", "one end per subsection");
            path.pop_back();
            opened.pop_back();
          }
        else if (line.kind == PrmLine::entry)
          {
            path.push_back(line.name);
            const auto [at, fresh] = entries.emplace(joined(path), k + 1);
            if (!fresh)
              throw InputError(here,
                               "'set " + line.name + "' in '" +
                                   joined({path.begin(), path.end() - 1}) + "' repeats line " +
                                   std::to_string(at->second),
                               "each entry once");
            path.pop_back();
          }
      }
    if (!path.empty())
      throw InputError(where + ":" + std::to_string(opened.back()),
                       "subsection '" + joined(path) + "' has no 'end'", "one end per subsection");
  }

  std::string with_overrides(const std::string                                      &text,
                             const std::vector<std::pair<std::string, std::string>> &overrides)
  {
    std::vector<std::string> lines = split_lines(text);
    for (const auto &[full_path, value] : overrides)
      {
        if (value.find_first_of("\n\r#") != std::string::npos)
          throw InputError(full_path, "value '" + value + "' with a line break or '#'",
                           "a one-line value without '#' (it would start a comment)");
        const std::vector<std::string> target = split_path(full_path);
        const std::vector<std::string> sections(target.begin(), target.end() - 1);
        // Find the entry, or the deepest open prefix of its subsections.
        std::vector<std::string> path;
        std::size_t              deepest_line = lines.size(), deepest = 0;
        bool                     replaced = false;
        for (std::size_t k = 0; k < lines.size() && !replaced; ++k)
          {
            const PrmLine line = classify(lines[k]);
            if (line.kind == PrmLine::subsection)
              {
                path.push_back(line.name);
                const bool prefix = path.size() <= sections.size() &&
                                    std::equal(path.begin(), path.end(), sections.begin());
                if (prefix && path.size() > deepest)
                  {
                    deepest      = path.size();
                    deepest_line = k;
                  }
              }
            else if (line.kind == PrmLine::end && !path.empty())
              path.pop_back();
            else if (line.kind == PrmLine::entry && path == sections && line.name == target.back())
              {
                lines[k] =
                    std::string(2 * path.size(), ' ') + "set " + target.back() + " = " + value;
                replaced = true;
              }
          }
        if (replaced)
          continue;
        // Open what is missing inside the deepest existing subsection.
        std::vector<std::string> block;
        for (std::size_t s = deepest; s < sections.size(); ++s)
          block.push_back(std::string(2 * s, ' ') + "subsection " + sections[s]);
        block.push_back(std::string(2 * sections.size(), ' ') + "set " + target.back() + " = " +
                        value);
        for (std::size_t s = sections.size(); s-- > deepest;)
          block.push_back(std::string(2 * s, ' ') + "end");
        const std::size_t at = deepest == 0 ? lines.size() : deepest_line + 1;
        lines.insert(lines.begin() + static_cast<long>(at), block.begin(), block.end());
      }
    std::string result;
    for (const auto &line : lines)
      result += line + "\n";
    return result;
  }

  std::vector<std::pair<std::string, std::string>> prm_entries(const std::string &text)
  {
    check_prm_text(text, "settings");
    std::vector<std::pair<std::string, std::string>> entries;
    std::vector<std::string>                         path;
    for (const std::string &raw : split_lines(text))
      {
        const PrmLine line = classify(raw);
        if (line.kind == PrmLine::subsection)
          path.push_back(line.name);
        else if (line.kind == PrmLine::end)
          path.pop_back();
        else if (line.kind == PrmLine::entry)
          {
            const std::string content = raw.substr(0, raw.find('#'));
            const auto        eq      = content.find('=');
            path.push_back(line.name);
            entries.push_back(
                {joined(path), eq == std::string::npos ? "" : trim(content.substr(eq + 1))});
            path.pop_back();
          }
      }
    return entries;
  }

  std::string with_block_in_subsection(const std::string &text, const std::string &where,
                                       const std::string &parent, const std::string &block)
  {
    check_prm_text(text, where);
    std::size_t depth = 0, offset = 0;
    bool        inside = false;
    while (offset < text.size())
      {
        const std::size_t newline = text.find('\n', offset);
        const std::size_t next    = newline == std::string::npos ? text.size() : newline + 1;
        const PrmLine     line    = classify(text.substr(offset, next - offset));
        if (line.kind == PrmLine::subsection)
          {
            if (depth == 0 && line.name == parent)
              inside = true;
            ++depth;
          }
        else if (line.kind == PrmLine::end && --depth == 0 && inside)
          return text.substr(0, offset) + block + text.substr(offset);
        offset = next;
      }
    const std::string separator = text.empty() || text.back() == '\n' ? "" : "\n";
    return text + separator + "subsection " + parent + "\n" + block + "end\n";
  }

  std::vector<std::string> prm_subsections(const std::string &text, const std::string &parent)
  {
    std::vector<std::string> names;
    std::vector<std::string> path;
    for (const std::string &raw : split_lines(text))
      {
        const PrmLine line = classify(raw);
        if (line.kind == PrmLine::subsection)
          {
            if (joined(path) == parent)
              names.push_back(line.name);
            path.push_back(line.name);
          }
        else if (line.kind == PrmLine::end && !path.empty())
          path.pop_back();
      }
    return names;
  }
} // namespace softcrystal
