#include "vtkChainMailSession.h"

#include "vtkCallbackCommand.h"
#include "vtkChainMailLattice.h"
#include "vtkChainMailMoveList.h"
#include "vtkChainMailScanReader.h"
#include "vtkChainMailScanSegmentation.h"
#include "vtkChainMailSessionInternals.h"
#include "vtkDoubleArray.h"
#include "vtkIdList.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <map>
#include <sstream>
#include <type_traits>

vtkStandardNewMacro(vtkChainMailSession);

namespace
{
using namespace chainmail::session;
using Clock = std::chrono::steady_clock;

// A private copy sharing the arrays: what a task reads, so that no worker touches the
// session's own data objects (whose pipeline information the GUI's views update).
vtkSmartPointer<vtkImageData> Detached(vtkImageData* image)
{
  auto copy = vtkSmartPointer<vtkImageData>::New();
  copy->ShallowCopy(image);
  return copy;
}

double Since(Clock::time_point start)
{
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// CPU time of the calling thread in ms (wall time where the platform has no such clock).
double ThreadCpuMs()
{
#if defined(CLOCK_THREAD_CPUTIME_ID)
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
#else
  return std::chrono::duration<double, std::milli>(Clock::now().time_since_epoch()).count();
#endif
}

std::string Lower(std::string s)
{
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

bool EndsWith(const std::string& s, const std::string& tail)
{
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// The elements whose coordinates differ between `a` and `b` (same type and size), ascending,
// with their values in each, as doubles (exact for float and double). Counted first, so that
// a drag of millions of elements fills its record without regrowing it.
template <typename T>
void Diff(const T* a, const T* b, vtkIdType n, vtkChainMailUndoHistory::Record& r)
{
  auto differs = [&](vtkIdType id)
  {
    const T* x = a + 3 * id;
    const T* y = b + 3 * id;
    return x[0] != y[0] || x[1] != y[1] || x[2] != y[2];
  };
  size_t count = 0;
  for (vtkIdType id = 0; id < n; ++id)
  {
    count += differs(id) ? 1 : 0;
  }
  r.Ids.resize(count);
  r.Before.resize(3 * count);
  r.After.resize(3 * count);
  size_t m = 0;
  for (vtkIdType id = 0; id < n && m < count; ++id)
  {
    if (differs(id))
    {
      r.Ids[m] = id;
      for (int c = 0; c < 3; ++c)
      {
        r.Before[3 * m + c] = static_cast<double>(a[3 * id + c]);
        r.After[3 * m + c] = static_cast<double>(b[3 * id + c]);
      }
      ++m;
    }
  }
}

// NaN-safe bit comparison would matter only for NaN coordinates, which the lattice refuses.
void DiffArrays(vtkDataArray* before, vtkDataArray* after, vtkChainMailUndoHistory::Record& r)
{
  const vtkIdType n = after->GetNumberOfTuples();
  if (after->GetDataType() == VTK_FLOAT)
  {
    Diff(static_cast<const float*>(before->GetVoidPointer(0)),
      static_cast<const float*>(after->GetVoidPointer(0)), n, r);
  }
  else
  {
    Diff(static_cast<const double*>(before->GetVoidPointer(0)),
      static_cast<const double*>(after->GetVoidPointer(0)), n, r);
  }
}

void WriteShadow(
  vtkDataArray* shadow, const std::vector<vtkIdType>& ids, const std::vector<double>& v)
{
  // The shadow has the points' type (float or double): written directly, not per tuple.
  auto write = [&](auto* x)
  {
    using T = std::remove_pointer_t<decltype(x)>;
    for (size_t m = 0; m < ids.size(); ++m)
    {
      for (int c = 0; c < 3; ++c)
      {
        x[3 * ids[m] + c] = static_cast<T>(v[3 * m + c]);
      }
    }
  };
  if (shadow->GetDataType() == VTK_FLOAT)
  {
    write(static_cast<float*>(shadow->GetVoidPointer(0)));
  }
  else if (shadow->GetDataType() == VTK_DOUBLE)
  {
    write(static_cast<double*>(shadow->GetVoidPointer(0)));
  }
  else
  {
    for (size_t m = 0; m < ids.size(); ++m)
    {
      shadow->SetTuple(ids[m], v.data() + 3 * m);
    }
  }
  shadow->Modified();
}
}

//------------------------------------------------------------------------------
vtkChainMailSession::vtkChainMailSession()
  : Internals(new vtkInternals)
{
  this->Internals->Tissues = vtkSmartPointer<vtkChainMailTissueTable>::New();
  this->UpdateLookupTable();
}

vtkChainMailSession::~vtkChainMailSession() = default;

bool vtkChainMailSession::Fail(const std::string& message)
{
  this->LastError = message;
  if (this->QuietFailures > 0)
  {
    return false;
  }
  // A GUI observes ErrorEvent and gets the bare message; scripts get vtkErrorMacro's output.
  if (this->HasObserver(vtkCommand::ErrorEvent))
  {
    this->InvokeEvent(vtkCommand::ErrorEvent, const_cast<char*>(message.c_str()));
  }
  else
  {
    vtkErrorMacro(<< message);
  }
  return false;
}

void vtkChainMailSession::Emit(unsigned long event)
{
  this->Modified();
  this->InvokeEvent(event);
}

bool vtkChainMailSession::RunAndCommit(vtkChainMailSessionTask* task)
{
  task->Run();
  const bool ok = this->Commit(task);
  task->Delete();
  return ok;
}

vtkChainMailSessionTask* vtkChainMailSession::NewTask(int kind, const std::string& path)
{
  vtkChainMailSessionTask* task = vtkChainMailSessionTask::New();
  task->Kind = kind;
  task->Path = path;
  task->Description = std::string(vtkChainMailSessionTask::GetKindName(kind)) +
    (path.empty() ? std::string() : " " + path);
  vtkChainMailSessionTask::vtkInternals& t = *task->Internals;
  t.Owner = this;
  t.ScanGeneration = this->Internals->ScanGeneration;
  t.LabelsGeneration = this->Internals->LabelsGeneration;
  t.ObjectGeneration = this->Internals->ObjectGeneration;
  t.TissuesTime = this->Internals->Tissues->GetMTime();
  return task;
}

vtkChainMailSessionTask* vtkChainMailSession::FailedTask(
  vtkChainMailSessionTask* task, const std::string& why)
{
  task->Error = why;
  task->State.store(vtkChainMailSessionTask::FAILED);
  return task;
}

//------------------------------------------------------------------------------
// Loading.

vtkChainMailSessionTask* vtkChainMailSession::NewLoadScanTask(
  const std::string& path, const std::string& series)
{
  vtkChainMailSessionTask* task = this->NewTask(vtkChainMailSessionTask::LOAD_SCAN, path);
  task->Internals->Series = series;
  return task;
}

vtkChainMailSessionTask* vtkChainMailSession::NewLoadLabelsTask(const std::string& path)
{
  vtkChainMailSessionTask* task = this->NewTask(vtkChainMailSessionTask::LOAD_LABELS, path);
  if (!this->Internals->Scan)
  {
    return FailedTask(task, "open a scan before its label map");
  }
  task->Internals->Scan = Detached(this->Internals->Scan);
  return task;
}

bool vtkChainMailSession::LoadScan(const std::string& path, const std::string& series)
{
  return this->RunAndCommit(this->NewLoadScanTask(path, series));
}

bool vtkChainMailSession::LoadLabels(const std::string& path)
{
  return this->RunAndCommit(this->NewLoadLabelsTask(path));
}

bool vtkChainMailSession::ListSeries(
  const std::string& folder, std::vector<std::string>& series, std::string& why)
{
  series.clear();
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec))
  {
    why = Quote(folder) + " is not a folder";
    return false;
  }
  vtkNew<vtkChainMailScanReader> reader;
  reader->SetFileName(folder.c_str());
  std::vector<vtkChainMailScanReader::SeriesInfo> info;
  if (!reader->GetSeries(info))
  {
    why = reader->GetLastError();
    return false;
  }
  for (const auto& s : info)
  {
    series.push_back(
      s.Identifier + "\t" + s.Modality + "\t" + s.Description + "\t" + std::to_string(s.Files));
  }
  return true;
}

bool vtkChainMailSession::IsReadableImagePath(const std::string& path)
{
  std::error_code ec;
  return std::filesystem::is_directory(path, ec) ||
    !vtkChainMailScanReader::GetFileFormat(path).empty();
}

vtkImageData* vtkChainMailSession::GetScan() const
{
  return this->Internals->Scan;
}

vtkImageData* vtkChainMailSession::GetLabels() const
{
  return this->Internals->Labels;
}

void vtkChainMailSession::GetScanRange(double range[2]) const
{
  range[0] = range[1] = 0.0;
  if (this->Internals->Scan && this->Internals->Scan->GetPointData()->GetScalars())
  {
    this->Internals->Scan->GetPointData()->GetScalars()->GetRange(range, 0);
  }
}

std::vector<std::pair<int, vtkIdType>> vtkChainMailSession::GetLabelCounts() const
{
  // Counted by the task that read or segmented the labels (on its worker thread).
  return this->Internals->LabelCounts;
}

//------------------------------------------------------------------------------
// Segmentation.

void vtkChainMailSession::SetSegmentationSettings(const SegmentationSettings& settings)
{
  this->Segmentation = settings;
  this->Modified();
}

vtkChainMailSessionTask* vtkChainMailSession::NewSegmentTask()
{
  vtkChainMailSessionTask* task = this->NewTask(vtkChainMailSessionTask::SEGMENT, "");
  if (!this->Internals->Scan)
  {
    return FailedTask(task, "there is no scan to segment");
  }
  task->Internals->Scan = Detached(this->Internals->Scan);
  task->Internals->Segmentation = this->Segmentation;
  return task;
}

bool vtkChainMailSession::Segment()
{
  return this->RunAndCommit(this->NewSegmentTask());
}

//------------------------------------------------------------------------------
// Tissue table.

vtkChainMailTissueTable* vtkChainMailSession::GetTissueTable() const
{
  return this->Internals->Tissues;
}

vtkLookupTable* vtkChainMailSession::GetTissueLookupTable() const
{
  return this->Internals->Lookup;
}

void vtkChainMailSession::UpdateLookupTable()
{
  vtkLookupTable* lut = this->Internals->Lookup;
  vtkChainMailTissueTable* table = this->Internals->Tissues;
  lut->IndexedLookupOn();
  lut->ResetAnnotations();
  const int n = table->GetNumberOfTissues();
  lut->SetNumberOfTableValues(n + 1);
  lut->SetTableValue(0, 0, 0, 0, 0);
  lut->SetAnnotation(vtkVariant(0), "");
  for (int m = 0; m < n; ++m)
  {
    const auto& t = table->GetTissue(m);
    lut->SetTableValue(m + 1, t.Color[0], t.Color[1], t.Color[2], 1.0);
    lut->SetAnnotation(vtkVariant(t.Label), t.Name.empty() ? std::to_string(t.Label) : t.Name);
  }
  lut->Modified();
}

bool vtkChainMailSession::ApplyTable(
  vtkChainMailTissueTable* candidate, bool resetIfViolated, const std::string& label)
{
  vtkInternals& in = *this->Internals;
  const bool record = in.Filter && !label.empty();
  const std::string before = record ? in.Tissues->ToJSON() : std::string();
  if (in.Filter)
  {
    this->FinishPending();
    vtkChainMailLattice* lattice = in.Filter->GetLattice();
    vtkDataArray* labels = in.Rest->GetPointData()->GetArray("Label");
    if (!lattice->SetMaterials(labels, candidate, nullptr))
    {
      const std::string why = lattice->GetLastError();
      const bool violated = why.find("violates") != std::string::npos;
      if (!violated || !resetIfViolated)
      {
        return this->Fail("cannot apply the tissue table to the object: " + why +
          (violated ? " (reset the object to rest first)" : ""));
      }
      this->ResetToRest();
      if (!lattice->SetMaterials(labels, candidate, nullptr))
      {
        return this->Fail(
          "cannot apply the tissue table to the object: " + lattice->GetLastError());
      }
    }
    // The filter applies the same table again on its next update (cheap next to a rebuild)
    // and keeps its materials key in step.
    in.Filter->SetTissueTable(candidate);
    in.Filter->Update();
  }
  in.Tissues = candidate;
  this->UpdateLookupTable();
  if (record)
  {
    this->Record(label, {}, nullptr, &before);
  }
  this->Emit(TissuesChangedEvent);
  return true;
}

bool vtkChainMailSession::SetTissue(
  const vtkChainMailTissueTable::Tissue& tissue, bool resetIfViolated)
{
  std::string why;
  if (!vtkChainMailTissueTable::Validate(tissue, why))
  {
    return this->Fail("bad tissue: " + why);
  }
  auto candidate = CopyTable(this->Internals->Tissues);
  const bool exists = candidate->FindTissue(tissue.Label) != nullptr;
  candidate->SetTissue(tissue);
  return this->ApplyTable(candidate, resetIfViolated,
    (exists ? "Edit tissue " : "Add tissue ") + std::to_string(tissue.Label));
}

bool vtkChainMailSession::RemoveTissue(int label)
{
  auto candidate = CopyTable(this->Internals->Tissues);
  if (!candidate->RemoveTissue(label))
  {
    return this->Fail("there is no tissue with label " + std::to_string(label));
  }
  return this->ApplyTable(candidate, false, "Remove tissue " + std::to_string(label));
}

bool vtkChainMailSession::LoadTissueTable(const std::string& path, bool resetIfViolated)
{
  std::string text, why;
  if (!ReadTextFile(path, "tissue table", text, why))
  {
    return this->Fail(why);
  }
  const bool itksnap =
    EndsWith(Lower(path), ".txt") || text.find("ITK-SnAP Label Description") != std::string::npos;
  vtkSmartPointer<vtkChainMailTissueTable> candidate;
  if (itksnap)
  {
    candidate = CopyTable(this->Internals->Tissues);
    if (!candidate->ParseITKSnapLabels(text))
    {
      return this->Fail(Quote(path) + ": " + candidate->GetLastError());
    }
  }
  else
  {
    candidate = vtkSmartPointer<vtkChainMailTissueTable>::New();
    if (!candidate->ParseJSON(text))
    {
      return this->Fail(Quote(path) + ": " + candidate->GetLastError());
    }
  }
  if (!this->ApplyTable(candidate, resetIfViolated, "Load tissue table"))
  {
    return false;
  }
  if (!itksnap)
  {
    this->TissueTablePath = path;
  }
  this->Internals->Recent->Add(path, vtkChainMailRecentFiles::TISSUES);
  return true;
}

bool vtkChainMailSession::ImportITKSnapLabels(const std::string& path)
{
  std::string text, why;
  if (!ReadTextFile(path, "ITK-SNAP label file", text, why))
  {
    return this->Fail(why);
  }
  auto candidate = CopyTable(this->Internals->Tissues);
  if (!candidate->ParseITKSnapLabels(text))
  {
    return this->Fail(Quote(path) + ": " + candidate->GetLastError());
  }
  return this->ApplyTable(candidate, false, "Import ITK-SNAP labels");
}

bool vtkChainMailSession::CheckWritable(const std::string& path, bool overwrite)
{
  if (path.empty())
  {
    return this->Fail("no file name given");
  }
  if (!overwrite && this->IsInputFile(path))
  {
    return this->Fail("refusing to write over " + Quote(path) +
      ", a file this session read (scan, labels or tissue table); save elsewhere or confirm "
      "overwriting");
  }
  return true;
}

bool vtkChainMailSession::SaveTissueTable(const std::string& path, bool overwrite)
{
  std::string why;
  if (!this->CheckWritable(path, overwrite))
  {
    return false;
  }
  if (!WriteFileAtomically(path, this->Internals->Tissues->ToJSON(), why))
  {
    return this->Fail(why);
  }
  this->TissueTablePath = path;
  this->Internals->Recent->Add(path, vtkChainMailRecentFiles::TISSUES);
  return true;
}

bool vtkChainMailSession::ExportITKSnapLabels(const std::string& path, bool overwrite)
{
  std::string why;
  if (!this->CheckWritable(path, overwrite))
  {
    return false;
  }
  if (!WriteFileAtomically(path, this->Internals->Tissues->ToITKSnapLabels(), why))
  {
    return this->Fail(why);
  }
  return true;
}

//------------------------------------------------------------------------------
// Building.

void vtkChainMailSession::SetBuildSettings(const BuildSettings& settings)
{
  this->Build_ = settings;
  this->Modified();
}

vtkChainMailSessionTask* vtkChainMailSession::NewBuildTask()
{
  vtkChainMailSessionTask* task = this->NewTask(vtkChainMailSessionTask::BUILD, "");
  vtkInternals& in = *this->Internals;
  if (!in.Scan)
  {
    return FailedTask(task, "there is no scan to build the object from");
  }
  if (!in.Labels)
  {
    return FailedTask(task, "the object needs a label map: load one or segment the scan");
  }
  auto& t = *task->Internals;
  t.Scan = Detached(in.Scan);
  t.Labels = Detached(in.Labels);
  t.Build = this->Build_;
  t.Tissues = CopyTable(in.Tissues);
  t.Obstacles = this->Obstacles;
  return task;
}

bool vtkChainMailSession::BuildObject()
{
  return this->RunAndCommit(this->NewBuildTask());
}

bool vtkChainMailSession::HasObject() const
{
  return this->Internals->Filter != nullptr;
}

vtkIdType vtkChainMailSession::GetNumberOfElements() const
{
  return this->Internals->Rest ? this->Internals->Rest->GetNumberOfPoints() : 0;
}

void vtkChainMailSession::GetDimensions(int dims[3]) const
{
  dims[0] = dims[1] = dims[2] = 0;
  if (this->Internals->Rest)
  {
    this->Internals->Rest->GetDimensions(dims);
  }
}

vtkStructuredGrid* vtkChainMailSession::GetRestGrid() const
{
  return this->Internals->Rest;
}

vtkChainMailFilter* vtkChainMailSession::GetFilter() const
{
  return this->Internals->Filter;
}

vtkStructuredGrid* vtkChainMailSession::GetDeformedGrid() const
{
  if (!this->Internals->Filter)
  {
    return nullptr;
  }
  this->Internals->Filter->Update();
  return this->Internals->Filter->GetOutput();
}

vtkChainMailDeformedImage* vtkChainMailSession::GetDeformedImage() const
{
  return this->Internals->Deformed;
}

vtkImageData* vtkChainMailSession::GetDeformedLabels() const
{
  vtkChainMailDeformedImage* deformed = this->Internals->Deformed;
  vtkImageData* out =
    deformed && this->Internals->DeformedLabelsOf ? deformed->GetLabelsOutput() : nullptr;
  return out && out->GetNumberOfPoints() > 0 ? out : nullptr;
}

void vtkChainMailSession::SyncDeformedLabels()
{
  vtkInternals& in = *this->Internals;
  if (in.Deformed && in.DeformedLabelsOf != in.Labels.Get())
  {
    vtkSmartPointer<vtkImageData> labels = LabelsOnScanGrid(in.Labels, in.Scan);
    in.Deformed->SetLabelsData(labels);
    in.DeformedLabelsOf = labels ? in.Labels.Get() : nullptr;
  }
}

void vtkChainMailSession::DropObject(bool emit)
{
  vtkInternals& in = *this->Internals;
  const bool had = in.Filter != nullptr;
  if (had && in.KeepDropped)
  {
    for (vtkObjectBase* o :
      std::initializer_list<vtkObjectBase*>{ in.Rest, in.Filter, in.Deformed, in.Pins, in.Shadow })
    {
      if (o)
      {
        in.Dropped.emplace_back(o);
      }
    }
  }
  in.Rest = nullptr;
  in.Filter = nullptr;
  in.Deformed = nullptr;
  in.DeformedLabelsOf = nullptr;
  in.DeformedStale = false;
  in.Pins = nullptr;
  in.Shadow = nullptr;
  in.ShadowSevered = nullptr;
  in.SeveredTime = 0;
  in.RelaxPending = false;
  in.CoalesceObstacle = -1;
  this->Dragging = false;
  std::fill_n(this->DragElement, 3, -1);
  in.History->Clear();
  ++in.ObjectGeneration;
  if (had && emit)
  {
    this->Emit(ObjectChangedEvent);
    this->Emit(HistoryChangedEvent);
  }
}

void vtkChainMailSession::SetKeepDroppedObjects(bool keep)
{
  this->Internals->KeepDropped = keep;
  if (!keep)
  {
    this->Internals->Dropped.clear();
  }
}

bool vtkChainMailSession::GetKeepDroppedObjects() const
{
  return this->Internals->KeepDropped;
}

std::vector<vtkSmartPointer<vtkObjectBase>> vtkChainMailSession::TakeDroppedObjects()
{
  std::vector<vtkSmartPointer<vtkObjectBase>> out;
  out.swap(this->Internals->Dropped);
  return out;
}

//------------------------------------------------------------------------------
// Recording actions for undo.

void vtkChainMailSession::SetSliceIndices(int i, int j, int k)
{
  this->SliceIndicesSet = true;
  this->SliceIndices[0] = i;
  this->SliceIndices[1] = j;
  this->SliceIndices[2] = k;
  this->ApplySliceIndices();
  vtkInternals& in = *this->Internals;
  if (this->UpdateDeformedImage && in.Deformed && in.Filter)
  {
    in.DeformedStale = false;
    this->SyncDeformedLabels();
    in.Deformed->Update();
  }
}

void vtkChainMailSession::SetDeformedImageCellsPerUpdate(vtkIdType cells)
{
  this->DeformedImageCellsPerUpdate = std::max<vtkIdType>(0, cells);
  if (this->Internals->Deformed)
  {
    this->Internals->Deformed->SetMaximumCellsPerUpdate(this->DeformedImageCellsPerUpdate);
  }
  this->Modified();
}

bool vtkChainMailSession::IsDeformedImagePending() const
{
  const vtkChainMailDeformedImage* deformed = this->Internals->Deformed;
  return deformed && (this->Internals->DeformedStale || deformed->IsUpdatePending());
}

bool vtkChainMailSession::ContinueDeformedImage()
{
  vtkInternals& in = *this->Internals;
  vtkChainMailDeformedImage* deformed = in.Deformed;
  if (!deformed || !in.Filter)
  {
    return false;
  }
  in.Filter->Update();
  if (in.DeformedStale)
  {
    in.DeformedStale = false;
    this->SyncDeformedLabels();
    deformed->Update();
  }
  else
  {
    deformed->ContinueUpdate();
  }
  return deformed->IsUpdatePending();
}

void vtkChainMailSession::ClearSliceIndices()
{
  this->SliceIndicesSet = false;
  this->ApplySliceIndices();
}

bool vtkChainMailSession::GetSliceIndices(int ijk[3]) const
{
  std::copy_n(this->SliceIndices, 3, ijk);
  return this->SliceIndicesSet;
}

void vtkChainMailSession::ApplySliceIndices()
{
  vtkChainMailDeformedImage* deformed = this->Internals->Deformed;
  if (!deformed)
  {
    return;
  }
  if (this->SliceIndicesSet)
  {
    deformed->SetSlices(this->SliceIndices);
  }
  else
  {
    deformed->ClearSlices();
  }
}

void vtkChainMailSession::AfterStateChange(bool timeSlices, bool deferSlices)
{
  vtkInternals& in = *this->Internals;
  in.Filter->Update();
  if (this->UpdateDeformedImage && in.Deformed && deferSlices &&
    this->DeformedImageCellsPerUpdate > 0)
  {
    // An undo, redo or reset may restore millions of elements: the deformed image starts in
    // ContinueDeformedImage(), so that this call is only the state change.
    in.DeformedStale = true;
  }
  else if (this->UpdateDeformedImage && in.Deformed)
  {
    in.DeformedStale = false;
    const Clock::time_point start = Clock::now();
    const double cpu = ThreadCpuMs();
    this->SyncDeformedLabels();
    in.Deformed->Update();
    if (timeSlices)
    {
      this->Statistics.SliceMs = Since(start);
      this->Statistics.SliceCpuMs = ThreadCpuMs() - cpu;
      this->Statistics.SliceVoxels = in.Deformed->GetLastUpdatedVoxels();
    }
  }
  this->Emit(DeformedEvent);
}

void vtkChainMailSession::Record(const std::string& label, std::vector<vtkIdType> pinsFlipped,
  const std::string* obstaclesBefore, const std::string* tissuesBefore)
{
  vtkInternals& in = *this->Internals;
  if (!in.Filter)
  {
    return;
  }
  vtkChainMailUndoHistory::Record r;
  r.Label = label;
  DiffArrays(in.Shadow, in.Filter->GetLattice()->GetPoints()->GetData(), r);
  WriteShadow(in.Shadow, r.Ids, r.After);
  this->DiffSevered(r);
  r.PinsFlipped = std::move(pinsFlipped);
  if (obstaclesBefore)
  {
    r.HasObstacles = true;
    r.ObstaclesBefore = *obstaclesBefore;
    r.ObstaclesAfter = ObstaclesToJSON(this->Obstacles);
  }
  if (tissuesBefore)
  {
    r.HasTissues = true;
    r.TissuesBefore = *tissuesBefore;
    r.TissuesAfter = in.Tissues->ToJSON();
  }
  in.RelaxPending = false;
  if (!r.IsEmpty())
  {
    in.CoalesceObstacle = -1;
    in.History->Push(std::move(r));
    this->Emit(HistoryChangedEvent);
  }
}

void vtkChainMailSession::DiffSevered(vtkChainMailUndoHistory::Record& r)
{
  // Cuts and tearing change the lattice's severed links: the bits that differ from the
  // shadow mask go into the record (one byte per element when it changed, none otherwise).
  vtkInternals& in = *this->Internals;
  vtkChainMailLattice* lattice = in.Filter->GetLattice();
  if (lattice->GetSeveredTime() == in.SeveredTime)
  {
    return;
  }
  vtkNew<vtkUnsignedCharArray> now;
  lattice->GetSeveredLinks(now);
  const unsigned char* after = now->GetPointer(0);
  const unsigned char* before = in.ShadowSevered ? in.ShadowSevered->GetPointer(0) : nullptr;
  const vtkIdType n = now->GetNumberOfTuples();
  bool any = false;
  for (vtkIdType id = 0; id < n; ++id)
  {
    const unsigned char b = before ? before[id] : 0;
    any = any || after[id] != 0;
    if (b != after[id])
    {
      r.SeveredIds.push_back(id);
      r.SeveredBefore.push_back(b);
      r.SeveredAfter.push_back(after[id]);
    }
  }
  in.ShadowSevered = any ? vtkSmartPointer<vtkUnsignedCharArray>(now.GetPointer()) : nullptr;
  in.SeveredTime = lattice->GetSeveredTime();
}

bool vtkChainMailSession::ApplySevered(const vtkChainMailUndoHistory::Record& r, bool undo)
{
  vtkInternals& in = *this->Internals;
  vtkChainMailLattice* lattice = in.Filter->GetLattice();
  vtkNew<vtkUnsignedCharArray> mask;
  lattice->GetSeveredLinks(mask);
  const std::vector<unsigned char>& bits = undo ? r.SeveredBefore : r.SeveredAfter;
  for (size_t m = 0; m < r.SeveredIds.size(); ++m)
  {
    mask->SetValue(r.SeveredIds[m], bits[m]);
  }
  if (!lattice->SetSeveredLinks(mask))
  {
    return this->Fail("cannot " + std::string(undo ? "undo" : "redo") + " \"" + r.Label +
      "\": " + lattice->GetLastError());
  }
  in.Filter->Modified();
  const unsigned char* v = mask->GetPointer(0);
  const bool any = std::any_of(v, v + mask->GetNumberOfTuples(), [](unsigned char b) { return b; });
  in.ShadowSevered = any ? vtkSmartPointer<vtkUnsignedCharArray>(mask.GetPointer()) : nullptr;
  in.SeveredTime = lattice->GetSeveredTime();
  return true;
}

vtkIdType vtkChainMailSession::Cut(
  const double a0[3], const double b0[3], const double a1[3], const double b1[3])
{
  vtkInternals& in = *this->Internals;
  if (!in.Filter)
  {
    this->Fail("there is no object to cut: build one first");
    return -1;
  }
  this->FinishPending();
  // Reported once, by the session: the filter's vtkErrorMacro stays quiet meanwhile.
  vtkNew<vtkCallbackCommand> quiet;
  const unsigned long tag = in.Filter->AddObserver(vtkCommand::ErrorEvent, quiet);
  const vtkIdType severed = in.Filter->Cut(a0, b0, a1, b1);
  in.Filter->RemoveObserver(tag);
  const std::string why = in.Filter->GetLattice()->GetLastError();
  if (severed <= 0 && !why.empty())
  {
    this->Fail("cannot cut: " + why);
    return -1;
  }
  if (severed > 0)
  {
    this->AfterStateChange(false);
    this->Record("Cut", {}, nullptr);
  }
  this->LastError.clear();
  return severed;
}

vtkIdType vtkChainMailSession::GetNumberOfSeveredLinks() const
{
  vtkChainMailFilter* filter = this->Internals->Filter;
  return filter ? filter->GetLattice()->GetNumberOfSeveredLinks() : 0;
}

void vtkChainMailSession::FinishPending()
{
  if (this->Dragging)
  {
    this->EndDrag();
  }
  if (this->Internals->RelaxPending)
  {
    this->Record("Relax", {}, nullptr);
  }
}

//------------------------------------------------------------------------------
// The drag.

bool vtkChainMailSession::ElementIndex(int i, int j, int k, vtkIdType& id)
{
  vtkInternals& in = *this->Internals;
  if (!in.Filter)
  {
    return this->Fail("there is no object: build one first");
  }
  int dims[3];
  in.Rest->GetDimensions(dims);
  if (i < 0 || j < 0 || k < 0 || i >= dims[0] || j >= dims[1] || k >= dims[2])
  {
    std::ostringstream err;
    err << "element (" << i << ", " << j << ", " << k << ") is outside the object (" << dims[0]
        << "x" << dims[1] << "x" << dims[2] << ")";
    return this->Fail(err.str());
  }
  id = in.Filter->GetLattice()->ElementId(i, j, k);
  if (!in.Filter->GetLattice()->IsElement(id))
  {
    std::ostringstream err;
    err << "element (" << i << ", " << j << ", " << k << ") is not part of the object (label 0)";
    return this->Fail(err.str());
  }
  return true;
}

bool vtkChainMailSession::BeginDrag(int i, int j, int k)
{
  this->FinishPending();
  vtkIdType id;
  if (!this->ElementIndex(i, j, k, id))
  {
    return false;
  }
  this->Dragging = true;
  this->DragElement[0] = i;
  this->DragElement[1] = j;
  this->DragElement[2] = k;
  this->LastError.clear();
  return true;
}

double vtkChainMailSession::DragTo(double x, double y, double z)
{
  vtkInternals& in = *this->Internals;
  if (!this->Dragging || !in.Filter)
  {
    this->Fail("DragTo without BeginDrag");
    return -1.0;
  }
  const double target[3] = { x, y, z };
  const Clock::time_point start = Clock::now();
  // A refused move is reported once, by the session with its context: while moving, an
  // ErrorEvent observer keeps the filter's vtkErrorMacro quiet (its LastError stays).
  vtkNew<vtkCallbackCommand> quiet;
  const unsigned long tag = in.Filter->AddObserver(vtkCommand::ErrorEvent, quiet);
  const double fraction = in.Filter->MoveElement(
    this->DragElement[0], this->DragElement[1], this->DragElement[2], target);
  in.Filter->RemoveObserver(tag);
  if (fraction < 0.0)
  {
    this->Fail("the move failed: " + in.Filter->GetLastError());
    return -1.0;
  }
  in.Filter->Update(); // the displacement, which the slices and views read
  this->Statistics.DeformationMs = Since(start);
  this->Statistics.MovedCount = in.Filter->GetLastMovedCount();
  this->Statistics.Fraction = fraction;
  this->Statistics.SliceMs = 0.0;
  this->Statistics.SliceCpuMs = 0.0;
  this->Statistics.SliceVoxels = 0;
  this->AfterStateChange(true);
  return fraction;
}

void vtkChainMailSession::EndDrag()
{
  if (!this->Dragging)
  {
    return;
  }
  this->Dragging = false;
  this->Record("Drag", {}, nullptr);
}

void vtkChainMailSession::GetDragElement(int ijk[3]) const
{
  std::copy_n(this->DragElement, 3, ijk);
}

int vtkChainMailSession::PlayMoves(vtkChainMailMoveList* moves, int relaxSweeps)
{
  if (!moves)
  {
    this->Fail("no moves to play");
    return 0;
  }
  int applied = 0;
  for (int n = 0; n < moves->GetNumberOfEntries(); ++n)
  {
    const auto& m = moves->GetEntry(n);
    // "FILE:LINE: why" like the move list's own parse errors (FILE: the list's name).
    const std::string& name = moves->GetSourceName();
    const std::string where = m.Line > 0
      ? (name.empty() ? "line " : name + ":") + std::to_string(m.Line) + ": "
      : (name.empty() ? "" : name + ": ");
    if (m.Kind == vtkChainMailMoveList::CUT)
    {
      // A cut line is the scalpel's cut, in file order: one undo step of its own.
      ++this->QuietFailures;
      const double* b = m.Blade;
      const bool cut = this->Cut(b, b + 3, b + 6, b + 9) >= 0;
      const std::string why = this->LastError;
      --this->QuietFailures;
      if (!cut)
      {
        this->Fail(where + why);
        return applied;
      }
      ++applied;
      continue;
    }
    ++this->QuietFailures;
    const bool grabbed = this->BeginDrag(m.Index[0], m.Index[1], m.Index[2]);
    const bool moved = grabbed && this->DragTo(m.Target[0], m.Target[1], m.Target[2]) >= 0.0;
    const std::string why = this->LastError;
    if (grabbed && !moved)
    {
      this->EndDrag();
    }
    --this->QuietFailures;
    if (!moved)
    {
      this->Fail(where + why);
      return applied;
    }
    if (relaxSweeps > 0)
    {
      this->RelaxSweeps(relaxSweeps);
    }
    this->EndDrag();
    ++applied;
  }
  return applied;
}

bool vtkChainMailSession::PlayMovesFile(const std::string& path, int relaxSweeps)
{
  vtkNew<vtkChainMailMoveList> moves;
  if (!moves->ReadFile(path))
  {
    return this->Fail(moves->GetLastError());
  }
  return this->PlayMoves(moves, relaxSweeps) == moves->GetNumberOfEntries();
}

//------------------------------------------------------------------------------
// Pins.

bool vtkChainMailSession::ApplyPins()
{
  // The tool's pins are the filter's PinnedMask: the filter pins their union with the
  // anchored tissues (issue 14), so a table edit keeps them and they keep the anchored ones.
  vtkInternals& in = *this->Internals;
  in.Filter->SetPinnedMask(in.Pins);
  in.Pins->Modified();
  in.Filter->Update();
  if (!in.Filter->GetLastError().empty())
  {
    return this->Fail("cannot pin: " + in.Filter->GetLastError());
  }
  this->Emit(ConstraintsChangedEvent);
  return true;
}

bool vtkChainMailSession::SetPinned(int i, int j, int k, bool pinned)
{
  this->FinishPending();
  vtkIdType id;
  if (!this->ElementIndex(i, j, k, id))
  {
    return false;
  }
  vtkInternals& in = *this->Internals;
  if ((in.Pins->GetValue(id) != 0) == pinned)
  {
    return true;
  }
  in.Pins->SetValue(id, pinned ? 1 : 0);
  if (!this->ApplyPins())
  {
    in.Pins->SetValue(id, pinned ? 0 : 1);
    return false;
  }
  this->Record(pinned ? "Pin" : "Unpin", { id }, nullptr);
  return true;
}

bool vtkChainMailSession::TogglePin(int i, int j, int k)
{
  return this->SetPinned(i, j, k, !this->IsPinned(i, j, k));
}

bool vtkChainMailSession::IsPinned(int i, int j, int k) const
{
  const vtkInternals& in = *this->Internals;
  if (!in.Filter)
  {
    return false;
  }
  int dims[3];
  in.Rest->GetDimensions(dims);
  if (i < 0 || j < 0 || k < 0 || i >= dims[0] || j >= dims[1] || k >= dims[2])
  {
    return false;
  }
  return in.Pins->GetValue(in.Filter->GetLattice()->ElementId(i, j, k)) != 0;
}

void vtkChainMailSession::ClearPins()
{
  this->FinishPending();
  vtkInternals& in = *this->Internals;
  if (!in.Filter)
  {
    return;
  }
  std::vector<vtkIdType> flipped;
  for (vtkIdType id = 0; id < in.Pins->GetNumberOfTuples(); ++id)
  {
    if (in.Pins->GetValue(id))
    {
      flipped.push_back(id);
      in.Pins->SetValue(id, 0);
    }
  }
  if (flipped.empty())
  {
    return;
  }
  this->ApplyPins();
  this->Record("Clear pins", std::move(flipped), nullptr);
}

vtkIdType vtkChainMailSession::GetNumberOfPinned() const
{
  // The tool's pins; the filter's count adds the anchored tissues.
  const vtkInternals& in = *this->Internals;
  if (!in.Filter || !in.Pins)
  {
    return 0;
  }
  const unsigned char* pins = in.Pins->GetPointer(0);
  return static_cast<vtkIdType>(
    std::count_if(pins, pins + in.Pins->GetNumberOfTuples(), [](unsigned char v) { return v; }));
}

vtkUnsignedCharArray* vtkChainMailSession::GetPinnedMask() const
{
  return this->Internals->Pins;
}

//------------------------------------------------------------------------------
// Obstacles.

bool vtkChainMailSession::ApplyObstacles(std::vector<Obstacle> obstacles)
{
  vtkInternals& in = *this->Internals;
  std::vector<vtkSmartPointer<vtkImplicitFunction>> functions;
  for (size_t n = 0; n < obstacles.size(); ++n)
  {
    std::string why;
    if (!ValidObstacle(obstacles[n], why))
    {
      return this->Fail("bad obstacle: " + why);
    }
    functions.push_back(MakeObstacleFunction(obstacles[n]));
  }
  if (in.Filter)
  {
    // Check on the lattice first: the filter would drop the object on a failure.
    vtkChainMailLattice* lattice = in.Filter->GetLattice();
    lattice->RemoveAllConstraints();
    for (size_t n = 0; n < functions.size(); ++n)
    {
      if (!lattice->AddObstacle(functions[n]))
      {
        const std::string why = lattice->GetLastError();
        lattice->RemoveAllConstraints();
        for (const auto& f : in.ObstacleFunctions)
        {
          lattice->AddObstacle(f);
        }
        return this->Fail("the obstacle would cut into the object: " + why);
      }
    }
    in.Filter->RemoveAllObstacles();
    for (const auto& f : functions)
    {
      in.Filter->AddObstacle(f);
    }
    in.Filter->Update();
  }
  this->Obstacles = std::move(obstacles);
  in.ObstacleFunctions = std::move(functions);
  this->Emit(ConstraintsChangedEvent);
  return true;
}

int vtkChainMailSession::AddObstacle(const Obstacle& obstacle)
{
  this->FinishPending();
  const std::string before = ObstaclesToJSON(this->Obstacles);
  std::vector<Obstacle> next = this->Obstacles;
  next.push_back(obstacle);
  if (!this->ApplyObstacles(std::move(next)))
  {
    return -1;
  }
  this->RecordObstacles(obstacle.Type == SPHERE ? "Add sphere" : "Add plane", before, -1);
  return static_cast<int>(this->Obstacles.size()) - 1;
}

void vtkChainMailSession::RecordObstacles(
  const std::string& label, const std::string& before, int index)
{
  vtkInternals& in = *this->Internals;
  if (!in.Filter)
  {
    return; // without an object there is no history
  }
  // Consecutive moves of one obstacle (a widget drag) are one step.
  if (index >= 0 && in.CoalesceObstacle == index && in.History->CanUndo() &&
    in.History->GetUndoRecords().back().HasObstacles)
  {
    vtkChainMailUndoHistory::Record r = in.History->GetUndoRecords().back();
    in.History->Undo();
    r.ObstaclesAfter = ObstaclesToJSON(this->Obstacles);
    in.History->Push(std::move(r));
    in.CoalesceObstacle = index;
    return;
  }
  this->Record(label, {}, &before);
  in.CoalesceObstacle = index;
}

bool vtkChainMailSession::SetObstacle(int index, const Obstacle& obstacle)
{
  if (index < 0 || index >= this->GetNumberOfObstacles())
  {
    return this->Fail("there is no obstacle " + std::to_string(index));
  }
  this->FinishPending(); // pending relaxation becomes its own step and ends coalescing
  const std::string before = ObstaclesToJSON(this->Obstacles);
  std::vector<Obstacle> next = this->Obstacles;
  next[index] = obstacle;
  if (!this->ApplyObstacles(std::move(next)))
  {
    return false;
  }
  this->RecordObstacles("Move obstacle", before, index);
  return true;
}

bool vtkChainMailSession::RemoveObstacle(int index)
{
  if (index < 0 || index >= this->GetNumberOfObstacles())
  {
    return this->Fail("there is no obstacle " + std::to_string(index));
  }
  this->FinishPending();
  const std::string before = ObstaclesToJSON(this->Obstacles);
  std::vector<Obstacle> next = this->Obstacles;
  next.erase(next.begin() + index);
  if (!this->ApplyObstacles(std::move(next)))
  {
    return false;
  }
  this->RecordObstacles("Remove obstacle", before, -1);
  return true;
}

void vtkChainMailSession::RemoveAllObstacles()
{
  if (this->Obstacles.empty())
  {
    return;
  }
  this->FinishPending();
  const std::string before = ObstaclesToJSON(this->Obstacles);
  if (this->ApplyObstacles({}))
  {
    this->RecordObstacles("Remove obstacles", before, -1);
  }
}

vtkImplicitFunction* vtkChainMailSession::GetObstacleFunction(int index) const
{
  const auto& f = this->Internals->ObstacleFunctions;
  return index >= 0 && index < static_cast<int>(f.size()) ? f[index].GetPointer() : nullptr;
}

//------------------------------------------------------------------------------
// Relaxation.

void vtkChainMailSession::SetRelaxationPlaying(bool playing)
{
  if (playing == this->RelaxationPlaying)
  {
    return;
  }
  this->RelaxationPlaying = playing;
  if (!playing && !this->Dragging && this->Internals->RelaxPending)
  {
    this->Record("Relax", {}, nullptr);
  }
  this->Modified();
}

double vtkChainMailSession::AbsoluteTolerance() const
{
  double h = 0.0;
  const vtkChainMailLattice* lattice = this->Internals->Filter->GetLattice();
  for (int a = 0; a < 3; ++a)
  {
    const double l = lattice->GetRestLength(a);
    if (l > 0.0)
    {
      h = h > 0.0 ? std::min(h, l) : l;
    }
  }
  return this->RelaxationTolerance * h;
}

int vtkChainMailSession::RelaxSweeps(int maxSweeps)
{
  vtkInternals& in = *this->Internals;
  const double tolerance = this->AbsoluteTolerance();
  const int sweeps = this->Dragging ? in.Filter->Relax(maxSweeps, tolerance, this->DragElement[0],
                                        this->DragElement[1], this->DragElement[2])
                                    : in.Filter->Relax(maxSweeps, tolerance);
  if (sweeps > 0)
  {
    in.RelaxPending = true;
    in.CoalesceObstacle = -1;
    this->AfterStateChange(false);
  }
  return std::max(0, sweeps);
}

int vtkChainMailSession::RelaxStep(double budgetMilliseconds)
{
  vtkInternals& in = *this->Internals;
  if (!in.Filter)
  {
    return 0;
  }
  const Clock::time_point start = Clock::now();
  const double tolerance = this->AbsoluteTolerance();
  int sweeps = 0;
  while (sweeps < this->RelaxationSweepsPerStep && !this->IsAtRest())
  {
    const int done = this->Dragging ? in.Filter->Relax(1, tolerance, this->DragElement[0],
                                        this->DragElement[1], this->DragElement[2])
                                    : in.Filter->Relax(1, tolerance);
    if (done <= 0)
    {
      break;
    }
    sweeps += done;
    if (Since(start) >= budgetMilliseconds)
    {
      break;
    }
  }
  if (sweeps > 0)
  {
    in.RelaxPending = true;
    in.CoalesceObstacle = -1;
    in.Filter->Update();
    this->Statistics.RelaxMs = Since(start);
    this->AfterStateChange(false);
  }
  return sweeps;
}

bool vtkChainMailSession::IsAtRest() const
{
  if (!this->Internals->Filter)
  {
    return true;
  }
  int extent[6];
  this->Internals->Filter->GetLattice()->GetRelaxationRegion(extent);
  return extent[1] < extent[0];
}

int vtkChainMailSession::Relax(int maxSweeps)
{
  if (!this->Internals->Filter)
  {
    return 0;
  }
  this->FinishPending();
  const int sweeps = this->RelaxSweeps(maxSweeps);
  this->Record("Relax", {}, nullptr);
  return sweeps;
}

//------------------------------------------------------------------------------
// Undo / redo.

bool vtkChainMailSession::ApplyRecord(const vtkChainMailUndoHistory::Record& r, bool undo)
{
  vtkInternals& in = *this->Internals;
  if (!in.Filter)
  {
    return this->Fail("there is no object");
  }
  const std::vector<double>& values = undo ? r.Before : r.After;
  // A redo severs before the positions that need the cut; an undo heals after them.
  if (!undo && !r.SeveredIds.empty() && !this->ApplySevered(r, false))
  {
    return false;
  }
  if (!r.Ids.empty())
  {
    vtkNew<vtkIdList> ids;
    ids->SetNumberOfIds(static_cast<vtkIdType>(r.Ids.size()));
    std::copy(r.Ids.begin(), r.Ids.end(), ids->GetPointer(0));
    // The record's values as the array, without a copy (SetState only reads them).
    vtkNew<vtkDoubleArray> positions;
    positions->SetNumberOfComponents(3);
    positions->SetArray(
      const_cast<double*>(values.data()), static_cast<vtkIdType>(values.size()), /*save=*/1);
    vtkChainMailLattice* lattice = in.Filter->GetLattice();
    if (!lattice->SetState(ids, positions))
    {
      return this->Fail("cannot " + std::string(undo ? "undo" : "redo") + " \"" + r.Label +
        "\": " + lattice->GetLastError());
    }
    in.Filter->Modified();
    WriteShadow(in.Shadow, r.Ids, values);
  }
  if (undo && !r.SeveredIds.empty() && !this->ApplySevered(r, true))
  {
    return false;
  }
  if (!r.PinsFlipped.empty())
  {
    for (vtkIdType id : r.PinsFlipped)
    {
      in.Pins->SetValue(id, in.Pins->GetValue(id) ? 0 : 1);
    }
    this->ApplyPins();
  }
  if (r.HasObstacles)
  {
    std::vector<Obstacle> obstacles;
    std::string why;
    if (!ObstaclesFromJSON(undo ? r.ObstaclesBefore : r.ObstaclesAfter, obstacles, why) ||
      !this->ApplyObstacles(std::move(obstacles)))
    {
      return this->Fail("cannot restore the obstacles: " + (why.empty() ? this->LastError : why));
    }
  }
  if (r.HasTissues)
  {
    auto table = vtkSmartPointer<vtkChainMailTissueTable>::New();
    if (!table->ParseJSON(undo ? r.TissuesBefore : r.TissuesAfter))
    {
      return this->Fail("cannot restore the tissue table: " + table->GetLastError());
    }
    if (!this->ApplyTable(table, false, ""))
    {
      return false; // the deformation breaks the restored limits: said by ApplyTable
    }
  }
  if (!r.Ids.empty() || !r.SeveredIds.empty())
  {
    this->AfterStateChange(true, true);
  }
  return true;
}

bool vtkChainMailSession::Undo()
{
  this->FinishPending();
  vtkInternals& in = *this->Internals;
  in.CoalesceObstacle = -1;
  const vtkChainMailUndoHistory::Record* r = in.History->Undo();
  if (!r)
  {
    return this->Fail("nothing to undo");
  }
  if (!this->ApplyRecord(*r, true))
  {
    in.History->Redo(); // back where it was
    return false;
  }
  this->LastError.clear();
  this->Emit(HistoryChangedEvent);
  return true;
}

bool vtkChainMailSession::Redo()
{
  this->FinishPending();
  vtkInternals& in = *this->Internals;
  in.CoalesceObstacle = -1;
  if (!in.History->CanRedo())
  {
    return this->Fail("nothing to redo");
  }
  const vtkChainMailUndoHistory::Record* r = in.History->Redo();
  if (!this->ApplyRecord(*r, false))
  {
    in.History->Undo();
    return false;
  }
  this->LastError.clear();
  this->Emit(HistoryChangedEvent);
  return true;
}

bool vtkChainMailSession::CanUndo() const
{
  return this->Internals->History->CanUndo() || this->Internals->RelaxPending;
}

bool vtkChainMailSession::CanRedo() const
{
  return this->Internals->History->CanRedo() && !this->Internals->RelaxPending;
}

std::string vtkChainMailSession::GetUndoLabel() const
{
  return this->Internals->RelaxPending ? "Relax" : this->Internals->History->GetUndoLabel();
}

std::string vtkChainMailSession::GetRedoLabel() const
{
  return this->Internals->RelaxPending ? "" : this->Internals->History->GetRedoLabel();
}

bool vtkChainMailSession::ResetToRest()
{
  vtkInternals& in = *this->Internals;
  if (!in.Filter)
  {
    return this->Fail("there is no object");
  }
  this->FinishPending();
  in.Filter->Reset();
  this->AfterStateChange(true, true);
  this->Record("Reset", {}, nullptr);
  return true;
}

vtkChainMailUndoHistory* vtkChainMailSession::GetHistory() const
{
  return this->Internals->History;
}

//------------------------------------------------------------------------------
// Saving.

bool vtkChainMailSession::IsInputFile(const std::string& path) const
{
  if (SamePath(path, this->ScanPath) || SamePath(path, this->LabelsPath) ||
    SamePath(path, this->TissueTablePath))
  {
    return true;
  }
  // A file inside a DICOM folder that was read.
  std::error_code ec;
  if (!this->ScanPath.empty() && std::filesystem::is_directory(this->ScanPath, ec))
  {
    const auto parent = std::filesystem::absolute(path, ec).parent_path();
    return SamePath(parent.string(), this->ScanPath) && std::filesystem::exists(path, ec);
  }
  return false;
}

vtkChainMailSessionTask* vtkChainMailSession::NewSaveSessionTask(
  const std::string& path, bool overwrite)
{
  vtkChainMailSessionTask* task = this->NewTask(vtkChainMailSessionTask::SAVE_SESSION, path);
  if (!this->CheckWritable(path, overwrite))
  {
    return FailedTask(task, this->LastError);
  }
  vtkInternals& in = *this->Internals;
  if (!in.Scan)
  {
    return FailedTask(task, "there is nothing to save: open a scan first");
  }
  this->FinishPending();
  auto& t = *task->Internals;
  SessionFileData& d = t.File;
  d.ScanPath = std::filesystem::absolute(this->ScanPath).string();
  d.Series = this->Series;
  d.ScanChecksum = in.ScanChecksum;
  d.LabelsSource = this->LabelsSource;
  d.LabelsPath =
    this->LabelsPath.empty() ? "" : std::filesystem::absolute(this->LabelsPath).string();
  d.LabelsChecksum = in.LabelsChecksum;
  d.Segmentation = this->Segmentation;
  d.Build = in.Filter ? in.BuiltWith : this->Build_;
  d.TissuesJSON = in.Tissues->ToJSON();
  d.TissueTablePath = this->TissueTablePath;
  d.Obstacles = this->Obstacles;
  d.RelaxationPlaying = this->RelaxationPlaying;
  d.RelaxationSweepsPerStep = this->RelaxationSweepsPerStep;
  d.RelaxationTolerance = this->RelaxationTolerance;
  d.HasObject = in.Filter != nullptr;
  if (d.HasObject)
  {
    in.Rest->GetDimensions(d.Dimensions);
    t.RestPoints = in.Rest->GetPoints()->GetData();
    d.RestChecksum = ArrayChecksum(t.RestPoints);
    // The shadow is the state once pending work is recorded; copy it for the worker.
    t.State.TakeReference(in.Shadow->NewInstance());
    t.State->DeepCopy(in.Shadow);
    for (vtkIdType id = 0; id < in.Pins->GetNumberOfTuples(); ++id)
    {
      if (in.Pins->GetValue(id))
      {
        d.Pins.push_back(id);
      }
    }
    if (in.ShadowSevered)
    {
      const unsigned char* v = in.ShadowSevered->GetPointer(0);
      d.Severed.assign(v, v + in.ShadowSevered->GetNumberOfTuples());
    }
    d.Undo = in.History->GetUndoRecords();
    d.Redo = in.History->GetRedoRecords();
  }
  return task;
}

bool vtkChainMailSession::SaveSession(const std::string& path, bool overwrite)
{
  return this->RunAndCommit(this->NewSaveSessionTask(path, overwrite));
}

vtkChainMailSessionTask* vtkChainMailSession::NewOpenSessionTask(const std::string& path)
{
  return this->NewTask(vtkChainMailSessionTask::OPEN_SESSION, path);
}

bool vtkChainMailSession::OpenSession(const std::string& path)
{
  return this->RunAndCommit(this->NewOpenSessionTask(path));
}

vtkSmartPointer<vtkStructuredGrid> vtkChainMailSession::CopyDeformedGrid()
{
  vtkInternals& in = *this->Internals;
  this->FinishPending();
  vtkStructuredGrid* out = this->GetDeformedGrid();
  auto copy = vtkSmartPointer<vtkStructuredGrid>::New();
  copy->ShallowCopy(out);
  // The points and displacement change with the next move: copy them; the rest is immutable.
  vtkNew<vtkPoints> points;
  points->DeepCopy(out->GetPoints());
  copy->SetPoints(points);
  vtkDataArray* displacement = out->GetPointData()->GetArray("Displacement");
  if (displacement)
  {
    vtkSmartPointer<vtkDataArray> d;
    d.TakeReference(displacement->NewInstance());
    d->DeepCopy(displacement);
    copy->GetPointData()->RemoveArray("Displacement");
    copy->GetPointData()->AddArray(d);
  }
  (void)in;
  return copy;
}

vtkChainMailSessionTask* vtkChainMailSession::NewSaveObjectTask(
  const std::string& path, bool overwrite)
{
  vtkChainMailSessionTask* task = this->NewTask(vtkChainMailSessionTask::SAVE_OBJECT, path);
  if (!this->CheckWritable(path, overwrite))
  {
    return FailedTask(task, this->LastError);
  }
  if (!this->Internals->Filter)
  {
    return FailedTask(task, "there is no object to save: build one first");
  }
  task->Internals->Deformed = this->CopyDeformedGrid();
  return task;
}

bool vtkChainMailSession::SaveObject(const std::string& path, bool overwrite)
{
  return this->RunAndCommit(this->NewSaveObjectTask(path, overwrite));
}

vtkChainMailSessionTask* vtkChainMailSession::NewSaveDeformedScanTask(
  const std::string& path, bool overwrite)
{
  vtkChainMailSessionTask* task = this->NewTask(vtkChainMailSessionTask::SAVE_DEFORMED_SCAN, path);
  if (!this->CheckWritable(path, overwrite))
  {
    return FailedTask(task, this->LastError);
  }
  if (!this->Internals->Filter)
  {
    return FailedTask(task, "there is no object: build one first");
  }
  if (vtkChainMailScanReader::GetFileFormat(path).empty())
  {
    return FailedTask(task,
      "cannot tell the format of " + Quote(path) +
        ": use .nrrd, .nhdr, .mha, .mhd, .nii or .nii.gz");
  }
  task->Internals->Deformed = this->CopyDeformedGrid();
  task->Internals->Scan = Detached(this->Internals->Scan);
  return task;
}

bool vtkChainMailSession::SaveDeformedScan(const std::string& path, bool overwrite)
{
  return this->RunAndCommit(this->NewSaveDeformedScanTask(path, overwrite));
}

vtkChainMailSessionTask* vtkChainMailSession::NewSaveLabelsTask(
  const std::string& path, bool overwrite)
{
  vtkChainMailSessionTask* task = this->NewTask(vtkChainMailSessionTask::SAVE_LABELS, path);
  if (!this->CheckWritable(path, overwrite))
  {
    return FailedTask(task, this->LastError);
  }
  if (!this->Internals->Labels)
  {
    return FailedTask(task, "there is no label map to save");
  }
  task->Internals->Labels = Detached(this->Internals->Labels);
  return task;
}

bool vtkChainMailSession::SaveLabels(const std::string& path, bool overwrite)
{
  return this->RunAndCommit(this->NewSaveLabelsTask(path, overwrite));
}

//------------------------------------------------------------------------------
// Committing.

bool vtkChainMailSession::Commit(vtkChainMailSessionTask* task)
{
  if (!task)
  {
    return this->Fail("no task to commit");
  }
  auto& t = *task->Internals;
  if (t.Owner != this && task->GetKind() != vtkChainMailSessionTask::NONE)
  {
    return this->Fail("the task belongs to another session");
  }
  const int state = task->GetState();
  if (state == vtkChainMailSessionTask::COMMITTED)
  {
    return this->Fail("the task was already committed");
  }
  if (state == vtkChainMailSessionTask::ABORTED)
  {
    return this->Fail(std::string(vtkChainMailSessionTask::GetKindName(task->GetKind())) +
      ": cancelled; nothing changed");
  }
  if (state != vtkChainMailSessionTask::SUCCEEDED)
  {
    return this->Fail(std::string(vtkChainMailSessionTask::GetKindName(task->GetKind())) + ": " +
      (task->GetError().empty() ? std::string("not run") : task->GetError()));
  }
  vtkInternals& in = *this->Internals;
  auto stale = [&](const char* what)
  {
    task->Error = std::string("the ") + what + " changed while the task ran; run it again";
    return this->Fail(
      std::string(vtkChainMailSessionTask::GetKindName(task->GetKind())) + ": " + task->Error);
  };
  switch (task->GetKind())
  {
    case vtkChainMailSessionTask::LOAD_SCAN:
      this->DropObject();
      in.Scan = t.Image;
      in.ScanChecksum = t.Checksum;
      in.ScanFormat = t.Format;
      this->ScanPath = task->GetPath();
      this->Series = t.SeriesRead.empty() ? t.Series : t.SeriesRead;
      ++in.ScanGeneration;
      in.Labels = nullptr;
      in.LabelsChecksum.clear();
      in.LabelCounts.clear();
      this->LabelsSource.clear();
      this->LabelsPath.clear();
      ++in.LabelsGeneration;
      in.Recent->Add(task->GetPath(), vtkChainMailRecentFiles::SCAN);
      this->Emit(ScanChangedEvent);
      this->Emit(LabelsChangedEvent);
      break;

    case vtkChainMailSessionTask::LOAD_LABELS:
    case vtkChainMailSessionTask::SEGMENT:
      if (t.ScanGeneration != in.ScanGeneration)
      {
        return stale("scan");
      }
      this->DropObject();
      in.Labels = t.Image;
      in.LabelsChecksum = t.Checksum;
      in.LabelCounts = t.LabelCounts;
      if (task->GetKind() == vtkChainMailSessionTask::LOAD_LABELS)
      {
        this->LabelsSource = "file";
        this->LabelsPath = task->GetPath();
        in.Recent->Add(task->GetPath(), vtkChainMailRecentFiles::LABELS);
      }
      else
      {
        this->LabelsSource = "segmentation";
        this->LabelsPath.clear();
        this->Segmentation = t.Segmentation;
      }
      ++in.LabelsGeneration;
      this->Emit(LabelsChangedEvent);
      if (task->GetKind() == vtkChainMailSessionTask::SEGMENT &&
        t.Segmentation.Method == vtkChainMailScanSegmentation::CT_PRESET &&
        in.Tissues->GetNumberOfTissues() == 0)
      {
        // The CT preset's labels (fat, soft tissue, bone) get the shipped CT table (distinct
        // colours, rigid bone) when the user has none, instead of uniform default tissue.
        for (const std::string& dir :
          { std::string(CHAINMAIL_SOURCE_DATA_DIR), std::string(CHAINMAIL_INSTALL_DATA_DIR) })
        {
          auto ct = vtkSmartPointer<vtkChainMailTissueTable>::New();
          std::error_code ec;
          if (std::filesystem::exists(dir + "/tissues/ct.json", ec) &&
            ct->ReadJSON(dir + "/tissues/ct.json"))
          {
            in.Tissues = ct;
            break;
          }
        }
        if (in.Tissues->GetNumberOfTissues() > 0)
        {
          this->UpdateLookupTable();
          this->Emit(TissuesChangedEvent);
        }
      }
      break;

    case vtkChainMailSessionTask::BUILD:
    {
      if (t.ScanGeneration != in.ScanGeneration || t.LabelsGeneration != in.LabelsGeneration)
      {
        return stale("scan or label map");
      }
      const bool tableEdited = in.Tissues->GetMTime() != t.TissuesTime;
      this->DropObject(false);
      in.Rest = t.Rest;
      in.Filter = t.Filter;
      in.Deformed = t.DeformedImage;
      in.DeformedLabelsOf = in.Deformed->GetNumberOfInputConnections(2) ? in.Labels.Get() : nullptr;
      in.Pins = t.Pins;
      in.Deformed->SetMaximumCellsPerUpdate(this->DeformedImageCellsPerUpdate);
      this->ApplySliceIndices();
      in.Shadow = t.Shadow;
      in.SeveredTime = in.Filter->GetLattice()->GetSeveredTime();
      in.BuiltWith = t.Build;
      this->Obstacles = t.KeptObstacles;
      in.ObstacleFunctions = t.ObstacleFunctions;
      if (tableEdited)
      {
        // Edited while building: the edit wins (applied to the new object now).
        auto edited = CopyTable(in.Tissues);
        for (int n = 0; n < t.Tissues->GetNumberOfTissues(); ++n)
        {
          if (!edited->FindTissue(t.Tissues->GetTissue(n).Label))
          {
            edited->SetTissue(t.Tissues->GetTissue(n));
          }
        }
        in.Tissues = t.Tissues;
        if (!this->ApplyTable(edited, true, ""))
        {
          t.Warning +=
            "the tissue edits made during the build could not be applied: " + this->LastError +
            ". ";
        }
      }
      else
      {
        in.Tissues = t.Tissues;
        this->UpdateLookupTable();
      }
      this->Emit(TissuesChangedEvent);
      this->Emit(ObjectChangedEvent);
      this->Emit(ConstraintsChangedEvent);
      break;
    }

    case vtkChainMailSessionTask::OPEN_SESSION:
    {
      const SessionFileData& d = t.File;
      this->DropObject(false);
      in.Scan = t.OpenedScan;
      in.ScanChecksum = d.ScanChecksum;
      in.ScanFormat = t.OpenedScanFormat;
      this->ScanPath = d.ScanPath;
      this->Series = d.Series;
      ++in.ScanGeneration;
      in.Labels = t.OpenedLabels;
      in.LabelsChecksum = d.LabelsChecksum;
      in.LabelCounts = t.LabelCounts;
      this->LabelsSource = d.LabelsSource;
      this->LabelsPath = d.LabelsPath;
      ++in.LabelsGeneration;
      this->Segmentation = d.Segmentation;
      this->Build_ = d.Build;
      in.BuiltWith = d.Build;
      in.Tissues = t.Tissues;
      this->TissueTablePath = d.TissueTablePath;
      this->UpdateLookupTable();
      this->Obstacles = t.KeptObstacles;
      in.ObstacleFunctions = t.ObstacleFunctions;
      this->RelaxationPlaying = d.RelaxationPlaying;
      this->RelaxationSweepsPerStep = d.RelaxationSweepsPerStep;
      this->RelaxationTolerance = d.RelaxationTolerance;
      if (d.HasObject)
      {
        in.Rest = t.Rest;
        in.Filter = t.Filter;
        in.Deformed = t.DeformedImage;
        in.DeformedLabelsOf =
          in.Deformed->GetNumberOfInputConnections(2) ? in.Labels.Get() : nullptr;
        in.Pins = t.Pins;
        in.Deformed->SetMaximumCellsPerUpdate(this->DeformedImageCellsPerUpdate);
        this->ApplySliceIndices();
        in.Shadow = t.Shadow;
        if (!d.Severed.empty())
        {
          in.ShadowSevered = vtkSmartPointer<vtkUnsignedCharArray>::New();
          in.ShadowSevered->SetNumberOfTuples(static_cast<vtkIdType>(d.Severed.size()));
          std::copy(d.Severed.begin(), d.Severed.end(), in.ShadowSevered->GetPointer(0));
        }
        in.SeveredTime = in.Filter->GetLattice()->GetSeveredTime();
        in.History->SetRecords(d.Undo, d.Redo);
      }
      this->SessionPath = task->GetPath();
      in.Recent->Add(task->GetPath(), vtkChainMailRecentFiles::SESSION);
      this->Emit(ScanChangedEvent);
      this->Emit(LabelsChangedEvent);
      this->Emit(TissuesChangedEvent);
      this->Emit(ObjectChangedEvent);
      this->Emit(ConstraintsChangedEvent);
      this->Emit(HistoryChangedEvent);
      if (d.HasObject)
      {
        this->Emit(DeformedEvent);
      }
      break;
    }

    case vtkChainMailSessionTask::SAVE_SESSION:
      this->SessionPath = task->GetPath();
      in.Recent->Add(task->GetPath(), vtkChainMailRecentFiles::SESSION);
      break;

    default:
      break; // the other saves wrote their file in Run()
  }
  task->State.store(vtkChainMailSessionTask::COMMITTED);
  this->LastError.clear();
  if (!task->GetWarning().empty())
  {
    vtkWarningMacro(<< task->GetWarning());
  }
  return true;
}

vtkChainMailRecentFiles* vtkChainMailSession::GetRecentFiles() const
{
  return this->Internals->Recent;
}

//------------------------------------------------------------------------------
// The default dataset.

bool vtkChainMailSession::FindDefaultDataset(
  std::string& scan, std::string& labels, std::string& tissues, std::string& why)
{
  std::error_code ec;
  std::vector<std::string> folders;
  if (const char* env = std::getenv("CHAINMAIL_ITK_EXAMPLES_DATA"))
  {
    folders.emplace_back(env);
  }
  folders.emplace_back("/usr/share/doc/insighttoolkit5-examples/examples/Data");
  folders.emplace_back("/usr/share/insighttoolkit5-examples/examples/Data");
  std::string folder;
  for (const auto& f : folders)
  {
    if (std::filesystem::exists(f + "/KmeansTest_T1UCharRaw.nii.gz", ec))
    {
      folder = f;
      break;
    }
  }
  std::vector<std::string> missing;
  if (folder.empty())
  {
    missing.push_back("KmeansTest_T1UCharRaw.nii.gz (looked in " + folders.back() +
      "; install the Debian package insighttoolkit5-examples)");
  }
  else
  {
    scan = folder + "/KmeansTest_T1UCharRaw.nii.gz";
    labels = folder + "/KmeansTest_T1KmeansPrelimSegmentation.nii.gz";
    if (!std::filesystem::exists(labels, ec))
    {
      missing.push_back(labels + " (part of insighttoolkit5-examples)");
    }
  }
  const std::string table = "/tissues/mr_head_kmeans.json";
  tissues.clear();
  for (const std::string& dir :
    { std::string(CHAINMAIL_SOURCE_DATA_DIR), std::string(CHAINMAIL_INSTALL_DATA_DIR) })
  {
    if (tissues.empty() && std::filesystem::exists(dir + table, ec))
    {
      tissues = dir + table;
    }
  }
  if (tissues.empty())
  {
    missing.push_back(
      std::string(CHAINMAIL_INSTALL_DATA_DIR) + table + " (the shipped tissue table)");
  }
  if (missing.empty())
  {
    why.clear();
    return true;
  }
  why = "the default dataset is incomplete; missing: ";
  for (size_t n = 0; n < missing.size(); ++n)
  {
    why += (n ? "; " : "") + missing[n];
  }
  return false;
}

bool vtkChainMailSession::LoadDefaultDataset(int stride)
{
  std::string scan, labels, tissues, why;
  if (!FindDefaultDataset(scan, labels, tissues, why))
  {
    return this->Fail(why);
  }
  BuildSettings b;
  std::fill_n(b.Stride, 3, std::max(1, stride));
  b.CropToLabels = true;
  this->SetBuildSettings(b);
  return this->LoadScan(scan) && this->LoadLabels(labels) && this->LoadTissueTable(tissues) &&
    this->BuildObject();
}

//------------------------------------------------------------------------------
void vtkChainMailSession::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "ScanPath: " << this->ScanPath << "\n";
  os << indent << "Series: " << this->Series << "\n";
  os << indent << "LabelsSource: " << this->LabelsSource << "\n";
  os << indent << "LabelsPath: " << this->LabelsPath << "\n";
  os << indent << "TissueTablePath: " << this->TissueTablePath << "\n";
  os << indent << "SessionPath: " << this->SessionPath << "\n";
  os << indent << "NumberOfElements: " << this->GetNumberOfElements() << "\n";
  os << indent << "NumberOfObstacles: " << this->Obstacles.size() << "\n";
  os << indent << "RelaxationPlaying: " << this->RelaxationPlaying << "\n";
  os << indent << "RelaxationSweepsPerStep: " << this->RelaxationSweepsPerStep << "\n";
  os << indent << "RelaxationTolerance: " << this->RelaxationTolerance << "\n";
  os << indent << "UpdateDeformedImage: " << this->UpdateDeformedImage << "\n";
  os << indent << "DeformedImageCellsPerUpdate: " << this->DeformedImageCellsPerUpdate << "\n";
  os << indent << "SliceIndices: ";
  if (this->SliceIndicesSet)
  {
    os << this->SliceIndices[0] << " " << this->SliceIndices[1] << " " << this->SliceIndices[2]
       << "\n";
  }
  else
  {
    os << "(whole volume)\n";
  }
  os << indent << "UndoSteps: " << this->Internals->History->GetNumberOfUndoSteps() << "\n";
}
