/* ----------------------------------------------------------------------
   geomech src_ext for LIGGGHTS-PUBLIC 3.8.0 (GPL v2 or later, as LIGGGHTS)

   ext_parse.h -- strict parsing of command arguments for the src_ext commands.

   Why: atoi/atol/atof and LIGGGHTS's force->numeric accept bad input silently or with an error
   that names neither the command nor the keyword (atol("tomorrow") = 0, atol("12abc") = 12,
   atof("1e400") = inf; force->numeric takes "1e400" and "1-2"). Here a value is accepted only
   when the whole token is a finite number in range:
     * real:    strtod over the whole token; only the characters 0-9 + - . e E (no "nan", "inf",
                hexadecimal or locale words); no overflow or underflow (errno ERANGE); finite.
     * integer: strtol base 10 over the whole token; only 0-9 and one leading sign; in the range
                of long (or int, for int_value); "1.5" and "1e3" are not integers.
   A trailing '\r' (a deck written with DOS line ends) is ignored, as force->numeric does.

   Errors are LIGGGHTS style and name the command and the keyword, e.g.
     ERROR: Illegal fix parallel/bond command: keyword create_at expects an integer step, got 'tomorrow'
------------------------------------------------------------------------- */

#ifndef GEOMECH_EXT_PARSE_H
#define GEOMECH_EXT_PARSE_H

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>

#include "error.h"

namespace geomech {
namespace parse {

// length of the token without a trailing '\r'
inline size_t token_length(const char *s)
{
  size_t n = strlen(s);
  if (n > 0 && s[n - 1] == '\r') --n;
  return n;
}

// true and v = the value when the whole token s is a finite real number
inline bool to_double(const char *s, double &v)
{
  if (!s) return false;
  const size_t n = token_length(s);
  if (n == 0) return false;
  for (size_t i = 0; i < n; ++i) {
    const char c = s[i];
    if (!((c >= '0' && c <= '9') || c == '+' || c == '-' || c == '.' || c == 'e' || c == 'E')) return false;
  }
  const std::string tok(s, n);
  char *end = NULL;
  errno = 0;
  const double x = strtod(tok.c_str(), &end);
  if (end != tok.c_str() + n) return false;     // trailing characters ("12abc", "1-2")
  if (errno == ERANGE) return false;             // 1e400 (overflow), 1e-400 (underflow)
  if (!std::isfinite(x)) return false;
  v = x;
  return true;
}

// true and v = the value when the whole token s is a base-10 integer in the range of long
inline bool to_long(const char *s, long &v)
{
  if (!s) return false;
  const size_t n = token_length(s);
  if (n == 0) return false;
  for (size_t i = 0; i < n; ++i) {
    const char c = s[i];
    const bool sign = (i == 0) && (c == '+' || c == '-');
    if (!sign && !(c >= '0' && c <= '9')) return false;
  }
  const std::string tok(s, n);
  char *end = NULL;
  errno = 0;
  const long x = strtol(tok.c_str(), &end, 10);
  if (end != tok.c_str() + n || end == tok.c_str()) return false;
  if (errno == ERANGE) return false;
  v = x;
  return true;
}

inline bool to_int(const char *s, int &v)
{
  long x;
  if (!to_long(s, x) || x > INT_MAX || x < INT_MIN) return false;
  v = static_cast<int>(x);
  return true;
}

// Parser of one command's arguments: every message starts with "Illegal <command> command:" and
// names the keyword.
class Args {
 public:
  Args(LAMMPS_NS::Error *error, const char *command) : error_(error), command_(command) {}

  // ERROR: Illegal <command> command: keyword <kw> <what>
  void fail(const char *kw, const std::string &what) const
  {
    const std::string msg = "Illegal " + command_ + " command: keyword " + kw + " " + what;
    error_->all(__FILE__, __LINE__, msg.c_str());
  }
  // ERROR: Illegal <command> command: <what> (no keyword involved)
  void fail_command(const std::string &what) const
  {
    const std::string msg = "Illegal " + command_ + " command: " + what;
    error_->all(__FILE__, __LINE__, msg.c_str());
  }

  // the value of keyword arg[iarg] at arg[iarg + 1 + k]; an error when the deck ends before it
  const char *value(int iarg, int narg, char **arg, int k = 0, const char *what = "a value") const
  {
    if (iarg + 1 + k >= narg) fail(arg[iarg], std::string("expects ") + what + ", got nothing");
    return arg[iarg + 1 + k];
  }

  double real(const char *kw, const char *val, const char *what = "a number") const
  {
    double v = 0.0;
    if (!to_double(val, v)) fail(kw, std::string("expects ") + what + ", got '" + val + "'");
    return v;
  }
  long integer(const char *kw, const char *val, const char *what = "an integer") const
  {
    long v = 0;
    if (!to_long(val, v)) fail(kw, std::string("expects ") + what + ", got '" + val + "'");
    return v;
  }
  int int_value(const char *kw, const char *val, const char *what = "an integer") const
  {
    int v = 0;
    if (!to_int(val, v)) fail(kw, std::string("expects ") + what + ", got '" + val + "'");
    return v;
  }
  // yes/no switch
  bool yes_no(const char *kw, const char *val) const
  {
    const std::string s(val, token_length(val));
    if (s == "yes") return true;
    if (s == "no") return false;
    fail(kw, std::string("expects yes or no, got '") + val + "'");
    return false;
  }

 private:
  LAMMPS_NS::Error *error_;
  std::string command_;
};

}  // namespace parse
}  // namespace geomech

#endif  // GEOMECH_EXT_PARSE_H
