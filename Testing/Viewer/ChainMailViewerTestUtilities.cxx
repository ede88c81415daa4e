#include "ChainMailViewerTestUtilities.h"

#include "ChainMailMainWindow.h"

#include "vtkImageData.h"
#include "vtkImageDifference.h"
#include "vtkNew.h"
#include "vtkPNGReader.h"

#include <QApplication>
#include <QDir>
#include <QElapsedTimer>
#include <QFileInfo>
#include <QMouseEvent>
#include <QThread>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

namespace chainmail_viewer_test
{
bool WaitFor(const std::function<bool()>& done, int ms)
{
  QElapsedTimer timer;
  timer.start();
  while (!done() && timer.elapsed() < ms)
  {
    QCoreApplication::processEvents(QEventLoop::AllEvents, 20);
    QThread::msleep(2);
  }
  return done();
}

bool WaitStartup(ChainMailMainWindow& window, int ms)
{
  bool ok = false, finished = false;
  QMetaObject::Connection c = QObject::connect(&window, &ChainMailMainWindow::StartupFinished,
    [&](bool result)
    {
      ok = result;
      finished = true;
    });
  WaitFor([&]() { return finished || window.StartupDone(); }, ms);
  QObject::disconnect(c);
  return finished ? ok : false;
}

bool WaitTask(ChainMailMainWindow& window, int ms)
{
  bool ok = false, finished = !window.IsBusy();
  QMetaObject::Connection c = QObject::connect(&window, &ChainMailMainWindow::TaskFinished,
    [&](bool result)
    {
      ok = result;
      finished = true;
    });
  WaitFor([&]() { return finished; }, ms);
  QObject::disconnect(c);
  return ok;
}

static void Send(
  QWidget* widget, QEvent::Type type, QPoint at, Qt::MouseButton button, Qt::MouseButtons buttons)
{
  QMouseEvent event(type, at, widget->mapToGlobal(at), button, buttons, Qt::NoModifier);
  QApplication::sendEvent(widget, &event);
  QCoreApplication::processEvents();
}

void Drag(QWidget* widget, QPoint from, QPoint to, int steps)
{
  Send(widget, QEvent::MouseMove, from, Qt::NoButton, Qt::NoButton);
  Send(widget, QEvent::MouseButtonPress, from, Qt::LeftButton, Qt::LeftButton);
  for (int s = 1; s <= steps; ++s)
  {
    QPoint p = from + (to - from) * s / steps;
    Send(widget, QEvent::MouseMove, p, Qt::NoButton, Qt::LeftButton);
  }
  Send(widget, QEvent::MouseButtonRelease, to, Qt::LeftButton, Qt::NoButton);
}

void Click(QWidget* widget, QPoint at)
{
  Send(widget, QEvent::MouseButtonPress, at, Qt::LeftButton, Qt::LeftButton);
  Send(widget, QEvent::MouseButtonRelease, at, Qt::LeftButton, Qt::NoButton);
}

long DifferentPixels(const QImage& a, const QImage& b, int tolerance)
{
  if (a.size() != b.size())
  {
    return static_cast<long>(std::max(a.width() * a.height(), b.width() * b.height()));
  }
  QImage x = a.convertToFormat(QImage::Format_RGB32), y = b.convertToFormat(QImage::Format_RGB32);
  long count = 0;
  for (int r = 0; r < x.height(); ++r)
  {
    const QRgb* p = reinterpret_cast<const QRgb*>(x.constScanLine(r));
    const QRgb* q = reinterpret_cast<const QRgb*>(y.constScanLine(r));
    for (int c = 0; c < x.width(); ++c)
    {
      if (std::abs(qRed(p[c]) - qRed(q[c])) > tolerance ||
        std::abs(qGreen(p[c]) - qGreen(q[c])) > tolerance ||
        std::abs(qBlue(p[c]) - qBlue(q[c])) > tolerance)
      {
        ++count;
      }
    }
  }
  return count;
}

double CompareWithBaseline(const QImage& image, const std::string& name, double threshold)
{
  const QString temp = QString(CHAINMAIL_VIEWER_TEMP_DIR);
  QDir().mkpath(temp);
  const QString candidate = temp + "/" + QString::fromStdString(name) + ".png";
  image.convertToFormat(QImage::Format_RGB888).save(candidate, "PNG");
  const std::string baseline = std::string(CHAINMAIL_VIEWER_BASELINE_DIR) + "/" + name + ".png";
  if (!QFileInfo::exists(QString::fromStdString(baseline)))
  {
    ADD_FAILURE() << "no baseline " << baseline << "; the candidate is " << candidate.toStdString();
    return 1e30;
  }
  vtkNew<vtkPNGReader> test, valid;
  test->SetFileName(candidate.toStdString().c_str());
  valid->SetFileName(baseline.c_str());
  test->Update();
  valid->Update();
  int td[3], vd[3];
  test->GetOutput()->GetDimensions(td);
  valid->GetOutput()->GetDimensions(vd);
  if (td[0] != vd[0] || td[1] != vd[1])
  {
    ADD_FAILURE() << name << ": image is " << td[0] << "x" << td[1] << ", baseline " << vd[0] << "x"
                  << vd[1] << "; the candidate is " << candidate.toStdString();
    return 1e30;
  }
  vtkNew<vtkImageDifference> diff;
  diff->SetInputConnection(test->GetOutputPort());
  diff->SetImageConnection(valid->GetOutputPort());
  diff->Update();
  const double error = diff->GetThresholdedError();
  EXPECT_LE(error, threshold) << name << " differs from its baseline; the candidate is "
                              << candidate.toStdString();
  return error;
}

std::string TempDirectory(const std::string& name)
{
  QString path = QString(CHAINMAIL_VIEWER_TEMP_DIR) + "/" + QString::fromStdString(name);
  QDir(path).removeRecursively();
  QDir().mkpath(path);
  return path.toStdString();
}
}
