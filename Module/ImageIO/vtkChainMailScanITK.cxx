#include "vtkChainMailScanITK.h"

#include "vtkChainMailOutputFile.h"
#include "vtkChainMailScanChecks.h"

#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkMatrix3x3.h"
#include "vtkPointData.h"
#include "vtkSmartPointer.h"
#include "vtkTypeTraits.h"

// itkImageFileReader.h pulls in the IO factory registration that ITK_USE_FILE generates.
#include "gdcmReader.h"
#include "gdcmScanner.h"
#include "gdcmTrace.h"
#include "itkGDCMImageIO.h"
#include "itkGDCMSeriesFileNames.h"
#include "itkImageFileReader.h"
#include "itkImageFileWriter.h"
#include "itkImageIOFactory.h"
#include "itkImageSeriesReader.h"
#include "itkMetaDataObject.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <set>
#include <sstream>
#include <sys/stat.h>
#include <system_error>
#include <unistd.h>

namespace fs = std::filesystem;

namespace vtkChainMailScanITK
{
namespace
{
using itk::IOComponentEnum;

int VTKType(IOComponentEnum type)
{
  switch (type)
  {
    case IOComponentEnum::UCHAR:
      return VTK_UNSIGNED_CHAR;
    case IOComponentEnum::CHAR:
      return VTK_SIGNED_CHAR;
    case IOComponentEnum::USHORT:
      return VTK_UNSIGNED_SHORT;
    case IOComponentEnum::SHORT:
      return VTK_SHORT;
    case IOComponentEnum::UINT:
      return VTK_UNSIGNED_INT;
    case IOComponentEnum::INT:
      return VTK_INT;
    case IOComponentEnum::ULONG:
      return VTK_UNSIGNED_LONG;
    case IOComponentEnum::LONG:
      return VTK_LONG;
    case IOComponentEnum::ULONGLONG:
      return VTK_UNSIGNED_LONG_LONG;
    case IOComponentEnum::LONGLONG:
      return VTK_LONG_LONG;
    case IOComponentEnum::FLOAT:
      return VTK_FLOAT;
    case IOComponentEnum::DOUBLE:
      return VTK_DOUBLE;
    default:
      return -1;
  }
}

IOComponentEnum ITKType(int type)
{
  switch (type)
  {
    case VTK_UNSIGNED_CHAR:
      return IOComponentEnum::UCHAR;
    case VTK_CHAR:
    case VTK_SIGNED_CHAR:
      return IOComponentEnum::CHAR;
    case VTK_UNSIGNED_SHORT:
      return IOComponentEnum::USHORT;
    case VTK_SHORT:
      return IOComponentEnum::SHORT;
    case VTK_UNSIGNED_INT:
      return IOComponentEnum::UINT;
    case VTK_INT:
      return IOComponentEnum::INT;
    case VTK_UNSIGNED_LONG:
      return IOComponentEnum::ULONG;
    case VTK_LONG:
      return IOComponentEnum::LONG;
    case VTK_UNSIGNED_LONG_LONG:
      return IOComponentEnum::ULONGLONG;
    case VTK_LONG_LONG:
    case VTK_ID_TYPE:
      return IOComponentEnum::LONGLONG;
    case VTK_FLOAT:
      return IOComponentEnum::FLOAT;
    case VTK_DOUBLE:
      return IOComponentEnum::DOUBLE;
    default:
      return IOComponentEnum::UNKNOWNCOMPONENTTYPE;
  }
}

// MetaIO prints its complaints to std::cerr, niftilib and GDCM with fprintf(stderr); while
// a scan is read or written both go nowhere, so that callers see one message: ours.
class QuietStderr
{
public:
  QuietStderr()
    : Saved(std::cerr.rdbuf(this->Text.rdbuf()))
  {
    std::fflush(stderr);
    this->SavedFd = ::dup(2);
    const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (this->SavedFd >= 0 && null >= 0)
    {
      ::dup2(null, 2);
    }
    if (null >= 0)
    {
      ::close(null);
    }
  }
  ~QuietStderr()
  {
    std::cerr.rdbuf(this->Saved);
    std::fflush(stderr);
    if (this->SavedFd >= 0)
    {
      ::dup2(this->SavedFd, 2);
      ::close(this->SavedFd);
    }
  }
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;

private:
  std::ostringstream Text;
  std::streambuf* Saved;
  int SavedFd = -1;
};

// ITK's exception text without the file/line preamble: the description is what users need.
std::string Describe(const itk::ExceptionObject& e)
{
  std::string what = e.GetDescription();
  while (!what.empty() && std::isspace(static_cast<unsigned char>(what.back())))
  {
    what.pop_back();
  }
  std::replace(what.begin(), what.end(), '\n', ' ');
  // "ITK ERROR: NrrdImageIO(0x55d0...): Read: ..." -> "Read: ...": the object's address
  // means nothing to a user.
  const std::string prefix = "ITK ERROR: ";
  if (what.compare(0, prefix.size(), prefix) == 0)
  {
    const std::size_t end = what.find("): ");
    what = end == std::string::npos ? what.substr(prefix.size()) : what.substr(end + 3);
  }
  // NRRD chains its complaints ("[nrrd] nrrdLoad: trouble ... [nrrd] _nrrdReadNrrdParse_type:
  // couldn't parse type"): the last one says what is wrong.
  const std::size_t biff = what.rfind("[nrrd] ");
  if (biff != std::string::npos)
  {
    std::string last = what.substr(biff + 7);
    const std::size_t colon = last.find(": ");
    if (colon != std::string::npos && last.find(' ') > colon)
    {
      last = last.substr(colon + 2);
    }
    what = last;
  }
  // NrrdIO's own words for the commonest header faults, said as a user reads them.
  struct Plain
  {
    const char* Nrrd;
    const char* Said;
  };
  static const Plain plain[] = {
    { "don't yet have a valid dimension", "a per-axis field comes before a valid \"dimension\"" },
    { "don't yet have a valid space dimension",
      "a space field comes before a \"space\" or \"space dimension\" field" },
    { "didn't see \": \" or \":=\" in line", "a header line is not \"key: value\"" },
    { "hit end of header, but no \"data file\" given",
      "its header runs to the end of the file: no blank line before the data, no data file" },
    { "couldn't parse element", "its ascii data has a value that is not a number: element" },
    { "couldn't parse encoding", "unknown encoding" },
    { "Sorry, bzip2 encoding not available in NrrdIO",
      "bzip2 encoding is not supported (ITK's NrrdIO is built without it); use gzip" },
    { "parsed ", "a per-axis field has " },
  };
  for (const Plain& p : plain)
  {
    const std::size_t at = what.find(p.Nrrd);
    if (at != std::string::npos)
    {
      what = p.Said + what.substr(at + std::strlen(p.Nrrd));
      break;
    }
  }
  // MetaIO's "File cannot be read: PATH for reading. Reason: Success": its header parser gave
  // up (the path is in the caller's message already).
  if (what.find("File cannot be read") != std::string::npos)
  {
    what = "MetaIO cannot parse its header";
  }
  return what.empty() ? std::string("ITK could not read it") : what;
}

std::string Dims(const std::vector<std::size_t>& dims)
{
  std::string text;
  for (std::size_t d = 0; d < dims.size(); ++d)
  {
    text += (d ? "x" : "") + std::to_string(dims[d]);
  }
  return text;
}

// Geometry of an image of up to 3 dimensions, padded to 3 (a 2D image is one slice).
struct Geometry
{
  int Dimensions[3] = { 1, 1, 1 };
  double Spacing[3] = { 1, 1, 1 };
  double Origin[3] = { 0, 0, 0 };
  double Direction[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
};

void Apply(const Geometry& g, vtkDataArray* scalars, vtkImageData* image)
{
  image->Initialize();
  image->SetDimensions(g.Dimensions);
  image->SetSpacing(g.Spacing);
  image->SetOrigin(g.Origin);
  image->SetDirectionMatrix(g.Direction);
  scalars->SetName("Scalars");
  image->GetPointData()->SetScalars(scalars);
}

// Bytes needed for n voxels of `componentBytes`, refused above `maxBytes`.
bool CheckSize(const std::string& what, const std::vector<std::size_t>& dims,
  std::size_t componentBytes, double maxBytes, std::string& error)
{
  double voxels = 1.0;
  for (std::size_t d : dims)
  {
    voxels *= static_cast<double>(d);
  }
  const double bytes = voxels * static_cast<double>(componentBytes);
  if (bytes > maxBytes)
  {
    error = "is " + what + " of " + Dims(dims) + " voxels that needs " + FormatBytes(bytes) +
      ", more than the " + FormatBytes(maxBytes) + " allowed (physical memory by default)";
    return false;
  }
  for (std::size_t d : dims)
  {
    if (d > static_cast<std::size_t>(VTK_INT_MAX))
    {
      error = "is " + what + " of " + Dims(dims) + " voxels, more than VTK holds along an axis";
      return false;
    }
  }
  if (voxels > static_cast<double>(VTK_ID_MAX) || (!dims.empty() && voxels < 1))
  {
    error = "is " + what + " of " + Dims(dims) + " voxels, too many for VTK";
    return false;
  }
  return true;
}

// Whether the file holds all voxel data its header promises, decodable. ITK's MetaImage and
// NIfTI readers print a warning and return a partly filled image for a truncated file, and
// NrrdIO and niftilib take a corrupt gzip stream's output as voxels; the checks themselves
// are in vtkChainMailScanChecks (no ITK there, so the fuzzers drive them).
bool DataComplete(const std::string& path, const std::string& format, double voxels,
  double componentBytes, std::string& error)
{
  if (format == "MetaImage")
  {
    return vtkChainMailScanChecks::CheckMetaImageData(path, voxels * componentBytes, error);
  }
  if (format == "NRRD")
  {
    return vtkChainMailScanChecks::CheckNrrdData(path, voxels * componentBytes, error);
  }
  if (format == "NIfTI")
  {
    return vtkChainMailScanChecks::CheckNiftiData(path, voxels, error);
  }
  return true;
}

// Whether a DICOM file holds all `sliceBytes` of its pixel data. GDCM reads what there is of
// a cut file (with a warning on std::cerr) and ITK keeps the partial slice, so look for the
// Pixel Data element's header in the file and count the bytes after it.
bool WholePixelData(const std::string& file, double sliceBytes)
{
  gdcm::Reader reader;
  reader.SetFileName(file.c_str());
  const gdcm::Tag tag(0x7fe0, 0x0010);
  if (!reader.ReadUpToTag(tag) || !reader.GetFile().GetDataSet().FindDataElement(tag))
  {
    return false;
  }
  const gdcm::DataElement& element = reader.GetFile().GetDataSet().GetDataElement(tag);
  if (!element.GetByteValue())
  {
    return true; // encapsulated (compressed) pixel data: GDCM checks its fragments
  }
  const std::uint32_t length = element.GetVL();
  std::ifstream in(file, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string key("\xE0\x7F\x10\x00", 4);
  for (std::size_t at = bytes.find(key); at != std::string::npos; at = bytes.find(key, at + 1))
  {
    // Explicit VR: tag, "OW"/"OB", 2 reserved bytes, 4-byte length; implicit: tag, length.
    for (std::size_t header : { std::size_t(12), std::size_t(8) })
    {
      if (at + header > bytes.size())
      {
        continue;
      }
      std::uint32_t vl;
      std::memcpy(&vl, bytes.data() + at + header - 4, 4);
      if (vl == length)
      {
        const double available = static_cast<double>(bytes.size() - (at + header));
        return available >= std::min<double>(length, sliceBytes);
      }
    }
  }
  return false;
}

template <typename T>
bool ReadSeriesAs(
  const std::vector<std::string>& files, double maxBytes, vtkImageData* image, std::string& error)
{
  using ImageType = itk::Image<T, 3>;
  auto reader = itk::ImageSeriesReader<ImageType>::New();
  auto io = itk::GDCMImageIO::New();
  reader->SetImageIO(io);
  reader->SetFileNames(files);
  reader->UpdateOutputInformation();
  const auto size = reader->GetOutput()->GetLargestPossibleRegion().GetSize();
  if (!CheckSize("a DICOM series", { size[0], size[1], size[2] }, sizeof(T), maxBytes, error))
  {
    return false;
  }
  ImageType* itkImage = reader->GetOutput();
  Geometry g;
  for (int a = 0; a < 3; ++a)
  {
    g.Dimensions[a] = static_cast<int>(size[a]);
    g.Spacing[a] = itkImage->GetSpacing()[a];
    g.Origin[a] = itkImage->GetOrigin()[a];
    for (int b = 0; b < 3; ++b)
    {
      g.Direction[3 * a + b] = itkImage->GetDirection()[a][b];
    }
  }
  // Before reading: ITK takes a zero slice spacing or a singular orientation silently.
  if (!vtkChainMailScanChecks::CheckGeometry(g.Spacing, g.Origin, g.Direction, error))
  {
    return false;
  }
  reader->Update();
  itkImage = reader->GetOutput();
  // Adopt ITK's buffer (allocated with new[]) instead of copying it.
  const vtkIdType n = static_cast<vtkIdType>(size[0] * size[1] * size[2]);
  itkImage->GetPixelContainer()->SetContainerManageMemory(false);
  vtkSmartPointer<vtkDataArray> scalars = vtkSmartPointer<vtkDataArray>::Take(
    vtkDataArray::CreateDataArray(vtkTypeTraits<T>::VTKTypeID()));
  scalars->SetVoidArray(
    itkImage->GetBufferPointer(), n, 0, vtkAbstractArray::VTK_DATA_ARRAY_DELETE);
  Apply(g, scalars, image);
  return true;
}

template <typename T>
void WriteSeriesAs(vtkImageData* image, const fs::path& staging, const std::string& prefix,
  const std::string& modality, const std::string& description)
{
  using SliceType = itk::Image<T, 2>;
  int dims[3];
  image->GetDimensions(dims);
  double spacing[3], origin[3];
  image->GetSpacing(spacing);
  image->GetOrigin(origin);
  const double* d = image->GetDirectionMatrix()->GetData();
  const std::string stamp = std::to_string(
    std::chrono::system_clock::now().time_since_epoch().count() / 1000 % 100000000000LL);
  // The 2.25 root is for UUID-derived UIDs; a pid and a clock make these unique enough for
  // files written here.
  const std::string root = "2.25." + std::to_string(::getpid()) + stamp;
  const std::string study = root + ".1", series = root + ".2";
  const T* voxels = static_cast<const T*>(image->GetScalarPointer());
  const std::size_t sliceSize = static_cast<std::size_t>(dims[0]) * dims[1];
  auto io = itk::GDCMImageIO::New();
  io->KeepOriginalUIDOn();
  for (int z = 0; z < dims[2]; ++z)
  {
    auto slice = SliceType::New();
    typename SliceType::RegionType region;
    region.SetSize(0, dims[0]);
    region.SetSize(1, dims[1]);
    slice->SetRegions(region);
    typename SliceType::SpacingType s;
    s[0] = spacing[0];
    s[1] = spacing[1];
    slice->SetSpacing(s);
    slice->Allocate();
    std::copy(voxels + z * sliceSize, voxels + (z + 1) * sliceSize, slice->GetBufferPointer());

    itk::MetaDataDictionary& dict = slice->GetMetaDataDictionary();
    auto put = [&dict](const char* tag, const std::string& value)
    { itk::EncapsulateMetaData<std::string>(dict, tag, value); };
    std::ostringstream text;
    text.precision(17);
    // Image Position (Patient) of voxel (0, 0, z); GDCM writes it only for CT, MR and RT.
    double p[3];
    for (int r = 0; r < 3; ++r)
    {
      p[r] = origin[r] + d[3 * r + 2] * z * spacing[2];
    }
    text << p[0] << "\\" << p[1] << "\\" << p[2];
    put("0020|0032", text.str());
    text.str("");
    text << d[0] << "\\" << d[3] << "\\" << d[6] << "\\" << d[1] << "\\" << d[4] << "\\" << d[7];
    put("0020|0037", text.str());
    text.str("");
    text << spacing[2];
    put("0018|0050", text.str());
    put("0018|0088", text.str());
    put("0008|0060", modality);
    put("0028|0004", "MONOCHROME2");
    put("0008|0008", "DERIVED\\SECONDARY");
    put("0008|103e", description);
    put("0010|0010", "ChainMail^Phantom");
    put("0020|000d", study);
    put("0020|000e", series);
    put("0020|0052", root + ".3");
    put("0008|0018", root + ".4." + std::to_string(z + 1));
    put("0020|0013", std::to_string(z + 1));
    put("0028|1052", "0");
    put("0028|1053", "1");

    char name[32];
    std::snprintf(name, sizeof(name), "%04d.dcm", z + 1);
    auto writer = itk::ImageFileWriter<SliceType>::New();
    writer->SetImageIO(io);
    writer->SetInput(slice);
    writer->SetFileName((staging / (prefix + name)).string());
    writer->Update();
  }
}
}

//------------------------------------------------------------------------------
std::string FormatOfPath(const std::string& path)
{
  std::string lower = path;
  std::transform(lower.begin(), lower.end(), lower.begin(),
    [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  auto ends = [&lower](const char* suffix)
  {
    const std::size_t n = std::char_traits<char>::length(suffix);
    return lower.size() > n && lower.compare(lower.size() - n, n, suffix) == 0;
  };
  if (ends(".nrrd") || ends(".nhdr"))
  {
    return "NRRD";
  }
  if (ends(".mha") || ends(".mhd"))
  {
    return "MetaImage";
  }
  if (ends(".nii") || ends(".nii.gz"))
  {
    return "NIfTI";
  }
  return std::string();
}

double PhysicalMemoryBytes()
{
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long pageSize = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && pageSize > 0 ? static_cast<double>(pages) * pageSize : 1e18;
}

std::string FormatBytes(double bytes)
{
  return vtkChainMailScanChecks::FormatBytes(bytes);
}

//------------------------------------------------------------------------------
bool ReadFile(const std::string& path, double maxBytes, vtkImageData* image, std::string& error)
{
  QuietStderr quiet;
  const std::string format = FormatOfPath(path);
  if (format.empty())
  {
    error = "unsupported file type; expected .nrrd, .nhdr, .mha, .mhd, .nii, .nii.gz or a "
            "DICOM directory";
    return false;
  }
  // Fields ITK would take silently (a zero pixdim read as 1), and data files that would block.
  if (!vtkChainMailScanChecks::CheckHeader(path, format, error))
  {
    return false;
  }
  try
  {
    itk::ImageIOBase::Pointer io =
      itk::ImageIOFactory::CreateImageIO(path.c_str(), itk::IOFileModeEnum::ReadMode);
    if (!io)
    {
      error = "not a readable " + format + " file (corrupt or truncated header)";
      return false;
    }
    io->SetFileName(path);
    io->ReadImageInformation();
    const unsigned int nd = io->GetNumberOfDimensions();
    std::vector<std::size_t> dims(nd);
    for (unsigned int a = 0; a < nd; ++a)
    {
      dims[a] = io->GetDimensions(a);
    }
    if (nd < 2)
    {
      error = "is a " + std::to_string(nd) + "D image; a 2D or 3D image is needed";
      return false;
    }
    for (unsigned int a = 3; a < nd; ++a)
    {
      if (dims[a] > 1)
      {
        error =
          "is a " + std::to_string(nd) + "D image (" + Dims(dims) + "); a 3D volume is needed";
        return false;
      }
    }
    if (io->GetNumberOfComponents() != 1)
    {
      error = "has " + std::to_string(io->GetNumberOfComponents()) + " components per voxel (" +
        itk::ImageIOBase::GetPixelTypeAsString(io->GetPixelType()) + "); a scalar image is needed";
      return false;
    }
    const int vtkType = VTKType(io->GetComponentType());
    if (vtkType < 0)
    {
      error = "has voxels of type " +
        itk::ImageIOBase::GetComponentTypeAsString(io->GetComponentType()) +
        ", which VTK cannot hold";
      return false;
    }
    if (!CheckSize("an image", dims, io->GetComponentSize(), maxBytes, error))
    {
      return false;
    }
    double voxelCount = 1;
    for (std::size_t n : dims)
    {
      voxelCount *= static_cast<double>(n);
    }
    Geometry g;
    const unsigned int used = std::min(nd, 3u);
    for (unsigned int a = 0; a < used; ++a)
    {
      g.Dimensions[a] = static_cast<int>(dims[a]);
      g.Spacing[a] = io->GetSpacing(a);
      g.Origin[a] = io->GetOrigin(a);
      const std::vector<double> axis = io->GetDirection(a);
      for (unsigned int r = 0; r < used; ++r)
      {
        g.Direction[3 * r + a] = axis[r];
      }
    }
    if (!vtkChainMailScanChecks::CheckGeometry(g.Spacing, g.Origin, g.Direction, error))
    {
      return false;
    }
    if (!DataComplete(path, format, voxelCount, io->GetComponentSize(), error))
    {
      return false;
    }
    vtkSmartPointer<vtkDataArray> scalars =
      vtkSmartPointer<vtkDataArray>::Take(vtkDataArray::CreateDataArray(vtkType));
    vtkIdType voxels = 1;
    for (std::size_t n : dims)
    {
      voxels *= static_cast<vtkIdType>(n);
    }
    scalars->SetNumberOfTuples(voxels);
    itk::ImageIORegion region(nd);
    for (unsigned int a = 0; a < nd; ++a)
    {
      region.SetIndex(a, 0);
      region.SetSize(a, dims[a]);
    }
    io->SetIORegion(region);
    io->Read(scalars->GetVoidPointer(0));
    Apply(g, scalars, image);
    return true;
  }
  catch (const itk::ExceptionObject& e)
  {
    error = "cannot be read as " + format + ": " + Describe(e);
  }
  catch (const std::bad_alloc&)
  {
    error = "does not fit in memory";
  }
  return false;
}

//------------------------------------------------------------------------------
namespace
{
// The folder GDCM lists: the series folder itself, or, when some of its entries cannot be
// read (a dangling link, a link loop, a FIFO), a scratch folder of links to the readable
// ones. GDCM gives up on the whole folder at such an entry, or drops slices silently.
class SeriesFolder
{
public:
  // A Part-10 file ("DICM" at 128) whose file meta group, by its own group length, runs past
  // the end of the file.
  static bool CutFileMetaHeader(const std::string& path, off_t size)
  {
    if (size < 132)
    {
      return false; // no preamble: not a Part-10 file (GDCM reads or refuses it)
    }
    unsigned char head[144] = { 0 };
    std::ifstream in(path, std::ios::binary);
    in.read(reinterpret_cast<char*>(head), sizeof(head));
    if (std::memcmp(head + 128, "DICM", 4) != 0)
    {
      return false;
    }
    if (size < 144)
    {
      return true;
    }
    // (0002,0000) UL, explicit VR little endian, as Part 10 requires; else nothing to check.
    if (head[132] != 2 || head[133] != 0 || head[134] != 0 || head[135] != 0 || head[136] != 'U' ||
      head[137] != 'L')
    {
      return false;
    }
    const std::uint32_t length = static_cast<std::uint32_t>(head[140]) |
      (static_cast<std::uint32_t>(head[141]) << 8) | (static_cast<std::uint32_t>(head[142]) << 16) |
      (static_cast<std::uint32_t>(head[143]) << 24);
    return 144.0 + length > static_cast<double>(size);
  }

  // A name a slice would have: no extension, or .dcm / .ima / .dicom (not readme.txt).
  static bool LooksLikeSlice(const std::string& name)
  {
    const std::size_t dot = name.find_last_of('.');
    if (dot == std::string::npos || dot == 0)
    {
      return true;
    }
    std::string ext = name.substr(dot + 1);
    std::transform(ext.begin(), ext.end(), ext.begin(),
      [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext == "dcm" || ext == "ima" || ext == "dicom" ||
      ext.find_first_not_of("0123456789") == std::string::npos;
  }

  SeriesFolder(const std::string& directory, std::vector<std::string>* warnings)
    : Path(directory)
  {
    std::error_code ec;
    std::vector<std::string> good;
    bool skipped = false;
    for (const fs::directory_entry& entry : fs::directory_iterator(directory, ec))
    {
      const std::string name = entry.path().filename().string();
      struct stat st;
      const char* why = nullptr;
      std::string shortText;
      if (::stat(entry.path().c_str(), &st) != 0)
      {
        why = errno == ELOOP ? "a loop of symbolic links"
          : errno == ENOENT  ? "a dangling symbolic link"
                             : std::strerror(errno);
      }
      else if (S_ISDIR(st.st_mode))
      {
        continue; // not part of this series
      }
      else if (!S_ISREG(st.st_mode))
      {
        why = "not a regular file";
      }
      else if (::access(entry.path().c_str(), R_OK) != 0)
      {
        why = "not readable";
      }
      else if (st.st_size < 132 && LooksLikeSlice(name))
      {
        // GDCM drops it without a word: a slice cut this short would vanish from the series.
        shortText = std::to_string(st.st_size) +
          " bytes, too short for a DICOM file (128-byte preamble and \"DICM\"); a cut slice?";
        why = shortText.c_str();
      }
      else if (CutFileMetaHeader(entry.path().string(), st.st_size))
      {
        // GDCM asserts on such a file; skipped, it would be a slice lost without a word
        // when it is the first or last one.
        this->Error =
          "has a truncated or corrupt DICOM file: " + name + " has its file meta header cut short";
        return;
      }
      else if (!vtkChainMailScanChecks::CheckDicomFile(entry.path().string(), shortText))
      {
        // GDCM aborts on a data set cut short and reads pixel data the header disagrees
        // with: the whole folder is refused, naming the file.
        this->Error = "has a truncated or corrupt DICOM file: " + name + " " + shortText;
        return;
      }
      if (why)
      {
        skipped = true;
        if (warnings)
        {
          warnings->push_back("skipped " + name + " in the DICOM folder: " + why);
        }
        continue;
      }
      good.push_back(name);
    }
    if (ec)
    {
      this->Error = "cannot list the directory (" + ec.message() + ")";
      return;
    }
    this->Files = good.size();
    this->Names = good;
    if (!skipped)
    {
      return;
    }
    this->Scratch = vtkChainMailOutputFile::MakeScratchFolder(this->Error);
    if (this->Scratch.empty())
    {
      return;
    }
    const fs::path absolute = fs::absolute(directory, ec);
    for (const std::string& name : good)
    {
      fs::create_symlink(absolute / name, fs::path(this->Scratch) / name, ec);
    }
    this->Path = this->Scratch;
  }
  ~SeriesFolder() { vtkChainMailOutputFile::RemoveScratchFolder(this->Scratch); }
  SeriesFolder(const SeriesFolder&) = delete;
  SeriesFolder& operator=(const SeriesFolder&) = delete;

  std::string Path;  // what GDCM lists
  std::string Error; // set when the folder cannot be listed
  std::size_t Files = 0;
  std::vector<std::string> Names; // the entries handed to GDCM

private:
  std::string Scratch;
};

// Slice positions along the series' normal: refuse duplicates, gaps and uneven spacing,
// which ITK would stack at a uniform spacing without a word.
bool CheckSlicePositions(const std::vector<std::string>& files, std::string& error)
{
  if (files.size() < 2)
  {
    return true;
  }
  const gdcm::Tag ipp(0x0020, 0x0032), iop(0x0020, 0x0037), spacing(0x0028, 0x0030);
  gdcm::Scanner scanner;
  scanner.AddTag(ipp);
  scanner.AddTag(iop);
  scanner.AddTag(spacing);
  if (!scanner.Scan(files))
  {
    return true; // WholePixelData and ITK judge unreadable files
  }
  auto numbers = [](const char* text, int n, double* out)
  {
    if (!text)
    {
      return false;
    }
    std::string t = text;
    std::replace(t.begin(), t.end(), '\\', ' ');
    std::istringstream in(t);
    for (int k = 0; k < n; ++k)
    {
      if (!(in >> out[k]) || !std::isfinite(out[k]))
      {
        return false;
      }
    }
    return true;
  };
  // ITK takes the first slice's orientation and pixel spacing for all of them.
  const std::string first = fs::path(files.front()).filename().string();
  auto shown = [](const char* text)
  {
    std::string t = text ? text : "(none)";
    t = t.substr(0, 80);
    for (char& c : t)
    {
      c = static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f ? '?' : c;
    }
    while (!t.empty() && t.back() == ' ')
    {
      t.pop_back();
    }
    return "\"" + t + "\"";
  };
  for (const auto& field : { std::make_pair(iop, 6), std::make_pair(spacing, 2) })
  {
    const char* reference = scanner.GetValue(files.front().c_str(), field.first);
    double a[6] = { 0 }, b[6] = { 0 };
    const bool hasReference = numbers(reference, field.second, a);
    for (const std::string& f : files)
    {
      const char* value = scanner.GetValue(f.c_str(), field.first);
      const bool has = numbers(value, field.second, b);
      bool same = has == hasReference;
      for (int k = 0; same && has && k < field.second; ++k)
      {
        same = std::fabs(a[k] - b[k]) <= 1e-4 * std::max(1.0, std::fabs(a[k]));
      }
      if (!same)
      {
        const bool orient = field.second == 6;
        error = std::string("has DICOM slices of different ") +
          (orient ? "orientations (ImageOrientationPatient (0020,0037))"
                  : "pixel spacings (PixelSpacing (0028,0030))") +
          ": " + first + " has " + shown(reference) + ", " + fs::path(f).filename().string() +
          " has " + shown(value);
        return false;
      }
    }
  }
  double orientation[6];
  if (!numbers(scanner.GetValue(files.front().c_str(), iop), 6, orientation))
  {
    return true; // no orientation: ITK orders by instance number
  }
  const double normal[3] = { orientation[1] * orientation[5] - orientation[2] * orientation[4],
    orientation[2] * orientation[3] - orientation[0] * orientation[5],
    orientation[0] * orientation[4] - orientation[1] * orientation[3] };
  std::vector<std::pair<double, std::string>> at;
  std::size_t withPosition = 0;
  for (const std::string& f : files)
  {
    double p[3];
    if (numbers(scanner.GetValue(f.c_str(), ipp), 3, p))
    {
      // ITK's series reader asserts (aborts) on positions whose differences overflow;
      // the bound is the one origins have (CheckGeometry).
      for (int k = 0; k < 3; ++k)
      {
        if (!std::isfinite(p[k]) || std::fabs(p[k]) > 1e12)
        {
          char text[64];
          std::snprintf(text, sizeof(text), "%g", p[k]);
          error = "has a DICOM slice at an absurd position (ImagePositionPatient (0020,0032)): " +
            fs::path(f).filename().string() + " has " + text + " along axis " + std::to_string(k) +
            "; expected at most 1e+12 (millimetres)";
          return false;
        }
      }
      ++withPosition;
      at.emplace_back(
        p[0] * normal[0] + p[1] * normal[1] + p[2] * normal[2], fs::path(f).filename().string());
    }
    else if (withPosition > 0 || &f != &files.front())
    {
      error = "has a DICOM slice without a valid position (0020,0032): " +
        fs::path(f).filename().string();
      return false;
    }
  }
  if (withPosition == 0)
  {
    return true;
  }
  if (withPosition != files.size())
  {
    error = "has a DICOM slice without a valid position (0020,0032): " +
      fs::path(files.front()).filename().string();
    return false;
  }
  std::sort(at.begin(), at.end());
  std::vector<double> steps;
  for (std::size_t n = 1; n < at.size(); ++n)
  {
    steps.push_back(at[n].first - at[n - 1].first);
  }
  std::vector<double> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double typical = sorted[sorted.size() / 2];
  char text[160];
  for (std::size_t n = 0; n < steps.size(); ++n)
  {
    if (steps[n] <= 1e-3 * std::max(typical, 1e-6))
    {
      error =
        "has two DICOM slices at the same position: " + at[n].second + " and " + at[n + 1].second;
      return false;
    }
  }
  for (std::size_t n = 0; n < steps.size(); ++n)
  {
    if (steps[n] > 1.5 * typical)
    {
      std::snprintf(
        text, sizeof(text), "a gap of %g where the slices are %g apart", steps[n], typical);
      error = "has a missing slice between " + at[n].second + " and " + at[n + 1].second + " (" +
        text + ")";
      return false;
    }
    if (std::fabs(steps[n] - typical) > 0.01 * typical)
    {
      std::snprintf(text, sizeof(text), "%g, where the others are %g", steps[n], typical);
      error = "has unevenly spaced DICOM slices: " + at[n].second + " and " + at[n + 1].second +
        " are " + text + " apart";
      return false;
    }
  }
  return true;
}
}

bool ListSeries(const std::string& directory, std::vector<Series>& series, std::string& error,
  std::vector<std::string>* warnings)
{
  QuietStderr quiet;
  series.clear();
  gdcm::Trace::WarningOff(); // GDCM's warnings go to std::cerr; ours are the messages
  const SeriesFolder folder(directory, warnings);
  if (!folder.Error.empty())
  {
    error = folder.Error;
    return false;
  }
  const std::size_t files = folder.Files;
  if (files == 0)
  {
    error = "is an empty directory; expected a DICOM series";
    return false;
  }
  try
  {
    auto names = itk::GDCMSeriesFileNames::New();
    names->SetGlobalWarningDisplay(false);
    names->SetUseSeriesDetails(true);
    names->SetDirectory(folder.Path);
    std::set<std::string> used;
    for (const std::string& uid : names->GetSeriesUIDs())
    {
      Series s;
      s.Identifier = uid;
      const std::vector<std::string>& list = names->GetFileNames(uid);
      s.Files = list.size();
      for (const std::string& f : list)
      {
        used.insert(fs::path(f).filename().string());
      }
      if (!list.empty())
      {
        auto io = itk::GDCMImageIO::New();
        io->SetFileName(list.front());
        io->ReadImageInformation();
        io->GetValueFromTag("0008|103e", s.Description);
        io->GetValueFromTag("0008|0060", s.Modality);
        auto trim = [](std::string& t)
        {
          while (!t.empty() && (t.back() == ' ' || t.back() == '\0'))
          {
            t.pop_back();
          }
        };
        trim(s.Description);
        trim(s.Modality);
      }
      series.push_back(s);
    }
    // GDCM drops files it cannot read as images without a word.
    for (const std::string& name : folder.Names)
    {
      if (warnings && !series.empty() && used.count(name) == 0)
      {
        warnings->push_back(
          "ignored " + name + " in the DICOM folder: not a DICOM image file GDCM can read");
      }
    }
  }
  catch (const itk::ExceptionObject& e)
  {
    error = "cannot read its DICOM files: " + Describe(e);
    return false;
  }
  if (series.empty())
  {
    error = "holds no DICOM series (" + std::to_string(files) + " file(s), none of them DICOM)";
    return false;
  }
  return true;
}

bool ReadSeries(const std::string& directory, const std::string& uid, int index, double maxBytes,
  vtkImageData* image, std::string& seriesIdentifier, std::string& error,
  std::vector<std::string>* warnings)
{
  std::vector<Series> series;
  if (!ListSeries(directory, series, error, warnings))
  {
    return false;
  }
  auto listing = [&series]()
  {
    std::string text;
    for (std::size_t s = 0; s < series.size(); ++s)
    {
      text += (s ? "; " : "") + std::to_string(s) + ": " + series[s].Identifier + " (" +
        std::to_string(series[s].Files) + " files" +
        (series[s].Description.empty() ? "" : ", " + series[s].Description) + ")";
    }
    return text;
  };
  std::size_t pick = series.size();
  if (!uid.empty())
  {
    std::vector<std::size_t> matches;
    for (std::size_t s = 0; s < series.size(); ++s)
    {
      const std::string& id = series[s].Identifier;
      if (id == uid || id.compare(0, uid.size(), uid) == 0)
      {
        matches.push_back(s);
      }
    }
    if (matches.size() != 1)
    {
      error = std::string(matches.empty() ? "has no DICOM series " : "has several series match ") +
        uid + "; its series are " + listing();
      return false;
    }
    pick = matches.front();
  }
  else if (index >= 0)
  {
    if (static_cast<std::size_t>(index) >= series.size())
    {
      error = "has " + std::to_string(series.size()) + " DICOM series, no series " +
        std::to_string(index) + "; its series are " + listing();
      return false;
    }
    pick = static_cast<std::size_t>(index);
  }
  else if (series.size() == 1)
  {
    pick = 0;
  }
  else
  {
    error = "holds " + std::to_string(series.size()) +
      " DICOM series; pick one by index or UID: " + listing();
    return false;
  }
  seriesIdentifier = series[pick].Identifier;
  QuietStderr quiet;
  const SeriesFolder folder(directory, nullptr); // ListSeries has warned
  try
  {
    auto names = itk::GDCMSeriesFileNames::New();
    names->SetGlobalWarningDisplay(false);
    names->SetUseSeriesDetails(true);
    names->SetDirectory(folder.Path);
    const std::vector<std::string> files = names->GetFileNames(seriesIdentifier);
    if (files.empty() || !CheckSlicePositions(files, error))
    {
      if (error.empty())
      {
        error = "series " + seriesIdentifier + " has no files left to read";
      }
      return false;
    }
    auto io = itk::GDCMImageIO::New();
    io->SetFileName(files.front());
    io->ReadImageInformation();
    const std::vector<std::size_t> seriesDims = { io->GetDimensions(0), io->GetDimensions(1),
      files.size() };
    if (!CheckSize("a DICOM series", seriesDims, io->GetComponentSize(), maxBytes, error))
    {
      return false;
    }
    // GDCM reads what it can of a cut file and ITK keeps the partial slice: check that every
    // file holds a whole slice of pixel data.
    std::string bitsText;
    io->GetValueFromTag("0028|0100", bitsText);
    const double sliceBytes = static_cast<double>(io->GetDimensions(0)) * io->GetDimensions(1) *
      std::max(1, std::atoi(bitsText.c_str()) / 8) * io->GetNumberOfComponents();
    for (const std::string& file : files)
    {
      if (!WholePixelData(file, sliceBytes))
      {
        error = "has a truncated or corrupt DICOM file: " + fs::path(file).filename().string();
        return false;
      }
    }
    if (io->GetNumberOfComponents() != 1)
    {
      error = "series " + seriesIdentifier + " has " + std::to_string(io->GetNumberOfComponents()) +
        " components per voxel; a scalar image is needed";
      return false;
    }
    switch (io->GetComponentType())
    {
      case IOComponentEnum::UCHAR:
        return ReadSeriesAs<unsigned char>(files, maxBytes, image, error);
      case IOComponentEnum::CHAR:
        return ReadSeriesAs<signed char>(files, maxBytes, image, error);
      case IOComponentEnum::USHORT:
        return ReadSeriesAs<unsigned short>(files, maxBytes, image, error);
      case IOComponentEnum::SHORT:
        return ReadSeriesAs<short>(files, maxBytes, image, error);
      case IOComponentEnum::UINT:
        return ReadSeriesAs<unsigned int>(files, maxBytes, image, error);
      case IOComponentEnum::INT:
        return ReadSeriesAs<int>(files, maxBytes, image, error);
      case IOComponentEnum::DOUBLE:
        return ReadSeriesAs<double>(files, maxBytes, image, error);
      default:
        return ReadSeriesAs<float>(files, maxBytes, image, error);
    }
  }
  catch (const itk::ExceptionObject& e)
  {
    error = "cannot read DICOM series " + seriesIdentifier + ": " + Describe(e);
  }
  catch (const std::bad_alloc&)
  {
    error = "series " + seriesIdentifier + " does not fit in memory";
  }
  return false;
}

//------------------------------------------------------------------------------
bool WriteFile(vtkImageData* image, const std::string& path, bool compress, std::string& error)
{
  QuietStderr quiet;
  const std::string format = FormatOfPath(path);
  vtkDataArray* scalars = image->GetPointData()->GetScalars();
  if (format.empty())
  {
    error = "unsupported file type; expected .nrrd, .nhdr, .mha, .mhd, .nii or .nii.gz";
    return false;
  }
  const IOComponentEnum type = ITKType(scalars->GetDataType());
  if (type == IOComponentEnum::UNKNOWNCOMPONENTTYPE)
  {
    error = std::string("cannot write voxels of type ") + scalars->GetDataTypeAsString();
    return false;
  }
  try
  {
    const fs::path target(path);
    itk::ImageIOBase::Pointer io =
      itk::ImageIOFactory::CreateImageIO(target.c_str(), itk::IOFileModeEnum::WriteMode);
    if (!io)
    {
      error = "no ITK writer for " + format;
      return false;
    }
    int dims[3];
    double spacing[3], origin[3];
    image->GetDimensions(dims);
    image->GetSpacing(spacing);
    image->GetOrigin(origin);
    const double* d = image->GetDirectionMatrix()->GetData();
    io->SetNumberOfDimensions(3);
    itk::ImageIORegion region(3);
    for (int a = 0; a < 3; ++a)
    {
      io->SetDimensions(a, dims[a]);
      io->SetSpacing(a, spacing[a]);
      io->SetOrigin(a, origin[a]);
      io->SetDirection(a, std::vector<double>{ d[a], d[3 + a], d[6 + a] });
      region.SetIndex(a, 0);
      region.SetSize(a, dims[a]);
    }
    io->SetPixelType(itk::IOPixelEnum::SCALAR);
    io->SetNumberOfComponents(1);
    io->SetComponentType(type);
    io->SetUseCompression(compress);
    io->SetFileName(target.string());
    io->SetIORegion(region);
    io->Write(scalars->GetVoidPointer(0));
  }
  catch (const itk::ExceptionObject& e)
  {
    error = Describe(e);
    return false;
  }
  // ITK's MetaImage and NIfTI writers do not report a short write (a full disk, ulimit -f):
  // what landed is checked as a reader would check it, so a cut file is never committed.
  std::string why;
  if (!DataComplete(path, format, static_cast<double>(scalars->GetNumberOfTuples()),
        scalars->GetDataTypeSize(), why))
  {
    error = "the written file is incomplete (disk full or file size limit?): " + why;
    return false;
  }
  return true;
}

bool WriteSeries(vtkImageData* image, const std::string& directory, const std::string& prefix,
  const std::string& modality, const std::string& description, std::string& error)
{
  vtkDataArray* scalars = image->GetPointData()->GetScalars();
  const int type = scalars->GetDataType();
  if (type != VTK_UNSIGNED_CHAR && type != VTK_SHORT && type != VTK_UNSIGNED_SHORT)
  {
    error = std::string("a DICOM series holds 8- or 16-bit integer voxels, not ") +
      scalars->GetDataTypeAsString();
    return false;
  }
  const fs::path staging(directory);
  try
  {
    switch (type)
    {
      case VTK_UNSIGNED_CHAR:
        WriteSeriesAs<unsigned char>(image, staging, prefix, modality, description);
        break;
      case VTK_SHORT:
        WriteSeriesAs<short>(image, staging, prefix, modality, description);
        break;
      default:
        WriteSeriesAs<unsigned short>(image, staging, prefix, modality, description);
    }
  }
  catch (const itk::ExceptionObject& e)
  {
    error = Describe(e);
    return false;
  }
  return true;
}
}
