// Hostile-input tests of the chainmail tool (issue 12): outputs never replace inputs or
// non-regular files, every write is atomic (a failing writer, a signal), messages stay one
// escaped line, and corrupt or oversized data is refused with a message naming the problem.
#include "ChainMailCLIFixture.h"
#include "ChainMailScanPhantom.h"

#include "vtkChainMailOutputFile.h"
#include "vtkChainMailTissueTable.h"
#include "vtkImageData.h"
#include "vtkIntArray.h"
#include "vtkPointData.h"
#include "vtkShortArray.h"

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstring>
#include <limits>
#include <thread>

#include <sys/stat.h>
#include <sys/types.h>
#include <zlib.h>

using namespace chainmail_cli;
using namespace chainmail_test;

namespace
{
const char* const Move = "2 1 1 2.5 1 1\n";

// Names in `dir` that look like a staging folder or temporary file.
std::vector<std::string> Leftovers(const std::string& dir)
{
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir))
  {
    const std::string name = entry.path().filename().string();
    if (name.rfind(".cm", 0) == 0 || name.find(".tmp") != std::string::npos)
    {
      names.push_back(name);
    }
  }
  return names;
}

class Harden : public CLI
{
};
}

//------------------------------------------------------------------------------
// 1. Never overwrite an input.

TEST_F(Harden, OutputNamingTheInputIsRefused)
{
  const std::string box = this->Box();
  const std::string before = Slurp(box);
  const Result r = this->Run({ "deform", box, "-o", box, "--moves", this->Moves(Move) });
  ExpectError(r, 1, "is the input");
  EXPECT_EQ(Slurp(box), before);
  EXPECT_TRUE(Leftovers(this->Dir).empty());
}

TEST_F(Harden, OutputThroughASymlinkOrHardLinkToTheInputIsRefused)
{
  const std::string box = this->Box();
  const std::string before = Slurp(box);
  fs::create_symlink(box, this->Path("soft.vts"));
  fs::create_hard_link(box, this->Path("hard.vts"));
  for (const char* name : { "soft.vts", "hard.vts" })
  {
    SCOPED_TRACE(name);
    const Result r =
      this->Run({ "deform", box, "-o", this->Path(name), "--moves", this->Moves(Move) });
    ExpectError(r, 1, "through a link");
    EXPECT_EQ(Slurp(box), before);
  }
  EXPECT_TRUE(fs::is_symlink(this->Path("soft.vts")));
}

TEST_F(Harden, OutputNamingTheMovesFileOrTissueTableIsRefused)
{
  const std::string moves = this->WriteText("moves.vts", Move);
  Result r = this->Run({ "deform", this->Box(), "-o", moves, "--moves", moves });
  ExpectError(r, 1, "is the moves file");
  EXPECT_EQ(Slurp(moves), Move);
}

TEST_F(Harden, OutputExtensionMustMatchItsFormat)
{
  for (const char* name : { "out.nii", "out.txt", "out", "out.vti" })
  {
    SCOPED_TRACE(name);
    const Result r =
      this->Run({ "deform", this->Box(), "-o", this->Path(name), "--moves", this->Moves(Move) });
    ExpectError(r, 1, "must end in .vts");
    EXPECT_FALSE(fs::exists(this->Path(name)));
  }
}

TEST_F(Harden, NonRegularOutputsAreNeverReplaced)
{
  ASSERT_EQ(::mkfifo(this->Path("fifo.vts").c_str(), 0600), 0);
  fs::create_symlink("/dev/null", this->Path("null.vts"));
  for (const char* name : { "fifo.vts", "null.vts" })
  {
    SCOPED_TRACE(name);
    const Result r =
      this->Run({ "deform", this->Box(), "-o", this->Path(name), "--moves", this->Moves(Move) });
    ExpectError(r, 1, "not a regular file");
  }
  EXPECT_TRUE(fs::is_fifo(this->Path("fifo.vts")));
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  EXPECT_TRUE(Leftovers(this->Dir).empty());
}

TEST_F(Harden, SegmentAndDeformedImageNeverReplaceTheScan)
{
  const std::string ct = this->Path("ct.nii");
  WriteScan(MakeCTPhantom(), ct);
  const std::string before = Slurp(ct);
  Result r = this->Run({ "segment", ct, "-o", ct, "--ct-preset" });
  ExpectError(r, 1, "is the scan");
  fs::create_hard_link(ct, this->Path("ct2.nii"));
  r = this->Run({ "segment", ct, "-o", this->Path("ct2.nii"), "--ct-preset" });
  ExpectError(r, 1, "is the scan");
  r = this->Run({ "deform", ct, "-o", this->Path("out.vts"), "--moves",
    this->Moves("3 3 3 0 14 14\n"), "--deformed-image", ct });
  ExpectError(r, 1, "is the scan");
  EXPECT_EQ(Slurp(ct), before);
  EXPECT_FALSE(fs::exists(this->Path("out.vts")));
  EXPECT_TRUE(Leftovers(this->Dir).empty());
}

TEST_F(Harden, OutputNamesNearTheFileNameLimitWork)
{
  // 255 bytes: the longest name a folder entry holds; the staging name does not grow it.
  const std::string name = std::string(251, 'n') + ".vts";
  const Result r =
    this->Run({ "deform", this->Box(), "-o", this->Path(name), "--moves", this->Moves(Move) });
  ExpectSuccess(r);
  EXPECT_TRUE(fs::is_regular_file(this->Path(name)));
  const Result tooLong = this->Run(
    { "deform", this->Box(), "-o", this->Path("n" + name), "--moves", this->Moves(Move) });
  ExpectError(tooLong, 1, "256 bytes");
  EXPECT_TRUE(Leftovers(this->Dir).empty());
}

TEST_F(Harden, SegmentOutputNearTheFileNameLimitWorks)
{
  const std::string ct = this->Path("ct.nrrd");
  WriteScan(MakeCTPhantom(), ct);
  const std::string name = std::string(250, 'l') + ".nrrd";
  const Result r = this->Run({ "segment", ct, "-o", this->Path(name), "--ct-preset" });
  ExpectSuccess(r);
  EXPECT_NE(ReadScan(this->Path(name)), nullptr);
  EXPECT_TRUE(Leftovers(this->Dir).empty());
}

