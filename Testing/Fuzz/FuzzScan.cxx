// libFuzzer: scan files through ChainMail::ImageIO's reader (the header checks, then ITK).
// The first byte picks the format (.nrrd, .nhdr, .mha, .mhd, .nii); the rest is the file.
// Reads are capped at 4 MiB: a header claiming more must be refused, not allocated.
#include "vtkChainMailScanReader.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkOutputWindow.h"
#include "vtkPointData.h"

#include <cstdio>
#include <cstdlib>
#include <string>

#include <unistd.h>

extern "C" int LLVMFuzzerTestOneInput(const unsigned char* data, std::size_t size)
{
  static const bool quiet = []
  {
    vtkOutputWindow::GetInstance()->SetDisplayModeToNever();
    return true;
  }();
  (void)quiet;
  if (size == 0)
  {
    return 0;
  }
  static const char* const extensions[] = { ".nrrd", ".nhdr", ".mha", ".mhd", ".nii" };
  const std::string path =
    "/tmp/chainmail-fuzz-" + std::to_string(::getpid()) + extensions[data[0] % 5];
  if (FILE* f = std::fopen(path.c_str(), "wb"))
  {
    std::fwrite(data + 1, 1, size - 1, f);
    std::fclose(f);
  }
  vtkNew<vtkChainMailScanReader> reader;
  reader->SetFileName(path.c_str());
  reader->SetMaximumBytes(4 << 20);
  reader->Update();
  vtkImageData* image = reader->GetOutput();
  if (reader->GetLastError().empty())
  {
    // Accepted: one scalar component, as many voxels as the dimensions say.
    vtkDataArray* s = image->GetPointData()->GetScalars();
    if (!s || s->GetNumberOfComponents() != 1 ||
      s->GetNumberOfTuples() != image->GetNumberOfPoints())
    {
      std::abort();
    }
  }
  else if (reader->GetLastError().find('\n') != std::string::npos)
  {
    std::abort();
  }
  std::remove(path.c_str());
  return 0;
}
