#include "vtkChainMailTissueTable.h"

#include "vtkChainMailOutputFile.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <unordered_set>

#include <sys/stat.h>

vtkStandardNewMacro(vtkChainMailTissueTable);

namespace
{
using json = nlohmann::json;

// 16 MiB: thousands of times any real table.
constexpr long long MaximumFileBytes = 16LL << 20;

std::string Label(const vtkChainMailTissueTable::Tissue& t)
{
  std::ostringstream os;
  os << "tissue " << t.Label;
  if (!t.Name.empty())
  {
    os << " (\"" << t.Name << "\")";
  }
  return os.str();
}

// A ratio is a number or an [i, j, k] triple.
bool ReadRatio(const json& entry, const char* key, double out[3], std::string& why)
{
  auto it = entry.find(key);
  if (it == entry.end())
  {
    return true;
  }
  if (it->is_number())
  {
    std::fill_n(out, 3, it->get<double>());
    return true;
  }
  if (it->is_array() && it->size() == 3 &&
    std::all_of(it->begin(), it->end(), [](const json& v) { return v.is_number(); }))
  {
    for (int a = 0; a < 3; ++a)
    {
      out[a] = (*it)[a].get<double>();
    }
    return true;
  }
  why = std::string(key) + " must be a number or an [i, j, k] array of numbers";
  return false;
}

json Ratio(const double v[3])
{
  if (v[0] == v[1] && v[1] == v[2])
  {
    return v[0];
  }
  return json::array({ v[0], v[1], v[2] });
}

bool InRange(double v, double lo, double hi)
{
  return std::isfinite(v) && v >= lo && v <= hi;
}
}

namespace
{
// tear_stretch must pass every stretch ratio; the message names the value and the limit it
// failed against (with its axis when the stretch is anisotropic). One form for every bad
// value, 0 included (JSON's way of asking for what absence already means).
bool TearStretchHolds(
  const vtkChainMailTissueTable::Tissue& t, vtkChainMailTissueTable::Problem& problem)
{
  const int a = static_cast<int>(std::max_element(t.Stretch, t.Stretch + 3) - t.Stretch);
  if (t.TearStretch > t.Stretch[a] && std::isfinite(t.TearStretch))
  {
    return true;
  }
  std::ostringstream rule;
  rule << "> stretch";
  if (!(t.Stretch[0] == t.Stretch[1] && t.Stretch[1] == t.Stretch[2]))
  {
    rule << " along "
         << "ijk"[a];
  }
  rule << ", " << t.Stretch[a] << " (leave it out: never tears)";
  problem.Field = "tear_stretch";
  problem.Value = t.TearStretch;
  problem.Rule = rule.str();
  return false;
}
}

vtkChainMailTissueTable::vtkChainMailTissueTable() = default;
vtkChainMailTissueTable::~vtkChainMailTissueTable() = default;

//------------------------------------------------------------------------------
bool vtkChainMailTissueTable::Check(const Tissue& t, Problem& problem)
{
  problem = Problem();
  if (t.Label <= 0)
  {
    problem.Field = "label";
    problem.Value = t.Label;
    problem.Rule = "> 0 (0 is not part of the object)";
    return false;
  }
  for (int a = 0; a < 3; ++a)
  {
    const char* field = nullptr;
    const char* rule = nullptr;
    double value = 0.0;
    if (!(InRange(t.Compression[a], 0.0, 1.0) && t.Compression[a] > 0.0))
    {
      field = "compression", rule = "in (0, 1]", value = t.Compression[a];
    }
    else if (!InRange(t.Stretch[a], 1.0, HUGE_VAL))
    {
      field = "stretch", rule = ">= 1", value = t.Stretch[a];
    }
    else if (!InRange(t.Shear[a], 0.0, HUGE_VAL))
    {
      field = "shear", rule = ">= 0", value = t.Shear[a];
    }
    else if (!InRange(t.ElasticCompression[a], t.Compression[a], 1.0))
    {
      field = "elastic_compression", rule = "in [compression, 1]", value = t.ElasticCompression[a];
    }
    else if (!InRange(t.ElasticStretch[a], 1.0, t.Stretch[a]))
    {
      field = "elastic_stretch", rule = "in [1, stretch]", value = t.ElasticStretch[a];
    }
    else if (!InRange(t.ElasticShear[a], 0.0, t.Shear[a]))
    {
      field = "elastic_shear", rule = "in [0, shear]", value = t.ElasticShear[a];
    }
    if (field)
    {
      problem.Field = field;
      problem.Axis = a;
      problem.Value = value;
      problem.Rule = rule;
      return false;
    }
  }
  if (t.TearStretch != 0.0 && !TearStretchHolds(t, problem))
  {
    return false;
  }
  if (!InRange(t.Relaxation, 0.0, 1.0))
  {
    problem.Field = "relaxation";
    problem.Value = t.Relaxation;
    problem.Rule = "in [0, 1]";
    return false;
  }
  for (int c = 0; c < 3; ++c)
  {
    if (!InRange(t.Color[c], 0.0, 1.0))
    {
      problem.Field = "color";
      problem.Value = t.Color[c];
      problem.Rule = "in [0, 1]";
      return false;
    }
  }
  return true;
}

