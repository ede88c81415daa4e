// Benchmarks of the tissue mechanics (issue 3): the inhomogeneous general path, relaxation
// sweeps with vtkSMPTools, and the cost of collision checks. Each times the call it names
// only, from a valid state, and checks the limits after the timed loop.

#include "ChainMailBenchmarkCommon.h"
#include "vtkChainMailLattice.h"
#include "vtkChainMailTissueTable.h"

#include "vtkFloatArray.h"
#include "vtkImplicitBoolean.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkPoints.h"
#include "vtkQuadric.h"
#include "vtkSMPTools.h"
#include "vtkSmartPointer.h"
#include "vtkSphere.h"

#include <benchmark/benchmark.h>

#include <chrono>
#include <limits>
#include <string>

namespace
{

vtkSmartPointer<vtkChainMailLattice> UniformLattice(int n)
{
  auto lattice = vtkSmartPointer<vtkChainMailLattice>::New();
  const int dims[3] = { n, n, n };
  lattice->Initialize(dims, MakeGridPoints(n));
  return lattice;
}

// Worst-case alternating moves of the corner: every element moves every time.
template <typename Setup>
void WorstCaseMoves(benchmark::State& state, vtkChainMailLattice* lattice, int n, Setup&&)
{
  const double a = 0.5 * n;
  const double targets[2][3] = { { a, a, a }, { -a, -a, -a } };
  lattice->Move(0, 0, 0, targets[0]);
  lattice->Move(0, 0, 0, targets[1]);
  double seconds = 0.0, moved = 0.0, fractions = 0.0;
  int which = 0;
  for (auto _ : state)
  {
    const auto t0 = Clock::now();
    const double fraction = lattice->Move(0, 0, 0, targets[which]);
    const auto t1 = Clock::now();
    state.SetIterationTime(Seconds(t0, t1));
    seconds += Seconds(t0, t1);
    moved += lattice->GetLastMovedCount();
    fractions += fraction;
    which ^= 1;
  }
  if (!CheckState(state, lattice))
  {
    return;
  }
  const double moves = static_cast<double>(state.iterations());
  state.counters["ms_per_move"] = 1e3 * seconds / moves;
  state.counters["moved"] = moved / moves;
  state.counters["fraction"] = fractions / moves;
  state.counters["ns_per_moved"] = moved > 0 ? 1e9 * seconds / moved : 0.0;
}

//------------------------------------------------------------------------------
// Two tissues (halves along i: soft tissue 0.8/1.2/0.1 and fat 0.6/1.5/0.2): the general
// path, every element moving on every move.
void BM_TissueWorstCase(benchmark::State& state)
{
  const int n = static_cast<int>(state.range(0));
  auto lattice = UniformLattice(n);
  vtkNew<vtkChainMailTissueTable> table;
  vtkChainMailTissueTable::Tissue soft, fat;
  soft.Label = 1;
  fat.Label = 2;
  for (int a = 0; a < 3; ++a)
  {
    fat.Compression[a] = 0.6;
    fat.Stretch[a] = 1.5;
    fat.Shear[a] = 0.2;
  }
  table->SetTissue(soft);
  table->SetTissue(fat);
  vtkNew<vtkIntArray> labels;
  labels->SetNumberOfTuples(lattice->GetNumberOfElements());
  for (vtkIdType id = 0; id < lattice->GetNumberOfElements(); ++id)
  {
    labels->SetValue(id, (id % n) < n / 2 ? 1 : 2);
  }
  if (!lattice->SetMaterials(labels, table, nullptr) || lattice->IsUniform())
  {
    state.SkipWithError("could not set two tissues");
    return;
  }
  WorstCaseMoves(state, lattice, n, 0);
}
BENCHMARK(BM_TissueWorstCase)
  ->ArgName("n")
  ->Arg(32)
  ->Arg(50)
  ->Arg(64)
  ->UseManualTime()
  ->Unit(benchmark::kMillisecond);

//------------------------------------------------------------------------------
// One relaxation sweep over a fully deformed, fully elastic n^3 object (every element out
// of equilibrium, so the sweep covers the whole lattice), with 1 or 2 threads.
void BM_RelaxSweep(benchmark::State& state)
{
  const int n = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  vtkSMPTools::Initialize(threads);
  auto lattice = UniformLattice(n);
  lattice->SetRelaxationRate(0.5);
  const double target[3] = { 0.6 * n, 0.6 * n, 0.6 * n };
  lattice->Move(0, 0, 0, target);
  double seconds = 0.0;
  for (auto _ : state)
  {
    const auto t0 = Clock::now();
    const int sweeps = lattice->Relax(1, 0.0);
    const auto t1 = Clock::now();
    benchmark::DoNotOptimize(sweeps);
    state.SetIterationTime(Seconds(t0, t1));
    seconds += Seconds(t0, t1);
  }
  int region[6];
  lattice->GetRelaxationRegion(region);
  state.counters["region_elements"] = static_cast<double>(region[1] - region[0] + 1) *
    (region[3] - region[2] + 1) * (region[5] - region[4] + 1);
  state.counters["ms_per_sweep"] = 1e3 * seconds / static_cast<double>(state.iterations());
  state.counters["ns_per_elem"] =
    1e9 * seconds / (static_cast<double>(state.iterations()) * n * n * n);
  CheckState(state, lattice); // (no Initialize(0) here: TBB ignores a later, smaller count)
}
BENCHMARK(BM_RelaxSweep)
  ->ArgNames({ "n", "threads" })
  ->Args({ 64, 1 })
  ->Args({ 64, 2 })
  ->Args({ 128, 1 })
  ->Args({ 128, 2 })
  ->UseManualTime()
  ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RelaxSweep)
  ->ArgNames({ "n", "threads" })
  ->Args({ 256, 1 })
  ->Args({ 256, 2 })
  ->Iterations(5)
  ->UseManualTime()
  ->Unit(benchmark::kMillisecond);

