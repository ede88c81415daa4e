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
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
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

// The value of attribute `name` in an XML start tag, in double or single quotes.
bool XmlAttribute(const std::string& tag, const std::string& name, std::string& value)
{
  for (std::size_t at = tag.find(name); at != std::string::npos; at = tag.find(name, at + 1))
  {
    std::size_t q = at + name.size();
    if (at == 0 || !std::isspace(static_cast<unsigned char>(tag[at - 1])))
    {
      continue;
    }
    q = tag.find_first_not_of(" \t\r\n", q);
    if (q == std::string::npos || tag[q] != '=')
    {
      continue;
    }
    q = tag.find_first_not_of(" \t\r\n", q + 1);
    if (q == std::string::npos || (tag[q] != '"' && tag[q] != '\''))
    {
      return false;
    }
    const std::size_t end = tag.find(tag[q], q + 1);
    if (end == std::string::npos)
    {
      return false;
    }
    value = tag.substr(q + 1, end - q - 1);
    return true;
  }
  return false;
}

// A .vti's Origin, Spacing and Direction as its header spells them: VTK's reader parses them
// with operator>>, which stops at "nan" or "inf" and keeps the default (spacing 1), and it
// takes a zero or negative spacing or a singular direction as given.
void CheckImageGeometry(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  std::string head(1 << 20, '\0');
  in.read(&head[0], static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(std::max<std::streamsize>(in.gcount(), 0)));
  const std::size_t at = head.find("<ImageData");
  const std::size_t close = at == std::string::npos ? at : head.find('>', at);
  if (close == std::string::npos)
  {
    return; // the reader reports a file without one
  }
  const std::string tag = head.substr(at, close - at);
  const std::string what = "input file " + Quote(path);
  struct Field
  {
    const char* Name;
    std::size_t Count;
  };
  std::vector<double> direction;
  for (const Field f : { Field{ "Origin", 3 }, Field{ "Spacing", 3 }, Field{ "Direction", 9 } })
  {
    std::string value;
    if (!XmlAttribute(tag, f.Name, value))
    {
      continue; // VTK's defaults: origin 0, spacing 1, identity
    }
    std::istringstream words(value);
    std::vector<double> v;
    for (std::string w; words >> w;)
    {
      char* end = nullptr;
      const double x = std::strtod(w.c_str(), &end);
      if (end != w.c_str() + w.size() || !std::isfinite(x))
      {
        throw Failure(what + " has an invalid " + f.Name + " " + Quote(value) + ": " + Quote(w) +
          " is not a finite number");
      }
      v.push_back(x);
    }
    if (v.size() != f.Count)
    {
      throw Failure(what + " has an invalid " + f.Name + " " + Quote(value) + ": " +
        std::to_string(v.size()) + " number(s) where it needs " + std::to_string(f.Count));
    }
    for (std::size_t k = 0; std::string(f.Name) == "Spacing" && k < 3; ++k)
    {
      if (!(v[k] > 0))
      {
        char num[32];
        std::snprintf(num, sizeof(num), "%g", v[k]);
        throw Failure(what + " has an invalid Spacing " + Quote(value) + ": value " +
          std::to_string(k + 1) + " is " + num + "; spacings must be positive");
      }
    }
    if (f.Count == 9)
    {
      direction = v;
    }
  }
  if (!direction.empty())
  {
    // Columns normalised: only their independence matters.
    double m[9];
    for (int c = 0; c < 3; ++c)
    {
      const double len = std::sqrt(direction[c] * direction[c] +
        direction[3 + c] * direction[3 + c] + direction[6 + c] * direction[6 + c]);
      for (int r = 0; r < 3; ++r)
      {
        m[3 * r + c] = len > 0 ? direction[3 * r + c] / len : 0.0;
      }
    }
    const double det = m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
      m[2] * (m[3] * m[7] - m[4] * m[6]);
    if (!(std::fabs(det) > 1e-6))
    {
      throw Failure(what + " has a singular Direction: its axes are not independent");
    }
  }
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
    CheckImageGeometry(path);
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
