#include "vtkChainMailMoveList.h"

#include "vtkChainMailOutputFile.h"
#include "vtkObjectFactory.h"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include <sys/stat.h>

vtkStandardNewMacro(vtkChainMailMoveList);

vtkChainMailMoveList::vtkChainMailMoveList() = default;
vtkChainMailMoveList::~vtkChainMailMoveList() = default;

namespace
{
const char* const Space = " \t\r\n\v\f";
constexpr std::size_t MaxLineLength = 4096;
const char* const MoveSyntax = "i j k x y z";
const char* const CutSyntax = "cut ax ay az bx by bz cx cy cz dx dy dz";

std::string Trim(const std::string& s)
{
  const std::size_t b = s.find_first_not_of(Space);
  if (b == std::string::npos)
  {
    return std::string();
  }
  return s.substr(b, s.find_last_not_of(Space) - b + 1);
}

// A whole decimal integer token.
bool ToInt(const std::string& token, int& value)
{
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(token.c_str(), &end, 10);
  if (end == token.c_str() || *end || errno == ERANGE || v < INT_MIN || v > INT_MAX)
  {
    return false;
  }
  value = static_cast<int>(v);
  return true;
}

// A whole decimal number token. strtod also reads hexadecimal ("0x10", "0x1p4"): refused, so
// that a file means the same to every reader. "inf" and "nan" parse, to be refused as not
// finite (a clearer message than "malformed"); so does an overflow (+-HUGE_VAL).
bool ToDouble(const std::string& token, double& value)
{
  const std::size_t sign = token[0] == '+' || token[0] == '-' ? 1 : 0;
  if (token.size() > sign + 1 && token[sign] == '0' &&
    (token[sign + 1] == 'x' || token[sign + 1] == 'X'))
  {
    return false;
  }
  char* end = nullptr;
  value = std::strtod(token.c_str(), &end);
  return end != token.c_str() && !*end;
}

bool AllFinite(const double* v, int n)
{
  for (int a = 0; a < n; ++a)
  {
    if (!std::isfinite(v[a]))
    {
      return false;
    }
  }
  return true;
}

// Whether a line's fields parsed (`parsed`) and its `n` coordinates `v` are finite; else `why`
// says which, with the line as given (`line`; quoted only then: most lines are fine).
bool Verdict(bool parsed, const double* v, int n, const char* syntax, const char* what,
  const std::string& line, std::string& why)
{
  if (!parsed)
  {
    why = std::string("expected \"") + syntax + "\", got " + vtkChainMailOutputFile::Quote(line);
    return false;
  }
  if (!AllFinite(v, n))
  {
    why = std::string(what) + " is not finite: " + vtkChainMailOutputFile::Quote(line);
    return false;
  }
  return true;
}

// One non-blank, non-comment line into `e`; false with `why` (no "NAME:LINE: " prefix).
bool ParseLine(const std::string& trimmed, vtkChainMailMoveList::Entry& e, std::string& why)
{
  std::istringstream tokens(trimmed);
  std::vector<std::string> t;
  for (std::string token; tokens >> token;)
  {
    t.push_back(token);
  }
  if (t[0] == "cut")
  {
    e.Kind = vtkChainMailMoveList::CUT;
    bool ok = t.size() == 13;
    for (int n = 0; ok && n < 12; ++n)
    {
      ok = ToDouble(t[1 + n], e.Blade[n]);
    }
    return Verdict(ok, e.Blade, 12, CutSyntax, "the blade", trimmed, why);
  }
  e.Kind = vtkChainMailMoveList::MOVE;
  bool ok = t.size() == 6;
  for (int a = 0; ok && a < 3; ++a)
  {
    ok = ToInt(t[a], e.Index[a]) && ToDouble(t[3 + a], e.Target[a]);
  }
  return Verdict(ok, e.Target, 3, MoveSyntax, "the target", trimmed, why);
}
}

