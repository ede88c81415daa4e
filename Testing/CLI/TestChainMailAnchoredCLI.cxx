// End-to-end tests of anchored tissues in the chainmail tool (issue 14): --pin-labels on grids
// and scans, a pin image for scan inputs, " pinned=N" in --stats, and every bad case.
#include "ChainMailCLIFixture.h"
#include "ChainMailScanPhantom.h"

#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkIntArray.h"
#include "vtkPointData.h"
#include "vtkUnsignedCharArray.h"

#include <regex>

using namespace chainmail_cli;
using namespace chainmail_test;

namespace
{
// The pinned count of a --stats line, -1 if there is none.
long PinnedOf(const std::string& stats)
{
  std::smatch m;
  return std::regex_search(stats, m, std::regex(" pinned=(\\d+)\\n$")) ? std::stol(m[1].str()) : -1;
}

// Every element of `label` (or, with label < 0, every element) kept its rest position.
long MovedWithLabel(vtkStructuredGrid* out, int label)
{
  vtkDataArray* labels = out->GetPointData()->GetArray("Label");
  vtkDataArray* d = out->GetPointData()->GetArray("Displacement");
  long moved = 0;
  for (vtkIdType id = 0; id < out->GetNumberOfPoints(); ++id)
  {
    double v[3];
    d->GetTuple(id, v);
    moved += labels->GetComponent(id, 0) == label && (v[0] != 0 || v[1] != 0 || v[2] != 0);
  }
  return moved;
}

class AnchoredCLI : public CLI
{
protected:
  // A 6x6x6 unit grid: label 2 ("bone") on the k = 0 layer, 1 above; a "Fixed" array pins
  // element (0, 0, 3).
  std::string LayeredGrid() const
  {
    auto grid = MakeGrid(6, 6, 6);
    vtkNew<vtkIntArray> labels;
    labels->SetName("Label");
    vtkNew<vtkUnsignedCharArray> fixed;
    fixed->SetName("Fixed");
    for (vtkIdType id = 0; id < 216; ++id)
    {
      labels->InsertNextValue(id < 36 ? 2 : 1);
      fixed->InsertNextValue(id == Id(grid, 0, 0, 3) ? 1 : 0);
    }
    grid->GetPointData()->AddArray(labels);
    grid->GetPointData()->AddArray(fixed);
    return this->WriteGrid(grid, "layered.vts");
  }
  std::string Pull() const { return this->Moves("3 3 5 3 3 40\n"); }
  std::string CT() const
  {
    WriteScan(MakeCTPhantom(), this->Path("ct.nrrd"));
    return this->Path("ct.nrrd");
  }
  std::string CTLabels() const
  {
    WriteScan(PhantomLabels(MakeCTPhantom()), this->Path("labels.nrrd"));
    return this->Path("labels.nrrd");
  }
  std::string Table(const std::string& name) const
  {
    return std::string(CHAINMAIL_SOURCE_DIR) + "/Data/tissues/" + name;
  }
};
}

TEST_F(AnchoredCLI, PinLabelsOnAGridHoldTheTissueDown)
{
  const std::string grid = this->LayeredGrid();
  // Free: the pull lifts the whole object.
  Result r = this->Deform(grid, this->Pull(), { "--labels", "Label", "--stats" });
  ExpectSuccess(r);
  EXPECT_EQ(0, PinnedOf(r.Out)) << r.Out;
  EXPECT_GT(MovedWithLabel(this->ReadOutput(), 2), 0);

  // Anchored without a table (the uniform limits per label) and with one.
  const std::string table = this->WriteText("t.json",
    R"({"tissues": [{"label": 1}, {"label": 2, "compression": 1, "stretch": 1, "shear": 0}]})");
  for (const std::vector<std::string>& extra :
    { std::vector<std::string>{ "--labels", "Label", "--pin-labels", "2", "--stats" },
      std::vector<std::string>{
        "--labels", "Label", "--tissues", table, "--pin-labels", "2", "--stats" } })
  {
    r = this->Deform(grid, this->Pull(), extra);
    ExpectSuccess(r);
    EXPECT_EQ(36, PinnedOf(r.Out)) << r.Out;
    vtkSmartPointer<vtkStructuredGrid> out = this->ReadOutput();
    EXPECT_EQ(0, MovedWithLabel(out, 2));
    double top[3];
    out->GetPoint(Id(out, 3, 3, 5), top);
    EXPECT_GT(top[2], 5.5);              // the pulled element moved
    EXPECT_LE(top[2], 5.0 * 1.2 + 1e-6); // as far as 5 links stretch, no further
  }

  // With the pinned array: the union.
  r = this->Deform(grid, this->Moves("5 5 4 -20 -20 4\n"),
    { "--labels", "Label", "--pin-labels", "2", "--pinned", "Fixed", "--stats" });
  ExpectSuccess(r);
  EXPECT_EQ(37, PinnedOf(r.Out)) << r.Out;
  vtkSmartPointer<vtkStructuredGrid> out = this->ReadOutput();
  double d[3];
  out->GetPointData()->GetArray("Displacement")->GetTuple(Id(out, 0, 0, 3), d);
  EXPECT_EQ(0.0, d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);

  // The table's own key does the same.
  const std::string anchored =
    this->WriteText("a.json", R"({"tissues": [{"label": 1}, {"label": 2, "anchored": true}]})");
  r = this->Deform(grid, this->Pull(), { "--labels", "Label", "--tissues", anchored, "--stats" });
  ExpectSuccess(r);
  EXPECT_EQ(36, PinnedOf(r.Out)) << r.Out;
  EXPECT_EQ(0, MovedWithLabel(this->ReadOutput(), 2));
}

