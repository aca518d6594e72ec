// libFuzzer target: the scene reader (pipeline/scene.h: the .prm text checks,
// deal.II's ParameterHandler, every range) on any bytes, written to a file
// as a user's scene would be.  Bad scenes end in InputError, never a crash,
// a hang, a leak or undefined behaviour.
#include "common/errors.h"
#include "pipeline/scene.h"

#include <cstdint>
#include <fstream>
#include <string>
#include <unistd.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
  using namespace softcrystal;
  static const std::string file =
      "/tmp/softcrystal-fuzz-scene-" + std::to_string(::getpid()) + ".prm";
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char *>(data), static_cast<std::streamsize>(size));
  }
  try
    {
      const Scene scene = read_scene(file);
      (void)scene.densities();
    }
  catch (const InputError &)
    {
    }
  return 0;
}
