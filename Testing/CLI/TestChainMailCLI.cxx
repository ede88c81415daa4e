// End-to-end tests of the chainmail tool: run the built binary on generated files and check
// its exit status, stdout, stderr and output grid.

#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkSmartPointer.h"
#include "vtkStructuredGrid.h"
#include "vtkUnsignedCharArray.h"
#include "vtkXMLImageDataWriter.h"
#include "vtkXMLStructuredGridReader.h"
#include "vtkXMLStructuredGridWriter.h"

#include "ChainMailCLIFixture.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

using namespace chainmail_cli;

namespace
{

void ExpectPoint(vtkStructuredGrid* grid, vtkIdType id, const double expected[3], double tol)
{
  double x[3];
  grid->GetPoint(id, x);
  for (int c = 0; c < 3; ++c)
  {
    EXPECT_NEAR(x[c], expected[c], tol) << "point " << id << " component " << c;
  }
}

const char* const GoodMove = "2 1 1 2.1 1.05 1.1\n";
const std::regex StatsLine(
  "moves=\\d+ moved=\\d+ total_ms=[0-9.]+ mean_ms=[0-9.]+ max_ms=[0-9.]+ pinned=\\d+\\n");
// With relaxation: relax_ms (%.3f) and energy (%.6g) follow.
const std::regex RelaxStatsLine(
  "moves=\\d+ moved=\\d+ total_ms=[0-9.]+ mean_ms=[0-9.]+ "
  "max_ms=[0-9.]+ relax_ms=\\d+\\.\\d{3} energy=[0-9.e+-]+ pinned=\\d+\\n");

// The energy=E of a relaxation stats line, or -1.
double StatsEnergy(const std::string& out)
{
  std::smatch m;
  return std::regex_search(out, m, std::regex("energy=([0-9.e+-]+)")) ? std::stod(m[1].str())
                                                                      : -1.0;
}

// An int point array `name` with label(i, j, k) on every point of `grid`.
template <typename F>
void AddLabels(vtkStructuredGrid* grid, F label, const char* name = "Label")
{
  int d[3];
  grid->GetDimensions(d);
  vtkNew<vtkIntArray> labels;
  labels->SetName(name);
  for (int k = 0; k < d[2]; ++k)
  {
    for (int j = 0; j < d[1]; ++j)
    {
      for (int i = 0; i < d[0]; ++i)
      {
        labels->InsertNextValue(label(i, j, k));
      }
    }
  }
  grid->GetPointData()->AddArray(labels);
}

// A tissue table of `entries`, each the inside of one JSON object ("\"label\": 1, ...").
std::string Table(const std::vector<std::string>& entries)
{
  std::string text = "{\"tissues\": [";
  for (std::size_t n = 0; n < entries.size(); ++n)
  {
    text += (n ? ", {" : "{") + entries[n] + "}";
  }
  return text + "]}\n";
}

// Limits 0.8, 1.2, 0.1 (the defaults) with an explicit elastic range and relaxation rate.
std::string SoftTissue(int label, const std::string& elastic, double relaxation = 0.5)
{
  return "\"label\": " + std::to_string(label) +
    ", \"compression\": 0.8, \"stretch\": 1.2, \"shear\": 0.1, " + elastic +
    ", \"relaxation\": " + std::to_string(relaxation);
}
const char* const FullyElastic =
  "\"elastic_compression\": 1, \"elastic_stretch\": 1, \"elastic_shear\": 0";
const char* const FullyPlastic =
  "\"elastic_compression\": 0.8, \"elastic_stretch\": 1.2, \"elastic_shear\": 0.1";

// The largest |(x(n) - x(e)) - (x0(n) - x0(e))| over the links whose two ends satisfy `both`:
// 0 when those links kept their rest vectors.
template <typename F>
double MaxLinkChange(vtkStructuredGrid* out, vtkStructuredGrid* rest, F both)
{
  int d[3];
  out->GetDimensions(d);
  double worst = 0.0;
  for (int k = 0; k < d[2]; ++k)
  {
    for (int j = 0; j < d[1]; ++j)
    {
      for (int i = 0; i < d[0]; ++i)
      {
        const int ijk[3] = { i, j, k };
        for (int a = 0; a < 3; ++a)
        {
          int n[3] = { i, j, k };
          if (++n[a] >= d[a] || !both(ijk, n))
          {
            continue;
          }
          double x[3], y[3], x0[3], y0[3];
          out->GetPoint(Id(out, i, j, k), x);
          out->GetPoint(Id(out, n[0], n[1], n[2]), y);
          rest->GetPoint(Id(rest, i, j, k), x0);
          rest->GetPoint(Id(rest, n[0], n[1], n[2]), y0);
          for (int c = 0; c < 3; ++c)
          {
            worst = std::max(worst, std::abs((y[c] - x[c]) - (y0[c] - x0[c])));
          }
        }
      }
    }
  }
  return worst;
}

// The largest distance of a point of `out` from `rest` shifted by their mean displacement
// (the best-fit translation).
double MaxDeviationFromTranslation(vtkStructuredGrid* out, vtkStructuredGrid* rest)
{
  const vtkIdType n = out->GetNumberOfPoints();
  double mean[3] = { 0, 0, 0 };
  for (vtkIdType id = 0; id < n; ++id)
  {
    double x[3], x0[3];
    out->GetPoint(id, x);
    rest->GetPoint(id, x0);
    for (int c = 0; c < 3; ++c)
    {
      mean[c] += (x[c] - x0[c]) / n;
    }
  }
  double worst = 0.0;
  for (vtkIdType id = 0; id < n; ++id)
  {
    double x[3], x0[3];
    out->GetPoint(id, x);
    rest->GetPoint(id, x0);
    worst = std::max(worst,
      std::sqrt(std::pow(x[0] - x0[0] - mean[0], 2) + std::pow(x[1] - x0[1] - mean[1], 2) +
        std::pow(x[2] - x0[2] - mean[2], 2)));
  }
  return worst;
}

// The largest coordinate difference between two grids of the same size.
double MaxDifference(vtkStructuredGrid* a, vtkStructuredGrid* b)
{
  double worst = 0.0;
  for (vtkIdType id = 0; id < a->GetNumberOfPoints(); ++id)
  {
    double x[3], y[3];
    a->GetPoint(id, x);
    b->GetPoint(id, y);
    for (int c = 0; c < 3; ++c)
    {
      worst = std::max(worst, std::abs(x[c] - y[c]));
    }
  }
  return worst;
}
}

//------------------------------------------------------------------------------
// Usage

TEST_F(CLI, HelpExitsZero)
{
  const Result r = this->Run({ "--help" });
  EXPECT_EQ(r.Code, 0);
  EXPECT_NE(r.Out.find("deform"), std::string::npos);
  EXPECT_EQ(r.Err, "");
}

TEST_F(CLI, DeformHelpExitsZero)
{
  const Result r = this->Run({ "deform", "--help" });
  EXPECT_EQ(r.Code, 0);
  for (const char* option :
    { "--output", "--moves", "--compression", "--stretch", "--shear", "--pinned", "--stats",
      "--labels", "--tissues", "--relax", "--release-relax", "--walls", "--sphere", "--plane",
      "relax_ms=R energy=E", "1e-6 of the smallest rest length", "Repeat the flag" })
  {
    EXPECT_NE(r.Out.find(option), std::string::npos) << option;
  }
  EXPECT_EQ(r.Err, "");
}

TEST_F(CLI, NoSubcommandIsUsageError)
{
  ExpectError(this->Run({}), 2, "subcommand");
}

TEST_F(CLI, UnknownSubcommandIsUsageError)
{
  ExpectError(this->Run({ "squash", this->Box() }), 2, "unknown subcommand \"squash\"");
}

TEST_F(CLI, UnknownFlagIsUsageError)
{
  ExpectError(this->Deform(this->Box(), this->Moves(GoodMove), { "--bogus" }), 2, "--bogus");
  this->ExpectNoOutput();
}

TEST_F(CLI, ShortOptionWithEqualsIsUsageError)
{
  // CLI11 reads "-o=old.vts" as the name "=old.vts"; a file of that name must not appear.
  const std::string box = this->Box();
  const std::string moves = this->Moves(GoodMove);
  const Result r = this->Run({ "deform", box, "-o=" + this->Path("old.vts"), "--moves", moves });
  ExpectError(
    r, 2, "-o \"=" + this->Path("old.vts") + "\": an output name does not start with '='");
  for (const auto& entry : fs::directory_iterator(this->Dir))
  {
    EXPECT_EQ(entry.path().filename().string().find('='), std::string::npos)
      << "written: " << entry.path();
  }
  EXPECT_FALSE(fs::exists(this->Path("old.vts")));
  // The long form takes '=' as CLI11 documents.
  ExpectSuccess(
    this->Run({ "deform", box, "--output=" + this->Path("out.vts"), "--moves", moves }));
  EXPECT_TRUE(fs::exists(this->Path("out.vts")));
  // segment's -o too, before the scan is looked at.
  ExpectError(this->Run({ "segment", this->Path("none.nrrd"), "-o=x.nrrd", "--otsu", "2" }), 2,
    "-o \"=x.nrrd\"");
}

TEST_F(CLI, BadOptionValueIsAUsageErrorBeforeAnyFileIsRead)
{
  // The value is judged while the command line is parsed: the missing input is not reached.
  const std::string missing = this->Path("missing.vts");
  const std::string moves = this->Path("missing.txt");
  for (const std::vector<std::string>& extra : std::vector<std::vector<std::string>>{
         { "--compression", "1.5" }, { "--relax", "-1" }, { "--walls", "1,0,0,1,0,1" },
         { "--sphere", "0,0,0,1", "--sphere", "0,0,0,0" }, { "--plane", "0,0,0,0,0,0" },
         { "--stride", "0" }, { "--crop", "2,1,0,1,0,1" }, { "--deformed-image", "=d.nrrd" } })
  {
    const Result r = this->Deform(missing, moves, extra);
    ExpectError(r, 2, extra[extra.size() - 2]);
    EXPECT_EQ(r.Err.find("does not exist"), std::string::npos) << r.Err;
    EXPECT_NE(r.Err.find("(see 'chainmail --help')"), std::string::npos) << r.Err;
  }
  this->ExpectNoOutput();
}

TEST_F(CLI, DeformHelpShowsTheOptionRelations)
{
  const Result r = this->Run({ "deform", "--help" });
  EXPECT_EQ(r.Code, 0);
  EXPECT_NE(r.Out.find("Needs: --labels"), std::string::npos) << r.Out;
  EXPECT_NE(r.Out.find("Excludes: --compression --stretch --shear"), std::string::npos) << r.Out;
  EXPECT_NE(r.Out.find("2 usage error"), std::string::npos) << r.Out;
}

TEST_F(CLI, SweepCountsAreDecimal)
{
  // "010" is ten sweeps, not CLI11's octal eight: the sweep count goes through the tool's own
  // decimal parser. Ten sweeps and eight give different results on this drag.
  const std::string box = this->Box();
  const std::string moves = this->Moves("2 1 1 3.2 1.4 1.3\n");
  auto relax = [&](const char* sweeps, const char* name)
  {
    ExpectSuccess(this->Run(
      { "deform", box, "-o", this->Path(name), "--moves", moves, "--release-relax", sweeps }));
    return Slurp(this->Path(name));
  };
  const std::string octal = relax("010", "a.vts");
  EXPECT_EQ(octal, relax("10", "b.vts"));
  EXPECT_NE(octal, relax("8", "c.vts"));
}

