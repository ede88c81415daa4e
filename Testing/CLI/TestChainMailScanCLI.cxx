// End-to-end tests of the chainmail tool on scans: info, segment, and deform with scan inputs,
// on synthetic CT phantoms written in every format and on the real MR scans Debian ships.
#include "ChainMailCLIFixture.h"
#include "ChainMailScanPhantom.h"

#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkPointData.h"

#include <regex>

using namespace chainmail_cli;
using namespace chainmail_test;

namespace
{
const std::string KmeansDir = "/usr/share/doc/insighttoolkit5-examples/examples/Data";
const std::string MricronDir = "/usr/share/mricron/templates";

bool Exists(const std::string& path)
{
  return fs::exists(path);
}

long CountOf(vtkDataArray* a, double value)
{
  long n = 0;
  for (vtkIdType p = 0; p < a->GetNumberOfTuples(); ++p)
  {
    n += a->GetComponent(p, 0) == value;
  }
  return n;
}

class ScanCLI : public CLI
{
protected:
  // The CT phantom (and its CT-preset labels) in `name`'s format.
  std::string CT(const std::string& name) const
  {
    const std::string path = this->Path(name);
    WriteScan(MakeCTPhantom(), path);
    return path;
  }
  std::string Labels(const std::string& name) const
  {
    const std::string path = this->Path(name);
    WriteScan(PhantomLabels(MakeCTPhantom()), path);
    return path;
  }
  std::string Table(const std::string& name) const
  {
    return std::string(CHAINMAIL_SOURCE_DIR) + "/Data/tissues/" + name;
  }
  // A move of the phantom's grid element (i, j, k) by a small step.
  std::string PhantomMove(int i, int j, int k) const
  {
    return this->Moves(
      std::to_string(i) + " " + std::to_string(j) + " " + std::to_string(k) + " 0.5 13.5 14\n");
  }
};

const std::regex ScanStats("moves=1 moved=\\d+ total_ms=[0-9.]+ mean_ms=[0-9.]+ max_ms=[0-9.]+ "
                           "build_ms=[0-9.]+ pinned=\\d+\\n");
}

TEST_F(ScanCLI, InfoDescribesEveryFormat)
{
  for (const char* name : { "a.nrrd", "b.nhdr", "c.mha", "d.mhd", "e.nii", "f.nii.gz", "g.dcm" })
  {
    SCOPED_TRACE(name);
    const Result r = this->Run({ "info", this->CT(name) });
    ExpectSuccess(r);
    EXPECT_NE(r.Out.find("dimensions: 24 20 16\n"), std::string::npos) << r.Out;
    EXPECT_NE(r.Out.find("spacing: 0.8 0.9 1.5\n"), std::string::npos) << r.Out;
    EXPECT_NE(r.Out.find("origin: -10 5 2\n"), std::string::npos) << r.Out;
    EXPECT_NE(r.Out.find("direction: 1 0 0 0 1 0 0 0 1\n"), std::string::npos) << r.Out;
    EXPECT_NE(r.Out.find("voxel type: short\n"), std::string::npos) << r.Out;
    EXPECT_NE(r.Out.find("value range: -1000 700\n"), std::string::npos) << r.Out;
  }
  EXPECT_NE(
    this->Run({ "info", this->Path("g.dcm") }).Out.find("format: DICOM series"), std::string::npos);
  EXPECT_NE(
    this->Run({ "info", this->Path("f.nii.gz") }).Out.find("format: NIfTI\n"), std::string::npos);
}

TEST_F(ScanCLI, InfoCountsLabels)
{
  vtkSmartPointer<vtkImageData> labels = PhantomLabels(MakeCTPhantom());
  const Result r = this->Run({ "info", this->CT("ct.nrrd"), "--labels", this->Labels("l.nrrd") });
  ExpectSuccess(r);
  EXPECT_NE(r.Out.find("labels geometry: same as the scan\n"), std::string::npos) << r.Out;
  EXPECT_NE(r.Out.find("label values: 4\n"), std::string::npos) << r.Out;
  for (int value = 0; value <= 3; ++value)
  {
    const std::string line = "label " + std::to_string(value) + ": " +
      std::to_string(CountOf(labels->GetPointData()->GetScalars(), value)) + " voxels\n";
    EXPECT_NE(r.Out.find(line), std::string::npos) << line << r.Out;
  }
}