// A signal while the tool runs leaves the old output and no temporary behind.
TEST_F(Harden, SignalMidRunLeavesTheOldOutputAndNoTemporary)
{
  for (int sig : { SIGTERM, SIGINT, SIGHUP })
  {
    SCOPED_TRACE(sig);
    this->WriteText("out.vts", "old contents");
    const std::string input = this->WriteGrid(MakeGrid(40, 40, 40), "big.vts");
    std::string moves;
    for (int n = 0; n < 400; ++n)
    {
      moves += "20 20 20 " + std::to_string(19 + (n % 3)) + " 20 20\n";
    }
    const std::string movesPath = this->Moves(moves);
    const pid_t pid = ::fork();
    if (pid == 0)
    {
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, 1);
      ::dup2(null, 2);
      ::execl(CHAINMAIL_EXE, CHAINMAIL_EXE, "deform", input.c_str(), "-o",
        this->Path("out.vts").c_str(), "--moves", movesPath.c_str(), "--relax", "200",
        static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ASSERT_GT(pid, 0);
    // Wait for the staging folder, then interrupt.
    bool staged = false;
    for (int n = 0; n < 20000 && !staged; ++n)
    {
      staged = !Leftovers(this->Dir).empty();
      if (!staged)
      {
        std::this_thread::sleep_for(std::chrono::microseconds(500));
      }
    }
    ::kill(pid, sig);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(staged) << "the run never staged its output";
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << "status " << status;
    EXPECT_EQ(Slurp(this->Path("out.vts")), "old contents");
    EXPECT_EQ(Leftovers(this->Dir), std::vector<std::string>{});
  }
}

// The helper itself, with a writer that fails half way.
TEST_F(Harden, FailingWriterLeavesTheOldFileAndNoTemporary)
{
  const std::string path = this->WriteText("table.json", "old");
  {
    vtkNew<vtkChainMailOutputFile> output;
    ASSERT_TRUE(output->Open(path)) << output->GetLastError();
    EXPECT_NE(output->GetTemporaryPath(), path);
    std::ofstream(output->GetTemporaryPath()) << "half of the new";
    EXPECT_FALSE(Leftovers(this->Dir).empty());
    // The writer fails here: no Commit().
  }
  EXPECT_EQ(Slurp(path), "old");
  EXPECT_TRUE(Leftovers(this->Dir).empty());

  vtkNew<vtkChainMailOutputFile> output;
  ASSERT_TRUE(output->Open(path));
  EXPECT_FALSE(output->Commit()); // wrote nothing
  EXPECT_NE(output->GetLastError().find("wrote nothing"), std::string::npos);
  EXPECT_EQ(Slurp(path), "old");
  ASSERT_TRUE(output->Open(path));
  std::ofstream(output->GetTemporaryPath()) << "new";
  ASSERT_TRUE(output->Commit()) << output->GetLastError();
  EXPECT_EQ(Slurp(path), "new");
  EXPECT_TRUE(Leftovers(this->Dir).empty());

  // Protected inputs, also when the writer's extra files (a .mhd's .raw) would hit one.
  output->AddProtectedPath(this->WriteText("in.raw", "scan data"), "scan data file");
  ASSERT_TRUE(output->Open(this->Path("in.mhd")));
  std::ofstream(output->GetTemporaryPath()) << "header";
  std::ofstream(fs::path(output->GetTemporaryPath()).parent_path() / "in.raw") << "x";
  EXPECT_FALSE(output->Commit());
  EXPECT_NE(output->GetLastError().find("scan data file"), std::string::npos)
    << output->GetLastError();
  EXPECT_EQ(Slurp(this->Path("in.raw")), "scan data");
  EXPECT_FALSE(fs::exists(this->Path("in.mhd")));
  EXPECT_TRUE(Leftovers(this->Dir).empty());
}

TEST_F(Harden, TissueTableWritesAtomically)
{
  vtkNew<vtkChainMailTissueTable> table;
  ASSERT_TRUE(table->ParseJSON(R"({"tissues": [{"label": 1, "compression": 0.9}]})"));
  const std::string path = this->Path("t.json");
  ASSERT_TRUE(table->WriteJSON(path)) << table->GetLastError();
  vtkNew<vtkChainMailTissueTable> back;
  EXPECT_TRUE(back->ReadJSON(path)) << back->GetLastError();
  EXPECT_FALSE(table->WriteJSON(this->Path("no/such/t.json")));
  EXPECT_TRUE(Leftovers(this->Dir).empty());
}

//------------------------------------------------------------------------------
// Messages and limits.

TEST_F(Harden, ControlCharactersInNamesAreEscaped)
{
  const Result r = this->Deform(this->Path("bad\x1b[31m\x07.vts"), this->Moves(Move));
  ExpectError(r, 1, "\\x1b[31m\\x07");
  EXPECT_EQ(r.Err.find('\x1b'), std::string::npos);
}

TEST_F(Harden, TissueLabelsOutsideTheLabelRangeAreRefused)
{
  vtkNew<vtkChainMailTissueTable> table;
  EXPECT_FALSE(table->ParseJSON(R"({"tissues": [{"label": 4294967298}]})"));
  EXPECT_NE(table->GetLastError().find("label 4294967298 is outside"), std::string::npos)
    << table->GetLastError();
  EXPECT_FALSE(table->ParseJSON(R"({"tissues": [{"label": -9223372036854775808}]})"));
  EXPECT_NE(table->GetLastError().find("-9223372036854775808"), std::string::npos);
  EXPECT_TRUE(table->ParseJSON(R"({"tissues": [{"label": 2147483647}]})"));
}

TEST_F(Harden, HugeTissueTableIsRefusedWithItsSize)
{
  // 17 MiB of whitespace in a valid document: refused by size, not by running out of memory.
  const std::string path = this->WriteText(
    "big.json", "{\"tissues\": [" + std::string(17 << 20, ' ') + "{\"label\": 1}]}");
  vtkNew<vtkChainMailTissueTable> table;
  EXPECT_FALSE(table->ReadJSON(path));
  EXPECT_NE(table->GetLastError().find("a tissue table may have"), std::string::npos)
    << table->GetLastError();
  auto grid = MakeGrid(3, 3, 3);
  vtkNew<vtkIntArray> labels;
  labels->SetName("L");
  labels->SetNumberOfTuples(27);
  labels->Fill(1);
  grid->GetPointData()->AddArray(labels);
  const Result r = this->Deform(this->WriteGrid(grid, "g.vts"), this->Moves("1 1 1 1 1 1\n"),
    { "--labels", "L", "--tissues", path });
  ExpectBadInput(r, "a tissue table may have");
}

TEST_F(Harden, TissueTableThatIsAFifoDoesNotBlock)
{
  ASSERT_EQ(::mkfifo(this->Path("t.json").c_str(), 0600), 0);
  auto grid = MakeGrid(3, 3, 3);
  vtkNew<vtkIntArray> labels;
  labels->SetName("L");
  labels->SetNumberOfTuples(27);
  labels->Fill(1);
  grid->GetPointData()->AddArray(labels);
  const Result r = this->Deform(this->WriteGrid(grid, "g.vts"), this->Moves("1 1 1 1 1 1\n"),
    { "--labels", "L", "--tissues", this->Path("t.json") });
  ExpectBadInput(r, "not a regular file");
}

//------------------------------------------------------------------------------
// Corrupt, truncated or impossible scans (Testing/Data/Hostile, written by make_hostile.py).

TEST_F(Harden, HostileScansAreRefusedNamingTheProblem)
{
  const std::string dir = std::string(CHAINMAIL_SOURCE_DIR) + "/Testing/Data/Hostile/";
  const std::pair<const char*, const char*> cases[] = {
    { "spacing-zero.nrrd", "invalid spacings field \"0 1 1\": value 1 is 0" },
    { "spacing-nan.nrrd", "invalid spacings field \"nan 1 1\"" },
    { "spacing-negative.nrrd", "value 1 is -1; spacings must be positive" },
    { "spacing-absurd.nrrd", "absurd spacing along axis 0: 1e+300" },
    { "direction-singular.nrrd", "singular direction matrix" },
    { "direction-nan.nrrd", "invalid space directions field" },
    { "gzip-huge-claim.nrrd", "claims 7.5 GiB of voxels from 17 bytes of compressed data" },
    { "control-chars.nrrd", "couldn't parse type" },
    { "spacing-zero.mha", "invalid ElementSpacing field \"0 1 1\"" },
    { "spacing-text.mha", "\"abc\" is not a finite number" },
    { "compressed-garbage.mha", "corrupt compressed voxel data (zlib:" },
    { "compressed-short.mha", "compressed voxel data that ends early" },
    { "compressed-huge-claim.mha", "claims 4.2 GiB of voxels from 120 bytes" },
    { "list-missing.mhd", "names data file \"" },
    { "list-short.mhd", "holds 10 bytes where a slice needs 32 bytes" },
    { "header-size-corrupt.nii", "sizeof_hdr is 349, not 348" },
    { "pixdim-zero.nii", "pixdim[1] is 0" }, { "pixdim-nan.nii", "pixdim[1] is nan" },
    { "truncated.nii", "is truncated: 56 bytes of voxel data where the header promises 96" },
    { "dim-zero.nii", "dim[3] is 0; every axis needs at least one voxel" },
    { "srow-nan.nii", "invalid NIfTI orientation: srow_x[0] is not finite" }, // ITK asserted
  };
  for (const auto& c : cases)
  {
    SCOPED_TRACE(c.first);
    const std::string scan = dir + c.first;
    ExpectError(this->Run({ "info", scan }), 1, c.second);
    const Result r = this->Run({ "deform", scan, "-o", this->Path("out.vts"), "--moves",
      this->Moves("1 1 1 1 1 1\n"), "--deformed-image", this->Path("out.nrrd") });
    ExpectBadInput(r, c.second);
    EXPECT_FALSE(fs::exists(this->Path("out.nrrd")));
    EXPECT_TRUE(Leftovers(this->Dir).empty());
  }
}

TEST_F(Harden, ScansAndDataFilesThatAreFifosDoNotBlock)
{
  ASSERT_EQ(::mkfifo(this->Path("scan.nrrd").c_str(), 0600), 0);
  ExpectError(this->Run({ "info", this->Path("scan.nrrd") }), 1, "not a regular file");
  ASSERT_EQ(::mkfifo(this->Path("voxels.raw").c_str(), 0600), 0);
  this->WriteText("scan.nhdr",
    "NRRD0004\ntype: short\ndimension: 3\nsizes: 4 4 3\nendian: little\nencoding: raw\n"
    "data file: voxels.raw\n");
  ExpectError(this->Run({ "info", this->Path("scan.nhdr") }), 1,
    "names data file \"" + this->Path("voxels.raw") + "\", which is not a regular file");
  this->WriteText("scan.mhd",
    "ObjectType = Image\nNDims = 3\nDimSize = 4 4 3\nElementType = MET_SHORT\n"
    "ElementDataFile = voxels.raw\n");
  ExpectError(this->Run({ "info", this->Path("scan.mhd") }), 1, "which is not a regular file");
}

TEST_F(Harden, SegmentThresholdsInt32ScansExactly)
{
  // 2^24 + 1 and 2^24 are the same float: thresholds compare the voxels themselves.
  std::vector<std::int32_t> v(4 * 4 * 3, 0);
  v[5] = 16777217;
  v[6] = 16777216;
  std::string text = "NRRD0004\ntype: int\ndimension: 3\nsizes: 4 4 3\nspacings: 1 1 1\n"
                     "endian: little\nencoding: raw\n\n";
  text.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(std::int32_t));
  const std::string scan = this->WriteText("int32.nrrd", text);
  ExpectSuccess(this->Run(
    { "segment", scan, "-o", this->Path("l.nrrd"), "--threshold", "16777217,16777218,1" }));
  auto labels = ReadScan(this->Path("l.nrrd"));
  ASSERT_NE(labels, nullptr);
  vtkDataArray* l = labels->GetPointData()->GetScalars();
  for (vtkIdType p = 0; p < l->GetNumberOfTuples(); ++p)
  {
    EXPECT_EQ(l->GetComponent(p, 0), p == 5 ? 1 : 0) << p;
  }
  // Methods that work in float refuse what float cannot hold.
  ExpectError(this->Run({ "segment", scan, "-o", this->Path("o.nrrd"), "--otsu", "1" }), 1,
    "beyond the 2^24");
  EXPECT_FALSE(fs::exists(this->Path("o.nrrd")));
}

