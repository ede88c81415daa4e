// Deterministic mutation driver of the scan reader (issue 12), built with the project's
// compiler (gcc): Debian's ITK headers refuse Clang, so libFuzzer cannot reach ITK's own
// NRRD, MetaImage and NIfTI parsers. This program mutates valid seeds (its own and the
// committed corpus) with bit flips, byte sets, interesting numbers, truncation, insertion,
// deletion and splices, reads each result through vtkChainMailScanReader, and asserts:
//   * no crash (ASan in the ASan stage);
//   * a failure is one non-empty line in GetLastError();
//   * an accepted image is whole: 1 component, as many voxels as its extent, dimensions >= 1;
//   * a seed cut by 8 bytes or more is never accepted (no partial image).
// DICOM seeds are one slice, read as the middle of a 3-slice series folder; a cut slice may
// also be dropped with a warning naming it (GDCM reads no image from it), never silently.
// Usage: chainmail_mutate_scan [--runs N] [--seconds S] [--seed K] [--findings DIR] [CORPUS...]
// Prints "executions=N findings=F"; exit 1 when F > 0 (each finding saved in DIR).
#include "vtkChainMailScanReader.h"

#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkLogger.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkOutputWindow.h"
#include "vtkPointData.h"

#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <dirent.h>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

namespace
{
struct Seed
{
  std::string Extension; // ".nrrd", ".mha", ".nii", ".nii.gz", ".dcm"
  std::string Bytes;
  bool Whole = false;  // a valid file without trailing slack: any cut of 8+ bytes must fail
  bool Refuse = false; // a past finding ("refuse-*" in the corpus): must be refused as it is
};

std::string Gzip(const std::string& data, int windowBits)
{
  z_stream z;
  std::memset(&z, 0, sizeof(z));
  deflateInit2(&z, 6, Z_DEFLATED, windowBits, 8, Z_DEFAULT_STRATEGY);
  std::string out(deflateBound(&z, data.size()) + 32, '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  z.avail_in = static_cast<uInt>(data.size());
  z.next_out = reinterpret_cast<Bytef*>(&out[0]);
  z.avail_out = static_cast<uInt>(out.size());
  deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  return out;
}

std::string Voxels(std::size_t n, int seed)
{
  std::string v(n, '\0');
  for (std::size_t i = 0; i < n; ++i)
  {
    v[i] = static_cast<char>((i * 7 + static_cast<std::size_t>(seed)) & 0xff);
  }
  return v;
}

std::string Nifti(bool gz)
{
  std::string h(352, '\0');
  auto put = [&h](std::size_t at, const void* v, std::size_t n) { std::memcpy(&h[at], v, n); };
  const std::int32_t size = 348;
  put(0, &size, 4);
  const std::int16_t dim[8] = { 3, 6, 5, 4, 1, 1, 1, 1 };
  put(40, dim, 16);
  const std::int16_t datatype = 4, bitpix = 16;
  put(70, &datatype, 2);
  put(72, &bitpix, 2);
  const float pixdim[8] = { 1, 0.5f, 0.7f, 1.2f, 1, 1, 1, 1 };
  put(76, pixdim, 32);
  const float offset = 352, slope = 1;
  put(108, &offset, 4);
  put(112, &slope, 4);
  const std::int16_t qform = 1;
  put(252, &qform, 2);
  put(344, "n+1\0", 4);
  const std::string file = h + Voxels(6 * 5 * 4 * 2, 3);
  return gz ? Gzip(file, 15 + 16) : file;
}

// A DICOM element, explicit or implicit VR little endian (the file meta group is explicit).
std::string DicomElement(
  std::uint16_t group, std::uint16_t element, const char* vr, std::string value, bool implicitVR)
{
  if (value.size() % 2)
  {
    value += std::strcmp(vr, "UI") == 0 || std::strcmp(vr, "OB") == 0 ? '\0' : ' ';
  }
  std::string e(4, '\0');
  std::memcpy(&e[0], &group, 2);
  std::memcpy(&e[2], &element, 2);
  const std::uint32_t length = static_cast<std::uint32_t>(value.size());
  if (implicitVR && group != 2)
  {
    e.append(reinterpret_cast<const char*>(&length), 4);
  }
  else if (!std::strcmp(vr, "OB") || !std::strcmp(vr, "OW") || !std::strcmp(vr, "SQ"))
  {
    e += std::string(vr) + std::string(2, '\0');
    e.append(reinterpret_cast<const char*>(&length), 4);
  }
  else
  {
    const std::uint16_t shortLength = static_cast<std::uint16_t>(length);
    e += vr;
    e.append(reinterpret_cast<const char*>(&shortLength), 2);
  }
  return e + value;
}

// Slice z of a 3-slice 6x5 CT series of 16-bit voxels, 1.5 apart.
std::string DicomSlice(int z, bool implicitVR)
{
  auto el = [implicitVR](std::uint16_t g, std::uint16_t n, const char* vr, const std::string& v)
  { return DicomElement(g, n, vr, v, implicitVR); };
  auto us = [](std::uint16_t v) { return std::string(reinterpret_cast<const char*>(&v), 2); };
  const std::string sop = "1.2.826.0.1.3680043.9.7." + std::to_string(z + 1);
  const std::string ct = "1.2.840.10008.5.1.4.1.1.2";
  std::string meta = el(2, 1, "OB", std::string("\0\1", 2)) + el(2, 2, "UI", ct) +
    el(2, 3, "UI", sop) +
    el(2, 0x10, "UI", implicitVR ? "1.2.840.10008.1.2" : "1.2.840.10008.1.2.1") +
    el(2, 0x12, "UI", "1.2.826.0.1.3680043.9.7");
  const std::uint32_t metaLength = static_cast<std::uint32_t>(meta.size());
  meta = el(2, 0, "UL", std::string(reinterpret_cast<const char*>(&metaLength), 4)) + meta;
  char position[64];
  std::snprintf(position, sizeof(position), "0\\0\\%g", 1.5 * z);
  const std::string data = el(8, 0x16, "UI", ct) + el(8, 0x18, "UI", sop) +
    el(8, 0x60, "CS", "CT") + el(0x10, 0x10, "PN", "Mutate^Phantom") +
    el(0x20, 0xd, "UI", "1.2.826.0.1.3680043.9.7.1") +
    el(0x20, 0xe, "UI", "1.2.826.0.1.3680043.9.7.2") + el(0x20, 0x13, "IS", std::to_string(z + 1)) +
    el(0x20, 0x32, "DS", position) + el(0x20, 0x37, "DS", "1\\0\\0\\0\\1\\0") +
    el(0x28, 2, "US", us(1)) + el(0x28, 4, "CS", "MONOCHROME2") + el(0x28, 0x10, "US", us(5)) +
    el(0x28, 0x11, "US", us(6)) + el(0x28, 0x30, "DS", "0.7\\0.5") + el(0x28, 0x100, "US", us(16)) +
    el(0x28, 0x101, "US", us(16)) + el(0x28, 0x102, "US", us(15)) + el(0x28, 0x103, "US", us(0)) +
    el(0x7fe0, 0x10, "OW", Voxels(6 * 5 * 2, z));
  return std::string(128, '\0') + "DICM" + meta + data;
}

std::vector<Seed> BuiltInSeeds()
{
  std::vector<Seed> seeds;
  const std::string nrrd = "NRRD0004\ntype: short\ndimension: 3\nsizes: 6 5 4\n"
                           "spacings: 0.5 0.7 1.2\n";
  const std::string v = Voxels(6 * 5 * 4 * 2, 1);
  seeds.push_back({ ".nrrd", nrrd + "encoding: raw\nendian: little\n\n" + v, true });
  seeds.push_back(
    { ".nrrd", nrrd + "encoding: gzip\nendian: little\n\n" + Gzip(v, 15 + 16), true });
  std::string ascii;
  for (int i = 0; i < 120; ++i)
  {
    ascii += std::to_string(i * 37 - 2000) + (i % 6 == 5 ? "\n" : " ");
  }
  seeds.push_back({ ".nrrd", nrrd + "encoding: ascii\n\n" + ascii, true });
  const std::string mha = "ObjectType = Image\nNDims = 3\nDimSize = 6 5 4\n"
                          "ElementSpacing = 0.5 0.7 1.2\nElementType = MET_SHORT\n";
  seeds.push_back({ ".mha", mha + "ElementDataFile = LOCAL\n" + v, true });
  const std::string z = Gzip(v, 15);
  seeds.push_back({ ".mha",
    mha + "CompressedData = True\nCompressedDataSize = " + std::to_string(z.size()) +
      "\nElementDataFile = LOCAL\n" + z,
    true });
  seeds.push_back({ ".nii", Nifti(false), true });
  seeds.push_back({ ".nii.gz", Nifti(true), true });
  seeds.push_back({ ".dcm", DicomSlice(1, false), true });
  seeds.push_back({ ".dcm", DicomSlice(1, true), true });
  // The ascii variant that once aborted (second re-test): values separated by commas.
  std::string commas;
  for (int i = 0; i < 6 * 5 * 4; ++i)
  {
    commas += std::to_string(i * 37 - 2000) + (i % 6 == 5 ? ",\n" : ", ");
  }
  seeds.push_back({ ".nrrd", nrrd + "encoding: ascii\n\n" + commas, false });
  return seeds;
}

// Corpus files: the extension from the name ("good-nii", "h-truncated.nii"); not "Whole".
void AddCorpus(const std::string& dir, std::vector<Seed>& seeds)
{
  DIR* d = ::opendir(dir.c_str());
  if (!d)
  {
    return;
  }
  std::vector<std::string> names;
  while (const dirent* e = ::readdir(d))
  {
    names.emplace_back(e->d_name);
  }
  ::closedir(d);
  std::sort(names.begin(), names.end());
  for (const std::string& name : names)
  {
    const bool gz = name.size() > 7 && name.compare(name.size() - 7, 7, ".nii.gz") == 0;
    const char* ext = gz                       ? ".nii.gz"
      : name.find("nii") != std::string::npos  ? ".nii"
      : name.find("mha") != std::string::npos  ? ".mha"
      : name.find("nrrd") != std::string::npos ? ".nrrd"
                                               : nullptr;
    if (!ext)
    {
      continue;
    }
    std::ifstream in(dir + "/" + name, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    if (!text.str().empty())
    {
      seeds.push_back({ ext, text.str(), false, name.rfind("refuse-", 0) == 0 });
    }
  }
}

// Quiet VTK: the reader reports with vtkErrorMacro; the driver checks GetLastError().
class QuietWindow : public vtkOutputWindow
{
public:
  static QuietWindow* New();
  vtkTypeMacro(QuietWindow, vtkOutputWindow);
  void DisplayText(const char*) override {}
};
vtkStandardNewMacro(QuietWindow);

struct Driver
{
  std::mt19937_64 Random;
  std::vector<Seed> Seeds;
  std::string Work;
  std::string Findings;
  long long Executions = 0;
  long long Accepted = 0;
  long long Found = 0;

  std::size_t Below(std::size_t n) { return n ? static_cast<std::size_t>(this->Random() % n) : 0; }

  // One to four mutations; `cut` says whether the result is only a truncation of the seed.
  std::string Mutate(const Seed& seed, bool& cutOnly, std::size_t& cutBy)
  {
    std::string s = seed.Bytes;
    cutOnly = false;
    cutBy = 0;
    if (this->Below(8) == 0)
    {
      cutBy = 8 + this->Below(s.size() > 8 ? s.size() - 8 : 1);
      s.resize(s.size() > cutBy ? s.size() - cutBy : 0);
      cutOnly = true;
      return s;
    }
    static const char* const numbers[] = { "0", "-1", "1e400", "nan", "inf", "-0", "4294967296",
      "18446744073709551620", "2147483648", "9999999999", "1e-400", "0x10", "65536", "-32769",
      "1.5", "" };
    const int count = 1 + static_cast<int>(this->Below(4));
    for (int m = 0; m < count && !s.empty(); ++m)
    {
      const std::size_t at = this->Below(s.size());
      switch (this->Below(8))
      {
        case 0: // bit flip
          s[at] = static_cast<char>(s[at] ^ (1 << this->Below(8)));
          break;
        case 1: // byte set to an edge value
        {
          static const unsigned char edges[] = { 0, 1, 0x7f, 0x80, 0xff, '\n', ' ', ':', '=' };
          s[at] = static_cast<char>(edges[this->Below(sizeof(edges))]);
          break;
        }
        case 2: // a number of a header replaced by an interesting one
        {
          const std::size_t digit = s.find_first_of("0123456789", at);
          if (digit != std::string::npos && digit < 600)
          {
            const std::size_t end = s.find_first_not_of("0123456789.-e", digit);
            s.replace(digit, (end == std::string::npos ? s.size() : end) - digit,
              numbers[this->Below(sizeof(numbers) / sizeof(numbers[0]))]);
          }
          break;
        }
        case 3: // binary field overwritten with an edge integer (NIfTI, block headers)
        {
          static const std::uint32_t words[] = { 0, 0xffffffffu, 0x80000000u, 0x7fffffffu, 348, 540,
            352, 0x7fc00000u /* NaN */, 0x7f800000u /* inf */ };
          const std::uint32_t w = words[this->Below(sizeof(words) / sizeof(words[0]))];
          const std::size_t where = at & ~std::size_t(1);
          if (where + 4 <= s.size())
          {
            std::memcpy(&s[where], &w, 4);
          }
          break;
        }
        case 4: // insertion
          s.insert(at, std::string(1 + this->Below(16), static_cast<char>(this->Random())));
          break;
        case 5: // deletion
          s.erase(at, 1 + this->Below(16));
          break;
        case 6: // splice with another seed
        {
          const Seed& other = this->Seeds[this->Below(this->Seeds.size())];
          const std::size_t from = this->Below(other.Bytes.size());
          s = s.substr(0, at) + other.Bytes.substr(from);
          break;
        }
        default: // a run of random bytes
          for (std::size_t n = 0, len = 1 + this->Below(32); n < len && at + n < s.size(); ++n)
          {
            s[at + n] = static_cast<char>(this->Random());
          }
      }
    }
    return s;
  }

  void Finding(const std::string& why, const std::string& ext, const std::string& bytes)
  {
    ++this->Found;
    const std::string name = this->Findings + "/mutate-" + std::to_string(this->Found) + ext;
    std::ofstream(name, std::ios::binary) << bytes;
    std::printf("FINDING %s: %s\n", name.c_str(), why.c_str());
  }

  // Where `bytes` of a seed of `extension` are read from: the file, or for DICOM a series
  // folder with `bytes` as its middle slice.
  std::string Stage(const std::string& extension, const std::string& bytes)
  {
    if (extension != ".dcm")
    {
      const std::string path = this->Work + "/input" + extension;
      std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
      return path;
    }
    const std::string dir = this->Work + "/series";
    ::mkdir(dir.c_str(), 0700);
    const bool implicitVR = bytes.find("1.2.840.10008.1.2.1") == std::string::npos;
    std::ofstream(dir + "/s0.dcm", std::ios::binary | std::ios::trunc) << DicomSlice(0, implicitVR);
    std::ofstream(dir + "/s1.dcm", std::ios::binary | std::ios::trunc) << bytes;
    std::ofstream(dir + "/s2.dcm", std::ios::binary | std::ios::trunc) << DicomSlice(2, implicitVR);
    return dir;
  }

  void RunOne()
  {
    const Seed& seed = this->Seeds[this->Below(this->Seeds.size())];
    bool cutOnly = false;
    std::size_t cutBy = 0;
    const std::string bytes = this->Mutate(seed, cutOnly, cutBy);
    const std::string path = this->Stage(seed.Extension, bytes);
    vtkNew<vtkChainMailScanReader> reader;
    reader->SetFileName(path.c_str());
    reader->SetMaximumBytes(64.0 * 1024 * 1024);
    reader->Update();
    ++this->Executions;
    const std::string error = reader->GetLastError();
    vtkImageData* image = reader->GetOutput();
    vtkDataArray* scalars = image ? image->GetPointData()->GetScalars() : nullptr;
    if (!error.empty())
    {
      if (error.find('\n') != std::string::npos)
      {
        this->Finding("a message of several lines: " + error, seed.Extension, bytes);
      }
      if (scalars && scalars->GetNumberOfTuples() > 0)
      {
        this->Finding("an image beside the error: " + error, seed.Extension, bytes);
      }
      return;
    }
    ++this->Accepted;
    int dims[3];
    image->GetDimensions(dims);
    const double voxels = static_cast<double>(dims[0]) * dims[1] * dims[2];
    if (!scalars || dims[0] < 1 || dims[1] < 1 || dims[2] < 1 ||
      scalars->GetNumberOfComponents() != 1 ||
      static_cast<double>(scalars->GetNumberOfTuples()) != voxels)
    {
      this->Finding("accepted an image that is not whole", seed.Extension, bytes);
    }
    else if (cutOnly && seed.Whole &&
      !(seed.Extension == ".dcm" && reader->GetWarnings().size() == 1 &&
        reader->GetWarnings().front().find("s1.dcm") != std::string::npos))
    {
      this->Finding(
        "accepted a file cut by " + std::to_string(cutBy) + " bytes", seed.Extension, bytes);
    }
  }
};
}

int main(int argc, char* argv[])
{
  long long runs = 2000;
  double seconds = 0;
  unsigned long long seed = 1;
  std::string findings = ".";
  std::vector<std::string> corpora;
  for (int a = 1; a < argc; ++a)
  {
    const std::string arg = argv[a];
    if (arg == "--runs" && a + 1 < argc)
    {
      runs = std::atoll(argv[++a]);
    }
    else if (arg == "--seconds" && a + 1 < argc)
    {
      seconds = std::atof(argv[++a]);
      runs = -1;
    }
    else if (arg == "--seed" && a + 1 < argc)
    {
      seed = std::strtoull(argv[++a], nullptr, 10);
    }
    else if (arg == "--findings" && a + 1 < argc)
    {
      findings = argv[++a];
    }
    else
    {
      corpora.push_back(arg);
    }
  }
  vtkNew<QuietWindow> quiet;
  vtkOutputWindow::SetInstance(quiet);
  vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
  Driver d;
  d.Random.seed(seed);
  d.Seeds = BuiltInSeeds();
  for (const std::string& c : corpora)
  {
    AddCorpus(c, d.Seeds);
  }
  d.Findings = findings;
  char work[] = "/tmp/chainmail-mutate-XXXXXX";
  if (!::mkdtemp(work))
  {
    std::perror("mkdtemp");
    return 2;
  }
  d.Work = work;
  // The seeds themselves must be read whole, past findings refused.
  for (const Seed& s : d.Seeds)
  {
    if (s.Refuse)
    {
      const std::string path = d.Work + "/finding" + s.Extension;
      std::ofstream(path, std::ios::binary) << s.Bytes;
      vtkNew<vtkChainMailScanReader> reader;
      reader->SetFileName(path.c_str());
      reader->Update();
      std::remove(path.c_str());
      if (reader->GetLastError().empty())
      {
        d.Finding("a past finding is accepted again", s.Extension, s.Bytes);
      }
      continue;
    }
    if (!s.Whole)
    {
      continue;
    }
    const std::string path = d.Stage(s.Extension, s.Bytes);
    vtkNew<vtkChainMailScanReader> reader;
    reader->SetFileName(path.c_str());
    reader->Update();
    if (!reader->GetLastError().empty())
    {
      std::printf("seed %s refused: %s\n", s.Extension.c_str(), reader->GetLastError().c_str());
      return 2;
    }
  }
  const auto start = std::chrono::steady_clock::now();
  for (long long n = 0; runs < 0 || n < runs; ++n)
  {
    if (runs < 0 &&
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > seconds)
    {
      break;
    }
    d.RunOne();
  }
  const std::string input = d.Work + "/input";
  for (const char* ext : { ".nrrd", ".mha", ".nii", ".nii.gz" })
  {
    std::remove((input + ext).c_str());
  }
  for (const char* slice : { "/series/s0.dcm", "/series/s1.dcm", "/series/s2.dcm" })
  {
    std::remove((d.Work + slice).c_str());
  }
  ::rmdir((d.Work + "/series").c_str());
  ::rmdir(work);
  std::printf("executions=%lld accepted=%lld findings=%lld\n", d.Executions, d.Accepted, d.Found);
  return d.Found ? 1 : 0;
}
