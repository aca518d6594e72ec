// The code's versions, generated at every build by cmake/version.cmake.
//
// code_version(): git describe (plus a hash of an uncommitted diff), for
// provenance.  stage_code_version(stage): a hash of the contents of the
// sources a pipeline stage's result depends on, for its stage key, so a
// change to another stage's code, the report or the docs does not rerun a
// finished stage, and any change to its own code (committed or not) does.
#pragma once

#include <string>

namespace softcrystal
{
  /// The code version compiled in (git describe at build time).
  std::string code_version();

  /// The source hash of "dem", "em" or "fe-crystal" (the sets are listed in
  /// cmake/version.cmake); throws std::logic_error for any other name.
  std::string stage_code_version(const std::string &stage);
} // namespace softcrystal
