// libFuzzer: .vts and .vti files through the chainmail tool's reader path (the appended-data
// check, then VTK's XML readers). The first byte picks the extension.
#include "chainmailGrid.h"
#include "chainmailParse.h"

#include "vtkStructuredGrid.h"

#include <cstdio>
#include <cstdlib>
#include <string>

#include <unistd.h>

extern "C" int LLVMFuzzerTestOneInput(const unsigned char* data, std::size_t size)
{
  static const bool captured = []
  {
    chainmail::CaptureVTKMessages();
    return true;
  }();
  (void)captured;
  if (size == 0)
  {
    return 0;
  }
  const std::string path =
    "/tmp/chainmail-fuzz-" + std::to_string(::getpid()) + (data[0] % 2 ? ".vts" : ".vti");
  if (FILE* f = std::fopen(path.c_str(), "wb"))
  {
    std::fwrite(data + 1, 1, size - 1, f);
    std::fclose(f);
  }
  try
  {
    vtkSmartPointer<vtkStructuredGrid> grid = chainmail::ReadGrid(path);
    if (grid->GetNumberOfPoints() < 2)
    {
      std::abort();
    }
  }
  catch (const chainmail::Failure&)
  {
  }
  chainmail::TakeVTKError();
  std::remove(path.c_str());
  return 0;
}
