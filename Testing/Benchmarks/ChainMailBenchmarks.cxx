// Google Benchmark programs for 3D ChainMail: the numerical core (vtkChainMailLattice) on
// n^3 float lattices, and the pipeline face (vtkChainMailFilter::MoveElement).
//
// Every benchmark times Move() calls only (manual timing, steady clock), each from a valid
// state: the worst case and the local moves alternate between two targets, the blocked move
// returns to rest (untimed) between trials. After the timed loop each benchmark checks the
// state against the limits (untimed) and fails when a link is violated.
//
// Counters (per repetition; --benchmark_repetitions gives their median):
//   moved          elements moved per Move() (mean over the timed moves)
//   min_moved      the fewest elements a timed Move() moved
//   ms_per_move    wall time per Move(), milliseconds
//   us_per_move    wall time per Move(), microseconds
//   ns_per_elem    wall time per Move() / number of elements in the grid
//   ns_per_moved   wall time per Move() / elements moved
//   attempts       propagation attempts per Move() (bisection steps of a blocked move)
//   fraction       fraction of the step a blocked move reached

#include "ChainMailBenchmarkCommon.h"
#include "vtkChainMailFilter.h"
#include "vtkChainMailLattice.h"

#include "vtkFloatArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkSmartPointer.h"
#include "vtkStructuredGrid.h"
#include "vtkUnsignedCharArray.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <limits>
#include <string>

