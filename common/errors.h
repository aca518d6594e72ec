// Error types shared by every stage.
//
// The command line maps them to exit codes: InputError -> 2 (bad input, a
// one-line "error: <where>: <what> (allowed: <range>)"), NumericalError -> 1
// (the computation itself failed: Newton, DEM blow-up, non-converged
// minimisation).  Messages are single lines so that scripts can grep them.
#pragma once

#include <charconv>
#include <sstream>
#include <stdexcept>
#include <string>

namespace softcrystal
{
  /// Bad input: a value out of range, a malformed file, a missing table row.
  class InputError : public std::runtime_error
  {
  public:
    InputError(const std::string &where, const std::string &what, const std::string &allowed = "")
      : std::runtime_error(compose(where, what, allowed))
      , where_(where)
    {
    }

    const std::string &where() const { return where_; }

  private:
    static std::string compose(const std::string &where, const std::string &what,
                               const std::string &allowed)
    {
      std::string message = where.empty() ? what : where + ": " + what;
      if (!allowed.empty())
        message += " (allowed: " + allowed + ")";
      return message;
    }
    std::string where_;
  };

  /// The numerics failed (never silently returned as NaN).
  class NumericalError : public std::runtime_error
  {
  public:
    explicit NumericalError(const std::string &what)
      : std::runtime_error(what)
    {
    }
  };

  /// Raised on the other ranks when one rank's error ended a stage that
  /// only it ran: that rank reports it; these exit quietly (code 1).
  class PeerFailure : public std::runtime_error
  {
  public:
    PeerFailure()
      : std::runtime_error("another rank failed")
    {
    }
  };

  /// The shortest text that reads back as the same double, bit for bit.
  inline std::string exact_string(const double value)
  {
    char       text[64];
    const auto end = std::to_chars(text, text + sizeof text, value).ptr;
    return std::string(text, end);
  }

  /// Formats a double compactly for messages.
  inline std::string short_string(const double value)
  {
    std::ostringstream out;
    out.precision(6);
    out << value;
    return out.str();
  }
} // namespace softcrystal
