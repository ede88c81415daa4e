// chainmail: deform a structured grid by scripted 3D ChainMail moves.
//
//   chainmail deform INPUT -o OUTPUT.vts --moves MOVES.txt
//     [--compression C] [--stretch S] [--shear H] [--pinned ARRAYNAME|IMAGE]
//     [--labels ARRAYNAME [--tissues TABLE.json]] [--pin-labels L1,L2,...]
//     [--relax N] [--release-relax N]
//     [--walls xmin,xmax,ymin,ymax,zmin,zmax] [--sphere cx,cy,cz,r ...]
//     [--plane ox,oy,oz,nx,ny,nz ...] [--stats]
//
// Exit status: 0 success, 1 bad input (one "chainmail: ..." line on stderr), 2 usage error
// (chainmailOptions.h: the command line's own mistakes, bad option values among them).

#include "chainmailFiles.h"
#include "chainmailGrid.h"
#include "chainmailOptions.h"
#include "chainmailParse.h"
#include "chainmailPins.h"
#include "chainmailScan.h"

#include "vtkAbstractArray.h"
#include "vtkChainMailFilter.h"
#include "vtkChainMailLattice.h"
#include "vtkChainMailMoveList.h"
#include "vtkChainMailTissueTable.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPlane.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkSphere.h"
#include "vtkStructuredGrid.h"
#include "vtkType.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include <sys/stat.h>

namespace
{
using chainmail::DeformOptions;
using chainmail::Failure;
using chainmail::Quote;
using Move = vtkChainMailMoveList::Entry;

bool IsIntegerType(int type)
{
  switch (type)
  {
    case VTK_CHAR:
    case VTK_SIGNED_CHAR:
    case VTK_UNSIGNED_CHAR:
    case VTK_SHORT:
    case VTK_UNSIGNED_SHORT:
    case VTK_INT:
    case VTK_UNSIGNED_INT:
    case VTK_LONG:
    case VTK_UNSIGNED_LONG:
    case VTK_LONG_LONG:
    case VTK_UNSIGNED_LONG_LONG:
    case VTK_ID_TYPE:
      return true;
    default:
      return false;
  }
}

// --pinned and --labels name an integer point-data array of one component.
void CheckIntegerArray(
  vtkStructuredGrid* grid, const char* option, const std::string& name, const std::string& input)
{
  vtkAbstractArray* array = grid->GetPointData()->GetAbstractArray(name.c_str());
  const std::string what = std::string(option) + " " + Quote(name) + ": ";
  if (!array)
  {
    struct stat st;
    const bool isFile = std::string(option) == "--pinned" && stat(name.c_str(), &st) == 0;
    throw Failure(what + "input " + Quote(input) + " has no point-data array of that name" +
      (isFile ? " (a pin image applies to scan inputs only; a grid names its array)" : ""));
  }
  if (!IsIntegerType(array->GetDataType()) || array->GetNumberOfComponents() != 1)
  {
    throw Failure(what + "the array is " + array->GetDataTypeAsString() + " with " +
      std::to_string(array->GetNumberOfComponents()) +
      " component(s); it must be an integer array of 1 component");
  }
}

// A filter message as the tail of ours: "Bad walls: ... ." -> "bad walls: ...". The VTK
// error stands in should the filter ever fail without a message.
std::string Reason(std::string why)
{
  if (why.empty())
  {
    why = chainmail::TakeVTKError();
  }
  while (!why.empty() && (why.back() == '.' || why.back() == ' '))
  {
    why.pop_back();
  }
  if (why.empty())
  {
    return "unknown error";
  }
  why[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(why[0])));
  return why;
}

vtkSmartPointer<vtkChainMailTissueTable> ReadTissues(const std::string& path)
{
  chainmail::CheckReadableFile(path, "tissue table", /*allowEmpty=*/true);
  auto table = vtkSmartPointer<vtkChainMailTissueTable>::New();
  if (!table->ReadJSON(path))
  {
    // The path quoted our way, then the table's reason.
    throw Failure("tissue table " + Quote(path) + ": " + table->GetLastErrorReason());
  }
  for (const std::string& warning : table->GetWarnings())
  {
    std::fprintf(
      stderr, "chainmail: warning: tissue table %s: %s\n", Quote(path).c_str(), warning.c_str());
  }
  return table;
}

