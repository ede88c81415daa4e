#include "vtkChainMailScanChecks.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <utility>

#include <sys/stat.h>
#include <zlib.h>

namespace vtkChainMailScanChecks
{
std::string FormatBytes(double bytes)
{
  const char* units[] = { "bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB" };
  int u = 0;
  while (bytes >= 1024.0 && u < 6)
  {
    bytes /= 1024.0;
    ++u;
  }
  char text[64];
  std::snprintf(text, sizeof(text), u ? "%.1f %s" : "%.0f %s", bytes, units[u]);
  return bytes == 1 && u == 0 ? std::string("1 byte") : std::string(text);
}

namespace
{
// gzerror()'s text without the "path: " it starts with (the message names the file).
std::string GzText(gzFile gz, const std::string& path, int& code)
{
  const char* message = gzerror(gz, &code);
  std::string text = message && *message ? message : "error " + std::to_string(code);
  if (text.compare(0, path.size() + 2, path + ": ") == 0)
  {
    text = text.substr(path.size() + 2);
  }
  return text;
}

// Headers are small; a "header" that goes on longer is not one.
constexpr std::size_t MaxHeaderBytes = 1 << 20;

std::string Trim(const std::string& t)
{
  const std::size_t b = t.find_first_not_of(" \t\r\n");
  const std::size_t e = t.find_last_not_of(" \t\r\n");
  return b == std::string::npos ? std::string() : t.substr(b, e - b + 1);
}

// Printable, bounded, quoted: header text goes into messages.
std::string Shown(const std::string& text)
{
  std::string out = "\"";
  for (std::size_t n = 0; n < text.size() && n < 60; ++n)
  {
    const unsigned char c = static_cast<unsigned char>(text[n]);
    if (c < 0x20 || c >= 0x7f)
    {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "\\x%02x", c);
      out += hex;
    }
    else
    {
      out += static_cast<char>(c);
    }
  }
  return out + (text.size() > 60 ? "...\"" : "\"");
}

std::string Beside(const std::string& header, const std::string& name)
{
  const std::size_t slash = header.find_last_of('/');
  if ((!name.empty() && name[0] == '/') || slash == std::string::npos)
  {
    return name;
  }
  return header.substr(0, slash + 1) + name;
}

// Where the data after the header line just read starts: the stream's position, or the end
// of the file when that line ended the file (no newline, no data).
std::streamoff DataStart(std::istream& in, const std::string& path)
{
  const std::streamoff at = in.tellg();
  struct stat st;
  return at >= 0                     ? at
    : ::stat(path.c_str(), &st) == 0 ? static_cast<std::streamoff>(st.st_size)
                                     : -1;
}

// A header: its "key<sep>value" fields in order, and the lines after a LIST data file.
struct Header
{
  std::vector<std::pair<std::string, std::string>> Fields;
  std::vector<std::string> ListFiles;
  std::streamoff DataOffset = -1; // where LOCAL / attached data starts
  bool Complete = false;          // the header's end was found