TEST_F(ScanCLI, InfoListsDICOMSeries)
{
  const std::string dir = this->Path("study.dcm");
  WriteScan(MakeCTPhantom(), dir, "A", "first");
  PhantomGeometry small;
  small.Dims[2] = 5;
  WriteScan(MakeCTPhantom(small), dir, "B", "second");
  const Result list = this->Run({ "info", dir });
  ExpectSuccess(list);
  EXPECT_NE(list.Out.find("series: 2\n"), std::string::npos) << list.Out;
  EXPECT_NE(list.Out.find("files, CT, first)"), std::string::npos) << list.Out;
  EXPECT_NE(list.Out.find("pick a series with --series"), std::string::npos) << list.Out;
  const Result one = this->Run({ "info", dir, "--series",
    list.Out.find("series 1: ") < list.Out.find("second") &&
        list.Out.find("series 0: ") < list.Out.find("first")
      ? "1"
      : "0" });
  ExpectSuccess(one);
  EXPECT_NE(one.Out.find("dimensions: 24 20 5\n"), std::string::npos) << one.Out;
}

TEST_F(ScanCLI, SegmentWritesTheLabelMapInTheOutputsFormat)
{
  const std::string ct = this->CT("ct.mha");
  vtkSmartPointer<vtkImageData> expected = PhantomLabels(MakeCTPhantom());
  for (const char* name : { "preset.nii.gz", "preset.nrrd", "preset.mhd" })
  {
    const Result r = this->Run({ "segment", ct, "-o", this->Path(name), "--ct-preset" });
    ExpectSuccess(r);
    EXPECT_EQ(r.Out, "");
    vtkSmartPointer<vtkImageData> labels = ReadScan(this->Path(name));
    ASSERT_NE(labels, nullptr);
    for (int value = 0; value <= 3; ++value)
    {
      EXPECT_EQ(CountOf(labels->GetPointData()->GetScalars(), value),
        CountOf(expected->GetPointData()->GetScalars(), value));
    }
  }
  // Threshold rules: later rules win.
  ExpectSuccess(this->Run({ "segment", ct, "-o", this->Path("t.nrrd"), "--threshold", "-500,2000,1",
    "--threshold", "0,100,2" }));
  vtkSmartPointer<vtkImageData> t = ReadScan(this->Path("t.nrrd"));
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(CountOf(t->GetPointData()->GetScalars(), 2),
    CountOf(expected->GetPointData()->GetScalars(), 2));
  // Otsu and region growing run and label something.
  ExpectSuccess(
    this->Run({ "segment", ct, "-o", this->Path("o.nrrd"), "--otsu", "2", "--fill-holes" }));
  ExpectSuccess(this->Run(
    { "segment", ct, "-o", this->Path("s.nrrd"), "--seed", "12,4,8,-50,100", "--largest" }));
  vtkSmartPointer<vtkImageData> grown = ReadScan(this->Path("s.nrrd"));
  ASSERT_NE(grown, nullptr);
  EXPECT_EQ(CountOf(grown->GetPointData()->GetScalars(), 1),
    CountOf(expected->GetPointData()->GetScalars(), 2));
  ExpectSuccess(this->Run({ "segment", ct, "-o", this->Path("c.nrrd"), "--seed-confidence",
    "12,4,8,2.5", "--smooth", "0.5" }));
}

