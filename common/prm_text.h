// The text of a .prm file (deal.II ParameterHandler syntax) before deal.II
// reads it: the rules deal.II does not enforce, and edits that keep them.
//
//   subsection NAME ... end     nested;   set KEY = VALUE     an entry
//
// deal.II lets a repeated `set` or a repeated subsection silently win (nx 3
// then nx 50 reads 50).  Scenes are files people share and edit by hand, so
// a repetition is refused with both line numbers.  A study derives its
// scenes from a base scene by editing entries in place (with_overrides),
// never by appending a second copy.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace softcrystal
{
  /// Throws InputError "<where>:<line>: ... repeats line N" for a subsection
  /// opened twice at the same place or an entry set twice in one subsection;
  /// also for an `end` without a subsection or a subsection never closed.
  void check_prm_text(const std::string &text, const std::string &where);

  /// `text` with each (path, value) set: "Crystal/nx" -> "8" replaces the
  /// entry where it stands, or adds it to its subsection (opening the
  /// missing ones inside the deepest existing one).  Values must be one line.
  std::string with_overrides(const std::string                                      &text,
                             const std::vector<std::pair<std::string, std::string>> &overrides);

  /// The entries of a .prm text as (path, value): "subsection Crystal / set
  /// nx = 4 / end" gives ("Crystal/nx", "4"), for with_overrides().
  std::vector<std::pair<std::string, std::string>> prm_entries(const std::string &text);

  /// `text` with the lines `block` (a whole subsection, indented for its
  /// place) added at the end of the top-level subsection `parent`, just
  /// before its `end`; a missing `parent` is opened at the end of the text.
  /// Every byte of `text` is kept, in order (it is a file somebody wrote).
  /// `where` names the text in the error for a text that is not well formed.
  std::string with_block_in_subsection(const std::string &text, const std::string &where,
                                       const std::string &parent, const std::string &block);

  /// The names of the subsections directly inside `parent` (a path such as
  /// "Materials"), in the order they open.
  std::vector<std::string> prm_subsections(const std::string &text, const std::string &parent);
} // namespace softcrystal