  const std::string* Find(const std::string& key) const
  {
    for (const auto& f : this->Fields)
    {
      if (f.first == key)
      {
        return &f.second;
      }
    }
    return nullptr;
  }
};

// MetaImage: "Key = value" lines; ElementDataFile comes last (LIST: file names follow).
Header ReadMetaHeader(const std::string& path)
{
  Header h;
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::size_t read = 0;
  while (read < MaxHeaderBytes && std::getline(in, line))
  {
    read += line.size() + 1;
    const std::size_t eq = line.find('=');
    if (eq == std::string::npos)
    {
      continue;
    }
    const std::string key = Trim(line.substr(0, eq)), value = Trim(line.substr(eq + 1));
    h.Fields.emplace_back(key, value);
    if (key == "ElementDataFile")
    {
      h.Complete = true;
      h.DataOffset = DataStart(in, path);
      std::istringstream words(value);
      std::string first;
      words >> first;
      if (first == "LIST")
      {
        for (std::string name; read < MaxHeaderBytes && std::getline(in, name);)
        {
          read += name.size() + 1;
          name = Trim(name);
          if (!name.empty())
          {
            h.ListFiles.push_back(name);
          }
        }
      }
      break;
    }
  }
  return h;
}

// NRRD: magic line, "key: value" fields (and "key:=value" pairs), a blank line or the end.
Header ReadNrrdHeader(const std::string& path)
{
  Header h;
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::getline(in, line);
  if (line.compare(0, 4, "NRRD") != 0)
  {
    return h;
  }
  std::size_t read = line.size() + 1;
  bool list = false;
  while (read < MaxHeaderBytes && std::getline(in, line))
  {
    read += line.size() + 1;
    if (!line.empty() && line.back() == '\r')
    {
      line.pop_back();
    }
    if (list)
    {
      if (!Trim(line).empty())
      {
        h.ListFiles.push_back(Trim(line));
      }
      continue;
    }
    if (line.empty())
    {
      h.Complete = true;
      h.DataOffset = DataStart(in, path);
      break;
    }
    if (line[0] == '#' || line.find(":=") != std::string::npos)
    {
      continue;
    }
    const std::size_t colon = line.find(": ");
    if (colon == std::string::npos)
    {
      continue;
    }
    std::string key = line.substr(0, colon);
    const std::string value = Trim(line.substr(colon + 2));
    // NRRD spells some keys with or without their blank.
    for (const char* spelled : { "data file", "line skip", "byte skip" })
    {
      std::string joined = spelled;
      joined.erase(joined.find(' '), 1);
      if (key == joined)
      {
        key = spelled;
      }
    }
    h.Fields.emplace_back(key, value);
    if (key == "data file")
    {
      std::istringstream words(value);
      std::string first;
      words >> first;
      list = first == "LIST";
    }
  }
  if (list || !in)
  {
    h.Complete = true; // a detached header may end at the end of the file
  }
  return h;
}

// The names a "fmt min max step" pattern produces (NRRD), or "fmt min max step" (MetaImage).
std::vector<std::string> PatternFiles(const std::string& value, std::string& error)
{
  std::istringstream words(value);
  std::string format;
  long long lo = 0, hi = 0, step = 0;
  std::vector<std::string> files;
  // Bounded before any arithmetic: the numbers come from the file.
  const auto small = [](long long v) { return v >= -1000000000LL && v <= 1000000000LL; };
  // The range must name at least one file: min 14, max 10, step 16 names none (the fuzzer).
  if (!(words >> format >> lo >> hi >> step) || step == 0 || !small(lo) || !small(hi) ||
    !small(step) || (step > 0 ? hi < lo : hi > lo) || (hi - lo) / step > 100000)
  {
    error = "has a data file pattern " + Shown(value) + " that is not \"format min max step\" " +
      "(at most 100000 files)";
    return files;
  }
  // Only one integer conversion: the pattern comes from the file.
  const std::size_t pct = format.find('%');
  const std::size_t conv = format.find_first_of("di", pct);
  if (pct == std::string::npos || conv == std::string::npos ||
    format.find('%', pct + 1) != std::string::npos ||
    format.find_first_not_of("0123456789", pct + 1) != conv)
  {
    error = "has a data file pattern " + Shown(format) + " that is not a name with one %d";
    return files;
  }
  for (long long n = lo; step > 0 ? n <= hi : n >= hi; n += step)
  {
    char name[4096];
    std::snprintf(name, sizeof(name), format.c_str(), static_cast<int>(n));
    files.emplace_back(name);
  }
  return files;
}

bool ParseNumbers(const std::string& text, std::vector<double>& values, std::string& bad)
{
  std::string cleaned = text;
  for (char& c : cleaned)
  {
    if (c == '(' || c == ')' || c == ',')
    {
      c = ' ';
    }
  }
  std::istringstream words(cleaned);
  for (std::string w; words >> w;)
  {
    if (w == "none")
    {
      continue; // NRRD: a non-spatial axis
    }
    char* end = nullptr;
    const double v = std::strtod(w.c_str(), &end);
    if (end != w.c_str() + w.size() || !std::isfinite(v))
    {
      bad = w;
      return false;
    }
    values.push_back(v);
  }
  return true;
}

// A field of numbers: all finite, and > 0 when `positive`.
bool CheckNumbers(const Header& h, const std::string& key, bool positive, std::string& error)
{
  const std::string* value = h.Find(key);
  if (!value)
  {
    return true;
  }
  std::vector<double> v;
  std::string bad;
  if (!ParseNumbers(*value, v, bad))
  {
    error = "has an invalid " + key + " field " + Shown(*value) + ": " + Shown(bad) +
      " is not a finite number";
    return false;
  }
  for (std::size_t n = 0; positive && n < v.size(); ++n)
  {
    if (!(v[n] > 0))
    {
      char num[32];
      std::snprintf(num, sizeof(num), "%g", v[n]);
      error = "has an invalid " + key + " field " + Shown(*value) + ": value " +
        std::to_string(n + 1) + " is " + num + "; spacings must be positive";
      return false;
    }
  }
  return true;
}

// Sizes: whole numbers in 1..2^31-1 (VTK's extent is int). ITK parses them into size_t,
// so 2^64 + 4 wraps to 4.
bool CheckSizes(const Header& h, const std::string& key, std::string& error)
{
  const std::string* value = h.Find(key);
  if (!value)
  {
    return true;
  }
  std::istringstream words(*value);
  for (std::string w; words >> w;)
  {
    errno = 0;
    char* end = nullptr;
    const long long v = std::strtoll(w.c_str(), &end, 10);
    if (end != w.c_str() + w.size() || errno == ERANGE || v < 1 || v > 2147483647LL)
    {
      error = "has an invalid " + key + " field " + Shown(*value) + ": " + Shown(w) +
        " is not a size (a whole number in 1..2147483647)";
      return false;
    }
  }
  return true;
}

// MetaImage: NDims, as many DimSize values, a known ElementType (MetaIO's own complaint is
// "File cannot be read ... Reason: Success").
bool CheckMetaFields(const Header& h, std::string& error)
{
  const std::string* ndims = h.Find("NDims");
  long long n = -1;
  if (ndims)
  {
    char* end = nullptr;
    n = std::strtoll(ndims->c_str(), &end, 10);
    if (end == ndims->c_str() || *end || n < 1 || n > 10)
    {
      error = "has an invalid NDims field " + Shown(*ndims) + "; expected 1..10";
      return false;
    }
  }
  const std::string* dims = h.Find("DimSize");
  if (ndims && dims)
  {
    std::istringstream words(*dims);
    long long count = 0;
    for (std::string w; words >> w;)
    {
      ++count;
    }
    if (count != n)
    {
      error = "has a DimSize field " + Shown(*dims) + " of " + std::to_string(count) +
        " value(s) where NDims is " + std::to_string(n);
      return false;
    }
  }
  const std::string* type = h.Find("ElementType");
  if (type)
  {
    static const char* const known[] = { "MET_CHAR", "MET_UCHAR", "MET_SHORT", "MET_USHORT",
      "MET_INT", "MET_UINT", "MET_LONG", "MET_ULONG", "MET_LONG_LONG", "MET_ULONG_LONG",
      "MET_FLOAT", "MET_DOUBLE" };
    std::string base = *type;
    const std::size_t array = base.find("_ARRAY");
    if (array != std::string::npos)
    {
      base = base.substr(0, array);
    }
    if (std::find_if(std::begin(known), std::end(known),
          [&base](const char* k) { return base == k; }) == std::end(known))
    {
      error = "has an unknown ElementType " + Shown(*type) + " (MET_UCHAR, MET_SHORT, ...)";
      return false;
    }
  }
  return true;
}

// NRRD: "line skip" >= 0, "byte skip" >= -1 (-1: the data is at the end of the file).
bool CheckSkips(const Header& h, std::string& error)
{
  for (const char* key : { "line skip", "byte skip" })
  {
    const std::string* value = h.Find(key);
    if (!value)
    {
      continue;
    }
    errno = 0;
    char* end = nullptr;
    const long long v = std::strtoll(value->c_str(), &end, 10);
    const long long least = std::strcmp(key, "byte skip") == 0 ? -1 : 0;
    if (end == value->c_str() || *end || errno == ERANGE || v < least)
    {
      error = "has an invalid " + std::string(key) + " field " + Shown(*value) + "; it must be " +
        (least < 0 ? "-1 (data at the end) or a byte count >= 0" : "a line count >= 0");
      return false;
    }
  }
  return true;
}

bool CheckRegular(const std::string& file, std::string& error)
{
  struct stat st;
  if (::stat(file.c_str(), &st) != 0)
  {
    error = "names data file " + Shown(file) +
      (errno == ENOENT ? ", which does not exist" : std::string(": ") + std::strerror(errno));
    return false;
  }
  if (!S_ISREG(st.st_mode))
  {
    error = "names data file " + Shown(file) + ", which is not a regular file";
    return false;
  }
  return true;
}

// The NIfTI-1 or NIfTI-2 header fields the checks need, in host byte order.
struct NiftiHeader
{
  int Version = 0; // 1 or 2
  int Read = 0;    // bytes of header read
  bool Gzip = false;
  bool Swapped = false; // stored in the other byte order
  long long Dims = 0;
  long long Dim[8] = { 0 };
  double Pixdim[8] = { 0 };
  int Datatype = 0, Bitpix = 0;
  double VoxOffset = 0, SclSlope = 0, SclInter = 0;
  // The orientation fields ITK turns into a direction matrix (it asserts on non-finite ones):
  // quatern_b, c, d, qoffset_x, y, z, then srow_x, srow_y, srow_z.
  int QformCode = 0, SformCode = 0;
  double Orientation[18] = { 0 };
  std::string Magic;
};

// False with `error` when the file is too short or its sizeof_hdr is neither 348 nor 540
// (either byte order). zlib reads plain and gzip files alike.
bool ReadNiftiHeader(const std::string& path, NiftiHeader& n, std::string& error)
{
  gzFile gz = gzopen(path.c_str(), "rb");
  if (!gz)
  {
    error.clear();
    return false; // ITK reports what it cannot open
  }
  unsigned char head[548] = { 0 };
  const int got = gzread(gz, head, sizeof(head));
  n.Gzip = !gzdirect(gz);
  int zerr = Z_OK;
  const std::string zlibText = GzText(gz, path, zerr);
  gzclose(gz);
  if (got < 0)
  {
    error = "is corrupt: its gzip stream cannot be decompressed (zlib: " + zlibText + ")";
    return false;
  }
  n.Read = std::max(got, 0);
  if (got < 348)
  {
    error = "is not a NIfTI file: " + std::to_string(n.Read) + " bytes where a header needs 348";
    return false;
  }
  std::int32_t size;
  std::memcpy(&size, head, 4);
  bool swapped = false;
  if (size != 348 && size != 540)
  {
    std::uint32_t u;
    std::memcpy(&u, head, 4);
    u = (u >> 24) | ((u >> 8) & 0xff00) | ((u << 8) & 0xff0000) | (u << 24);
    std::memcpy(&size, &u, 4);
    swapped = true;
  }
  if (size != 348 && size != 540)
  {
    std::int32_t raw;
    std::memcpy(&raw, head, 4);
    error = "has a corrupt NIfTI header: sizeof_hdr is " + std::to_string(raw) +
      ", not 348 (NIfTI-1) or 540 (NIfTI-2)";
    return false;
  }
  n.Swapped = swapped;
  auto field = [&](int at, int bytes, void* out)
  {
    unsigned char b[8];
    std::memcpy(b, head + at, bytes);
    if (swapped)
    {
      std::reverse(b, b + bytes);
    }
    std::memcpy(out, b, bytes);
  };
  std::int16_t i16;
  if (size == 348)
  {
    n.Version = 1;
    field(40, 2, &i16);
    n.Dims = i16;
    for (int i = 0; i < 8; ++i)
    {
      float f;
      field(76 + 4 * i, 4, &f);
      n.Pixdim[i] = f;
      field(40 + 2 * i, 2, &i16);
      n.Dim[i] = i16;
    }
    field(70, 2, &i16);
    n.Datatype = i16;
    field(72, 2, &i16);
    n.Bitpix = i16;
    float f;
    field(108, 4, &f);
    n.VoxOffset = f;
    field(112, 4, &f);
    n.SclSlope = f;
    field(116, 4, &f);
    n.SclInter = f;
    field(252, 2, &i16);
    n.QformCode = i16;
    field(254, 2, &i16);
    n.SformCode = i16;
    for (int i = 0; i < 18; ++i)
    {
      field(256 + 4 * i, 4, &f);
      n.Orientation[i] = f;
    }
    n.Magic.assign(reinterpret_cast<const char*>(head + 344), 4);
    return true;
  }
  if (got < 540)
  {
    error = "is not a NIfTI-2 file: " + std::to_string(got) + " bytes where a header needs 540";
    return false;
  }
  n.Version = 2;
  std::int64_t i64;
  field(16, 8, &i64);
  n.Dims = i64;
  for (int i = 0; i < 8; ++i)
  {
    field(104 + 8 * i, 8, &n.Pixdim[i]);
    field(16 + 8 * i, 8, &i64);
    n.Dim[i] = i64;
  }
  field(12, 2, &i16);
  n.Datatype = i16;
  field(14, 2, &i16);
  n.Bitpix = i16;
  field(168, 8, &i64);
  n.VoxOffset = static_cast<double>(i64);
  field(176, 8, &n.SclSlope);
  field(184, 8, &n.SclInter);
  std::int32_t i32;
  field(344, 4, &i32);
  n.QformCode = i32;
  field(348, 4, &i32);
  n.SformCode = i32;
  for (int i = 0; i < 18; ++i)
  {
    field(352 + 8 * i, 8, &n.Orientation[i]);
  }
  n.Magic.assign(reinterpret_cast<const char*>(head + 4), 8);
  return true;
}

// Bits per voxel of a NIfTI datatype code, 0 for an unknown code (ITK judges those).
int NiftiBits(int datatype)
{
  switch (datatype)
  {
    case 2:   // uint8
    case 256: // int8
      return 8;
    case 4:   // int16
    case 512: // uint16
      return 16;
    case 128: // RGB24
      return 24;
    case 8:    // int32
    case 16:   // float32
    case 768:  // uint32
    case 2304: // RGBA32
      return 32;
    case 32:   // complex64
    case 64:   // float64
    case 1024: // int64
    case 1280: // uint64
      return 64;
    case 1536: // float128
    case 1792: // complex128
      return 128;
    case 2048: // complex256
      return 256;
    default:
      return 0;
  }
}

std::string Number(double v)
{
  char text[32];
  std::snprintf(text, sizeof(text), "%.17g", v);
  return text;
}

// The extensions between the header and vox_offset (NIfTI: a 4-byte "extender" whose first
// byte says whether any follow, then blocks of esize bytes, a multiple of 16, with esize and
// ecode first). niftilib stops at a block that runs past vox_offset and reads on, so the
// voxels would overlap an extension.
bool CheckNiftiExtensions(const std::string& path, const NiftiHeader& n, std::string& error)
{
  gzFile gz = gzopen(path.c_str(), "rb");
  if (!gz)
  {
    return true;
  }
  const long long extender = n.Version == 1 ? 348 : 540;
  unsigned char bytes[8] = { 0 };
  auto readAt = [&](long long at, int count)
  { return gzseek(gz, at, SEEK_SET) == at && gzread(gz, bytes, count) == count; };
  bool ok = true;
  if (readAt(extender, 4) && bytes[0] != 0)
  {
    const long long end = static_cast<long long>(n.VoxOffset);
    long long at = extender + 4;
    for (int k = 0; k < 100000 && end - at >= 16 && readAt(at, 8); ++k)
    {
      if (n.Swapped)
      {
        std::reverse(bytes, bytes + 4);
      }
      std::int32_t esize;
      std::memcpy(&esize, bytes, 4);
      if (esize < 16 || esize % 16 != 0 || esize > end - at)
      {
        error = "has a NIfTI extension at byte " + std::to_string(at) + " of esize " +
          std::to_string(esize) +
          (esize < 16 || esize % 16 != 0
              ? ", not a positive multiple of 16"
              : ", which runs past vox_offset " + Number(n.VoxOffset) + " into the voxel data");
        ok = false;
        break;
      }
      at += esize;
    }
  }
  gzclose(gz);
  return ok;
}

bool CheckNifti(const std::string& path, std::string& error)
{
  NiftiHeader n;
  if (!ReadNiftiHeader(path, n, error))
  {
    return error.empty();
  }
  // A .nii holds its voxels: "n+1" / "n+2". Anything else ITK reads as Analyze 7.5 (no
  // orientation, other defaults) or looks for a separate .img.
  const std::string single =
    n.Version == 1 ? std::string("n+1\0", 4) : std::string("n+2\0\r\n\032\n", 8);
  if (n.Magic != single)
  {
    const std::string pair =
      n.Version == 1 ? std::string("ni1\0", 4) : std::string("ni2\0\r\n\032\n", 8);
    error = "has an invalid NIfTI magic field " + Shown(n.Magic) +
      (n.Magic == pair ? " (a header of a separate .img file)" : "") + "; a NIfTI-" +
      std::to_string(n.Version) + " .nii file has " + Shown(single);
    return false;
  }
  if (n.Dims < 1 || n.Dims > 7)
  {
    error = "has a corrupt NIfTI header: dim[0] is " + std::to_string(n.Dims) + ", not 1..7";
    return false;
  }
  for (long long i = 1; i <= n.Dims; ++i)
  {
    if (n.Dim[i] < 1)
    {
      error = "has a corrupt NIfTI header: dim[" + std::to_string(i) + "] is " +
        std::to_string(n.Dim[i]) + "; every axis needs at least one voxel";
      return false;
    }
  }
  const int bits = NiftiBits(n.Datatype);
  if (bits > 0 && n.Bitpix != bits)
  {
    error = "has a corrupt NIfTI header: bitpix is " + std::to_string(n.Bitpix) +
      " where datatype " + std::to_string(n.Datatype) + " has " + std::to_string(bits) + " bits";
    return false;
  }
  if (n.Bitpix <= 0 || n.Bitpix % 8 != 0)
  {
    error = "has a corrupt NIfTI header: bitpix is " + std::to_string(n.Bitpix) +
      "; it must be a positive multiple of 8";
    return false;
  }
  const double headerBytes = n.Version == 1 ? 352 : 544;
  if (!std::isfinite(n.VoxOffset) || n.VoxOffset < headerBytes ||
    n.VoxOffset != std::floor(n.VoxOffset) || n.VoxOffset > 1e15)
  {
    error = "has an invalid NIfTI vox_offset " + Number(n.VoxOffset) +
      "; the voxels of a single-file NIfTI-" + std::to_string(n.Version) + " start at byte " +
      Number(headerBytes) + " or later";
    return false;
  }
  if (!std::isfinite(n.SclSlope) || (n.SclSlope != 0 && !std::isfinite(n.SclInter)))
  {
    const bool slope = !std::isfinite(n.SclSlope);
    error = std::string("has an invalid NIfTI ") + (slope ? "scl_slope " : "scl_inter ") +
      Number(slope ? n.SclSlope : n.SclInter) + "; the intensity scaling must be finite";
    return false;
  }
  const char* orientationNames[] = { "quatern_b", "quatern_c", "quatern_d", "qoffset_x",
    "qoffset_y", "qoffset_z", "srow_x", "srow_y", "srow_z" };
  for (int i = 0; i < 18; ++i)
  {
    const bool used = i < 6 ? n.QformCode > 0 : n.SformCode > 0;
    if (used && !std::isfinite(n.Orientation[i]))
    {
      const std::string name = i < 6
        ? orientationNames[i]
        : std::string(orientationNames[6 + (i - 6) / 4]) + "[" + std::to_string((i - 6) % 4) + "]";
      error = "has an invalid NIfTI orientation: " + name + " is not finite";
      return false;
    }
  }
  if (!CheckNiftiExtensions(path, n, error))
  {
    return false;
  }
  for (long long i = 1; i <= std::min<long long>(n.Dims, 3); ++i)
  {
    if (!std::isfinite(n.Pixdim[i]) || n.Pixdim[i] == 0)
    {
      char num[32];
      std::snprintf(num, sizeof(num), "%g", n.Pixdim[i]);
      error = "has an invalid NIfTI voxel size: pixdim[" + std::to_string(i) + "] is " + num +
        "; voxel sizes must be finite and non-zero";
      return false;
    }
  }
  return true;
}

// Inflate `in` from its current position: the count of bytes it decodes to (up to `limit` +
// 1), false when the stream is corrupt or ends early.
bool Inflate(std::istream& in, double available, double limit, double& decoded, std::string& why)
{
  z_stream z;
  std::memset(&z, 0, sizeof(z));
  if (inflateInit2(&z, 15 + 32) != Z_OK) // zlib or gzip header
  {
    why = "zlib cannot start";
    return false;
  }
  std::vector<unsigned char> input(1 << 16), output(1 << 18);
  decoded = 0;
  double left = available;
  int status = Z_OK;
  while (status != Z_STREAM_END && decoded <= limit)
  {
    if (z.avail_in == 0)
    {
      const std::streamsize want =
        static_cast<std::streamsize>(std::min<double>(left, static_cast<double>(input.size())));
      in.read(reinterpret_cast<char*>(input.data()), want);
      const std::streamsize n = in.gcount();
      if (n <= 0)
      {
        break;
      }
      left -= static_cast<double>(n);
      z.next_in = input.data();
      z.avail_in = static_cast<uInt>(n);
    }
    z.next_out = output.data();
    z.avail_out = static_cast<uInt>(output.size());
    status = inflate(&z, Z_NO_FLUSH);
    decoded += static_cast<double>(output.size() - z.avail_out);
    if (status == Z_STREAM_END && decoded < limit && (z.avail_in > 0 || left > 0))
    {
      // Another gzip member follows (what gzread reads on): decode it too.
      inflateReset(&z);
      status = Z_OK;
      continue;
    }
    if (status != Z_OK && status != Z_STREAM_END && status != Z_BUF_ERROR)
    {
      why = std::string("has corrupt compressed voxel data (zlib: ") +
        (z.msg ? z.msg : "error " + std::to_string(status)) + ")";
      inflateEnd(&z);
      return false;
    }
    if (status == Z_BUF_ERROR && z.avail_in == 0 && left <= 0)
    {
      break;
    }
  }
  inflateEnd(&z);
  if (status != Z_STREAM_END && decoded >= limit)
  {
    why = "has compressed voxel data that is cut: its stream ends before its checksum";
    return false;
  }
  if (status != Z_STREAM_END && decoded <= limit)
  {
    why = "has compressed voxel data that ends early: it decodes to " + FormatBytes(decoded) +
      " of the " + FormatBytes(limit) + " the header promises";
    return false;
  }
  return true;
}

// MetaIO's reading of a boolean field: true when it starts with T, t or 1.
bool IsMetaTrue(const std::string& value)
{
  return !value.empty() && (value[0] == 'T' || value[0] == 't' || value[0] == '1');
}

// A whole number in [least, most], the whole text.
bool WholeNumber(const std::string& text, double least, double most, double& value)
{
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE)
  {
    return false;
  }
  value = static_cast<double>(v);
  return value >= least && value <= most;
}

