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

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace
{
struct Result
{
  int Code = -1; // exit status, or -1 when the tool did not exit normally (crash)
  std::string Out;
  std::string Err;
};

std::string Slurp(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A structured grid of dims points at origin + spacing * (i, j, k), with a passed-through
// "Temperature" point array (value = point id).
vtkSmartPointer<vtkStructuredGrid> MakeGrid(int ni,
  int nj,
  int nk,
  double spacing = 1.0,
  bool floatPoints = false)
{
  vtkNew<vtkPoints> points;
  if (floatPoints)
  {
    points->SetDataTypeToFloat();
  }
  else
  {
    points->SetDataTypeToDouble();
  }
  vtkNew<vtkDoubleArray> temperature;
  temperature->SetName("Temperature");
  for (int k = 0; k < nk; ++k)
  {
    for (int j = 0; j < nj; ++j)
    {
      for (int i = 0; i < ni; ++i)
      {
        temperature->InsertNextValue(
          points->InsertNextPoint(i * spacing, j * spacing, k * spacing));
      }
    }
  }
  auto grid = vtkSmartPointer<vtkStructuredGrid>::New();
  grid->SetDimensions(ni, nj, nk);
  grid->SetPoints(points);
  grid->GetPointData()->AddArray(temperature);
  return grid;
}

// Pin the bottom face k = 0 with an array of type ArrayT.
template<typename ArrayT>
void AddBottomPins(vtkStructuredGrid* grid, const char* name)
{
  int d[3];
  grid->GetDimensions(d);
  vtkNew<ArrayT> pins;
  pins->SetName(name);
  for (vtkIdType id = 0; id < grid->GetNumberOfPoints(); ++id)
  {
    pins->InsertNextValue(id < static_cast<vtkIdType>(d[0]) * d[1] ? 1 : 0);
  }
  grid->GetPointData()->AddArray(pins);
}

vtkIdType Id(vtkStructuredGrid* grid, int i, int j, int k)
{
  int d[3];
  grid->GetDimensions(d);
  return i + d[0] * (j + static_cast<vtkIdType>(d[1]) * k);
}

class CLI : public ::testing::Test
{
protected:
  void SetUp() override
  {
    char pattern[] = "/tmp/chainmail-cli-XXXXXX";
    ASSERT_NE(::mkdtemp(pattern), nullptr);
    this->Dir = pattern;
  }

  void TearDown() override
  {
    std::error_code ec;
    fs::remove_all(this->Dir, ec);
  }

  std::string Path(const std::string& name) const { return this->Dir + "/" + name; }

  std::string WriteText(const std::string& name, const std::string& text) const
  {
    const std::string path = this->Path(name);
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }

  std::string WriteGrid(vtkStructuredGrid* grid, const std::string& name, bool ascii = false) const
  {
    const std::string path = this->Path(name);
    vtkNew<vtkXMLStructuredGridWriter> writer;
    writer->SetInputData(grid);
    writer->SetFileName(path.c_str());
    if (ascii)
    {
      writer->SetDataModeToAscii();
    }
    EXPECT_EQ(writer->Write(), 1) << path;
    return path;
  }

  // The default input: a 5x4x3 unit grid, and a moves file.
  std::string Box() const { return this->WriteGrid(MakeGrid(5, 4, 3), "box.vts"); }
  std::string Moves(const std::string& text) const { return this->WriteText("moves.txt", text); }

  // Run the tool with `args`, stdout and stderr captured into files.
  Result Run(const std::vector<std::string>& args) const
  {
    const std::string outPath = this->Path("stdout.txt");
    const std::string errPath = this->Path("stderr.txt");
    std::vector<std::string> argv{ CHAINMAIL_EXE };
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> cargv;
    for (std::string& a : argv)
    {
      cargv.push_back(a.data());
    }
    cargv.push_back(nullptr);

    const pid_t pid = ::fork();
    if (pid == 0)
    {
      const int out = ::open(outPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int err = ::open(errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (out < 0 || err < 0 || ::dup2(out, 1) < 0 || ::dup2(err, 2) < 0)
      {
        ::_exit(127);
      }
      ::execv(cargv[0], cargv.data());
      ::_exit(127);
    }
    Result r;
    int status = 0;
    if (pid > 0 && ::waitpid(pid, &status, 0) == pid && WIFEXITED(status))
    {
      r.Code = WEXITSTATUS(status);
    }
    r.Out = Slurp(outPath);
    r.Err = Slurp(errPath);
    fs::remove(outPath);
    fs::remove(errPath);
    return r;
  }

  // Run "chainmail deform INPUT -o <dir>/out.vts --moves MOVES extra...".
  Result Deform(const std::string& input,
    const std::string& moves,
    const std::vector<std::string>& extra = {}) const
  {
    std::vector<std::string> args{ "deform", input, "-o", this->Path("out.vts"), "--moves", moves };
    args.insert(args.end(), extra.begin(), extra.end());
    return this->Run(args);
  }

  vtkSmartPointer<vtkStructuredGrid> ReadOutput(const std::string& name = "out.vts") const
  {
    vtkNew<vtkXMLStructuredGridReader> reader;
    reader->SetFileName(this->Path(name).c_str());
    reader->Update();
    return reader->GetOutput();
  }

  // Nothing named out.vts, nor any temporary file, is in the directory.
  void ExpectNoOutput() const
  {
    for (const auto& entry : fs::directory_iterator(this->Dir))
    {
      const std::string name = entry.path().filename().string();
      EXPECT_NE(name.rfind("out.vts", 0), 0u) << "left behind: " << name;
    }
  }

  // Exit `code`, empty stdout, and exactly one "chainmail: " line on stderr holding `phrase`.
  static void ExpectError(const Result& r, int code, const std::string& phrase)
  {
    EXPECT_EQ(r.Code, code) << r.Err;
    EXPECT_EQ(r.Out, "");
    ASSERT_FALSE(r.Err.empty());
    EXPECT_EQ(r.Err.find('\n'), r.Err.size() - 1) << "not one line: " << r.Err;
    EXPECT_EQ(r.Err.rfind("chainmail: ", 0), 0u) << r.Err;
    EXPECT_NE(r.Err.find(phrase), std::string::npos) << "no \"" << phrase << "\" in: " << r.Err;
  }

  // A deform run that must fail with exit 1 and leave no output.
  void ExpectBadInput(const Result& r, const std::string& phrase) const
  {
    ExpectError(r, 1, phrase);
    this->ExpectNoOutput();
  }

  static void ExpectSuccess(const Result& r)
  {
    EXPECT_EQ(r.Code, 0) << r.Err;
    EXPECT_EQ(r.Err, "");
  }

  std::string Dir;
};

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
  "moves=\\d+ moved=\\d+ total_ms=[0-9.]+ mean_ms=[0-9.]+ max_ms=[0-9.]+\\n");
// With relaxation: relax_ms (%.3f) and energy (%.6g) follow.
const std::regex RelaxStatsLine("moves=\\d+ moved=\\d+ total_ms=[0-9.]+ mean_ms=[0-9.]+ "
                                "max_ms=[0-9.]+ relax_ms=\\d+\\.\\d{3} energy=[0-9.e+-]+\\n");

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
  for (const char* option : { "--output", "--moves", "--compression", "--stretch", "--shear",
         "--pinned", "--stats", "--labels", "--tissues", "--relax", "--release-relax", "--walls",
         "--sphere", "--plane", "relax_ms=R energy=E", "1e-6 of the smallest rest length",
         "Repeat the flag" })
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
    this->Run({ "deform", "-o", this->Path("out.vts"), "--moves", this->Moves(GoodMove) }),
    2,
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
  const Result r = this->Deform(this->Box(),
    this->Moves("2 1 1 2.5 0.75 2.5\n"),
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
               "max_ms=\\d+\\.\\d{3}\\n")))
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
  ExpectSuccess(this->Deform(input,
    this->Moves("0 0 0 11 21 31\n"),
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
  ExpectSuccess(this->Deform(this->Box(),
    this->Moves(GoodMove),
    { "--compression", "0.9,0.8,0.7", "--stretch", "1.1,1.2,1.3", "--shear", "0.1,0.2,0.3" }));
  EXPECT_TRUE(fs::exists(this->Path("out.vts")));
  // Three values reach the filter: "1,1,1 / 1,1,1 / 0,0,0" is rigid.
  ExpectSuccess(this->Deform(this->Box(),
    this->Moves("0 0 0 0.5 0 0\n"),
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
  ExpectSuccess(this->Deform(input,
    this->Moves("2 0 0 3 0 0\n"),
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
  const Result r = this->Run({ "deform",
    data + "block.vts",
    "-o",
    this->Path("out.vts"),
    "--moves",
    data + "block_moves.txt",
    "--pinned",
    "Pinned",
    "--stats" });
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
  fs::create_directory(this->Path("grid.vts"));
  this->ExpectBadInput(
    this->Deform(this->Path("grid.vts"), this->Moves(GoodMove)), "is a directory");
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
  this->ExpectBadInput(this->Deform(this->Box(), this->Moves(GoodMove), { "--compression", "1.5" }),
    "--compression \"1.5\"");
  this->ExpectBadInput(this->Deform(this->Box(), this->Moves(GoodMove), { "--compression", "0" }),
    "--compression \"0\"");
}

TEST_F(CLI, NegativeCompression)
{
  this->ExpectBadInput(this->Deform(this->Box(), this->Moves(GoodMove), { "--compression=-0.5" }),
    "--compression \"-0.5\"");
}

TEST_F(CLI, StretchBelowOne)
{
  this->ExpectBadInput(
    this->Deform(this->Box(), this->Moves(GoodMove), { "--stretch", "0.9" }), "--stretch \"0.9\"");
}

TEST_F(CLI, NegativeShear)
{
  this->ExpectBadInput(
    this->Deform(this->Box(), this->Moves(GoodMove), { "--shear", "-0.1" }), "--shear \"-0.1\"");
}

TEST_F(CLI, PerAxisLimitOutOfRange)
{
  this->ExpectBadInput(
    this->Deform(this->Box(), this->Moves(GoodMove), { "--stretch", "1.1,0.5,1.2" }), "axis j");
}

TEST_F(CLI, LimitNotANumber)
{
  for (const char* bad : { "abc", "0.5x", "1..2", "0x", "+" })
  {
    this->ExpectBadInput(
      this->Deform(this->Box(), this->Moves(GoodMove), { "--compression", bad }), "not a number");
  }
}

TEST_F(CLI, LimitNotFinite)
{
  for (const char* bad : { "nan", "inf", "-inf", "1e999" })
  {
    this->ExpectBadInput(
      this->Deform(this->Box(), this->Moves(GoodMove), { std::string("--stretch=") + bad }),
      "not finite");
  }
}

TEST_F(CLI, LimitWrongCount)
{
  for (const char* bad : { "0.9,0.8", "0.9,0.8,0.7,0.6", "0.9,0.8,0.7," })
  {
    this->ExpectBadInput(this->Deform(this->Box(), this->Moves(GoodMove), { "--compression", bad }),
      "three comma-separated");
  }
}

TEST_F(CLI, LimitEmptyPiece)
{
  for (const char* bad : { "", "0.9,,0.7", ",0.8,0.7", " " })
  {
    this->ExpectBadInput(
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

//------------------------------------------------------------------------------
// Bad pinned array, bad output

TEST_F(CLI, PinnedArrayMissing)
{
  this->ExpectBadInput(this->Deform(this->Box(), this->Moves(GoodMove), { "--pinned", "Pinned" }),
    "--pinned \"Pinned\"");
}

TEST_F(CLI, PinnedEmptyName)
{
  this->ExpectBadInput(
    this->Deform(this->Box(), this->Moves(GoodMove), { "--pinned", "" }), "--pinned \"\"");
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
  const Result r = this->Run({ "deform",
    this->Box(),
    "-o",
    this->Path("no/such/out.vts"),
    "--moves",
    this->Moves(GoodMove) });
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
