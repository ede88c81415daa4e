// The worker-thread parts of vtkChainMailSessionTask: each touches only the task's own
// inputs (copies, or images the session never modifies in place) and results.
#include "vtkChainMailSessionInternals.h"

#include "vtkAlgorithm.h"
#include "vtkCallbackCommand.h"
#include "vtkChainMailImageToGrid.h"
#include "vtkChainMailLattice.h"
#include "vtkChainMailOutputFile.h"
#include "vtkChainMailScanReader.h"
#include "vtkChainMailScanSegmentation.h"
#include "vtkChainMailScanWriter.h"
#include "vtkCommand.h"
#include "vtkErrorCode.h"
#include "vtkIdList.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkXMLStructuredGridWriter.h"

#include <chrono>
#include <filesystem>
#include <map>
#include <new>
#include <set>
#include <sstream>

namespace
{
using namespace chainmail::session;

// Forwards an algorithm's progress into [Lo, Hi] of the task's, and aborts the algorithm
// (on the worker thread, where it runs) once the task's Abort() was called.
class StageProgress
{
public:
  StageProgress(vtkChainMailSessionTask* task, vtkAlgorithm* algorithm, double lo, double hi)
    : Task(task)
    , Algorithm(algorithm)
    , Lo(lo)
    , Hi(hi)
  {
    this->Command->SetClientData(this);
    this->Command->SetCallback(
      [](vtkObject*, unsigned long, void* client, void* call)
      {
        auto* self = static_cast<StageProgress*>(client);
        const double p = call ? *static_cast<double*>(call) : 0.0;
        if (!self->Task->ReportProgress(self->Lo + (self->Hi - self->Lo) * p))
        {
          self->Algorithm->SetAbortExecute(1);
        }
      });
    this->Tag = algorithm->AddObserver(vtkCommand::ProgressEvent, this->Command);
    task->ReportProgress(lo);
  }
  ~StageProgress()
  {
    this->Algorithm->RemoveObserver(this->Tag);
    this->Task->ReportProgress(this->Hi);
  }
  StageProgress(const StageProgress&) = delete;
  void operator=(const StageProgress&) = delete;

private:
  vtkChainMailSessionTask* Task;
  vtkAlgorithm* Algorithm;
  double Lo, Hi;
  vtkNew<vtkCallbackCommand> Command;
  unsigned long Tag = 0;
};

vtkSmartPointer<vtkImageData> Detached(vtkImageData* image)
{
  auto copy = vtkSmartPointer<vtkImageData>::New();
  copy->ShallowCopy(image);
  return copy;
}
}

vtkSmartPointer<vtkImageData> chainmail::session::LabelsOnScanGrid(
  vtkImageData* labels, vtkImageData* scan)
{
  int a[3], b[3];
  if (!labels || !scan)
  {
    return nullptr;
  }
  labels->GetDimensions(a);
  scan->GetDimensions(b);
  if (!std::equal(a, a + 3, b))
  {
    return nullptr;
  }
  vtkSmartPointer<vtkImageData> copy = Detached(labels);
  copy->SetExtent(scan->GetExtent());
  copy->SetOrigin(scan->GetOrigin());
  copy->SetSpacing(scan->GetSpacing());
  copy->SetDirectionMatrix(scan->GetDirectionMatrix());
  return copy;
}

