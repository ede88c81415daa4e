#include "chainmailGrid.h"

#include "chainmailFiles.h"
#include "chainmailParse.h"

#ifndef CHAINMAIL_NO_IMAGEIO // the fuzz build has no ChainMail::ImageIO (Debian's ITK vs Clang)
#include "vtkChainMailImageToGrid.h"
#endif
#include "vtkErrorCode.h"
#include "vtkExecutive.h"
#include "vtkImageData.h"
#include "vtkLogger.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkOutputWindow.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkStructuredGrid.h"
#include "vtkXMLImageDataReader.h"
#include "vtkXMLStructuredGridReader.h"
#include "vtkXMLStructuredGridWriter.h"

#include <algorithm>
#include <vector>

namespace chainmail
{
namespace
{
// Keeps error texts instead of printing them; warnings are dropped (the tool reports
// failures itself and stays silent on success).
class vtkCapturingOutputWindow : public vtkOutputWindow
{
public:
  static vtkCapturingOutputWindow* New();
  vtkTypeMacro(vtkCapturingOutputWindow, vtkOutputWindow);

  void DisplayText(const char* text) override
  {
    if (text && this->GetCurrentMessageType() == MESSAGE_TYPE_ERROR)
    {
      this->Errors.emplace_back(text);
    }
  }

  std::vector<std::string> Errors;

protected:
  vtkCapturingOutputWindow() = default;
  ~vtkCapturingOutputWindow() override = default;

private:
  vtkCapturingOutputWindow(const vtkCapturingOutputWindow&) = delete;
  void operator=(const vtkCapturingOutputWindow&) = delete;
};
vtkStandardNewMacro(vtkCapturingOutputWindow);

vtkCapturingOutputWindow* Capture = nullptr; // owned by vtkOutputWindow's singleton slot

// VTK formats errors as "ERROR: In file, line N\nClass (0x...): message\n\n"; keep the
// message, on one line.
std::string Reason(const std::string& text)
{
  std::string msg = text;
  if (msg.compare(0, 7, "ERROR: ") == 0)
  {
    const std::size_t eol = msg.find('\n');
    msg = eol == std::string::npos ? std::string() : msg.substr(eol + 1);
  }
  const std::size_t colon = msg.find("): ");
  if (colon != std::string::npos && msg.find(" (0x") < colon)
  {
    msg = msg.substr(colon + 3);
  }
  // Multi-line reports (e.g. a printed vtkInformation) keep only their first line.
  msg = msg.substr(0, msg.find('\n'));
  while (!msg.empty() && (msg.back() == ' ' || msg.back() == '.'))
  {
    msg.pop_back();
  }
  return msg;
}

bool Failed(vtkAlgorithm* algorithm)
{
  const int ok = algorithm->GetExecutive()->Update();
  return !ok || (Capture && !Capture->Errors.empty());
}

// One element per voxel, through the module's filter, so that the CLI, the viewer and
// pipelines order the grid's axes alike (along world +x, +y, +z); the image's arrays carry
// over.
vtkSmartPointer<vtkStructuredGrid> ImageToGrid(vtkImageData* image, const std::string& path)
{
#ifdef CHAINMAIL_NO_IMAGEIO
  (void)image;
  throw Failure("cannot use input file " + Quote(path) + ": .vti input needs ChainMail::ImageIO");
#else
  vtkNew<vtkChainMailImageToGrid> convert;
  convert->SetInputData(image);
  convert->GenerateElementArraysOff();
  convert->PassPointDataOn();
  convert->SetMaximumBytes(VTK_DOUBLE_MAX); // the image is in memory already
  TakeVTKError();
  if (Failed(convert))
  {
    const std::string why = TakeVTKError();
    throw Failure("cannot use input file " + Quote(path) + ": " +
      (why.empty() ? convert->GetLastError() : why));
  }
  auto grid = vtkSmartPointer<vtkStructuredGrid>::New();
  grid->ShallowCopy(convert->GetOutput());
  return grid;
#endif
}

template <typename Reader>
vtkSmartPointer<Reader> Read(const std::string& path, const char* kind)
{
  auto reader = vtkSmartPointer<Reader>::New();
  TakeVTKError();
  if (!reader->CanReadFile(path.c_str()))
  {
    throw Failure("input file " + Quote(path) + " is not a readable VTK XML " + kind + " file");
  }
  TakeVTKError();
  reader->SetFileName(path.c_str());
  if (Failed(reader))
  {
    const std::string why = TakeVTKError();
    throw Failure("cannot read input file " + Quote(path) + ": " +
      (why.empty() ? std::string("the reader failed") : why));
  }
  return reader;
}
}

//------------------------------------------------------------------------------
void CaptureVTKMessages()
{
  vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
  vtkNew<vtkCapturingOutputWindow> window;
  vtkOutputWindow::SetInstance(window);
  Capture = window;
}

std::string TakeVTKError()
{
  if (!Capture || Capture->Errors.empty())
  {
    return std::string();
  }
  const std::string first = Reason(Capture->Errors.front());
  Capture->Errors.clear();
  return first;
}

void CheckGridFile(const std::string& path)
{
  const std::string ext = Extension(path);
  if (ext != ".vts" && ext != ".vti")
  {
    throw Failure("input file " + Quote(path) + " has an unsupported type " +
      (ext.empty() ? std::string("(no extension)") : Quote(ext)) + "; expected .vts or .vti");
  }
  CheckReadableFile(path, "input file", /*allowEmpty=*/false);
}

vtkSmartPointer<vtkStructuredGrid> ReadGrid(const std::string& path)
{
  CheckGridFile(path);
  CheckAppendedData(path); // harden (issue 12): short or oversized raw blocks
  vtkSmartPointer<vtkStructuredGrid> grid;
  if (Extension(path) == ".vts")
  {
    grid = Read<vtkXMLStructuredGridReader>(path, "StructuredGrid (.vts)")->GetOutput();
  }
  else
  {
    grid = ImageToGrid(Read<vtkXMLImageDataReader>(path, "ImageData (.vti)")->GetOutput(), path);
  }
  const vtkIdType n = grid->GetNumberOfPoints();
  if (n < 2)
  {
    throw Failure("input file " + Quote(path) + " has " + std::to_string(n) +
      " point(s); ChainMail needs a grid of at least 2 points");
  }
  return grid;
}

void WriteGrid(vtkStructuredGrid* grid, const std::string& path, const std::string& shownPath)
{
  vtkNew<vtkXMLStructuredGridWriter> writer;
  writer->SetInputData(grid);
  writer->SetFileName(path.c_str());
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  // LZ4, not VTK's default zlib: a 7 M-element grid writes in about 1.5 s instead of 9 s, for
  // a file 1.7 times larger.
  writer->SetCompressorTypeToLZ4();
  TakeVTKError();
  const int ok = writer->Write();
  const std::string why = TakeVTKError();
  if (!ok || writer->GetErrorCode() != vtkErrorCode::NoError || !why.empty())
  {
    std::string reason = why;
    if (reason.empty())
    {
      // vtkErrorCode's strings live in CommonMisc, which the project does not link.
      switch (writer->GetErrorCode())
      {
        case vtkErrorCode::CannotOpenFileError:
          reason = "cannot open the file";
          break;
        case vtkErrorCode::OutOfDiskSpaceError:
          reason = "out of disk space";
          break;
        default:
          reason =
            "the writer failed (VTK error code " + std::to_string(writer->GetErrorCode()) + ")";
      }
    }
    throw Failure("cannot write output " + Quote(shownPath) + ": " + reason);
  }
}
}