double FileSize(const std::string& path)
{
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 ? static_cast<double>(st.st_size) : -1;
}
}

//------------------------------------------------------------------------------
std::vector<std::string> DataFiles(const std::string& path, const std::string& format)
{
  std::vector<std::string> files;
  const Header h = format == "MetaImage" ? ReadMetaHeader(path) : ReadNrrdHeader(path);
  const std::string* value = h.Find(format == "MetaImage" ? "ElementDataFile" : "data file");
  if (!value)
  {
    return files;
  }
  std::istringstream words(*value);
  std::string first;
  words >> first;
  std::string ignored;
  if (first == "LIST")
  {
    for (const std::string& f : h.ListFiles)
    {
      files.push_back(Beside(path, f));
    }
  }
  else if (first == "LOCAL" || first.empty())
  {
  }
  else if (value->find('%') != std::string::npos)
  {
    for (const std::string& f : PatternFiles(*value, ignored))
    {
      files.push_back(Beside(path, f));
    }
  }
  else
  {
    files.push_back(Beside(path, *value));
  }
  return files;
}

namespace
{
// MetaImage LIST: one file per (LIST nD) sub-volume; MetaIO reads as many files as the
// DimSize needs and leaves the voxels of the missing ones uninitialised.
bool CheckListCount(const Header& h, const std::string& value, std::string& error)
{
  const std::string* sizes = h.Find("DimSize");
  std::vector<double> dims;
  std::string bad;
  if (!sizes || !ParseNumbers(*sizes, dims, bad) || dims.empty())
  {
    return true; // CheckSizes / ITK judge the DimSize
  }
  std::istringstream words(value);
  std::string list, fileDims;
  words >> list >> fileDims;
  std::size_t per = dims.size() - 1; // MetaIO's default: slices of NDims - 1
  if (!fileDims.empty())
  {
    per = static_cast<std::size_t>(std::atoi(fileDims.c_str()));
  }
  if (per < 1 || per >= dims.size())
  {
    per = dims.size() - 1;
  }
  double needed = 1;
  for (std::size_t a = per; a < dims.size(); ++a)
  {
    needed *= dims[a];
  }
  const double named = static_cast<double>(h.ListFiles.size());
  if (named < needed)
  {
    error = "has a LIST of data files too short: the LIST names " + Number(named) +
      (named == 1 ? " file" : " files") + " where the image has " + Number(needed) +
      (per + 1 == dims.size() ? " slices" : " sub-volumes");
    return false;
  }
  return true;
}

// NRRD space directions: one vector per spatial axis, its length the spacing. ITK takes
// a length that overflows when squared (1e155 and up) as spacing 1.
bool CheckDirectionLengths(const Header& h, std::string& error)
{
  const std::string* value = h.Find("space directions");
  if (!value)
  {
    return true;
  }
  std::size_t n = 0;
  for (std::size_t open = value->find('('); open != std::string::npos;
       open = value->find('(', open + 1))
  {
    const std::size_t close = value->find(')', open);
    if (close == std::string::npos)
    {
      return true; // ITK judges the syntax
    }
    std::vector<double> v;
    std::string bad;
    ++n;
    if (!ParseNumbers(value->substr(open + 1, close - open - 1), v, bad))
    {
      return true; // CheckNumbers has reported it
    }
    double length = 0;
    for (double x : v)
    {
      length = std::hypot(length, x);
    }
    if (!std::isfinite(length) || length < 1e-6 || length > 1e6)
    {
      char text[32];
      std::snprintf(text, sizeof(text), "%g", length);
      error = "has an absurd space directions field " + Shown(*value) + ": vector " +
        std::to_string(n) + " has length " + text + "; expected 1e-06..1e+06 (millimetres)";
      return false;
    }
  }
  return true;
}
}

