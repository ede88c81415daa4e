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
#include "vtkChainMailFilter.h"
#include "vtkChainMailLattice.h"
#include "vtkChainMailScanWriter.h"
#include "vtkChainMailSession.h"
#include "vtkChainMailTissueTable.h"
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
    const fs::path d = fs::temp_directory_path() / ("chainmail-session-bench-" + std::to_string(::getpid()));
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
    const std::string scan = Folder() + "/head_ct.nii.gz", labels = Folder() + "/head_labels.nii.gz";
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

// A drag of a surface element near the top of the object: back and forth by `amplitude`
// (world units) along x, one DragTo per iteration.
void BM_SessionMove(benchmark::State& state, const std::string& dataset, int stride, double amplitude)
{
  std::string why;
  vtkChainMailSession* s = SessionFor(dataset, stride, why);
  if (!s)
  {
    state.SkipWithError(why.c_str());
    return;
  }
  int dims[3];
  s->GetDimensions(dims);
  vtkChainMailLattice* lattice = s->GetFilter()->GetLattice();
  // The topmost element of the middle column: on the surface, soft tissue.
  int grab[3] = { dims[0] / 2, dims[1] / 2, -1 };
  for (int k = dims[2] - 1; k >= 0 && grab[2] < 0; --k)
  {
    if (lattice->IsElement(lattice->ElementId(grab[0], grab[1], k)))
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
  double deform = 0.0, slice = 0.0, moved = 0.0, voxels = 0.0;
  long n = 0;
  for (auto _ : state)
  {
    const double t = (n % 2 ? -1.0 : 1.0) * amplitude;
    const double f = s->DragTo(x0[0] + t, x0[1] + 0.5 * t, x0[2]);
    if (f < 0.0)
    {
      state.SkipWithError(s->GetLastError().c_str());
      break;
    }
    const auto& st = s->GetLastMoveStatistics();
    deform += st.DeformationMs;
    slice += st.SliceMs;
    moved += double(st.MovedCount);
    voxels += double(st.SliceVoxels);
    ++n;
  }
  s->EndDrag();
  s->GetHistory(); // the drag is one undo step; the session keeps it bounded
  if (n > 0)
  {
    state.counters["deform_ms"] = deform / n;
    state.counters["slice_ms"] = slice / n;
    state.counters["moved"] = moved / n;
    state.counters["voxels"] = voxels / n;
    state.counters["elements"] = double(s->GetNumberOfElements());
  }
}

void Register()
{
  const struct
  {
    const char* Dataset;
    int Stride;
    double Amplitude; // mm
  } cases[] = { { "mrhead", 2, 6.0 }, { "mrhead", 1, 6.0 }, { "cthead", 2, 6.0 },
    { "cthead", 1, 6.0 } };
  for (const auto& c : cases)
  {
    const std::string name =
      std::string("SessionMove/") + c.Dataset + "/stride:" + std::to_string(c.Stride);
    const std::string dataset = c.Dataset;
    const int stride = c.Stride;
    const double amplitude = c.Amplitude;
    benchmark::RegisterBenchmark(name.c_str(),
      [=](benchmark::State& state) { BM_SessionMove(state, dataset, stride, amplitude); })
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime()
      ->MinTime(1.0);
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