// Sweeps after a local nudge on 256^3: the region grows by one layer a sweep from a few
// elements, so a sweep costs what the region holds, not what the lattice holds.
void BM_RelaxLocal(benchmark::State& state)
{
  const int n = 256;
  const int sweepsPerRun = static_cast<int>(state.range(0));
  static vtkSmartPointer<vtkChainMailLattice> lattice = UniformLattice(n);
  double seconds = 0.0, regionSum = 0.0;
  for (auto _ : state)
  {
    state.PauseTiming();
    lattice->Reset();
    const double nudge[3] = { n / 2 + 0.5, n / 2.0, n / 2.0 };
    lattice->Move(n / 2, n / 2, n / 2, nudge);
    state.ResumeTiming();
    const auto t0 = Clock::now();
    lattice->Relax(sweepsPerRun, 0.0, lattice->ElementId(n / 2, n / 2, n / 2));
    const auto t1 = Clock::now();
    state.SetIterationTime(Seconds(t0, t1));
    seconds += Seconds(t0, t1);
    int region[6];
    lattice->GetRelaxationRegion(region);
    regionSum += static_cast<double>(region[1] - region[0] + 1) * (region[3] - region[2] + 1) *
      (region[5] - region[4] + 1);
  }
  state.counters["us_per_sweep"] =
    1e6 * seconds / (static_cast<double>(state.iterations()) * sweepsPerRun);
  state.counters["final_region_elements"] = regionSum / static_cast<double>(state.iterations());
  CheckState(state, lattice);
}
BENCHMARK(BM_RelaxLocal)
  ->ArgName("sweeps")
  ->Arg(4)
  ->Arg(16)
  ->UseManualTime()
  ->Unit(benchmark::kMicrosecond);

//------------------------------------------------------------------------------
// The worst-case move of 50^3 with 10 obstacles around the object. kind 0: none (the
// baseline); 1: ten spheres out of the object's reach, culled by its reach bounds;
// 2: the same spheres, each wrapped in a vtkImplicitBoolean (culled through its parts);
// 3: ten vtkQuadric half-spaces far away (culled by interval bounds of the quadric);
// 4: the same half-spaces behind a function type the bounds do not know, which nothing can
// exclude, so every move records its moved list and evaluates every moved element against
// all ten.
// An implicit function of a type the reach bounds cannot see into (as a user's own subclass).
class OpaqueFunction : public vtkImplicitFunction
{
public:
  static OpaqueFunction* New()
  {
    auto* f = new OpaqueFunction;
    f->InitializeObjectBase();
    return f;
  }
  vtkTypeMacro(OpaqueFunction, vtkImplicitFunction);
  using vtkImplicitFunction::EvaluateFunction;
  double EvaluateFunction(double x[3]) override { return this->Inner->EvaluateFunction(x); }
  void EvaluateGradient(double x[3], double g[3]) override { this->Inner->EvaluateGradient(x, g); }
  vtkSmartPointer<vtkImplicitFunction> Inner;
};

void BM_CollisionWorstCase(benchmark::State& state)
{
  const int n = 50;
  const int kind = static_cast<int>(state.range(0));
  auto lattice = UniformLattice(n);
  for (int o = 0; kind > 0 && o < 10; ++o)
  {
    vtkNew<vtkSphere> sphere;
    sphere->SetCenter(-200.0 - 30.0 * o, 25.0, 25.0);
    sphere->SetRadius(10.0);
    vtkSmartPointer<vtkImplicitFunction> obstacle = sphere.Get();
    if (kind == 2)
    {
      auto wrapped = vtkSmartPointer<vtkImplicitBoolean>::New();
      wrapped->AddFunction(sphere);
      obstacle = wrapped;
    }
    else if (kind >= 3)
    {
      auto quadric = vtkSmartPointer<vtkQuadric>::New(); // f = x + 1000 + 10 o >= 0
      quadric->SetCoefficients(0, 0, 0, 0, 0, 0, 1, 0, 0, 1000.0 + 10.0 * o);
      obstacle = quadric;
      if (kind == 4)
      {
        auto opaque = vtkSmartPointer<OpaqueFunction>::New();
        opaque->Inner = quadric;
        obstacle = opaque;
      }
    }
    if (!lattice->AddObstacle(obstacle))
    {
      state.SkipWithError(lattice->GetLastError().c_str());
      return;
    }
  }
  WorstCaseMoves(state, lattice, n, 0);
}
BENCHMARK(BM_CollisionWorstCase)
  ->ArgName("obstacles")
  ->Arg(0)
  ->Arg(1)
  ->Arg(2)
  ->Arg(3)
  ->Arg(4)
  ->UseManualTime()
  ->Unit(benchmark::kMillisecond);
}
