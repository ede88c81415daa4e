// File helpers of ChainMail::Session: atomic writes, base64, zlib, checksums.
#include "vtkChainMailSessionInternals.h"

#include "vtkChainMailOutputFile.h"

#include "vtkPlane.h"
#include "vtkPointData.h"
#include "vtkSphere.h"

#include <nlohmann/json.hpp>
#include <zlib.h>

#include <algorithm>
#include <cmath>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <unistd.h>

namespace chainmail
{
namespace session
{
std::string Quote(const std::string& text)
{
  return vtkChainMailOutputFile::Quote(text); // one escaping rule for every message
}

bool ReadTextFile(
  const std::string& path, const std::string& role, std::string& text, std::string& why)
{
  std::error_code ec;
  if (path.empty())
  {
    why = "no " + role + " given";
    return false;
  }
  if (!std::filesystem::exists(path, ec))
  {
    why = "the " + role + " " + Quote(path) + " does not exist";
    return false;
  }
  if (std::filesystem::is_directory(path, ec))
  {
    why = "the " + role + " " + Quote(path) + " is a folder, not a file";
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    why = "cannot open the " + role + " " + Quote(path) + ": " + std::strerror(errno);
    return false;
  }
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad())
  {
    why = "error reading the " + role + " " + Quote(path) + ": " + std::strerror(errno);
    return false;
  }
  text = s.str();
  return true;
}

bool WriteFileAtomically(const std::string& path, const std::string& bytes, std::string& why)
{
  // The project's one write-then-rename (vtkChainMailOutputFile): a staging folder beside the
  // file, removed on failure and on an ending signal (vtkChainMailOutputFile).
  if (path.empty())
  {
    why = "no file name given";
    return false;
  }
  if (!vtkChainMailOutputFile::WriteText(path, bytes, why))
  {
    if (why.empty())
    {
      why = "error writing " + Quote(path) + ": " + std::strerror(errno);
    }
    return false;
  }
  return true;
}

bool SamePath(const std::string& a, const std::string& b)
{
  if (a.empty() || b.empty())
  {
    return false;
  }
  std::error_code ec;
  if (std::filesystem::exists(a, ec) && std::filesystem::exists(b, ec))
  {
    return std::filesystem::equivalent(a, b, ec);
  }
  return std::filesystem::absolute(a, ec).lexically_normal() ==
    std::filesystem::absolute(b, ec).lexically_normal();
}

namespace
{
const char* const Alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
}

std::string Base64Encode(const std::string& bytes)
{
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3)
  {
    const uint32_t v = (uint32_t(uint8_t(bytes[i])) << 16) |
      (uint32_t(uint8_t(bytes[i + 1])) << 8) | uint8_t(bytes[i + 2]);
    out += Alphabet[(v >> 18) & 63];
    out += Alphabet[(v >> 12) & 63];
    out += Alphabet[(v >> 6) & 63];
    out += Alphabet[v & 63];
  }
  if (i < bytes.size())
  {
    uint32_t v = uint32_t(uint8_t(bytes[i])) << 16;
    if (i + 1 < bytes.size())
    {
      v |= uint32_t(uint8_t(bytes[i + 1])) << 8;
    }
    out += Alphabet[(v >> 18) & 63];
    out += Alphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? Alphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

bool Base64Decode(const std::string& text, std::string& bytes)
{
  int8_t table[256];
  std::memset(table, -1, sizeof(table));
  for (int c = 0; c < 64; ++c)
  {
    table[static_cast<unsigned char>(Alphabet[c])] = static_cast<int8_t>(c);
  }
  if (text.size() % 4 != 0)
  {
    return false;
  }
  bytes.clear();
  bytes.reserve(text.size() / 4 * 3);
  for (size_t i = 0; i < text.size(); i += 4)
  {
    int v[4];
    int pad = 0;
    for (int n = 0; n < 4; ++n)
    {
      const unsigned char c = static_cast<unsigned char>(text[i + n]);
      if (c == '=' && i + 4 == text.size() && n >= 2)
      {
        v[n] = 0;
        ++pad;
        continue;
      }
      if (pad || table[c] < 0)
      {
        return false;
      }
      v[n] = table[c];
    }
    const uint32_t x =
      (uint32_t(v[0]) << 18) | (uint32_t(v[1]) << 12) | (uint32_t(v[2]) << 6) | uint32_t(v[3]);
    bytes += static_cast<char>((x >> 16) & 255);
    if (pad < 2)
    {
      bytes += static_cast<char>((x >> 8) & 255);
    }
    if (pad < 1)
    {
      bytes += static_cast<char>(x & 255);
    }
  }
  return true;
}

bool Compress(const std::string& bytes, std::string& out)
{
  uLongf size = compressBound(static_cast<uLong>(bytes.size()));
  out.resize(size);
  if (compress2(reinterpret_cast<Bytef*>(&out[0]), &size,
        reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uLong>(bytes.size()),
        Z_BEST_SPEED) != Z_OK)
  {
    return false;
  }
  out.resize(size);
  return true;
}

bool Decompress(const std::string& bytes, size_t size, std::string& out)
{
  out.resize(size);
  uLongf got = static_cast<uLongf>(size);
  if (uncompress(reinterpret_cast<Bytef*>(size ? &out[0] : nullptr), &got,
        reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uLong>(bytes.size())) != Z_OK ||
    got != size)
  {
    return false;
  }
  return true;
}

namespace
{
uint64_t Fnv(const void* data, size_t n, uint64_t h = 1469598103934665603ull)
{
  const unsigned char* p = static_cast<const unsigned char*>(data);
  // Eight independent lanes would be faster; one pass over a scan is a few ms anyway.
  for (size_t i = 0; i < n; ++i)
  {
    h = (h ^ p[i]) * 1099511628211ull;
  }
  return h;
}

std::string Hex(uint64_t h)
{
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}
}

std::string ArrayChecksum(vtkDataArray* array)
{
  if (!array)
  {
    return std::string();
  }
  const int type = array->GetDataType();
  const vtkIdType n = array->GetNumberOfValues();
  uint64_t h = Fnv(&type, sizeof(type));
  h = Fnv(&n, sizeof(n), h);
  return Hex(Fnv(array->GetVoidPointer(0), static_cast<size_t>(n) * array->GetDataTypeSize(), h));
}

std::string ImageChecksum(vtkImageData* image)
{
  if (!image || !image->GetPointData()->GetScalars())
  {
    return std::string();
  }
  int dims[3];
  image->GetDimensions(dims);
  vtkDataArray* s = image->GetPointData()->GetScalars();
  const int type = s->GetDataType();
  uint64_t h = Fnv(dims, sizeof(dims));
  h = Fnv(&type, sizeof(type), h);
  const vtkIdType n = s->GetNumberOfValues();
  return Hex(Fnv(s->GetVoidPointer(0), static_cast<size_t>(n) * s->GetDataTypeSize(), h));
}
//------------------------------------------------------------------------------
using json = nlohmann::json;

namespace
{
json Triple(const double v[3])
{
  return json::array({ v[0], v[1], v[2] });
}

bool ReadTriple(const json& j, const char* key, double out[3], std::string& why)
{
  auto it = j.find(key);
  if (it == j.end() || !it->is_array() || it->size() != 3 ||
    !std::all_of(it->begin(), it->end(), [](const json& v) { return v.is_number(); }))
  {
    why = std::string("\"") + key + "\" must be an array of 3 numbers";
    return false;
  }
  for (int a = 0; a < 3; ++a)
  {
    out[a] = (*it)[a].get<double>();
  }
  return true;
}

template <typename T>
std::string Pack(const std::vector<T>& v)
{
  std::string raw(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  std::string z;
  Compress(raw, z);
  return Base64Encode(z);
}

template <typename T>
bool Unpack(const json& j, const char* key, size_t count, std::vector<T>& v, std::string& why)
{
  auto it = j.find(key);
  std::string z, raw;
  if (it == j.end() || !it->is_string() || !Base64Decode(it->get<std::string>(), z) ||
    !Decompress(z, count * sizeof(T), raw))
  {
    why = std::string("the \"") + key + "\" data is missing or corrupt";
    return false;
  }
  v.resize(count);
  if (count)
  {
    std::memcpy(v.data(), raw.data(), raw.size());
  }
  return true;
}

json RecordToJSON(const vtkChainMailUndoHistory::Record& r)
{
  json j;
  j["label"] = r.Label;
  j["count"] = r.Ids.size();
  // Ids ascend: store their differences, which compress to almost nothing.
  std::vector<int64_t> deltas(r.Ids.size());
  int64_t previous = 0;
  for (size_t n = 0; n < r.Ids.size(); ++n)
  {
    deltas[n] = static_cast<int64_t>(r.Ids[n]) - previous;
    previous = static_cast<int64_t>(r.Ids[n]);
  }
  j["ids"] = Pack(deltas);
  j["before"] = Pack(r.Before);
  j["after"] = Pack(r.After);
  std::vector<int64_t> pins(r.PinsFlipped.begin(), r.PinsFlipped.end());
  j["pins_count"] = pins.size();
  j["pins"] = Pack(pins);
  if (r.HasObstacles)
  {
    j["obstacles_before"] = json::parse(r.ObstaclesBefore);
    j["obstacles_after"] = json::parse(r.ObstaclesAfter);
  }
  if (!r.SeveredIds.empty())
  {
    std::vector<int64_t> severed(r.SeveredIds.size());
    int64_t last = 0;
    for (size_t n = 0; n < r.SeveredIds.size(); ++n)
    {
      severed[n] = static_cast<int64_t>(r.SeveredIds[n]) - last;
      last = static_cast<int64_t>(r.SeveredIds[n]);
    }
    j["severed_count"] = severed.size();
    j["severed_ids"] = Pack(severed);
    j["severed_before"] = Pack(r.SeveredBefore);
    j["severed_after"] = Pack(r.SeveredAfter);
  }
  if (r.HasTissues)
  {
    j["tissues_before"] = json::parse(r.TissuesBefore);
    j["tissues_after"] = json::parse(r.TissuesAfter);
  }
  return j;
}

bool RecordFromJSON(const json& j, vtkChainMailUndoHistory::Record& r, std::string& why)
{
  if (!j.is_object() || !j.contains("label") || !j["label"].is_string() || !j.contains("count") ||
    !j["count"].is_number_unsigned() || !j.contains("pins_count") ||
    !j["pins_count"].is_number_unsigned())
  {
    why = "an undo record lacks its label or counts";
    return false;
  }
  r.Label = j["label"].get<std::string>();
  const size_t count = j["count"].get<size_t>();
  const size_t pinsCount = j["pins_count"].get<size_t>();
  if (count > (size_t(1) << 34) || pinsCount > (size_t(1) << 34))
  {
    why = "an undo record is implausibly large";
    return false;
  }
  std::vector<int64_t> deltas, pins;
  if (!Unpack(j, "ids", count, deltas, why) || !Unpack(j, "before", 3 * count, r.Before, why) ||
    !Unpack(j, "after", 3 * count, r.After, why) || !Unpack(j, "pins", pinsCount, pins, why))
  {
    why = "undo record \"" + r.Label + "\": " + why;
    return false;
  }
  r.Ids.resize(count);
  int64_t id = 0;
  for (size_t n = 0; n < count; ++n)
  {
    id += deltas[n];
    r.Ids[n] = static_cast<vtkIdType>(id);
  }
  r.PinsFlipped.assign(pins.begin(), pins.end());
  r.HasObstacles = j.contains("obstacles_before") && j.contains("obstacles_after");
  if (r.HasObstacles)
  {
    r.ObstaclesBefore = j["obstacles_before"].dump();
    r.ObstaclesAfter = j["obstacles_after"].dump();
    std::vector<Obstacle> check;
    if (!ObstaclesFromJSON(r.ObstaclesBefore, check, why) ||
      !ObstaclesFromJSON(r.ObstaclesAfter, check, why))
    {
      why = "undo record \"" + r.Label + "\": " + why;
      return false;
    }
  }
  if (j.contains("severed_count"))
  {
    const size_t severed = j["severed_count"].is_number_unsigned()
      ? j["severed_count"].get<size_t>()
      : (size_t(1) << 40);
    std::vector<int64_t> deltas;
    if (severed > (size_t(1) << 34) || !Unpack(j, "severed_ids", severed, deltas, why) ||
      !Unpack(j, "severed_before", severed, r.SeveredBefore, why) ||
      !Unpack(j, "severed_after", severed, r.SeveredAfter, why))
    {
      why = "undo record \"" + r.Label +
        "\": its severed links: " + (why.empty() ? std::string("implausibly many") : why);
      return false;
    }
    r.SeveredIds.resize(severed);
    int64_t at = 0;
    for (size_t n = 0; n < severed; ++n)
    {
      at += deltas[n];
      r.SeveredIds[n] = static_cast<vtkIdType>(at);
    }
  }
  r.HasTissues = j.contains("tissues_before") && j.contains("tissues_after");
  if (r.HasTissues)
  {
    r.TissuesBefore = j["tissues_before"].dump();
    r.TissuesAfter = j["tissues_after"].dump();
    for (const std::string* text : { &r.TissuesBefore, &r.TissuesAfter })
    {
      vtkNew<vtkChainMailTissueTable> check;
      if (!check->ParseJSON(*text))
      {
        why = "undo record \"" + r.Label + "\": its tissue table: " + check->GetLastError();
        return false;
      }
    }
  }
  return true;
}

json SegmentationToJSON(const vtkChainMailSession::SegmentationSettings& s)
{
  json j;
  j["method"] = s.Method;
  json rules = json::array();
  for (const auto& t : s.Thresholds)
  {
    rules.push_back({ { "lower", t.Lower }, { "upper", t.Upper }, { "label", t.Label } });
  }
  j["thresholds"] = rules;
  j["otsu_thresholds"] = s.NumberOfOtsuThresholds;
  j["seed"] = { s.Seed[0], s.Seed[1], s.Seed[2] };
  j["seed_lower"] = s.SeedLower;
  j["seed_upper"] = s.SeedUpper;
  j["seed_label"] = s.SeedLabel;
  j["confidence_multiplier"] = s.ConfidenceMultiplier;
  j["confidence_iterations"] = s.ConfidenceIterations;
  j["smoothing_sigma"] = s.SmoothingSigma;
  j["fill_holes"] = s.FillHoles;
  j["keep_largest_component"] = s.KeepLargestComponent;
  return j;
}

void SegmentationFromJSON(const json& j, vtkChainMailSession::SegmentationSettings& s)
{
  s.Method = j.value("method", 0);
  s.Thresholds.clear();
  for (const json& r : j.value("thresholds", json::array()))
  {
    s.Thresholds.push_back({ r.value("lower", 0.0), r.value("upper", 0.0), r.value("label", 1) });
  }
  s.NumberOfOtsuThresholds = j.value("otsu_thresholds", 2);
  if (j.contains("seed") && j["seed"].is_array() && j["seed"].size() == 3)
  {
    for (int a = 0; a < 3; ++a)
    {
      s.Seed[a] = j["seed"][a].get<int>();
    }
  }
  s.SeedLower = j.value("seed_lower", 0.0);
  s.SeedUpper = j.value("seed_upper", 0.0);
  s.SeedLabel = j.value("seed_label", 1);
  s.ConfidenceMultiplier = j.value("confidence_multiplier", 2.5);
  s.ConfidenceIterations = j.value("confidence_iterations", 3);
  s.SmoothingSigma = j.value("smoothing_sigma", 0.0);
  s.FillHoles = j.value("fill_holes", false);
  s.KeepLargestComponent = j.value("keep_largest_component", false);
}

json BuildToJSON(const vtkChainMailSession::BuildSettings& b)
{
  json j;
  j["stride"] = { b.Stride[0], b.Stride[1], b.Stride[2] };
  j["target_elements"] = b.TargetElementCount;
  j["use_crop"] = b.UseCrop;
  j["crop"] = { b.Crop[0], b.Crop[1], b.Crop[2], b.Crop[3], b.Crop[4], b.Crop[5] };
  j["crop_to_labels"] = b.CropToLabels;
  j["maximum_bytes"] = b.MaximumBytes;
  return j;
}

void BuildFromJSON(const json& j, vtkChainMailSession::BuildSettings& b)
{
  if (j.contains("stride") && j["stride"].is_array() && j["stride"].size() == 3)
  {
    for (int a = 0; a < 3; ++a)
    {
      b.Stride[a] = j["stride"][a].get<int>();
    }
  }
  b.TargetElementCount = j.value("target_elements", vtkIdType(0));
  b.UseCrop = j.value("use_crop", false);
  if (j.contains("crop") && j["crop"].is_array() && j["crop"].size() == 6)
  {
    for (int a = 0; a < 6; ++a)
    {
      b.Crop[a] = j["crop"][a].get<int>();
    }
  }
  b.CropToLabels = j.value("crop_to_labels", true);
  b.MaximumBytes = j.value("maximum_bytes", 0.0);
}
}

bool ValidObstacle(Obstacle& o, std::string& why)
{
  const double* vs[2] = { o.Center, o.Normal };
  for (const double* v : vs)
  {
    if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
    {
      why = "the obstacle has a non-finite coordinate";
      return false;
    }
  }
  if (o.Type == vtkChainMailSession::SPHERE)
  {
    if (!std::isfinite(o.Radius) || !(o.Radius > 0.0))
    {
      why = "a sphere needs a radius > 0";
      return false;
    }
    return true;
  }
  if (o.Type == vtkChainMailSession::PLANE)
  {
    const double n =
      std::sqrt(o.Normal[0] * o.Normal[0] + o.Normal[1] * o.Normal[1] + o.Normal[2] * o.Normal[2]);
    if (!(n > 0.0))
    {
      why = "a plane needs a non-zero normal";
      return false;
    }
    for (double& c : o.Normal)
    {
      c /= n;
    }
    return true;
  }
  why = "unknown obstacle type " + std::to_string(o.Type);
  return false;
}

vtkSmartPointer<vtkImplicitFunction> MakeObstacleFunction(const Obstacle& o)
{
  if (o.Type == vtkChainMailSession::PLANE)
  {
    vtkNew<vtkPlane> plane;
    plane->SetOrigin(o.Center);
    plane->SetNormal(o.Normal);
    return plane.GetPointer();
  }
  vtkNew<vtkSphere> sphere;
  sphere->SetCenter(o.Center);
  sphere->SetRadius(o.Radius);
  return sphere.GetPointer();
}

std::string ObstaclesToJSON(const std::vector<Obstacle>& obstacles)
{
  json list = json::array();
  for (const Obstacle& o : obstacles)
  {
    if (o.Type == vtkChainMailSession::PLANE)
    {
      list.push_back(
        { { "type", "plane" }, { "origin", Triple(o.Center) }, { "normal", Triple(o.Normal) } });
    }
    else
    {
      list.push_back(
        { { "type", "sphere" }, { "center", Triple(o.Center) }, { "radius", o.Radius } });
    }
  }
  return list.dump();
}

bool ObstaclesFromJSON(const std::string& text, std::vector<Obstacle>& obstacles, std::string& why)
{
  json list = json::parse(text, nullptr, false);
  if (!list.is_array())
  {
    why = "the obstacle list is not a JSON array";
    return false;
  }
  std::vector<Obstacle> out;
  for (const json& j : list)
  {
    Obstacle o;
    const std::string type = j.is_object() ? j.value("type", "") : "";
    if (type == "sphere")
    {
      o.Type = vtkChainMailSession::SPHERE;
      if (!ReadTriple(j, "center", o.Center, why) || !j.contains("radius") ||
        !j["radius"].is_number())
      {
        why = "a sphere obstacle needs \"center\" and \"radius\"";
        return false;
      }
      o.Radius = j["radius"].get<double>();
    }
    else if (type == "plane")
    {
      o.Type = vtkChainMailSession::PLANE;
      if (!ReadTriple(j, "origin", o.Center, why) || !ReadTriple(j, "normal", o.Normal, why))
      {
        why = "a plane obstacle needs \"origin\" and \"normal\"";
        return false;
      }
    }
    else
    {
      why = "an obstacle's \"type\" must be \"sphere\" or \"plane\"";
      return false;
    }
    if (!ValidObstacle(o, why))
    {
      return false;
    }
    out.push_back(o);
  }
  obstacles.swap(out);
  return true;
}

namespace
{
const char* const FormatName = "chainmail-session";
const int FormatVersion = 1;
}

bool FormatSessionFile(
  SessionFileData& d, vtkDataArray* state, vtkDataArray* rest, std::string& text, std::string& why)
{
  json j;
  j["format"] = FormatName;
  j["version"] = FormatVersion;
  j["byte_order"] = "little";
  j["scan"] = { { "path", d.ScanPath }, { "series", d.Series }, { "checksum", d.ScanChecksum } };
  j["labels"] = { { "source", d.LabelsSource }, { "path", d.LabelsPath },
    { "checksum", d.LabelsChecksum } };
  j["segmentation"] = SegmentationToJSON(d.Segmentation);
  j["build"] = BuildToJSON(d.Build);
  j["tissues"] = json::parse(d.TissuesJSON.empty() ? "{\"tissues\": []}" : d.TissuesJSON);
  j["tissue_table_path"] = d.TissueTablePath;
  j["obstacles"] = json::parse(ObstaclesToJSON(d.Obstacles));
  j["relaxation"] = { { "playing", d.RelaxationPlaying },
    { "sweeps_per_step", d.RelaxationSweepsPerStep }, { "tolerance", d.RelaxationTolerance } };
  if (d.HasObject)
  {
    if (!state || !rest || state->GetDataType() != rest->GetDataType() ||
      state->GetNumberOfValues() != rest->GetNumberOfValues())
    {
      why = "the state and rest points disagree";
      return false;
    }
    const size_t bytes = static_cast<size_t>(state->GetNumberOfValues()) * state->GetDataTypeSize();
    std::string x(bytes, '\0');
    const unsigned char* a = static_cast<const unsigned char*>(state->GetVoidPointer(0));
    const unsigned char* b = static_cast<const unsigned char*>(rest->GetVoidPointer(0));
    for (size_t n = 0; n < bytes; ++n)
    {
      x[n] = static_cast<char>(a[n] ^ b[n]);
    }
    std::string z;
    if (!Compress(x, z))
    {
      why = "cannot compress the deformation state";
      return false;
    }
    std::vector<int64_t> pins(d.Pins.begin(), d.Pins.end());
    j["object"] = { { "dimensions", { d.Dimensions[0], d.Dimensions[1], d.Dimensions[2] } },
      { "rest_checksum", d.RestChecksum },
      { "state",
        { { "type", state->GetDataType() == VTK_FLOAT ? "float32" : "float64" },
          { "values", state->GetNumberOfValues() }, { "encoding", "xor-rest-zlib-base64" },
          { "data", Base64Encode(z) } } },
      { "pins_count", pins.size() }, { "pins", Pack(pins) } };
    if (!d.Severed.empty())
    {
      j["object"]["severed"] = Pack(d.Severed); // vtkChainMailLattice's mask, one per element
    }
    json undo = json::array(), redo = json::array();
    for (const auto& r : d.Undo)
    {
      undo.push_back(RecordToJSON(r));
    }
    for (const auto& r : d.Redo)
    {
      redo.push_back(RecordToJSON(r));
    }
    j["history"] = { { "undo", undo }, { "redo", redo } };
  }
  text = j.dump(1);
  return true;
}

bool ParseSessionFile(const std::string& text, SessionFileData& d, std::string& why)
{
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object())
  {
    why = "the session file is not valid JSON";
    return false;
  }
  if (j.value("format", "") != FormatName)
  {
    why = "not a ChainMail session file (no \"format\": \"chainmail-session\")";
    return false;
  }
  if (j.value("version", 0) != FormatVersion)
  {
    why = "unsupported session file version " + j.value("version", json()).dump();
    return false;
  }
  try
  {
    const json& scan = j.at("scan");
    d.ScanPath = scan.at("path").get<std::string>();
    d.Series = scan.value("series", "");
    d.ScanChecksum = scan.at("checksum").get<std::string>();
    const json& labels = j.at("labels");
    d.LabelsSource = labels.value("source", "");
    d.LabelsPath = labels.value("path", "");
    d.LabelsChecksum = labels.value("checksum", "");
    if (d.LabelsSource != "" && d.LabelsSource != "file" && d.LabelsSource != "segmentation")
    {
      why = "unknown labels source \"" + d.LabelsSource + "\"";
      return false;
    }
    SegmentationFromJSON(j.value("segmentation", json::object()), d.Segmentation);
    BuildFromJSON(j.value("build", json::object()), d.Build);
    d.TissuesJSON = j.value("tissues", json::object({ { "tissues", json::array() } })).dump();
    d.TissueTablePath = j.value("tissue_table_path", "");
    if (!ObstaclesFromJSON(j.value("obstacles", json::array()).dump(), d.Obstacles, why))
    {
      return false;
    }
    const json relax = j.value("relaxation", json::object());
    d.RelaxationPlaying = relax.value("playing", false);
    d.RelaxationSweepsPerStep = relax.value("sweeps_per_step", 4);
    d.RelaxationTolerance = relax.value("tolerance", 1e-6);
    d.HasObject = j.contains("object");
    if (!d.HasObject)
    {
      return true;
    }
    const json& object = j.at("object");
    for (int a = 0; a < 3; ++a)
    {
      d.Dimensions[a] = object.at("dimensions").at(a).get<int>();
    }
    d.RestChecksum = object.at("rest_checksum").get<std::string>();
    const json& state = object.at("state");
    const std::string type = state.at("type").get<std::string>();
    if ((type != "float32" && type != "float64") ||
      state.value("encoding", "") != "xor-rest-zlib-base64")
    {
      why = "unknown state type or encoding";
      return false;
    }
    d.StateType = type == "float32" ? VTK_FLOAT : VTK_DOUBLE;
    const size_t values = state.at("values").get<size_t>();
    const size_t expected = 3 * static_cast<size_t>(d.Dimensions[0]) * d.Dimensions[1] *
      static_cast<size_t>(d.Dimensions[2]);
    if (values != expected)
    {
      why = "the state has " + std::to_string(values) + " values, the object's dimensions need " +
        std::to_string(expected);
      return false;
    }
    std::string z;
    if (!Base64Decode(state.at("data").get<std::string>(), z) ||
      !Decompress(z, values * (d.StateType == VTK_FLOAT ? 4 : 8), d.StateXor))
    {
      why = "the deformation state data is corrupt";
      return false;
    }
    std::vector<int64_t> pins;
    if (!Unpack(object, "pins", object.at("pins_count").get<size_t>(), pins, why))
    {
      return false;
    }
    d.Pins.assign(pins.begin(), pins.end());
    d.Severed.clear();
    if (object.contains("severed") && !Unpack(object, "severed", expected / 3, d.Severed, why))
    {
      return false;
    }
    const json history = j.value("history", json::object());
    d.Undo.clear();
    d.Redo.clear();
    for (const json& r : history.value("undo", json::array()))
    {
      vtkChainMailUndoHistory::Record rec;
      if (!RecordFromJSON(r, rec, why))
      {
        return false;
      }
      d.Undo.push_back(std::move(rec));
    }
    for (const json& r : history.value("redo", json::array()))
    {
      vtkChainMailUndoHistory::Record rec;
      if (!RecordFromJSON(r, rec, why))
      {
        return false;
      }
      d.Redo.push_back(std::move(rec));
    }
  }
  catch (const json::exception& e)
  {
    why = std::string("the session file is incomplete or has a wrong type: ") + e.what();
    return false;
  }
  return true;
}

bool DecodeState(const SessionFileData& d, vtkDataArray* rest, vtkSmartPointer<vtkDataArray>& state,
  std::string& why)
{
  if (!rest || rest->GetDataType() != d.StateType ||
    static_cast<size_t>(rest->GetNumberOfValues()) * rest->GetDataTypeSize() != d.StateXor.size())
  {
    why = "the saved state does not fit the rebuilt object (type or size differs)";
    return false;
  }
  state.TakeReference(rest->NewInstance());
  state->SetNumberOfComponents(3);
  state->SetNumberOfTuples(rest->GetNumberOfTuples());
  unsigned char* out = static_cast<unsigned char*>(state->GetVoidPointer(0));
  const unsigned char* b = static_cast<const unsigned char*>(rest->GetVoidPointer(0));
  for (size_t n = 0; n < d.StateXor.size(); ++n)
  {
    out[n] = static_cast<unsigned char>(d.StateXor[n]) ^ b[n];
  }
  return true;
}

vtkSmartPointer<vtkChainMailTissueTable> CopyTable(vtkChainMailTissueTable* table)
{
  auto copy = vtkSmartPointer<vtkChainMailTissueTable>::New();
  for (int n = 0; table && n < table->GetNumberOfTissues(); ++n)
  {
    copy->SetTissue(table->GetTissue(n));
  }
  return copy;
}
}
}
