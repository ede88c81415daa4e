// From a mouse move to a rendered frame in ChainMailViewer, split into deformation (the
// ChainMail move), geometry (the 3D view's incremental surface), slices (the deformed scan's
// incremental resampling, then the three slice views' update and draw) and the 3D render.
// Drives the real window through the session's drag calls, as the grab widget does, on the
// default dataset and on a 256x256x108 CT-like phantom at stride 1 and 2. Run under Xvfb:
//   xvfb-run -a -s "-screen 0 1600x1000x24" build/bin/chainmail_viewer_benchmark [MOVES]
#include "ChainMailMainWindow.h"
#include "ChainMailObjectView.h"
#include "ChainMailScanPhantom.h"
#include "ChainMailSliceView.h"
#include "ChainMailViewerReporter.h"

#include "vtkChainMailGeometryFilter.h"
#include "vtkChainMailRenderHelper.h"
#include "vtkChainMailSession.h"
#include "vtkChainMailTissueTable.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkPointData.h"
#include "vtkStructuredGrid.h"
#include "vtkTimerLog.h"

#include <QVTKOpenGLNativeWidget.h>

#include <QApplication>
#include <QDir>
#include <QElapsedTimer>
#include <QSurfaceFormat>
#include <QThread>

#include <functional>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

namespace
{
void Spin(ChainMailMainWindow& window, const std::function<bool()>& done)
{
  while (!done())
  {
    QCoreApplication::processEvents(QEventLoop::AllEvents, 20);
    QThread::msleep(1);
  }
  (void)window;
}

double Now()
{
  return vtkTimerLog::GetUniversalTime() * 1000.0;
}

// CPU time of this thread (the machine is shared: wall time includes waiting).
double ThreadCpuMs()
{
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

struct Sample
{
  double Deform = 0, Geometry = 0, Resample = 0, SliceDraw = 0, Render = 0, Total = 0;
  double Moved = 0, Voxels = 0;
  double GeometryCpu = 0, ResampleCpu = 0;
};

// Build `scan` + `labels` + `tissues` at `stride`, then `moves` drag steps of the element at
// the top of the object's middle column; prints the medians.
bool Measure(const char* name, const std::string& scan, const std::string& labels,
  const std::string& tissues, int stride, int moves)
{
  ChainMailStderrReporter reporter;
  ChainMailMainWindow window(&reporter);
  window.resize(1400, 860);
  window.show();
  ChainMailViewerOptions options;
  options.Scan = scan;
  options.Labels = labels;
  options.Tissues = tissues;
  options.Stride = stride;
  bool finished = false, ok = false;
  QObject::connect(&window, &ChainMailMainWindow::StartupFinished,
    [&](bool result)
    {
      ok = result;
      finished = true;
    });
  double t0 = Now();
  window.Start(options);
  Spin(window, [&]() { return finished; });
  double buildMs = Now() - t0;
  vtkChainMailSession* s = window.Session();
  if (!ok || !s->HasObject())
  {
    std::fprintf(stderr, "%s: could not build (%s)\n", name, s->GetLastError().c_str());
    return false;
  }
  int d[3];
  s->GetDimensions(d);
  vtkStructuredGrid* rest = s->GetRestGrid();
  vtkDataArray* mask = rest->GetPointData()->GetArray("Mask");
  vtkDataArray* labelArray = rest->GetPointData()->GetArray("Label");
  // The top of the middle column that the 3D view shows (the MR head's "air" tissue is hidden).
  int top = -1;
  for (int k = d[2] - 1; k >= 0 && top < 0; --k)
  {
    vtkIdType id = d[0] / 2 + d[0] * (d[1] / 2 + static_cast<vtkIdType>(d[1]) * k);
    const vtkChainMailTissueTable::Tissue* tissue = labelArray
      ? s->GetTissueTable()->FindTissue(static_cast<int>(labelArray->GetTuple1(id)))
      : nullptr;
    if ((!mask || mask->GetTuple1(id) != 0) && (!tissue || tissue->Name.rfind("air", 0) != 0))
    {
      top = k;
    }
  }
  vtkIdType id = d[0] / 2 + d[0] * (d[1] / 2 + static_cast<vtkIdType>(d[1]) * top);
  double x[3];
  rest->GetPoint(id, x);
  double spacing = 1.0;
  if (top > 0)
  {
    double below[3];
    rest->GetPoint(id - static_cast<vtkIdType>(d[0]) * d[1], below);
    spacing = x[2] - below[2];
  }
  ChainMailObjectView* view = window.ObjectView();
  // The whole slice update of each move, as before the window split large ones over turns.
  s->SetDeformedImageCellsPerUpdate(0);
  window.SetCursor(d[0] / 2, d[1] / 2, top); // not voxel indices at stride > 1, but on the object
  window.RenderAll();
  std::vector<Sample> samples;
  if (!s->BeginDrag(d[0] / 2, d[1] / 2, top))
  {
    std::fprintf(stderr, "%s: %s\n", name, s->GetLastError().c_str());
    return false;
  }
  for (int n = 1; n <= moves; ++n)
  {
    // Up and back: a quarter rest length per mouse move, four rest lengths at most.
    double phase = std::fmod(0.25 * n, 8.0);
    double lift = (phase < 4.0 ? phase : 8.0 - phase) * spacing;
    Sample smp;
    double a = Now();
    s->DragTo(x[0], x[1], x[2] + lift); // also hands the deformed scan to the slice views
    double b = Now();
    const double cpu = ThreadCpuMs();
    view->GetHelper()->GetGeometryFilter()->Update();
    smp.GeometryCpu = ThreadCpuMs() - cpu;
    double c = Now();
    for (int axis = 0; axis < 3; ++axis)
    {
      window.SliceView(axis)->RenderNow();
    }
    double e = Now();
    view->RenderNow();
    double f = Now();
    const auto& st = s->GetLastMoveStatistics();
    smp.Deform = st.DeformationMs;
    smp.Resample = st.SliceMs;
    smp.ResampleCpu = st.SliceCpuMs;
    smp.Geometry = c - b;
    smp.SliceDraw = e - c;
    smp.Render = f - e;
    smp.Total = f - a;
    smp.Moved = static_cast<double>(st.MovedCount);
    smp.Voxels = static_cast<double>(st.SliceVoxels);
    samples.push_back(smp);
  }
  s->EndDrag();
  auto median = [&](double Sample::*field)
  {
    std::vector<double> v;
    for (const auto& x : samples)
    {
      v.push_back(x.*field);
    }
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  std::printf(
    "%-26s stride %d  %9lld elements  build %7.0f ms | per move (median of %d): deform %6.2f"
    "  geometry %6.2f  resample %6.2f  slice draw %6.2f  3D render %6.2f  total %6.2f ms"
    "  (geometry+resample %6.2f; moved %.0f elements, resampled %.0f voxels)\n"
    "%-26s CPU ms per move: geometry %6.2f  resample %6.2f  geometry+resample %6.2f\n",
    name, stride, static_cast<long long>(s->GetNumberOfElements()), buildMs, moves,
    median(&Sample::Deform), median(&Sample::Geometry), median(&Sample::Resample),
    median(&Sample::SliceDraw), median(&Sample::Render), median(&Sample::Total),
    median(&Sample::Geometry) + median(&Sample::Resample), median(&Sample::Moved),
    median(&Sample::Voxels), "", median(&Sample::GeometryCpu), median(&Sample::ResampleCpu),
    median(&Sample::GeometryCpu) + median(&Sample::ResampleCpu));
  std::fflush(stdout);
  return true;
}
}

int main(int argc, char** argv)
{
  const int moves = argc > 1 ? std::max(8, std::atoi(argv[1])) : 60;
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication app(argc, argv);
  bool ok = true;
  std::string scan, labels, tissues, why;
  if (vtkChainMailSession::FindDefaultDataset(scan, labels, tissues, why))
  {
    for (int stride : { 1, 2 })
    {
      ok = Measure("MR head (default dataset)", scan, labels, tissues, stride, moves) && ok;
    }
  }
  else
  {
    std::fprintf(stderr, "default dataset missing: %s\n", why.c_str());
  }
  // The CT-like phantom: soft tissue in fat, a bone rod, air around; CT preset labels.
  const std::string dir = QDir::tempPath().toStdString() + "/chainmail_viewer_benchmark";
  QDir().mkpath(QString::fromStdString(dir));
  chainmail_test::PhantomGeometry g;
  g.Dims[0] = 256;
  g.Dims[1] = 256;
  g.Dims[2] = 108;
  g.Spacing[0] = g.Spacing[1] = 0.9;
  g.Spacing[2] = 1.5;
  auto ct = chainmail_test::MakeCTPhantom(g);
  auto ctLabels = chainmail_test::PhantomLabels(ct);
  chainmail_test::WriteScan(ct, dir + "/ct.mha");
  chainmail_test::WriteScan(ctLabels, dir + "/ct_labels.mha");
  for (int stride : { 1, 2 })
  {
    ok = Measure("CT phantom 256x256x108", dir + "/ct.mha", dir + "/ct_labels.mha",
           std::string(CHAINMAIL_SOURCE_DATA_DIR) + "/tissues/ct.json", stride, moves) &&
      ok;
  }
  return ok ? 0 : 1;
}
