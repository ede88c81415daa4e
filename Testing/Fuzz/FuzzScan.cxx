// libFuzzer: scan files through ChainMail::ImageIO's own checks, the ones that run before ITK
// opens a file (header fields, data files, NIfTI header) and after it (geometry, MetaImage,
// NRRD and NIfTI voxel data, compression ratio). The first byte picks the format (.nrrd, .nhdr,
// .mha, .mhd, .nii; 250 and up: a DICOM slice for the element walk); the rest is the file.
// (Debian's ITK headers do not compile with Clang, so ITK's own parsers are not under the fuzzer;
// the CLI tests and Testing/Data/Hostile cover them.)
#include "vtkChainMailScanChecks.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include <unistd.h>

extern "C" int LLVMFuzzerTestOneInput(const unsigned char* data, std::size_t size)
{
  if (size < 1)
  {
    return 0;
  }
  static const char* const extensions[] = { ".nrrd", ".nhdr", ".mha", ".mhd", ".nii", ".dcm" };
  static const char* const formats[] = { "NRRD", "NRRD", "MetaImage", "MetaImage", "NIfTI",
    "DICOM" };
  // A first byte of 250 or more: a DICOM slice (the older seeds keep their formats).
  const int pick = data[0] >= 250 ? 5 : data[0] % 5;
  const std::string path = "/tmp/chainmail-fuzz-" + std::to_string(::getpid()) + extensions[pick];
  if (FILE* f = std::fopen(path.c_str(), "wb"))
  {
    std::fwrite(data + 1, 1, size - 1, f);
    std::fclose(f);
  }
  std::string error;
  if (pick == 5)
  {
    // The walk that runs before GDCM sees a file: a failure is one line, never a crash.
    if (!vtkChainMailScanChecks::CheckDicomFile(path, error) &&
      (error.empty() || error.find('\n') != std::string::npos))
    {
      std::abort();
    }
    std::remove(path.c_str());
    return 0;
  }
  const bool ok = vtkChainMailScanChecks::CheckHeader(path, formats[pick], error);
  if (!ok && (error.empty() || error.find('\n') != std::string::npos))
  {
    std::abort();
  }
  // The voxel-data check with a size from the input itself (up to 4 MiB).
  if (ok && formats[pick] == std::string("MetaImage") && size > 8)
  {
    std::uint32_t bytes;
    std::memcpy(&bytes, data + size - 4, 4);
    error.clear();
    if (!vtkChainMailScanChecks::CheckMetaImageData(path, bytes % (4u << 20), error) &&
      error.empty())
    {
      std::abort();
    }
  }
  // NRRD data (gzip decoded whole, ascii values in range) and NIfTI data likewise.
  if (ok && size > 8 && (pick < 2 || pick == 4))
  {
    std::uint32_t bytes;
    std::memcpy(&bytes, data + size - 4, 4);
    const double count = bytes % (4u << 20);
    error.clear();
    const bool whole = pick < 2 ? vtkChainMailScanChecks::CheckNrrdData(path, count, error)
                                : vtkChainMailScanChecks::CheckNiftiData(path, count, error);
    if (!whole && (error.empty() || error.find('\n') != std::string::npos))
    {
      std::abort();
    }
  }
  // Geometry from the input's bytes: any doubles, NaN and infinities included.
  if (size >= 1 + 15 * sizeof(double))
  {
    double g[15];
    std::memcpy(g, data + 1, sizeof(g));
    error.clear();
    if (vtkChainMailScanChecks::CheckGeometry(g, g + 3, g + 6, error))
    {
      for (double v : g)
      {
        if (!std::isfinite(v))
        {
          std::abort(); // accepted geometry is finite
        }
      }
    }
  }
  std::remove(path.c_str());
  return 0;
}