TEST_F(CLI, MissingMovesOptionIsUsageError)
{
  ExpectError(this->Run({ "deform", this->Box(), "-o", this->Path("out.vts") }), 2, "--moves");
  this->ExpectNoOutput();
}

TEST_F(CLI, MissingOutputOptionIsUsageError)
{
  ExpectError(
    this->Run({ "deform", this->Box(), "--moves", this->Moves(GoodMove) }), 2, "--output");
}

TEST_F(CLI, MissingInputArgumentIsUsageError)
{
  ExpectError(
    this->Run({ "deform", "-o", this->Path("out.vts"), "--moves", this->Moves(GoodMove) }), 2,
    "INPUT");
  this->ExpectNoOutput();
}

TEST_F(CLI, OptionWithoutValueIsUsageError)
{
  ExpectError(this->Deform(this->Box(), this->Moves(GoodMove), { "--pinned" }), 2, "--pinned");
  this->ExpectNoOutput();
}

//------------------------------------------------------------------------------
// Deformation results

TEST_F(CLI, RigidGridTranslatesExactly)
{
  const Result r = this->Deform(this->Box(), this->Moves("2 1 1 2.5 0.75 2.5\n"),
    { "--compression", "1", "--stretch", "1", "--shear", "0" });
  ExpectSuccess(r);
  EXPECT_EQ(r.Out, "");

  auto rest = MakeGrid(5, 4, 3);
  auto out = this->ReadOutput();
  int dims[3];
  out->GetDimensions(dims);
  EXPECT_EQ(dims[0], 5);
  EXPECT_EQ(dims[1], 4);
  EXPECT_EQ(dims[2], 3);
  ASSERT_EQ(out->GetNumberOfPoints(), rest->GetNumberOfPoints());
  vtkDataArray* disp = out->GetPointData()->GetArray("Displacement");
  vtkDataArray* temperature = out->GetPointData()->GetArray("Temperature");
  ASSERT_NE(disp, nullptr);
  ASSERT_NE(temperature, nullptr);
  ASSERT_EQ(disp->GetNumberOfComponents(), 3);
  const double shift[3] = { 0.5, -0.25, 1.5 };
  for (vtkIdType id = 0; id < out->GetNumberOfPoints(); ++id)
  {
    double x[3], d[3];
    rest->GetPoint(id, x);
    disp->GetTuple(id, d);
    for (int c = 0; c < 3; ++c)
    {
      x[c] += shift[c];
      EXPECT_NEAR(d[c], shift[c], 1e-6);
    }
    ExpectPoint(out, id, x, 1e-6);
    EXPECT_EQ(temperature->GetTuple1(id), static_cast<double>(id));
  }
}

TEST_F(CLI, GrabbedElementReachesTargetWithDefaultLimits)
{
  const std::string input = this->WriteGrid(MakeGrid(6, 6, 6), "cube.vts");
  ExpectSuccess(this->Deform(input, this->Moves("3 3 3 3.4 2.7 3.3\n")));
  auto out = this->ReadOutput();
  auto rest = MakeGrid(6, 6, 6);
  const double target[3] = { 3.4, 2.7, 3.3 };
  ExpectPoint(out, Id(out, 3, 3, 3), target, 1e-9);

  // The neighbours followed, and Displacement is deformed - rest everywhere.
  vtkDataArray* disp = out->GetPointData()->GetArray("Displacement");
  ASSERT_NE(disp, nullptr);
  int movedNeighbours = 0;
  for (vtkIdType id = 0; id < out->GetNumberOfPoints(); ++id)
  {
    double x[3], x0[3], d[3];
    out->GetPoint(id, x);
    rest->GetPoint(id, x0);
    disp->GetTuple(id, d);
    for (int c = 0; c < 3; ++c)
    {
      EXPECT_NEAR(d[c], x[c] - x0[c], 1e-9);
    }
    movedNeighbours += id != Id(out, 3, 3, 3) && (x[0] != x0[0] || x[1] != x0[1] || x[2] != x0[2]);
  }
  EXPECT_GT(movedNeighbours, 0);
}

TEST_F(CLI, MovesApplyInOrder)
{
  const std::string input = this->WriteGrid(MakeGrid(6, 6, 6), "cube.vts");
  const double a[3] = { 3.3, 3.0, 3.0 };
  const double b[3] = { 2.8, 3.2, 3.1 };
  ExpectSuccess(this->Deform(input, this->Moves("3 3 3 3.3 3.0 3.0\n3 3 3 2.8 3.2 3.1\n")));
  ExpectPoint(this->ReadOutput(), 3 + 6 * (3 + 6 * 3), b, 1e-9);
  ExpectSuccess(this->Deform(input, this->Moves("3 3 3 2.8 3.2 3.1\n3 3 3 3.3 3.0 3.0\n")));
  ExpectPoint(this->ReadOutput(), 3 + 6 * (3 + 6 * 3), a, 1e-9);
}

TEST_F(CLI, EachMoveStartsFromThePreviousState)
{
  // The second move, at the far corner, must not undo the first: the state carries over.
  const std::string input = this->WriteGrid(MakeGrid(6, 6, 6), "cube.vts");
  ExpectSuccess(this->Deform(input, this->Moves("0 0 0 -0.3 0 0\n5 5 5 5.1 5 5\n")));
  auto out = this->ReadOutput();
  const double first[3] = { -0.3, 0, 0 };
  const double second[3] = { 5.1, 5, 5 };
  ExpectPoint(out, Id(out, 0, 0, 0), first, 1e-9);
  ExpectPoint(out, Id(out, 5, 5, 5), second, 1e-9);
}

TEST_F(CLI, EmptyMovesFileLeavesGridUnchanged)
{
  const Result r =
    this->Deform(this->Box(), this->Moves("# nothing to do\n\n   \n"), { "--stats" });
  ExpectSuccess(r);
  EXPECT_TRUE(std::regex_match(r.Out, StatsLine)) << r.Out;
  EXPECT_EQ(r.Out.rfind("moves=0 moved=0 ", 0), 0u) << r.Out;
  auto out = this->ReadOutput();
  auto rest = MakeGrid(5, 4, 3);
  vtkDataArray* disp = out->GetPointData()->GetArray("Displacement");
  ASSERT_NE(disp, nullptr);
  for (vtkIdType id = 0; id < out->GetNumberOfPoints(); ++id)
  {
    double x0[3];
    rest->GetPoint(id, x0);
    ExpectPoint(out, id, x0, 0.0);
  }
  EXPECT_EQ(disp->GetMaxNorm(), 0.0);
}

TEST_F(CLI, ZeroByteMovesFileIsFine)
{
  ExpectSuccess(this->Deform(this->Box(), this->Moves("")));
  EXPECT_EQ(this->ReadOutput()->GetNumberOfPoints(), 60);
}

TEST_F(CLI, CommentsBlankLinesAndCrlfAreAccepted)
{
  const Result r = this->Deform(this->Box(),
    this->Moves("# header\n\n   # indented comment\n\t\n2 1 1 2.1 1 1\r\n  2\t1 1  2.2 1 1  \n"),
    { "--stats" });
  ExpectSuccess(r);
  EXPECT_EQ(r.Out.rfind("moves=2 ", 0), 0u) << r.Out;
  const double target[3] = { 2.2, 1, 1 };
  auto out = this->ReadOutput();
  ExpectPoint(out, Id(out, 2, 1, 1), target, 1e-9);
}

TEST_F(CLI, StatsLineFormat)
{
  const Result r = this->Deform(
    this->Box(), this->Moves("2 1 1 2.1 1 1\n2 1 1 2.2 1.1 1\n0 0 0 -0.1 0 0\n"), { "--stats" });
  ExpectSuccess(r);
  ASSERT_TRUE(std::regex_match(r.Out, StatsLine)) << r.Out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.Out, m, std::regex("moves=(\\d+) moved=(\\d+) ")));
  EXPECT_EQ(m[1].str(), "3");
  EXPECT_GE(std::stoi(m[2].str()), 3); // each move moves at least its grabbed element
  // Three decimals, as %.3f prints them.
  EXPECT_TRUE(std::regex_search(r.Out,
    std::regex("total_ms=\\d+\\.\\d{3} mean_ms=\\d+\\.\\d{3} "
               "max_ms=\\d+\\.\\d{3} pinned=0\\n")))
    << r.Out;
}

TEST_F(CLI, StdoutIsEmptyWithoutStats)
{
  const Result r = this->Deform(this->Box(), this->Moves(GoodMove));
  ExpectSuccess(r);
  EXPECT_EQ(r.Out, "");
}

TEST_F(CLI, PinnedElementsStayPut)
{
  // Pulling the top centre up by 3 stretches 3 k-links past 1.2 each: without pins the whole
  // column, bottom included, must follow; with pins the bottom face stays.
  auto grid = MakeGrid(5, 5, 4);
  AddBottomPins<vtkUnsignedCharArray>(grid, "Pinned");
  const std::string input = this->WriteGrid(grid, "pinned.vts");
  const std::string moves = this->Moves("2 2 3 2 2 6\n");

  ExpectSuccess(this->Deform(input, moves));
  auto free = this->ReadOutput();
  double bottom[3];
  free->GetPoint(Id(free, 2, 2, 0), bottom);
  EXPECT_GT(bottom[2], 0.5);

  ExpectSuccess(this->Deform(input, moves, { "--pinned", "Pinned" }));
  auto out = this->ReadOutput();
  for (vtkIdType id = 0; id < 25; ++id)
  {
    double x0[3];
    grid->GetPoint(id, x0);
    ExpectPoint(out, id, x0, 0.0);
  }
  // The blocked move still went as far as the pins allow, and the pins passed through.
  double top[3];
  out->GetPoint(Id(out, 2, 2, 3), top);
  EXPECT_GT(top[2], 3.5);
  EXPECT_LT(top[2], 6.0);
  EXPECT_NE(out->GetPointData()->GetArray("Pinned"), nullptr);
}

TEST_F(CLI, PinnedAcceptsIntArray)
{
  auto grid = MakeGrid(5, 5, 4);
  AddBottomPins<vtkIntArray>(grid, "Fixed");
  const std::string input = this->WriteGrid(grid, "pinned.vts");
  ExpectSuccess(this->Deform(input, this->Moves("2 2 3 2 2 6\n"), { "--pinned", "Fixed" }));
  auto out = this->ReadOutput();
  double x0[3];
  grid->GetPoint(12, x0);
  ExpectPoint(out, 12, x0, 0.0);
}