//------------------------------------------------------------------------------
// Grids: short raw blocks, impossible sizes.

namespace
{
// The file without its closing XML and `cut` bytes of the appended data before it.
void CutAppendedData(const std::string& path, std::size_t cut)
{
  std::string text = Slurp(path);
  const std::size_t end = text.rfind("</AppendedData>");
  ASSERT_NE(end, std::string::npos);
  std::size_t dataEnd = end;
  while (dataEnd > 0 && (text[dataEnd - 1] == ' ' || text[dataEnd - 1] == '\n'))
  {
    --dataEnd;
  }
  text.resize(dataEnd - cut);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}
}

TEST_F(Harden, ShortRawAppendedBlocksAreRefused)
{
  // Uncompressed raw, as VTK writes it without a compressor.
  const std::string raw = this->Path("raw.vts");
  {
    vtkNew<vtkXMLStructuredGridWriter> writer;
    writer->SetInputData(MakeGrid(6, 5, 4));
    writer->SetFileName(raw.c_str());
    writer->SetDataModeToAppended();
    writer->EncodeAppendedDataOff();
    writer->SetCompressorTypeToNone();
    ASSERT_EQ(writer->Write(), 1);
  }
  CutAppendedData(raw, 40);
  ExpectBadInput(this->Deform(raw, this->Moves(Move)), "is truncated");

  // LZ4, as chainmail writes it: the tool's own output cut short.
  ExpectSuccess(this->Deform(this->Box(), this->Moves(Move)));
  fs::rename(this->Path("out.vts"), this->Path("lz4.vts"));
  CutAppendedData(this->Path("lz4.vts"), 8);
  ExpectBadInput(this->Deform(this->Path("lz4.vts"), this->Moves(Move)), "is truncated");
}

TEST_F(Harden, AppendedBlocksClaimingHugeSizesAreRefusedBeforeAllocating)
{
  ExpectSuccess(this->Deform(this->Box(), this->Moves(Move)));
  std::string text = Slurp(this->Path("out.vts"));
  const std::string original = text;
  fs::remove(this->Path("out.vts"));
  // The points' block header (blocks, block size, last block's size, ...): its one block now
  // claims 4 GiB. (Field data may come first in the appended data: find the points' offset.)
  const std::size_t pointsArray = text.find("<DataArray", text.find("<Points"));
  const std::size_t offsetAt = text.find("offset=\"", pointsArray) + 8;
  ASSERT_LT(offsetAt, text.find('>', pointsArray));
  const std::size_t data = text.find('_', text.find("<AppendedData")) + 1 +
    std::stoull(text.substr(offsetAt, text.find('"', offsetAt) - offsetAt));
  const bool wide = text.find("header_type=\"UInt64\"") != std::string::npos;
  const std::uint64_t huge = wide ? (1ull << 40) : 0xffffffffull;
  text.replace(
    data + (wide ? 16 : 8), wide ? 8 : 4, reinterpret_cast<const char*>(&huge), wide ? 8 : 4);
  std::ofstream(this->Path("huge.vts"), std::ios::binary) << text;
  const Result r = this->Deform(this->Path("huge.vts"), this->Moves(Move));
  ExpectBadInput(r, "more than");

  // The same claim in the first block, the field data's string array (an <Array>, not a
  // <DataArray>, in the XML).
  std::string names = original;
  ASSERT_NE(names.find("<Array "), std::string::npos);
  const std::size_t first = names.find('_', names.find("<AppendedData")) + 1;
  names.replace(
    first + (wide ? 16 : 8), wide ? 8 : 4, reinterpret_cast<const char*>(&huge), wide ? 8 : 4);
  std::ofstream(this->Path("names.vts"), std::ios::binary) << names;
  ExpectBadInput(this->Deform(this->Path("names.vts"), this->Moves(Move)), "more than");

  // An Extent no memory holds, in a file of a few hundred bytes.
  std::string big = Slurp(this->Box());
  const std::size_t extent = big.find("Extent=\"0 4 0 3 0 2\"");
  ASSERT_NE(extent, std::string::npos);
  big.replace(extent, 20, "Extent=\"0 99999 0 99999 0 99999\"");
  std::ofstream(this->Path("extent.vts"), std::ios::binary) << big;
  ExpectBadInput(this->Deform(this->Path("extent.vts"), this->Moves(Move)), "of memory");
}

TEST_F(Harden, LargeFiniteCoordinatesVTKWroteAreRead)
{
  const std::string input = this->WriteGrid(MakeGrid(3, 3, 3, 1e300), "wide.vts");
  const Result r = this->Deform(input, this->Moves("1 1 1 1e300 1e300 1e300\n"));
  EXPECT_EQ(r.Err.find("vtk"), std::string::npos) << r.Err;
  EXPECT_TRUE(r.Code == 0 || r.Code == 1) << r.Err;
  if (r.Code == 1)
  {
    ExpectBadInput(r, "input");
  }
}

//------------------------------------------------------------------------------
// Coordinates the point precision cannot hold.

TEST_F(Harden, TargetsAndGridsBeyondThePointPrecisionAreRefused)
{
  const std::string small = this->WriteGrid(MakeGrid(4, 4, 4, 1.0, true), "f.vts");
  ExpectBadInput(this->Deform(small, this->Moves("1 1 1 1e30 1 1\n")),
    "moves.txt:1: the target (1e+30, 1, 1) is too far from the origin for the grid's float");
  const std::string doubles = this->WriteGrid(MakeGrid(4, 4, 4, 1.0, false), "d.vts");
  ExpectBadInput(this->Deform(doubles, this->Moves("1 1 1 1e300 1 1\n")), "double points");

  auto far = MakeGrid(4, 4, 4, 1.0, true);
  for (vtkIdType p = 0; p < far->GetNumberOfPoints(); ++p)
  {
    double x[3];
    far->GetPoint(p, x);
    x[0] += 1e7;
    far->GetPoints()->SetPoint(p, x);
  }
  ExpectBadInput(this->Deform(this->WriteGrid(far, "far.vts"), this->Moves("1 1 1 1e7 1 1\n")),
    "its float points lie up to 1e+07 from the origin");
  // Within reach, float grids still deform (and stay float).
  ExpectSuccess(this->Deform(small, this->Moves("1 1 1 1.5 1 1\n")));
}

//------------------------------------------------------------------------------
// DICOM folders.

namespace
{
// The CT phantom as a DICOM series in folder `dir`: its slice files, sorted.
std::vector<std::string> WriteSeries(const std::string& dir)
{
  WriteScan(MakeCTPhantom(), dir + ".dcm");
  fs::rename(dir + ".dcm", dir);
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir))
  {
    files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}
}

TEST_F(Harden, DicomUnreadableEntriesAreSkippedWithAWarning)
{
  const std::string dir = this->Path("series");
  WriteSeries(dir);
  fs::create_symlink(this->Path("nowhere.dcm"), dir + "/dangling.dcm");
  fs::create_symlink(dir + "/loop2.dcm", dir + "/loop1.dcm");
  fs::create_symlink(dir + "/loop1.dcm", dir + "/loop2.dcm");
  const Result r = this->Run({ "info", dir });
  EXPECT_EQ(r.Code, 0) << r.Err;
  EXPECT_NE(r.Out.find("dimensions: 24 20 16\n"), std::string::npos) << r.Out;
  EXPECT_NE(r.Out.find("spacing: 0.8 0.9 1.5\n"), std::string::npos) << r.Out;
  EXPECT_NE(r.Err.find("chainmail: warning: skipped"), std::string::npos) << r.Err;
  EXPECT_NE(r.Err.find("dangling.dcm"), std::string::npos) << r.Err;
}

TEST_F(Harden, DicomGapsAndDuplicatesAreRefused)
{
  const std::string dir = this->Path("series");
  const std::vector<std::string> files = WriteSeries(dir);
  ASSERT_EQ(files.size(), 16u);
  // A missing slice in the middle.
  fs::rename(files[7], this->Path("slice8.dcm"));
  ExpectError(this->Run({ "info", dir }), 1, "missing slice");
  // A duplicate of a slice, under another name.
  fs::rename(this->Path("slice8.dcm"), files[7]);
  fs::copy_file(files[3], dir + "/copy.dcm");
  ExpectError(this->Run({ "info", dir }), 1, "same position");
}