std::string vtkChainMailTissueTable::Problem::Describe() const
{
  std::ostringstream os;
  if (this->Field == "label")
  {
    os << "labels must be " << this->Rule;
  }
  else if (this->Field == "color")
  {
    os << "color components must be " << this->Rule;
  }
  else
  {
    os << this->Field;
    if (this->Axis >= 0)
    {
      const char axis[3] = { 'i', 'j', 'k' };
      os << " along " << axis[this->Axis];
    }
    os << " is " << this->Value << ", must be " << this->Rule;
  }
  return os.str();
}

bool vtkChainMailTissueTable::Validate(const Tissue& t, std::string& why)
{
  Problem problem;
  if (Check(t, problem))
  {
    why.clear();
    return true;
  }
  // The label problem names the bad label itself, the others the tissue.
  why = (problem.Field == "label" ? "tissue label " + std::to_string(t.Label) : Label(t)) + ": " +
    problem.Describe();
  return false;
}

bool vtkChainMailTissueTable::SetTissue(const Tissue& tissue)
{
  if (!Validate(tissue, this->LastError))
  {
    return false;
  }
  auto it = std::find_if(this->Tissues.begin(), this->Tissues.end(),
    [&](const Tissue& t) { return t.Label == tissue.Label; });
  if (it != this->Tissues.end())
  {
    *it = tissue;
  }
  else
  {
    this->Tissues.push_back(tissue);
  }
  this->Modified();
  return true;
}

bool vtkChainMailTissueTable::RemoveTissue(int label)
{
  auto it = std::find_if(
    this->Tissues.begin(), this->Tissues.end(), [&](const Tissue& t) { return t.Label == label; });
  if (it == this->Tissues.end())
  {
    return false;
  }
  this->Tissues.erase(it);
  this->Modified();
  return true;
}

void vtkChainMailTissueTable::RemoveAllTissues()
{
  this->Tissues.clear();
  this->Modified();
}

const vtkChainMailTissueTable::Tissue* vtkChainMailTissueTable::FindTissue(int label) const
{
  for (const Tissue& t : this->Tissues)
  {
    if (t.Label == label)
    {
      return &t;
    }
  }
  return nullptr;
}