TEST_F(CLI, VtiInputUsesOriginAndSpacing)
{
  vtkNew<vtkImageData> image;
  image->SetDimensions(4, 3, 2);
  image->SetOrigin(10, 20, 30);
  image->SetSpacing(0.5, 2, 1.5);
  vtkNew<vtkFloatArray> density;
  density->SetName("Density");
  for (vtkIdType id = 0; id < 24; ++id)
  {
    density->InsertNextValue(static_cast<float>(id) * 0.25f);
  }
  image->GetPointData()->AddArray(density);
  const std::string input = this->Path("image.vti");
  vtkNew<vtkXMLImageDataWriter> writer;
  writer->SetInputData(image);
  writer->SetFileName(input.c_str());
  ASSERT_EQ(writer->Write(), 1);

  // Rigid move of voxel (0,0,0), at the origin, by (1, 1, 1).
  ExpectSuccess(this->Deform(input, this->Moves("0 0 0 11 21 31\n"),
    { "--compression", "1", "--stretch", "1", "--shear", "0" }));
  auto out = this->ReadOutput();
  int dims[3];
  out->GetDimensions(dims);
  EXPECT_EQ(dims[0], 4);
  EXPECT_EQ(dims[1], 3);
  EXPECT_EQ(dims[2], 2);
  vtkDataArray* outDensity = out->GetPointData()->GetArray("Density");
  ASSERT_NE(outDensity, nullptr);
  ASSERT_NE(out->GetPointData()->GetArray("Displacement"), nullptr);
  for (int k = 0; k < 2; ++k)
  {
    for (int j = 0; j < 3; ++j)
    {
      for (int i = 0; i < 4; ++i)
      {
        const vtkIdType id = Id(out, i, j, k);
        const double x[3] = { 11 + 0.5 * i, 21 + 2.0 * j, 31 + 1.5 * k };
        ExpectPoint(out, id, x, 1e-6);
        EXPECT_EQ(outDensity->GetTuple1(id), 0.25 * id);
      }
    }
  }
}

TEST_F(CLI, PerAxisLimitsParse)
{
  ExpectSuccess(this->Deform(this->Box(), this->Moves(GoodMove),
    { "--compression", "0.9,0.8,0.7", "--stretch", "1.1,1.2,1.3", "--shear", "0.1,0.2,0.3" }));
  EXPECT_TRUE(fs::exists(this->Path("out.vts")));
  // Three values reach the filter: "1,1,1 / 1,1,1 / 0,0,0" is rigid.
  ExpectSuccess(this->Deform(this->Box(), this->Moves("0 0 0 0.5 0 0\n"),
    { "--compression", "1,1,1", "--stretch", "1, 1, 1", "--shear=0,0,0" }));
  auto out = this->ReadOutput();
  const double corner[3] = { 4.5, 3, 2 };
  ExpectPoint(out, Id(out, 4, 3, 2), corner, 1e-6);
}

TEST_F(CLI, PerAxisLimitsAreAnisotropic)
{
  // Stretch along i only: pulling the end of a row along +x moves nobody when i may
  // stretch enough, but a pull along +z (k links, stiff) drags the whole column.
  const std::string input = this->WriteGrid(MakeGrid(3, 1, 3), "sheet.vts");
  ExpectSuccess(this->Deform(input, this->Moves("2 0 0 3 0 0\n"),
    { "--stretch", "2,1,1", "--compression", "1", "--shear", "0" }));
  auto out = this->ReadOutput();
  double x[3];
  out->GetPoint(Id(out, 1, 0, 0), x);
  EXPECT_NEAR(x[0], 1.0, 1e-9); // the i link stretched to 2
  out->GetPoint(Id(out, 2, 0, 1), x);
  EXPECT_NEAR(x[0], 3.0, 1e-9); // the k link did not shear: element (2,0,1) followed
}

TEST_F(CLI, FloatPointsStayFloat)
{
  const std::string input = this->WriteGrid(MakeGrid(4, 4, 4, 0.5, true), "float.vts");
  ExpectSuccess(this->Deform(input, this->Moves("1 1 1 0.6 0.5 0.5\n")));
  auto out = this->ReadOutput();
  EXPECT_EQ(out->GetPoints()->GetDataType(), VTK_FLOAT);
  const double target[3] = { 0.6, 0.5, 0.5 };
  ExpectPoint(out, Id(out, 1, 1, 1), target, 1e-6);
}

TEST_F(CLI, OutputIsBinaryAppendedAndReplacesExistingFile)
{
  this->WriteText("out.vts", "old contents");
  ExpectSuccess(this->Deform(this->Box(), this->Moves(GoodMove)));
  const std::string text = Slurp(this->Path("out.vts"));
  EXPECT_NE(text.find("<AppendedData encoding=\"raw\">"), std::string::npos);
  EXPECT_EQ(this->ReadOutput()->GetNumberOfPoints(), 60);
  // Only the inputs and the output are left: no temporary file.
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(this->Dir))
  {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{ "box.vts", "moves.txt", "out.vts" }));
}

TEST_F(CLI, OutputCanBeChainedAsInput)
{
  // The output (with its Displacement array) is a valid rest shape for another run.
  ExpectSuccess(this->Deform(this->Box(), this->Moves(GoodMove)));
  fs::rename(this->Path("out.vts"), this->Path("first.vts"));
  ExpectSuccess(this->Deform(this->Path("first.vts"), this->Moves("2 1 1 2.2 1.1 1.2\n")));
  auto out = this->ReadOutput();
  const double target[3] = { 2.2, 1.1, 1.2 };
  ExpectPoint(out, Id(out, 2, 1, 1), target, 1e-9);
}

TEST_F(CLI, ShippedBlockDataRuns)
{
  const std::string data = std::string(CHAINMAIL_SOURCE_DIR) + "/Data/";
  const Result r = this->Run({ "deform", data + "block.vts", "-o", this->Path("out.vts"), "--moves",
    data + "block_moves.txt", "--pinned", "Pinned", "--stats" });
  ExpectSuccess(r);
  EXPECT_TRUE(std::regex_match(r.Out, StatsLine)) << r.Out;
  EXPECT_EQ(r.Out.rfind("moves=3 ", 0), 0u) << r.Out;
  auto out = this->ReadOutput();
  int dims[3];
  out->GetDimensions(dims);
  EXPECT_EQ(dims[0], 16);
  EXPECT_EQ(dims[1], 16);
  EXPECT_EQ(dims[2], 8);
  vtkDataArray* pinned = out->GetPointData()->GetArray("Pinned");
  vtkDataArray* disp = out->GetPointData()->GetArray("Displacement");
  ASSERT_NE(pinned, nullptr);
  ASSERT_NE(disp, nullptr);
  // The corner reaches the last target (Data/README.md: every step is within the limits).
  const double corner[3] = { 15.6, 15.5, 8.2 };
  ExpectPoint(out, Id(out, 15, 15, 7), corner, 1e-9);
  for (vtkIdType id = 0; id < out->GetNumberOfPoints(); ++id)
  {
    if (pinned->GetTuple1(id) != 0)
    {
      double d[3];
      disp->GetTuple(id, d);
      EXPECT_EQ(d[0] * d[0] + d[1] * d[1] + d[2] * d[2], 0.0) << "pinned point " << id;
    }
  }
}

//------------------------------------------------------------------------------
// Bad input files

TEST_F(CLI, MissingInputFile)
{
  this->ExpectBadInput(
    this->Deform(this->Path("nope.vts"), this->Moves(GoodMove)), "does not exist");
}

TEST_F(CLI, InputIsDirectory)
{
  // A directory is read as a DICOM series, whatever its name.
  fs::create_directory(this->Path("grid.vts"));
  this->ExpectBadInput(
    this->Deform(this->Path("grid.vts"), this->Moves(GoodMove)), "is an empty directory");
}

TEST_F(CLI, EmptyInputFile)
{
  this->ExpectBadInput(
    this->Deform(this->WriteText("empty.vts", ""), this->Moves(GoodMove)), "empty");
}

TEST_F(CLI, GarbageInputFile)
{
  std::string garbage;
  unsigned state = 12345;
  for (int n = 0; n < 4096; ++n)
  {
    state = state * 1103515245u + 12345u;
    garbage += static_cast<char>(state >> 16);
  }
  this->ExpectBadInput(
    this->Deform(this->WriteText("garbage.vts", garbage), this->Moves(GoodMove)), "garbage.vts");
}

TEST_F(CLI, TruncatedXmlInputFile)
{
  const std::string full = Slurp(this->WriteGrid(MakeGrid(5, 4, 3), "full.vts", true));
  const std::string input = this->WriteText("cut.vts", full.substr(0, full.size() / 2));
  this->ExpectBadInput(this->Deform(input, this->Moves(GoodMove)), "cut.vts");
}

TEST_F(CLI, TruncatedBinaryInputFile)
{
  const std::string full = Slurp(this->WriteGrid(MakeGrid(5, 4, 3), "full.vts"));
  const std::size_t data = full.find("<AppendedData");
  ASSERT_NE(data, std::string::npos);
  const std::string input = this->WriteText("cut.vts", full.substr(0, data + 60));
  this->ExpectBadInput(this->Deform(input, this->Moves(GoodMove)), "cut.vts");
}

TEST_F(CLI, ImageDataFileNamedVts)
{
  vtkNew<vtkImageData> image;
  image->SetDimensions(3, 3, 3);
  const std::string vti = this->Path("image.vti");
  vtkNew<vtkXMLImageDataWriter> writer;
  writer->SetInputData(image);
  writer->SetFileName(vti.c_str());
  ASSERT_EQ(writer->Write(), 1);
  fs::rename(vti, this->Path("image.vts"));
  this->ExpectBadInput(
    this->Deform(this->Path("image.vts"), this->Moves(GoodMove)), "not a readable VTK XML");
}

TEST_F(CLI, UnsupportedInputExtension)
{
  const std::string input = this->WriteText("grid.vtk", "# vtk DataFile Version 3.0\n");
  this->ExpectBadInput(this->Deform(input, this->Moves(GoodMove)), "unsupported type");
}

TEST_F(CLI, SinglePointGrid)
{
  const std::string input = this->WriteGrid(MakeGrid(1, 1, 1), "one.vts");
  this->ExpectBadInput(this->Deform(input, this->Moves("0 0 0 1 1 1\n")), "at least 2 points");
}

TEST_F(CLI, GridWithoutPoints)
{
  auto grid = vtkSmartPointer<vtkStructuredGrid>::New();
  grid->SetDimensions(0, 0, 0);
  const std::string input = this->WriteGrid(grid, "nothing.vts");
  this->ExpectBadInput(this->Deform(input, this->Moves("")), "at least 2 points");
}

TEST_F(CLI, NanPointInInput)
{
  auto grid = MakeGrid(5, 4, 3);
  grid->GetPoints()->SetPoint(7, std::nan(""), 1, 0);
  const std::string input = this->WriteGrid(grid, "nan.vts");
  this->ExpectBadInput(this->Deform(input, this->Moves(GoodMove)), "non-finite");
}

TEST_F(CLI, InfinitePointInInput)
{
  auto grid = MakeGrid(5, 4, 3);
  grid->GetPoints()->SetPoint(7, 2, std::numeric_limits<double>::infinity(), 0);
  const std::string input = this->WriteGrid(grid, "inf.vts");
  this->ExpectBadInput(this->Deform(input, this->Moves(GoodMove)), "non-finite");
}

