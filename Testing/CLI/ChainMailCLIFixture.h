// The fixture of the chainmail tool's end-to-end tests: a temporary directory, the tool run
// with its stdout and stderr captured, and the checks every test makes of a failure.
#ifndef ChainMailCLIFixture_h
#define ChainMailCLIFixture_h

#include "vtkDoubleArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkSmartPointer.h"
#include "vtkStructuredGrid.h"
#include "vtkXMLStructuredGridReader.h"
#include "vtkXMLStructuredGridWriter.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace chainmail_cli
{
namespace fs = std::filesystem;

struct Result
{
  int Code = -1; // exit status, or -1 when the tool did not exit normally (crash)
  std::string Out;
  std::string Err;
};

inline std::string Slurp(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A structured grid of dims points at origin + spacing * (i, j, k), with a passed-through
// "Temperature" point array (value = point id).
inline vtkSmartPointer<vtkStructuredGrid> MakeGrid(
  int ni, int nj, int nk, double spacing = 1.0, bool floatPoints = false)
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
template <typename ArrayT>
inline void AddBottomPins(vtkStructuredGrid* grid, const char* name)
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

inline vtkIdType Id(vtkStructuredGrid* grid, int i, int j, int k)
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
  Result Deform(const std::string& input, const std::string& moves,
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

  // A run refused as a usage error (a bad option value, contradictory options): exit 2, one
  // line holding `phrase`, no output.
  void ExpectUsageError(const Result& r, const std::string& phrase) const
  {
    ExpectError(r, 2, phrase);
    this->ExpectNoOutput();
  }

  static void ExpectSuccess(const Result& r)
  {
    EXPECT_EQ(r.Code, 0) << r.Err;
    EXPECT_EQ(r.Err, "");
  }

  std::string Dir;
};
}

#endif