//------------------------------------------------------------------------------
bool vtkChainMailTissueTable::ParseJSON(const std::string& text)
{
  json doc;
  try
  {
    doc = json::parse(text);
  }
  catch (const json::exception& e)
  {
    // "[json.exception.parse_error.101] parse error at line 1, column 46: syntax error while
    // parsing value - number overflow parsing '1e400'": keep the position and the reason.
    const std::string what = e.what();
    const std::size_t at = what.find(" at line ");
    // "[json.exception.out_of_range.406] number overflow parsing '1e400'" has no position.
    const std::size_t dash = what.rfind(" - "), bracket = what.find("] ");
    const std::string reason = dash != std::string::npos ? what.substr(dash + 3)
      : bracket != std::string::npos                     ? what.substr(bracket + 2)
                                                         : std::string();
    std::string where =
      at == std::string::npos ? std::string() : what.substr(at, what.find(':', at) - at);
    const std::size_t quote = reason.find('\'');
    if (where.empty() && quote != std::string::npos)
    {
      // Locate the quoted token ("1e400") in the text for the position.
      const std::string token = reason.substr(quote + 1, reason.find('\'', quote + 1) - quote - 1);
      const std::size_t found = token.empty() ? std::string::npos : text.find(token);
      if (found != std::string::npos)
      {
        const std::size_t lineStart = text.rfind('\n', found);
        const long line = 1 + std::count(text.begin(), text.begin() + found, '\n');
        const std::size_t column = found - (lineStart == std::string::npos ? 0 : lineStart + 1) + 1;
        where = " at line " + std::to_string(line) + ", column " + std::to_string(column);
      }
    }
    this->LastError = "invalid JSON" + where + (reason.empty() ? std::string() : ": " + reason);
    return false;
  }
  if (!doc.is_object() || !doc.contains("tissues") || !doc["tissues"].is_array())
  {
    this->LastError = "expected an object with a \"tissues\" array";
    return false;
  }
  std::vector<Tissue> tissues;
  std::vector<std::string> warnings;
  std::unordered_set<int> seen;
  for (const json& entry : doc["tissues"])
  {
    Tissue t;
    bool zeroTear = false;
    if (!entry.is_object() || !entry.contains("label") || !entry["label"].is_number_integer())
    {
      std::ostringstream err;
      err << "tissue entry " << tissues.size() + 1 << ": needs an integer \"label\"";
      this->LastError = err.str();
      return false;
    }
    // get<int>() would wrap 4294967298 to 2: check the range on the JSON number itself.
    const json& label = entry["label"];
    const bool inRange = label.is_number_unsigned()
      ? label.get<std::uint64_t>() <= static_cast<std::uint64_t>(INT_MAX)
      : label.get<std::int64_t>() >= INT_MIN && label.get<std::int64_t>() <= INT_MAX;
    if (!inRange)
    {
      std::ostringstream err;
      err << "tissue entry " << tissues.size() + 1 << ": label " << label.dump()
          << " is outside the label range " << INT_MIN << ".." << INT_MAX;
      this->LastError = err.str();
      return false;
    }
    t.Label = label.get<int>();
    if (entry.contains("name"))
    {
      if (!entry["name"].is_string())
      {
        this->LastError = Label(t) + ": name must be a string";
        return false;
      }
      t.Name = entry["name"].get<std::string>();
    }
    std::string why;
    const bool ok = ReadRatio(entry, "compression", t.Compression, why) &&
      ReadRatio(entry, "stretch", t.Stretch, why) && ReadRatio(entry, "shear", t.Shear, why) &&
      ReadRatio(entry, "elastic_compression", t.ElasticCompression, why) &&
      ReadRatio(entry, "elastic_stretch", t.ElasticStretch, why) &&
      ReadRatio(entry, "elastic_shear", t.ElasticShear, why) &&
      ReadRatio(entry, "color", t.Color, why);
    if (!ok)
    {
      this->LastError = Label(t) + ": " + why;
      return false;
    }
    if (entry.contains("relaxation"))
    {
      if (!entry["relaxation"].is_number())
      {
        this->LastError = Label(t) + ": relaxation must be a number";
        return false;
      }
      t.Relaxation = entry["relaxation"].get<double>();
    }
    if (entry.contains("tear_stretch"))
    {
      if (!entry["tear_stretch"].is_number())
      {
        this->LastError = Label(t) + ": tear_stretch must be a number";
        return false;
      }
      t.TearStretch = entry["tear_stretch"].get<double>();
      zeroTear = t.TearStretch == 0.0; // reported after the limits it is measured against
    }
    if (entry.contains("visible"))
    {
      if (!entry["visible"].is_boolean())
      {
        this->LastError = Label(t) + ": visible must be true or false";
        return false;
      }
      t.Visible = entry["visible"].get<bool>();
    }
    if (entry.contains("anchored"))
    {
      if (!entry["anchored"].is_boolean())
      {
        this->LastError = Label(t) + ": anchored must be true or false";
        return false;
      }
      t.Anchored = entry["anchored"].get<bool>();
    }
    // Unknown keys are kept for tables of later versions, but a misspelt one ("anchor")
    // silently leaves its default: each is reported. Keys that start with '_' are comments.
    static const char* const known[] = { "label", "name", "compression", "stretch", "shear",
      "elastic_compression", "elastic_stretch", "elastic_shear", "relaxation", "visible",
      "anchored", "color", "tear_stretch" };
    for (const auto& item : entry.items())
    {
      const std::string& key = item.key();
      if (!key.empty() && key[0] != '_' &&
        std::find_if(std::begin(known), std::end(known), [&](const char* k) { return key == k; }) ==
          std::end(known))
      {
        warnings.push_back(Label(t) + ": unknown key " + json(key).dump() + " ignored");
      }
    }
    if (!Validate(t, this->LastError))
    {
      return false;
    }
    Problem tear;
    if (zeroTear && !TearStretchHolds(t, tear))
    {
      this->LastError = Label(t) + ": " + tear.Describe();
      return false;
    }
    // A set, not a scan of the tissues so far: a table of many entries stays linear.
    if (!seen.insert(t.Label).second)
    {
      this->LastError = Label(t) + ": label appears twice";
      return false;
    }
    tissues.push_back(t);
  }
  this->Tissues = tissues;
  this->Warnings = warnings;
  this->LastError.clear();
  this->Modified();
  return true;
}

