// The ITK-SNAP label description format of vtkChainMailTissueTable (names and colours).
#include "vtkChainMailTissueTable.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

namespace
{
// Next whitespace-separated token from `s` at `pos`.
bool NextToken(const std::string& s, size_t& pos, std::string& token)
{
  pos = s.find_first_not_of(" \t\r", pos);
  if (pos == std::string::npos || s[pos] == '"')
  {
    return false;
  }
  const size_t end = s.find_first_of(" \t\r", pos);
  token = s.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
  pos = end == std::string::npos ? s.size() : end;
  return true;
}

bool ToLong(const std::string& t, long lo, long hi, long& v)
{
  errno = 0;
  char* end = nullptr;
  v = std::strtol(t.c_str(), &end, 10);
  return !errno && end != t.c_str() && !*end && v >= lo && v <= hi;
}

bool ToDouble(const std::string& t, double lo, double hi, double& v)
{
  errno = 0;
  char* end = nullptr;
  v = std::strtod(t.c_str(), &end);
  return !errno && end != t.c_str() && !*end && std::isfinite(v) && v >= lo && v <= hi;
}

std::string Shown(const std::string& line)
{
  std::string s = line.substr(0, 80);
  std::replace_if(
    s.begin(), s.end(), [](char c) { return c < 0x20 && c != '\t'; }, '?');
  return "\"" + s + (line.size() > 80 ? "...\"" : "\"");
}

// ITK-SNAP has no column for it: the anchored labels travel in a comment ITK-SNAP skips.
const char AnchoredComment[] = "# ChainMail anchored:";
}

bool vtkChainMailTissueTable::ParseITKSnapLabels(const std::string& text)
{
  this->LastError.clear();
  struct Entry
  {
    std::string Name;
    double Color[3];
    bool Visible;
  };
  std::map<int, Entry> entries;
  std::istringstream in(text);
  std::string line;
  int count = 0;
  bool hasAnchored = false;
  std::vector<long> anchored;
  for (int number = 1; std::getline(in, line); ++number)
  {
    const size_t first = line.find_first_not_of(" \t\r");
    if (first != std::string::npos &&
      line.compare(first, sizeof(AnchoredComment) - 1, AnchoredComment) == 0)
    {
      hasAnchored = true;
      size_t pos = first + sizeof(AnchoredComment) - 1;
      std::string token;
      long label;
      while (NextToken(line, pos, token))
      {
        if (!ToLong(token, 1, 65535, label))
        {
          this->LastError = "ITK-SNAP label line " + std::to_string(number) +
            ": the anchored label " + Shown(token) + " is not an integer 1..65535";
          return false;
        }
        anchored.push_back(label);
      }
      continue;
    }
    if (first == std::string::npos || line[first] == '#')
    {
      continue;
    }
    const std::string where = "ITK-SNAP label line " + std::to_string(number) + ": ";
    size_t pos = 0;
    std::string t[7];
    int n = 0;
    while (n < 7 && NextToken(line, pos, t[n]))
    {
      ++n;
    }
    if (n < 7)
    {
      this->LastError = where + "expected IDX R G B A VIS MSH \"LABEL\", got " + Shown(line);
      return false;
    }
    long idx, rgb[3], vis, msh;
    double alpha;
    if (!ToLong(t[0], 0, 65535, idx))
    {
      this->LastError = where + "the label index " + Shown(t[0]) + " is not an integer 0..65535";
      return false;
    }
    for (int c = 0; c < 3; ++c)
    {
      if (!ToLong(t[1 + c], 0, 255, rgb[c]))
      {
        this->LastError =
          where + "the colour component " + Shown(t[1 + c]) + " is not an integer 0..255";
        return false;
      }
    }
    if (!ToDouble(t[4], 0.0, 1.0, alpha))
    {
      this->LastError = where + "the opacity " + Shown(t[4]) + " is not a number in [0, 1]";
      return false;
    }
    if (!ToLong(t[5], 0, 1, vis) || !ToLong(t[6], 0, 1, msh))
    {
      this->LastError = where + "the visibility and mesh flags must be 0 or 1";
      return false;
    }
    pos = line.find_first_not_of(" \t\r", pos);
    // The name runs to the last quote: ITK-SNAP writes quotes inside names unescaped.
    const size_t close = pos == std::string::npos ? pos : line.find_last_of('"');
    if (pos == std::string::npos || line[pos] != '"' || close == pos ||
      line.find_first_not_of(" \t\r", close + 1) != std::string::npos)
    {
      this->LastError = where + "the label name must be one quoted string, got " + Shown(line);
      return false;
    }
    if (entries.count(static_cast<int>(idx)))
    {
      this->LastError = where + "label " + std::to_string(idx) + " is listed twice";
      return false;
    }
    Entry e;
    e.Name = line.substr(pos + 1, close - pos - 1);
    e.Visible = vis != 0;
    for (int c = 0; c < 3; ++c)
    {
      e.Color[c] = rgb[c] / 255.0;
    }
    entries[static_cast<int>(idx)] = e;
    ++count;
  }
  if (count == 0)
  {
    this->LastError = "the ITK-SNAP label description has no label lines";
    return false;
  }
  for (long label : anchored)
  {
    if (!entries.count(static_cast<int>(label)))
    {
      this->LastError = "the ChainMail anchored comment names label " + std::to_string(label) +
        ", which the ITK-SNAP label description does not list";
      return false;
    }
  }
  std::vector<Tissue> tissues = this->Tissues;
  for (const auto& entry : entries)
  {
    // Not a structured binding: C++17 lambdas cannot capture those (Clang refuses).
    const int label = entry.first;
    const Entry& e = entry.second;
    if (label == 0)
    {
      continue; // ITK-SNAP's "Clear Label": not part of the object
    }
    auto it = std::find_if(
      tissues.begin(), tissues.end(), [&](const Tissue& t) { return t.Label == label; });
    if (it == tissues.end())
    {
      Tissue t;
      t.Label = label;
      tissues.push_back(t);
      it = tissues.end() - 1;
    }
    it->Name = e.Name;
    std::copy_n(e.Color, 3, it->Color);
    it->Visible = e.Visible;
    if (hasAnchored)
    {
      it->Anchored = std::find(anchored.begin(), anchored.end(), label) != anchored.end();
    }
  }
  std::sort(tissues.begin(), tissues.end(),
    [](const Tissue& a, const Tissue& b) { return a.Label < b.Label; });
  this->Tissues.swap(tissues);
  this->Modified();
  return true;
}