TEST_F(CLI, RotatedRestShapeViolatesLimits)
{
  // Rotate by 45 degrees about z: i-links point along (1, 1)/sqrt(2), sheared far past 0.1.
  auto grid = MakeGrid(5, 4, 3);
  const double c = std::sqrt(0.5);
  for (vtkIdType id = 0; id < grid->GetNumberOfPoints(); ++id)
  {
    double x[3];
    grid->GetPoint(id, x);
    grid->GetPoints()->SetPoint(id, c * (x[0] - x[1]), c * (x[0] + x[1]), x[2]);
  }
  const std::string input = this->WriteGrid(grid, "rotated.vts");
  this->ExpectBadInput(this->Deform(input, this->Moves(GoodMove)), "violates the limits");
}

TEST_F(CLI, DisplacedPointViolatesLimits)
{
  auto grid = MakeGrid(5, 4, 3);
  grid->GetPoints()->SetPoint(Id(grid, 2, 2, 1), 2, 2, 4);
  const std::string input = this->WriteGrid(grid, "bumped.vts");
  this->ExpectBadInput(this->Deform(input, this->Moves(GoodMove)), "violates the limits");
}

TEST_F(CLI, MirroredGridIsRejected)
{
  // Lattice axis i runs along -x.
  auto grid = MakeGrid(5, 4, 3);
  for (vtkIdType id = 0; id < grid->GetNumberOfPoints(); ++id)
  {
    double x[3];
    grid->GetPoint(id, x);
    grid->GetPoints()->SetPoint(id, -x[0], x[1], x[2]);
  }
  const std::string input = this->WriteGrid(grid, "mirrored.vts");
  this->ExpectBadInput(this->Deform(input, this->Moves(GoodMove)), "do not point along +x");
}

//------------------------------------------------------------------------------
// Bad limits

TEST_F(CLI, CompressionOutOfRange)
{
  this->ExpectUsageError(
    this->Deform(this->Box(), this->Moves(GoodMove), { "--compression", "1.5" }),
    "--compression \"1.5\"");
  this->ExpectUsageError(this->Deform(this->Box(), this->Moves(GoodMove), { "--compression", "0" }),
    "--compression \"0\"");
}

TEST_F(CLI, NegativeCompression)
{
  this->ExpectUsageError(this->Deform(this->Box(), this->Moves(GoodMove), { "--compression=-0.5" }),
    "--compression \"-0.5\"");
}

TEST_F(CLI, StretchBelowOne)
{
  this->ExpectUsageError(
    this->Deform(this->Box(), this->Moves(GoodMove), { "--stretch", "0.9" }), "--stretch \"0.9\"");
}

TEST_F(CLI, NegativeShear)
{
  this->ExpectUsageError(
    this->Deform(this->Box(), this->Moves(GoodMove), { "--shear", "-0.1" }), "--shear \"-0.1\"");
}

TEST_F(CLI, PerAxisLimitOutOfRange)
{
  this->ExpectUsageError(
    this->Deform(this->Box(), this->Moves(GoodMove), { "--stretch", "1.1,0.5,1.2" }), "axis j");
}

TEST_F(CLI, LimitNotANumber)
{
  for (const char* bad : { "abc", "0.5x", "1..2", "0x", "+" })
  {
    this->ExpectUsageError(
      this->Deform(this->Box(), this->Moves(GoodMove), { "--compression", bad }), "not a number");
  }
}

TEST_F(CLI, LimitNotFinite)
{
  for (const char* bad : { "nan", "inf", "-inf", "1e999" })
  {
    this->ExpectUsageError(
      this->Deform(this->Box(), this->Moves(GoodMove), { std::string("--stretch=") + bad }),
      "not finite");
  }
}

TEST_F(CLI, LimitWrongCount)
{
  for (const char* bad : { "0.9,0.8", "0.9,0.8,0.7,0.6", "0.9,0.8,0.7," })
  {
    this->ExpectUsageError(
      this->Deform(this->Box(), this->Moves(GoodMove), { "--compression", bad }),
      "three comma-separated");
  }
}

TEST_F(CLI, LimitEmptyPiece)
{
  for (const char* bad : { "", "0.9,,0.7", ",0.8,0.7", " " })
  {
    this->ExpectUsageError(
      this->Deform(this->Box(), this->Moves(GoodMove), { "--shear", bad }), "empty value");
  }
}

//------------------------------------------------------------------------------
// Bad moves files

TEST_F(CLI, MovesFileMissing)
{
  this->ExpectBadInput(this->Deform(this->Box(), this->Path("nope.txt")), "does not exist");
}

TEST_F(CLI, MovesFileIsDirectory)
{
  fs::create_directory(this->Path("moves.d"));
  this->ExpectBadInput(this->Deform(this->Box(), this->Path("moves.d")), "is a directory");
}

TEST_F(CLI, MovesWrongTokenCount)
{
  const std::string moves = this->Moves("# header\n2 1 1 2.1 1 1\n1 2 3 4 5\n");
  this->ExpectBadInput(
    this->Deform(this->Box(), moves), moves + ":3: expected \"i j k x y z\", got \"1 2 3 4 5\"");
}

TEST_F(CLI, MovesTooManyTokens)
{
  const std::string moves = this->Moves("2 1 1 2.1 1 1 7\n");
  this->ExpectBadInput(this->Deform(this->Box(), moves), moves + ":1: expected");
}

TEST_F(CLI, MovesNonIntegerIndex)
{
  const std::string moves = this->Moves("\n1.5 1 1 2.1 1 1\n");
  this->ExpectBadInput(this->Deform(this->Box(), moves), moves + ":2: expected");
}

TEST_F(CLI, MovesNonNumberTarget)
{
  const std::string moves = this->Moves("2 1 1 2.1 one 1\n");
  this->ExpectBadInput(this->Deform(this->Box(), moves), moves + ":1: expected");
}

TEST_F(CLI, MovesHexadecimalTargetIsMalformed)
{
  // strtod reads hexadecimal floats; the moves file, like every number option, takes decimal.
  for (const char* hex : { "0x10", "-0X1p4", "+0x2" })
  {
    const std::string moves = this->Moves(std::string("2 1 1 ") + hex + " 1 1\n");
    this->ExpectBadInput(this->Deform(this->Box(), moves), moves + ":1: expected");
  }
}

TEST_F(CLI, LimitHexadecimalIsNotANumber)
{
  this->ExpectUsageError(
    this->Deform(this->Box(), this->Moves(GoodMove), { "--stretch", "0x2" }), "not a number");
}

TEST_F(CLI, MovesTrailingCommentIsMalformed)
{
  const std::string moves = this->Moves("2 1 1 2.1 1 1 # drag\n");
  this->ExpectBadInput(this->Deform(this->Box(), moves), moves + ":1: expected");
}

TEST_F(CLI, MovesNanTarget)
{
  const std::string moves = this->Moves("2 1 1 2.1 1 1\n2 1 1 nan 1 1\n");
  this->ExpectBadInput(this->Deform(this->Box(), moves), moves + ":2: the target is not finite");
}

TEST_F(CLI, MovesInfiniteTarget)
{
  const std::string moves = this->Moves("2 1 1 2.1 1 -inf\n");
  this->ExpectBadInput(this->Deform(this->Box(), moves), moves + ":1: the target is not finite");
}

TEST_F(CLI, MovesIndexOutOfRange)
{
  const std::string moves = this->Moves("2 1 1 2.1 1 1\n\n5 0 0 1 1 1\n");
  const Result r = this->Deform(this->Box(), moves);
  this->ExpectBadInput(r, moves + ":3:");
  EXPECT_NE(r.Err.find("5x4x3"), std::string::npos) << r.Err;
}

TEST_F(CLI, MovesNegativeIndex)
{
  const std::string moves = this->Moves("0 -1 0 1 1 1\n");
  this->ExpectBadInput(this->Deform(this->Box(), moves), moves + ":1: element (0,-1,0)");
}

TEST_F(CLI, MovesCutLineMalformedOrDegenerate)
{
  // The grammar is vtkChainMailMoveList's: a malformed cut names its line like a malformed
  // move; a blade that sweeps no area names its line too, and nothing is written.
  const std::string bad = this->Moves("2 1 1 2.1 1 1\ncut 0 0 0 1 1 1\n");
  this->ExpectBadInput(this->Deform(this->Box(), bad),
    bad + ":2: expected \"cut ax ay az bx by bz cx cy cz dx dy dz\", got \"cut 0 0 0 1 1 1\"");
  const std::string flat = this->Moves("2 1 1 2.1 1 1\n\ncut 1 1 1 1 1 1 2 2 2 2 2 2\n");
  this->ExpectBadInput(this->Deform(this->Box(), flat), flat + ":3: the blade sweeps no area");
}

// Issue 13: a cut line severs the links it crosses, in file order with the moves: the grid
// (5x4x3) cut between i = 1 and 2, then its i = 4 face pulled: the i <= 1 side stays.
TEST_F(CLI, MovesCutLineSeversAndMovesInterleave)
{
  const std::string moves = this->Moves("2 1 1 2.05 1 1\n"
                                        "cut 1.5 -1 -1 1.5 -1 9 1.5 9 -1 1.5 9 9\n"
                                        "4 1 1 9 1 1\n");
  const Result r = this->Deform(this->Box(), moves, { "--stats" });
  ExpectSuccess(r);
  EXPECT_NE(r.Out.find("moves=2 "), std::string::npos) << r.Out;
  EXPECT_NE(r.Out.find("cuts=1 severed=12"), std::string::npos) << r.Out;
  auto out = this->ReadOutput();
  vtkDataArray* severed = out->GetPointData()->GetArray("SeveredLinks");
  vtkDataArray* pieces = out->GetPointData()->GetArray("ComponentId");
  ASSERT_NE(severed, nullptr);
  ASSERT_NE(pieces, nullptr);
  auto rest = MakeGrid(5, 4, 3);
  for (vtkIdType id = 0; id < out->GetNumberOfPoints(); ++id)
  {
    const int i = static_cast<int>(id % 5);
    EXPECT_EQ(severed->GetComponent(id, 0), i == 1 ? 1.0 : 0.0) << id;
    double x[3], x0[3];
    out->GetPoint(id, x);
    rest->GetPoint(id, x0);
    if (i <= 1)
    {
      // Moved only by the first move (before the cut), which reaches no further than i = 1's
      // slack: the second move must not have moved them at all.
      EXPECT_NEAR(x[0], x0[0], 0.1) << id;
      EXPECT_NE(pieces->GetComponent(id, 0), pieces->GetComponent(4 + 5 * (1 + 4 * 1), 0));
    }
    else
    {
      EXPECT_GT(x[0], x0[0] + 2.0) << id;
    }
  }
}

