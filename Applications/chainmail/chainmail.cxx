// chainmail: deform a structured grid by scripted 3D ChainMail moves.
//
//   chainmail deform INPUT -o OUTPUT.vts --moves MOVES.txt
//     [--compression C] [--stretch S] [--shear H] [--pinned ARRAYNAME|IMAGE]
//     [--labels ARRAYNAME [--tissues TABLE.json]] [--pin-labels L1,L2,...]
//     [--relax N] [--release-relax N]
//     [--walls xmin,xmax,ymin,ymax,zmin,zmax] [--sphere cx,cy,cz,r ...]
//     [--plane ox,oy,oz,nx,ny,nz ...] [--stats]
//
// Exit status: 0 success, 1 bad input (one "chainmail: ..." line on stderr), 2 usage error.

#include "chainmailFiles.h"
#include "chainmailGrid.h"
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

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <new>
#include <regex>
#include <string>
#include <vector>

#include <sys/stat.h>

namespace
{
struct Options
{
  std::string Input;
  std::string Output;
  std::string Moves;
  std::string Compression = "0.8";
  std::string Stretch = "1.2";
  std::string Shear = "0.1";
  bool LimitsGiven = false; // any of --compression/--stretch/--shear on the command line
  std::string Pinned;
  bool UsePinned = false; // --pinned given, even as "" (which then names no array)
  std::string PinLabels;  // --pin-labels: labels whose tissues are anchored
  bool UsePinLabels = false;
  std::string Labels;
  bool UseLabels = false;
  std::string Tissues;
  bool UseTissues = false;
  std::string Relax = "0";
  std::string ReleaseRelax = "0";
  std::string Walls;
  bool UseWalls = false;
  std::vector<std::string> Spheres;
  std::vector<std::string> Planes;
  bool Stats = false;
  // Scan inputs only.
  std::string Series;
  std::string Stride;
  std::string Crop;
  bool ResampleLabels = false;
  std::string DeformedImage;
};

using chainmail::Failure;
using chainmail::Quote;

// The one line a failure prints: line breaks become spaces, library decoration ("itk::ERROR:
// NrrdImageIO(0x55...): ") goes, and control bytes from file names or contents are escaped.
std::string OneLine(std::string text)
{
  for (char& c : text)
  {
    if (c == '\n' || c == '\r' || c == '\t')
    {
      c = ' ';
    }
  }
  static const std::regex decoration(
    R"((itk::|ITK )?(ERROR|WARNING): |[A-Za-z_][A-Za-z0-9_:]*\(0x[0-9a-fA-F]+\): ?)");
  text = std::regex_replace(text, decoration, "");
  std::string out;
  for (const char ch : text)
  {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f)
    {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "\\x%02x", c);
      out += hex;
    }
    else if (!(c == ' ' && (out.empty() || out.back() == ' ')))
    {
      out += ch;
    }
  }
  while (!out.empty() && out.back() == ' ')
  {
    out.pop_back();
  }
  return out;
}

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
    // ReadJSON prefixes the path; ours is quoted instead.
    std::string why = table->GetLastError();
    if (why.compare(0, path.size() + 2, path + ": ") == 0)
    {
      why = why.substr(path.size() + 2);
    }
    throw Failure("tissue table " + Quote(path) + ": " + why);
  }
  for (const std::string& warning : table->GetWarnings())
  {
    std::fprintf(
      stderr, "chainmail: warning: tissue table %s: %s\n", Quote(path).c_str(), warning.c_str());
  }
  return table;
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

using Move = vtkChainMailMoveList::Entry;

// The moves file through the one MOVES parser (the viewer's too): moves and cuts, in file
// order.
std::vector<Move> ReadMoves(const std::string& path)
{
  vtkNew<vtkChainMailMoveList> list;
  if (!list->ReadFile(path))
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

void CheckIndices(const std::vector<Move>& moves, const Options& opt, const int d[3])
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
      throw Failure(opt.Moves + ":" + std::to_string(m.Line) + ": element (" +
        std::to_string(ijk[0]) + "," + std::to_string(ijk[1]) + "," + std::to_string(ijk[2]) +
        ") is outside the grid of " + std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" +
        std::to_string(d[2]) + " points");
    }
  }
}

