// chainmail: deform a structured grid by scripted 3D ChainMail moves.
//
//   chainmail deform INPUT -o OUTPUT.vts --moves MOVES.txt
//     [--compression C] [--stretch S] [--shear H] [--pinned ARRAYNAME] [--stats]
//
// Exit status: 0 success, 1 bad input (one "chainmail: ..." line on stderr), 2 usage error.

#include "chainmailFiles.h"
#include "chainmailGrid.h"
#include "chainmailParse.h"

#include "vtkAbstractArray.h"
#include "vtkChainMailFilter.h"
#include "vtkChainMailLattice.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkStructuredGrid.h"
#include "vtkType.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>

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
  std::string Pinned;
  bool UsePinned = false; // --pinned given, even as "" (which then names no array)
  bool Stats = false;
};

using chainmail::Failure;
using chainmail::Quote;

std::string OneLine(std::string text)
{
  std::replace(text.begin(), text.end(), '\n', ' ');
  while (!text.empty() && text.back() == ' ')
  {
    text.pop_back();
  }
  return text;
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

void CheckPinnedArray(vtkStructuredGrid* grid, const Options& opt)
{
  vtkAbstractArray* array = grid->GetPointData()->GetAbstractArray(opt.Pinned.c_str());
  const std::string what = "--pinned " + Quote(opt.Pinned) + ": ";
  if (!array)
  {
    throw Failure(what + "input " + Quote(opt.Input) + " has no point-data array of that name");
  }
  if (!IsIntegerType(array->GetDataType()) || array->GetNumberOfComponents() != 1)
  {
    throw Failure(what + "the array is " + array->GetDataTypeAsString() + " with " +
      std::to_string(array->GetNumberOfComponents()) +
      " component(s); it must be an integer array of 1 component");
  }
}

void CheckIndices(const std::vector<chainmail::Move>& moves, const Options& opt, const int d[3])
{
  for (const chainmail::Move& m : moves)
  {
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
  using chainmail::LimitKind;
  double compression[3], stretch[3], shear[3];
  chainmail::ParseLimit("--compression", opt.Compression, LimitKind::Compression, compression);
  chainmail::ParseLimit("--stretch", opt.Stretch, LimitKind::Stretch, stretch);
  chainmail::ParseLimit("--shear", opt.Shear, LimitKind::Shear, shear);

  // Cheap checks first, so that a typo fails before a large grid is read.
  chainmail::CheckGridFile(opt.Input);
  const std::vector<chainmail::Move> moves = chainmail::ReadMoves(opt.Moves);
  chainmail::OutputFile output(opt.Output);

  vtkSmartPointer<vtkStructuredGrid> grid = chainmail::ReadGrid(opt.Input);
  int dims[3];
  grid->GetDimensions(dims);
  CheckIndices(moves, opt, dims);
  if (opt.UsePinned)
  {
    CheckPinnedArray(grid, opt);
  }

  vtkNew<vtkChainMailFilter> filter;
  filter->SetInputData(grid);
  filter->SetCompression(compression);
  filter->SetStretch(stretch);
  filter->SetShear(shear);
  if (opt.UsePinned)
  {
    filter->SetPinnedArrayName(opt.Pinned.c_str());
  }
  chainmail::TakeVTKError();
  // Build the lattice outside the timed moves; this is where a bad rest shape shows up.
  filter->Update();
  vtkChainMailLattice* lattice = filter->GetLattice();
  if (!lattice->IsInitialized())
  {
    std::string why = lattice->GetLastError();
    if (why.empty())
    {
      why = chainmail::TakeVTKError();
    }
    throw Failure("cannot deform input " + Quote(opt.Input) + ": " + why);
  }

  using Clock = std::chrono::steady_clock;
  double totalMs = 0.0, maxMs = 0.0;
  long long moved = 0;
  for (const chainmail::Move& m : moves)
  {
    const Clock::time_point start = Clock::now();
    const double fraction = filter->MoveElement(m.Index[0], m.Index[1], m.Index[2], m.Target);
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    if (fraction < 0.0)
    {
      throw Failure(opt.Moves + ":" + std::to_string(m.Line) + ": " + lattice->GetLastError());
    }
    totalMs += ms;
    maxMs = std::max(maxMs, ms);
    moved += lattice->GetLastMovedCount();
  }
  filter->Update();
  if (!lattice->IsInitialized())
  {
    throw Failure("the deformation failed: " + chainmail::TakeVTKError());
  }

  chainmail::WriteGrid(filter->GetOutput(), output.TempPath(), opt.Output);
  output.Commit();

  if (opt.Stats)
  {
    const double meanMs = moves.empty() ? 0.0 : totalMs / moves.size();
    std::printf("moves=%zu moved=%lld total_ms=%.3f mean_ms=%.3f max_ms=%.3f\n",
      moves.size(),
      moved,
      totalMs,
      meanMs,
      maxMs);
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
    ->add_option("--moves",
      opt.Moves,
      "Moves, one \"i j k x y z\" per line: grab lattice element (i, j, k), 0-based, and "
      "move it toward world position (x, y, z); '#' lines are comments")
    ->required()
    ->type_name("MOVES.txt");
  deform
    ->add_option("--compression",
      opt.Compression,
      "Compression limit in (0, 1]: one value, or three for lattice axes i,j,k")
    ->capture_default_str()
    ->type_name("C");
  deform
    ->add_option(
      "--stretch", opt.Stretch, "Stretch limit >= 1: one value, or three for lattice axes i,j,k")
    ->capture_default_str()
    ->type_name("S");
  deform
    ->add_option(
      "--shear", opt.Shear, "Shear limit >= 0: one value, or three for lattice axes i,j,k")
    ->capture_default_str()
    ->type_name("H");
  CLI::Option* pinned =
    deform
      ->add_option("--pinned",
        opt.Pinned,
        "Integer point-data array of INPUT; elements where it is non-zero never move")
      ->type_name("ARRAYNAME");
  deform->add_flag("--stats",
    opt.Stats,
    "Print \"moves=N moved=M total_ms=T mean_ms=A max_ms=B\" to stdout (deformation time)");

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
    const std::string what = argc > 1 && argv[1][0] != '-' && std::string(argv[1]) != "deform"
      ? "unknown subcommand " + Quote(argv[1])
      : OneLine(e.what());
    std::fprintf(stderr, "chainmail: %s (see 'chainmail --help')\n", what.c_str());
    return 2;
  }

  opt.UsePinned = pinned->count() > 0;
  try
  {
    return Deform(opt);
  }
  catch (const Failure& e)
  {
    std::fprintf(stderr, "chainmail: %s\n", OneLine(e.what()).c_str());
  }
  catch (const std::exception& e)
  {
    std::fprintf(stderr, "chainmail: internal error: %s\n", OneLine(e.what()).c_str());
  }
  return 1;
}
