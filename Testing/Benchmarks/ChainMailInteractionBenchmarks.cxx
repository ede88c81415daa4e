// Frames while dragging: one grab of the top centre element of an n^3 block (bottom pinned,
// default limits), dragged in small steps as a mouse would, with the Surface render mode in
// a 500x500 window. Each mouse move is split into
//   deform:   vtkChainMailFilter::MoveElement (what the grab widget calls),
//   output:   the filter's RequestData (points shared, displacement over the moved region),
//   geometry: vtkChainMailGeometryFilter's incremental update (points, normals),
//   render:   vtkRenderWindow::Render (upload and draw; Mesa llvmpipe under Xvfb here).
// Usage: chainmail_interaction_benchmark [n=64] [moves=60] [step=0.05] [mode=Surface]
#include "vtkChainMailFilter.h"
#include "vtkChainMailGeometryFilter.h"
#include "vtkChainMailLattice.h"
#include "vtkChainMailRenderHelper.h"
#include "vtkFloatArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkStructuredGrid.h"
#include "vtkUnsignedCharArray.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace
{
using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b)
{
  return std::chrono::duration<double, std::milli>(b - a).count();
}

struct Series
{
  std::vector<double> Values;
  double Mean() const
  {
    double s = 0;
    for (double v : this->Values)
    {
      s += v;
    }
    return this->Values.empty() ? 0.0 : s / this->Values.size();
  }
  double Median() const
  {
    std::vector<double> v = this->Values;
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
  }
  double Max() const
  {
    return this->Values.empty() ? 0.0 : *std::max_element(this->Values.begin(), this->Values.end());
  }
};
}

int main(int argc, char* argv[])
{
  const int n = argc > 1 ? std::atoi(argv[1]) : 64;
  const int moves = argc > 2 ? std::atoi(argv[2]) : 60;
  const double step = argc > 3 ? std::atof(argv[3]) : 0.05;
  int mode = vtkChainMailGeometryFilter::Surface;
  for (int m = vtkChainMailGeometryFilter::Points;
       argc > 4 && m <= vtkChainMailGeometryFilter::Cells2D; ++m)
  {
    if (!std::strcmp(argv[4], vtkChainMailGeometryFilter::GetModeAsString(m)))
    {
      mode = m;
    }
  }
  if (n < 2 || moves < 1)
  {
    std::fprintf(stderr, "usage: %s [n>=2] [moves>=1] [step] [mode]\n", argv[0]);
    return 2;
  }

  vtkNew<vtkPoints> points;
  points->SetDataTypeToFloat();
  const vtkIdType count = static_cast<vtkIdType>(n) * n * n;
  points->SetNumberOfPoints(count);
  vtkNew<vtkUnsignedCharArray> pinned;
  pinned->SetName("Pinned");
  pinned->SetNumberOfValues(count);
  float* x = vtkFloatArray::FastDownCast(points->GetData())->GetPointer(0);
  for (vtkIdType id = 0; id < count; ++id)
  {
    x[3 * id] = static_cast<float>(id % n);
    x[3 * id + 1] = static_cast<float>((id / n) % n);
    x[3 * id + 2] = static_cast<float>(id / (static_cast<vtkIdType>(n) * n));
    pinned->SetValue(id, id < static_cast<vtkIdType>(n) * n ? 1 : 0);
  }
  vtkNew<vtkStructuredGrid> grid;
  grid->SetDimensions(n, n, n);
  grid->SetPoints(points);
  grid->GetPointData()->AddArray(pinned);

  vtkNew<vtkChainMailFilter> filter;
  filter->SetInputData(grid);
  filter->SetPinnedArrayName("Pinned");
  vtkNew<vtkChainMailRenderHelper> helper;
  helper->SetInputConnection(filter->GetOutputPort());
  helper->SetMode(mode);
  helper->SetColorMode(vtkChainMailRenderHelper::Solid);
  vtkNew<vtkRenderer> renderer;
  vtkNew<vtkRenderWindow> window;
  window->SetSize(500, 500);
  window->SetMultiSamples(0);
  window->AddRenderer(renderer);

  auto t0 = Clock::now();
  filter->Update();
  auto t1 = Clock::now();
  helper->AddToRenderer(renderer);
  auto t2 = Clock::now();
  renderer->ResetCamera();
  window->Render();
  auto t3 = Clock::now();
  vtkPolyData* shown = helper->GetGeometryFilter()->GetOutput();
  std::printf("n=%d elements=%lld mode=%s shown_points=%lld cells=%lld\n", n,
    static_cast<long long>(count), vtkChainMailGeometryFilter::GetModeAsString(mode),
    static_cast<long long>(shown->GetNumberOfPoints()),
    static_cast<long long>(shown->GetNumberOfCells()));
  std::printf("setup: lattice_ms=%.1f topology_ms=%.1f first_render_ms=%.1f\n", Ms(t0, t1),
    Ms(t1, t2), Ms(t2, t3));

  Series deform, output, geometry, render, moved, updated;
  const int c = n / 2;
  double target[3] = { static_cast<double>(c), static_cast<double>(c), n - 1.0 };
  vtkChainMailGeometryFilter* geometryFilter = helper->GetGeometryFilter();
  for (int m = 0; m < moves; ++m)
  {
    // Up and sideways, as a drag across the screen would.
    target[0] += 0.5 * step;
    target[2] += step;
    auto a = Clock::now();
    const double fraction = filter->MoveElement(c, c, n - 1, target);
    auto b = Clock::now();
    filter->Update();
    auto d = Clock::now();
    geometryFilter->Update();
    auto e = Clock::now();
    window->Render();
    auto f = Clock::now();
    if (fraction < 0)
    {
      std::fprintf(stderr, "move failed: %s\n", filter->GetLastError().c_str());
      return 1;
    }
    deform.Values.push_back(Ms(a, b));
    output.Values.push_back(Ms(b, d));
    geometry.Values.push_back(Ms(d, e));
    render.Values.push_back(Ms(e, f));
    moved.Values.push_back(static_cast<double>(filter->GetLastMovedCount()));
    updated.Values.push_back(static_cast<double>(geometryFilter->GetLastUpdatedPointCount()));
  }
  const double violation = filter->GetLattice()->GetMaxLimitViolation();
  const double perMove = deform.Mean() + output.Mean() + geometry.Mean();
  std::printf("per move (mean / median / max ms): deform %.3f / %.3f / %.3f  output %.3f / "
              "%.3f / %.3f  geometry %.3f / %.3f / %.3f  render %.2f / %.2f / %.2f\n",
    deform.Mean(), deform.Median(), deform.Max(), output.Mean(), output.Median(), output.Max(),
    geometry.Mean(), geometry.Median(), geometry.Max(), render.Mean(), render.Median(),
    render.Max());
  std::printf("moved_elements_mean=%.0f updated_points_mean=%.0f topology_builds=%d\n",
    moved.Mean(), updated.Mean(), geometryFilter->GetTopologyBuildCount());
  std::printf("deform+update_ms=%.3f frame_ms=%.2f fps=%.1f violation=%g\n", perMove,
    perMove + render.Mean(), 1000.0 / (perMove + render.Mean()), violation);
  return violation > 1e-3 || geometryFilter->GetTopologyBuildCount() != 1 ? 1 : 0;
}