bool CheckHeader(const std::string& path, const std::string& format, std::string& error)
{
  if (format == "NIfTI")
  {
    return CheckNifti(path, error);
  }
  if (format != "MetaImage" && format != "NRRD")
  {
    return true;
  }
  const bool meta = format == "MetaImage";
  const Header h = meta ? ReadMetaHeader(path) : ReadNrrdHeader(path);
  const std::string* dimension = h.Find("dimension");
  if (!meta && dimension)
  {
    char* end = nullptr;
    const long long n = std::strtoll(dimension->c_str(), &end, 10);
    if (end == dimension->c_str() || *end || n < 1 || n > 16)
    {
      error = "has an invalid dimension field " + Shown(*dimension) + "; expected 1..16";
      return false;
    }
  }
  if (!CheckSizes(h, meta ? "DimSize" : "sizes", error) || (!meta && !CheckSkips(h, error)))
  {
    return false;
  }
  if (meta && !CheckMetaFields(h, error))
  {
    return false;
  }
  if (meta)
  {
    for (const char* key : { "ElementSpacing", "ElementSize" })
    {
      if (!CheckNumbers(h, key, true, error))
      {
        return false;
      }
    }
    for (const char* key :
      { "Offset", "Origin", "Position", "TransformMatrix", "Rotation", "Orientation" })
    {
      if (!CheckNumbers(h, key, false, error))
      {
        return false;
      }
    }
  }
  else
  {
    if (!CheckNumbers(h, "spacings", true, error) ||
      !CheckNumbers(h, "space directions", false, error) || !CheckDirectionLengths(h, error) ||
      !CheckNumbers(h, "space origin", false, error))
    {
      return false;
    }
  }
  const std::string* value = h.Find(meta ? "ElementDataFile" : "data file");
  if (meta && value && value->empty())
  {
    error = "has an empty ElementDataFile field; expected LOCAL or a data file name";
    return false;
  }
  if (value && value->find('%') != std::string::npos)
  {
    if (PatternFiles(*value, error).empty())
    {
      return false;
    }
  }
  std::string first;
  if (value)
  {
    std::istringstream(*value) >> first;
  }
  if (first == "LIST" && h.ListFiles.empty())
  {
    error = "has a LIST of data files with no file in it";
    return false;
  }
  if (meta && first == "LIST" && !CheckListCount(h, *value, error))
  {
    return false;
  }
  struct stat self;
  const bool haveSelf = ::stat(path.c_str(), &self) == 0;
  for (const std::string& file : DataFiles(path, format))
  {
    if (!CheckRegular(file, error))
    {
      return false;
    }
    // MetaIO would read the header text as voxels.
    struct stat st;
    if (meta && haveSelf && ::stat(file.c_str(), &st) == 0 && st.st_dev == self.st_dev &&
      st.st_ino == self.st_ino)
    {
      error = "names itself as its ElementDataFile " + Shown(*value) +
        ": the header text would be read as voxels (use LOCAL for data after the header)";
      return false;
    }
  }
  return true;
}