TEST_F(AnchoredCLI, BadPinLabelsAreOneLineErrors)
{
  const std::string grid = this->LayeredGrid();
  const std::string moves = this->Pull();
  // Not labels at all: usage errors (exit 2); labels the grid or table lacks: bad input (1).
  for (const char* bad : { "2,x", "0", "-2", "2,", "1.5", "2 " })
  {
    this->ExpectUsageError(
      this->Deform(grid, moves, { "--labels", "Label", "--pin-labels", bad }), "is not a label");
  }
  this->ExpectUsageError(
    this->Deform(grid, moves, { "--labels", "Label", "--pin-labels", "99999999999" }),
    "label \"99999999999\" is too large (labels go up to 2147483647)");
  this->ExpectBadInput(this->Deform(grid, moves, { "--labels", "Label", "--pin-labels", "1,9" }),
    "--pin-labels \"1,9\": no element has label 9");
  const std::string table = this->WriteText("t.json", R"({"tissues": [{"label": 1}]})");
  this->ExpectBadInput(
    this->Deform(grid, moves, { "--labels", "Label", "--tissues", table, "--pin-labels", "2" }),
    "label 2 is not in the tissue table");
  this->ExpectUsageError(this->Deform(grid, moves, { "--labels", "Label", "--pin-labels", "" }),
    "--pin-labels: empty value");
  this->ExpectUsageError(
    this->Deform(grid, moves, { "--pin-labels", "2" }), "--pin-labels needs --labels");
  const std::string wrong =
    this->WriteText("w.json", R"({"tissues": [{"label": 1}, {"label": 2, "anchored": "yes"}]})");
  this->ExpectBadInput(this->Deform(grid, moves, { "--labels", "Label", "--tissues", wrong }),
    "tissue 2: anchored must be true or false");
  ExpectError(
    this->Deform(grid, moves, { "--labels", "Label", "--pin-labels" }), 2, "--pin-labels");

  // A misspelt key runs (tables of later versions stay readable) but is reported.
  const std::string typo =
    this->WriteText("typo.json", R"({"tissues": [{"label": 1}, {"label": 2, "anchor": true}]})");
  const auto r = this->Deform(grid, moves, { "--labels", "Label", "--tissues", typo });
  EXPECT_EQ(0, r.Code) << r.Err;
  EXPECT_EQ(0u, r.Err.find("chainmail: warning: tissue table ")) << r.Err;
  EXPECT_NE(std::string::npos, r.Err.find("tissue 2: unknown key \"anchor\" ignored\n")) << r.Err;
}

