// A mouse move through vtkChainMailSession, as the viewer makes it: DragTo() = the ChainMail
// move (+ the filter's displacement update) and the deformed image's incremental update
// (what the slice views show). Reported per move: deform_ms, slice_ms (counters; the
// iteration time is their sum), moved elements and recomputed voxels. Geometry and render
// are the Qt layer's (ChainMailViewer's benchmark).
//
// Datasets: the MR head of insighttoolkit5-examples with its k-means labels (the viewer's
// default, 128x128x62) and a 256x256x108 CT-like head phantom (air, soft scalp, a rigid
// skull shell, soft brain; CT-preset labels), each at stride 1 and 2.
//
//   chainmail_session_benchmark [--benchmark_filter=...]
#include "vtkChainMailDeformedImage.h"
#include "vtkChainMailFilter.h"
#include "vtkChainMailLattice.h"
#include "vtkChainMailScanWriter.h"
#include "vtkChainMailSession.h"
#include "vtkChainMailSessionTask.h"
#include "vtkChainMailTissueTable.h"
#include "vtkChainMailUndoHistory.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkShortArray.h"
#include "vtkSmartPointer.h"
#include "vtkStructuredGrid.h"
#include "vtkUnsignedCharArray.h"

#include <benchmark/benchmark.h>
#include <chrono>
#include <ctime>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <unistd.h>