namespace
{
using namespace chainmail::session;

bool ReadImage(vtkChainMailSessionTask* task, const std::string& path, const std::string& series,
  double lo, double hi, vtkSmartPointer<vtkImageData>& image, std::string& format,
  std::string& seriesRead, std::string& why)
{
  std::error_code ec;
  if (path.empty())
  {
    why = "no file given";
    return false;
  }
  if (!std::filesystem::exists(path, ec))
  {
    why = Quote(path) + " does not exist";
    return false;
  }
  vtkNew<vtkChainMailScanReader> reader;
  reader->SetFileName(path.c_str());
  if (!series.empty())
  {
    reader->SetSeriesIdentifier(series.c_str());
  }
  {
    StageProgress progress(task, reader, lo, hi);
    reader->Update();
  }
  vtkImageData* out = reader->GetOutput();
  if (!reader->GetLastError().empty() || !out || out->GetNumberOfPoints() == 0 ||
    !out->GetPointData()->GetScalars())
  {
    why = "cannot read " + Quote(path) + ": " +
      (reader->GetLastError().empty() ? std::string("no image in it") : reader->GetLastError());
    return false;
  }
  image = Detached(out);
  format = reader->GetFormat();
  seriesRead = reader->GetSeriesRead();
  return true;
}

bool CheckLabels(vtkImageData* scan, vtkImageData* labels, std::string& why)
{
  vtkDataArray* s = labels->GetPointData()->GetScalars();
  const int type = s->GetDataType();
  if (type == VTK_FLOAT || type == VTK_DOUBLE || s->GetNumberOfComponents() != 1)
  {
    why = "a label map needs one integer value per voxel (this one is " +
      std::string(s->GetDataTypeAsString()) + " with " +
      std::to_string(s->GetNumberOfComponents()) + " components)";
    return false;
  }
  std::string geometry;
  if (scan && !vtkChainMailImageToGrid::SameGeometry(scan, labels, 1e-3, geometry))
  {
    why = "the label map does not match the scan: " + geometry;
    return false;
  }
  return true;
}

bool Segment(vtkChainMailSessionTask* task, vtkImageData* scan,
  const vtkChainMailSession::SegmentationSettings& s, double lo, double hi,
  vtkSmartPointer<vtkImageData>& labels, std::string& why)
{
  if (!scan)
  {
    why = "there is no scan to segment";
    return false;
  }
  int dims[3];
  scan->GetDimensions(dims);
  vtkNew<vtkChainMailScanSegmentation> seg;
  seg->SetInputData(Detached(scan));
  seg->SetMethod(s.Method);
  if (seg->GetMethod() != s.Method)
  {
    why = "unknown segmentation method " + std::to_string(s.Method);
    return false;
  }
  if (s.Method == vtkChainMailScanSegmentation::THRESHOLDS)
  {
    if (s.Thresholds.empty())
    {
      why = "the threshold method needs at least one range";
      return false;
    }
    for (const auto& t : s.Thresholds)
    {
      if (!(t.Lower < t.Upper) || t.Label < 1 || t.Label > 65535)
      {
        std::ostringstream err;
        err << "bad threshold range [" << t.Lower << ", " << t.Upper << ") -> " << t.Label
            << ": it needs lower < upper and a label 1..65535";
        why = err.str();
        return false;
      }
      seg->AddThreshold(t.Lower, t.Upper, t.Label);
    }
  }
  if (s.Method == vtkChainMailScanSegmentation::CONNECTED_THRESHOLD ||
    s.Method == vtkChainMailScanSegmentation::CONFIDENCE_CONNECTED)
  {
    for (int a = 0; a < 3; ++a)
    {
      if (s.Seed[a] < 0 || s.Seed[a] >= dims[a])
      {
        std::ostringstream err;
        err << "the seed voxel (" << s.Seed[0] << ", " << s.Seed[1] << ", " << s.Seed[2]
            << ") is outside the scan (" << dims[0] << "x" << dims[1] << "x" << dims[2] << ")";
        why = err.str();
        return false;
      }
    }
  }
  seg->SetNumberOfOtsuThresholds(s.NumberOfOtsuThresholds);
  seg->SetSeed(const_cast<int*>(s.Seed));
  seg->SetSeedLower(s.SeedLower);
  seg->SetSeedUpper(s.SeedUpper);
  seg->SetSeedLabel(s.SeedLabel);
  seg->SetConfidenceMultiplier(s.ConfidenceMultiplier);
  seg->SetConfidenceIterations(s.ConfidenceIterations);
  seg->SetSmoothingSigma(s.SmoothingSigma);
  seg->SetFillHoles(s.FillHoles);
  seg->SetKeepLargestComponent(s.KeepLargestComponent);
  {
    StageProgress progress(task, seg, lo, hi);
    seg->Update();
  }
  if (task->GetAbortRequested())
  {
    return false;
  }
  vtkImageData* out = seg->GetOutput();
  if (!seg->GetLastError().empty() || !out || out->GetNumberOfPoints() == 0)
  {
    why = "the segmentation failed: " +
      (seg->GetLastError().empty() ? std::string("no output") : seg->GetLastError());
    return false;
  }
  labels = Detached(out);
  return true;
}

// The labels present in a label map, in ascending order (0 excluded).
std::set<int> LabelsIn(vtkImageData* labels)
{
  std::set<int> found;
  vtkDataArray* s = labels->GetPointData()->GetScalars();
  std::vector<bool> seen(65536, false);
  const vtkIdType n = s->GetNumberOfTuples();
  for (vtkIdType id = 0; id < n; ++id)
  {
    const double v = s->GetComponent(id, 0);
    if (v > 0 && v < 65536 && !seen[static_cast<int>(v)])
    {
      seen[static_cast<int>(v)] = true;
      found.insert(static_cast<int>(v));
    }
  }
  return found;
}

struct BuiltObject
{
  vtkSmartPointer<vtkStructuredGrid> Rest;
  vtkSmartPointer<vtkChainMailFilter> Filter;
  vtkSmartPointer<vtkChainMailDeformedImage> Deformed;
  std::vector<vtkChainMailSession::Obstacle> Obstacles;
  std::vector<vtkSmartPointer<vtkImplicitFunction>> Functions;
  vtkSmartPointer<vtkUnsignedCharArray> Pins;
  std::string Warning;
};

// Obstacles the object's current state already breaks cannot be kept: with `strict` that
// is an error (a session restores exactly), otherwise they are dropped with a warning.
bool ApplyObstacles(BuiltObject& out, const std::vector<vtkChainMailSession::Obstacle>& obstacles,
  bool strict, std::string& why)
{
  vtkChainMailLattice* lattice = out.Filter->GetLattice();
  out.Obstacles.clear();
  out.Functions.clear();
  out.Filter->RemoveAllObstacles();
  std::ostringstream dropped;
  for (size_t n = 0; n < obstacles.size(); ++n)
  {
    auto f = MakeObstacleFunction(obstacles[n]);
    lattice->RemoveAllConstraints();
    if (!lattice->AddObstacle(f))
    {
      if (strict)
      {
        why = "obstacle " + std::to_string(n) +
          " no longer fits the object: " + lattice->GetLastError();
        return false;
      }
      dropped << (dropped.tellp() > 0 ? ", " : "") << n;
      continue;
    }
    out.Obstacles.push_back(obstacles[n]);
    out.Functions.push_back(f);
  }
  lattice->RemoveAllConstraints();
  if (dropped.tellp() > 0)
  {
    out.Warning += "obstacles that touch the new object were removed: " + dropped.str() + ". ";
  }
  for (const auto& f : out.Functions)
  {
    out.Filter->AddObstacle(f);
  }
  out.Filter->Update();
  if (!lattice->IsInitialized() || !out.Filter->GetLastError().empty())
  {
    why = "cannot apply the obstacles: " + out.Filter->GetLastError();
    return false;
  }
  return true;
}

// Scan + labels -> grid -> lattice (+ obstacles) -> deformed image. With `strict`, an
// obstacle that the object breaks is an error (a session restores exactly); otherwise it is
// dropped with a warning.
bool BuildObject(vtkChainMailSessionTask* task, vtkImageData* scan, vtkImageData* labels,
  vtkChainMailTissueTable* tissues, const vtkChainMailSession::BuildSettings& b,
  const std::vector<vtkChainMailSession::Obstacle>& obstacles, bool strict, double lo, double hi,
  BuiltObject& out, std::string& why)
{
  if (!scan)
  {
    why = "there is no scan to build the object from";
    return false;
  }
  if (!labels)
  {
    why = "the object needs a label map: load one or segment the scan";
    return false;
  }
  // Labels without a tissue get the default material, so that a fresh segmentation builds.
  std::ostringstream added;
  for (int label : LabelsIn(labels))
  {
    if (!tissues->FindTissue(label))
    {
      vtkChainMailTissueTable::Tissue t;
      t.Label = label;
      t.Name = "label " + std::to_string(label);
      tissues->SetTissue(t);
      added << (added.tellp() > 0 ? ", " : "") << label;
    }
  }
  if (added.tellp() > 0)
  {
    out.Warning += "labels without a tissue got the default soft tissue: " + added.str() + ". ";
  }
  for (int a = 0; a < 3; ++a)
  {
    if (b.Stride[a] < 1)
    {
      why = "the stride must be >= 1 on every axis";
      return false;
    }
  }
  const double span = hi - lo;
  vtkNew<vtkChainMailImageToGrid> grid;
  grid->SetInputData(Detached(scan));
  grid->SetLabelsData(Detached(labels));
  grid->SetStride(const_cast<int*>(b.Stride));
  grid->SetTargetElementCount(b.TargetElementCount);
  if (b.UseCrop)
  {
    grid->SetVOI(b.Crop);
  }
  grid->SetCropToLabels(b.CropToLabels);
  grid->SetTissueTable(tissues);
  grid->SetMaximumBytes(b.MaximumBytes);
  {
    StageProgress progress(task, grid, lo, lo + 0.35 * span);
    grid->Update();
  }
  if (task->GetAbortRequested())
  {
    return false;
  }
  if (!grid->GetLastError().empty() || grid->GetOutput()->GetNumberOfPoints() == 0)
  {
    why = "cannot build the object: " +
      (grid->GetLastError().empty() ? std::string("the grid is empty") : grid->GetLastError());
    return false;
  }
  out.Rest = vtkSmartPointer<vtkStructuredGrid>::New();
  out.Rest->ShallowCopy(grid->GetOutput());

  out.Filter = vtkSmartPointer<vtkChainMailFilter>::New();
  out.Filter->SetInputData(out.Rest);
  out.Filter->SetLabelArrayName("Label");
  out.Filter->SetTissueTable(tissues);
  {
    StageProgress progress(task, out.Filter, lo + 0.35 * span, lo + 0.6 * span);
    out.Filter->Update();
  }
  if (task->GetAbortRequested())
  {
    return false;
  }
  vtkChainMailLattice* lattice = out.Filter->GetLattice();
  if (!lattice->IsInitialized())
  {
    why = "cannot build the object: " + out.Filter->GetLastError();
    return false;
  }
  if (!ApplyObstacles(out, obstacles, strict, why))
  {
    return false;
  }
  out.Pins = vtkSmartPointer<vtkUnsignedCharArray>::New();
  out.Pins->SetName("Pinned");
  out.Pins->SetNumberOfTuples(out.Rest->GetNumberOfPoints());
  out.Pins->FillValue(0);
  out.Filter->SetPinnedMask(out.Pins); // pinned with the anchored tissues (issue 14)

  out.Deformed = vtkSmartPointer<vtkChainMailDeformedImage>::New();
  out.Deformed->SetInputConnection(out.Filter->GetOutputPort());
  out.Deformed->SetScanData(Detached(scan));
  // The overlay over the deformed anatomy: the labels deformed in the same pass.
  out.Deformed->SetLabelsData(LabelsOnScanGrid(labels, scan));
  {
    StageProgress progress(task, out.Deformed, lo + 0.6 * span, hi);
    out.Deformed->Update();
  }
  if (task->GetAbortRequested())
  {
    return false;
  }
  if (!out.Deformed->GetLastError().empty())
  {
    why = "cannot resample the scan through the object: " + out.Deformed->GetLastError();
    return false;
  }
  return true;
}

vtkSmartPointer<vtkDataArray> CopyOf(vtkDataArray* a)
{
  vtkSmartPointer<vtkDataArray> copy;
  copy.TakeReference(a->NewInstance());
  copy->DeepCopy(a);
  return copy;
}

bool WriteObject(vtkStructuredGrid* grid, const std::string& path, std::string& why)
{
  // The folder and the name are checked first, with the OS's reason: VTK writers report only
  // an error code.
  vtkNew<vtkChainMailOutputFile> output;
  if (!output->Open(path))
  {
    why = "cannot write " + output->GetLastError();
    return false;
  }
  vtkNew<vtkXMLStructuredGridWriter> writer;
  writer->SetInputData(grid);
  writer->SetFileName(output->GetTemporaryPath().c_str());
  writer->SetCompressorTypeToLZ4();
  if (writer->Write() != 1 || writer->GetErrorCode() != 0)
  {
    const unsigned long code = writer->GetErrorCode();
    why = "cannot write " + Quote(path) + ": " +
      (code == vtkErrorCode::OutOfDiskSpaceError ? std::string("the disk is full")
                                                 : vtkErrorCode::GetStringFromErrorCode(code));
    return false;
  }
  if (!output->Commit())
  {
    why = "cannot write " + output->GetLastError();
    return false;
  }
  return true;
}

bool WriteImage(vtkImageData* image, const std::string& path, std::string& why)
{
  if (vtkChainMailScanReader::GetFileFormat(path).empty())
  {
    why = "cannot tell the format of " + Quote(path) +
      ": use .nrrd, .nhdr, .mha, .mhd, .nii or .nii.gz";
    return false;
  }
  vtkNew<vtkChainMailScanWriter> writer;
  writer->SetInputData(image);
  writer->SetFileName(path.c_str());
  writer->Write();
  if (!writer->GetLastError().empty())
  {
    why = "cannot write " + Quote(path) + ": " + writer->GetLastError();
    return false;
  }
  return true;
}
}