bool CheckGeometry(
  const double spacing[3], const double origin[3], const double direction[9], std::string& error)
{
  char text[64];
  for (int a = 0; a < 3; ++a)
  {
    std::snprintf(text, sizeof(text), "%g", spacing[a]);
    if (!std::isfinite(spacing[a]) || !(spacing[a] > 0))
    {
      error = "has an invalid spacing along axis " + std::to_string(a) + ": " + text +
        "; it must be positive";
      return false;
    }
    if (spacing[a] < 1e-6 || spacing[a] > 1e6)
    {
      error = "has an absurd spacing along axis " + std::to_string(a) + ": " + text +
        "; expected 1e-06..1e+06 (millimetres)";
      return false;
    }
    if (!std::isfinite(origin[a]) || std::fabs(origin[a]) > 1e12)
    {
      std::snprintf(text, sizeof(text), "%g", origin[a]);
      error = "has an invalid origin along axis " + std::to_string(a) + ": " + text;
      return false;
    }
  }
  for (int n = 0; n < 9; ++n)
  {
    if (!std::isfinite(direction[n]))
    {
      error = "has a direction matrix with a non-finite entry";
      return false;
    }
  }
  // Columns normalised first: only their independence matters.
  double m[9];
  for (int c = 0; c < 3; ++c)
  {
    const double len = std::sqrt(direction[c] * direction[c] + direction[3 + c] * direction[3 + c] +
      direction[6 + c] * direction[6 + c]);
    for (int r = 0; r < 3; ++r)
    {
      m[3 * r + c] = len > 0 ? direction[3 * r + c] / len : 0.0;
    }
  }
  const double det = m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
    m[2] * (m[3] * m[7] - m[4] * m[6]);
  if (!(std::fabs(det) > 1e-6))
  {
    std::snprintf(text, sizeof(text), "%g", det);
    error = std::string("has a singular direction matrix (determinant ") + text +
      "): its axes are not independent";
    return false;
  }
  return true;
}

bool CheckCompressionRatio(double needed, double available, std::string& error)
{
  if (needed > 1032.0 * std::max(available, 0.0) + 4096.0)
  {
    error = "claims " + FormatBytes(needed) + " of voxels from " + FormatBytes(available) +
      " of compressed data, more than compression can expand to";
    return false;
  }
  return true;
}

