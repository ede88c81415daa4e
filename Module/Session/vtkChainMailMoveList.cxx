#include "vtkChainMailMoveList.h"

#include "vtkChainMailSessionInternals.h"
#include "vtkObjectFactory.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

vtkStandardNewMacro(vtkChainMailMoveList);

vtkChainMailMoveList::vtkChainMailMoveList() = default;
vtkChainMailMoveList::~vtkChainMailMoveList() = default;

namespace
{
std::string Trim(const std::string& s)
{
  const char* ws = " \t\r\n\f\v";
  const size_t b = s.find_first_not_of(ws);
  if (b == std::string::npos)
  {
    return std::string();
  }
  return s.substr(b, s.find_last_not_of(ws) - b + 1);
}

bool ToInt(const std::string& t, int& v)
{
  errno = 0;
  char* end = nullptr;
  const long x = std::strtol(t.c_str(), &end, 10);
  if (errno || end == t.c_str() || *end || x < INT_MIN || x > INT_MAX)
  {
    return false;
  }
  v = static_cast<int>(x);
  return true;
}

bool ToDouble(const std::string& t, double& v)
{
  errno = 0;
  char* end = nullptr;
  v = std::strtod(t.c_str(), &end);
  return !errno && end != t.c_str() && !*end;
}
}

bool vtkChainMailMoveList::Parse(const std::string& text, const std::string& name)
{
  this->LastError.clear();
  std::vector<Move> moves;
  std::istringstream in(text);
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
      this->LastError =
        where + "expected \"i j k x y z\", got " + chainmail::session::Quote(trimmed);
      return false;
    }
    if (!std::isfinite(m.Target[0]) || !std::isfinite(m.Target[1]) || !std::isfinite(m.Target[2]))
    {
      this->LastError = where + "the target is not finite: " + chainmail::session::Quote(trimmed);
      return false;
    }
    moves.push_back(m);
  }
  this->Moves.swap(moves);
  this->SourceName = name;
  this->Modified();
  return true;
}

bool vtkChainMailMoveList::ReadFile(const std::string& path)
{
  std::string text;
  if (!chainmail::session::ReadTextFile(path, "moves file", text, this->LastError))
  {
    return false;
  }
  return this->Parse(text, path);
}

bool vtkChainMailMoveList::WriteFile(const std::string& path) const
{
  std::ostringstream out;
  out.precision(17);
  for (const Move& m : this->Moves)
  {
    out << m.Index[0] << ' ' << m.Index[1] << ' ' << m.Index[2] << ' ' << m.Target[0] << ' '
        << m.Target[1] << ' ' << m.Target[2] << '\n';
  }
  return chainmail::session::WriteFileAtomically(path, out.str(), this->LastError);
}

void vtkChainMailMoveList::AddMove(int i, int j, int k, double x, double y, double z)
{
  Move m{ { i, j, k }, { x, y, z }, 0 };
  this->Moves.push_back(m);
  this->Modified();
}

void vtkChainMailMoveList::RemoveAllMoves()
{
  this->SourceName.clear();
  this->Moves.clear();
  this->Modified();
}

void vtkChainMailMoveList::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "NumberOfMoves: " << this->Moves.size() << "\n";
}