namespace
{

// The limits of the worst case (also the defaults): soft tissue.
const double Compression[3] = { 0.8, 0.8, 0.8 };
const double Stretch[3] = { 1.2, 1.2, 1.2 };
const double Shear[3] = { 0.1, 0.1, 0.1 };

// One lattice is kept between benchmark runs (Google Benchmark calls a benchmark function
// once per repetition and per iteration-count trial; building 256^3 takes seconds). It is
// handed out at rest, without pins.
vtkChainMailLattice* GetLattice(int n, std::string& error)
{
  static int cachedN = 0;
  static vtkSmartPointer<vtkChainMailLattice> cached;
  if (n != cachedN || !cached)
  {
    cached = nullptr; // free the previous grid before building the next
    cachedN = 0;
    auto lattice = vtkSmartPointer<vtkChainMailLattice>::New();
    const int dims[3] = { n, n, n };
    if (!lattice->SetLimits(Compression, Stretch, Shear) ||
      !lattice->Initialize(dims, MakeGridPoints(n)))
    {
      error = lattice->GetLastError();
      return nullptr;
    }
    cached = lattice;
    cachedN = n;
  }
  cached->SetPinned(nullptr);
  cached->Reset();
  return cached;
}

void SetTimeCounters(benchmark::State& state, double seconds, double moves, double moved,
  double minMoved, double elements)
{
  state.counters["moved"] = moved / moves;
  state.counters["min_moved"] = minMoved;
  state.counters["ms_per_move"] = 1e3 * seconds / moves;
  state.counters["us_per_move"] = 1e6 * seconds / moves;
  state.counters["ns_per_elem"] = 1e9 * seconds / (moves * elements);
  state.counters["ns_per_moved"] = moved > 0 ? 1e9 * seconds / moved : 0.0;
  state.counters["elements"] = elements;
}

//------------------------------------------------------------------------------
// (a) Worst case: the corner element (0,0,0) alternates between +-n/2 along the diagonal,
// so every element moves on every move (checked: min_moved == n^3).
void BM_LatticeWorstCase(benchmark::State& state)
{
  const int n = static_cast<int>(state.range(0));
  std::string error;
  vtkChainMailLattice* lattice = GetLattice(n, error);
  if (!lattice)
  {
    state.SkipWithError(error.c_str());
    return;
  }
  const double a = 0.5 * n;
  const double targets[2][3] = { { a, a, a }, { -a, -a, -a } };
  // Two untimed moves: from rest into the alternation's steady pattern.
  lattice->Move(0, 0, 0, targets[0]);
  lattice->Move(0, 0, 0, targets[1]);

  const vtkIdType elements = lattice->GetNumberOfElements();
  double seconds = 0.0, moved = 0.0;
  vtkIdType minMoved = std::numeric_limits<vtkIdType>::max();
  int which = 0;
  for (auto _ : state)
  {
    const auto t0 = Clock::now();
    const double fraction = lattice->Move(0, 0, 0, targets[which]);
    const auto t1 = Clock::now();
    state.SetIterationTime(Seconds(t0, t1));
    seconds += Seconds(t0, t1);
    benchmark::DoNotOptimize(fraction);
    const vtkIdType m = lattice->GetLastMovedCount();
    moved += m;
    minMoved = std::min(minMoved, m);
    which ^= 1;
  }
  if (!CheckState(state, lattice))
  {
    return;
  }
  if (minMoved != elements)
  {
    state.SkipWithError(
      ("not every element moved: " + std::to_string(minMoved) + " of " + std::to_string(elements))
        .c_str());
    return;
  }
  SetTimeCounters(state, seconds, static_cast<double>(state.iterations()), moved,
    static_cast<double>(minMoved), static_cast<double>(elements));
  state.SetItemsProcessed(static_cast<int64_t>(moved));
}
BENCHMARK(BM_LatticeWorstCase)
  ->ArgName("n")
  ->Arg(16)
  ->Arg(32)
  ->Arg(50)
  ->Arg(64)
  ->Arg(100)
  ->Arg(128)
  ->Arg(192)
  ->UseManualTime()
  ->Unit(benchmark::kMillisecond);
// One 256^3 move takes tens of milliseconds: a fixed number of moves instead of a time.
BENCHMARK(BM_LatticeWorstCase)
  ->ArgName("n")
  ->Arg(256)
  ->Iterations(20)
  ->UseManualTime()
  ->Unit(benchmark::kMillisecond);

//------------------------------------------------------------------------------
// (b) Local moves: the centre element alternates between rest +- amp (in 1/100 of the
// spacing) along x; only the elements near it move.
void BM_LatticeLocal(benchmark::State& state)
{
  const int n = static_cast<int>(state.range(0));
  const double amp = 0.01 * static_cast<double>(state.range(1));
  std::string error;
  vtkChainMailLattice* lattice = GetLattice(n, error);
  if (!lattice)
  {
    state.SkipWithError(error.c_str());
    return;
  }
  const int c = n / 2;
  const double targets[2][3] = { { c + amp, double(c), double(c) },
    { c - amp, double(c), double(c) } };
  lattice->Move(c, c, c, targets[0]);
  lattice->Move(c, c, c, targets[1]);

  double seconds = 0.0, moved = 0.0;
  vtkIdType minMoved = std::numeric_limits<vtkIdType>::max();
  int which = 0;
  for (auto _ : state)
  {
    const auto t0 = Clock::now();
    const double fraction = lattice->Move(c, c, c, targets[which]);
    const auto t1 = Clock::now();
    state.SetIterationTime(Seconds(t0, t1));
    seconds += Seconds(t0, t1);
    benchmark::DoNotOptimize(fraction);
    const vtkIdType m = lattice->GetLastMovedCount();
    moved += m;
    minMoved = std::min(minMoved, m);
    which ^= 1;
  }
  if (!CheckState(state, lattice))
  {
    return;
  }
  SetTimeCounters(state, seconds, static_cast<double>(state.iterations()), moved,
    static_cast<double>(minMoved), static_cast<double>(lattice->GetNumberOfElements()));
  state.SetItemsProcessed(static_cast<int64_t>(moved));
}
void LocalArgs(benchmark::internal::Benchmark* b)
{
  b->ArgNames({ "n", "amp_pct" });
  // 0.8 of the spacing moves a few hundred elements; the others give the cost per moved
  // element (the slope) and per move (the intercept), and 128^3 shows the grid size does
  // not matter.
  for (int n : { 256, 128 })
  {
    for (int amp : { 30, 60, 80, 100, 150, 300 })
    {
      b->Args({ n, amp });
    }
  }
}
BENCHMARK(BM_LatticeLocal)->Apply(LocalArgs)->UseManualTime()->Unit(benchmark::kMicrosecond);

//------------------------------------------------------------------------------
// (c) A blocked move: the bottom face (k = 0) is pinned and the top centre element is
// dragged to below the bottom face; the move is blocked and bisected. The lattice returns
// to rest between trials (untimed), so every trial is the same blocked move.
void BM_LatticeBlocked(benchmark::State& state)
{
  const int n = static_cast<int>(state.range(0));
  std::string error;
  vtkChainMailLattice* lattice = GetLattice(n, error);
  if (!lattice)
  {
    state.SkipWithError(error.c_str());
    return;
  }
  vtkNew<vtkUnsignedCharArray> pins;
  pins->SetNumberOfTuples(lattice->GetNumberOfElements());
  pins->Fill(0);
  for (vtkIdType id = 0; id < static_cast<vtkIdType>(n) * n; ++id)
  {
    pins->SetValue(id, 1); // k = 0
  }
  if (!lattice->SetPinned(pins))
  {
    state.SkipWithError(lattice->GetLastError().c_str());
    return;
  }
  const int c = n / 2;
  const double target[3] = { double(c), double(c), -1.0 * n };

  double seconds = 0.0, moved = 0.0, attempts = 0.0, fraction = 0.0;
  vtkIdType minMoved = std::numeric_limits<vtkIdType>::max();
  for (auto _ : state)
  {
    const auto t0 = Clock::now();
    fraction = lattice->Move(c, c, n - 1, target);
    const auto t1 = Clock::now();
    state.SetIterationTime(Seconds(t0, t1));
    seconds += Seconds(t0, t1);
    const vtkIdType m = lattice->GetLastMovedCount();
    moved += m;
    minMoved = std::min(minMoved, m);
    attempts += lattice->GetLastAttemptCount();
    if (!(fraction > 0.0 && fraction < 1.0))
    {
      state.SkipWithError(
        ("the move was not blocked: fraction " + std::to_string(fraction)).c_str());
      return;
    }
    if (!CheckState(state, lattice))
    {
      return;
    }
    lattice->Reset();
  }
  const double moves = static_cast<double>(state.iterations());
  SetTimeCounters(state, seconds, moves, moved, static_cast<double>(minMoved),
    static_cast<double>(lattice->GetNumberOfElements()));
  state.counters["attempts"] = attempts / moves;
  state.counters["fraction"] = fraction;
}
BENCHMARK(BM_LatticeBlocked)->ArgName("n")->Arg(50)->UseManualTime()->Unit(benchmark::kMillisecond);

//------------------------------------------------------------------------------
// (d) The pipeline face: vtkChainMailFilter::MoveElement with the worst-case alternation.
// MoveElement brings the filter up to date first, so each call also writes the previous
// move's displacement (every element here). With update = 1 the output is brought up to
// date after each move too (an interactive frame: move, then show).
void BM_FilterMoveElement(benchmark::State& state)
{
  const int n = static_cast<int>(state.range(0));
  const bool update = state.range(1) != 0;
  vtkNew<vtkStructuredGrid> grid;
  grid->SetDimensions(n, n, n);
  grid->SetPoints(MakeGridPoints(n));
  vtkNew<vtkChainMailFilter> filter;
  filter->SetCompression(Compression);
  filter->SetStretch(Stretch);
  filter->SetShear(Shear);
  filter->SetInputData(grid);
  filter->Update();

  const double a = 0.5 * n;
  const double targets[2][3] = { { a, a, a }, { -a, -a, -a } };
  filter->MoveElement(0, 0, 0, targets[0]);
  filter->MoveElement(0, 0, 0, targets[1]);

  const double elements = static_cast<double>(n) * n * n;
  double seconds = 0.0, moved = 0.0;
  vtkIdType minMoved = std::numeric_limits<vtkIdType>::max();
  int which = 0;
  for (auto _ : state)
  {
    const auto t0 = Clock::now();
    const double fraction = filter->MoveElement(0, 0, 0, targets[which]);
    if (update)
    {
      filter->Update();
    }
    const auto t1 = Clock::now();
    state.SetIterationTime(Seconds(t0, t1));
    seconds += Seconds(t0, t1);
    benchmark::DoNotOptimize(fraction);
    const vtkIdType m = filter->GetLastMovedCount();
    moved += m;
    minMoved = std::min(minMoved, m);
    which ^= 1;
  }
  if (!CheckState(state, filter->GetLattice()))
  {
    return;
  }
  SetTimeCounters(state, seconds, static_cast<double>(state.iterations()), moved,
    static_cast<double>(minMoved), elements);
  state.SetItemsProcessed(static_cast<int64_t>(moved));
}
BENCHMARK(BM_FilterMoveElement)
  ->ArgNames({ "n", "update" })
  ->Args({ 50, 0 })
  ->Args({ 50, 1 })
  ->UseManualTime()
  ->Unit(benchmark::kMillisecond);
}

BENCHMARK_MAIN();
