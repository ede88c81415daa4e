#include "chainmailFiles.h"

#include "chainmailParse.h"

#include "vtkChainMailOutputFile.h"
#include "vtkNew.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

namespace chainmail
{
//------------------------------------------------------------------------------
void CheckReadableFile(const std::string& path, const char* role, bool allowEmpty)
{
  const std::string what = std::string(role) + " " + Quote(path);
  struct stat st;
  if (::stat(path.c_str(), &st) != 0)
  {
    throw Failure(
      what + (errno == ENOENT ? " does not exist" : std::string(": ") + std::strerror(errno)));
  }
  if (S_ISDIR(st.st_mode))
  {
    throw Failure(what + " is a directory, not a file");
  }
  if (!S_ISREG(st.st_mode))
  {
    throw Failure(what + " is not a regular file");
  }
  // Opening and reading a byte is the real test: access() says yes to root for anything.
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    throw Failure("cannot open " + what + ": " + std::strerror(errno));
  }
  in.get();
  if (in.bad())
  {
    throw Failure("cannot read " + what + ": " + std::strerror(errno));
  }
  if (in.eof() && !allowEmpty)
  {
    throw Failure(what + " is empty");
  }
}

std::string Extension(const std::string& path)
{
  const std::size_t dot = path.find_last_of('.');
  const std::size_t slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash))
  {
    return std::string();
  }
  std::string ext = path.substr(dot);
  std::transform(ext.begin(), ext.end(), ext.begin(),
    [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

//------------------------------------------------------------------------------
OutputFile::OutputFile(const std::string& final, const ProtectedPaths& inputs)
  : File(vtkChainMailOutputFile::New())
{
  for (const auto& p : inputs)
  {
    this->File->AddProtectedPath(p.first, p.second);
  }
  if (!this->File->Open(final))
  {
    const std::string why = this->File->GetLastError();
    this->File->Delete();
    throw Failure(why);
  }
}

OutputFile::~OutputFile()
{
  this->File->Delete(); // discards an uncommitted output
}

const std::string& OutputFile::TempPath() const
{
  return this->File->GetTemporaryPath();
}

void OutputFile::Commit()
{
  if (!this->File->Commit())
  {
    throw Failure(this->File->GetLastError());
  }
}

void OutputFile::CommitTogether(OutputFile& a, OutputFile& b)
{
  vtkChainMailOutputFile* both[] = { a.File, b.File };
  std::string why;
  if (!vtkChainMailOutputFile::CommitAll(both, 2, why))
  {
    throw Failure(why);
  }
}

void CheckOutput(const std::string& option, const std::string& path, const ProtectedPaths& inputs)
{
  vtkNew<vtkChainMailOutputFile> file;
  for (const auto& p : inputs)
  {
    file->AddProtectedPath(p.first, p.second);
  }
  std::string why;
  if (!file->Check(path, why))
  {
    throw Failure((option.empty() ? std::string("output") : option) + " " + why);
  }
}
}

//------------------------------------------------------------------------------
namespace chainmail
{
namespace
{
std::string Attribute(const std::string& tag, const std::string& name)
{
  const std::string key = " " + name + "=\"";
  const std::size_t at = tag.find(key);
  if (at == std::string::npos)
  {
    return std::string();
  }
  const std::size_t end = tag.find('"', at + key.size());
  return end == std::string::npos ? std::string()
                                  : tag.substr(at + key.size(), end - at - key.size());
}

int TypeBytes(const std::string& type)
{
  for (const auto& t : { std::make_pair("Int8", 1), std::make_pair("UInt8", 1),
         std::make_pair("Int16", 2), std::make_pair("UInt16", 2), std::make_pair("Int32", 4),
         std::make_pair("UInt32", 4), std::make_pair("Int64", 8), std::make_pair("UInt64", 8),
         std::make_pair("Float32", 4), std::make_pair("Float64", 8) })
  {
    if (type == t.first)
    {
      return t.second;
    }
  }
  return 0;
}

std::string Bytes(double b)
{
  const char* units[] = { "bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB" };
  int u = 0;
  while (b >= 1024.0 && u < 6)
  {
    b /= 1024.0;
    ++u;
  }
  char text[64];
  std::snprintf(text, sizeof(text), u ? "%.1f %s" : "%.0f %s", b, units[u]);
  return text;
}

bool IsBase64(unsigned char c)
{
  return std::isalnum(c) || c == '+' || c == '/' || c == '=';
}

// Base64 read one character at a time (blanks skipped): the alphabet, and '=' only as the
// padding that ends a group of four ("xx==", "xxx=").
struct Base64Text
{
  std::size_t Count = 0;
  bool Padding = false;
  bool OneStream = false; // uncompressed inline array: header and data in one stream
  bool Padded = false;

  bool Add(unsigned char c)
  {
    const std::size_t place = this->Count++ % 4;
    if (!IsBase64(c) || (this->OneStream && this->Padded && c != '='))
    {
      return false;
    }
    this->Padded = this->Padded || c == '=';
    if (c == '=')
    {
      this->Padding = true;
      return place >= 2;
    }
    const bool ok = !this->Padding || place == 0;
    this->Padding = false;
    return ok;
  }
};

// A byte of file content for a message: printable, or as \xNN.
std::string ShownByte(unsigned char c)
{
  char text[16];
  std::snprintf(text, sizeof(text), c >= 0x20 && c < 0x7f ? "'%c'" : "'\\x%02x'", c);
  return text;
}
}

void CheckAppendedData(const std::string& path)
{
  const long pages = ::sysconf(_SC_PHYS_PAGES), pageSize = ::sysconf(_SC_PAGE_SIZE);
  const double maxBytes = pages > 0 && pageSize > 0 ? static_cast<double>(pages) * pageSize : 1e18;
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    return; // the reader reports it
  }
  in.seekg(0, std::ios::end);
  const double fileSize = static_cast<double>(in.tellg());
  in.seekg(0);
  // The XML part: everything up to the raw data's leading '_'. Bounded: a header of more
  // than 64 MiB is not one we wrote or VTK would.
  std::string xml;
  const std::string marker = "<AppendedData";
  std::vector<char> chunk(1 << 16);
  std::size_t appended = std::string::npos;
  while (xml.size() < (64u << 20) && in)
  {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    xml.append(chunk.data(), static_cast<std::size_t>(in.gcount()));
    appended = xml.find(marker);
    if (appended != std::string::npos && xml.find('_', appended) != std::string::npos)
    {
      break;
    }
  }
  const std::string what = "input file " + Quote(path);
  // Sizes from the Extent: points and cells, and each array's expected bytes.
  const std::size_t piece = xml.find("<Piece");
  double points = -1, cells = -1;
  if (piece != std::string::npos)
  {
    const std::string tag = xml.substr(piece, xml.find('>', piece) - piece);
    std::istringstream e(Attribute(tag, "Extent"));
    long long x[6];
    if (e >> x[0] >> x[1] >> x[2] >> x[3] >> x[4] >> x[5])
    {
      // One piece, inside the whole extent (VTK fails, and leaks, on a piece outside it).
      const std::size_t whole = xml.rfind("WholeExtent=\"", piece);
      if (whole != std::string::npos)
      {
        std::istringstream w(xml.substr(whole + 13, xml.find('"', whole + 13) - whole - 13));
        long long wx[6];
        if (w >> wx[0] >> wx[1] >> wx[2] >> wx[3] >> wx[4] >> wx[5])
        {
          double wholePoints = 1;
          for (int a = 0; a < 3; ++a)
          {
            if (x[2 * a] < wx[2 * a] || x[2 * a + 1] > wx[2 * a + 1])
            {
              throw Failure(what + ": its piece's Extent " + Quote(Attribute(tag, "Extent")) +
                " lies outside its WholeExtent");
            }
            wholePoints *= std::max(
              1.0, static_cast<double>(wx[2 * a + 1]) - static_cast<double>(wx[2 * a]) + 1);
          }
          // VTK allocates the whole extent's points.
          if (wholePoints * 3 * 8 > maxBytes)
          {
            throw Failure(what + " has a WholeExtent of " + Bytes(wholePoints * 3 * 8) +
              " of points alone, more than the " + Bytes(maxBytes) + " of memory");
          }
        }
      }
      points = cells = 1;
      for (int a = 0; a < 3; ++a)
      {
        const double n = static_cast<double>(x[2 * a + 1]) - static_cast<double>(x[2 * a]) + 1;
        if (n < 1)
        {
          points = cells = 0;
          break;
        }
        points *= n;
        cells *= std::max(1.0, n - 1);
      }
      if (points * 3 * 8 > maxBytes)
      {
        throw Failure(what + " has an Extent of " + Attribute(tag, "Extent") + ": " +
          Bytes(points * 3 * 8) + " of points alone, more than the " + Bytes(maxBytes) +
          " of memory");
      }
    }
  }
  // Points of 3 components: VTK's reader leaks and fails on anything else.
  const std::size_t points3 = xml.find("<Points");
  if (points3 != std::string::npos)
  {
    const std::size_t array = xml.find("<DataArray", points3);
    if (array != std::string::npos && array < xml.find("</Points", points3))
    {
      const std::string tag = xml.substr(array, xml.find('>', array) - array);
      const std::string components = Attribute(tag, "NumberOfComponents");
      if (components != "3")
      {
        throw Failure(what + ": its points array has " +
          (components.empty() ? std::string("1") : Quote(components)) +
          " component(s); points have 3");
      }
    }
  }
  const std::size_t vtkFile = xml.find("<VTKFile");
  const std::string fileTag = vtkFile == std::string::npos
    ? std::string()
    : xml.substr(vtkFile, xml.find('>', vtkFile) - vtkFile);
  // Inline binary arrays: VTK's base64 decoder takes any character as data (a '!' decodes
  // to zeros), so every one must be of the alphabet, in whole groups of four.
  for (std::size_t at = xml.find("<DataArray"), lastArray = appended;
       at != std::string::npos && at < lastArray; at = xml.find("<DataArray", at + 1))
  {
    const std::size_t close = xml.find('>', at);
    if (close == std::string::npos)
    {
      break;
    }
    const std::string tag = xml.substr(at, close - at);
    if (Attribute(tag, "format") != "binary" || (!tag.empty() && tag.back() == '/'))
    {
      continue;
    }
    const std::size_t end = std::min(xml.find('<', close), xml.size());
    const std::string name = Attribute(tag, "Name");
    const std::string array = "array " + Quote(name.empty() ? Attribute(tag, "type") : name);
    Base64Text text;
    text.OneStream = Attribute(fileTag, "compressor").empty();
    for (std::size_t c = close + 1; c < end; ++c)
    {
      const unsigned char ch = static_cast<unsigned char>(xml[c]);
      if (!std::isspace(ch) && !text.Add(ch))
      {
        throw Failure(what + " is corrupt: " + array + " has " + ShownByte(ch) + " at byte " +
          std::to_string(c) + ", which is not base64 there");
      }
    }
    if (text.Count % 4 != 0)
    {
      throw Failure(what + " is corrupt: " + array + " has " + std::to_string(text.Count) +
        " base64 characters, not whole groups of 4");
    }
  }
  if (appended == std::string::npos)
  {
    return; // ASCII or inline data: the XML parser sees it whole
  }
  const std::string appendedTag = xml.substr(appended, xml.find('>', appended) - appended);
  const std::string encoding = Attribute(appendedTag, "encoding");
  const bool base64 = encoding == "base64";
  if (!base64 && encoding != "raw")
  {
    // VTK reports an unknown encoding and reads on through a base64 stream with no input
    // (a segmentation fault: the grid fuzzer).
    throw Failure(what + " is corrupt: its appended data has encoding " + Quote(encoding) +
      "; VTK reads \"raw\" or \"base64\"");
  }
  const int headerBytes = Attribute(fileTag, "header_type") == "UInt64" ? 8 : 4;
  const bool swap = Attribute(fileTag, "byte_order") == "BigEndian";
  const std::string compressor = Attribute(fileTag, "compressor");
  // zlib expands at most ~1032:1, LZ4 ~255:1; LZMA is not bounded usefully.
  const double ratio = compressor.find("LZ4") != std::string::npos ? 256.0
    : compressor.find("ZLib") != std::string::npos                 ? 1033.0
                                                                   : 0.0;
  // The data starts after the tag, blanks and one '_'; VTK takes whatever byte comes first
  // as that '_', so anything else would shift every offset.
  std::size_t underscore = xml.find('>', appended);
  if (underscore != std::string::npos)
  {
    underscore = xml.find_first_not_of(" \t\r\n", underscore + 1);
  }
  if (underscore == std::string::npos || xml[underscore] != '_')
  {
    throw Failure(what + " is corrupt: its appended data does not start with '_'");
  }
  const double base = static_cast<double>(underscore + 1);
  if (base64)
  {
    // As for inline arrays: every character up to </AppendedData> must be base64.
    in.clear();
    in.seekg(static_cast<std::streamoff>(base));
    double position = base;
    bool done = false;
    Base64Text text;
    // Uncompressed, each array is one stream (header and data): '=' only at its end, so
    // padding may only be followed by the start of the next array.
    text.OneStream = compressor.empty();
    std::vector<double> starts;
    for (std::size_t at = xml.find(" offset=\""); at != std::string::npos && at < appended;
         at = xml.find(" offset=\"", at + 1))
    {
      starts.push_back(std::atof(xml.c_str() + at + 9));
    }
    std::sort(starts.begin(), starts.end());
    while (!done && in)
    {
      in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
      const std::streamsize got = in.gcount();
      for (std::streamsize c = 0; c < got; ++c, ++position)
      {
        const unsigned char ch = static_cast<unsigned char>(chunk[static_cast<std::size_t>(c)]);
        if (ch == '<')
        {
          done = true;
          break;
        }
        if (text.Padded && std::binary_search(starts.begin(), starts.end(), position - base))
        {
          text.Padded = false; // the next array's stream
        }
        if (!std::isspace(ch) && !text.Add(ch))
        {
          char at[32];
          std::snprintf(at, sizeof(at), "%.0f", position);
          if (text.OneStream && text.Padded && IsBase64(ch))
          {
            throw Failure(what + " is corrupt: its base64 appended data goes on at byte " + at +
              " after '=' padding, inside an array's stream");
          }
          throw Failure(what + " is corrupt: its base64 appended data has " + ShownByte(ch) +
            " at byte " + at + ", which is not base64 there");
        }
      }
    }
  }
  auto read = [&](double at) -> double
  {
    unsigned char b[8] = { 0 };
    in.clear();
    in.seekg(static_cast<std::streamoff>(at));
    in.read(reinterpret_cast<char*>(b), headerBytes);
    if (swap)
    {
      std::reverse(b, b + headerBytes);
    }
    std::uint64_t v = 0;
    for (int n = headerBytes - 1; n >= 0; --n)
    {
      v = (v << 8) | b[n];
    }
    return static_cast<double>(v);
  };
  // The first header word of a base64 block (VTK encodes the header on its own).
  auto read64 = [&](double at, int word) -> double
  {
    char text[32] = { 0 };
    in.clear();
    in.seekg(static_cast<std::streamoff>(at));
    in.read(text, sizeof(text));
    unsigned char bytes[24] = { 0 };
    int n = 0;
    for (int q = 0; q + 3 < 32; q += 4)
    {
      unsigned v = 0;
      for (int c = 0; c < 4; ++c)
      {
        const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        const char* hit = text[q + c] ? std::strchr(table, text[q + c]) : nullptr;
        v = (v << 6) | (hit ? static_cast<unsigned>(hit - table) : 0u);
      }
      bytes[n++] = static_cast<unsigned char>(v >> 16);
      bytes[n++] = static_cast<unsigned char>(v >> 8);
      bytes[n++] = static_cast<unsigned char>(v);
    }
    unsigned char* w = bytes + word * headerBytes;
    if (swap)
    {
      std::reverse(w, w + headerBytes);
    }
    std::uint64_t v = 0;
    for (int k = headerBytes - 1; k >= 0; --k)
    {
      v = (v << 8) | w[k];
    }
    return static_cast<double>(v);
  };
  // Every appended DataArray: its block must lie inside the file, and hold what it claims.
  // Field data's string arrays are written as <Array>, every other array as <DataArray>.
  auto nextArray = [&xml](std::size_t from)
  { return std::min(xml.find("<DataArray", from), xml.find("<Array ", from)); };
  for (std::size_t at = nextArray(0); at != std::string::npos && at < appended;
       at = nextArray(at + 1))
  {
    const std::string tag = xml.substr(at, xml.find('>', at) - at);
    // VTK reads an array with an offset as appended, whatever its format attribute says.
    if (Attribute(tag, "format") != "appended" && Attribute(tag, "offset").empty())
    {
      continue;
    }
    // The section it is in decides its tuple count: points, cells, or (field data) its own.
    std::size_t section = 0;
    int kind = 0;
    const char* sections[] = { "<Points", "<PointData", "<CellData", "<FieldData" };
    for (int k = 0; k < 4; ++k)
    {
      const std::size_t s = xml.rfind(sections[k], at);
      if (s != std::string::npos && s + 1 > section)
      {
        section = s + 1;
        kind = k;
      }
    }
    const std::string name = Attribute(tag, "Name");
    const std::string array = "array " + Quote(name.empty() ? Attribute(tag, "type") : name);
    char* end = nullptr;
    const std::string offsetText = Attribute(tag, "offset");
    const double offset = std::strtod(offsetText.c_str(), &end);
    if (offsetText.empty() || *end || !(offset >= 0) || !std::isfinite(offset))
    {
      throw Failure(what + ": " + array + " has no valid offset into its appended data");
    }
    const double start = base + offset;
    double stored = 0, decoded = 0;
    if (start + headerBytes > fileSize)
    {
      throw Failure(what + " is truncated: " + array + " starts past the end of the file");
    }
    if (base64)
    {
      // Only the claim is checked here: VTK would allocate it before decoding anything.
      const double first = read64(start, 0);
      const double claimed = compressor.empty() ? first : first * headerBytes;
      const double left = fileSize - start;
      if (claimed > 0.75 * left + 16)
      {
        throw Failure(what + " is truncated or corrupt: " + array + " claims " + Bytes(claimed) +
          (compressor.empty() ? "" : " of block sizes") + " in base64 data of " + Bytes(left));
      }
      if (!compressor.empty() && first > 0)
      {
        // The compressed size of each block: VTK allocates it before decoding it.
        const std::size_t words = 3 + static_cast<std::size_t>(first);
        const std::size_t chars = (words * headerBytes + 2) / 3 * 4;
        std::string text(chars, 'A');
        in.clear();
        in.seekg(static_cast<std::streamoff>(start));
        in.read(&text[0], static_cast<std::streamsize>(chars));
        const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        std::vector<unsigned char> bytes;
        for (std::size_t q = 0; q + 3 < chars; q += 4)
        {
          unsigned v = 0;
          for (int c = 0; c < 4; ++c)
          {
            const char* hit = text[q + c] ? std::strchr(table, text[q + c]) : nullptr;
            v = (v << 6) | (hit ? static_cast<unsigned>(hit - table) : 0u);
          }
          bytes.push_back(static_cast<unsigned char>(v >> 16));
          bytes.push_back(static_cast<unsigned char>(v >> 8));
          bytes.push_back(static_cast<unsigned char>(v));
        }
        double compressed = 0;
        for (std::size_t w = 3; w < words && (w + 1) * headerBytes <= bytes.size(); ++w)
        {
          unsigned char* b = bytes.data() + w * headerBytes;
          if (swap)
          {
            std::reverse(b, b + headerBytes);
          }
          std::uint64_t v = 0;
          for (int k = headerBytes - 1; k >= 0; --k)
          {
            v = (v << 8) | b[k];
          }
          compressed += static_cast<double>(v);
        }
        if (compressed > 0.75 * left + 16)
        {
          throw Failure(what + " is truncated or corrupt: " + array + " claims " +
            Bytes(compressed) + " of compressed blocks in base64 data of " + Bytes(left));
        }
      }
      if (!compressor.empty() && ratio > 0)
      {
        // VTK allocates a whole block before inflating it: bound the block sizes too.
        const double blockSize = read64(start, 1), last = read64(start, 2);
        const double most = std::max(blockSize, last);
        const double total =
          first > 0 ? (first - 1) * blockSize + (last > 0 ? last : blockSize) : 0;
        if (most > ratio * 0.75 * left + 4096 || total > ratio * 0.75 * left + 4096)
        {
          throw Failure(what + ": " + array + " claims " + Bytes(std::max(most, total)) + " from " +
            Bytes(0.75 * left) + " of compressed data, more than " + compressor + " can expand to");
        }
      }
      continue;
    }
    if (compressor.empty())
    {
      decoded = read(start);
      stored = headerBytes + decoded;
    }
    else
    {
      const double blocks = read(start);
      const double blockSize = read(start + headerBytes);
      const double last = read(start + 2.0 * headerBytes);
      if (blocks > (fileSize - start) / headerBytes)
      {
        char count[32];
        std::snprintf(count, sizeof(count), "%.0f", blocks); // up to 2^64: not a long long
        throw Failure(
          what + " is truncated or corrupt: " + array + " claims " + count + " compressed blocks");
      }
      stored = (3 + blocks) * headerBytes;
      for (double b = 0; b < blocks; ++b)
      {
        stored += read(start + (3 + b) * headerBytes);
      }
      decoded = blocks > 0 ? (blocks - 1) * blockSize + (last > 0 ? last : blockSize) : 0;
      if (ratio > 0 && decoded > ratio * stored + 4096)
      {
        throw Failure(what + ": " + array + " claims " + Bytes(decoded) + " from " + Bytes(stored) +
          " of compressed data, more than " + compressor + " can expand to");
      }
    }
    if (start + stored > fileSize)
    {
      throw Failure(what + " is truncated: " + array + " needs " + Bytes(stored) +
        " of appended data, the file has " + Bytes(std::max(0.0, fileSize - start)) + " left");
    }
    const int typeBytes = TypeBytes(Attribute(tag, "type"));
    const std::string components = Attribute(tag, "NumberOfComponents");
    const double count = kind == 3 ? -1 : kind == 2 ? cells : points;
    if (typeBytes > 0 && count >= 0)
    {
      const double expected =
        count * typeBytes * (components.empty() ? 1 : std::atof(components.c_str()));
      if (decoded != expected && Attribute(tag, "type") != "String")
      {
        throw Failure(what + " is corrupt: " + array + " holds " + Bytes(decoded) +
          " where its Extent needs " + Bytes(expected));
      }
    }
  }
}
}