//------------------------------------------------------------------------------
bool vtkChainMailMoveList::Parse(const std::string& text, const std::string& name)
{
  this->LastError.clear();
  this->LastErrorLine = 0;
  std::vector<Entry> entries;
  std::string line;
  std::size_t start = 0;
  for (int lineNumber = 1; start < text.size(); ++lineNumber)
  {
    // getline's lines, without a stream's copy of the text: '\n' ends a line, a last line
    // needs none.
    const std::size_t end = std::min(text.find('\n', start), text.size());
    line.assign(text, start, end - start);
    start = end + 1;
    std::string why;
    Entry e;
    e.Line = lineNumber;
    const std::string trimmed = Trim(line);
    if (trimmed.empty() || trimmed[0] == '#')
    {
      continue;
    }
    if (line.size() > MaxLineLength)
    {
      why = "the line is " + std::to_string(line.size()) + " characters long; a move is \"" +
        MoveSyntax + "\"";
    }
    else
    {
      ParseLine(trimmed, e, why);
    }
    if (!why.empty())
    {
      this->LastError = name + ":" + std::to_string(lineNumber) + ": " + why;
      this->LastErrorLine = lineNumber;
      return false;
    }
    entries.push_back(e);
  }
  this->Entries.swap(entries);
  this->SourceName = name;
  this->Modified();
  return true;
}

bool vtkChainMailMoveList::ReadFile(const std::string& path)
{
  this->LastErrorLine = 0;
  const std::string what = "moves file " + vtkChainMailOutputFile::Quote(path);
  struct stat st;
  if (path.empty())
  {
    this->LastError = "no moves file given";
    return false;
  }
  if (::stat(path.c_str(), &st) != 0)
  {
    this->LastError =
      what + (errno == ENOENT ? " does not exist" : std::string(": ") + std::strerror(errno));
    return false;
  }
  if (S_ISDIR(st.st_mode))
  {
    this->LastError = what + " is a directory, not a file";
    return false;
  }
  if (!S_ISREG(st.st_mode))
  {
    this->LastError = what + " is not a regular file";
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    this->LastError = "cannot open " + what + ": " + std::strerror(errno);
    return false;
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad())
  {
    this->LastError = "error reading " + what + ": " + std::strerror(errno);
    return false;
  }
  return this->Parse(text.str(), path);
}

bool vtkChainMailMoveList::WriteFile(const std::string& path) const
{
  std::ostringstream out;
  out.precision(17);
  for (const Entry& e : this->Entries)
  {
    if (e.Kind == CUT)
    {
      out << "cut";
      for (const double v : e.Blade)
      {
        out << ' ' << v;
      }
    }
    else
    {
      out << e.Index[0] << ' ' << e.Index[1] << ' ' << e.Index[2] << ' ' << e.Target[0] << ' '
          << e.Target[1] << ' ' << e.Target[2];
    }
    out << '\n';
  }
  if (!vtkChainMailOutputFile::WriteText(path, out.str(), this->LastError))
  {
    if (this->LastError.empty())
    {
      this->LastError = "cannot write moves file " + vtkChainMailOutputFile::Quote(path);
    }
    return false;
  }
  return true;
}

void vtkChainMailMoveList::AddMove(int i, int j, int k, double x, double y, double z)
{
  Entry e;
  e.Kind = MOVE;
  e.Index[0] = i;
  e.Index[1] = j;
  e.Index[2] = k;
  e.Target[0] = x;
  e.Target[1] = y;
  e.Target[2] = z;
  this->Entries.push_back(e);
  this->Modified();
}

void vtkChainMailMoveList::AddCut(const double blade[12])
{
  Entry e;
  e.Kind = CUT;
  std::copy(blade, blade + 12, e.Blade);
  this->Entries.push_back(e);
  this->Modified();
}

void vtkChainMailMoveList::RemoveAllEntries()
{
  this->SourceName.clear();
  this->Entries.clear();
  this->Modified();
}

int vtkChainMailMoveList::GetNumberOfEntries(int kind) const
{
  int n = 0;
  for (const Entry& e : this->Entries)
  {
    n += e.Kind == kind ? 1 : 0;
  }
  return n;
}

void vtkChainMailMoveList::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "SourceName: " << this->SourceName << "\n";
  os << indent << "NumberOfEntries: " << this->Entries.size() << " (moves "
     << this->GetNumberOfEntries(MOVE) << ", cuts " << this->GetNumberOfEntries(CUT) << ")\n";
}