namespace
{
namespace fs = std::filesystem;

std::string Folder()
{
  static const std::string dir = []()
  {
    const fs::path d =
      fs::temp_directory_path() / ("chainmail-session-bench-" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d.string();
  }();
  return dir;
}

// The CT head phantom: HU values, an ellipsoidal head of soft scalp (40 HU), a skull shell
// (700 HU) and brain (30 HU) in air (-1000 HU). Labels by the CT preset: soft 2, bone 3.
void WriteHeadPhantom(const std::string& scan, const std::string& labels)
{
  const int dims[3] = { 256, 256, 108 };
  vtkNew<vtkImageData> ct;
  ct->SetDimensions(dims);
  ct->SetSpacing(0.8, 0.8, 1.6);
  vtkNew<vtkShortArray> hu;
  hu->SetName("Scalars");
  hu->SetNumberOfTuples(vtkIdType(dims[0]) * dims[1] * dims[2]);
  vtkNew<vtkImageData> lab;
  lab->SetDimensions(dims);
  lab->SetSpacing(0.8, 0.8, 1.6);
  vtkNew<vtkUnsignedCharArray> l;
  l->SetName("Label");
  l->SetNumberOfTuples(hu->GetNumberOfTuples());
  vtkIdType id = 0;
  for (int k = 0; k < dims[2]; ++k)
  {
    for (int j = 0; j < dims[1]; ++j)
    {
      for (int i = 0; i < dims[0]; ++i, ++id)
      {
        const double x = (i - 127.5) / 112.0, y = (j - 127.5) / 120.0, z = (k - 53.5) / 50.0;
        const double r = std::sqrt(x * x + y * y + z * z);
        short v = -1000;
        unsigned char label = 0;
        if (r <= 1.0)
        {
          v = r > 0.93 ? 40 : (r > 0.85 ? 700 : 30);
          label = r > 0.85 && r <= 0.93 ? 3 : 2;
        }
        hu->SetValue(id, v);
        l->SetValue(id, label);
      }
    }
  }
  ct->GetPointData()->SetScalars(hu);
  lab->GetPointData()->SetScalars(l);
  const std::pair<vtkImageData*, std::string> files[] = { { ct, scan }, { lab, labels } };
  for (const auto& [image, path] : files)
  {
    vtkNew<vtkChainMailScanWriter> w;
    w->SetInputData(image);
    w->SetFileName(path.c_str());
    w->Write();
    if (!w->GetLastError().empty())
    {
      throw std::runtime_error(w->GetLastError());
    }
  }
}

// CPU time of this thread (the machine is shared: wall time includes waiting).
double ThreadCPUMs()
{
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * double(t.tv_sec) + 1e-6 * double(t.tv_nsec);
}

// One built session per (dataset, stride), kept across benchmark repetitions.
vtkChainMailSession* SessionFor(const std::string& dataset, int stride, std::string& why)
{
  static std::map<std::string, vtkSmartPointer<vtkChainMailSession>> cache;
  const std::string key = dataset + "/" + std::to_string(stride);
  auto it = cache.find(key);
  if (it != cache.end())
  {
    return it->second;
  }
  // One object at a time: the stride-1 CT head alone takes a few GB.
  cache.clear();
  auto s = vtkSmartPointer<vtkChainMailSession>::New();
  vtkChainMailSession::BuildSettings b;
  b.Stride[0] = b.Stride[1] = b.Stride[2] = stride;
  b.CropToLabels = true;
  s->SetBuildSettings(b);
  if (dataset == "mrhead")
  {
    if (!s->LoadDefaultDataset(stride))
    {
      why = s->GetLastError();
      return nullptr;
    }
  }
  else
  {
    const std::string scan = Folder() + "/head_ct.nii.gz",
                      labels = Folder() + "/head_labels.nii.gz";
    if (!fs::exists(scan))
    {
      WriteHeadPhantom(scan, labels);
    }
    vtkNew<vtkChainMailTissueTable> table;
    vtkChainMailTissueTable::Tissue soft, bone;
    soft.Label = 2;
    soft.Name = "soft tissue";
    bone.Label = 3;
    bone.Name = "skull";
    for (int a = 0; a < 3; ++a)
    {
      soft.Compression[a] = 0.85;
      soft.Stretch[a] = 1.15;
      soft.Shear[a] = 0.08;
      bone.Compression[a] = bone.Stretch[a] = 1.0;
      bone.Shear[a] = 0.0;
    }
    table->SetTissue(soft);
    table->SetTissue(bone);
    const std::string tissues = Folder() + "/head.json";
    table->WriteJSON(tissues);
    if (!s->LoadScan(scan) || !s->LoadLabels(labels) || !s->LoadTissueTable(tissues) ||
      !s->BuildObject())
    {
      why = s->GetLastError();
      return nullptr;
    }
  }
  cache[key] = s;
  return s;
}

// A mouse drag: the grabbed element (the topmost element of `label` in the grid's middle
// column: skin on the MR head, scalp on the CT head) follows a circle of radius `radius`
// (world units), 0.25 rad per DragTo (one mouse event).
// With `slices`, the session's deformed image computes only the three planes through the
// grabbed element (SetSliceIndices, as the viewer's slice views); otherwise the whole volume.
// The deformed image is updated here, after DragTo, to time it in CPU time too.
void BM_SessionMove(benchmark::State& state, const std::string& dataset, int stride, int label,
  double radius, bool slices)
{
  std::string why;
  vtkChainMailSession* s = SessionFor(dataset, stride, why);
  if (!s)
  {
    state.SkipWithError(why.c_str());
    return;
  }
  // Every variant drags from rest, so that the whole-volume and the slice runs compare.
  s->ResetToRest();
  int dims[3];
  s->GetDimensions(dims);
  vtkChainMailLattice* lattice = s->GetFilter()->GetLattice();
  vtkDataArray* labels = s->GetRestGrid()->GetPointData()->GetArray("Label");
  int grab[3] = { dims[0] / 2, dims[1] / 2, -1 };
  for (int k = dims[2] - 1; k >= 0 && grab[2] < 0; --k)
  {
    if (labels->GetComponent(lattice->ElementId(grab[0], grab[1], k), 0) == label)
    {
      grab[2] = k;
    }
  }
  if (grab[2] < 0 || !s->BeginDrag(grab[0], grab[1], grab[2]))
  {
    state.SkipWithError("no element to grab");
    return;
  }
  double x0[3];
  lattice->GetPoints()->GetPoint(lattice->ElementId(grab[0], grab[1], grab[2]), x0);
  vtkChainMailDeformedImage* image = s->GetDeformedImage();
  image->Update();
  if (slices)
  {
    double ijk[3];
    image->GetOutput()->TransformPhysicalPointToContinuousIndex(x0, ijk);
    s->SetSliceIndices(static_cast<int>(std::lround(ijk[0])), static_cast<int>(std::lround(ijk[1])),
      static_cast<int>(std::lround(ijk[2])));
  }
  else
  {
    s->ClearSliceIndices();
  }
  s->UpdateDeformedImageOff();
  image->Update();
  double deform = 0.0, slice = 0.0, sliceCPU = 0.0, moved = 0.0, voxels = 0.0;
  long n = 0;
  for (auto _ : state)
  {
    const double a = 0.25 * (n + 1);
    const double f = s->DragTo(x0[0] + radius * (std::cos(a) - 1.0), x0[1] + radius * std::sin(a),
      x0[2] + 0.5 * radius * std::sin(0.5 * a));
    if (f < 0.0)
    {
      state.SkipWithError(s->GetLastError().c_str());
      break;
    }
    const auto& st = s->GetLastMoveStatistics();
    const auto wall = std::chrono::steady_clock::now();
    const double cpu = ThreadCPUMs();
    image->Update();
    sliceCPU += ThreadCPUMs() - cpu;
    slice +=
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wall).count();
    deform += st.DeformationMs;
    moved += double(st.MovedCount);
    voxels += double(image->GetLastUpdatedVoxels());
    ++n;
  }
  s->EndDrag();
  s->ClearSliceIndices();
  image->Update(); // the rest of the volume, untimed
  s->UpdateDeformedImageOn();
  if (n > 0)
  {
    state.counters["deform_ms"] = deform / n;
    state.counters["slice_ms"] = slice / n;
    state.counters["slice_cpu_ms"] = sliceCPU / n;
    state.counters["deformed_cells"] = double(image->GetNumberOfDeformedCells());
    state.counters["moved"] = moved / n;
    state.counters["voxels"] = voxels / n;
    state.counters["elements"] = double(s->GetNumberOfElements());
  }
}

// The GUI-thread cost of the undo machinery around one drag: EndDrag() (the difference from
// the recorded state, O(elements)), Undo() and Redo() (SetState of the changed elements,
// the limit check, the displacement and, unless off, the deformed image).
void BM_SessionUndo(benchmark::State& state, const std::string& dataset, int stride, int label)
{
  std::string why;
  vtkChainMailSession* s = SessionFor(dataset, stride, why);
  if (!s)
  {
    state.SkipWithError(why.c_str());
    return;
  }
  s->UpdateDeformedImageOff(); // the deformed image is measured by SessionMove
  int dims[3];
  s->GetDimensions(dims);
  vtkChainMailLattice* lattice = s->GetFilter()->GetLattice();
  vtkDataArray* labels = s->GetRestGrid()->GetPointData()->GetArray("Label");
  int grab[3] = { dims[0] / 2, dims[1] / 2, -1 };
  for (int k = dims[2] - 1; k >= 0 && grab[2] < 0; --k)
  {
    if (labels->GetComponent(lattice->ElementId(grab[0], grab[1], k), 0) == label)
    {
      grab[2] = k;
    }
  }
  double x0[3];
  lattice->GetPoints()->GetPoint(lattice->ElementId(grab[0], grab[1], grab[2]), x0);
  using Clock = std::chrono::steady_clock;
  auto ms = [](Clock::time_point a, Clock::time_point b)
  { return std::chrono::duration<double, std::milli>(b - a).count(); };
  double end = 0, undo = 0, redo = 0, changed = 0;
  long n = 0;
  for (auto _ : state)
  {
    s->BeginDrag(grab[0], grab[1], grab[2]);
    s->DragTo(x0[0] + 1.0, x0[1], x0[2]);
    const auto t0 = Clock::now();
    s->EndDrag();
    const auto t1 = Clock::now();
    changed += double(s->GetHistory()->GetUndoRecords().back().Ids.size());
    s->Undo();
    const auto t2 = Clock::now();
    s->Redo();
    const auto t3 = Clock::now();
    s->Undo(); // back to the start for the next iteration
    end += ms(t0, t1);
    undo += ms(t1, t2);
    redo += ms(t2, t3);
    ++n;
  }
  s->UpdateDeformedImageOn();
  if (n > 0)
  {
    state.counters["enddrag_ms"] = end / n;
    state.counters["undo_ms"] = undo / n;
    state.counters["redo_ms"] = redo / n;
    state.counters["changed"] = changed / n;
    state.counters["elements"] = double(s->GetNumberOfElements());
  }
}

// Building the object as the viewer does: the task's Run() (worker thread: grid, lattice,
// full deformed image) and its Commit() (GUI thread: what the event loop waits for).
void BM_SessionBuild(benchmark::State& state, const std::string& dataset, int stride)
{
  std::string why;
  vtkChainMailSession* s = SessionFor(dataset, stride, why);
  if (!s)
  {
    state.SkipWithError(why.c_str());
    return;
  }
  using Clock = std::chrono::steady_clock;
  auto ms = [](Clock::time_point a, Clock::time_point b)
  { return std::chrono::duration<double, std::milli>(b - a).count(); };
  double run = 0, commit = 0;
  long n = 0;
  for (auto _ : state)
  {
    vtkSmartPointer<vtkChainMailSessionTask> task;
    task.TakeReference(s->NewBuildTask());
    const auto t0 = Clock::now();
    const bool ok = task->Run();
    const auto t1 = Clock::now();
    if (!ok || !s->Commit(task))
    {
      state.SkipWithError(task->GetError().c_str());
      break;
    }
    const auto t2 = Clock::now();
    run += ms(t0, t1);
    commit += ms(t1, t2);
    ++n;
  }
  if (n > 0)
  {
    state.counters["run_ms"] = run / n;
    state.counters["commit_ms"] = commit / n;
    state.counters["elements"] = double(s->GetNumberOfElements());
  }
}

void Register()
{
  const struct
  {
    const char* Dataset;
    int Stride;
    int Label;     // of the grabbed element
    double Radius; // mm
  } cases[] = { { "mrhead", 2, 5, 3.0 }, { "mrhead", 1, 5, 3.0 }, { "cthead", 2, 2, 0.5 },
    { "cthead", 1, 2, 0.5 } };
  for (const auto& c : cases)
  {
    // A tiny drag (0.05 mm): the fixed cost of a move and of the slice update.
    benchmark::RegisterBenchmark(
      (std::string("SessionSmallMove/") + c.Dataset + "/stride:" + std::to_string(c.Stride))
        .c_str(),
      [=](benchmark::State& state)
      { BM_SessionMove(state, c.Dataset, c.Stride, c.Label, 0.05, false); })
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime()
      ->MinTime(0.5);
    benchmark::RegisterBenchmark(
      (std::string("SessionSmallMoveSlices/") + c.Dataset + "/stride:" + std::to_string(c.Stride))
        .c_str(),
      [=](benchmark::State& state)
      { BM_SessionMove(state, c.Dataset, c.Stride, c.Label, 0.05, true); })
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime()
      ->MinTime(0.5);
    const std::string name =
      std::string("SessionMove/") + c.Dataset + "/stride:" + std::to_string(c.Stride);
    const std::string dataset = c.Dataset;
    const int stride = c.Stride;
    const int label = c.Label;
    const double radius = c.Radius;
    benchmark::RegisterBenchmark(name.c_str(),
      [=](benchmark::State& state)
      { BM_SessionMove(state, dataset, stride, label, radius, false); })
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime()
      ->Iterations(16); // the same drag in both variants
    benchmark::RegisterBenchmark(
      (std::string("SessionMoveSlices/") + c.Dataset + "/stride:" + std::to_string(c.Stride))
        .c_str(),
      [=](benchmark::State& state) { BM_SessionMove(state, dataset, stride, label, radius, true); })
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime()
      ->Iterations(16); // the same drag in both variants
    benchmark::RegisterBenchmark(
      (std::string("SessionBuild/") + c.Dataset + "/stride:" + std::to_string(c.Stride)).c_str(),
      [=](benchmark::State& state) { BM_SessionBuild(state, dataset, stride); })
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime()
      ->MinTime(0.1);
    benchmark::RegisterBenchmark(
      (std::string("SessionUndo/") + c.Dataset + "/stride:" + std::to_string(c.Stride)).c_str(),
      [=](benchmark::State& state) { BM_SessionUndo(state, dataset, stride, label); })
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime()
      ->MinTime(0.5);
  }
}
}

int main(int argc, char** argv)
{
  Register();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::error_code ec;
  fs::remove_all(Folder(), ec);
  return 0;
}