int Deform(const Options& opt)
{
  // Contradictory options first: they fail whatever the files hold.
  if (opt.UseTissues && !opt.UseLabels)
  {
    throw Failure("--tissues needs --labels (the point-data array of tissue labels)");
  }
  if (opt.UseTissues && opt.LimitsGiven)
  {
    throw Failure("the tissue table sets the limits; drop --compression/--stretch/--shear");
  }
  using chainmail::LimitKind;
  double compression[3], stretch[3], shear[3];
  chainmail::ParseLimit("--compression", opt.Compression, LimitKind::Compression, compression);
  chainmail::ParseLimit("--stretch", opt.Stretch, LimitKind::Stretch, stretch);
  chainmail::ParseLimit("--shear", opt.Shear, LimitKind::Shear, shear);
  const int relaxSweeps = chainmail::ParseSweeps("--relax", opt.Relax);
  const int releaseSweeps = chainmail::ParseSweeps("--release-relax", opt.ReleaseRelax);
  double walls[6];
  if (opt.UseWalls)
  {
    chainmail::ParseWalls(opt.Walls, walls);
  }
  std::vector<chainmail::Sphere> spheres;
  for (const std::string& text : opt.Spheres)
  {
    spheres.push_back(chainmail::ParseSphere(text));
  }
  std::vector<chainmail::Plane> planes;
  for (const std::string& text : opt.Planes)
  {
    planes.push_back(chainmail::ParsePlane(text));
  }

  // Cheap checks first, so that a typo fails before a large grid is read.
  const bool scanInput = chainmail::IsScanPath(opt.Input);
  chainmail::ScanGridOptions scanOptions;
  if (scanInput)
  {
    if (opt.UsePinned && opt.Pinned.empty())
    {
      throw Failure("--pinned needs a pin image file for a scan input (non-zero = pinned)");
    }
    scanOptions.Pinned = opt.UsePinned ? opt.Pinned : std::string();
    scanOptions.Scan = opt.Input;
    scanOptions.Series = opt.Series;
    scanOptions.Labels = opt.UseLabels ? opt.Labels : std::string();
    scanOptions.Stride = opt.Stride;
    scanOptions.Crop = opt.Crop;
    scanOptions.ResampleLabels = opt.ResampleLabels;
    chainmail::CheckScanGridOptions(scanOptions);
    if (!opt.DeformedImage.empty())
    {
      chainmail::CheckScanOutput("--deformed-image", opt.DeformedImage);
    }
    if (opt.UseLabels && opt.Labels.empty())
    {
      throw Failure("--labels needs a label-map file for a scan input");
    }
  }
  else
  {
    for (const auto& scanOnly : { std::make_pair("--stride", &opt.Stride),
           std::make_pair("--crop", &opt.Crop), std::make_pair("--series", &opt.Series) })
    {
      if (!scanOnly.second->empty())
      {
        throw Failure(std::string(scanOnly.first) +
          " applies to scan inputs (NRRD, MetaImage, "
          "NIfTI, DICOM), not to " +
          Quote(opt.Input));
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
  // No output may replace a file of the run (also through a link): checked before any work.
  chainmail::ProtectedPaths inputs{ { opt.Moves, "moves file" } };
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
  // The deformed image must not be the grid output either (links, "a/../b").
  chainmail::ProtectedPaths imageInputs = inputs;
  imageInputs.emplace_back(opt.Output, "output");
  if (!opt.DeformedImage.empty())
  {
    chainmail::CheckOutput("--deformed-image", opt.DeformedImage, imageInputs);
  }
  const std::vector<Move> moves = ReadMoves(opt.Moves);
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

  vtkSmartPointer<vtkStructuredGrid> grid;
  vtkSmartPointer<vtkImageData> scan;
  double buildMs = 0.0;
  std::string labelArray = opt.Labels;
  if (scanInput)
  {
    scanOptions.Tissues = tissues;
    grid = chainmail::BuildScanGrid(scanOptions, buildMs, scan);
    labelArray = "Label";
  }
  else
  {
    grid = chainmail::ReadGrid(opt.Input);
  }
  int dims[3];
  grid->GetDimensions(dims);
  CheckIndices(moves, opt, dims);
  if (opt.UsePinned && !scanInput)
  {
    CheckIntegerArray(grid, "--pinned", opt.Pinned, opt.Input);
  }
  if (opt.UseLabels && !scanInput)
  {
    // The filter would take a float array as labels; a fractional label is a mistake.
    CheckIntegerArray(grid, "--labels", opt.Labels, opt.Input);
    chainmail::CheckLabelRange(
      vtkArrayDownCast<vtkDataArray>(grid->GetPointData()->GetAbstractArray(opt.Labels.c_str())),
      "--labels " + Quote(opt.Labels));
  }

  if (opt.UsePinLabels)
  {
    chainmail::AnchorLabels(opt.PinLabels,
      opt.UseLabels ? grid->GetPointData()->GetArray(labelArray.c_str()) : nullptr, opt.Tissues,
      tissues, compression, stretch, shear);
  }

  vtkNew<vtkChainMailFilter> filter;
  filter->SetInputData(grid);
  if (!tissues)
  {
    filter->SetCompression(compression);
    filter->SetStretch(stretch);
    filter->SetShear(shear);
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
  // Build the lattice outside the timed moves; this is where a bad rest shape or bad labels
  // show up.
  filter->Update();
  vtkChainMailLattice* lattice = filter->GetLattice();
  if (!lattice->IsInitialized())
  {
    throw Failure("input " + Quote(opt.Input) + ": " + Reason(filter->GetLastError()));
  }
  // Constraints one at a time, so that a failure names the option that caused it.
  if (opt.UseWalls)
  {
    filter->SetWalls(walls);
    ApplyConstraint(filter, "--walls", opt.Walls);
  }
  for (std::size_t n = 0; n < spheres.size(); ++n)
  {
    vtkNew<vtkSphere> sphere;
    sphere->SetCenter(spheres[n].Center);
    sphere->SetRadius(spheres[n].Radius);
    filter->AddObstacle(sphere);
    ApplyConstraint(filter, "--sphere", opt.Spheres[n]);
  }
  for (std::size_t n = 0; n < planes.size(); ++n)
  {
    vtkNew<vtkPlane> plane;
    plane->SetOrigin(planes[n].Origin);
    plane->SetNormal(planes[n].Normal);
    filter->AddObstacle(plane);
    ApplyConstraint(filter, "--plane", opt.Planes[n]);
  }

  // Relaxation stops once a sweep moves no element further than this, far below anything
  // visible and relative to the spacing, so N is only an upper bound on the work.
  double restLength = 0.0;
  for (int a = 0; a < 3; ++a)
  {
    if (dims[a] > 1)
    {
      const double h = lattice->GetRestLength(a);
      restLength = restLength > 0.0 ? std::min(restLength, h) : h;
    }
  }
  const double tolerance = 1e-6 * restLength;

  // Coordinates the point precision cannot resolve to a thousandth of a rest length would
  // give links that break their limits (or inf) with exit 0: refuse them, naming the fix.
  // The rule is the lattice's (vtkChainMailLattice::IsResolvable, which Move() also applies
  // for the viewer and Python); checked here first to fail before any move, with the line.
  const bool floatPoints = grid->GetPoints()->GetDataType() == VTK_FLOAT;
  const double epsilon = floatPoints ? 1.0 / (1 << 23) : 1.0 / (1LL << 52); // for the message
  double bounds[6];
  grid->GetBounds(bounds);
  double reach = 0.0;
  for (double b : bounds)
  {
    reach = std::max(reach, std::fabs(b));
  }
  auto number = [](double v)
  {
    char text[32];
    std::snprintf(text, sizeof(text), "%g", v);
    return std::string(text);
  };
  const std::string precision = floatPoints ? "float" : "double";
  const std::string remedy = floatPoints
    ? "write the grid with double (Float64) points or move it nearer the origin"
    : "move the grid nearer the origin";
  std::string unresolved;
  if (!vtkChainMailLattice::IsResolvable(reach, restLength, floatPoints, unresolved))
  {
    throw Failure("input " + Quote(opt.Input) + ": its " + precision + " points lie up to " +
      number(reach) + " from the origin, where " + precision + " resolves only " +
      number(reach * epsilon) + ", more than 1/1000 of its rest length " + number(restLength) +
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
      throw Failure(opt.Moves + ":" + std::to_string(m.Line) + ": the target (" +
        number(m.Target[0]) + ", " + number(m.Target[1]) + ", " + number(m.Target[2]) +
        ") is too far from the origin for the grid's " + precision + " points: they resolve only " +
        number(far * epsilon) + " there, more than 1/1000 of the rest length " +
        number(restLength) + "; " + remedy);
    }
  }

  using Clock = std::chrono::steady_clock;
  auto since = [](Clock::time_point start)
  { return std::chrono::duration<double, std::milli>(Clock::now() - start).count(); };
  auto relax = [&](int sweeps, const int* held, double& ms)
  {
    const Clock::time_point start = Clock::now();
    const int done = held ? filter->Relax(sweeps, tolerance, held[0], held[1], held[2])
                          : filter->Relax(sweeps, tolerance);
    ms += since(start);
    if (done < 0)
    {
      throw Failure("the relaxation failed: " + Reason(filter->GetLastError()));
    }
  };
  double totalMs = 0.0, maxMs = 0.0, relaxMs = 0.0, cutMs = 0.0;
  long long moved = 0, severed = 0;
  size_t cuts = 0;
  for (const Move& m : moves)
  {
    if (IsCut(m))
    {
      const Clock::time_point start = Clock::now();
      const double* b = m.Blade;
      severed += filter->Cut(b, b + 3, b + 6, b + 9);
      cutMs += since(start);
      ++cuts;
      const std::string& why = lattice->GetLastError();
      if (!why.empty())
      {
        throw Failure(opt.Moves + ":" + std::to_string(m.Line) + ": " + why);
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
      throw Failure(opt.Moves + ":" + std::to_string(m.Line) + ": " +
        (why.empty() ? Reason(filter->GetLastError()) : why));
    }
    totalMs += ms;
    maxMs = std::max(maxMs, ms);
    moved += lattice->GetLastMovedCount();
    if (relaxSweeps > 0)
    {
      relax(relaxSweeps, m.Index, relaxMs);
    }
  }
  if (releaseSweeps > 0)
  {
    relax(releaseSweeps, nullptr, relaxMs);
  }
  filter->Update();
  if (!lattice->IsInitialized())
  {
    throw Failure("the deformation failed: " + Reason(filter->GetLastError()));
  }
  const bool relaxed = relaxSweeps > 0 || releaseSweeps > 0;
  const double energy = relaxed ? filter->GetEnergy() : 0.0;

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
    const size_t grabs = moves.size() - cuts;
    const double meanMs = grabs == 0 ? 0.0 : totalMs / grabs;
    std::printf("moves=%zu moved=%lld total_ms=%.3f mean_ms=%.3f max_ms=%.3f", grabs, moved,
      totalMs, meanMs, maxMs);
    if (cuts > 0)
    {
      std::printf(" cuts=%zu severed=%lld cut_ms=%.3f", cuts, severed, cutMs);
    }
    if (relaxed)
    {
      std::printf(" relax_ms=%.3f energy=%.6g", relaxMs, energy);
    }
    if (scanInput)
    {
      std::printf(" build_ms=%.3f", buildMs);
    }
    std::printf(" pinned=%lld\n", static_cast<long long>(filter->GetNumberOfPinned()));
  }
  return 0;
}
}

int main(int argc, char** argv)
{
  chainmail::CaptureVTKMessages();

  CLI::App app{ "3D ChainMail deformation of structured grids.", "chainmail" };
  app.require_subcommand(1);
  Options opt;
  CLI::App* deform = app.add_subcommand("deform", "Deform a grid by a list of moves");
  deform->footer(
    "Applies the moves of MOVES.txt, in order, to the grid INPUT and writes the deformed grid "
    "(input point data plus a \"Displacement\" vector array) to OUTPUT.vts.\n"
    "Relaxation (--relax, --release-relax) stops early once a sweep moves no element further "
    "than 1e-6 of the smallest rest length (the mean spacing along a lattice axis). Obstacles "
    "and walls that already contain part of the input are an error.\n"
    "Exit status: 0 success, 1 bad input (one \"chainmail: \" line on stderr), 2 usage error.");
  deform
    ->add_option(
      "INPUT", opt.Input, "Input grid: .vts structured grid, or .vti image (one element per voxel)")
    ->required()
    ->type_name("FILE");
  deform->add_option("-o,--output", opt.Output, "Output structured grid (.vts)")
    ->required()
    ->type_name("OUTPUT.vts");
  deform
    ->add_option("--moves", opt.Moves,
      "Moves, one \"i j k x y z\" per line: grab lattice element (i, j, k), 0-based, and "
      "move it toward world position (x, y, z); or \"cut ax ay az bx by bz cx cy cz dx dy dz\": "
      "sweep the blade from segment (a, b) to segment (c, d) and sever the links it crosses; "
      "moves and cuts apply in file order; '#' lines are comments")
    ->required()
    ->type_name("MOVES.txt");
  CLI::Option* limits[3];
  limits[0] = deform
                ->add_option("--compression", opt.Compression,
                  "Compression limit in (0, 1]: one value, or three for lattice axes i,j,k")
                ->capture_default_str()
                ->type_name("C");
  limits[1] = deform
                ->add_option("--stretch", opt.Stretch,
                  "Stretch limit >= 1: one value, or three for lattice axes i,j,k")
                ->capture_default_str()
                ->type_name("S");
  limits[2] = deform
                ->add_option("--shear", opt.Shear,
                  "Shear limit >= 0: one value, or three for lattice axes i,j,k")
                ->capture_default_str()
                ->type_name("H");
  CLI::Option* pinned =
    deform
      ->add_option("--pinned", opt.Pinned,
        "Integer point-data array of INPUT; elements where it is non-zero never move. For a "
        "scan input, an integer image on the scan's geometry (non-zero = pinned)")
      ->type_name("ARRAYNAME|IMAGE");
  CLI::Option* labels =
    deform
      ->add_option("--labels", opt.Labels,
        "Integer point-data array of INPUT with tissue labels; label 0 is not part of the "
        "object (non-convex objects). Without --tissues the limits above apply everywhere")
      ->type_name("ARRAYNAME");
  CLI::Option* tissues =
    deform
      ->add_option("--tissues", opt.Tissues,
        "Tissue table (JSON, see Data/README.md): limits, elastic range and relaxation rate per "
        "label of --labels; replaces --compression/--stretch/--shear")
      ->type_name("TABLE.json");
  CLI::Option* pinLabels =
    deform
      ->add_option("--pin-labels", opt.PinLabels,
        "Anchor these labels of --labels (comma-separated): their elements never move, with "
        "the --pinned ones (the tissue table's \"anchored\"; each label must be present and, "
        "with --tissues, in the table)")
      ->type_name("L1,L2,...");
  deform
    ->add_option("--relax", opt.Relax,
      "Relaxation sweeps after every move, the grabbed element held at its target")
    ->capture_default_str()
    ->type_name("N");
  deform
    ->add_option("--release-relax", opt.ReleaseRelax,
      "After the last move, release the grabbed element and relax up to N sweeps")
    ->capture_default_str()
    ->type_name("N");
  CLI::Option* walls =
    deform
      ->add_option("--walls", opt.Walls,
        "Axis-aligned box (world units) that every element stays inside; min <= max per axis")
      ->type_name("xmin,xmax,ymin,ymax,zmin,zmax");
  // One value per occurrence (not CLI11's greedy vector default), so that a repeated flag adds
  // an obstacle and never swallows INPUT.
  deform
    ->add_option("--sphere", opt.Spheres,
      "Spherical obstacle (center, radius > 0): every element stays outside the ball. "
      "Repeat the flag for more spheres")
    ->allow_extra_args(false)
    ->type_name("cx,cy,cz,r");
  deform
    ->add_option("--plane", opt.Planes,
      "Plane obstacle through (ox,oy,oz) with normal (nx,ny,nz), any non-zero length: every "
      "element stays on the side the normal points to. Repeat the flag for more planes")
    ->allow_extra_args(false)
    ->type_name("ox,oy,oz,nx,ny,nz");
  deform
    ->add_option("--series", opt.Series,
      "Scan input that is a DICOM directory of several series: the series, by index (as "
      "'chainmail info' lists them) or by UID (or a unique prefix of one)")
    ->type_name("INDEX|UID");
  deform
    ->add_option("--stride", opt.Stride,
      "Scan input: keep every s-th voxel (0, s, 2s, ...), one value or one per axis; MOVES "
      "indices refer to the kept voxels")
    ->type_name("s|si,sj,sk");
  deform
    ->add_option("--crop", opt.Crop,
      "Scan input: build the grid from the voxels i0..i1, j0..j1, k0..k1 (inclusive, voxel "
      "indices of the scan) only, or from the bounding box of the non-zero labels ('labels')")
    ->type_name("i0,i1,j0,j1,k0,k1|labels");
  deform
    ->add_option("--deformed-image", opt.DeformedImage,
      "Scan input: also write the scan resampled through the deformation (same geometry and "
      "voxel type; voxels the object left take the scan's minimum), format by extension")
    ->type_name("IMAGE");
  deform->add_flag("--resample-labels", opt.ResampleLabels,
    "Scan input: resample a label map of another geometry onto the scan (nearest neighbour) "
    "instead of failing");
  deform->add_flag("--stats", opt.Stats,
    "Print \"moves=N moved=M total_ms=T mean_ms=A max_ms=B\" to stdout (deformation time of "
    "the moves); with relaxation, \" relax_ms=R energy=E\" follows (time spent relaxing, elastic "
    "energy at the end); for a scan input, \" build_ms=B\" follows (reading the scan and "
    "building its grid); \" pinned=P\" ends it: the elements pinned (--pinned, --pin-labels and "
    "the table's anchored tissues)");

  chainmail::InfoOptions info;
  CLI::App* infoCommand = app.add_subcommand("info", "Describe a scan (and its label map)");
  infoCommand->footer("Prints dimensions, spacing, origin, direction, voxel type and value range; "
                      "with --labels, whether the label map has the scan's geometry and the "
                      "voxel count of every label. A DICOM directory lists its series first.");
  infoCommand
    ->add_option("SCAN", info.Scan,
      "Scan: .nrrd, .nhdr, .mha, .mhd, .nii, .nii.gz, or a directory of DICOM files")
    ->required()
    ->type_name("SCAN");
  CLI::Option* infoLabels =
    infoCommand->add_option("--labels", info.Labels, "Label map file")->type_name("LABELS");
  infoCommand->add_option("--series", info.Series, "DICOM series, by index or UID")
    ->type_name("INDEX|UID");

  chainmail::SegmentOptions seg;
  CLI::App* segment = app.add_subcommand("segment", "Segment a scan into a label map");
  segment->footer("Exactly one method. --threshold rules give lo <= value < hi the label; later "
                  "rules win. --ct-preset (Hounsfield units): air < -400 stays 0, fat "
                  "[-400, -30) is 1, soft tissue [-30, 300) is 2, bone >= 300 is 3. --otsu N: N "
                  "Otsu thresholds, labels 0 (darkest) to N. --seed grows the region of "
                  "lo <= value <= hi connected to voxel (i, j, k) as label 1; --seed-confidence "
                  "grows it by the region's mean +- multiplier x standard deviation. The output "
                  "format follows its extension.");
  segment
    ->add_option("SCAN", seg.Scan,
      "Scan: .nrrd, .nhdr, .mha, .mhd, .nii, .nii.gz, or a directory of DICOM files")
    ->required()
    ->type_name("SCAN");
  segment
    ->add_option("-o,--output", seg.Output, "Label map (.nrrd, .nhdr, .mha, .mhd, .nii, .nii.gz)")
    ->required()
    ->type_name("LABELS");
  segment
    ->add_option("--threshold", seg.Thresholds, "Rule: lo <= value < hi gets label (repeatable)")
    ->allow_extra_args(false)
    ->type_name("lo,hi,label");
  segment->add_flag("--ct-preset", seg.CTPreset, "Hounsfield presets: air, fat, soft tissue, bone");
  segment->add_option("--otsu", seg.Otsu, "Otsu's method with N thresholds (MR)")->type_name("N");
  segment->add_option("--seed", seg.Seed, "Region growing by connected threshold")
    ->type_name("i,j,k,lo,hi");
  segment
    ->add_option("--seed-confidence", seg.SeedConfidence, "Region growing by confidence connected")
    ->type_name("i,j,k,multiplier");
  segment
    ->add_option("--smooth", seg.Smooth,
      "Gaussian smoothing before segmenting: standard deviation in the scan's units (mm)")
    ->type_name("SIGMA");
  segment->add_flag("--fill-holes", seg.FillHoles,
    "Fill background voxels enclosed by the object with the nearest label");
  segment->add_flag("--largest", seg.Largest, "Keep only the largest connected part of the object");
  segment->add_option("--series", seg.Series, "DICOM series, by index or UID")
    ->type_name("INDEX|UID");

  try
  {
    app.parse(argc, argv);
  }
  catch (const CLI::ParseError& e)
  {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success))
    {
      return app.exit(e); // --help
    }
    // CLI11 reports a mistyped subcommand as a missing one; name it instead.
    const std::string first = argc > 1 ? argv[1] : "";
    const bool known = first == "deform" || first == "info" || first == "segment";
    const std::string what = argc > 1 && argv[1][0] != '-' && !known
      ? "unknown subcommand " + Quote(argv[1])
      : OneLine(e.what());
    std::fprintf(stderr, "chainmail: %s (see 'chainmail --help')\n", what.c_str());
    return 2;
  }

  opt.UsePinned = pinned->count() > 0;
  opt.UsePinLabels = pinLabels->count() > 0;
  opt.UseLabels = labels->count() > 0;
  opt.UseTissues = tissues->count() > 0;
  opt.UseWalls = walls->count() > 0;
  opt.LimitsGiven = std::any_of(limits, limits + 3, [](CLI::Option* o) { return o->count() > 0; });
  try
  {
    if (infoCommand->parsed())
    {
      info.UseLabels = infoLabels->count() > 0;
      return chainmail::Info(info);
    }
    if (segment->parsed())
    {
      return chainmail::Segment(seg);
    }
    return Deform(opt);
  }
  catch (const Failure& e)
  {
    std::fprintf(stderr, "chainmail: %s\n", OneLine(e.what()).c_str());
  }
  catch (const std::bad_alloc&)
  {
    std::fprintf(stderr, "chainmail: out of memory: the input needs more memory than is free\n");
  }
  catch (const std::exception& e)
  {
    std::fprintf(stderr, "chainmail: internal error: %s\n", OneLine(e.what()).c_str());
  }
  return 1;
}