TEST_F(ScanCLI, SegmentRejectsBadOptions)
{
  const std::string ct = this->CT("ct.nrrd");
  const std::string out = this->Path("out.nrrd");
  // Exit 1 for what needs the scan to judge, 2 (usage) for the command line's own mistakes.
  auto expectBad = [&](const std::vector<std::string>& args, const std::string& phrase, int code)
  {
    std::vector<std::string> all{ "segment", ct, "-o", out };
    all.insert(all.end(), args.begin(), args.end());
    ExpectError(this->Run(all), code, phrase);
    EXPECT_FALSE(Exists(out));
  };
  expectBad({}, "choose a segmentation method", 2);
  expectBad({ "--ct-preset", "--otsu", "2" }, "choose one segmentation method", 2);
  expectBad({ "--threshold", "5,2,1" }, "lo must be less than hi", 2);
  expectBad({ "--threshold", "1,2,0" }, "label must be an integer in 1..65535", 2);
  expectBad({ "--threshold", "1,2" }, "--threshold", 2);
  expectBad({ "--otsu", "0" }, "--otsu", 2);
  expectBad({ "--seed", "100,0,0,0,10" }, "outside the image of 24x20x16", 1);
  expectBad({ "--seed", "1.5,0,0,0,10" }, "voxel indices", 2);
  expectBad({ "--seed-confidence", "1,1,1,0" }, "the multiplier must be positive", 2);
  expectBad({ "--otsu", "2", "--smooth", "-1" }, "sigma must be >= 0", 2);
  // A usage error is found before the scan is looked at.
  ExpectError(this->Run({ "segment", this->Path("missing.nrrd"), "-o", out, "--otsu", "99" }), 2,
    "at most 32 thresholds");
  ExpectError(this->Run({ "segment", ct, "-o", this->Path("out.png"), "--ct-preset" }), 1,
    "unsupported type");
  ExpectError(this->Run({ "segment", this->Path("missing.nrrd"), "-o", out, "--ct-preset" }), 1,
    "does not exist");
  EXPECT_FALSE(Exists(out));
}

TEST_F(ScanCLI, DeformBuildsTheGridFromScanAndLabels)
{
  const std::string ct = this->CT("ct.nrrd");
  const std::string labels = this->Labels("labels.nii.gz");
  // Element (6, 4, 3) of the grid of voxels 2, 4, ... is voxel (14, 10, 7): soft tissue.
  // ct.json's limits with its bone free (the shipped table anchors it, which would stop
  // this move short of its target next to the rod).
  std::string table = Slurp(this->Table("ct.json"));
  const std::string key = ",\n   \"anchored\": true";
  ASSERT_NE(table.find(key), std::string::npos);
  table.erase(table.find(key), key.size());
  const Result r = this->Deform(ct, this->Moves("6 4 3 2 14 13\n"),
    { "--labels", labels, "--tissues", this->WriteText("ct_free.json", table), "--stride", "2",
      "--crop", "2,21,2,17,1,14", "--stats" });
  ExpectSuccess(r);
  EXPECT_TRUE(std::regex_match(r.Out, ScanStats)) << r.Out;
  vtkSmartPointer<vtkStructuredGrid> grid = this->ReadOutput();
  int dims[3];
  grid->GetDimensions(dims);
  EXPECT_EQ(dims[0], 10);
  EXPECT_EQ(dims[1], 8);
  EXPECT_EQ(dims[2], 7);
  vtkDataArray* label = grid->GetPointData()->GetArray("Label");
  vtkDataArray* intensity = grid->GetPointData()->GetArray("Intensity");
  ASSERT_TRUE(label && intensity);
  ASSERT_NE(grid->GetPointData()->GetArray("Displacement"), nullptr);
  vtkSmartPointer<vtkImageData> phantom = MakeCTPhantom();
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i)
      {
        int voxel[3] = { 2 + 2 * i, 2 + 2 * j, 1 + 2 * k };
        const vtkIdType v = phantom->ComputePointId(voxel);
        const double hu = phantom->GetPointData()->GetScalars()->GetComponent(v, 0);
        ASSERT_EQ(intensity->GetComponent(Id(grid, i, j, k), 0), hu);
        ASSERT_EQ(label->GetComponent(Id(grid, i, j, k), 0),
          hu < -400    ? 0
            : hu < -30 ? 1
            : hu < 300 ? 2
                       : 3);
      }
  double grabbed[3];
  grid->GetPoint(Id(grid, 6, 4, 3), grabbed);
  EXPECT_NEAR(grabbed[0], 2, 1e-5);
  EXPECT_NEAR(grabbed[1], 14, 1e-5);
  EXPECT_NEAR(grabbed[2], 13, 1e-5);
}

TEST_F(ScanCLI, DeformTakesADICOMSeries)
{
  // A soft-tissue element (ct.json anchors the bone rod along the middle).
  const std::string dicom = this->CT("ct.dcm");
  const Result r = this->Deform(dicom, this->Moves("17 10 8 0 14.5 14.5\n"),
    { "--labels", this->Labels("l.mha"), "--tissues", this->Table("ct.json"), "--stats" });
  ExpectSuccess(r);
  EXPECT_TRUE(std::regex_match(r.Out, ScanStats)) << r.Out;
  int dims[3];
  this->ReadOutput()->GetDimensions(dims);
  EXPECT_EQ(dims[0] * dims[1] * dims[2], 24 * 20 * 16);
}