//------------------------------------------------------------------------------
bool vtkChainMailSessionTask::Run()
{
  int expected = PENDING;
  if (!this->State.compare_exchange_strong(expected, RUNNING))
  {
    if (expected != FAILED) // a task made failed keeps its own reason
    {
      this->Error = "the task was already run";
    }
    return false;
  }
  this->InvokeEvent(vtkCommand::StartEvent);
  const auto start = std::chrono::steady_clock::now();
  bool ok = false;
  try
  {
    ok = this->Execute();
  }
  catch (const std::bad_alloc&)
  {
    this->Error = "out of memory (try a larger stride or a crop box)";
    ok = false;
  }
  catch (const std::exception& e)
  {
    this->Error = e.what();
    ok = false;
  }
  this->RunMilliseconds =
    std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  if (this->AbortRequested.load())
  {
    this->Error = "cancelled";
    this->State.store(ABORTED);
    ok = false;
  }
  else
  {
    this->State.store(ok ? SUCCEEDED : FAILED);
    if (ok)
    {
      this->ReportProgress(1.0);
    }
  }
  this->InvokeEvent(vtkCommand::EndEvent);
  return ok;
}

bool vtkChainMailSessionTask::Execute()
{
  vtkInternals& in = *this->Internals;
  std::string& why = this->Error;
  switch (this->Kind)
  {
    case LOAD_SCAN:
      if (!ReadImage(
            this, this->Path, in.Series, 0.0, 0.9, in.Image, in.Format, in.SeriesRead, why))
      {
        return false;
      }
      in.Checksum = ImageChecksum(in.Image);
      return true;

    case LOAD_LABELS:
    {
      std::string format, series;
      if (!ReadImage(this, this->Path, "", 0.0, 0.9, in.Image, format, series, why))
      {
        return false;
      }
      if (!CheckLabels(in.Scan, in.Image, why))
      {
        why = Quote(this->Path) + ": " + why;
        return false;
      }
      in.Checksum = ImageChecksum(in.Image);
      return true;
    }

    case SEGMENT:
      if (!Segment(this, in.Scan, in.Segmentation, 0.0, 0.95, in.Image, why))
      {
        return false;
      }
      in.Checksum = ImageChecksum(in.Image);
      return true;

    case BUILD:
    {
      BuiltObject built;
      if (!BuildObject(this, in.Scan, in.Labels, in.Tissues, in.Build, in.Obstacles, false, 0.0,
            0.95, built, why))
      {
        return false;
      }
      in.Rest = built.Rest;
      in.Filter = built.Filter;
      in.DeformedImage = built.Deformed;
      in.KeptObstacles = built.Obstacles;
      in.ObstacleFunctions = built.Functions;
      in.Pins = built.Pins;
      in.Shadow = CopyOf(built.Filter->GetLattice()->GetPoints()->GetData());
      in.Warning = built.Warning;
      return true;
    }

    case OPEN_SESSION:
    {
      SessionFileData& d = in.File;
      std::string text;
      if (!ReadTextFile(this->Path, "session file", text, why))
      {
        return false;
      }
      if (!ParseSessionFile(text, d, why))
      {
        why = Quote(this->Path) + ": " + why;
        return false;
      }
      std::error_code ec;
      if (!std::filesystem::exists(d.ScanPath, ec))
      {
        why = "the session's scan " + Quote(d.ScanPath) + " is missing";
        return false;
      }
      std::string series;
      if (!ReadImage(
            this, d.ScanPath, d.Series, 0.0, 0.25, in.OpenedScan, in.OpenedScanFormat, series, why))
      {
        why = "the session's scan: " + why;
        return false;
      }
      if (ImageChecksum(in.OpenedScan) != d.ScanChecksum)
      {
        why = "the scan " + Quote(d.ScanPath) +
          " changed since the session was saved (its voxels differ): refusing to restore a "
          "deformation of other data";
        return false;
      }
      if (d.LabelsSource == "file")
      {
        std::string format;
        if (!std::filesystem::exists(d.LabelsPath, ec))
        {
          why = "the session's label map " + Quote(d.LabelsPath) + " is missing";
          return false;
        }
        if (!ReadImage(this, d.LabelsPath, "", 0.25, 0.4, in.OpenedLabels, format, series, why) ||
          !CheckLabels(in.OpenedScan, in.OpenedLabels, why))
        {
          why = "the session's label map: " + why;
          return false;
        }
      }
      else if (d.LabelsSource == "segmentation")
      {
        if (!Segment(this, in.OpenedScan, d.Segmentation, 0.25, 0.4, in.OpenedLabels, why))
        {
          why = "segmenting the scan again: " + why;
          return false;
        }
      }
      if (in.OpenedLabels && ImageChecksum(in.OpenedLabels) != d.LabelsChecksum)
      {
        why = d.LabelsSource == "file"
          ? "the label map " + Quote(d.LabelsPath) + " changed since the session was saved"
          : "segmenting the scan again gave other labels than the session's";
        return false;
      }
      in.Tissues = vtkSmartPointer<vtkChainMailTissueTable>::New();
      if (!in.Tissues->ParseJSON(d.TissuesJSON))
      {
        why = "the session's tissue table: " + in.Tissues->GetLastError();
        return false;
      }
      if (!d.HasObject)
      {
        in.KeptObstacles = d.Obstacles;
        return true;
      }
      BuiltObject built;
      // Obstacles go in once the state is restored: they fit the deformed shape.
      if (!BuildObject(this, in.OpenedScan, in.OpenedLabels, in.Tissues, d.Build, {}, true, 0.4,
            0.95, built, why))
      {
        why = "rebuilding the session's object: " + why;
        return false;
      }
      int dims[3];
      built.Rest->GetDimensions(dims);
      vtkDataArray* rest = built.Rest->GetPoints()->GetData();
      if (!std::equal(dims, dims + 3, d.Dimensions) || ArrayChecksum(rest) != d.RestChecksum)
      {
        why = "the rebuilt object differs from the session's (grid size or rest positions)";
        return false;
      }
      vtkSmartPointer<vtkDataArray> state;
      if (!DecodeState(d, rest, state, why))
      {
        return false;
      }
      vtkChainMailLattice* lattice = built.Filter->GetLattice();
      if (!lattice->SetState(state))
      {
        why = "the session's deformation state: " + lattice->GetLastError();
        return false;
      }
      const vtkIdType n = built.Rest->GetNumberOfPoints();
      for (vtkIdType id : d.Pins)
      {
        if (id < 0 || id >= n)
        {
          why = "the session pins element " + std::to_string(id) + ", outside the object";
          return false;
        }
        built.Pins->SetValue(id, 1);
      }
      if (!d.Pins.empty())
      {
        built.Pins->Modified(); // the filter's PinnedMask
        built.Filter->Update();
        if (!built.Filter->GetLastError().empty())
        {
          why = "the session's pins: " + built.Filter->GetLastError();
          return false;
        }
      }
      for (const auto* stack : { &d.Undo, &d.Redo })
      {
        for (const auto& r : *stack)
        {
          const bool sizes =
            r.Before.size() == 3 * r.Ids.size() && r.After.size() == 3 * r.Ids.size();
          const bool inRange = std::all_of(r.Ids.begin(), r.Ids.end(),
                                 [&](vtkIdType id) { return id >= 0 && id < n; }) &&
            std::all_of(r.PinsFlipped.begin(), r.PinsFlipped.end(),
              [&](vtkIdType id) { return id >= 0 && id < n; });
          if (!sizes || !inRange)
          {
            why = "the session's undo step \"" + r.Label + "\" does not fit the object";
            return false;
          }
        }
      }
      built.Filter->Modified();
      if (!ApplyObstacles(built, d.Obstacles, true, why))
      {
        why = "the session's obstacles: " + why;
        return false;
      }
      built.Deformed->Update();
      in.Rest = built.Rest;
      in.Filter = built.Filter;
      in.DeformedImage = built.Deformed;
      in.KeptObstacles = built.Obstacles;
      in.ObstacleFunctions = built.Functions;
      in.Pins = built.Pins;
      in.Shadow = CopyOf(lattice->GetPoints()->GetData());
      in.Warning = built.Warning;
      return true;
    }

    case SAVE_SESSION:
    {
      std::string text;
      this->ReportProgress(0.1);
      if (!FormatSessionFile(in.File, in.State, in.RestPoints, text, why))
      {
        return false;
      }
      if (!this->ReportProgress(0.7))
      {
        return false;
      }
      return WriteFileAtomically(this->Path, text, why);
    }

    case SAVE_OBJECT:
      this->ReportProgress(0.1);
      return WriteObject(in.Deformed, this->Path, why);

    case SAVE_DEFORMED_SCAN:
    {
      vtkNew<vtkChainMailDeformedImage> resample;
      resample->SetInputData(0, in.Deformed);
      resample->SetScanData(in.Scan);
      {
        StageProgress progress(this, resample, 0.0, 0.7);
        resample->Update();
      }
      if (this->GetAbortRequested())
      {
        return false;
      }
      if (!resample->GetLastError().empty())
      {
        why = "cannot resample the scan: " + resample->GetLastError();
        return false;
      }
      return WriteImage(Detached(resample->GetOutput()), this->Path, why);
    }

    case SAVE_LABELS:
      this->ReportProgress(0.1);
      return WriteImage(in.Labels, this->Path, why);

    default:
      why = "nothing to do";
      return false;
  }
}