bool vtkChainMailTissueTable::ReadJSON(const std::string& path)
{
  // The reason and the file are kept apart, and joined once here.
  auto fail = [this, &path](const std::string& reason)
  {
    this->LastErrorReason = reason;
    this->LastError = path + ": " + reason;
    return false;
  };
  // A regular file only (a FIFO would block), and of a bounded size: a table is a few KiB,
  // and parsing an arbitrary one would need many times its size in memory.
  struct stat st;
  if (::stat(path.c_str(), &st) != 0)
  {
    return fail("cannot be read");
  }
  if (!S_ISREG(st.st_mode))
  {
    return fail("not a regular file");
  }
  if (st.st_size > MaximumFileBytes)
  {
    return fail(std::to_string(st.st_size) + " bytes, more than the " +
      std::to_string(MaximumFileBytes) + " a tissue table may have");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    return fail("cannot be read");
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (!this->ParseJSON(text.str()))
  {
    return fail(this->LastError);
  }
  this->LastErrorReason.clear();
  return true;
}

std::string vtkChainMailTissueTable::ToJSON() const
{
  json tissues = json::array();
  for (const Tissue& t : this->Tissues)
  {
    tissues.push_back({ { "label", t.Label }, { "name", t.Name },
      { "color", json::array({ t.Color[0], t.Color[1], t.Color[2] }) },
      { "compression", Ratio(t.Compression) }, { "stretch", Ratio(t.Stretch) },
      { "shear", Ratio(t.Shear) }, { "elastic_compression", Ratio(t.ElasticCompression) },
      { "elastic_stretch", Ratio(t.ElasticStretch) }, { "elastic_shear", Ratio(t.ElasticShear) },
      { "relaxation", t.Relaxation } });
    if (!t.Visible)
    {
      tissues.back()["visible"] = false; // only when hidden: older readers see the same text
    }
    if (t.Anchored)
    {
      tissues.back()["anchored"] = true; // likewise only when set
    }
    if (t.TearStretch > 0.0)
    {
      tissues.back()["tear_stretch"] = t.TearStretch;
    }
  }
  return json{ { "tissues", tissues } }.dump(2) + "\n";
}

bool vtkChainMailTissueTable::WriteJSON(const std::string& path) const
{
  return this->WriteText(path, this->ToJSON());
}

bool vtkChainMailTissueTable::WriteText(const std::string& path, const std::string& text) const
{
  std::string why;
  if (!vtkChainMailOutputFile::WriteText(path, text, why))
  {
    this->LastError = "cannot write " + path + (why.empty() ? "" : ": " + why);
    return false;
  }
  return true;
}

//------------------------------------------------------------------------------
void vtkChainMailTissueTable::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "NumberOfTissues: " << this->Tissues.size() << "\n";
  for (const Tissue& t : this->Tissues)
  {
    os << indent.GetNextIndent() << Label(t) << ": compression " << t.Compression[0] << ", stretch "
       << t.Stretch[0] << ", shear " << t.Shear[0] << ", relaxation " << t.Relaxation
       << (t.Anchored ? ", anchored" : "") << "\n";
  }
}
