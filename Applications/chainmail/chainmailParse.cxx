#include "chainmailParse.h"

#include "vtkChainMailOutputFile.h"

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace chainmail
{
namespace
{
const char* const Space = " \t\r\n\v\f";

std::string Trim(const std::string& s)
{
  const std::size_t b = s.find_first_not_of(Space);
  if (b == std::string::npos)
  {
    return std::string();
  }
  const std::size_t e = s.find_last_not_of(Space);
  return s.substr(b, e - b + 1);
}

// strtod accepting only a whole decimal token: "1.5x", "", " " and hexadecimal ("0x10",
// "0x1p4", which strtod would take) are not numbers; "inf" and "nan" parse, to be refused as
// not finite.
bool ToDouble(const std::string& token, double& value)
{
  if (token.empty() || std::strchr(Space, token[0]))
  {
    return false;
  }
  const std::size_t digits = token[0] == '+' || token[0] == '-' ? 1 : 0;
  if (token.size() > digits + 1 && token[digits] == '0' &&
    (token[digits + 1] == 'x' || token[digits + 1] == 'X'))
  {
    return false;
  }
  char* end = nullptr;
  errno = 0;
  value = std::strtod(token.c_str(), &end);
  // Overflow gives +-HUGE_VAL, which the callers reject as not finite.
  return end == token.c_str() + token.size();
}

bool ToInt(const std::string& token, int& value)
{
  if (token.empty() || std::strchr(Space, token[0]))
  {
    return false;
  }
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(token.c_str(), &end, 10);
  if (end != token.c_str() + token.size() || errno == ERANGE || v < INT_MIN || v > INT_MAX)
  {
    return false;
  }
  value = static_cast<int>(v);
  return true;
}

// Comma-separated pieces, each trimmed; "" gives one empty piece, "a," two.
std::vector<std::string> SplitCommas(const std::string& text)
{
  std::vector<std::string> pieces;
  std::size_t start = 0;
  for (;;)
  {
    const std::size_t comma = text.find(',', start);
    pieces.push_back(Trim(text.substr(start, comma - start)));
    if (comma == std::string::npos)
    {
      return pieces;
    }
    start = comma + 1;
  }
}

// %g rendering of a parsed value for messages.
std::string Number(double v)
{
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%g", v);
  return buffer;
}

const char* RangeRule(LimitKind kind, double v)
{
  switch (kind)
  {
    case LimitKind::Compression:
      return v > 0.0 && v <= 1.0 ? nullptr : "must be in (0, 1]";
    case LimitKind::Stretch:
      return v >= 1.0 ? nullptr : "must be >= 1";
    case LimitKind::Shear:
      return v >= 0.0 ? nullptr : "must be >= 0";
  }
  return nullptr;
}
}

//------------------------------------------------------------------------------
std::string Quote(const std::string& text)
{
  return vtkChainMailOutputFile::Quote(text); // one escaping rule for every message
}

std::string OneLine(std::string text)
{
  for (char& c : text)
  {
    if (c == '\n' || c == '\r' || c == '\t')
    {
      c = ' ';
    }
  }
  std::string out;
  for (const char ch : text)
  {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f)
    {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "\\x%02x", c);
      out += hex;
    }
    else if (!(c == ' ' && (out.empty() || out.back() == ' ')))
    {
      out += ch;
    }
  }
  while (!out.empty() && out.back() == ' ')
  {
    out.pop_back();
  }
  return out;
}

void ParseLimit(const std::string& option, const std::string& text, LimitKind kind, double out[3])
{
  const std::vector<std::string> pieces = SplitCommas(text);
  const std::string prefix = option + " " + Quote(text) + ": ";
  if (pieces.size() != 1 && pieces.size() != 3)
  {
    throw Failure(prefix + "expected one number or three comma-separated numbers (i,j,k), got " +
      std::to_string(pieces.size()));
  }
  double v[3];
  for (std::size_t a = 0; a < pieces.size(); ++a)
  {
    // With three values, say which one is wrong.
    const std::string axis(1, "ijk"[a]);
    const bool one = pieces.size() == 1;
    const std::string which =
      one ? "the value " : "the value for axis " + axis + " " + Quote(pieces[a]) + " ";
    if (pieces[a].empty())
    {
      throw Failure(prefix + (one ? "empty value" : "empty value for axis " + axis));
    }
    if (!ToDouble(pieces[a], v[a]))
    {
      throw Failure(prefix + which + "is not a number");
    }
    if (!std::isfinite(v[a]))
    {
      throw Failure(prefix + which + "is not finite");
    }
    if (const char* rule = RangeRule(kind, v[a]))
    {
      throw Failure(prefix + which + "is out of range: " + rule);
    }
  }
  for (int a = 0; a < 3; ++a)
  {
    out[a] = v[pieces.size() == 1 ? 0 : a];
  }
}

//------------------------------------------------------------------------------
void ParseNumbers(
  const std::string& option, const std::string& text, const std::string& layout, double* out)
{
  const std::vector<std::string> names = SplitCommas(layout);
  const std::vector<std::string> pieces = SplitCommas(text);
  const std::string prefix = option + " " + Quote(text) + ": ";
  if (pieces.size() != names.size())
  {
    throw Failure(prefix + "expected " + std::to_string(names.size()) +
      " comma-separated numbers (" + layout + "), got " + std::to_string(pieces.size()));
  }
  for (std::size_t n = 0; n < pieces.size(); ++n)
  {
    if (pieces[n].empty())
    {
      throw Failure(prefix + "empty value for " + names[n]);
    }
    if (!ToDouble(pieces[n], out[n]))
    {
      throw Failure(prefix + names[n] + " " + Quote(pieces[n]) + " is not a number");
    }
    if (!std::isfinite(out[n]))
    {
      throw Failure(prefix + names[n] + " " + Quote(pieces[n]) + " is not finite");
    }
  }
}

void ParseWalls(const std::string& text, double bounds[6])
{
  ParseNumbers("--walls", text, "xmin,xmax,ymin,ymax,zmin,zmax", bounds);
  for (int a = 0; a < 3; ++a)
  {
    if (bounds[2 * a] > bounds[2 * a + 1])
    {
      const std::string axis(1, "xyz"[a]);
      throw Failure("--walls " + Quote(text) + ": " + axis + "min " + Number(bounds[2 * a]) +
        " is greater than " + axis + "max " + Number(bounds[2 * a + 1]));
    }
  }
}

Sphere ParseSphere(const std::string& text)
{
  double v[4];
  ParseNumbers("--sphere", text, "cx,cy,cz,r", v);
  if (!(v[3] > 0.0))
  {
    throw Failure("--sphere " + Quote(text) + ": the radius r " + Number(v[3]) + " must be > 0");
  }
  return Sphere{ { v[0], v[1], v[2] }, v[3] };
}

Plane ParsePlane(const std::string& text)
{
  double v[6];
  ParseNumbers("--plane", text, "ox,oy,oz,nx,ny,nz", v);
  // hypot does not overflow for large finite components, so any non-zero normal normalises.
  const double length = std::hypot(v[3], v[4], v[5]);
  if (length == 0.0)
  {
    throw Failure("--plane " + Quote(text) + ": the normal (nx,ny,nz) must not be zero");
  }
  return Plane{ { v[0], v[1], v[2] }, { v[3] / length, v[4] / length, v[5] / length } };
}

int ParseSweeps(const std::string& option, const std::string& text)
{
  int n = 0;
  if (!ToInt(Trim(text), n) || n < 0)
  {
    throw Failure(option + " " + Quote(text) + ": expected a number of sweeps, an integer >= 0");
  }
  return n;
}
}