// A deformed cut output fed back in: its severed links are off their limits, which the
// rest-shape check must not count (the mask says they are cut), and the cuts carry on.
TEST_F(CLI, DeformedCutOutputDeformsAgain)
{
  const std::string first = this->Moves("cut 1.5 -1 -1 1.5 -1 9 1.5 9 -1 1.5 9 9\n"
                                        "4 1 1 9 1 1\n");
  ExpectSuccess(this->Deform(this->Box(), first));
  const std::string cut1 = this->Path("cut1.vts");
  fs::rename(this->Path("out.vts"), cut1);
  const Result r = this->Deform(cut1, this->Moves("4 1 1 10 1 1\n"), { "--stats" });
  ExpectSuccess(r);
  auto out = this->ReadOutput();
  vtkDataArray* severed = out->GetPointData()->GetArray("SeveredLinks");
  ASSERT_NE(severed, nullptr);
  for (vtkIdType id = 0; id < out->GetNumberOfPoints(); ++id)
  {
    EXPECT_EQ(severed->GetComponent(id, 0), id % 5 == 1 ? 1.0 : 0.0) << id;
  }
  double x[3];
  out->GetPoint(4 + 5 * (1 + 4 * 1), x);
  EXPECT_DOUBLE_EQ(x[0], 10.0);
}

// A blade lying on a plane of nodes (x = 2) severs one layer, the +i links leaving it: 12,
// two pieces, no links in the plane.
TEST_F(CLI, CutOnANodePlaneSeversOneLayer)
{
  const Result r =
    this->Deform(this->Box(), this->Moves("cut 2 -1 -1 2 -1 9 2 9 -1 2 9 9\n"), { "--stats" });
  ExpectSuccess(r);
  EXPECT_NE(r.Out.find("cuts=1 severed=12 "), std::string::npos) << r.Out;
  auto out = this->ReadOutput();
  vtkDataArray* severed = out->GetPointData()->GetArray("SeveredLinks");
  vtkDataArray* pieces = out->GetPointData()->GetArray("ComponentId");
  ASSERT_NE(severed, nullptr);
  ASSERT_NE(pieces, nullptr);
  std::set<double> ids;
  for (vtkIdType id = 0; id < out->GetNumberOfPoints(); ++id)
  {
    EXPECT_EQ(severed->GetComponent(id, 0), id % 5 == 2 ? 1.0 : 0.0) << id;
    ids.insert(pieces->GetComponent(id, 0));
  }
  EXPECT_EQ(ids.size(), 2u);
}

// The cut arrays are in every output: an uncut run, and a cut that misses the object.
TEST_F(CLI, CutArraysAreAlwaysWritten)
{
  for (const std::string& text :
    { std::string(GoodMove), std::string("cut 50 -1 -1 50 -1 9 50 9 -1 50 9 9\n") })
  {
    ExpectSuccess(this->Deform(this->Box(), this->Moves(text)));
    auto out = this->ReadOutput();
    vtkDataArray* severed = out->GetPointData()->GetArray("SeveredLinks");
    vtkDataArray* pieces = out->GetPointData()->GetArray("ComponentId");
    ASSERT_NE(severed, nullptr) << text;
    ASSERT_NE(pieces, nullptr) << text;
    ASSERT_EQ(severed->GetNumberOfTuples(), out->GetNumberOfPoints());
    for (vtkIdType id = 0; id < out->GetNumberOfPoints(); ++id)
    {
      EXPECT_EQ(severed->GetComponent(id, 0), 0.0);
      EXPECT_EQ(pieces->GetComponent(id, 0), 0.0);
    }
  }
}

// A huge blade is named as such.
TEST_F(CLI, CutLineHugeBlade)
{
  const std::string moves = this->Moves("cut 1e160 -1 -1 1e160 -1 9 -1e160 9 -1 -1e160 9 9\n");
  this->ExpectBadInput(
    this->Deform(this->Box(), moves), moves + ":1: the blade's coordinates are too large");
}

// --stats counts tears apart from the blade's cuts: a tearing bar yanked at its end.
TEST_F(CLI, StatsCountTornLinks)
{
  auto grid = MakeGrid(10, 1, 1);
  AddLabels(grid, [](int, int, int) { return 1; });
  const std::string input = this->WriteGrid(grid, "bar.vts");
  const std::string table = this->WriteText(
    "tear.json", Table({ "\"label\": 1, \"stretch\": 1.2, \"tear_stretch\": 1.5" }));
  const Result r = this->Deform(
    input, this->Moves("9 0 0 15 0 0\n"), { "--labels", "Label", "--tissues", table, "--stats" });
  ExpectSuccess(r);
  auto out = this->ReadOutput();
  vtkDataArray* severed = out->GetPointData()->GetArray("SeveredLinks");
  ASSERT_NE(severed, nullptr);
  long bits = 0;
  for (vtkIdType id = 0; id < out->GetNumberOfPoints(); ++id)
  {
    bits += static_cast<long>(severed->GetComponent(id, 0)) & 1;
  }
  EXPECT_GE(bits, 1);
  EXPECT_NE(r.Out.find(" torn=" + std::to_string(bits) + " "), std::string::npos) << r.Out;
  EXPECT_EQ(r.Out.find("severed="), std::string::npos) << "no blade: " << r.Out;
  // Without tear_stretch there is nothing to count, and no torn= field.
  const std::string plain = this->WriteText("plain.json", Table({ "\"label\": 1" }));
  const Result q = this->Deform(
    input, this->Moves("9 0 0 15 0 0\n"), { "--labels", "Label", "--tissues", plain, "--stats" });
  ExpectSuccess(q);
  EXPECT_EQ(q.Out.find("torn="), std::string::npos) << q.Out;
}

//------------------------------------------------------------------------------
// Bad pinned array, bad output

TEST_F(CLI, PinnedArrayMissing)
{
  this->ExpectBadInput(this->Deform(this->Box(), this->Moves(GoodMove), { "--pinned", "Pinned" }),
    "--pinned \"Pinned\"");
}

TEST_F(CLI, PinnedEmptyName)
{
  this->ExpectUsageError(
    this->Deform(this->Box(), this->Moves(GoodMove), { "--pinned", "" }), "--pinned: empty value");
}

TEST_F(CLI, PinnedArrayNotInteger)
{
  // Temperature is a double array.
  this->ExpectBadInput(
    this->Deform(this->Box(), this->Moves(GoodMove), { "--pinned", "Temperature" }), "integer");
}

TEST_F(CLI, PinnedArrayWithThreeComponents)
{
  auto grid = MakeGrid(5, 4, 3);
  vtkNew<vtkIntArray> pins;
  pins->SetName("Pins3");
  pins->SetNumberOfComponents(3);
  pins->SetNumberOfTuples(grid->GetNumberOfPoints());
  pins->Fill(0);
  grid->GetPointData()->AddArray(pins);
  const std::string input = this->WriteGrid(grid, "pins3.vts");
  this->ExpectBadInput(
    this->Deform(input, this->Moves(GoodMove), { "--pinned", "Pins3" }), "1 component");
}

TEST_F(CLI, OutputDirectoryMissing)
{
  const Result r = this->Run({ "deform", this->Box(), "-o", this->Path("no/such/out.vts"),
    "--moves", this->Moves(GoodMove) });
  ExpectError(r, 1, "does not exist");
  EXPECT_FALSE(fs::exists(this->Path("no")));
}

TEST_F(CLI, OutputIsDirectory)
{
  fs::create_directory(this->Path("out.vts"));
  const Result r = this->Deform(this->Box(), this->Moves(GoodMove));
  ExpectError(r, 1, "is a directory");
  EXPECT_TRUE(fs::is_directory(this->Path("out.vts")));
}

TEST_F(CLI, OutputDirectoryNotWritable)
{
  // Tests may run as root, for whom permission bits do not stop writes; /proc refuses new
  // files from anyone.
  if (!fs::is_directory("/proc/self"))
  {
    GTEST_SKIP() << "no /proc";
  }
  const Result r = this->Run(
    { "deform", this->Box(), "-o", "/proc/chainmail-out.vts", "--moves", this->Moves(GoodMove) });
  ExpectError(r, 1, "/proc/chainmail-out.vts");
  EXPECT_FALSE(fs::exists("/proc/chainmail-out.vts"));
}

TEST_F(CLI, FailureKeepsExistingOutput)
{
  // A failed run never half-writes: an older output stays as it was.
  this->WriteText("out.vts", "old contents");
  const Result r = this->Deform(this->Box(), this->Moves("9 9 9 0 0 0\n"));
  ExpectError(r, 1, "outside the grid");
  EXPECT_EQ(Slurp(this->Path("out.vts")), "old contents");
}

//------------------------------------------------------------------------------
// Labels and tissue tables: behaviour

TEST_F(CLI, RigidTissueInsideSoftTissueKeepsItsShape)
{
  // A rigid 3x3x3 block (label 2) inside soft tissue (label 1); the drag of the top pulls it
  // along. Links inside the block must keep their rest vectors, the soft links stretch.
  auto grid = MakeGrid(8, 8, 8);
  auto rigid = [](int i, int j, int k)
  { return i >= 3 && i <= 5 && j >= 3 && j <= 5 && k >= 3 && k <= 5; };
  AddLabels(grid, [&](int i, int j, int k) { return rigid(i, j, k) ? 2 : 1; });
  const std::string input = this->WriteGrid(grid, "labelled.vts");
  const std::string table = this->WriteText("table.json",
    Table({ "\"label\": 1, \"name\": \"soft\"",
      "\"label\": 2, \"name\": \"rigid\", \"compression\": 1, \"stretch\": 1, \"shear\": 0" }));
  ExpectSuccess(this->Deform(input, this->Moves("4 4 7 4.3 4.2 8.5\n4 4 7 4.6 4.3 10\n"),
    { "--labels", "Label", "--tissues", table }));
  auto out = this->ReadOutput();

  const double target[3] = { 4.6, 4.3, 10 };
  ExpectPoint(out, Id(out, 4, 4, 7), target, 1e-9);
  auto inBlock = [&](const int* a, const int* b)
  { return rigid(a[0], a[1], a[2]) && rigid(b[0], b[1], b[2]); };
  EXPECT_LT(MaxLinkChange(out, grid, inBlock), 1e-9);
  EXPECT_GT(MaxLinkChange(out, grid, [](const int*, const int*) { return true; }), 0.1);
  // The block did move (a translation), so the check above is not trivially true.
  double x[3];
  out->GetPoint(Id(out, 4, 4, 4), x);
  EXPECT_GT(x[2], 4.5);
}