// "MOVES:LINE: " for a message about one line of the moves file.
std::string Where(const DeformOptions& opt, const Move& m)
{
  return opt.Moves + ":" + std::to_string(m.Line) + ": ";
}

// The moves file through the one MOVES parser (the viewer's too): moves and cuts, in file
// order.
std::vector<Move> ReadMoves(const DeformOptions& opt)
{
  vtkNew<vtkChainMailMoveList> list;
  if (!list->ReadFile(opt.Moves))
  {
    throw Failure(list->GetLastError());
  }
  std::vector<Move> moves;
  for (int n = 0; n < list->GetNumberOfEntries(); ++n)
  {
    moves.push_back(list->GetEntry(n));
  }
  return moves;
}

bool IsCut(const Move& m)
{
  return m.Kind == vtkChainMailMoveList::CUT;
}

void CheckIndices(const std::vector<Move>& moves, const DeformOptions& opt, const int d[3])
{
  for (const Move& m : moves)
  {
    if (IsCut(m))
    {
      continue;
    }
    const int* ijk = m.Index;
    if (ijk[0] < 0 || ijk[1] < 0 || ijk[2] < 0 || ijk[0] >= d[0] || ijk[1] >= d[1] ||
      ijk[2] >= d[2])
    {
      throw Failure(Where(opt, m) + "element (" + std::to_string(ijk[0]) + "," +
        std::to_string(ijk[1]) + "," + std::to_string(ijk[2]) + ") is outside the grid of " +
        std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" + std::to_string(d[2]) + " points");
    }
  }
}

//------------------------------------------------------------------------------
// deform, step by step: the command line against the input's kind, the files, the grid, the
// filter and its constraints, the moves, the outputs.

// Scan-only and grid-only options (which the input's kind decides); fills `scan` for a scan.
void CheckInputKind(const DeformOptions& opt, bool scanInput, chainmail::ScanGridOptions& scan)
{
  if (scanInput)
  {
    if (opt.UsePinned && opt.Pinned.empty())
    {
      throw Failure("--pinned needs a pin image file for a scan input (non-zero = pinned)");
    }
    scan.Pinned = opt.UsePinned ? opt.Pinned : std::string();
    scan.Scan = opt.Input;
    scan.Series = opt.Series;
    scan.Labels = opt.UseLabels ? opt.Labels : std::string();
    scan.Stride = opt.Stride;
    scan.Crop = opt.Crop;
    scan.ResampleLabels = opt.ResampleLabels;
    chainmail::CheckScanGridOptions(scan);
    if (!opt.DeformedImage.empty())
    {
      chainmail::CheckScanOutput("--deformed-image", opt.DeformedImage);
    }
    if (opt.UseLabels && opt.Labels.empty())
    {
      throw Failure("--labels needs a label-map file for a scan input");
    }
    if (opt.ResampleLabels && !opt.UseLabels)
    {
      throw Failure("--resample-labels applies to scan inputs with a label-map file (--labels)");
    }
    return;
  }
  for (const auto& scanOnly : { std::make_pair("--stride", &opt.Stride),
         std::make_pair("--crop", &opt.Crop), std::make_pair("--series", &opt.Series) })
  {
    if (!scanOnly.second->empty())
    {
      throw Failure(std::string(scanOnly.first) +
        " applies to scan inputs (NRRD, MetaImage, NIfTI, DICOM), not to " + Quote(opt.Input));
    }
  }
  if (opt.ResampleLabels)
  {
    throw Failure("--resample-labels applies to scan inputs with a label-map file");
  }
  if (!opt.DeformedImage.empty())
  {
    throw Failure("--deformed-image applies to scan inputs (it resamples the scan)");
  }
  chainmail::CheckGridFile(opt.Input);
}

// The files no output may replace (also through a link); `imageInputs` adds the grid output,
// which the deformed image must not be either (links, "a/../b"). Checked before any work.
void CheckOutputs(const DeformOptions& opt, bool scanInput, chainmail::ProtectedPaths& inputs,
  chainmail::ProtectedPaths& imageInputs)
{
  inputs = { { opt.Moves, "moves file" } };
  if (scanInput)
  {
    chainmail::ProtectScan(inputs, opt.Input, "scan");
  }
  else
  {
    inputs.emplace_back(opt.Input, "input");
  }
  if (opt.UseTissues)
  {
    inputs.emplace_back(opt.Tissues, "tissue table");
  }
  if (scanInput && opt.UseLabels)
  {
    chainmail::ProtectScan(inputs, opt.Labels, "label map");
  }
  if (scanInput && opt.UsePinned)
  {
    chainmail::ProtectScan(inputs, opt.Pinned, "pin image");
  }
  if (chainmail::Extension(opt.Output) != ".vts")
  {
    throw Failure(
      "output " + Quote(opt.Output) + " must end in .vts: deform writes a VTK XML structured grid");
  }
  chainmail::CheckOutput("", opt.Output, inputs);
  imageInputs = inputs;
  imageInputs.emplace_back(opt.Output, "output");
  if (!opt.DeformedImage.empty())
  {
    chainmail::CheckOutput("--deformed-image", opt.DeformedImage, imageInputs);
  }
}

// The point-data arrays a grid input's options name.
void CheckGridArrays(vtkStructuredGrid* grid, const DeformOptions& opt)
{
  if (opt.UsePinned)
  {
    CheckIntegerArray(grid, "--pinned", opt.Pinned, opt.Input);
  }
  if (opt.UseLabels)
  {
    // The filter would take a float array as labels; a fractional label is a mistake.
    CheckIntegerArray(grid, "--labels", opt.Labels, opt.Input);
    chainmail::CheckLabelRange(
      vtkArrayDownCast<vtkDataArray>(grid->GetPointData()->GetAbstractArray(opt.Labels.c_str())),
      "--labels " + Quote(opt.Labels));
  }
}

// Update the filter after a new constraint; a rest shape that already breaks it fails.
void ApplyConstraint(vtkChainMailFilter* filter, const char* option, const std::string& value)
{
  filter->Update();
  if (!filter->GetLattice()->IsInitialized() || !filter->GetLastError().empty())
  {
    throw Failure(std::string(option) + " " + Quote(value) + ": " + Reason(filter->GetLastError()));
  }
}

// Constraints one at a time, so that a failure names the option that caused it.
void ApplyConstraints(vtkChainMailFilter* filter, const DeformOptions& opt)
{
  if (opt.UseWalls)
  {
    filter->SetWalls((opt.Walls));
    ApplyConstraint(filter, "--walls", opt.WallsText);
  }
  for (std::size_t n = 0; n < opt.Spheres.size(); ++n)
  {
    vtkNew<vtkSphere> sphere;
    sphere->SetCenter((opt.Spheres[n].Center));
    sphere->SetRadius(opt.Spheres[n].Radius);
    filter->AddObstacle(sphere);
    ApplyConstraint(filter, "--sphere", opt.SphereTexts[n]);
  }
  for (std::size_t n = 0; n < opt.Planes.size(); ++n)
  {
    vtkNew<vtkPlane> plane;
    plane->SetOrigin((opt.Planes[n].Origin));
    plane->SetNormal((opt.Planes[n].Normal));
    filter->AddObstacle(plane);
    ApplyConstraint(filter, "--plane", opt.PlaneTexts[n]);
  }
}

// The filter on `grid` with the options' limits, pins and labels, its lattice built (outside
// the timed moves: this is where a bad rest shape or bad labels show up), its constraints set.
void SetUpFilter(vtkChainMailFilter* filter, vtkStructuredGrid* grid, const DeformOptions& opt,
  bool scanInput, const std::string& labelArray, vtkChainMailTissueTable* tissues)
{
  filter->SetInputData(grid);
  if (!tissues)
  {
    filter->SetCompression((opt.Compression));
    filter->SetStretch((opt.Stretch));
    filter->SetShear((opt.Shear));
  }
  if (opt.UsePinned)
  {
    filter->SetPinnedArrayName(scanInput ? "Pinned" : opt.Pinned.c_str());
  }
  if (opt.UseLabels)
  {
    filter->SetLabelArrayName(labelArray.c_str());
    filter->SetTissueTable(tissues);
  }
  chainmail::TakeVTKError();
  filter->Update();
  if (!filter->GetLattice()->IsInitialized())
  {
    throw Failure("input " + Quote(opt.Input) + ": " + Reason(filter->GetLastError()));
  }
  ApplyConstraints(filter, opt);
}

// The smallest rest length along an axis that has links.
double SmallestRestLength(vtkChainMailLattice* lattice, const int dims[3])
{
  double restLength = 0.0;
  for (int a = 0; a < 3; ++a)
  {
    if (dims[a] > 1)
    {
      const double h = lattice->GetRestLength(a);
      restLength = restLength > 0.0 ? std::min(restLength, h) : h;
    }
  }
  return restLength;
}

std::string Number(double v)
{
  char text[32];
  std::snprintf(text, sizeof(text), "%g", v);
  return std::string(text);
}

// Coordinates the point precision cannot resolve to a thousandth of a rest length would
// give links that break their limits (or inf) with exit 0: refuse them, naming the fix.
// The rule is the lattice's (vtkChainMailLattice::IsResolvable, which Move() also applies
// for the viewer and Python); checked here first to fail before any move, with the line.
void CheckResolvable(vtkStructuredGrid* grid, double restLength, const std::vector<Move>& moves,
  const DeformOptions& opt)
{
  const bool floatPoints = grid->GetPoints()->GetDataType() == VTK_FLOAT;
  const double epsilon = floatPoints ? 1.0 / (1 << 23) : 1.0 / (1LL << 52); // for the message
  double bounds[6];
  grid->GetBounds(bounds);
  double reach = 0.0;
  for (double b : bounds)
  {
    reach = std::max(reach, std::fabs(b));
  }
  const std::string precision = floatPoints ? "float" : "double";
  const std::string remedy = floatPoints
    ? "write the grid with double (Float64) points or move it nearer the origin"
    : "move the grid nearer the origin";
  std::string unresolved;
  if (!vtkChainMailLattice::IsResolvable(reach, restLength, floatPoints, unresolved))
  {
    throw Failure("input " + Quote(opt.Input) + ": its " + precision + " points lie up to " +
      Number(reach) + " from the origin, where " + precision + " resolves only " +
      Number(reach * epsilon) + ", more than 1/1000 of its rest length " + Number(restLength) +
      "; " + remedy);
  }
  for (const Move& m : moves)
  {
    if (IsCut(m))
    {
      continue; // a blade only selects links: it puts no element anywhere
    }
    const double far =
      std::max({ std::fabs(m.Target[0]), std::fabs(m.Target[1]), std::fabs(m.Target[2]) });
    if (!vtkChainMailLattice::IsResolvable(far, restLength, floatPoints, unresolved))
    {
      throw Failure(Where(opt, m) + "the target (" + Number(m.Target[0]) + ", " +
        Number(m.Target[1]) + ", " + Number(m.Target[2]) +
        ") is too far from the origin for the grid's " + precision + " points: they resolve only " +
        Number(far * epsilon) + " there, more than 1/1000 of the rest length " +
        Number(restLength) + "; " + remedy);
    }
  }
}

struct Timings
{
  double TotalMs = 0.0;
  double MaxMs = 0.0;
  double RelaxMs = 0.0;
  double BuildMs = 0.0;
  double CutMs = 0.0;
  long long Moved = 0;
  long long Severed = 0; // by the blade (cut lines)
  long long Torn = 0;    // by tearing (tear_stretch), inside moves
  std::size_t Cuts = 0;
  std::size_t PinnedGrabs = 0;
};

// The moves in order, each followed by its relaxation, then the release relaxation.
// Relaxation stops once a sweep moves no element further than `tolerance`.
void RunMoves(vtkChainMailFilter* filter, const std::vector<Move>& moves, const DeformOptions& opt,
  double tolerance, Timings& t)
{
  using Clock = std::chrono::steady_clock;
  auto since = [](Clock::time_point start)
  { return std::chrono::duration<double, std::milli>(Clock::now() - start).count(); };
  auto relax = [&](int sweeps, const int* held)
  {
    const Clock::time_point start = Clock::now();
    const int done = held ? filter->Relax(sweeps, tolerance, held[0], held[1], held[2])
                          : filter->Relax(sweeps, tolerance);
    t.RelaxMs += since(start);
    if (done < 0)
    {
      throw Failure("the relaxation failed: " + Reason(filter->GetLastError()));
    }
  };
  vtkChainMailLattice* lattice = filter->GetLattice();
  for (const Move& m : moves)
  {
    if (IsCut(m))
    {
      const Clock::time_point start = Clock::now();
      const double* b = m.Blade;
      t.Severed += filter->Cut(b, b + 3, b + 6, b + 9);
      t.CutMs += since(start);
      ++t.Cuts;
      const std::string& why = lattice->GetLastError();
      if (!why.empty())
      {
        throw Failure(Where(opt, m) + why);
      }
      continue;
    }
    const Clock::time_point start = Clock::now();
    const double fraction = filter->MoveElement(m.Index[0], m.Index[1], m.Index[2], m.Target);
    const double ms = since(start);
    if (fraction < 0.0)
    {
      // The lattice's message is the bare reason; the filter's adds its own prefix.
      const std::string& why = lattice->GetLastError();
      throw Failure(Where(opt, m) + (why.empty() ? Reason(filter->GetLastError()) : why));
    }
    t.TotalMs += ms;
    t.MaxMs = std::max(t.MaxMs, ms);
    t.Moved += lattice->GetLastMovedCount();
    t.Torn += lattice->GetLastTornCount();
    const int* d = lattice->GetDimensions();
    const vtkIdType id = m.Index[0] +
      static_cast<vtkIdType>(d[0]) * (m.Index[1] + static_cast<vtkIdType>(d[1]) * m.Index[2]);
    if (lattice->IsPinned(id) && t.PinnedGrabs++ == 0)
    {
      // A grab of a pinned element moves nothing: say so once, not once per line.
      std::fprintf(stderr,
        "chainmail: warning: %selement (%d, %d, %d) is pinned: its moves leave the object as "
        "it is\n",
        Where(opt, m).c_str(), m.Index[0], m.Index[1], m.Index[2]);
    }
    if (opt.RelaxSweeps > 0)
    {
      relax(opt.RelaxSweeps, m.Index);
    }
  }
  if (t.PinnedGrabs > 1)
  {
    std::fprintf(stderr, "chainmail: warning: %zu moves grabbed pinned elements\n", t.PinnedGrabs);
  }
  if (opt.ReleaseSweeps > 0)
  {
    relax(opt.ReleaseSweeps, nullptr);
  }
  filter->Update();
  if (!lattice->IsInitialized())
  {
    throw Failure("the deformation failed: " + Reason(filter->GetLastError()));
  }
}

void PrintStats(vtkChainMailFilter* filter, std::size_t moves, const Timings& t,
  const DeformOptions& opt, bool scanInput)
{
  const std::size_t grabs = moves - t.Cuts;
  const double meanMs = grabs == 0 ? 0.0 : t.TotalMs / grabs;
  std::printf("moves=%zu moved=%lld total_ms=%.3f mean_ms=%.3f max_ms=%.3f", grabs, t.Moved,
    t.TotalMs, meanMs, t.MaxMs);
  if (t.Cuts > 0)
  {
    std::printf(" cuts=%zu severed=%lld cut_ms=%.3f", t.Cuts, t.Severed, t.CutMs);
  }
  if (filter->GetLattice()->CanTear())
  {
    std::printf(" torn=%lld", t.Torn);
  }
  if (opt.RelaxSweeps > 0 || opt.ReleaseSweeps > 0)
  {
    std::printf(" relax_ms=%.3f energy=%.6g", t.RelaxMs, filter->GetEnergy());
  }
  if (scanInput)
  {
    std::printf(" build_ms=%.3f", t.BuildMs);
  }
  std::printf(" pinned=%lld\n", static_cast<long long>(filter->GetNumberOfPinned()));
}

int Deform(const DeformOptions& opt)
{
  // Cheap checks first, so that a typo fails before a large grid is read.
  const bool scanInput = chainmail::IsScanPath(opt.Input);
  chainmail::ScanGridOptions scanOptions;
  CheckInputKind(opt, scanInput, scanOptions);
  chainmail::ProtectedPaths inputs, imageInputs;
  CheckOutputs(opt, scanInput, inputs, imageInputs);
  const std::vector<Move> moves = ReadMoves(opt);
  vtkSmartPointer<vtkChainMailTissueTable> tissues;
  if (opt.UseTissues)
  {
    tissues = ReadTissues(opt.Tissues);
  }
  chainmail::OutputFile output(opt.Output, inputs);
  std::unique_ptr<chainmail::OutputFile> imageOutput;
  if (!opt.DeformedImage.empty())
  {
    imageOutput.reset(new chainmail::OutputFile(opt.DeformedImage, imageInputs));
  }

  // The grid, and the arrays the options name.
  Timings timings;
  vtkSmartPointer<vtkStructuredGrid> grid;
  vtkSmartPointer<vtkImageData> scan;
  std::string labelArray = opt.Labels;
  if (scanInput)
  {
    scanOptions.Tissues = tissues;
    grid = chainmail::BuildScanGrid(scanOptions, timings.BuildMs, scan);
    labelArray = "Label";
  }
  else
  {
    grid = chainmail::ReadGrid(opt.Input);
  }
  int dims[3];
  grid->GetDimensions(dims);
  CheckIndices(moves, opt, dims);
  if (!scanInput)
  {
    CheckGridArrays(grid, opt);
  }
  if (opt.UsePinLabels)
  {
    chainmail::AnchorLabels(opt.PinLabels, opt.PinLabelValues,
      opt.UseLabels ? grid->GetPointData()->GetArray(labelArray.c_str()) : nullptr, opt.Tissues,
      tissues, opt.Compression, opt.Stretch, opt.Shear);
  }

  vtkNew<vtkChainMailFilter> filter;
  SetUpFilter(filter, grid, opt, scanInput, labelArray, tissues);
  // Relaxation stops once a sweep moves no element further than this, far below anything
  // visible and relative to the spacing, so N is only an upper bound on the work.
  const double restLength = SmallestRestLength(filter->GetLattice(), dims);
  CheckResolvable(grid, restLength, moves, opt);
  RunMoves(filter, moves, opt, 1e-6 * restLength, timings);

  // Both outputs are written whole, then committed as one: a failure or a signal leaves
  // either both new or both old.
  chainmail::WriteGrid(filter->GetOutput(), output.TempPath(), opt.Output);
  if (imageOutput)
  {
    chainmail::WriteDeformedImage(filter->GetOutput(), scan, opt.DeformedImage, *imageOutput);
    chainmail::OutputFile::CommitTogether(output, *imageOutput);
  }
  else
  {
    output.Commit();
  }
  if (opt.Stats)
  {
    PrintStats(filter, moves.size(), timings, opt, scanInput);
  }
  return 0;
}
}

int main(int argc, char** argv)
{
  chainmail::CaptureVTKMessages();
  chainmail::CommandLine line;
  const int usage = chainmail::Parse(argc, argv, line);
  if (usage >= 0)
  {
    return usage;
  }
  try
  {
    if (line.IsInfo)
    {
      return chainmail::Info(line.Info);
    }
    if (line.IsSegment)
    {
      return chainmail::Segment(line.Segment);
    }
    return Deform(line.Deform);
  }
  catch (const Failure& e)
  {
    std::fprintf(stderr, "chainmail: %s\n", chainmail::OneLine(e.what()).c_str());
  }
  catch (const std::bad_alloc&)
  {
    std::fprintf(stderr, "chainmail: out of memory: the input needs more memory than is free\n");
  }
  catch (const std::exception& e)
  {
    std::fprintf(stderr, "chainmail: internal error: %s\n", chainmail::OneLine(e.what()).c_str());
  }
  return 1;
}
