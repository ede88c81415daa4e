// Benchmarks of the general path on scan-like objects (issue 10): drags on a synthetic head
// phantom (air, soft scalp, rigid skull shell, soft brain) at full resolution and stride 2,
// the uniform path against the general path per moved element in the same run, blocked moves,
// and the 20^3 two-tissue soak. Each times Move only, from a valid state, and checks the
// limits after the timed loop.

#include "ChainMailBenchmarkCommon.h"
#include "vtkChainMailFilter.h"
#include "vtkChainMailLattice.h"
#include "vtkChainMailTissueTable.h"

#include "vtkFloatArray.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkSmartPointer.h"
#include "vtkStructuredGrid.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <random>
#include <string>
#include <vector>

namespace
{
// This thread's CPU time: on a shared machine the wall clock also counts the time the
// thread waited for a core, which says nothing about the code. Both are reported.
double ThreadSeconds()
{
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

constexpr int SoftLabel = 1, BoneLabel = 3;

// The CT tissues: soft tissue 0.7/1.4/0.25, bone rigid.
vtkSmartPointer<vtkChainMailTissueTable> CtTable()
{
  auto table = vtkSmartPointer<vtkChainMailTissueTable>::New();
  vtkChainMailTissueTable::Tissue soft, bone;
  soft.Label = SoftLabel;
  bone.Label = BoneLabel;
  for (int a = 0; a < 3; ++a)
  {
    soft.Compression[a] = 0.7;
    soft.Stretch[a] = 1.4;
    soft.Shear[a] = 0.25;
    bone.Compression[a] = 1.0;
    bone.Stretch[a] = 1.0;
    bone.Shear[a] = 0.0;
  }
  table->SetTissue(soft);
  table->SetTissue(bone);
  return table;
}

struct Phantom
{
  int Dims[3];
  vtkSmartPointer<vtkPoints> Points;
  vtkNew<vtkIntArray> Labels;
};

// The head phantom: 256 x 256 x 108 voxels of 0.96 x 0.96 x 1.5 mm (every `stride`-th kept),
// an ellipsoidal head (semi-axes 100, 115, 75 mm) of 5 mm scalp, 6 mm rigid skull and brain.
void MakeHeadPhantom(Phantom& ph, int stride)
{
  const int full[3] = { 256, 256, 108 };
  const double spacing[3] = { 0.96, 0.96, 1.5 };
  for (int a = 0; a < 3; ++a)
  {
    ph.Dims[a] = (full[a] + stride - 1) / stride;
  }
  const vtkIdType n = static_cast<vtkIdType>(ph.Dims[0]) * ph.Dims[1] * ph.Dims[2];
  ph.Points = vtkSmartPointer<vtkPoints>::New();
  ph.Points->SetDataTypeToFloat();
  ph.Points->SetNumberOfPoints(n);
  ph.Labels->SetNumberOfTuples(n);
  float* x = static_cast<vtkFloatArray*>(ph.Points->GetData())->GetPointer(0);
  const double semi[3] = { 100.0, 115.0, 75.0 };
  vtkIdType id = 0;
  for (int k = 0; k < ph.Dims[2]; ++k)
  {
    for (int j = 0; j < ph.Dims[1]; ++j)
    {
      for (int i = 0; i < ph.Dims[0]; ++i, ++id)
      {
        const int v[3] = { i * stride, j * stride, k * stride };
        double p[3], r2 = 0.0;
        for (int a = 0; a < 3; ++a)
        {
          p[a] = v[a] * spacing[a];
          x[3 * id + a] = static_cast<float>(p[a]);
          const double q = (p[a] - 0.5 * (full[a] - 1) * spacing[a]) / semi[a];
          r2 += q * q;
        }
        // Depth below the outer surface, in mm, along the ellipsoid's scale (about 100 mm).
        const double depth = (1.0 - std::sqrt(r2)) * 100.0;
        int label = 0;
        if (depth >= 0.0)
        {
          label = depth < 5.0 ? SoftLabel : (depth < 11.0 ? BoneLabel : SoftLabel);
        }
        ph.Labels->SetValue(id, label);
      }
    }
  }
}

// Resident set size of this process in bytes (/proc/self/status VmRSS), -1 if unknown.
double ResidentBytes()
{
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
  {
    if (line.compare(0, 6, "VmRSS:") == 0)
    {
      return 1024.0 * std::strtod(line.c_str() + 6, nullptr);
    }
  }
  return -1.0;
}

// The drag: 16 steps of 0.5 mm of the outermost soft element of the middle row
// (smallest i), outward (-x).
void BM_HeadPhantomDrag(benchmark::State& state)
{
  const int stride = static_cast<int>(state.range(0));
  Phantom ph;
  MakeHeadPhantom(ph, stride);
  const double before = ResidentBytes();
  vtkNew<vtkChainMailLattice> lattice;
  if (!lattice->Initialize(ph.Dims, ph.Points, ph.Labels, CtTable(), nullptr))
  {
    state.SkipWithError(lattice->GetLastError().c_str());
    return;
  }
  const int j = ph.Dims[1] / 2, k = ph.Dims[2] / 2;
  int gi = 0;
  while (gi < ph.Dims[0] && ph.Labels->GetValue(lattice->ElementId(gi, j, k)) == 0)
  {
    ++gi;
  }
  double seconds = 0.0, worst = 0.0, moved = 0.0, cpu = 0.0, cpuWorst = 0.0;
  double firstCpu = 0.0, firstCpuWorst = 0.0; // the first drag: no distances kept yet
  int steps = 0;
  for (auto _ : state)
  {
    state.PauseTiming();
    lattice->Reset();
    double x[3];
    lattice->GetPoints()->GetPoint(lattice->ElementId(gi, j, k), x);
    state.ResumeTiming();
    double dragSeconds = 0.0;
    for (int s = 0; s < 16; ++s)
    {
      x[0] -= 0.5;
      const double c0 = ThreadSeconds();
      const auto t0 = Clock::now();
      lattice->Move(gi, j, k, x);
      const auto t1 = Clock::now();
      const double dc = ThreadSeconds() - c0;
      cpu += dc;
      cpuWorst = std::max(cpuWorst, dc);
      if (steps < 16)
      {
        firstCpu += dc;
        firstCpuWorst = std::max(firstCpuWorst, dc);
      }
      const double dt = Seconds(t0, t1);
      dragSeconds += dt;
      worst = std::max(worst, dt);
      moved += lattice->GetLastMovedCount();
      ++steps;
    }
    state.SetIterationTime(dragSeconds);
    seconds += dragSeconds;
  }
  if (!CheckState(state, lattice))
  {
    return;
  }
  // What the lattice adds to its input (rest points and labels, which it does not copy),
  // after the drags: state, materials, the general path's arrays, the touched undo log.
  const double elements = static_cast<double>(lattice->GetNumberOfElements());
  state.counters["lattice_bytes_per_element"] = (ResidentBytes() - before) / elements;
  state.counters["elements"] = elements;
  state.counters["ms_per_step"] = 1e3 * seconds / steps;
  state.counters["max_ms_step"] = 1e3 * worst;
  state.counters["cpu_ms_per_step"] = 1e3 * cpu / steps;
  state.counters["cpu_max_ms_step"] = 1e3 * cpuWorst;
  // The second drag starts from the first one's distances (the same element and direction).
  state.counters["first_cpu_ms_per_step"] = 1e3 * firstCpu / std::min(steps, 16);
  state.counters["first_cpu_max_ms_step"] = 1e3 * firstCpuWorst;
  state.counters["moved_per_step"] = moved / steps;
  state.counters["ns_per_moved"] = moved > 0 ? 1e9 * seconds / moved : 0.0;
}
BENCHMARK(BM_HeadPhantomDrag)
  ->ArgName("stride")
  ->Arg(2)
  ->Arg(1)
  ->Iterations(2)
  ->UseManualTime()
  ->Unit(benchmark::kMillisecond);

// Uniform against general per moved element, the same corner alternation on n^3 (every
// element moves): uniform limits (fast path), then the same limits with one rigid inclusion
// and a hole (general path), n = 64.
void CornerAlternation(benchmark::State& state, vtkChainMailLattice* lattice, int n)
{
  const double a = 0.5 * n;
  const double targets[2][3] = { { a, a, a }, { -a, -a, -a } };
  lattice->Move(0, 0, 0, targets[0]);
  lattice->Move(0, 0, 0, targets[1]);
  double seconds = 0.0, moved = 0.0, cpu = 0.0;
  int which = 0;
  for (auto _ : state)
  {
    const double c0 = ThreadSeconds();
    const auto t0 = Clock::now();
    lattice->Move(0, 0, 0, targets[which]);
    const auto t1 = Clock::now();
    cpu += ThreadSeconds() - c0;
    state.SetIterationTime(Seconds(t0, t1));
    seconds += Seconds(t0, t1);
    moved += lattice->GetLastMovedCount();
    which ^= 1;
  }
  if (!CheckState(state, lattice))
  {
    return;
  }
  state.counters["moved"] = moved / state.iterations();
  state.counters["ns_per_moved"] = moved > 0 ? 1e9 * seconds / moved : 0.0;
  state.counters["cpu_ns_per_moved"] = moved > 0 ? 1e9 * cpu / moved : 0.0;
}

void BM_PerMovedUniform(benchmark::State& state)
{
  const int n = static_cast<int>(state.range(0));
  vtkNew<vtkChainMailLattice> lattice;
  const int dims[3] = { n, n, n };
  lattice->Initialize(dims, MakeGridPoints(n));
  const double c[3] = { 0.7, 0.7, 0.7 }, s[3] = { 1.4, 1.4, 1.4 }, h[3] = { 0.25, 0.25, 0.25 };
  lattice->SetLimits(c, s, h);
  CornerAlternation(state, lattice, n);
}
BENCHMARK(BM_PerMovedUniform)
  ->ArgName("n")
  ->Arg(64)
  ->UseManualTime()
  ->Unit(benchmark::kMillisecond);

void BM_PerMovedGeneral(benchmark::State& state)
{
  const int n = static_cast<int>(state.range(0));
  vtkNew<vtkChainMailLattice> lattice;
  const int dims[3] = { n, n, n };
  vtkNew<vtkIntArray> labels;
  labels->SetNumberOfTuples(static_cast<vtkIdType>(n) * n * n);
  vtkIdType id = 0;
  for (int k = 0; k < n; ++k)
  {
    for (int j = 0; j < n; ++j)
    {
      for (int i = 0; i < n; ++i, ++id)
      {
        const bool hole = std::abs(i - 3 * n / 4) < n / 8 && std::abs(j - n / 4) < n / 8;
        const bool rigid =
          std::abs(i - n / 2) < n / 6 && std::abs(j - n / 2) < n / 6 && std::abs(k - n / 2) < n / 6;
        labels->SetValue(id, hole ? 0 : (rigid ? BoneLabel : SoftLabel));
      }
    }
  }
  if (!lattice->Initialize(dims, MakeGridPoints(n), labels, CtTable(), nullptr))
  {
    state.SkipWithError(lattice->GetLastError().c_str());
    return;
  }
  CornerAlternation(state, lattice, n);
}
BENCHMARK(BM_PerMovedGeneral)
  ->ArgName("n")
  ->Arg(64)
  ->UseManualTime()
  ->Unit(benchmark::kMillisecond);

// The soak: a 20^3 object of random soft (0.8/1.2/0.1) and firm (0.9/1.1/0.05)
// voxels inside walls 1 unit off its faces, random drags of random elements (up to 3 units),
// relaxing 4 sweeps after each. Reports the mean and the worst move.
void BM_TwoTissueSoak(benchmark::State& state)
{
  const int n = 20;
  vtkNew<vtkChainMailLattice> lattice;
  const int dims[3] = { n, n, n };
  vtkNew<vtkChainMailTissueTable> table;
  vtkChainMailTissueTable::Tissue soft, firm;
  soft.Label = 1;
  firm.Label = 2;
  for (int a = 0; a < 3; ++a)
  {
    soft.Compression[a] = 0.8;
    soft.Stretch[a] = 1.2;
    soft.Shear[a] = 0.1;
    firm.Compression[a] = 0.9;
    firm.Stretch[a] = 1.1;
    firm.Shear[a] = 0.05;
  }
  table->SetTissue(soft);
  table->SetTissue(firm);
  std::mt19937 rng(10);
  vtkNew<vtkIntArray> labels;
  labels->SetNumberOfTuples(n * n * n);
  for (vtkIdType id = 0; id < n * n * n; ++id)
  {
    labels->SetValue(id, 1 + static_cast<int>(rng() % 2));
  }
  if (!lattice->Initialize(dims, MakeGridPoints(n), labels, table, nullptr))
  {
    state.SkipWithError(lattice->GetLastError().c_str());
    return;
  }
  const double walls[6] = { -1, n, -1, n, -1, n };
  lattice->SetWalls(walls);
  std::uniform_int_distribution<int> cell(0, n - 1);
  std::uniform_real_distribution<double> delta(-3.0, 3.0);
  double seconds = 0.0, worst = 0.0, attempts = 0.0, cpu = 0.0, cpuWorst = 0.0;
  double blockedCpu = 0.0, freeCpu = 0.0;
  int blocked = 0;
  std::vector<double> times;
  for (auto _ : state)
  {
    const int i = cell(rng), j = cell(rng), k = cell(rng);
    double x[3];
    lattice->GetPoints()->GetPoint(lattice->ElementId(i, j, k), x);
    for (double& c : x)
    {
      c += delta(rng);
    }
    const double c0 = ThreadSeconds();
    const auto t0 = Clock::now();
    const double fraction = lattice->Move(i, j, k, x);
    const auto t1 = Clock::now();
    const double dc = ThreadSeconds() - c0;
    cpu += dc;
    cpuWorst = std::max(cpuWorst, dc);
    times.push_back(dc);
    (fraction < 1.0 ? blockedCpu : freeCpu) += dc;
    blocked += fraction < 1.0;
    state.SetIterationTime(Seconds(t0, t1));
    seconds += Seconds(t0, t1);
    worst = std::max(worst, Seconds(t0, t1));
    attempts += lattice->GetLastAttemptCount();
    state.PauseTiming();
    lattice->Relax(4, 1e-6, -1);
    state.ResumeTiming();
  }
  if (!CheckState(state, lattice))
  {
    return;
  }
  const double moves = static_cast<double>(state.iterations());
  std::sort(times.begin(), times.end());
  state.counters["ms_per_move"] = 1e3 * seconds / moves;
  state.counters["max_ms_move"] = 1e3 * worst;
  state.counters["cpu_ms_per_move"] = 1e3 * cpu / moves;
  state.counters["cpu_max_ms_move"] = 1e3 * cpuWorst;
  state.counters["cpu_p99_ms_move"] = 1e3 * times[static_cast<size_t>(0.99 * (times.size() - 1))];
  state.counters["blocked"] = blocked / moves;
  state.counters["cpu_ms_blocked"] = blocked ? 1e3 * blockedCpu / blocked : 0.0;
  state.counters["cpu_ms_free"] = blocked < moves ? 1e3 * freeCpu / (moves - blocked) : 0.0;
  state.counters["attempts"] = attempts / moves;
}
BENCHMARK(BM_TwoTissueSoak)->Iterations(3000)->UseManualTime()->Unit(benchmark::kMillisecond);

// Issue 14: the same head with its skull anchored (the table's "anchored"), dragged through
// the filter as an application does (MoveElement + Update) at full resolution: the scalp stops
// against the skull instead of dragging it along. 16 steps of 0.5 mm outward per iteration.
void BM_AnchoredSkullScalpDrag(benchmark::State& state)
{
  const int stride = static_cast<int>(state.range(0));
  Phantom ph;
  MakeHeadPhantom(ph, stride);
  auto grid = vtkSmartPointer<vtkStructuredGrid>::New();
  grid->SetDimensions(ph.Dims);
  grid->SetPoints(ph.Points);
  ph.Labels->SetName("Label");
  grid->GetPointData()->AddArray(ph.Labels);
  vtkSmartPointer<vtkChainMailTissueTable> table = CtTable();
  vtkChainMailTissueTable::Tissue bone = *table->FindTissue(BoneLabel);
  bone.Anchored = true;
  table->SetTissue(bone);
  vtkNew<vtkChainMailFilter> filter;
  filter->SetInputData(grid);
  filter->SetLabelArrayName("Label");
  filter->SetTissueTable(table);
  filter->Update();
  vtkChainMailLattice* lattice = filter->GetLattice();
  if (!lattice->IsInitialized() || filter->GetNumberOfPinned() == 0)
  {
    state.SkipWithError(("no anchored skull: " + filter->GetLastError()).c_str());
    return;
  }
  const int j = ph.Dims[1] / 2, k = ph.Dims[2] / 2;
  int gi = 0;
  while (gi < ph.Dims[0] && ph.Labels->GetValue(lattice->ElementId(gi, j, k)) == 0)
  {
    ++gi;
  }
  double seconds = 0.0, worst = 0.0, cpu = 0.0, cpuWorst = 0.0, moved = 0.0, reached = 0.0;
  int steps = 0;
  for (auto _ : state)
  {
    state.PauseTiming();
    filter->Reset();
    filter->Update();
    double x[3];
    lattice->GetPoints()->GetPoint(lattice->ElementId(gi, j, k), x);
    const double startX = x[0];
    state.ResumeTiming();
    double dragSeconds = 0.0;
    for (int s = 1; s <= 16; ++s, ++steps)
    {
      const double target[3] = { startX - 0.5 * s, x[1], x[2] };
      const auto wall0 = Clock::now();
      const double cpu0 = ThreadSeconds();
      filter->MoveElement(gi, j, k, target);
      filter->Update(); // what a view pulls
      const double stepCpu = ThreadSeconds() - cpu0, stepWall = Seconds(wall0, Clock::now());
      cpu += stepCpu;
      dragSeconds += stepWall;
      cpuWorst = std::max(cpuWorst, stepCpu);
      worst = std::max(worst, stepWall);
      moved += lattice->GetLastMovedCount();
    }
    state.SetIterationTime(dragSeconds);
    seconds += dragSeconds;
    double end[3];
    lattice->GetPoints()->GetPoint(lattice->ElementId(gi, j, k), end);
    reached = startX - end[0];
  }
  if (!CheckState(state, lattice))
  {
    return;
  }
  state.counters["elements"] = static_cast<double>(lattice->GetNumberOfElements());
  state.counters["pinned"] = static_cast<double>(filter->GetNumberOfPinned());
  state.counters["ms_per_step"] = 1e3 * seconds / steps;
  state.counters["max_ms_step"] = 1e3 * worst;
  state.counters["cpu_ms_per_step"] = 1e3 * cpu / steps;
  state.counters["cpu_max_ms_step"] = 1e3 * cpuWorst;
  state.counters["moved_per_step"] = moved / steps;
  state.counters["scalp_mm"] = reached; // how far the scalp went before the skull held it
}
BENCHMARK(BM_AnchoredSkullScalpDrag)
  ->ArgName("stride")
  ->Arg(1)
  ->Arg(2)
  ->Iterations(4)
  ->UseManualTime()
  ->Unit(benchmark::kMillisecond);
}