TEST_F(Harden, DicomSlicesCutInTheirFileMetaHeaderAreRefusedNotFatal)
{
  // GDCM asserts (aborts the process) on a Part-10 file cut inside its file meta group.
  // Skipping it lost the first or last slice silently: the folder is refused, naming it.
  const std::string dir = this->Path("series");
  const std::vector<std::string> files = WriteSeries(dir);
  ASSERT_EQ(files.size(), 16u);
  for (const std::size_t slice : { 0u, 7u, 15u })
  {
    for (const std::size_t cut : { 132u, 140u, 200u })
    {
      SCOPED_TRACE(std::to_string(slice) + " cut at " + std::to_string(cut));
      std::string bytes = Slurp(files[slice]);
      ASSERT_GT(bytes.size(), cut);
      const std::string saved = bytes;
      bytes.resize(cut);
      std::ofstream(files[slice], std::ios::binary | std::ios::trunc) << bytes;
      ExpectBadInput(this->Run({ "info", dir }),
        "corrupt DICOM file: " + fs::path(files[slice]).filename().string() + " has its file " +
          "meta header cut short");
      std::ofstream(files[slice], std::ios::binary | std::ios::trunc) << saved;
    }
  }
  EXPECT_EQ(this->Run({ "info", dir }).Code, 0);
}

TEST_F(Harden, HugeLabelsArePrintedExactlyAndRefusedForDeform)
{
  // A uint64 label map: 2^64 - 1 and 4294967298 must not print as -1 or wrap to 2.
  std::vector<std::uint64_t> v(4 * 4 * 3, 1);
  v[0] = 18446744073709551615ull;
  v[1] = 4294967298ull;
  std::string text = "NRRD0004\ntype: uint64\ndimension: 3\nsizes: 4 4 3\nspacings: 1 1 1\n"
                     "endian: little\nencoding: raw\n\n";
  text.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(std::uint64_t));
  const std::string labels = this->WriteText("labels.nrrd", text);
  std::vector<std::int16_t> scan(4 * 4 * 3, 100);
  std::string s = "NRRD0004\ntype: short\ndimension: 3\nsizes: 4 4 3\nspacings: 1 1 1\n"
                  "endian: little\nencoding: raw\n\n";
  s.append(reinterpret_cast<const char*>(scan.data()), scan.size() * sizeof(std::int16_t));
  const std::string ct = this->WriteText("ct.nrrd", s);
  const Result info = this->Run({ "info", ct, "--labels", labels });
  ExpectSuccess(info);
  EXPECT_NE(info.Out.find("label 4294967298: 1 voxels\n"), std::string::npos) << info.Out;
  EXPECT_NE(info.Out.find("label 18446744073709551615: 1 voxels\n"), std::string::npos) << info.Out;
  const Result r = this->Run({ "deform", ct, "-o", this->Path("out.vts"), "--moves",
    this->Moves("1 1 1 1 1 1\n"), "--labels", labels });
  ExpectBadInput(r, "holds labels 1..18446744073709551615, outside the label range");
}

// SIGTERM while the writer is writing (the temporary file exists and grows): the old output
// stays and nothing is left behind.
TEST_F(Harden, SigtermMidWriteLeavesTheOldOutputAndNoTemporary)
{
  const std::string input = this->WriteGrid(MakeGrid(90, 90, 90), "big.vts");
  const std::string moves = this->Moves("45 45 45 45.5 45 45\n");
  // SIGUSR1 stands for the other ending signals the tool handles (SIGQUIT, SIGXFSZ dump core).
  for (const int sig : { SIGTERM, SIGUSR1 })
  {
    SCOPED_TRACE(sig);
    bool caught = false;
    for (int attempt = 0; attempt < 5 && !caught; ++attempt)
    {
      this->WriteText("out.vts", "old contents");
      const pid_t pid = ::fork();
      if (pid == 0)
      {
        const int null = ::open("/dev/null", O_WRONLY);
        ::dup2(null, 1);
        ::dup2(null, 2);
        ::execl(CHAINMAIL_EXE, CHAINMAIL_EXE, "deform", input.c_str(), "-o",
          this->Path("out.vts").c_str(), "--moves", moves.c_str(), static_cast<char*>(nullptr));
        ::_exit(127);
      }
      ASSERT_GT(pid, 0);
      // Wait for the temporary file inside the staging folder: the writer has started.
      for (int n = 0; n < 200000 && !caught; ++n)
      {
        for (const std::string& name : Leftovers(this->Dir))
        {
          std::error_code ec;
          for (const auto& e : fs::directory_iterator(this->Path(name), ec))
          {
            caught = caught || e.file_size(ec) > 0;
          }
        }
        int status = 0;
        if (!caught && ::waitpid(pid, &status, WNOHANG) == pid)
        {
          break; // finished before we saw it writing: try again
        }
      }
      if (caught)
      {
        ::kill(pid, sig);
        int status = 0;
        ASSERT_EQ(::waitpid(pid, &status, 0), pid);
        EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << "status " << status;
        EXPECT_EQ(Slurp(this->Path("out.vts")), "old contents");
        EXPECT_EQ(Leftovers(this->Dir), std::vector<std::string>{});
      }
    }
    if (!caught)
    {
      GTEST_SKIP() << "the writer always finished before it could be interrupted";
    }
  }
}

//------------------------------------------------------------------------------
// Issue 12, third round: paired outputs, aliases by spelling, corrupt encoded data.

TEST_F(Harden, PairedOutputsCommitTogetherOrNotAtAll)
{
  // Two staged outputs; the second cannot be committed (its name became a folder): neither
  // moves, both old files stay, no staging folder is left.
  const std::string grid = this->WriteText("grid.vts", "old grid");
  const std::string image = this->WriteText("image.nrrd", "old image");
  vtkNew<vtkChainMailOutputFile> a, b;
  ASSERT_TRUE(a->Open(grid)) << a->GetLastError();
  ASSERT_TRUE(b->Open(image)) << b->GetLastError();
  std::ofstream(a->GetTemporaryPath()) << "new grid";
  std::ofstream(b->GetTemporaryPath()) << "new image";
  fs::remove(image);
  fs::create_directory(image);
  vtkChainMailOutputFile* both[] = { a, b };
  std::string why;
  EXPECT_FALSE(vtkChainMailOutputFile::CommitAll(both, 2, why));
  EXPECT_NE(why.find("is a directory"), std::string::npos) << why;
  EXPECT_EQ(Slurp(grid), "old grid");
  EXPECT_TRUE(Leftovers(this->Dir).empty());
  fs::remove(image);

  // Both whole: both move.
  ASSERT_TRUE(a->Open(grid));
  ASSERT_TRUE(b->Open(image));
  std::ofstream(a->GetTemporaryPath()) << "new grid";
  std::ofstream(b->GetTemporaryPath()) << "new image";
  EXPECT_TRUE(vtkChainMailOutputFile::CommitAll(both, 2, why)) << why;
  EXPECT_EQ(Slurp(grid), "new grid");
  EXPECT_EQ(Slurp(image), "new image");
  EXPECT_TRUE(Leftovers(this->Dir).empty());
}

TEST_F(Harden, ASignalDeliveredToAnotherThreadWaitsForThePairedCommit)
{
  // The committing thread blocks SIGTERM, so the kernel hands a process-directed one to
  // another thread (VTK's and ITK's workers). Its handler must wait for the commit too: a
  // child commits 16 outputs while a second thread sends SIGTERM after a spread of delays;
  // afterwards either all 16 are old or all are new.
  constexpr int Count = 16;
  auto names = [&](int n) { return this->Path("out" + std::to_string(n) + ".txt"); };
  int mixed = 0, allNew = 0;
  for (int trial = 0; trial < 40; ++trial)
  {
    for (int n = 0; n < Count; ++n)
    {
      this->WriteText("out" + std::to_string(n) + ".txt", "old");
    }
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0)
    {
      std::vector<vtkSmartPointer<vtkChainMailOutputFile>> outputs;
      std::vector<vtkChainMailOutputFile*> raw;
      for (int n = 0; n < Count; ++n)
      {
        outputs.push_back(vtkSmartPointer<vtkChainMailOutputFile>::New());
        if (!outputs.back()->Open(names(n)))
        {
          ::_exit(3);
        }
        std::ofstream(outputs.back()->GetTemporaryPath()) << "new";
        raw.push_back(outputs.back());
      }
      std::atomic<bool> go{ false };
      std::thread killer(
        [&]()
        {
          while (!go.load())
          {
          }
          std::this_thread::sleep_for(std::chrono::microseconds(10 * trial));
          ::kill(::getpid(), SIGTERM);
          for (;;)
          {
            ::pause(); // the handler runs here when the commit is over
          }
        });
      go.store(true);
      std::string why;
      const bool ok = vtkChainMailOutputFile::CommitAll(raw.data(), Count, why);
      std::this_thread::sleep_for(std::chrono::seconds(5)); // the signal ends the process
      ::_exit(ok ? 4 : 5);
    }
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << "status " << status;
    int fresh = 0;
    for (int n = 0; n < Count; ++n)
    {
      fresh += Slurp(names(n)) == "new" ? 1 : 0;
    }
    mixed += fresh != 0 && fresh != Count ? 1 : 0;
    allNew += fresh == Count ? 1 : 0;
    EXPECT_EQ(Leftovers(this->Dir), std::vector<std::string>{}) << "trial " << trial;
  }
  EXPECT_EQ(mixed, 0);
  RecordProperty("all_new", allNew);
}

