#include "chainmailParse.h"

#include "chainmailFiles.h"

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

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

// strtod accepting only a whole token: "1.5x", "" and " " are not numbers.
bool ToDouble(const std::string& token, double& value)
{
  if (token.empty() || std::strchr(Space, token[0]))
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
  constexpr std::size_t MaxLength = 80;
  std::string out = "\"";
  for (std::size_t n = 0; n < text.size(); ++n)
  {
    if (n == MaxLength)
    {
      out += "...";
      break;
    }
    const unsigned char c = static_cast<unsigned char>(text[n]);
    // Control bytes would break the one-line message (or the terminal).
    out += (c < 0x20 || c == 0x7f) ? '?' : static_cast<char>(c);
  }
  return out + "\"";
}

void ParseLimit(const std::string& option, const std::string& text, LimitKind kind, double out[3])
{
  std::vector<std::string> pieces;
  std::size_t start = 0;
  for (;;)
  {
    const std::size_t comma = text.find(',', start);
    pieces.push_back(Trim(text.substr(start, comma - start)));
    if (comma == std::string::npos)
    {
      break;
    }
    start = comma + 1;
  }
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
std::vector<Move> ReadMoves(const std::string& name)
{
  CheckReadableFile(name, "moves file", /*allowEmpty=*/true);
  std::ifstream in(name, std::ios::binary);
  if (!in)
  {
    throw Failure("cannot open moves file " + Quote(name) + ": " + std::strerror(errno));
  }
  std::vector<Move> moves;
  std::string line;
  for (int lineNumber = 1; std::getline(in, line); ++lineNumber)
  {
    const std::string trimmed = Trim(line);
    if (trimmed.empty() || trimmed[0] == '#')
    {
      continue;
    }
    const std::string where = name + ":" + std::to_string(lineNumber) + ": ";
    std::istringstream tokens(trimmed);
    std::vector<std::string> t;
    for (std::string token; tokens >> token;)
    {
      t.push_back(token);
    }
    Move m;
    m.Line = lineNumber;
    bool ok = t.size() == 6;
    for (int a = 0; ok && a < 3; ++a)
    {
      ok = ToInt(t[a], m.Index[a]) && ToDouble(t[3 + a], m.Target[a]);
    }
    if (!ok)
    {
      throw Failure(where + "expected \"i j k x y z\", got " + Quote(trimmed));
    }
    if (!std::isfinite(m.Target[0]) || !std::isfinite(m.Target[1]) || !std::isfinite(m.Target[2]))
    {
      throw Failure(where + "the target is not finite: " + Quote(trimmed));
    }
    moves.push_back(m);
  }
  if (in.bad())
  {
    throw Failure("error reading moves file " + Quote(name) + ": " + std::strerror(errno));
  }
  return moves;
}
}