bool vtkChainMailTissueTable::ReadITKSnapLabels(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    this->LastError =
      "cannot open the ITK-SNAP label file \"" + path + "\": " + std::strerror(errno);
    return false;
  }
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad())
  {
    this->LastError = "error reading the ITK-SNAP label file \"" + path + "\"";
    return false;
  }
  if (!this->ParseITKSnapLabels(s.str()))
  {
    this->LastError = path + ": " + this->LastError;
    return false;
  }
  return true;
}

std::string vtkChainMailTissueTable::ToITKSnapLabels() const
{
  std::ostringstream out;
  out << "################################################\n"
         "# ITK-SnAP Label Description File\n"
         "# Written by ChainMail (names and colours of its tissue table)\n"
         "# File format: \n"
         "# IDX   -R-  -G-  -B-  -A--  VIS MSH  LABEL\n"
         "# Fields: \n"
         "#    IDX:   Zero-based index \n"
         "#    -R-:   Red color component (0..255)\n"
         "#    -G-:   Green color component (0..255)\n"
         "#    -B-:   Blue color component (0..255)\n"
         "#    -A-:   Label transparency (0.00 .. 1.00)\n"
         "#    VIS:   Label visibility (0 or 1)\n"
         "#    IDX:   Label mesh visibility (0 or 1)\n"
         "#  LABEL:   Label description \n"
         "################################################\n";
  auto line = [&](int idx, const int rgb[3], int alpha, int vis, const std::string& name)
  {
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%5d %5d %4d %4d %8d %2d %2d    \"", idx, rgb[0], rgb[1],
      rgb[2], alpha, vis, vis);
    // A quote would end the name early in ITK-SNAP's reader.
    std::string clean = name;
    std::replace(clean.begin(), clean.end(), '"', '\'');
    std::replace_if(
      clean.begin(), clean.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
    out << buf << clean << "\"\n";
  };
  const int black[3] = { 0, 0, 0 };
  line(0, black, 0, 0, "Clear Label");
  std::vector<Tissue> sorted = this->Tissues;
  std::sort(sorted.begin(), sorted.end(),
    [](const Tissue& a, const Tissue& b) { return a.Label < b.Label; });
  std::string anchored;
  for (const Tissue& t : sorted)
  {
    anchored += t.Anchored ? " " + std::to_string(t.Label) : std::string();
  }
  if (!anchored.empty())
  {
    out << AnchoredComment << anchored << "\n";
  }
  for (const Tissue& t : sorted)
  {
    int rgb[3];
    for (int c = 0; c < 3; ++c)
    {
      rgb[c] = static_cast<int>(std::lround(std::min(1.0, std::max(0.0, t.Color[c])) * 255.0));
    }
    line(t.Label, rgb, 1, t.Visible ? 1 : 0,
      t.Name.empty() ? "Label " + std::to_string(t.Label) : t.Name);
  }
  return out.str();
}

bool vtkChainMailTissueTable::WriteITKSnapLabels(const std::string& path) const
{
  return this->WriteText(path, this->ToITKSnapLabels());
}