TEST_F(ScanCLI, DeformResamplesLabelsOnlyWhenAsked)
{
  const std::string ct = this->CT("ct.nrrd");
  vtkSmartPointer<vtkImageData> labels = PhantomLabels(MakeCTPhantom());
  labels->SetOrigin(-9.5, 5, 2);
  WriteScan(labels, this->Path("shifted.nrrd"));
  const std::string moves = this->Moves("12 10 8 -0.4 14.5 14.5\n");
  this->ExpectBadInput(this->Deform(ct, moves, { "--labels", this->Path("shifted.nrrd") }),
    "label map does not match the scan: its origin -9.5,5,2 differs from -10,5,2");
  ExpectSuccess(
    this->Deform(ct, moves, { "--labels", this->Path("shifted.nrrd"), "--resample-labels" }));
}

TEST_F(ScanCLI, DeformRejectsBadScans)
{
  const std::string moves = this->Moves("1 1 1 0 0 0\n");
  auto bad =
    [&](const std::string& input, const std::vector<std::string>& extra, const std::string& phrase)
  {
    SCOPED_TRACE(input);
    const Result r = this->Deform(input, moves, extra);
    this->ExpectBadInput(r, phrase);
    // Library decoration (ITK's "ITK ERROR: NrrdImageIO(0x55...): ", VTK's "ERROR: In ...")
    // is removed where the message enters; the tool's OneLine only formats.
    EXPECT_EQ(r.Err.find("(0x"), std::string::npos) << r.Err;
    EXPECT_EQ(r.Err.find("ERROR"), std::string::npos) << r.Err;
  };
  // Mistakes of the command line alone: usage errors (exit 2), found before the scan is read.
  auto usage =
    [&](const std::string& input, const std::vector<std::string>& extra, const std::string& phrase)
  {
    SCOPED_TRACE(input);
    this->ExpectUsageError(this->Deform(input, moves, extra), phrase);
  };
  bad(this->Path("missing.nii.gz"), {}, "does not exist");
  for (const char* name : { "t.nrrd", "t.mha", "t.nii", "t.nii.gz" })
  {
    const std::string path = this->CT(name);
    Truncate(path, FileSize(path) / 2);
    bad(path, {}, "");
  }
  fs::create_directory(this->Path("empty"));
  bad(this->Path("empty"), {}, "is an empty directory");
  fs::create_directory(this->Path("notes"));
  this->WriteText("notes/readme.txt", "not DICOM");
  bad(this->Path("notes"), {}, "none of them DICOM");
  const std::string cut = this->CT("cut.dcm");
  Truncate(cut + "/IM0003.dcm", FileSize(cut + "/IM0003.dcm") - 100);
  bad(cut, {}, "truncated or corrupt DICOM file: IM0003.dcm");

  this->WriteText("flat.mha",
    "ObjectType = Image\nNDims = 2\nDimSize = 4 3\nElementType = "
    "MET_UCHAR\nElementDataFile = LOCAL\n" +
      std::string(12, '\1'));
  bad(this->Path("flat.mha"), {}, "is a 2D image (4x3x1); deform needs a 3D volume");
  this->WriteText("time.mha",
    "ObjectType = Image\nNDims = 4\nDimSize = 2 2 2 3\n"
    "ElementType = MET_UCHAR\nElementDataFile = LOCAL\n" +
      std::string(24, '\1'));
  bad(this->Path("time.mha"), {}, "is a 4D image (2x2x2x3); a 3D volume is needed");
  this->WriteText("huge.mha",
    "ObjectType = Image\nNDims = 3\nDimSize = 40000 40000 "
    "40000\nElementType = MET_SHORT\nElementDataFile = LOCAL\n" +
      std::string(64, '\0'));
  bad(this->Path("huge.mha"), {}, "needs 116.4 TiB, more than the");

  const std::string ct = this->CT("ct.nrrd");
  usage(ct, { "--stride", "0" }, "--stride \"0\": values must be >= 1");
  usage(ct, { "--stride", "1,2" }, "--stride");
  bad(ct, { "--crop", "0,30,0,5,0,5" },
    "--crop \"0,30,0,5,0,5\": crop 0..30 along axis 0 is outside the image's 0..23");
  usage(ct, { "--crop", "5,2,0,5,0,5" }, "is empty");
  usage(ct, { "--crop", "labels" }, "--crop labels needs --labels");
  bad(ct, { "--pinned", "P" }, "pin image \"P\" does not exist"); // a scan pins by image
  bad(ct, { "--labels", this->Path("missing.nrrd") }, "label map");
  usage(ct, { "--tissues", this->Table("ct.json") }, "--tissues needs --labels");
  // A label the table does not have.
  vtkSmartPointer<vtkImageData> labels = PhantomLabels(MakeCTPhantom());
  labels->GetPointData()->GetScalars()->SetComponent(0, 0, 9);
  WriteScan(labels, this->Path("nine.nrrd"));
  bad(ct, { "--labels", this->Path("nine.nrrd"), "--tissues", this->Table("ct.json") }, "9");
  // Scan-only options on a grid input.
  const std::string box = this->Box();
  bad(box, { "--stride", "2" }, "--stride applies to scan inputs");
  bad(box, { "--crop", "0,1,0,1,0,1" }, "--crop applies to scan inputs");
}

