// libFuzzer target: the force-overlap curve parser and the law fit
// (fit/curve.h, fit/contact_fit.h) on any bytes.  Bad curves end in
// InputError; a fit that is returned is finite and within its stated bound.
#include "common/errors.h"
#include "fit/contact_fit.h"
#include "fit/curve.h"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
  using namespace softcrystal;
  const std::string text(reinterpret_cast<const char *>(data), size);
  try
    {
      const ForceOverlapCurve curve = parse_curve(text, "fuzz.csv");
      const ContactFit        fit   = fit_contact_law(curve);
      if (!std::isfinite(fit.law.k1()) || !std::isfinite(fit.law.k2()) ||
          !std::isfinite(fit.law.alpha()) || !(fit.rms_rel_error <= 0.05))
        std::abort(); // a fit returned that is not a finite, bounded result
    }
  catch (const InputError &)
    {
    }
  return 0;
}