TEST_F(CLI, LabelZeroPointsKeepInputPositions)
{
  // A U-shaped object: label 0 in the notch i = 2..4, k >= 2. The notch points sit off the
  // lattice a little, to show that they pass through as they are.
  auto grid = MakeGrid(7, 5, 4);
  auto notch = [](int i, int, int k) { return i >= 2 && i <= 4 && k >= 2; };
  AddLabels(grid, [&](int i, int j, int k) { return notch(i, j, k) ? 0 : 1; });
  for (int k = 2; k < 4; ++k)
  {
    for (int j = 0; j < 5; ++j)
    {
      for (int i = 2; i <= 4; ++i)
      {
        grid->GetPoints()->SetPoint(Id(grid, i, j, k), i + 0.05, j - 0.05, k + 0.05);
      }
    }
  }
  const std::string input = this->WriteGrid(grid, "u.vts");
  // Push the top of the right arm into the notch.
  const std::string moves = this->Moves("5 2 3 4.2 2 3\n");

  // Without labels the notch is solid and gets pushed along.
  ExpectSuccess(this->Deform(input, moves));
  auto solid = this->ReadOutput();
  double x[3];
  solid->GetPoint(Id(solid, 4, 2, 3), x);
  EXPECT_LT(x[0], 4.0);

  ExpectSuccess(this->Deform(input, moves, { "--labels", "Label" }));
  auto out = this->ReadOutput();
  const double target[3] = { 4.2, 2, 3 };
  ExpectPoint(out, Id(out, 5, 2, 3), target, 1e-9);
  vtkDataArray* disp = out->GetPointData()->GetArray("Displacement");
  ASSERT_NE(disp, nullptr);
  ASSERT_NE(out->GetPointData()->GetArray("Label"), nullptr);
  int movedObject = 0;
  for (int k = 0; k < 4; ++k)
  {
    for (int j = 0; j < 5; ++j)
    {
      for (int i = 0; i < 7; ++i)
      {
        const vtkIdType id = Id(out, i, j, k);
        double x0[3];
        grid->GetPoint(id, x0);
        if (notch(i, j, k))
        {
          ExpectPoint(out, id, x0, 0.0);
          const double* d = disp->GetTuple3(id);
          EXPECT_EQ(d[0] * d[0] + d[1] * d[1] + d[2] * d[2], 0.0) << "point " << id;
        }
        else
        {
          out->GetPoint(id, x);
          movedObject += x[0] != x0[0] || x[1] != x0[1] || x[2] != x0[2];
        }
      }
    }
  }
  EXPECT_GT(movedObject, 1);
}

TEST_F(CLI, LabelsWithoutTissuesUseTheLimitFlags)
{
  // Labels only mark the object; rigid flags then move all of it as one piece.
  auto grid = MakeGrid(6, 4, 4);
  auto outside = [](int i, int, int k) { return i >= 2 && i <= 3 && k >= 1; };
  AddLabels(grid, [&](int i, int j, int k) { return outside(i, j, k) ? 0 : 7; });
  const std::string input = this->WriteGrid(grid, "u.vts");
  ExpectSuccess(this->Deform(input, this->Moves("0 0 3 0.5 -0.25 4\n"),
    { "--labels", "Label", "--compression", "1", "--stretch", "1", "--shear", "0" }));
  auto out = this->ReadOutput();
  for (int k = 0; k < 4; ++k)
  {
    for (int j = 0; j < 4; ++j)
    {
      for (int i = 0; i < 6; ++i)
      {
        const vtkIdType id = Id(out, i, j, k);
        double x[3];
        grid->GetPoint(id, x);
        if (!outside(i, j, k))
        {
          x[0] += 0.5, x[1] -= 0.25, x[2] += 1;
        }
        ExpectPoint(out, id, x, 1e-9);
      }
    }
  }
}

TEST_F(CLI, ShippedTissueTablesLoad)
{
  const std::string tissues = std::string(CHAINMAIL_SOURCE_DIR) + "/Data/tissues/";
  auto grid = MakeGrid(5, 5, 5);
  AddLabels(grid, [](int, int, int) { return 1; });
  const std::string input = this->WriteGrid(grid, "ones.vts");
  for (const char* name : { "soft_tissue.json", "muscle_anisotropic.json", "fat.json",
         "rigid_bone.json", "abdomen.json" })
  {
    const Result r = this->Deform(input, this->Moves("2 2 4 2.1 2 4.1\n"),
      { "--labels", "Label", "--tissues", tissues + name, "--release-relax", "10", "--stats" });
    ExpectSuccess(r);
    EXPECT_TRUE(std::regex_match(r.Out, RelaxStatsLine)) << name << ": " << r.Out;
  }
  // rigid_bone.json really is rigid: the whole object translates with the grabbed element.
  ExpectSuccess(this->Deform(input, this->Moves("2 2 4 2.1 2 4.1\n"),
    { "--labels", "Label", "--tissues", tissues + "rigid_bone.json" }));
  auto out = this->ReadOutput();
  for (vtkIdType id = 0; id < out->GetNumberOfPoints(); ++id)
  {
    double x[3];
    grid->GetPoint(id, x);
    x[0] += 0.1, x[2] += 0.1;
    ExpectPoint(out, id, x, 1e-9);
  }
}

TEST_F(CLI, ShippedPhantomRuns)
{
  // Exactly the command of Data/README.md.
  const std::string data = std::string(CHAINMAIL_SOURCE_DIR) + "/Data/";
  fs::create_directory(this->Path("out"));
  const Result r = this->Run(
    { "deform", data + "phantom.vts", "-o", this->Path("out/phantom_deformed.vts"), "--moves",
      data + "phantom_moves.txt", "--labels", "Label", "--tissues", data + "tissues/abdomen.json",
      "--pinned", "Pinned", "--relax", "2", "--release-relax", "200", "--stats" });
  ExpectSuccess(r);
  EXPECT_TRUE(std::regex_match(r.Out, RelaxStatsLine)) << r.Out;
  EXPECT_EQ(r.Out.rfind("moves=3 ", 0), 0u) << r.Out;

  vtkNew<vtkXMLStructuredGridReader> reader;
  reader->SetFileName((data + "phantom.vts").c_str());
  reader->Update();
  vtkStructuredGrid* rest = reader->GetOutput();
  auto out = this->ReadOutput("out/phantom_deformed.vts");
  int dims[3];
  out->GetDimensions(dims);
  ASSERT_EQ(dims[0], 20);
  ASSERT_EQ(dims[1], 20);
  ASSERT_EQ(dims[2], 10);
  EXPECT_EQ(out->GetPoints()->GetDataType(), VTK_FLOAT);
  vtkDataArray* label = out->GetPointData()->GetArray("Label");
  vtkDataArray* pinned = out->GetPointData()->GetArray("Pinned");
  ASSERT_NE(label, nullptr);
  ASSERT_NE(pinned, nullptr);
  ASSERT_NE(out->GetPointData()->GetArray("Displacement"), nullptr);
  int counts[5] = { 0, 0, 0, 0, 0 };
  double lift = 0.0;
  for (vtkIdType id = 0; id < out->GetNumberOfPoints(); ++id)
  {
    const int l = static_cast<int>(label->GetTuple1(id));
    ASSERT_GE(l, 0);
    ASSERT_LE(l, 4);
    ++counts[l];
    double x[3], x0[3];
    out->GetPoint(id, x);
    rest->GetPoint(id, x0);
    if (l == 0 || pinned->GetTuple1(id) != 0)
    {
      ExpectPoint(out, id, x0, 0.0);
    }
    lift = std::max(lift, x[2] - x0[2]);
  }
  // Every tissue is present, and the drag left the top of the arm raised after release.
  for (int l = 0; l <= 4; ++l)
  {
    EXPECT_GT(counts[l], 0) << "label " << l;
  }
  EXPECT_GT(lift, 0.1);
  // The bone rod stayed rigid.
  auto bone = [&](const int* a, const int* b)
  {
    return label->GetTuple1(Id(out, a[0], a[1], a[2])) == 4 &&
      label->GetTuple1(Id(out, b[0], b[1], b[2])) == 4;
  };
  EXPECT_LT(MaxLinkChange(out, rest, bone), 1e-5);
}

TEST_F(CLI, MoveOfLabelZeroElementFails)
{
  auto grid = MakeGrid(5, 4, 3);
  AddLabels(grid, [](int i, int, int) { return i == 0 ? 0 : 1; });
  const std::string input = this->WriteGrid(grid, "labelled.vts");
  const std::string moves = this->Moves("2 1 1 2.1 1 1\n0 1 1 0.1 1 1\n");
  this->ExpectBadInput(this->Deform(input, moves, { "--labels", "Label" }),
    moves + ":2: element (0,1,1) is not part of the object");
}

//------------------------------------------------------------------------------
// Obstacles and walls: behaviour

TEST_F(CLI, SphereObstacleStopsTheDrag)
{
  const std::string input = this->WriteGrid(MakeGrid(5, 5, 5), "cube.vts");
  const double c[3] = { 7, 2, 2 }, radius = 1.5;
  const Result r =
    this->Deform(input, this->Moves("4 2 2 8 2 2\n"), { "--sphere", "7,2,2,1.5", "--stats" });
  ExpectSuccess(r);
  EXPECT_TRUE(std::regex_match(r.Out, StatsLine)) << r.Out;
  EXPECT_EQ(r.Out.rfind("moves=1 ", 0), 0u) << r.Out;
  auto out = this->ReadOutput();
  for (vtkIdType id = 0; id < out->GetNumberOfPoints(); ++id)
  {
    double x[3];
    out->GetPoint(id, x);
    const double d =
      std::sqrt(std::pow(x[0] - c[0], 2) + std::pow(x[1] - c[1], 2) + std::pow(x[2] - c[2], 2));
    EXPECT_GE(d, radius * (1 - 1e-12)) << "point " << id;
  }
  // It went as far as the ball allows: to x = 5.5, within the 0.1% step search.
  double x[3];
  out->GetPoint(Id(out, 4, 2, 2), x);
  EXPECT_LE(x[0], 5.5);
  EXPECT_GT(x[0], 5.49);
}

TEST_F(CLI, RepeatedSphereFlagsAllApply)
{
  // One sphere on each side; each move heads for one of them.
  const std::string input = this->WriteGrid(MakeGrid(5, 5, 5), "cube.vts");
  ExpectSuccess(this->Deform(input, this->Moves("4 2 2 8 2 2\n0 2 2 -4 2 2\n"),
    { "--sphere=7,2,2,1.5", "--sphere", "-3,2,2,1" }));
  auto out = this->ReadOutput();
  double x[3];
  out->GetPoint(Id(out, 4, 2, 2), x);
  EXPECT_LE(x[0], 5.5);
  out->GetPoint(Id(out, 0, 2, 2), x);
  EXPECT_GE(x[0], -2.0);
  EXPECT_LT(x[0], -1.9);
}

TEST_F(CLI, SphereTakesOneValuePerFlag)
{
  // A second value is not another sphere (that needs a second --sphere), nor does the flag
  // swallow the INPUT that follows it.
  const std::string moves = this->Moves(GoodMove);
  ExpectError(
    this->Deform(this->Box(), moves, { "--sphere", "20,20,20,1", "30,30,30,1" }), 2, "30,30,30,1");
  this->ExpectNoOutput();
  ExpectSuccess(this->Run({ "deform", "--sphere", "20,20,20,1", this->Box(), "-o",
    this->Path("out.vts"), "--moves", moves }));
}

TEST_F(CLI, PlaneObstacleKeepsTheNormalSide)
{
  // A plane under the grid, tilted, with a normal of length != 1; pushing down stops on it.
  const std::string input = this->WriteGrid(MakeGrid(5, 5, 3), "slab.vts");
  ExpectSuccess(this->Deform(
    input, this->Moves("2 2 0 2 2 -3\n4 4 0 4 4 -3\n"), { "--plane", "0,0,-1,0.6,0,2" }));
  auto out = this->ReadOutput();
  const double o[3] = { 0, 0, -1 };
  const double len = std::sqrt(0.36 + 4.0);
  const double n[3] = { 0.6 / len, 0, 2 / len };
  double lowest = HUGE_VAL;
  for (vtkIdType id = 0; id < out->GetNumberOfPoints(); ++id)
  {
    double x[3];
    out->GetPoint(id, x);
    const double side = (x[0] - o[0]) * n[0] + (x[1] - o[1]) * n[1] + (x[2] - o[2]) * n[2];
    EXPECT_GE(side, -1e-12) << "point " << id;
    lowest = std::min(lowest, side);
  }
  EXPECT_LT(lowest, 0.01); // the object reached the plane
}