TEST_F(ScanCLI, RealMRHeadWithItsKmeansSegmentation)
{
  const std::string scan = KmeansDir + "/KmeansTest_T1UCharRaw.nii.gz";
  const std::string labels = KmeansDir + "/KmeansTest_T1KmeansPrelimSegmentation.nii.gz";
  if (!Exists(scan) || !Exists(labels))
  {
    GTEST_SKIP() << "insighttoolkit5-examples' data is missing (" << scan << ")";
  }
  const Result info = this->Run({ "info", scan, "--labels", labels });
  ExpectSuccess(info);
  EXPECT_NE(info.Out.find("dimensions: 128 128 62\n"), std::string::npos) << info.Out;
  EXPECT_NE(info.Out.find("spacing: 2 2 3\n"), std::string::npos) << info.Out;
  EXPECT_NE(info.Out.find("label values: 7\n"), std::string::npos) << info.Out;
  EXPECT_NE(info.Out.find("grid axes: image axis 0 -> grid i, image axis 1 -> grid k, image "
                          "axis 2 -> grid j (reversed)\n"),
    std::string::npos)
    << info.Out;
  // The grid's axes follow +x, +y, +z: the image's k axis (along -y) becomes j, reversed.
  const Result r = this->Deform(scan, this->Moves("32 15 32 66 60 70\n"),
    { "--labels", labels, "--tissues", this->Table("mr_head_kmeans.json"), "--stride", "2",
      "--relax", "1", "--stats" });
  ExpectSuccess(r);
  EXPECT_NE(r.Out.find("build_ms="), std::string::npos) << r.Out;
  int dims[3];
  this->ReadOutput()->GetDimensions(dims);
  EXPECT_EQ(dims[0], 64);
  EXPECT_EQ(dims[1], 31);
  EXPECT_EQ(dims[2], 64);
}

TEST_F(ScanCLI, RealColinBrainWithTheAALAtlas)
{
  const std::string scan = MricronDir + "/ch2.nii.gz";
  const std::string labels = MricronDir + "/aal.nii.gz";
  if (!Exists(scan) || !Exists(labels))
  {
    GTEST_SKIP() << "mricron-data is missing (" << scan << ")";
  }
  const Result r = this->Deform(scan, this->Moves("25 30 25 -2 -15 30\n"),
    { "--labels", labels, "--tissues", this->Table("aal_brain.json"), "--crop", "labels",
      "--stride", "3", "--stats" });
  ExpectSuccess(r);
  vtkSmartPointer<vtkStructuredGrid> grid = this->ReadOutput();
  vtkDataArray* label = grid->GetPointData()->GetArray("Label");
  ASSERT_NE(label, nullptr);
  double range[2];
  label->GetRange(range);
  EXPECT_EQ(range[0], 0);
  EXPECT_EQ(range[1], 116);
  // Segmenting the MR brain with Otsu works on the real scan too.
  ExpectSuccess(this->Run({ "segment", scan, "-o", this->Path("otsu.nii.gz"), "--otsu", "3" }));
}

