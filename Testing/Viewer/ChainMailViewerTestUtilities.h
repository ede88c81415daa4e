// Helpers of the viewer tests: the QApplication (made when the tests run, so that listing them
// needs no display), waiting on the event loop, real mouse events, image comparison.
#ifndef ChainMailViewerTestUtilities_h
#define ChainMailViewerTestUtilities_h

#include <QImage>
#include <QPoint>
#include <QString>

#include <functional>
#include <string>

class ChainMailMainWindow;
class QWidget;

namespace chainmail_viewer_test
{
// Spin the event loop until `done` or `ms` milliseconds passed; returns done().
bool WaitFor(const std::function<bool()>& done, int ms = 120000);
// Wait for the window's start-up; returns its result (false also on a time-out).
bool WaitStartup(ChainMailMainWindow& window, int ms = 180000);
// Wait for the running task to end; returns whether the last one committed.
bool WaitTask(ChainMailMainWindow& window, int ms = 180000);
// Left-button press, moves in `steps` to `to`, release: QMouseEvents sent to `widget`.
void Drag(QWidget* widget, QPoint from, QPoint to, int steps = 8);
void Click(QWidget* widget, QPoint at);
// Pixels whose colour differs by more than `tolerance` in any channel.
long DifferentPixels(const QImage& a, const QImage& b, int tolerance = 8);
// Compare `image` with Testing/Data/Baseline/<name>.png through vtkImageDifference (VTK's
// regression-test measure). Without a baseline the test fails and the candidate is written to
// the build's Testing/Temporary folder. Returns the error (threshold: `threshold`).
double CompareWithBaseline(const QImage& image, const std::string& name, double threshold);
std::string TempDirectory(const std::string& name);
}

#endif