TEST_F(CLI, WallsKeepEveryPointInside)
{
  const double w[6] = { -0.5, 4.5, -0.5, 3.5, -0.5, 2.5 };
  ExpectSuccess(this->Deform(this->Box(), this->Moves("2 1 1 2 1 5\n0 0 0 -3 0 0\n"),
    { "--walls", "-0.5,4.5,-0.5,3.5,-0.5,2.5" }));
  auto out = this->ReadOutput();
  double bounds[6];
  out->GetBounds(bounds);
  for (int a = 0; a < 3; ++a)
  {
    EXPECT_GE(bounds[2 * a], w[2 * a]);
    EXPECT_LE(bounds[2 * a + 1], w[2 * a + 1]);
  }
  // Both moves went up to a wall.
  EXPECT_GT(bounds[5], 2.49);
  EXPECT_LT(bounds[0], -0.49);
}

//------------------------------------------------------------------------------
// Relaxation: behaviour

TEST_F(CLI, RelaxAfterEachMoveChangesTheResult)
{
  auto grid = MakeGrid(6, 6, 6);
  AddBottomPins<vtkUnsignedCharArray>(grid, "Pinned");
  AddLabels(grid, [](int, int, int) { return 1; });
  const std::string input = this->WriteGrid(grid, "cube.vts");
  const std::string table = this->WriteText("elastic.json", Table({ SoftTissue(1, FullyElastic) }));
  const std::string moves = this->Moves("3 3 5 3.2 3.1 5.5\n3 3 5 3.4 3.3 6\n");
  const std::vector<std::string> base{ "--labels", "Label", "--tissues", table, "--pinned",
    "Pinned", "--stats" };
  auto with = [&](std::vector<std::string> extra)
  {
    extra.insert(extra.begin(), base.begin(), base.end());
    return extra;
  };

  const Result plain = this->Deform(input, moves, base);
  ExpectSuccess(plain);
  EXPECT_TRUE(std::regex_match(plain.Out, StatsLine)) << plain.Out; // no relax fields
  fs::rename(this->Path("out.vts"), this->Path("plain.vts"));
  const Result zero = this->Deform(input, moves, with({ "--relax", "0" }));
  EXPECT_TRUE(std::regex_match(zero.Out, StatsLine)) << zero.Out;
  const Result one = this->Deform(input, moves, with({ "--relax", "1" }));
  ExpectSuccess(one);
  EXPECT_TRUE(std::regex_match(one.Out, RelaxStatsLine)) << one.Out;
  const Result many = this->Deform(input, moves, with({ "--relax", "30" }));
  ExpectSuccess(many);
  EXPECT_TRUE(std::regex_match(many.Out, RelaxStatsLine)) << many.Out;

  auto relaxed = this->ReadOutput();
  EXPECT_GT(MaxDifference(relaxed, this->ReadOutput("plain.vts")), 1e-3);
  // The grabbed element was held at its target; the pins held; the energy went down.
  const double target[3] = { 3.4, 3.3, 6 };
  ExpectPoint(relaxed, Id(relaxed, 3, 3, 5), target, 1e-9);
  for (vtkIdType id = 0; id < 36; ++id)
  {
    double x0[3];
    grid->GetPoint(id, x0);
    ExpectPoint(relaxed, id, x0, 0.0);
  }
  EXPECT_GT(StatsEnergy(many.Out), 0.0);
  EXPECT_LT(StatsEnergy(many.Out), StatsEnergy(one.Out));
}

TEST_F(CLI, ReleaseRelaxReturnsElasticTissueToARestShape)
{
  // Free (unpinned) elastic cube: once released it relaxes to its rest shape, translated.
  auto grid = MakeGrid(6, 6, 6);
  AddLabels(grid, [](int, int, int) { return 1; });
  const std::string input = this->WriteGrid(grid, "cube.vts");
  const std::string table =
    this->WriteText("elastic.json", Table({ SoftTissue(1, FullyElastic, 1.0) }));
  const std::string moves = this->Moves("5 5 5 5.5 5.3 5.6\n0 0 5 -0.3 -0.2 5.4\n");

  ExpectSuccess(this->Deform(input, moves, { "--labels", "Label", "--tissues", table }));
  auto dragged = this->ReadOutput();
  EXPECT_GT(MaxDeviationFromTranslation(dragged, grid), 0.2);

  // One sweep is not enough to get there: the sweep count matters.
  ExpectSuccess(this->Deform(
    input, moves, { "--labels", "Label", "--tissues", table, "--release-relax", "1" }));
  EXPECT_GT(MaxDeviationFromTranslation(this->ReadOutput(), grid), 0.05);

  const Result r = this->Deform(input, moves,
    { "--labels", "Label", "--tissues", table, "--release-relax", "3000", "--stats" });
  ExpectSuccess(r);
  EXPECT_TRUE(std::regex_match(r.Out, RelaxStatsLine)) << r.Out;
  auto out = this->ReadOutput();
  EXPECT_LT(MaxDeviationFromTranslation(out, grid), 1e-2); // spacing 1
  EXPECT_LT(StatsEnergy(r.Out), 1e-4);
}

TEST_F(CLI, PlasticTissueKeepsItsShapeAfterRelease)
{
  auto grid = MakeGrid(6, 6, 6);
  AddBottomPins<vtkUnsignedCharArray>(grid, "Pinned");
  AddLabels(grid, [](int, int, int) { return 1; });
  const std::string input = this->WriteGrid(grid, "cube.vts");
  const std::string table = this->WriteText("plastic.json", Table({ SoftTissue(1, FullyPlastic) }));
  const std::string moves = this->Moves("3 3 5 3.4 3.3 6\n");
  const std::vector<std::string> args{ "--labels", "Label", "--tissues", table, "--pinned",
    "Pinned" };

  ExpectSuccess(this->Deform(input, moves, args));
  fs::rename(this->Path("out.vts"), this->Path("plain.vts"));
  std::vector<std::string> relax = args;
  relax.insert(relax.end(), { "--relax", "5", "--release-relax", "500", "--stats" });
  const Result r = this->Deform(input, moves, relax);
  ExpectSuccess(r);
  EXPECT_TRUE(std::regex_match(r.Out, RelaxStatsLine)) << r.Out;
  EXPECT_NE(r.Out.find(" energy=0 pinned="), std::string::npos) << r.Out;
  auto out = this->ReadOutput();
  EXPECT_EQ(MaxDifference(out, this->ReadOutput("plain.vts")), 0.0);
  EXPECT_GT(MaxDeviationFromTranslation(out, grid), 0.1); // still deformed
}

//------------------------------------------------------------------------------
// Labels and tissue tables: bad input

TEST_F(CLI, TissuesWithoutLabels)
{
  const std::string table = this->WriteText("t.json", Table({ "\"label\": 1" }));
  this->ExpectUsageError(this->Deform(this->Box(), this->Moves(GoodMove), { "--tissues", table }),
    "--tissues needs --labels");
}

TEST_F(CLI, TissuesWithLimitFlags)
{
  auto grid = MakeGrid(5, 4, 3);
  AddLabels(grid, [](int, int, int) { return 1; });
  const std::string input = this->WriteGrid(grid, "labelled.vts");
  const std::string table = this->WriteText("t.json", Table({ "\"label\": 1" }));
  // Even a flag that repeats the default: the table, not the flag, sets the limits.
  for (const auto& flag : std::vector<std::pair<std::string, std::string>>{
         { "--compression", "0.8" }, { "--stretch", "1.2" }, { "--shear", "0.1" } })
  {
    this->ExpectUsageError(this->Deform(input, this->Moves(GoodMove),
                             { "--labels", "Label", "--tissues", table, flag.first, flag.second }),
      "the tissue table sets the limits; drop --compression/--stretch/--shear");
  }
}

TEST_F(CLI, TissuesFileMissing)
{
  auto grid = MakeGrid(5, 4, 3);
  AddLabels(grid, [](int, int, int) { return 1; });
  const std::string input = this->WriteGrid(grid, "labelled.vts");
  const Result r = this->Deform(
    input, this->Moves(GoodMove), { "--labels", "Label", "--tissues", this->Path("no.json") });
  this->ExpectBadInput(r, "does not exist");
  EXPECT_NE(r.Err.find("tissue table"), std::string::npos) << r.Err;
}

TEST_F(CLI, TissuesInvalidJson)
{
  auto grid = MakeGrid(5, 4, 3);
  AddLabels(grid, [](int, int, int) { return 1; });
  const std::string input = this->WriteGrid(grid, "labelled.vts");
  for (const char* text : { "{\"tissues\": [{\"label\": 1,]}", "", "not json" })
  {
    const std::string table = this->WriteText("bad.json", text);
    this->ExpectBadInput(
      this->Deform(input, this->Moves(GoodMove), { "--labels", "Label", "--tissues", table }),
      "tissue table \"" + table + "\": invalid JSON");
  }
}

TEST_F(CLI, TissuesNotATable)
{
  auto grid = MakeGrid(5, 4, 3);
  AddLabels(grid, [](int, int, int) { return 1; });
  const std::string input = this->WriteGrid(grid, "labelled.vts");
  const std::string table = this->WriteText("bad.json", "{\"tissue\": []}");
  this->ExpectBadInput(
    this->Deform(input, this->Moves(GoodMove), { "--labels", "Label", "--tissues", table }),
    "\"tissues\" array");
}

TEST_F(CLI, LabelMissingFromTable)
{
  auto grid = MakeGrid(5, 4, 3);
  AddLabels(grid, [](int i, int, int) { return i == 3 ? 7 : 1; });
  const std::string input = this->WriteGrid(grid, "labelled.vts");
  const std::string table = this->WriteText("t.json", Table({ "\"label\": 1" }));
  this->ExpectBadInput(
    this->Deform(input, this->Moves(GoodMove), { "--labels", "Label", "--tissues", table }),
    "label 7");
}

TEST_F(CLI, TissueValueOutOfRange)
{
  auto grid = MakeGrid(5, 4, 3);
  AddLabels(grid, [](int, int, int) { return 3; });
  const std::string input = this->WriteGrid(grid, "labelled.vts");
  const std::string table =
    this->WriteText("t.json", Table({ "\"label\": 3, \"name\": \"bone\", \"stretch\": 0.9" }));
  const Result r =
    this->Deform(input, this->Moves(GoodMove), { "--labels", "Label", "--tissues", table });
  this->ExpectBadInput(r, "tissue 3 (\"bone\"): stretch");
  EXPECT_NE(r.Err.find("must be >= 1"), std::string::npos) << r.Err;
}

TEST_F(CLI, LabelsArrayMissing)
{
  this->ExpectBadInput(this->Deform(this->Box(), this->Moves(GoodMove), { "--labels", "Label" }),
    "--labels \"Label\": input");
}