TEST_F(ScanCLI, DeformWritesTheDeformedImage)
{
  // A rigid object of the voxels 2..12 along i, dragged 3 voxels along +x.
  PhantomGeometry g;
  g.Dims[0] = 20;
  g.Dims[1] = 6;
  g.Dims[2] = 5;
  g.Spacing[0] = g.Spacing[1] = g.Spacing[2] = 1.0;
  g.Origin[0] = g.Origin[1] = g.Origin[2] = 0.0;
  vtkSmartPointer<vtkImageData> ramp = MakeRamp(VTK_SHORT, g);
  WriteScan(ramp, this->Path("ramp.nrrd"));
  const Result r = this->Deform(this->Path("ramp.nrrd"), this->Moves("0 0 0 5 0 0\n"),
    { "--crop", "2,12,0,5,0,4", "--compression", "1", "--stretch", "1", "--shear", "0",
      "--deformed-image", this->Path("moved.nii.gz") });
  ExpectSuccess(r);
  vtkSmartPointer<vtkImageData> moved = ReadScan(this->Path("moved.nii.gz"));
  ASSERT_NE(moved, nullptr);
  vtkDataArray* in = ramp->GetPointData()->GetScalars();
  vtkDataArray* out = moved->GetPointData()->GetScalars();
  EXPECT_EQ(out->GetDataType(), VTK_SHORT);
  double range[2];
  in->GetRange(range);
  for (int k = 0; k < 5; ++k)
    for (int j = 0; j < 6; ++j)
      for (int i = 0; i < 20; ++i)
      {
        const vtkIdType v = i + 20 * (j + 6 * k);
        const double expected = i >= 5 && i <= 15 ? in->GetComponent(v - 3, 0)
          : i >= 2 && i <= 4                      ? range[0]
                                                  : in->GetComponent(v, 0);
        ASSERT_EQ(out->GetComponent(v, 0), expected) << i << " " << j << " " << k;
      }
  fs::remove(this->Path("out.vts"));
  this->ExpectBadInput(this->Deform(this->Path("ramp.nrrd"), this->Moves("0 0 0 5 0 0\n"),
                         { "--deformed-image", this->Path("moved.png") }),
    "--deformed-image");
  this->ExpectBadInput(this->Deform(this->Box(), this->Moves("2 1 1 2.1 1.05 1.1\n"),
                         { "--deformed-image", this->Path("x.nrrd") }),
    "--deformed-image applies to scan inputs");
}

// A segmentation that labels nothing is refused, and nothing is written.
TEST_F(ScanCLI, SegmentThatLabelsNoVoxelIsRefused)
{
  const std::string ct = this->CT("ct.nrrd");
  const std::string out = this->Path("none-labelled.nrrd");
  // The seed voxel (soft tissue) lies outside [lo, hi]; a threshold no voxel reaches.
  for (const std::vector<std::string>& method :
    { std::vector<std::string>{ "--seed", "12,4,8,5000,6000" },
      std::vector<std::string>{ "--threshold", "5000,6000,1" } })
  {
    std::vector<std::string> args{ "segment", ct, "-o", out };
    args.insert(args.end(), method.begin(), method.end());
    ExpectError(this->Run(args), 1, "the segmentation labelled no voxel");
    EXPECT_FALSE(fs::exists(out));
  }
}

// Options that would do nothing on this scan are refused, naming the option (as on .vts).
TEST_F(ScanCLI, OptionsThatDoNothingOnTheScanAreRefused)
{
  const std::string moves = this->PhantomMove(12, 4, 2);
  for (const char* name : { "ct.nii.gz", "ct.nrrd" })
  {
    const std::string ct = this->CT(name);
    this->ExpectBadInput(
      this->Deform(ct, moves, { "--series", "0" }), "--series applies to a DICOM directory");
    ExpectError(this->Run({ "info", ct, "--series", "0" }), 1, "--series applies");
    ExpectError(
      this->Run({ "segment", ct, "-o", this->Path("l.nrrd"), "--ct-preset", "--series", "0" }), 1,
      "--series applies");
    EXPECT_FALSE(fs::exists(this->Path("l.nrrd")));
    this->ExpectBadInput(
      this->Deform(ct, moves, { "--resample-labels" }), "--resample-labels applies to scan");
  }
}
