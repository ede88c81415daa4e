// VTK's messages in the viewer: one plain line on stderr each ("ChainMailViewer: VTK error:
// vtkClass: message"), without vtkLogger's coloured, timestamped duplicate. The session's
// own errors are dropped here: the window reports each of them once through its reporter.
#ifndef ChainMailViewerOutputWindow_h
#define ChainMailViewerOutputWindow_h

#include "vtkOutputWindow.h"

#include <string>

class ChainMailViewerOutputWindow : public vtkOutputWindow
{
public:
  static ChainMailViewerOutputWindow* New();
  vtkTypeMacro(ChainMailViewerOutputWindow, vtkOutputWindow);

  // Make it VTK's output window and turn vtkLogger's stderr output off.
  static void Install();
  // The line printed for a VTK message `text` of `kind` ("error", "warning"); empty: dropped.
  static std::string OneLine(const std::string& kind, const char* text);

  void DisplayText(const char* text) override;
  void DisplayErrorText(const char* text) override;
  void DisplayWarningText(const char* text) override;
  void DisplayGenericWarningText(const char* text) override;
  void DisplayDebugText(const char*) override {}

protected:
  ChainMailViewerOutputWindow() = default;
  ~ChainMailViewerOutputWindow() override = default;

private:
  ChainMailViewerOutputWindow(const ChainMailViewerOutputWindow&) = delete;
  void operator=(const ChainMailViewerOutputWindow&) = delete;
};

#endif
