// File helpers of ChainMail::Session: atomic writes, base64, zlib, checksums.
#include "vtkChainMailSessionInternals.h"

#include "vtkPointData.h"

#include <zlib.h>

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
  std::string out = "\"";
  for (const char c : text.substr(0, 200))
  {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f)
    {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\x%02x", u);
      out += buf;
    }
    else
    {
      out += c;
    }
  }
  if (text.size() > 200)
  {
    out += "...";
  }
  return out + "\"";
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

std::string TemporaryPathBeside(const std::string& path)
{
  static std::mt19937_64 random(std::random_device{}());
  const std::filesystem::path p(path);
  std::ostringstream name;
  name << "." << p.filename().string() << ".tmp-" << ::getpid() << "-" << std::hex << random();
  return (p.parent_path() / name.str()).string();
}

bool RenameInto(const std::string& from, const std::string& to, std::string& why)
{
  if (std::rename(from.c_str(), to.c_str()) != 0)
  {
    why = "cannot rename the temporary file into " + Quote(to) + ": " + std::strerror(errno);
    std::remove(from.c_str());
    return false;
  }
  return true;
}

bool WriteFileAtomically(const std::string& path, const std::string& bytes, std::string& why)
{
  if (path.empty())
  {
    why = "no file name given";
    return false;
  }
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
  {
    why = Quote(path) + " is a folder";
    return false;
  }
  const std::string tmp = TemporaryPathBeside(path);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
    {
      why = "cannot write " + Quote(path) + ": " + std::strerror(errno);
      return false;
    }
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out)
    {
      why = "error writing " + Quote(path) + ": " + std::strerror(errno);
      out.close();
      std::remove(tmp.c_str());
      return false;
    }
  }
  return RenameInto(tmp, path, why);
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
}
}
