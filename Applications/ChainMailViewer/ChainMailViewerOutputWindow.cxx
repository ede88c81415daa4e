#include "ChainMailViewerOutputWindow.h"

#include "vtkLogger.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"

#include <cstdio>
#include <regex>

vtkStandardNewMacro(ChainMailViewerOutputWindow);

void ChainMailViewerOutputWindow::Install()
{
  vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
  vtkNew<ChainMailViewerOutputWindow> window;
  vtkOutputWindow::SetInstance(window);
}

std::string ChainMailViewerOutputWindow::OneLine(const std::string& kind, const char* text)
{
  std::string s = text ? text : "";
  // "ERROR: In FILE, line N\nvtkClass (0x...): message\n\n": the file and line are VTK's
  // source position, not the user's; the address means nothing to a user either.
  static const std::regex header(R"(^\s*(ERROR|Warning|Generic Warning): In [^\n]*, line \d+\s*)");
  static const std::regex address(R"(^(\w+) \(0x[0-9a-fA-F]+\): )");
  s = std::regex_replace(s, header, "");
  s = std::regex_replace(s, address, "$1: ");
  for (char& c : s)
  {
    if (c == '\n' || c == '\r' || c == '\t')
    {
      c = ' ';
    }
  }
  const size_t first = s.find_first_not_of(' ');
  const size_t last = s.find_last_not_of(' ');
  s = first == std::string::npos ? std::string() : s.substr(first, last - first + 1);
  if (s.empty() || s.rfind("vtkChainMailSession:", 0) == 0)
  {
    return std::string();
  }
  return "ChainMailViewer: VTK " + kind + ": " + s + "\n";
}

void ChainMailViewerOutputWindow::DisplayText(const char* text)
{
  const std::string line = OneLine("message", text);
  std::fputs(line.c_str(), stderr);
}

void ChainMailViewerOutputWindow::DisplayErrorText(const char* text)
{
  const std::string line = OneLine("error", text);
  std::fputs(line.c_str(), stderr);
}

void ChainMailViewerOutputWindow::DisplayWarningText(const char* text)
{
  const std::string line = OneLine("warning", text);
  std::fputs(line.c_str(), stderr);
}

void ChainMailViewerOutputWindow::DisplayGenericWarningText(const char* text)
{
  this->DisplayWarningText(text);
}
