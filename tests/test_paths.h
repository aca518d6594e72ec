// Where tests find shipped files (scenes, reference curves), and the switch
// that regenerates stored reference data deliberately.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#ifndef SOFTCRYSTAL_SOURCE_DIR
#error "SOFTCRYSTAL_SOURCE_DIR must be defined by the build"
#endif

inline std::filesystem::path source_path(const std::string &relative)
{
  return std::filesystem::path(SOFTCRYSTAL_SOURCE_DIR) / relative;
}

/// SOFTCRYSTAL_REGENERATE_REFS=1 rewrites tests/ref/ instead of comparing.
inline bool regenerate_references()
{
  const char *flag = std::getenv("SOFTCRYSTAL_REGENERATE_REFS");
  return flag != nullptr && std::string(flag) == "1";
}
