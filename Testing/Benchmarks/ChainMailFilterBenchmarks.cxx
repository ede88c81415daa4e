// What a mouse move costs through the pipeline face: vtkChainMailFilter::MoveElement plus
// Update() (issue 10, target 3), next to the same moves on a bare vtkChainMailLattice in the
// same run, so that the difference is the filter's own overhead.
//
// Cases:
//   WorstCase/n:50     the corner element alternates between +-n/2 along the diagonal:
//                      every element moves on every move.
//   RandomWalk/n:256   the centre element of a 256^3 grid follows a seeded random walk
//                      (steps of 0.5 or 2 spacings, kept within 6 spacings of rest): a local drag.
//                      Lattice and filter replay the same walk, so they move the same
//                      elements.
//
// Objects: Lattice (vtkChainMailLattice::Move), Filter (MoveElement + Update, the output
// with its Displacement array), FilterNoDisplacement (the same with ComputeDisplacement off).
//
// Counters: moved (elements per move), us_per_move, ns_per_moved, and for the filter
// budget_us = 20 us + 10 ns per moved element (the target; us_per_move must stay below).

#include "ChainMailBenchmarkGrid.h"
#include "vtkChainMailFilter.h"
#include "vtkChainMailLattice.h"

#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkSmartPointer.h"
#include "vtkStructuredGrid.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace
{
using Clock = std::chrono::steady_clock;

const double Compression[3] = { 0.8, 0.8, 0.8 };
const double Stretch[3] = { 1.2, 1.2, 1.2 };
const double Shear[3] = { 0.1, 0.1, 0.1 };

double Seconds(Clock::time_point t0, Clock::time_point t1)
{
  return std::chrono::duration<double>(t1 - t0).count();
}

// One input grid per size, kept between runs (a 256^3 grid takes seconds to build).
vtkStructuredGrid* GetGrid(int n)
{
  static int cachedN = 0;
  static vtkSmartPointer<vtkStructuredGrid> cached;
  if (n != cachedN)
  {
    cached = nullptr;
    cached = vtkSmartPointer<vtkStructuredGrid>::New();
    cached->SetDimensions(n, n, n);
    cached->SetPoints(MakeGridPoints(n));
    cachedN = n;
  }
  return cached;
}

// The seeded walk of the centre element: absolute targets, `step` spacings apart.
std::vector<std::array<double, 3>> RandomWalk(int n, int steps, double step)
{
  std::mt19937 rng(20261216);
  std::normal_distribution<double> normal;
  const double c = n / 2;
  std::array<double, 3> p = { c, c, c };
  std::vector<std::array<double, 3>> walk;
  walk.reserve(steps);
  for (int s = 0; s < steps; ++s)
  {
    double d[3] = { normal(rng), normal(rng), normal(rng) };
    const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (int a = 0; a < 3; ++a)
    {
      p[a] = std::clamp(p[a] + step * d[a] / std::max(len, 1e-9), c - 6.0, c + 6.0);
    }
    walk.push_back(p);
  }
  return walk;
}

void SetCounters(benchmark::State& state, double seconds, double moves, double moved, bool budget)
{
  state.counters["moved"] = moved / moves;
  state.counters["us_per_move"] = 1e6 * seconds / moves;
  state.counters["ns_per_moved"] = moved > 0 ? 1e9 * seconds / moved : 0.0;
  if (budget)
  {
    state.counters["budget_us"] = 20.0 + 1e-2 * moved / moves;
  }
}

// A ChainMail object behind one interface: the bare lattice or the filter (+ Update()).
struct Lattice
{
  vtkNew<vtkChainMailLattice> L;
  explicit Lattice(int n)
  {
    const int dims[3] = { n, n, n };
    L->SetLimits(Compression, Stretch, Shear);
    L->Initialize(dims, GetGrid(n)->GetPoints());
  }
  double Move(int i, int j, int k, const double* t) { return L->Move(i, j, k, t); }
  vtkIdType Moved() const { return L->GetLastMovedCount(); }
  vtkChainMailLattice* Get() { return L; }
};

template <bool WithDisplacement>
struct FilterT
{
  vtkNew<vtkChainMailFilter> F;
  explicit FilterT(int n)
  {
    F->SetComputeDisplacement(WithDisplacement);
    F->SetCompression(Compression);
    F->SetStretch(Stretch);
    F->SetShear(Shear);
    F->SetInputData(GetGrid(n));
    F->Update();
  }
  double Move(int i, int j, int k, const double* t)
  {
    const double f = F->MoveElement(i, j, k, t);
    F->Update();
    return f;
  }
  vtkIdType Moved() const { return F->GetLastMovedCount(); }
  vtkChainMailLattice* Get() { return F->GetLattice(); }
};
using Filter = FilterT<true>;
using FilterNoDisplacement = FilterT<false>; // ComputeDisplacement off: points only

template <class Object>
void BM_WorstCase(benchmark::State& state)
{
  const int n = static_cast<int>(state.range(0));
  Object object(n);
  const double a = 0.5 * n;
  const double targets[2][3] = { { a, a, a }, { -a, -a, -a } };
  object.Move(0, 0, 0, targets[0]);
  object.Move(0, 0, 0, targets[1]);
  double seconds = 0.0, moved = 0.0;
  int which = 0;
  for (auto _ : state)
  {
    const auto t0 = Clock::now();
    benchmark::DoNotOptimize(object.Move(0, 0, 0, targets[which]));
    const auto t1 = Clock::now();
    state.SetIterationTime(Seconds(t0, t1));
    seconds += Seconds(t0, t1);
    moved += static_cast<double>(object.Moved());
    which ^= 1;
  }
  if (object.Moved() != static_cast<vtkIdType>(n) * n * n)
  {
    state.SkipWithError("not every element moved");
    return;
  }
  SetCounters(state, seconds, static_cast<double>(state.iterations()), moved, false);
}

template <class Object>
void BM_RandomWalk(benchmark::State& state)
{
  const int n = static_cast<int>(state.range(0));
  const double step = 0.1 * static_cast<double>(state.range(1));
  const std::vector<std::array<double, 3>> walk = RandomWalk(n, 400, step);
  Object object(n);
  const int c = n / 2;
  double seconds = 0.0, moved = 0.0;
  size_t next = 0;
  for (auto _ : state)
  {
    const auto t0 = Clock::now();
    benchmark::DoNotOptimize(object.Move(c, c, c, walk[next].data()));
    const auto t1 = Clock::now();
    state.SetIterationTime(Seconds(t0, t1));
    seconds += Seconds(t0, t1);
    moved += static_cast<double>(object.Moved());
    next = (next + 1) % walk.size();
  }
  const double violation = object.Get()->GetMaxLimitViolation();
  state.counters["violation"] = violation;
  if (violation > 1e-3)
  {
    state.SkipWithError("the state violates the limits");
    return;
  }
  SetCounters(state, seconds, static_cast<double>(state.iterations()), moved,
    !std::is_same<Object, Lattice>::value);
}
}

BENCHMARK_TEMPLATE(BM_WorstCase, Lattice)
  ->ArgName("n")
  ->Arg(50)
  ->UseManualTime()
  ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_WorstCase, Filter)
  ->ArgName("n")
  ->Arg(50)
  ->UseManualTime()
  ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_WorstCase, FilterNoDisplacement)
  ->ArgName("n")
  ->Arg(50)
  ->UseManualTime()
  ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_RandomWalk, Lattice)
  ->ArgNames({ "n", "step_tenths" })
  ->Args({ 256, 5 })
  ->Args({ 256, 20 })
  ->Iterations(400)
  ->UseManualTime()
  ->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_RandomWalk, Filter)
  ->ArgNames({ "n", "step_tenths" })
  ->Args({ 256, 5 })
  ->Args({ 256, 20 })
  ->Iterations(400)
  ->UseManualTime()
  ->Unit(benchmark::kMicrosecond);

BENCHMARK_TEMPLATE(BM_RandomWalk, FilterNoDisplacement)
  ->ArgNames({ "n", "step_tenths" })
  ->Args({ 256, 5 })
  ->Args({ 256, 20 })
  ->Iterations(400)
  ->UseManualTime()
  ->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