TEST_F(Harden, OutputsAliasingEachOtherOrAnInputBySpellingAreRefused)
{
  const std::string ct = this->Path("ct.nii");
  WriteScan(MakeCTPhantom(), ct);
  const std::string moves = this->Moves("3 3 3 0 14 14\n");
  fs::create_directory(this->Path("sub"));
  // "sub/../ct.nii" is the scan; a dangling link naming the grid output is the grid output.
  Result r = this->Run({ "deform", ct, "-o", this->Path("out.vts"), "--moves", moves,
    "--deformed-image", this->Path("sub/../ct.nii") });
  ExpectError(r, 1, "is the scan");
  fs::create_symlink("out.vts", this->Path("image.nii"));
  r = this->Run({ "deform", ct, "-o", this->Path("out.vts"), "--moves", moves, "--deformed-image",
    this->Path("image.nii") });
  ExpectError(r, 1, "is the output");
  EXPECT_FALSE(fs::exists(this->Path("out.vts")));
  EXPECT_TRUE(fs::is_symlink(this->Path("image.nii")));
  // Both outputs written together when they are distinct.
  fs::remove(this->Path("image.nii"));
  ExpectSuccess(this->Run({ "deform", ct, "-o", this->Path("out.vts"), "--moves", moves,
    "--deformed-image", this->Path("image.nii") }));
  EXPECT_TRUE(fs::exists(this->Path("out.vts")));
  EXPECT_TRUE(fs::exists(this->Path("image.nii")));
  EXPECT_TRUE(Leftovers(this->Dir).empty());
}

// A header output brings a data file (o.mhd writes o.raw or o.zraw): when the scan's own data
// file has that name, or an output links to one of the scan's data files, it is refused.
TEST_F(Harden, OutputsNeverReplaceTheDataFilesAScanIsReadFrom)
{
  const std::string moves = this->Moves("3 3 3 0 14 14\n");
  for (const char* header : { "probe.mhd", "probe.nhdr" })
  {
    const std::string ext = fs::path(header).extension().string();
    // What the writer puts beside this header.
    const std::string probe = this->Path(header);
    WriteScan(MakeCTPhantom(), probe);
    std::string companion;
    for (const auto& entry : fs::directory_iterator(this->Dir))
    {
      const std::string name = entry.path().filename().string();
      if (name.rfind("probe.", 0) == 0 && name != header)
      {
        companion = name.substr(std::string("probe").size()); // ".raw", ".zraw", ".raw.gz"
      }
    }
    ASSERT_FALSE(companion.empty()) << header;
    // The scan x<ext> reads its voxels from o<companion>.
    const std::string data = this->Path("o" + companion);
    fs::rename(this->Path("probe" + companion), data);
    std::string text = Slurp(probe);
    const std::size_t at = text.find("probe" + companion);
    ASSERT_NE(at, std::string::npos) << text;
    text.replace(at, std::string("probe" + companion).size(), "o" + companion);
    const std::string scan = this->Path("x" + ext);
    std::ofstream(scan, std::ios::binary | std::ios::trunc) << text;
    fs::remove(probe);
    ExpectSuccess(this->Run({ "info", scan }));
    const std::string before = Slurp(data);

    ExpectError(this->Run({ "deform", scan, "-o", this->Path("out.vts"), "--moves", moves,
                  "--deformed-image", this->Path("o" + ext) }),
      1, "data file of the scan");
    ExpectError(
      this->Run({ "segment", scan, "--threshold", "0,100,1", "-o", this->Path("o" + ext) }), 1,
      "data file of the scan");
    // An output that links to the data file, hard or symbolic.
    fs::create_hard_link(data, this->Path("hard.nrrd"));
    fs::create_symlink(data, this->Path("soft.nrrd"));
    for (const char* out : { "hard.nrrd", "soft.nrrd" })
    {
      ExpectError(this->Run({ "segment", scan, "--threshold", "0,100,1", "-o", this->Path(out) }),
        1, "data file of the scan");
      fs::remove(this->Path(out));
    }
    EXPECT_EQ(before, Slurp(data)) << header;
    EXPECT_FALSE(fs::exists(this->Path("out.vts")));
    EXPECT_TRUE(Leftovers(this->Dir).empty());
    fs::remove(scan);
    fs::remove(data);
  }
}

TEST_F(Harden, CorruptBase64AndCompressedScanDataAreRefused)
{
  // Inline base64 with a '!' in the points: VTK's decoder would take it as data.
  const std::string inlined = this->Path("inline.vts");
  {
    vtkNew<vtkXMLStructuredGridWriter> writer;
    writer->SetInputData(MakeGrid(6, 5, 4));
    writer->SetFileName(inlined.c_str());
    writer->SetDataModeToBinary();
    writer->SetCompressorTypeToNone();
    ASSERT_EQ(writer->Write(), 1);
  }
  ExpectSuccess(this->Deform(inlined, this->Moves(Move)));
  fs::remove(this->Path("out.vts"));
  std::string text = Slurp(inlined);
  const std::size_t points = text.find("format=\"binary\"", text.find("<Points"));
  ASSERT_NE(points, std::string::npos);
  text[text.find('>', points) + 40] = '!';
  std::ofstream(inlined, std::ios::binary | std::ios::trunc) << text;
  ExpectBadInput(this->Deform(inlined, this->Moves(Move)), "which is not base64");

  // A gzip NRRD whose stored (level-0) block has one bit flipped: only the CRC tells.
  const std::string scan = this->Path("scan.nrrd");
  WriteScan(MakeCTPhantom(), scan);
  ExpectSuccess(this->Run({ "info", scan }));
  const std::string nrrd = Slurp(scan);
  const std::size_t data = nrrd.find("\n\n") + 2;
  std::string raw = nrrd.substr(data);
  // Re-encode as gzip level 0 with the header's encoding changed.
  std::string header = nrrd.substr(0, data);
  const std::size_t encoding = header.find("encoding: ");
  ASSERT_NE(encoding, std::string::npos);
  header.replace(encoding, header.find('\n', encoding) - encoding, "encoding: gzip");
  if (header.find("encoding: gzip") != std::string::npos &&
    nrrd.find("encoding: raw") != std::string::npos)
  {
    z_stream z{};
    ASSERT_EQ(deflateInit2(&z, 0, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY), Z_OK);
    std::string out(deflateBound(&z, raw.size()) + 64, '\0');
    z.next_in = reinterpret_cast<Bytef*>(&raw[0]);
    z.avail_in = static_cast<uInt>(raw.size());
    z.next_out = reinterpret_cast<Bytef*>(&out[0]);
    z.avail_out = static_cast<uInt>(out.size());
    ASSERT_EQ(deflate(&z, Z_FINISH), Z_STREAM_END);
    out.resize(z.total_out);
    deflateEnd(&z);
    const std::string gz = this->Path("gz.nrrd");
    std::ofstream(gz, std::ios::binary) << header << out;
    ExpectSuccess(this->Run({ "info", gz }));
    out[out.size() / 2] = static_cast<char>(out[out.size() / 2] ^ 1);
    std::ofstream(gz, std::ios::binary | std::ios::trunc) << header << out;
    ExpectBadInput(this->Run({ "info", gz }), "incorrect data check");
  }
  else
  {
    ADD_FAILURE() << "the phantom NRRD is not raw-encoded: " << header;
  }
}

TEST_F(Harden, NiftiFieldsAndAsciiNrrdOverflowAreRefusedNamingTheField)
{
  const std::string ct = this->Path("ct.nii");
  WriteScan(MakeCTPhantom(), ct);
  const std::string good = Slurp(ct);
  auto patched = [&](std::size_t at, const void* bytes, std::size_t n)
  {
    std::string t = good;
    std::memcpy(&t[at], bytes, n);
    const std::string path = this->Path("patched.nii");
    std::ofstream(path, std::ios::binary | std::ios::trunc) << t;
    return path;
  };
  const float voxOffset = 348, nan = std::numeric_limits<float>::quiet_NaN();
  ExpectBadInput(this->Run({ "info", patched(108, &voxOffset, 4) }), "vox_offset");
  ExpectBadInput(this->Run({ "info", patched(344, "ni1\0", 4) }), "magic");
  ExpectBadInput(this->Run({ "info", patched(344, "xyz\0", 4) }), "magic");
  ExpectBadInput(this->Run({ "info", patched(112, &nan, 4) }), "scl_slope");
  const std::int16_t bitpix = 8;
  ExpectBadInput(this->Run({ "info", patched(72, &bitpix, 2) }), "bitpix");

  const std::string ascii = this->WriteText("ascii.nrrd",
    "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: ascii\n\n1 2 3 300 5 6 7 8\n");
  ExpectBadInput(this->Run({ "info", ascii }), "\"300\" (value 4)");
  const std::string wrapped = this->WriteText("wrapped.nrrd",
    "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 18446744073709551618\nencoding: raw\n\n");
  ExpectBadInput(this->Run({ "info", wrapped }), "is not a size");
}