//------------------------------------------------------------------------------
namespace
{
// An ascii NRRD's value type: integer bits (signed or not), or 0 for float / double.
struct AsciiType
{
  int Bits = -1; // -1: not a type checked here
  bool Signed = false;
  bool Float = false;
};

AsciiType NrrdType(std::string name)
{
  std::transform(name.begin(), name.end(), name.begin(),
    [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  std::string words;
  std::istringstream in(name);
  for (std::string w; in >> w;)
  {
    words += (words.empty() ? "" : " ") + w;
  }
  AsciiType t;
  const std::pair<const char*, int> types[] = { { "signed char", -8 }, { "int8", -8 },
    { "int8_t", -8 }, { "uchar", 8 }, { "unsigned char", 8 }, { "uint8", 8 }, { "uint8_t", 8 },
    { "short", -16 }, { "short int", -16 }, { "signed short", -16 }, { "signed short int", -16 },
    { "int16", -16 }, { "int16_t", -16 }, { "ushort", 16 }, { "unsigned short", 16 },
    { "unsigned short int", 16 }, { "uint16", 16 }, { "uint16_t", 16 }, { "int", -32 },
    { "signed int", -32 }, { "int32", -32 }, { "int32_t", -32 }, { "uint", 32 },
    { "unsigned int", 32 }, { "uint32", 32 }, { "uint32_t", 32 }, { "longlong", -64 },
    { "long long", -64 }, { "long long int", -64 }, { "signed long long", -64 },
    { "signed long long int", -64 }, { "int64", -64 }, { "int64_t", -64 }, { "ulonglong", 64 },
    { "unsigned long long", 64 }, { "unsigned long long int", 64 }, { "uint64", 64 },
    { "uint64_t", 64 } };
  for (const auto& k : types)
  {
    if (words == k.first)
    {
      t.Bits = std::abs(k.second);
      t.Signed = k.second < 0;
      return t;
    }
  }
  if (words == "float" || words == "double")
  {
    t.Bits = words == "float" ? 32 : 64;
    t.Float = true;
  }
  return t;
}

// Every ascii value fits its type: NrrdIO's sscanf wraps 300 into a uchar as 44.
bool CheckAsciiValues(
  std::istream& in, const std::string& typeName, double count, double& seen, std::string& error)
{
  const AsciiType t = NrrdType(typeName);
  if (t.Bits < 0)
  {
    return true;
  }
  std::string token;
  auto check = [&]() -> bool
  {
    seen += 1;
    errno = 0;
    char* end = nullptr;
    bool ok = true;
    std::string range;
    if (t.Float)
    {
      const double v = std::strtod(token.c_str(), &end);
      const double most = t.Bits == 32 ? 3.4028234663852886e38 : 1.7976931348623157e308;
      const bool finiteText = token.find_first_of("nNiI") == std::string::npos;
      ok = end == token.c_str() + token.size() && !(finiteText && !(std::fabs(v) <= most));
      range = t.Bits == 32 ? "finite, at most 3.4e+38 in magnitude"
                           : "finite, at most 1.8e+308 in magnitude";
    }
    else if (t.Signed)
    {
      const long long v = std::strtoll(token.c_str(), &end, 10);
      const long long most = t.Bits == 64 ? INT64_MAX : (1LL << (t.Bits - 1)) - 1;
      ok = end == token.c_str() + token.size() && errno != ERANGE && v <= most && v >= -most - 1;
      range = std::to_string(-most - 1) + ".." + std::to_string(most);
    }
    else
    {
      const unsigned long long v = std::strtoull(token.c_str(), &end, 10);
      const unsigned long long most = t.Bits == 64 ? UINT64_MAX : (1ULL << t.Bits) - 1;
      ok = end == token.c_str() + token.size() && errno != ERANGE && v <= most &&
        token.find('-') == std::string::npos;
      range = "0.." + std::to_string(most);
    }
    if (!ok)
    {
      char which[32];
      std::snprintf(which, sizeof(which), "%.0f", seen);
      error = "has an ascii value " + Shown(token) + " (value " + which +
        ") that is not a number of its type " + Shown(typeName) + " (" + range + ")";
    }
    return ok;
  };
  for (int c; seen < count && (c = in.get()) != EOF;)
  {
    if (std::isspace(c) || c == ',')
    {
      if (!token.empty() && !check())
      {
        return false;
      }
      token.clear();
    }
    else if (token.size() < 400)
    {
      token += static_cast<char>(c);
    }
  }
  return token.empty() || seen >= count || check();
}

// MetaImage text voxels (BinaryData = False): as many values as voxels, each of its type.
bool CheckMetaAsciiValues(std::istream& in, const Header& h, double bytes, std::string& error)
{
  const std::string* type = h.Find("ElementType");
  if (!type)
  {
    return true; // ITK has judged the header
  }
  // MetaIO's sizes: MET_LONG is 4 bytes.
  const std::pair<const char*, const char*> types[] = { { "MET_CHAR", "int8" },
    { "MET_UCHAR", "uint8" }, { "MET_SHORT", "int16" }, { "MET_USHORT", "uint16" },
    { "MET_INT", "int32" }, { "MET_UINT", "uint32" }, { "MET_LONG", "int32" },
    { "MET_ULONG", "uint32" }, { "MET_LONG_LONG", "int64" }, { "MET_ULONG_LONG", "uint64" },
    { "MET_FLOAT", "float" }, { "MET_DOUBLE", "double" } };
  std::string name;
  for (const auto& t : types)
  {
    if (*type == t.first)
    {
      name = t.second;
    }
  }
  const AsciiType t = NrrdType(name);
  if (t.Bits <= 0)
  {
    return true; // arrays of channels: ITK refuses more than one component
  }
  const double voxels = bytes / (t.Bits / 8);
  double seen = 0;
  if (!CheckAsciiValues(in, name, voxels, seen, error))
  {
    const std::size_t at = error.find(Shown(name)); // said with the header's own type name
    if (at != std::string::npos)
    {
      error.replace(at, Shown(name).size(), Shown(*type));
    }
    error += " (BinaryData = False: the voxels are text)";
    return false;
  }
  if (seen < voxels)
  {
    error = "has " + Number(seen) + " text voxel values where the header promises " +
      Number(voxels) + " (BinaryData = False: the voxels are text)";
    return false;
  }
  return true;
}

// Where a NRRD's data starts in `file` (header path for attached data): after `lineSkip`
// lines and `byteSkip` bytes (the skips apply to the decoded stream for gzip).
double FileStart(const Header& h, const std::string& file, const std::string& path)
{
  return file == path ? static_cast<double>(h.DataOffset) : 0.0;
}

long long Skip(const Header& h, const char* key)
{
  const std::string* v = h.Find(key);
  return v ? std::atoll(v->c_str()) : 0;
}
}

bool CheckMetaImageData(const std::string& path, double bytes, std::string& error)
{
  const Header h = ReadMetaHeader(path);
  const std::string* dataFile = h.Find("ElementDataFile");
  if (!dataFile)
  {
    return true; // ITK has judged the header
  }
  const std::string* flag = h.Find("CompressedData");
  const bool compressed = flag && IsMetaTrue(*flag);
  // MetaIO reads text values with operator>>, which leaves zeros where binary bytes are.
  const std::string* binaryFlag = h.Find("BinaryData");
  const bool ascii = !compressed && binaryFlag && !IsMetaTrue(*binaryFlag);
  double claimed = -1;
  if (const std::string* sizeText = h.Find("CompressedDataSize"))
  {
    // MetaIO reads exactly this many bytes: 0 leaves the voxels uninitialised.
    if (!WholeNumber(*sizeText, 1, 1e18, claimed))
    {
      error = "has an invalid CompressedDataSize field " + Shown(*sizeText) +
        "; it must be the byte count of the compressed data (a whole number >= 1)";
      return false;
    }
  }
  // HeaderSize: where the voxels start in the data file (the header file for LOCAL);
  // -1: they end the file. MetaIO seeks there without checking the file is that long.
  double headerSize = 0;
  if (const std::string* skipText = h.Find("HeaderSize"))
  {
    if (!WholeNumber(*skipText, -1, 1e18, headerSize))
    {
      error = "has an invalid HeaderSize field " + Shown(*skipText) +
        "; it must be -1 (data at the end of the file) or a byte count >= 0";
      return false;
    }
  }
  auto sayHeaderSize = [&](const std::string& file, double size)
  {
    error = "has a HeaderSize of " + Number(headerSize) + " bytes, but its data file " +
      Shown(file) + " holds " + FormatBytes(std::max(size, 0.0)) +
      (headerSize >= size ? ": the voxels would start past its end"
                          : ": too few bytes after that offset for the voxels the header " +
            std::string("promises (") + FormatBytes(bytes) + ")");
    return false;
  };
  auto shortBy = [&](double have, double need)
  {
    if (have >= need)
    {
      return false;
    }
    error = "is truncated: " + FormatBytes(std::max(have, 0.0)) +
      " of voxel data where the header promises " + FormatBytes(need);
    return true;
  };
  std::vector<std::string> files = DataFiles(path, "MetaImage");
  if (files.size() > 1)
  {
    // LIST or pattern: one slice per file, each at least its share after HeaderSize.
    const double each = bytes / static_cast<double>(files.size());
    for (const std::string& f : files)
    {
      const double size = FileSize(f);
      if (!compressed && !ascii && headerSize > 0 && size < headerSize + each)
      {
        return sayHeaderSize(f, size);
      }
      if (!compressed && !ascii && size < each)
      {
        error = "is truncated: data file " + Shown(f) + " holds " +
          FormatBytes(std::max(size, 0.0)) + " where a slice needs " + FormatBytes(each);
        return false;
      }
    }
    return true;
  }
  std::ifstream in;
  double available = 0, start = 0, fileSize = 0;
  const std::string file = files.empty() ? path : files.front();
  if (files.empty())
  {
    if (h.DataOffset < 0)
    {
      return true;
    }
    start = static_cast<double>(h.DataOffset);
  }
  fileSize = FileSize(file);
  const double need = compressed ? (claimed > 0 ? claimed : 1) : ascii ? 1 : bytes;
  if (headerSize > 0 && files.empty() && headerSize < start)
  {
    // An offset from the start of the file (MetaIO seeks there): voxels of header text.
    error = "has a HeaderSize of " + Number(headerSize) +
      " bytes, inside its own header (its data starts at byte " + Number(start) + ")";
    return false;
  }
  if (headerSize > 0)
  {
    if (headerSize + need > fileSize)
    {
      return sayHeaderSize(file, fileSize);
    }
    start = headerSize;
  }
  else if (headerSize < 0 && !ascii)
  {
    // The voxels end the file: they must not reach back into the header.
    const double size = compressed ? claimed : bytes;
    if (compressed && claimed < 0)
    {
      error = "has HeaderSize -1 (data at the end) for compressed data without a "
              "CompressedDataSize field";
      return false;
    }
    if (fileSize - size < start)
    {
      return !shortBy(fileSize - start, size);
    }
    start = fileSize - size;
  }
  in.open(file, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(start));
  available = fileSize - start;
  if (ascii)
  {
    return CheckMetaAsciiValues(in, h, bytes, error);
  }
  if (!compressed)
  {
    return !shortBy(available, bytes);
  }
  if (claimed >= 0 && shortBy(available, claimed))
  {
    return false;
  }
  const double stream = claimed > 0 ? std::min(claimed, available) : available;
  if (!CheckCompressionRatio(bytes, stream, error))
  {
    return false;
  }
  double decoded = 0;
  std::string why;
  if (!Inflate(in, stream, bytes, decoded, why))
  {
    error = why;
    return false;
  }
  if (decoded != bytes)
  {
    error = "has compressed voxel data that decodes to " +
      (decoded > bytes ? "more than" : FormatBytes(decoded) + ", not") + " the " +
      FormatBytes(bytes) + " the header promises";
    return false;
  }
  return true;
}

bool CheckNrrdData(const std::string& path, double bytes, std::string& error)
{
  const Header h = ReadNrrdHeader(path);
  const std::string* encodingField = h.Find("encoding");
  if (!encodingField)
  {
    return true; // NrrdIO refuses a header without one
  }
  std::string encoding = *encodingField;
  std::transform(encoding.begin(), encoding.end(), encoding.begin(),
    [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  const bool gzip = encoding == "gz" || encoding == "gzip";
  const bool bzip2 = encoding == "bz2" || encoding == "bzip2";
  const bool ascii = encoding == "ascii" || encoding == "text" || encoding == "txt";
  const bool raw = encoding == "raw";
  if (!gzip && !bzip2 && !ascii && !raw)
  {
    return true; // hex: NrrdIO reports a short block itself
  }
  std::vector<std::string> files = DataFiles(path, "NRRD");
  if (files.empty())
  {
    if (h.DataOffset < 0)
    {
      return true;
    }
    files.push_back(path);
  }
  double available = 0;
  for (const std::string& f : files)
  {
    available += std::max(0.0, FileSize(f) - FileStart(h, f, path));
  }
  const long long lineSkip = std::max(0LL, Skip(h, "line skip"));
  const long long byteSkip = Skip(h, "byte skip");
  if (raw)
  {
    // Said as for the other formats (NrrdIO: "fread got only 54 1-sized things, not 64").
    const double skipped = static_cast<double>(std::max(0LL, byteSkip)) * files.size();
    if (lineSkip == 0 && byteSkip >= 0 && available - skipped < bytes)
    {
      error = "is truncated: " + FormatBytes(std::max(0.0, available - skipped)) +
        " of voxel data where the header promises " + FormatBytes(bytes);
      return false;
    }
    return true;
  }
  if (!ascii)
  {
    // A compressed stream must not claim more than its bytes can expand to.
    if (!CheckCompressionRatio(bytes, available, error))
    {
      return false;
    }
    if (bzip2)
    {
      return true; // NrrdIO here is built without bzip2 and refuses it
    }
  }
  const std::string* type = h.Find("type");
  double total = 0;
  for (const std::string& f : files)
  {
    std::ifstream in(f, std::ios::binary);
    const double start = FileStart(h, f, path);
    in.seekg(static_cast<std::streamoff>(start));
    if (gzip)
    {
      // Decoded whole, CRC included: NrrdIO stops when it has its bytes and takes a corrupt
      // stream's output as voxels.
      double decoded = 0;
      const double skip = static_cast<double>(std::max(0LL, byteSkip));
      if (!Inflate(in, FileSize(f) - start, bytes - total + skip, decoded, error))
      {
        return false;
      }
      total += std::max(0.0, decoded - skip);
      continue;
    }
    for (long long l = 0;
         l < lineSkip && in.ignore(std::numeric_limits<std::streamsize>::max(), '\n'); ++l)
    {
    }
    in.ignore(static_cast<std::streamsize>(std::max(0LL, byteSkip)));
    // Values, not bytes: a short takes one value of two bytes.
    const int bits = type ? NrrdType(*type).Bits : -1;
    const double values = bits > 0 ? bytes / (bits / 8) : bytes;
    if (type && !CheckAsciiValues(in, *type, values, total, error))
    {
      return false;
    }
  }
  if (gzip && total < bytes)
  {
    error = "has compressed voxel data that decodes to " + FormatBytes(total) + ", not the " +
      FormatBytes(bytes) + " the header promises";
    return false;
  }
  return true;
}

bool CheckNiftiData(const std::string& path, double voxels, std::string& error)
{
  NiftiHeader n;
  if (!ReadNiftiHeader(path, n, error))
  {
    return error.empty();
  }
  if (!(n.VoxOffset >= 0) || n.Bitpix <= 0)
  {
    error = "has a corrupt NIfTI header (bitpix " + std::to_string(n.Bitpix) + ")";
    return false;
  }
  // The header gives what the file stores (ITK reports the voxels after scl_slope).
  const double voxelBytes = voxels * n.Bitpix / 8.0;
  const double fileSize = FileSize(path);
  auto whole = [&](double have)
  {
    if (have >= voxelBytes)
    {
      return true;
    }
    error = "is truncated: " + FormatBytes(std::max(have, 0.0)) +
      " of voxel data where the header promises " + FormatBytes(voxelBytes);
    return false;
  };
  if (!n.Gzip)
  {
    return whole(fileSize - n.VoxOffset);
  }
  if (!CheckCompressionRatio(n.VoxOffset + voxelBytes, fileSize, error))
  {
    return false;
  }
  // Decoded whole: niftilib takes a corrupt stream's output as voxels.
  gzFile gz = gzopen(path.c_str(), "rb");
  if (!gz)
  {
    return true;
  }
  double total = 0;
  std::vector<unsigned char> chunk(1 << 20);
  for (int got; (got = gzread(gz, chunk.data(), static_cast<unsigned>(chunk.size()))) > 0;)
  {
    total += got;
  }
  int zerr = Z_OK;
  const std::string zlibText = GzText(gz, path, zerr);
  gzclose(gz);
  if (zerr == Z_BUF_ERROR)
  {
    error = "is truncated: its gzip stream ends before its checksum";
    return false;
  }
  if (zerr != Z_OK && zerr != Z_STREAM_END)
  {
    error = "is corrupt: its gzip stream cannot be decompressed (zlib: " + zlibText + ")";
    return false;
  }
  return whole(total - n.VoxOffset);
}
}

//------------------------------------------------------------------------------
namespace vtkChainMailScanChecks
{
namespace
{
// A walk through one DICOM data set: element headers are read, values skipped except the
// few the checks need.
class DicomWalk
{
public:
  DicomWalk(const std::string& path, double size)
    : In(path, std::ios::binary)
    , Size(size)
  {
  }

  // Bytes at `at`, false when the file ends first.
  bool Get(double at, void* out, std::size_t n)
  {
    if (at < 0 || at + static_cast<double>(n) > this->Size)
    {
      return false;
    }
    this->In.clear();
    this->In.seekg(static_cast<std::streamoff>(at));
    this->In.read(static_cast<char*>(out), static_cast<std::streamsize>(n));
    return this->In.gcount() == static_cast<std::streamsize>(n);
  }

  std::string Text(double at, std::uint32_t length)
  {
    std::string t(std::min<std::uint32_t>(length, 256), '\0');
    if (!t.empty() && !this->Get(at, &t[0], t.size()))
    {
      return std::string();
    }
    while (!t.empty() && (t.back() == ' ' || t.back() == '\0'))
    {
      t.pop_back();
    }
    return t;
  }

  static std::string TagText(std::uint16_t group, std::uint16_t element)
  {
    char text[16];
    std::snprintf(text, sizeof(text), "(%04x,%04x)", group, element);
    return text;
  }

  // One element's header at `at`: tag, value length, where the value starts.
  struct Element
  {
    std::uint16_t Group = 0, Number = 0;
    std::uint32_t Length = 0;
    double Value = 0;
    char VR[3] = { 0, 0, 0 };
  };

  bool Header(double at, bool explicitVR, Element& e, std::string& error)
  {
    unsigned char b[12];
    if (!this->Get(at, b, 8))
    {
      error = "is cut: an element header at byte " + Number(at) +
        " runs past the end of the file (" + Number(this->Size) + " bytes)";
      return false;
    }
    e.Group = static_cast<std::uint16_t>(b[0] | (b[1] << 8));
    e.Number = static_cast<std::uint16_t>(b[2] | (b[3] << 8));
    const auto u32 = [](const unsigned char* p)
    {
      return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
        (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
    };
    // Items and delimiters have no VR in either encoding.
    if (!explicitVR || e.Group == 0xfffe)
    {
      e.VR[0] = e.VR[1] = 0;
      e.Length = u32(b + 4);
      e.Value = at + 8;
      return true;
    }
    e.VR[0] = static_cast<char>(b[4]);
    e.VR[1] = static_cast<char>(b[5]);
    // GDCM asserts (aborts) on an unknown VR in the file meta group (the mutation driver).
    static const char* const known[] = { "AE", "AS", "AT", "CS", "DA", "DS", "DT", "FD", "FL", "IS",
      "LO", "LT", "OB", "OD", "OF", "OL", "OV", "OW", "PN", "SH", "SL", "SQ", "SS", "ST", "SV",
      "TM", "UC", "UI", "UL", "UN", "UR", "US", "UT", "UV" };
    if (std::find_if(std::begin(known), std::end(known),
          [&e](const char* v) { return v[0] == e.VR[0] && v[1] == e.VR[1]; }) == std::end(known))
    {
      char vr[16];
      std::snprintf(vr, sizeof(vr), "\\x%02x\\x%02x", b[4], b[5]);
      error = "is corrupt: element " + TagText(e.Group, e.Number) + " at byte " + Number(at) +
        " has an unknown VR " +
        (std::isupper(b[4]) && std::isupper(b[5]) ? Shown(std::string(e.VR, 2)) : std::string(vr));
      return false;
    }
    static const char* const longForms[] = { "OB", "OD", "OF", "OL", "OV", "OW", "SQ", "SV", "UC",
      "UN", "UR", "UT", "UV" };
    const bool longForm =
      std::find_if(std::begin(longForms), std::end(longForms),
        [&e](const char* v) { return v[0] == e.VR[0] && v[1] == e.VR[1]; }) != std::end(longForms);
    if (!longForm)
    {
      e.Length = static_cast<std::uint32_t>(b[6] | (b[7] << 8));
      e.Value = at + 8;
      return true;
    }
    if (!this->Get(at, b, 12))
    {
      error = "is cut: the header of element " + TagText(e.Group, e.Number) + " at byte " +
        Number(at) + " runs past the end of the file (" + Number(this->Size) + " bytes)";
      return false;
    }
    e.Length = u32(b + 8);
    e.Value = at + 12;
    return true;
  }

  // Elements from `at` up to `end` (defined length) or up to the item delimiter `stop`
  // (undefined length); `at` is left after what was read.
  bool Walk(
    double& at, double end, bool explicitVR, int depth, bool untilDelimiter, std::string& error)
  {
    if (depth > 32)
    {
      error = "is corrupt: its sequences nest deeper than 32 levels";
      return false;
    }
    while (at < end)
    {
      Element e;
      if (!this->Header(at, explicitVR, e, error))
      {
        return false;
      }
      if (e.Group == 0xfffe && e.Number == 0xe00d)
      {
        at = e.Value;
        if (untilDelimiter)
        {
          return true;
        }
        continue; // a stray delimiter: GDCM skips it too
      }
      const std::string tag = TagText(e.Group, e.Number);
      if (e.Length == 0xffffffffu)
      {
        // Undefined length: a sequence (or encapsulated pixel data) of items.
        const bool pixels = depth == 0 && e.Group == 0x7fe0 && e.Number == 0x0010;
        const bool implicitInside = !explicitVR || (e.VR[0] == 'U' && e.VR[1] == 'N');
        at = e.Value;
        if (pixels)
        {
          this->Encapsulated = true;
        }
        if (!this->Items(at, !implicitInside, depth, pixels, tag, error))
        {
          return false;
        }
        continue;
      }
      if (e.Value + e.Length > this->Size)
      {
        error = "is cut: element " + tag + " at byte " + Number(at) + " claims " +
          Number(e.Length) + " bytes, past the end of the file (" + Number(this->Size) + " bytes)";
        return false;
      }
      if (depth == 0)
      {
        this->Note(e);
      }
      at = e.Value + e.Length;
    }
    if (untilDelimiter)
    {
      error = "is cut: an item ends without its delimiter at the end of the file";
      return false;
    }
    return true;
  }

  // The items of an undefined-length sequence, up to its delimiter (fffe,e0dd).
  bool Items(
    double& at, bool explicitVR, int depth, bool pixels, const std::string& tag, std::string& error)
  {
    while (true)
    {
      Element item;
      if (!this->Header(at, false, item, error))
      {
        error = "is cut: sequence " + tag + " ends without its delimiter";
        return false;
      }
      at = item.Value;
      if (item.Group == 0xfffe && item.Number == 0xe0dd)
      {
        return true;
      }
      if (item.Group != 0xfffe || item.Number != 0xe000)
      {
        error = "is corrupt: sequence " + tag + " holds " + TagText(item.Group, item.Number) +
          " at byte " + Number(at - 8) + " where an item belongs";
        return false;
      }
      if (item.Length == 0xffffffffu && !pixels)
      {
        if (!this->Walk(at, this->Size, explicitVR, depth + 1, true, error))
        {
          return false;
        }
        continue;
      }
      if (item.Value + item.Length > this->Size)
      {
        error = "is cut: an item of " + tag + " at byte " + Number(at - 8) + " claims " +
          Number(item.Length) + " bytes, past the end of the file (" + Number(this->Size) +
          " bytes)";
        return false;
      }
      at = item.Value + item.Length;
    }
  }

  // The values the checks need, from the top-level data set.
  void Note(const Element& e)
  {
    auto us = [&]()
    {
      unsigned char b[2];
      return e.Length == 2 && this->Get(e.Value, b, 2) ? b[0] | (b[1] << 8) : -1;
    };
    if (e.Group == 0x0002 && e.Number == 0x0010)
    {
      this->TransferSyntax = this->Text(e.Value, e.Length);
    }
    else if (e.Group == 0x0028)
    {
      switch (e.Number)
      {
        case 0x0002:
          this->Samples = us();
          break;
        case 0x0004:
          this->Photometric = this->Text(e.Value, e.Length);
          break;
        case 0x0008:
          this->Frames = std::atof(this->Text(e.Value, e.Length).c_str());
          break;
        case 0x0010:
          this->Rows = us();
          break;
        case 0x0011:
          this->Columns = us();
          break;
        case 0x0030:
          this->HasSpacing = true;
          this->PixelSpacing = this->Text(e.Value, e.Length);
          break;
        case 0x0100:
          this->BitsAllocated = us();
          break;
        default:
          break;
      }
    }
    else if (e.Group == 0x7fe0 && e.Number == 0x0010)
    {
      this->PixelLength = e.Length;
    }
    else if (e.Group == 0x7fe0 && (e.Number == 0x0008 || e.Number == 0x0009))
    {
      this->Encapsulated = true; // float or double pixel data: GDCM's to judge
    }
  }

  std::ifstream In;
  double Size;
  std::string TransferSyntax, Photometric, PixelSpacing;
  bool HasSpacing = false, Encapsulated = false;
  int Rows = -1, Columns = -1, BitsAllocated = -1, Samples = 1;
  double Frames = 1, PixelLength = -1;
};
}

bool CheckDicomFile(const std::string& path, std::string& error)
{
  const double size = FileSize(path);
  if (size < 144)
  {
    return true; // the folder's own checks judge short files
  }
  DicomWalk walk(path, size);
  char magic[4];
  if (!walk.Get(128, magic, 4) || std::memcmp(magic, "DICM", 4) != 0)
  {
    return true; // not Part 10: GDCM reads or drops it
  }
  // The file meta group: explicit VR little endian, whatever the data set's transfer syntax.
  double at = 132;
  while (true)
  {
    unsigned char group[2];
    if (!walk.Get(at, group, 2))
    {
      error = "is cut: it ends after its file meta group, with no data set";
      return false;
    }
    if ((group[0] | (group[1] << 8)) != 0x0002)
    {
      break; // the data set, in its own transfer syntax
    }
    DicomWalk::Element e;
    if (!walk.Header(at, true, e, error))
    {
      return false;
    }
    if (e.Length == 0xffffffffu || e.Value + e.Length > size)
    {
      error = "is cut: element " + DicomWalk::TagText(e.Group, e.Number) + " at byte " +
        Number(at) + " runs past the end of the file";
      return false;
    }
    walk.Note(e);
    at = e.Value + e.Length;
  }
  const std::string& ts = walk.TransferSyntax;
  if (ts == "1.2.840.10008.1.2.2" || ts == "1.2.840.10008.1.2.1.99")
  {
    return true; // big endian or deflated: GDCM's to judge
  }
  const bool explicitVR = ts != "1.2.840.10008.1.2";
  if (!walk.Walk(at, size, explicitVR, 0, false, error))
  {
    return false;
  }
  if (walk.HasSpacing)
  {
    std::vector<double> v;
    std::string bad, text = walk.PixelSpacing;
    std::replace(text.begin(), text.end(), '\\', ' ');
    if (!ParseNumbers(text, v, bad) || v.size() != 2 || !(v[0] > 0) || !(v[1] > 0))
    {
      error = "has an invalid PixelSpacing (0028,0030) " + Shown(walk.PixelSpacing) +
        "; it must be two positive numbers (row and column spacing, mm)";
      return false;
    }
  }
  if (walk.PixelLength < 0 && !walk.Encapsulated && walk.Rows > 0 && walk.Columns > 0)
  {
    // GDCM drops such a file from the series without a word.
    error = "has Rows and Columns but no pixel data (7fe0,0010): is it cut?";
    return false;
  }
  const int bits = walk.BitsAllocated;
  if (walk.PixelLength >= 0 && bits != -1 && bits != 1 && bits != 12 &&
    (bits < 8 || bits > 64 || bits % 8 != 0))
  {
    error = "has an invalid BitsAllocated (0028,0100) " + std::to_string(bits) +
      "; expected 1, 12 or a multiple of 8 up to 64";
    return false;
  }
  const bool subsampled = walk.Photometric.find("_42") != std::string::npos;
  if (walk.PixelLength >= 0 && !walk.Encapsulated && !subsampled && walk.Rows >= 0 &&
    walk.Columns >= 0 && walk.BitsAllocated > 0)
  {
    const double frames = walk.Frames >= 1 ? std::floor(walk.Frames) : 1;
    const double samples = walk.Samples > 0 ? walk.Samples : 1;
    const double needed =
      std::ceil(walk.Rows * walk.Columns * samples * frames * walk.BitsAllocated / 8.0);
    const bool padded = std::fmod(needed, 2) == 1 && walk.PixelLength == needed + 1;
    if (walk.PixelLength != needed && !padded)
    {
      error = "has pixel data (7fe0,0010) of " + FormatBytes(walk.PixelLength) + " where Rows " +
        std::to_string(walk.Rows) + " x Columns " + std::to_string(walk.Columns) +
        " x SamplesPerPixel " + Number(samples) +
        (frames > 1 ? " x frames " + Number(frames) : "") + " x BitsAllocated " +
        std::to_string(walk.BitsAllocated) + " / 8 needs " + FormatBytes(needed);
      return false;
    }
  }
  return true;
}
}
