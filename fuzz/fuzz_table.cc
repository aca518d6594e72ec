// libFuzzer target: the contact-table parser (fit/contact_table.h) on any
// bytes.  A malformed table must end in InputError, never in a crash, a hang,
// a leak or undefined behaviour; a table that parses must write back to text
// that parses to the same rows (comments included).
#include "common/errors.h"
#include "fit/contact_table.h"

#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
  using namespace softcrystal;
  const std::string text(reinterpret_cast<const char *>(data), size);
  try
    {
      const ContactTable table = ContactTable::parse(text, "fuzz.csv");
      const std::string  again = table.to_csv();
      if (ContactTable::parse(again, "again.csv").to_csv() != again)
        std::abort(); // a table that does not survive its own round trip
      for (const auto &row : table.rows())
        (void)table.lookup(row.kind, row.plane.value_or(Plane::stress),
                           row.thickness_mm.value_or(9));
    }
  catch (const InputError &)
    {
    }
  return 0;
}