TEST_F(AnchoredCLI, ScanPinLabelsAndPinImage)
{
  const std::string ct = this->CT();
  const std::string labels = this->CTLabels();
  // Soft tissue next to the bone rod through the centre, pulled far along +x.
  const std::string moves = this->Moves("14 10 8 40 14 14\n");
  const std::vector<std::string> base = { "--labels", labels, "--tissues", this->Table("ct.json"),
    "--stats" };
  Result r = this->Deform(ct, moves, base);
  ExpectSuccess(r);
  vtkSmartPointer<vtkStructuredGrid> out = this->ReadOutput();
  long bone = 0;
  for (vtkIdType id = 0; id < out->GetNumberOfPoints(); ++id)
  {
    bone += out->GetPointData()->GetArray("Label")->GetComponent(id, 0) == 3;
  }
  ASSERT_GT(bone, 10);
  EXPECT_EQ(bone, PinnedOf(r.Out)) << r.Out; // ct.json anchors its bone
  EXPECT_EQ(0, MovedWithLabel(out, 3));

  // The same with the bone free in the table, anchored by --pin-labels instead.
  std::string free = Slurp(this->Table("ct.json"));
  const std::string key = ",\n   \"anchored\": true";
  ASSERT_NE(free.find(key), std::string::npos);
  free.erase(free.find(key), key.size());
  const std::string freeTable = this->WriteText("ct_free.json", free);
  r = this->Deform(ct, moves, { "--labels", labels, "--tissues", freeTable, "--stats" });
  ExpectSuccess(r);
  EXPECT_EQ(0, PinnedOf(r.Out)) << r.Out;
  EXPECT_GT(MovedWithLabel(this->ReadOutput(), 3), 0); // free bone follows the pull
  r = this->Deform(
    ct, moves, { "--labels", labels, "--tissues", freeTable, "--pin-labels", "3", "--stats" });
  ExpectSuccess(r);
  EXPECT_EQ(bone, PinnedOf(r.Out)) << r.Out;
  EXPECT_EQ(0, MovedWithLabel(this->ReadOutput(), 3));

  // A pin image on the scan's geometry: its non-zero voxels (the fat's) are the pins, with
  // --stride gathered like the scan, in union with the table's anchored bone.
  vtkSmartPointer<vtkImageData> pins = PhantomLabels(MakeCTPhantom());
  vtkDataArray* values = pins->GetPointData()->GetScalars();
  for (vtkIdType v = 0; v < values->GetNumberOfTuples(); ++v)
  {
    values->SetComponent(v, 0, values->GetComponent(v, 0) == 1 ? 7 : 0);
  }
  WriteScan(pins, this->Path("pins.nii.gz"));
  for (const std::string& table : { freeTable, this->Table("ct.json") })
  {
    r = this->Deform(ct, this->Moves("7 5 4 40 14 14\n"),
      { "--labels", labels, "--tissues", table, "--pinned", this->Path("pins.nii.gz"), "--stride",
        "2", "--stats" });
    ExpectSuccess(r);
    out = this->ReadOutput();
    long fat = 0, boneStrided = 0;
    for (vtkIdType id = 0; id < out->GetNumberOfPoints(); ++id)
    {
      const double label = out->GetPointData()->GetArray("Label")->GetComponent(id, 0);
      fat += label == 1;
      boneStrided += label == 3;
    }
    ASSERT_GT(fat, 0);
    EXPECT_EQ(fat + (table == freeTable ? 0 : boneStrided), PinnedOf(r.Out)) << r.Out;
    EXPECT_EQ(0, MovedWithLabel(out, 1));
    ASSERT_NE(nullptr, out->GetPointData()->GetArray("Pinned"));
  }

  // A pin image of another geometry, of float voxels, missing, or not named at all.
  fs::remove(this->Path("out.vts"));
  pins->SetOrigin(-9.5, 5, 2);
  WriteScan(pins, this->Path("shifted.nrrd"));
  std::vector<std::string> args = base;
  args.insert(args.end(), { "--pinned", this->Path("shifted.nrrd") });
  this->ExpectBadInput(
    this->Deform(ct, moves, args), "the pin image does not match the scan: its origin -9.5,5,2");
  WriteScan(MakeRamp(VTK_FLOAT), this->Path("float.nrrd"));
  args.back() = this->Path("float.nrrd");
  this->ExpectBadInput(this->Deform(ct, moves, args), "values must be integers");
  args.back() = this->Path("none.nrrd");
  this->ExpectBadInput(this->Deform(ct, moves, args), "none.nrrd");
  args.back() = "";
  this->ExpectUsageError(this->Deform(ct, moves, args), "--pinned: empty value");
  // --pin-labels on a scan: labels absent from the map, or no map.
  args = base;
  args.insert(args.end(), { "--pin-labels", "5" });
  this->ExpectBadInput(this->Deform(ct, moves, args), "no element has label 5");
  this->ExpectUsageError(this->Deform(ct, moves, { "--pin-labels", "3" }), "needs --labels");
}

TEST_F(AnchoredCLI, GrabbingAPinnedElementIsOneWarning)
{
  // Moves of anchored elements change nothing; the tool says so once (naming the first line),
  // then counts them, instead of succeeding silently.
  const std::string grid = this->LayeredGrid();
  Result r = this->Deform(grid, this->Moves("1 1 0 1 1 -5\n3 3 5 3 3 6\n2 2 0 2 2 -5\n"),
    { "--labels", "Label", "--pin-labels", "2", "--stats" });
  EXPECT_EQ(r.Code, 0) << r.Err;
  EXPECT_NE(r.Err.find("chainmail: warning: "), std::string::npos) << r.Err;
  EXPECT_NE(r.Err.find(":1: element (1, 1, 0) is pinned"), std::string::npos) << r.Err;
  EXPECT_NE(r.Err.find("2 moves grabbed pinned elements"), std::string::npos) << r.Err;
  EXPECT_EQ(r.Err.find("(2, 2, 0)"), std::string::npos) << "warned twice: " << r.Err;
  EXPECT_EQ(0, MovedWithLabel(this->ReadOutput(), 2));

  // A free grab warns nothing.
  r = this->Deform(grid, this->Pull(), { "--labels", "Label", "--pin-labels", "2" });
  ExpectSuccess(r);
  EXPECT_EQ(r.Err.find("pinned"), std::string::npos) << r.Err;
}
