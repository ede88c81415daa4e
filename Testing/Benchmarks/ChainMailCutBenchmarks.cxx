// Google Benchmark programs for cutting (issue 13): a scalpel sweep on a 256^3 lattice, and
// the surface update (vtkChainMailGeometryFilter) after a cut on a 128^3 object.
//
// BM_CutSweep: each timed Cut() sweeps a fresh square blade (side `side` elements) across
// the lattice at rest, one plane further each time, so every sweep severs side^2 new links.
// The first cut, which takes the object off the fast path (the general path's scratch is
// allocated then, as for any inhomogeneous object), is done before the timed loop and
// reported as first_cut_ms.
//
// BM_CutSurfaceUpdate: each iteration cuts a square of half the block's side through the
// block at rest (untimed, with the filter's Update) and times the geometry filter's Update,
// which shows the cut by looking again only at the cells around it; then heals it (untimed),
// so that every timed update is one cut of the same block. The counters give the cut and
// the filter's Update (SeveredLinks, ComponentId) too.
//
// Counters: severed (links per Cut), us_per_cut, ms_per_update, filter_ms, first_cut_ms.
#include "ChainMailBenchmarkGrid.h"

#include "vtkChainMailFilter.h"
#include "vtkChainMailGeometryFilter.h"
#include "vtkChainMailLattice.h"
#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkStructuredGrid.h"

#include <benchmark/benchmark.h>

#include <chrono>

namespace
{
using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b)
{
  return std::chrono::duration<double>(b - a).count();
}

// A square blade in the plane x = x0, swept from z = lo to z = hi, y in [lo, hi].
vtkIdType CutAt(vtkChainMailLattice* lattice, double x0, double lo, double hi)
{
  const double a0[3] = { x0, lo, lo }, b0[3] = { x0, hi, lo }, a1[3] = { x0, lo, hi },
               b1[3] = { x0, hi, hi };
  return lattice->Cut(a0, b0, a1, b1);
}

void BM_CutSweep(benchmark::State& state)
{
  const int n = static_cast<int>(state.range(0));
  const int side = static_cast<int>(state.range(1));
  vtkNew<vtkChainMailLattice> lattice;
  const int dims[3] = { n, n, n };
  if (!lattice->Initialize(dims, MakeGridPoints(n)))
  {
    state.SkipWithError(lattice->GetLastError().c_str());
    return;
  }
  const double lo = n / 2 - side / 2 - 0.5, hi = lo + side;
  auto f0 = Clock::now();
  CutAt(lattice, 1.5, lo, hi);
  const double first = Seconds(f0, Clock::now());
  double seconds = 0.0, severed = 0.0;
  double x = 2.5;
  for (auto _ : state)
  {
    const auto t0 = Clock::now();
    const vtkIdType count = CutAt(lattice, x, lo, hi);
    const auto t1 = Clock::now();
    state.SetIterationTime(Seconds(t0, t1));
    seconds += Seconds(t0, t1);
    severed += static_cast<double>(count);
    x += 1.0;
    if (x > n - 2)
    {
      state.SkipWithError("ran out of planes: fewer iterations");
      return;
    }
  }
  const double iterations = static_cast<double>(state.iterations());
  state.counters["severed"] = severed / iterations;
  state.counters["us_per_cut"] = 1e6 * seconds / iterations;
  state.counters["first_cut_ms"] = 1e3 * first;
  if (severed / iterations != static_cast<double>(side) * side)
  {
    state.SkipWithError("a sweep did not sever side^2 links");
  }
}
BENCHMARK(BM_CutSweep)
  ->ArgNames({ "n", "side" })
  ->Args({ 256, 60 })
  ->Args({ 256, 20 })
  ->Args({ 64, 20 })
  ->Iterations(50)
  ->UseManualTime()
  ->Unit(benchmark::kMicrosecond);

void BM_CutSurfaceUpdate(benchmark::State& state)
{
  const int n = static_cast<int>(state.range(0));
  vtkNew<vtkStructuredGrid> grid;
  grid->SetDimensions(n, n, n);
  grid->SetPoints(MakeGridPoints(n));
  vtkNew<vtkChainMailFilter> filter;
  filter->SetInputData(grid);
  filter->SetComputeDisplacement(false);
  vtkNew<vtkChainMailGeometryFilter> geometry;
  geometry->SetInputConnection(filter->GetOutputPort());
  geometry->Update();
  const double lo = n / 4 - 0.5, hi = 3 * n / 4 - 0.5;
  double seconds = 0.0, filterSeconds = 0.0, cutSeconds = 0.0;
  double x = 2.5;
  for (auto _ : state)
  {
    const auto c0 = Clock::now();
    const double a0[3] = { x, lo, lo }, b0[3] = { x, hi, lo }, a1[3] = { x, lo, hi },
                 b1[3] = { x, hi, hi };
    filter->Cut(a0, b0, a1, b1);
    const auto c1 = Clock::now();
    filter->Update();
    const auto t0 = Clock::now();
    geometry->Update();
    const auto t1 = Clock::now();
    state.SetIterationTime(Seconds(t0, t1));
    seconds += Seconds(t0, t1);
    filterSeconds += Seconds(c1, t0);
    cutSeconds += Seconds(c0, c1);
    filter->GetLattice()->SetSeveredLinks(nullptr);
    filter->Modified();
    geometry->Update();
    x += 2.0;
    if (x > n - 2)
    {
      state.SkipWithError("ran out of planes: fewer iterations");
      return;
    }
  }
  const double iterations = static_cast<double>(state.iterations());
  state.counters["ms_per_update"] = 1e3 * seconds / iterations;
  state.counters["filter_ms"] = 1e3 * filterSeconds / iterations;
  state.counters["cut_ms"] = 1e3 * cutSeconds / iterations;
  state.counters["quads"] = static_cast<double>(geometry->GetOutput()->GetNumberOfPolys());
  if (geometry->GetTopologyBuildCount() != 1)
  {
    state.SkipWithError("a cut rebuilt the whole surface");
  }
}
BENCHMARK(BM_CutSurfaceUpdate)
  ->ArgName("n")
  ->Arg(128)
  ->Iterations(20)
  ->UseManualTime()
  ->Unit(benchmark::kMillisecond);
}

BENCHMARK_MAIN();