TEST_F(Harden, SignalsNeverLeaveANewDeformedImageBesideAnOldGrid)
{
  // SIGTERM at delays spread over the end of a run (writes and commit): afterwards either
  // both outputs are old or both are new, and nothing is left behind.
  const std::string ct = this->Path("ct.nii");
  WriteScan(MakeCTPhantom(), ct);
  const std::string moves = this->Moves("3 3 3 0 14 14\n4 4 4 1 15 15\n");
  const std::string grid = this->Path("out.vts"), image = this->Path("image.nii");
  auto start = [&]()
  {
    const pid_t pid = ::fork();
    if (pid == 0)
    {
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, 1);
      ::dup2(null, 2);
      ::execl(CHAINMAIL_EXE, CHAINMAIL_EXE, "deform", ct.c_str(), "-o", grid.c_str(), "--moves",
        moves.c_str(), "--relax", "20", "--deformed-image", image.c_str(),
        static_cast<char*>(nullptr));
      ::_exit(127);
    }
    return pid;
  };
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t first = start();
  ASSERT_GT(first, 0);
  int status = 0;
  ASSERT_EQ(::waitpid(first, &status, 0), first);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status;
  const double runMs =
    std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  int interrupted = 0;
  for (int n = 0; n < 12; ++n)
  {
    SCOPED_TRACE(n);
    this->WriteText("out.vts", "old grid");
    this->WriteText("image.nii", "old image");
    const pid_t pid = start();
    ASSERT_GT(pid, 0);
    std::this_thread::sleep_for(
      std::chrono::microseconds(static_cast<long>(runMs * (0.4 + 0.06 * n) * 1000)));
    ::kill(pid, SIGTERM);
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    interrupted += WIFSIGNALED(status) ? 1 : 0;
    const bool oldGrid = Slurp(grid) == "old grid", oldImage = Slurp(image) == "old image";
    EXPECT_EQ(oldGrid, oldImage) << "grid " << (oldGrid ? "old" : "new") << ", image "
                                 << (oldImage ? "old" : "new");
    EXPECT_EQ(Leftovers(this->Dir), std::vector<std::string>{});
  }
  RecordProperty("interrupted", interrupted);
}

//------------------------------------------------------------------------------
// Third hostile re-test (the second one's open findings).

TEST_F(Harden, MetaImageHeaderSizeCompressedDataSizeAndBinaryDataAreChecked)
{
  std::string voxels(64, '\0');
  for (int n = 0; n < 64; ++n)
  {
    voxels[n] = static_cast<char>(n);
  }
  const std::string head =
    "ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementType = MET_UCHAR\n";
  auto mha = [&](const std::string& name, const std::string& fields, const std::string& data)
  { return this->WriteText(name, head + fields + "ElementDataFile = LOCAL\n" + data); };
  // Valid: the same fields with values the data backs.
  this->WriteText("d.raw", std::string(20, 'x') + voxels);
  const std::string fine =
    this->WriteText("fine.mhd", head + "HeaderSize = 20\nElementDataFile = d.raw\n");
  ExpectSuccess(this->Run({ "info", fine }));
  const std::string atEnd =
    this->WriteText("end.mhd", head + "HeaderSize = -1\nElementDataFile = d.raw\n");
  ExpectSuccess(this->Run({ "info", atEnd }));
  std::string text;
  for (int n = 0; n < 64; ++n)
  {
    text += std::to_string(n) + (n % 8 == 7 ? "\n" : " ");
  }
  ExpectSuccess(this->Run({ "info", mha("text.mha", "BinaryData = False\n", text) }));
  uLongf packed = compressBound(64);
  std::string z(packed, '\0');
  ASSERT_EQ(compress(reinterpret_cast<Bytef*>(&z[0]), &packed,
              reinterpret_cast<const Bytef*>(voxels.data()), 64),
    Z_OK);
  z.resize(packed);
  ExpectSuccess(this->Run({ "info",
    mha("z.mha", "CompressedData = True\nCompressedDataSize = " + std::to_string(z.size()) + "\n",
      z) }));

  // HeaderSize past the end of the file: MetaIO read nothing (uninitialised voxels).
  ExpectBadInput(this->Run({ "info", mha("far.mha", "HeaderSize = 5000\n", voxels) }),
    "HeaderSize of 5000 bytes");
  // HeaderSize leaving the data file short: trailing zeros.
  const std::string shortData =
    this->WriteText("short.mhd", head + "HeaderSize = 40\nElementDataFile = d.raw\n");
  ExpectBadInput(this->Run({ "info", shortData }), "HeaderSize of 40 bytes");
  ExpectBadInput(
    this->Run({ "info", mha("inside.mha", "HeaderSize = 10\n", voxels) }), "inside its own header");
  ExpectBadInput(this->Run({ "info", mha("neg.mha", "HeaderSize = -7\n", voxels) }),
    "invalid HeaderSize field \"-7\"");
  // CompressedDataSize 0 over valid zlib data: uninitialised voxels.
  ExpectBadInput(
    this->Run({ "info", mha("z0.mha", "CompressedData = True\nCompressedDataSize = 0\n", z) }),
    "invalid CompressedDataSize field \"0\"");
  // BinaryData = False over binary bytes: zeros.
  ExpectBadInput(
    this->Run({ "info",
      mha("bin.mha", "BinaryData = False\n", std::string(1, '\xc8') + voxels.substr(1)) }),
    "BinaryData = False");
  ExpectBadInput(this->Run({ "info", mha("few.mha", "BinaryData = False\n", text.substr(0, 40)) }),
    "text voxel values where the header promises 64");
  // A data file pattern whose range names no file (found by the scan fuzzer: the check
  // failed without a reason, and the message ended in an empty one).
  const std::string pattern =
    this->WriteText("pattern.mhd", head + "ElementDataFile = s%d.raw 14 10 16\n");
  ExpectBadInput(this->Run({ "info", pattern }), "data file pattern \"s%d.raw 14 10 16\"");
  // The deform path refuses the same way, writing nothing.
  const Result r = this->Run({ "deform", this->Path("far.mha"), "-o", this->Path("out.vts"),
    "--moves", this->Moves("1 1 1 1 1 1\n"), "--deformed-image", this->Path("out.nrrd") });
  ExpectBadInput(r, "HeaderSize");
  EXPECT_FALSE(fs::exists(this->Path("out.nrrd")));
}

namespace
{
// Where DICOM element (group, element) of `bytes` has its value, and its length: explicit VR
// little endian (short form) or implicit. npos when absent.
std::pair<std::size_t, std::size_t> DicomValue(
  const std::string& bytes, std::uint16_t group, std::uint16_t element)
{
  const char tag[4] = { static_cast<char>(group & 0xff), static_cast<char>(group >> 8),
    static_cast<char>(element & 0xff), static_cast<char>(element >> 8) };
  const std::size_t at = bytes.find(std::string(tag, 4), 132);
  if (at == std::string::npos || at + 8 > bytes.size())
  {
    return { std::string::npos, 0 };
  }
  if (std::isupper(static_cast<unsigned char>(bytes[at + 4])) &&
    std::isupper(static_cast<unsigned char>(bytes[at + 5])))
  {
    // Explicit VR: "DS" and a 2-byte length; implicit VR: a 4-byte length (< 64 KiB here).
    const std::size_t len = bytes.compare(at + 4, 2, "DS") == 0 ? at + 6 : at + 4;
    const std::size_t length = static_cast<unsigned char>(bytes[len]) |
      (static_cast<std::size_t>(static_cast<unsigned char>(bytes[len + 1])) << 8);
    return { at + 8, length };
  }
  std::uint32_t length;
  std::memcpy(&length, bytes.data() + at + 4, 4);
  return { at + 8, length };
}

// Set a DICOM text value in place (space-padded to its length) or a US value.
void PatchDicom(
  const std::string& file, std::uint16_t group, std::uint16_t element, const std::string& text)
{
  std::string bytes = Slurp(file);
  const auto v = DicomValue(bytes, group, element);
  ASSERT_NE(v.first, std::string::npos) << file;
  ASSERT_LE(text.size(), v.second) << text;
  bytes.replace(v.first, v.second, text + std::string(v.second - text.size(), ' '));
  std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
}

void PatchDicomUS(const std::string& file, std::uint16_t group, std::uint16_t element, int value)
{
  std::string bytes = Slurp(file);
  const auto v = DicomValue(bytes, group, element);
  ASSERT_NE(v.first, std::string::npos) << file;
  ASSERT_EQ(v.second, 2u);
  bytes[v.first] = static_cast<char>(value & 0xff);
  bytes[v.first + 1] = static_cast<char>(value >> 8);
  std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
}

std::string DicomText(const std::string& file, std::uint16_t group, std::uint16_t element)
{
  const std::string bytes = Slurp(file);
  const auto v = DicomValue(bytes, group, element);
  std::string t = v.first == std::string::npos ? std::string() : bytes.substr(v.first, v.second);
  while (!t.empty() && (t.back() == ' ' || t.back() == '\0'))
  {
    t.pop_back();
  }
  return t;
}
}

