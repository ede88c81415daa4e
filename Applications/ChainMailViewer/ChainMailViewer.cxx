// ChainMailViewer: open a scan, segment it, build the ChainMail object and drag it.
// See ChainMailViewerOptions.h for the command line and Documentation/UserGuide.md.
#include "ChainMailMainWindow.h"
#include "ChainMailViewerOptions.h"
#include "ChainMailViewerOutputWindow.h"
#include "ChainMailViewerReporter.h"

#include <QVTKOpenGLNativeWidget.h>

#include <QApplication>
#include <QSurfaceFormat>

#include <iostream>
#include <memory>

int main(int argc, char* argv[])
{
  std::vector<std::string> args(argv + 1, argv + argc);
  ChainMailViewerOptions options;
  std::string error;
  if (!options.Parse(args, error))
  {
    std::cerr << "ChainMailViewer: " << error << "\n\n" << ChainMailViewerOptions::Usage();
    return 2;
  }
  if (options.Help)
  {
    std::cout << ChainMailViewerOptions::Usage();
    return 0;
  }

  // One line per VTK message; the session's errors come once, through the reporter.
  ChainMailViewerOutputWindow::Install();
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication app(argc, argv);
  QApplication::setApplicationName("ChainMailViewer");
  QApplication::setOrganizationName("ChainMail");

  // Scripted runs (--quit) must never wait on a modal dialog: their errors go to stderr and
  // the exit code. Interactive runs show dialogs and stay open whatever failed.
  std::unique_ptr<ChainMailViewerReporter> reporter;
  if (options.Scripted())
  {
    reporter.reset(new ChainMailStderrReporter);
  }
  else
  {
    reporter.reset(new ChainMailDialogReporter);
  }
  ChainMailMainWindow window(reporter.get());
  window.resize(
    options.Width > 0 ? options.Width : 1400, options.Height > 0 ? options.Height : 900);
  window.show();
  int status = 0;
  QObject::connect(&window, &ChainMailMainWindow::StartupFinished, &app,
    [&](bool ok)
    {
      if (!options.Screenshot.empty() && ok)
      {
        std::cout << "ChainMailViewer: screenshot " << options.Screenshot << std::endl;
      }
      if (options.Quit)
      {
        status = ok && reporter->ErrorCount() == 0 ? 0 : 1;
        QApplication::exit(status);
      }
    });
  window.Start(options);
  int code = QApplication::exec();
  return options.Quit ? status : code;
}