TEST_F(CLI, LabelsArrayIsFloat)
{
  auto grid = MakeGrid(5, 4, 3);
  vtkNew<vtkFloatArray> labels;
  labels->SetName("Label");
  labels->SetNumberOfTuples(grid->GetNumberOfPoints());
  labels->Fill(1.0);
  grid->GetPointData()->AddArray(labels);
  const std::string input = this->WriteGrid(grid, "float.vts");
  const Result r = this->Deform(input, this->Moves(GoodMove), { "--labels", "Label" });
  this->ExpectBadInput(r, "--labels \"Label\"");
  EXPECT_NE(r.Err.find("must be an integer array"), std::string::npos) << r.Err;
}

//------------------------------------------------------------------------------
// Obstacles and walls: bad input

TEST_F(CLI, SphereAroundGridCentreCollides)
{
  const Result r = this->Deform(this->Box(), this->Moves(GoodMove), { "--sphere", "2,1.5,1,0.8" });
  this->ExpectBadInput(r, "--sphere \"2,1.5,1,0.8\"");
  EXPECT_NE(r.Err.find("collides"), std::string::npos) << r.Err;
}

TEST_F(CLI, SecondSphereThatCollidesIsNamed)
{
  const Result r = this->Deform(
    this->Box(), this->Moves(GoodMove), { "--sphere", "20,20,20,1", "--sphere", "0,0,0,0.5" });
  this->ExpectBadInput(r, "--sphere \"0,0,0,0.5\"");
  EXPECT_NE(r.Err.find("collides"), std::string::npos) << r.Err;
}

TEST_F(CLI, PlaneNormalPointingAwayCollides)
{
  // The plane z = -1 with its normal down: the whole grid is on the wrong side.
  const Result r = this->Deform(this->Box(), this->Moves(GoodMove), { "--plane", "0,0,-1,0,0,-1" });
  this->ExpectBadInput(r, "--plane \"0,0,-1,0,0,-1\"");
  EXPECT_NE(r.Err.find("collides"), std::string::npos) << r.Err;
}

TEST_F(CLI, WallsSmallerThanGridCollide)
{
  const Result r = this->Deform(this->Box(), this->Moves(GoodMove), { "--walls", "0,3,0,3,0,2" });
  this->ExpectBadInput(r, "--walls \"0,3,0,3,0,2\"");
  EXPECT_NE(r.Err.find("collides"), std::string::npos) << r.Err;
}

TEST_F(CLI, WallsMalformed)
{
  const std::vector<std::pair<std::string, std::string>> cases{
    { "0,1,0,1,0", "expected 6 comma-separated numbers" },
    { "0,1,0,1,0,1,2", "expected 6 comma-separated numbers" },
    { "0,1,nan,1,0,1", "ymin \"nan\" is not finite" },
    { "0,1,0,inf,0,1", "ymax \"inf\" is not finite" },
    { "0,1,0,1,,1", "empty value for zmin" },
    { "0,1,0,1,0,x", "zmax \"x\" is not a number" },
    { "5,4,0,1,0,1", "xmin 5 is greater than xmax 4" },
  };
  for (const auto& c : cases)
  {
    this->ExpectUsageError(this->Deform(this->Box(), this->Moves(GoodMove), { "--walls", c.first }),
      "--walls \"" + c.first + "\": " + c.second);
  }
}

TEST_F(CLI, SphereMalformed)
{
  const std::vector<std::pair<std::string, std::string>> cases{
    { "1,2,3", "expected 4 comma-separated numbers (cx,cy,cz,r), got 3" },
    { "1,2,3,4,5", "expected 4" },
    { "nan,2,3,1", "cx \"nan\" is not finite" },
    { "1,2,3,inf", "r \"inf\" is not finite" },
    { "1,,3,1", "empty value for cy" },
    { "1,2,3,0", "the radius r 0 must be > 0" },
    { "1,2,3,-1", "the radius r -1 must be > 0" },
    { "1,2,3,1x", "r \"1x\" is not a number" },
  };
  for (const auto& c : cases)
  {
    this->ExpectUsageError(
      this->Deform(this->Box(), this->Moves(GoodMove), { "--sphere", c.first }),
      "--sphere \"" + c.first + "\": " + c.second);
  }
}

TEST_F(CLI, PlaneMalformed)
{
  const std::vector<std::pair<std::string, std::string>> cases{
    { "0,0,0,0,1", "expected 6 comma-separated numbers (ox,oy,oz,nx,ny,nz), got 5" },
    { "0,0,0,0,0,-inf", "nz \"-inf\" is not finite" },
    { "0,0,NaN,0,0,1", "oz \"NaN\" is not finite" },
    { "0,0,0,,0,1", "empty value for nx" },
    { "0,0,0,0,0,0", "the normal (nx,ny,nz) must not be zero" },
    { "0,0,0,0,0,one", "nz \"one\" is not a number" },
  };
  for (const auto& c : cases)
  {
    this->ExpectUsageError(this->Deform(this->Box(), this->Moves(GoodMove), { "--plane", c.first }),
      "--plane \"" + c.first + "\": " + c.second);
  }
}

TEST_F(CLI, RelaxSweepsMalformed)
{
  for (const char* flag : { "--relax", "--release-relax" })
  {
    for (const char* bad : { "abc", "-1", "1.5", "1e3", "99999999999", "nan" })
    {
      this->ExpectUsageError(this->Deform(this->Box(), this->Moves(GoodMove), { flag, bad }),
        std::string(flag) + " \"" + bad + "\": expected a number of sweeps, an integer >= 0");
    }
  }
}

// A .vti goes through vtkChainMailImageToGrid, as scans do: grid axes along world +x, +y, +z
// whatever the image's direction, its arrays carried over voxel by voxel.
TEST_F(CLI, VtiInputAxesFollowTheWorldAxes)
{
  vtkNew<vtkImageData> image;
  image->SetDimensions(4, 3, 2);
  image->SetOrigin(10, 20, 30);
  image->SetSpacing(0.5, 2, 1.5);
  image->SetDirectionMatrix(-1, 0, 0, 0, 1, 0, 0, 0, 1); // image i runs along -x
  vtkNew<vtkFloatArray> density;
  density->SetName("Density");
  for (vtkIdType id = 0; id < 24; ++id)
  {
    density->InsertNextValue(static_cast<float>(id));
  }
  image->GetPointData()->AddArray(density);
  const std::string input = this->Path("flipped.vti");
  vtkNew<vtkXMLImageDataWriter> writer;
  writer->SetInputData(image);
  writer->SetFileName(input.c_str());
  ASSERT_EQ(writer->Write(), 1);

  // Grid element (0, 0, 0) is the voxel at the smallest x: image voxel (3, 0, 0), x = 8.5.
  ExpectSuccess(this->Deform(input, this->Moves("0 0 0 8.5 20 30\n"), {}));
  auto out = this->ReadOutput();
  vtkDataArray* outDensity = out->GetPointData()->GetArray("Density");
  ASSERT_NE(outDensity, nullptr);
  for (int k = 0; k < 2; ++k)
  {
    for (int j = 0; j < 3; ++j)
    {
      for (int i = 0; i < 4; ++i)
      {
        const vtkIdType id = Id(out, i, j, k);
        const double x[3] = { 8.5 + 0.5 * i, 20 + 2.0 * j, 30 + 1.5 * k };
        ExpectPoint(out, id, x, 1e-6);
        EXPECT_EQ(outDensity->GetTuple1(id), (3 - i) + 4 * (j + 3 * k));
      }
    }
  }
}

// Every option that takes a value refuses "" (and a swallowed option) as a usage error, naming
// the option, before any file is read: the input does not exist here.
TEST_F(CLI, EmptyOptionValueIsAUsageErrorForEveryOption)
{
  const std::string none = this->Path("none.vts");
  const std::string moves = this->Moves(GoodMove);
  const std::vector<std::string> deformOptions = { "--compression", "--stretch", "--shear",
    "--pinned", "--labels", "--tissues", "--pin-labels", "--relax", "--release-relax", "--walls",
    "--sphere", "--plane", "--series", "--stride", "--crop", "--deformed-image" };
  for (const std::string& option : deformOptions)
  {
    this->ExpectUsageError(this->Deform(none, moves, { option, "" }), option + ": empty value");
  }
  this->ExpectUsageError(this->Run({ "deform", none, "-o", this->Path("out.vts"), "--moves", "" }),
    "--moves: empty value");
  this->ExpectUsageError(
    this->Run({ "deform", none, "-o", "", "--moves", moves }), "--output: empty value");
  this->ExpectUsageError(this->Run({ "deform", "", "-o", this->Path("out.vts"), "--moves", moves }),
    "INPUT: empty value");
  const std::string scan = this->Path("none.nrrd");
  const std::string labels = this->Path("labels.nrrd");
  for (const char* option :
    { "--threshold", "--otsu", "--seed", "--seed-confidence", "--smooth", "--series" })
  {
    ExpectError(this->Run({ "segment", scan, "-o", labels, option, "" }), 2,
      std::string(option) + ": empty value");
    EXPECT_FALSE(fs::exists(labels));
  }
  ExpectError(this->Run({ "segment", scan, "-o", "", "--otsu", "2" }), 2, "--output: empty value");
  for (const char* option : { "--labels", "--series" })
  {
    ExpectError(this->Run({ "info", scan, option, "" }), 2, std::string(option) + ": empty value");
  }
}

TEST_F(CLI, OptionValueThatIsAnOptionIsAUsageError)
{
  const std::string box = this->Box();
  const std::string moves = this->Moves(GoodMove);
  this->ExpectUsageError(
    this->Run({ "deform", box, "-o", this->Path("out.vts"), "--moves", "--stats", moves }),
    "--moves: missing value (got option --stats)");
  ExpectError(this->Run({ "deform", box, "--output=", "--moves", moves }), 2, "--output: ");
  this->ExpectUsageError(this->Deform(box, moves, { "--labels", "--stats" }),
    "--labels: missing value (got option --stats)");
  // A file whose name starts with "--" is given by a path that does not.
  const std::string odd = this->WriteText("--moves.txt", GoodMove);
  ExpectSuccess(this->Run({ "deform", box, "-o", this->Path("out.vts"), "--moves", odd }));
}

TEST_F(CLI, VersionFlagPrintsTheVersion)
{
  const Result r = this->Run({ "--version" });
  EXPECT_EQ(r.Code, 0) << r.Err;
  EXPECT_EQ(r.Out, "chainmail " CHAINMAIL_TEST_VERSION "\n");
}

TEST_F(CLI, UnknownTopLevelOptionIsNamed)
{
  const Result r = this->Run({ "--bogus", "deform" });
  ExpectError(r, 2, "unknown option \"--bogus\"");
  EXPECT_EQ(r.Err.find("required"), std::string::npos) << r.Err;
}

TEST_F(CLI, PinLabelsWithoutLabelsIsAUsageErrorBeforeAnyFileIsRead)
{
  this->ExpectUsageError(
    this->Deform(this->Path("none.vts"), this->Moves(GoodMove), { "--pin-labels", "1" }),
    "--pin-labels needs --labels");
  this->ExpectUsageError(
    this->Deform(this->Path("none.nrrd"), this->Moves(GoodMove), { "--crop", "labels" }),
    "--crop labels needs --labels");
}