TEST_F(Harden, DicomPixelDataMustMatchRowsColumnsAndBitsAllocated)
{
  const std::string dir = this->Path("series");
  const std::vector<std::string> files = WriteSeries(dir);
  ASSERT_EQ(files.size(), 16u);
  ExpectSuccess(this->Run({ "info", dir }));
  const std::string saved = Slurp(files[5]);
  // BitsAllocated 16 -> 8 on one slice: its pixel data is twice what the header says.
  PatchDicomUS(files[5], 0x0028, 0x0100, 8);
  ExpectBadInput(this->Run({ "info", dir }), "BitsAllocated 8 / 8 needs");
  std::ofstream(files[5], std::ios::binary | std::ios::trunc) << saved;
  // Rows 30000 over a few hundred bytes: info reported it and segment ran out of memory.
  for (const std::string& f : files)
  {
    PatchDicomUS(f, 0x0028, 0x0010, 30000);
  }
  ExpectBadInput(this->Run({ "info", dir }), "Rows 30000");
  const Result r =
    this->Run({ "segment", dir, "--threshold", "0,10,1", "-o", this->Path("labels.nrrd") });
  ExpectError(r, 1, "Rows 30000");
  EXPECT_FALSE(fs::exists(this->Path("labels.nrrd")));
}

TEST_F(Harden, DicomSliceCutInItsDataSetIsRefusedNotAborted)
{
  // GDCM aborted (SIGABRT) on a slice cut inside its data set; every cut is one line now.
  const std::string dir = this->Path("series");
  const std::vector<std::string> files = WriteSeries(dir);
  ASSERT_EQ(files.size(), 16u);
  const std::string saved = Slurp(files[7]);
  const std::size_t pixels = saved.rfind(std::string("\xe0\x7f\x10\x00", 4));
  ASSERT_NE(pixels, std::string::npos);
  const std::size_t metaEnd = DicomValue(saved, 0x0008, 0x0016).first; // first data set value
  ASSERT_NE(metaEnd, std::string::npos);
  for (const std::size_t cut : { metaEnd + 3, (metaEnd + pixels) / 2, pixels, pixels + 6,
         pixels + 40, saved.size() / 2, saved.size() - 1 })
  {
    SCOPED_TRACE(cut);
    ASSERT_LT(cut, saved.size());
    std::ofstream(files[7], std::ios::binary | std::ios::trunc) << saved.substr(0, cut);
    ExpectBadInput(
      this->Run({ "info", dir }), "corrupt DICOM file: " + fs::path(files[7]).filename().string());
  }
  std::ofstream(files[7], std::ios::binary | std::ios::trunc) << saved;
  ExpectSuccess(this->Run({ "info", dir }));
}

TEST_F(Harden, DicomUnknownVRInTheFileMetaGroupIsRefusedNotAborted)
{
  // GDCM asserts ("Should not happen") on an unknown VR in the file meta group: found by the
  // mutation driver, which aborted with it.
  const std::string dir = this->Path("series");
  const std::vector<std::string> files = WriteSeries(dir);
  ASSERT_EQ(files.size(), 16u);
  std::string bytes = Slurp(files[9]);
  const std::size_t at = bytes.find(std::string("\x02\x00\x10\x00UI", 6));
  ASSERT_NE(at, std::string::npos);
  bytes[at + 4] = 'Q';
  std::ofstream(files[9], std::ios::binary | std::ios::trunc) << bytes;
  ExpectBadInput(this->Run({ "info", dir }),
    "(0002,0010) at byte " + std::to_string(at) + " has an unknown VR \"QI\"");
}

TEST_F(Harden, DicomPixelSpacingMustBePositiveAndAlikeAcrossTheSeries)
{
  const std::string dir = this->Path("series");
  const std::vector<std::string> files = WriteSeries(dir);
  ASSERT_EQ(files.size(), 16u);
  const std::string spacing = DicomText(files[0], 0x0028, 0x0030);
  const std::string orientation = DicomText(files[0], 0x0020, 0x0037);
  ASSERT_FALSE(spacing.empty());
  ASSERT_EQ(orientation.substr(0, 6), "1\\0\\0\\") << orientation;
  const std::string saved = Slurp(files[4]);
  // 0, -1 and NaN were read as 1.
  for (const char* bad : { "0\\.8", "-1\\.8", "nan\\.8" })
  {
    SCOPED_TRACE(bad);
    PatchDicom(files[4], 0x0028, 0x0030, bad);
    ExpectBadInput(this->Run({ "info", dir }), "invalid PixelSpacing (0028,0030)");
  }
  // Another pixel spacing, or another orientation, on one slice: ITK stacked it silently.
  PatchDicom(files[4], 0x0028, 0x0030, spacing == ".7\\.7" ? ".6\\.6" : ".7\\.7");
  ExpectBadInput(this->Run({ "info", dir }), "different pixel spacings");
  std::ofstream(files[4], std::ios::binary | std::ios::trunc) << saved;
  // The same row and column directions, swapped: a slice of another orientation.
  std::string swapped = orientation;
  const std::size_t third = swapped.find('\\', swapped.find('\\', swapped.find('\\') + 1) + 1);
  swapped = orientation.substr(third + 1) + "\\" + orientation.substr(0, third);
  PatchDicom(files[4], 0x0020, 0x0037, swapped);
  const Result r = this->Run({ "info", dir });
  ExpectBadInput(r, "different orientations");
  EXPECT_NE(r.Err.find(fs::path(files[4]).filename().string()), std::string::npos) << r.Err;
}

TEST_F(Harden, DicomJunkFilesAreIgnoredWithAWarning)
{
  const std::string dir = this->Path("series");
  WriteSeries(dir);
  std::string junk(3000, '\0');
  for (std::size_t n = 0; n < junk.size(); ++n)
  {
    junk[n] = static_cast<char>((n * 131 + 7) % 251);
  }
  this->WriteText("series/junk.dcm", junk);
  this->WriteText("series/notes.txt", "scanned on Tuesday\n");
  const Result r = this->Run({ "info", dir });
  EXPECT_EQ(r.Code, 0) << r.Err;
  EXPECT_NE(r.Out.find("dimensions: 24 20 16\n"), std::string::npos) << r.Out;
  EXPECT_NE(r.Err.find("chainmail: warning: ignored junk.dcm"), std::string::npos) << r.Err;
  EXPECT_NE(r.Err.find("chainmail: warning: ignored notes.txt"), std::string::npos) << r.Err;
}

TEST_F(Harden, NiftiExtensionRunningIntoTheVoxelsIsRefused)
{
  const std::string ct = this->Path("ct.nii");
  WriteScan(MakeCTPhantom(), ct);
  const std::string good = Slurp(ct);
  float voxOffset;
  std::memcpy(&voxOffset, good.data() + 108, 4);
  ASSERT_EQ(voxOffset, 352.0f);
  // One 32-byte extension between the header and the voxels: valid.
  auto withExtension = [&](std::int32_t esize)
  {
    std::string t = good.substr(0, 352) + std::string(32, 'e') + good.substr(352);
    t[348] = 1; // the extender: extensions follow
    const float offset = 384;
    std::memcpy(&t[108], &offset, 4);
    const std::int32_t code = 4;
    std::memcpy(&t[352], &esize, 4);
    std::memcpy(&t[356], &code, 4);
    return this->WriteText("ext.nii", t);
  };
  ExpectSuccess(this->Run({ "info", withExtension(32) }));
  ExpectBadInput(this->Run({ "info", withExtension(48) }), "runs past vox_offset 384");
  ExpectBadInput(this->Run({ "info", withExtension(20) }), "not a positive multiple of 16");
}

TEST_F(Harden, VtiGeometryMustBeFinitePositiveAndNotSingular)
{
  auto vti = [&](const std::string& attributes)
  {
    std::string values;
    for (int n = 0; n < 27; ++n)
    {
      values += "1 ";
    }
    return this->WriteText("in.vti",
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" "
      "byte_order=\"LittleEndian\">\n<ImageData WholeExtent=\"0 2 0 2 0 2\" " +
        attributes +
        ">\n<Piece Extent=\"0 2 0 2 0 2\">\n<PointData><DataArray type=\"UInt8\" "
        "Name=\"Labels\" format=\"ascii\">" +
        values + "</DataArray></PointData>\n</Piece>\n</ImageData>\n</VTKFile>\n");
  };
  const std::string moves = this->Moves("1 1 1 1.2 1 1\n");
  ExpectSuccess(this->Deform(vti("Origin=\"0 0 0\" Spacing=\"1 1 1\""), moves));
  fs::remove(this->Path("out.vts"));
  const std::pair<const char*, const char*> cases[] = {
    { "Origin=\"0 0 0\" Spacing=\"nan 1 1\"", "invalid Spacing \"nan 1 1\"" }, // read as 1
    { "Spacing=\"0 1 1\"", "value 1 is 0; spacings must be positive" },
    { "Spacing=\"1 -2 1\"", "value 2 is -2" },
    { "Spacing=\"1 1 inf\"", "\"inf\" is not a finite number" },
    { "Origin=\"nan 0 0\"", "invalid Origin \"nan 0 0\"" },
    { "Spacing=\"1 1\"", "2 number(s) where it needs 3" },
    { "Direction=\"1 0 0 0 1 0 0 0 0\"", "singular Direction" },
  };
  for (const auto& c : cases)
  {
    SCOPED_TRACE(c.first);
    ExpectBadInput(this->Deform(vti(c.first), moves), c.second);
  }
}

TEST_F(Harden, PaddingInsideUncompressedAppendedBase64IsRefused)
{
  const std::string input = this->Path("b64.vts");
  {
    vtkNew<vtkXMLStructuredGridWriter> writer;
    writer->SetInputData(MakeGrid(6, 5, 4));
    writer->SetFileName(input.c_str());
    writer->SetDataModeToAppended();
    writer->EncodeAppendedDataOn();
    writer->SetCompressorTypeToNone();
    ASSERT_EQ(writer->Write(), 1);
  }
  const std::string moves = this->Moves(Move);
  ExpectSuccess(this->Deform(input, moves));
  fs::remove(this->Path("out.vts"));
  std::string text = Slurp(input);
  const std::size_t data = text.find('_', text.find("<AppendedData")) + 1;
  ASSERT_NE(data, std::string::npos);
  // '=' ending a group in the middle of the first array's stream (VTK decodes on, shifted).
  text[data + 4 * 5 + 3] = '=';
  std::ofstream(input, std::ios::binary | std::ios::trunc) << text;
  ExpectBadInput(this->Deform(input, moves), "after '=' padding, inside an array's stream");
}

TEST_F(Harden, AppendedDataOfAnUnknownOrMissingEncodingIsRefusedNotACrash)
{
  // VTK reads on through an empty base64 stream and crashes (SIGSEGV; the grid fuzzer).
  const std::string input = this->Path("enc.vts");
  {
    vtkNew<vtkXMLStructuredGridWriter> writer;
    writer->SetInputData(MakeGrid(4, 4, 4));
    writer->SetFileName(input.c_str());
    writer->SetDataModeToAppended();
    writer->EncodeAppendedDataOn();
    writer->SetCompressorTypeToNone();
    ASSERT_EQ(writer->Write(), 1);
  }
  const std::string moves = this->Moves(Move);
  ExpectSuccess(this->Deform(input, moves));
  fs::remove(this->Path("out.vts"));
  const std::string good = Slurp(input);
  const std::size_t at = good.find(" encoding=\"base64\"");
  ASSERT_NE(at, std::string::npos);
  for (const std::string& replacement : { std::string(" encoding=\"base65\""), std::string() })
  {
    SCOPED_TRACE(replacement);
    std::string text = good;
    text.replace(at, 18, replacement);
    std::ofstream(input, std::ios::binary | std::ios::trunc) << text;
    ExpectBadInput(this->Deform(input, moves), "its appended data has encoding");
  }
}

TEST_F(Harden, AShortWriteIsNeverCommittedAsWhole)
{
  // A file size limit (as a full disk would) cuts the writer short. ITK's MetaImage and NIfTI
  // writers report nothing, so what landed is checked: exit 1 naming it, the old file stays.
  const std::string ct = this->Path("ct.nrrd");
  WriteScan(MakeCTPhantom(), ct);
  for (const char* name : { "o.mha", "o.nii", "o.nrrd", "o.mhd" })
  {
    SCOPED_TRACE(name);
    const std::string out = this->WriteText(name, "old output");
    const std::string command = std::string("ulimit -f 4; trap '' XFSZ; exec '") + CHAINMAIL_EXE +
      "' segment '" + ct + "' --ct-preset -o '" + out + "' 2>'" + this->Path("err.txt") + "'";
    const int status = std::system(("/bin/sh -c \"" + command + "\"").c_str());
    ASSERT_TRUE(WIFEXITED(status)) << status;
    EXPECT_EQ(WEXITSTATUS(status), 1);
    EXPECT_EQ(Slurp(out), "old output");
    const std::string err = Slurp(this->Path("err.txt"));
    EXPECT_NE(err.find(name), std::string::npos) << err;
    EXPECT_EQ(Leftovers(this->Dir), std::vector<std::string>{});
  }
}

TEST_F(Harden, MetaImageListShorterThanItsSlicesIsRefused)
{
  // MetaIO reads the files the LIST names and leaves the other slices uninitialised.
  this->WriteText("slice0.raw", std::string(32, '\1'));
  this->WriteText("slice1.raw", std::string(32, '\2'));
  for (const char* list : { "LIST 2D", "LIST" })
  {
    SCOPED_TRACE(list);
    const std::string scan = this->WriteText("list.mhd",
      std::string("ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementType = MET_SHORT\n"
                  "ElementDataFile = ") +
        list + "\nslice0.raw\n");
    ExpectError(
      this->Run({ "info", scan }), 1, "the LIST names 1 file where the image has 4 slices");
    const Result r =
      this->Run({ "deform", scan, "-o", this->Path("out.vts"), "--moves", this->Moves(Move) });
    ExpectBadInput(r, "the LIST names 1 file where the image has 4 slices");
    EXPECT_FALSE(fs::exists(this->Path("out.vts")));
  }
  // As many files as slices is read.
  this->WriteText("slice2.raw", std::string(32, '\3'));
  this->WriteText("slice3.raw", std::string(32, '\4'));
  const std::string whole = this->WriteText("whole.mhd",
    "ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementType = MET_SHORT\n"
    "ElementDataFile = LIST 2D\nslice0.raw\nslice1.raw\nslice2.raw\nslice3.raw\n");
  const Result r = this->Run({ "info", whole });
  EXPECT_EQ(r.Code, 0) << r.Err;
  EXPECT_NE(r.Out.find("dimensions: 4 4 4\n"), std::string::npos) << r.Out;
}

TEST_F(Harden, MetaImageNamingItselfAsItsDataFileIsRefused)
{
  const std::string header = "ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\n"
                             "ElementType = MET_UCHAR\nElementDataFile = ";
  for (const char* name : { "self.mhd", "./self.mhd" })
  {
    SCOPED_TRACE(name);
    // Long enough that the header text would pass for the voxels.
    const std::string scan = this->WriteText("self.mhd", header + name + "\n");
    ExpectBadInput(this->Run({ "info", scan }), "names itself as its ElementDataFile");
  }
}

TEST_F(Harden, NrrdSpaceDirectionsOfAbsurdLengthAreRefused)
{
  // ITK read lengths whose square overflows (1e155 and up) as spacing 1.
  const std::pair<const char*, const char*> cases[] = { { "1e155", "1e+155" },
    { "1e300", "1e+300" }, { "1e10", "1e+10" }, { "0", "0" } };
  for (const auto& c : cases)
  {
    SCOPED_TRACE(c.first);
    const std::string scan = this->WriteText("dir.nhdr",
      std::string("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nspace: RAS\n"
                  "space directions: (0,1,0) (") +
        c.first + ",0,0) (0,0,1)\nencoding: raw\ndata file: dir.raw\n");
    this->WriteText("dir.raw", std::string(8, '\1'));
    ExpectBadInput(this->Run({ "info", scan }),
      std::string("absurd space directions field \"(0,1,0) (") + c.first +
        ",0,0) (0,0,1)\": vector 2 has length " + c.second);
  }
}

TEST_F(Harden, DicomSlicePositionsBeyondTheOriginRangeAreRefusedNotFatal)
{
  // ITK's series reader asserted (vnl_matrix::assert_finite, abort) on slices 1e300 apart.
  const std::string dir = this->Path("series");
  const std::vector<std::string> files = WriteSeries(dir);
  ASSERT_EQ(files.size(), 16u);
  const std::string tag("\x20\x00\x32\x00", 4);
  for (std::size_t n = 0; n < files.size(); ++n)
  {
    std::string bytes = Slurp(files[n]);
    const std::size_t at = bytes.find(tag);
    ASSERT_NE(at, std::string::npos) << files[n];
    // Explicit VR: "DS" and a 2-byte length; implicit VR: a 4-byte length (< 64 KiB here).
    const std::size_t len = bytes.compare(at + 4, 2, "DS") == 0 ? at + 6 : at + 4;
    const std::size_t length = static_cast<unsigned char>(bytes[len]) |
      (static_cast<std::size_t>(static_cast<unsigned char>(bytes[len + 1])) << 8);
    std::string value = "0\\0\\" + std::to_string(n) + "e300";
    value.resize((value.size() + 1) / 2 * 2, ' '); // DICOM values have even lengths
    bytes.replace(at + 8, length, value);
    bytes[len] = static_cast<char>(value.size());
    bytes[len + 1] = 0;
    std::ofstream(files[n], std::ios::binary | std::ios::trunc) << bytes;
  }
  ExpectBadInput(this->Run({ "info", dir }),
    "absurd position (ImagePositionPatient (0020,0032)): " +
      fs::path(files[1]).filename().string() + " has 1e+300 along axis 2");
}
