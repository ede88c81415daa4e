// Anchored tissues (issue 14): the tissue table's "anchored" key, the filter's pins as the
// union of the pinned array, the anchored tissues and the caller's mask, edits of each seen by
// the next move, and a CT-like head whose anchored skull stops a pulled scalp.
#include "ChainMailTestUtilities.h"

#include "vtkCallbackCommand.h"
#include "vtkChainMailFilter.h"
#include "vtkChainMailLattice.h"
#include "vtkChainMailTissueTable.h"
#include "vtkCommand.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkStructuredGrid.h"
#include "vtkUnsignedCharArray.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

using namespace chainmail_test;

namespace
{
using Tissue = vtkChainMailTissueTable::Tissue;

Tissue WithLimits(int label, const Limits& limits, bool anchored)
{
  Tissue t;
  t.Label = label;
  for (int a = 0; a < 3; ++a)
  {
    t.Compression[a] = limits.Compression[a];
    t.Stretch[a] = limits.Stretch[a];
    t.Shear[a] = limits.Shear[a];
  }
  t.Anchored = anchored;
  return t;
}

// A grid with a "Label" array (label 2 on a random ~15% of the elements, 1 elsewhere) and a
// "Pinned" array of zeros.
vtkSmartPointer<vtkStructuredGrid> LabelledGrid(
  const Grid& grid, std::mt19937& rng, std::vector<int>& labels)
{
  auto sg = MakeStructuredGrid(grid);
  vtkNew<vtkIntArray> array;
  array->SetName("Label");
  array->SetNumberOfTuples(grid.Size());
  labels.assign(grid.Size(), 1);
  for (long id = 0; id < grid.Size(); ++id)
  {
    labels[id] = rng() % 7 == 0 ? 2 : 1;
    array->SetValue(id, labels[id]);
  }
  sg->GetPointData()->AddArray(array);
  vtkNew<vtkUnsignedCharArray> pinned;
  pinned->SetName("Pinned");
  pinned->SetNumberOfTuples(grid.Size());
  pinned->FillValue(0);
  sg->GetPointData()->AddArray(pinned);
  return sg;
}

vtkUnsignedCharArray* PinnedOf(vtkStructuredGrid* input)
{
  return vtkUnsignedCharArray::SafeDownCast(input->GetPointData()->GetArray("Pinned"));
}

// A filter over `input` ("Label": tissue 1 free, tissue 2 anchored, both of `limits`), pinned
// also by the array `pinnedName` (nullptr: none), brought up to date.
vtkSmartPointer<vtkChainMailFilter> AnchoredFilter(
  vtkStructuredGrid* input, const Limits& limits, const char* pinnedName)
{
  vtkNew<vtkChainMailTissueTable> table;
  EXPECT_TRUE(table->SetTissue(WithLimits(1, limits, false)));
  EXPECT_TRUE(table->SetTissue(WithLimits(2, limits, true)));
  auto filter = vtkSmartPointer<vtkChainMailFilter>::New();
  filter->SetInputData(input);
  filter->SetLabelArrayName("Label");
  filter->SetTissueTable(table);
  filter->SetPinnedArrayName(pinnedName);
  filter->Update();
  EXPECT_TRUE(filter->GetLastError().empty()) << filter->GetLastError();
  return filter;
}

Vec3 Offset(std::mt19937& rng, const Grid& grid, const Vec3& from)
{
  Vec3 t;
  for (int a = 0; a < 3; ++a)
  {
    const double reach = 1.5 * grid.Dims[a] * grid.Spacing[a];
    t[a] = from[a] + std::uniform_real_distribution<double>(-reach, reach)(rng);
  }
  return t;
}
}

//------------------------------------------------------------------------------
TEST(Anchored, TissueTableKeyRoundTripsAndIsValidated)
{
  vtkNew<vtkChainMailTissueTable> table;
  ASSERT_TRUE(table->ParseJSON(R"({"tissues": [{"label": 1, "name": "scalp"},
    {"label": 3, "name": "skull", "anchored": true}, {"label": 4, "anchored": false}]})"))
    << table->GetLastError();
  EXPECT_FALSE(table->FindTissue(1)->Anchored); // the default
  EXPECT_TRUE(table->FindTissue(3)->Anchored);
  EXPECT_FALSE(table->FindTissue(4)->Anchored);

  // Written only where set, and read back the same.
  const std::string text = table->ToJSON();
  EXPECT_EQ(1u,
    [&]
    {
      size_t n = 0;
      for (size_t at = text.find("\"anchored\""); at != std::string::npos;
           at = text.find("\"anchored\"", at + 1))
      {
        ++n;
      }
      return n;
    }());
  vtkNew<vtkChainMailTissueTable> back;
  ASSERT_TRUE(back->ParseJSON(text)) << back->GetLastError();
  ASSERT_EQ(3, back->GetNumberOfTissues());
  for (int label : { 1, 3, 4 })
  {
    EXPECT_EQ(table->FindTissue(label)->Anchored, back->FindTissue(label)->Anchored) << label;
  }

  // A value that is not a boolean names the label and the key; the table stays as it was.
  for (const char* bad : { "1", "\"yes\"", "null", "[true]" })
  {
    const std::string doc =
      std::string(R"({"tissues": [{"label": 7, "name": "bone", "anchored": )") + bad + "}]}";
    EXPECT_FALSE(back->ParseJSON(doc)) << bad;
    EXPECT_NE(std::string::npos, back->GetLastError().find("tissue 7")) << back->GetLastError();
    EXPECT_NE(std::string::npos, back->GetLastError().find("anchored")) << back->GetLastError();
    EXPECT_EQ(3, back->GetNumberOfTissues());
  }
}

TEST(Anchored, ITKSnapLabelsKeepTheFlagInAComment)
{
  vtkNew<vtkChainMailTissueTable> table;
  ASSERT_TRUE(table->ParseJSON(
    R"({"tissues": [{"label": 1, "name": "scalp"}, {"label": 3, "anchored": true}]})"));
  const std::string snap = table->ToITKSnapLabels();
  EXPECT_NE(std::string::npos, snap.find("\n# ChainMail anchored: 3\n")) << snap;

  // Into a table that has the labels with other flags: the comment sets them.
  vtkNew<vtkChainMailTissueTable> other;
  ASSERT_TRUE(other->ParseJSON(
    R"({"tissues": [{"label": 1, "anchored": true}, {"label": 3, "name": "bone"}]})"));
  ASSERT_TRUE(other->ParseITKSnapLabels(snap)) << other->GetLastError();
  EXPECT_FALSE(other->FindTissue(1)->Anchored);
  EXPECT_TRUE(other->FindTissue(3)->Anchored);

  // A file ITK-SNAP wrote (no such comment) leaves the flags as they were.
  ASSERT_TRUE(other->ParseITKSnapLabels("1 255 0 0 1 1 1 \"scalp\"\n3 9 9 9 1 1 1 \"skull\"\n"));
  EXPECT_FALSE(other->FindTissue(1)->Anchored);
  EXPECT_TRUE(other->FindTissue(3)->Anchored);
  EXPECT_EQ("skull", other->FindTissue(3)->Name);

  EXPECT_FALSE(other->ParseITKSnapLabels("# ChainMail anchored: 3 x\n1 1 1 1 1 1 1 \"a\"\n"));
  EXPECT_NE(std::string::npos, other->GetLastError().find("anchored label"));

  // The comment may name only labels the file lists: a stray one is refused, flags unchanged.
  EXPECT_FALSE(other->ParseITKSnapLabels("# ChainMail anchored: 9\n1 1 1 1 1 1 1 \"a\"\n"));
  EXPECT_NE(std::string::npos, other->GetLastError().find("label 9")) << other->GetLastError();
  EXPECT_TRUE(other->FindTissue(3)->Anchored);
}

// A misspelt key would leave the tissue free: it is reported (kept for later versions);
// "_" keys are comments.
TEST(Anchored, MisspeltKeysAreReported)
{
  vtkNew<vtkChainMailTissueTable> table;
  for (const char* key : { "anchor", "Anchored", "compresion" })
  {
    const std::string doc =
      std::string(R"({"tissues": [{"label": 3, "name": "bone", ")") + key + R"(": true}]})";
    ASSERT_TRUE(table->ParseJSON(doc)) << key << table->GetLastError();
    ASSERT_EQ(1u, table->GetWarnings().size()) << key;
    EXPECT_NE(std::string::npos, table->GetWarnings()[0].find("tissue 3")) << key;
    EXPECT_NE(std::string::npos, table->GetWarnings()[0].find(std::string("\"") + key + "\""))
      << table->GetWarnings()[0];
    EXPECT_FALSE(table->FindTissue(3)->Anchored);
  }
  ASSERT_TRUE(table->ParseJSON(
    R"({"tissues": [{"label": 3, "_why": "bone is attached to the body", "anchored": true}]})"))
    << table->GetLastError();
  EXPECT_TRUE(table->GetWarnings().empty());
  EXPECT_TRUE(table->FindTissue(3)->Anchored);
}

// Pins where there is no element (label 0) hold nothing and are not counted.
TEST(Anchored, PinsOutsideTheObjectAreNotCounted)
{
  const Grid grid{ { 6, 5, 4 }, { 1, 1, 1 } };
  auto sg = MakeStructuredGrid(grid);
  vtkNew<vtkIntArray> labels;
  labels->SetName("Label");
  labels->SetNumberOfTuples(grid.Size());
  vtkNew<vtkUnsignedCharArray> pinned;
  pinned->SetName("Pinned");
  pinned->SetNumberOfTuples(grid.Size());
  pinned->FillValue(1); // everything, air included
  long inObject = 0;
  for (long id = 0; id < grid.Size(); ++id)
  {
    labels->SetValue(id, id % 3 == 0 ? 0 : 1);
    inObject += id % 3 == 0 ? 0 : 1;
  }
  sg->GetPointData()->AddArray(labels);
  sg->GetPointData()->AddArray(pinned);
  auto filter = AnchoredFilter(sg, Limits{}, "Pinned");
  EXPECT_EQ(inObject, filter->GetNumberOfPinned());

  // Anchoring label 1 pins the same elements; air is never counted.
  pinned->FillValue(0);
  pinned->Modified();
  vtkChainMailTissueTable* table = filter->GetTissueTable();
  Tissue t = *table->FindTissue(1);
  t.Anchored = true;
  ASSERT_TRUE(table->SetTissue(t));
  filter->Update();
  EXPECT_EQ(inObject, filter->GetNumberOfPinned());
}

//------------------------------------------------------------------------------
// Random drags with relaxation in between: no anchored element ever moves, every link holds,
// and pins from the array stay too.
TEST(Anchored, AnchoredElementsNeverMove)
{
  std::mt19937 rng(14);
  int blocked = 0;
  for (int trial = 0; trial < 40; ++trial)
  {
    Grid grid = RandomGrid(rng, 9);
    for (int a = 0; a < 3; ++a)
    {
      grid.Dims[a] = std::max(grid.Dims[a], 3);
    }
    const Limits limits = RandomLimits(rng);
    std::vector<int> labels;
    auto input = LabelledGrid(grid, rng, labels);
    PinnedOf(input)->SetValue(0, 1);
    auto filter = AnchoredFilter(input, limits, trial % 2 ? "Pinned" : nullptr);
    long expected = trial % 2 && labels[0] != 2 ? 1 : 0;
    for (int label : labels)
    {
      expected += label == 2;
    }
    EXPECT_EQ(expected, filter->GetNumberOfPinned());
    const std::vector<Vec3> rest = Positions(filter->GetLattice()->GetPoints());
    for (int move = 0; move < 8; ++move)
    {
      int g[3];
      long gid;
      do
      {
        for (int a = 0; a < 3; ++a)
        {
          g[a] = static_cast<int>(rng() % grid.Dims[a]);
        }
        gid = grid.Id(g[0], g[1], g[2]);
      } while (labels[gid] == 2 || (trial % 2 && gid == 0));
      const std::vector<Vec3> before = Positions(filter->GetLattice()->GetPoints());
      const Vec3 target = Offset(rng, grid, before[gid]);
      const double f = filter->MoveElement(g[0], g[1], g[2], target.data());
      ASSERT_GE(f, 0.0) << filter->GetLastError();
      blocked += f < 1.0;
      if (move % 3 == 2)
      {
        ASSERT_GE(filter->Relax(5, 1e-9, g[0], g[1], g[2]), 0);
      }
      const std::vector<Vec3> after = Positions(filter->GetLattice()->GetPoints());
      for (long id = 0; id < grid.Size(); ++id)
      {
        if (labels[id] == 2 || (trial % 2 && id == 0))
        {
          ASSERT_EQ(rest[id], after[id]) << "trial " << trial << " move " << move << " id " << id;
        }
      }
      ASSERT_LE(MaxViolation(grid, limits, after), 1e-6) << "trial " << trial;
    }
  }
  EXPECT_GT(blocked, 40); // the anchored elements stopped many of the drags
}

// A drag the anchored tissue blocks ends at the exact largest permissible step: the closed
// form with the anchored elements (and the array's) as pins, within the lattice's 0.1%.
TEST(Anchored, BlockedDragReachesTheLargestPermissibleStep)
{
  std::mt19937 rng(1414);
  int blocked = 0;
  for (int trial = 0; trial < 60; ++trial)
  {
    const Grid grid = RandomGrid(rng, 8);
    if (grid.Size() < 4)
    {
      continue;
    }
    const Limits limits = RandomLimits(rng);
    std::vector<int> labels;
    auto input = LabelledGrid(grid, rng, labels);
    vtkUnsignedCharArray* pinnedArray = PinnedOf(input);
    std::vector<char> pinned(grid.Size(), 0);
    for (long id = 0; id < grid.Size(); ++id)
    {
      const bool byArray = rng() % 20 == 0;
      pinnedArray->SetValue(id, byArray ? 1 : 0);
      pinned[id] = byArray || labels[id] == 2;
    }
    auto filter = AnchoredFilter(input, limits, "Pinned");
    for (int move = 0; move < 5; ++move)
    {
      const int g[3] = { static_cast<int>(rng() % grid.Dims[0]),
        static_cast<int>(rng() % grid.Dims[1]), static_cast<int>(rng() % grid.Dims[2]) };
      const std::vector<Vec3> before = Positions(filter->GetLattice()->GetPoints());
      const Vec3 target = Offset(rng, grid, before[grid.Id(g[0], g[1], g[2])]);
      const double tmax =
        LargestPermissibleStep(grid, limits, before, pinned, g[0], g[1], g[2], target);
      const double fraction = filter->MoveElement(g[0], g[1], g[2], target.data());
      ASSERT_GE(fraction, 0.0) << filter->GetLastError();
      ASSERT_LE(fraction, tmax + 1e-9) << "trial " << trial << " move " << move;
      ASSERT_GE(fraction, tmax - 1e-3) << "trial " << trial << " move " << move;
      blocked += fraction < 1.0;
      const std::vector<Vec3> after = Positions(filter->GetLattice()->GetPoints());
      for (long id = 0; id < grid.Size(); ++id)
      {
        if (pinned[id])
        {
          ASSERT_EQ(before[id], after[id]);
        }
      }
      ASSERT_LE(MaxViolation(grid, limits, after), 1e-6);
    }
  }
  EXPECT_GT(blocked, 50);
}

//------------------------------------------------------------------------------
// Every pin source edited between moves is seen by the next move, and none of the edits throws
// the deformation away.
TEST(Anchored, EditsOfEachSourceApplyToTheNextMove)
{
  Grid grid;
  grid.Dims[0] = grid.Dims[1] = grid.Dims[2] = 6;
  std::mt19937 rng(3);
  std::vector<int> labels;
  auto input = LabelledGrid(grid, rng, labels);
  auto* labelArray = vtkIntArray::SafeDownCast(input->GetPointData()->GetArray("Label"));
  for (long id = 0; id < grid.Size(); ++id)
  {
    labels[id] = id < 36 ? 2 : 1; // the k = 0 layer is "bone"
    labelArray->SetValue(id, labels[id]);
  }
  vtkUnsignedCharArray* pinnedArray = PinnedOf(input);
  vtkNew<vtkChainMailTissueTable> table;
  const Limits limits;
  ASSERT_TRUE(table->SetTissue(WithLimits(1, limits, false)));
  ASSERT_TRUE(table->SetTissue(WithLimits(2, limits, false)));
  vtkNew<vtkChainMailFilter> filter;
  filter->SetInputData(input);
  filter->SetLabelArrayName("Label");
  filter->SetTissueTable(table);
  filter->Update();
  EXPECT_EQ(0, filter->GetNumberOfPinned());
  const long top = grid.Id(3, 3, 5);
  ASSERT_EQ(1.0, filter->MoveElement(3, 3, 5, 3.0, 3.0, 5.5));

  // The table edited in place: the bone layer is anchored from the next move on.
  Tissue bone = *table->FindTissue(2);
  bone.Anchored = true;
  ASSERT_TRUE(table->SetTissue(bone));
  filter->Update();
  EXPECT_EQ(36, filter->GetNumberOfPinned());
  double p[3];
  filter->GetLattice()->GetPoints()->GetPoint(top, p);
  EXPECT_EQ(5.5, p[2]); // the earlier move was kept
  EXPECT_LT(filter->MoveElement(3, 3, 5, 3.0, 3.0, 40.0), 1.0);
  filter->GetLattice()->GetPoints()->GetPoint(0, p);
  EXPECT_EQ(0.0, p[2]);

  // The pinned array modified in place: one more element, the deformation kept.
  const long side = grid.Id(0, 0, 3);
  double sideBefore[3];
  filter->GetLattice()->GetPoints()->GetPoint(side, sideBefore);
  filter->SetPinnedArrayName("Pinned");
  pinnedArray->SetValue(side, 1);
  pinnedArray->Modified();
  double topBefore[3];
  filter->GetLattice()->GetPoints()->GetPoint(top, topBefore);
  filter->Update();
  EXPECT_EQ(37, filter->GetNumberOfPinned());
  filter->GetLattice()->GetPoints()->GetPoint(top, p);
  EXPECT_EQ(topBefore[2], p[2]); // not a new rest shape
  EXPECT_GT(p[2], 5.5);
  EXPECT_LT(filter->MoveElement(5, 5, 4, -20.0, -20.0, 4.0), 1.0);
  filter->GetLattice()->GetPoints()->GetPoint(side, p);
  EXPECT_EQ(sideBefore[0], p[0]);
  EXPECT_EQ(sideBefore[1], p[1]);

  // The caller's mask (the viewer's pin tool) joins the union.
  vtkNew<vtkUnsignedCharArray> mask;
  mask->SetNumberOfTuples(grid.Size());
  mask->FillValue(0);
  mask->SetValue(top, 1);
  filter->SetPinnedMask(mask);
  filter->Update();
  EXPECT_EQ(38, filter->GetNumberOfPinned());
  filter->GetLattice()->GetPoints()->GetPoint(top, p);
  EXPECT_EQ(0.0, filter->MoveElement(3, 3, 5, p[0], p[1], p[2] + 1.0));
  mask->SetValue(top, 0);
  mask->Modified();
  EXPECT_GT(filter->MoveElement(3, 3, 5, p[0], p[1], p[2] + 0.1), 0.0);
  EXPECT_EQ(37, filter->GetNumberOfPinned());

  // PinnedArrayName changed and the anchor dropped: nothing pinned, the drag goes all the way.
  filter->SetPinnedArrayName(nullptr);
  bone.Anchored = false;
  ASSERT_TRUE(table->SetTissue(bone));
  EXPECT_EQ(1.0, filter->MoveElement(3, 3, 5, 3.0, 3.0, 40.0));
  EXPECT_EQ(0, filter->GetNumberOfPinned());

  // A mask of the wrong size is an error, not a crash.
  vtkNew<vtkUnsignedCharArray> small;
  small->SetNumberOfTuples(5);
  vtkNew<vtkCallbackCommand> quiet; // the error is asserted on below, not printed
  quiet->SetCallback([](vtkObject*, unsigned long, void*, void*) {});
  filter->AddObserver(vtkCommand::ErrorEvent, quiet);
  filter->SetPinnedMask(small);
  EXPECT_EQ(-1.0, filter->MoveElement(3, 3, 5, 3.0, 3.0, 41.0));
  EXPECT_NE(std::string::npos, filter->GetLastError().find("pinned mask"));
}

//------------------------------------------------------------------------------
// A CT-like head: air, a soft scalp, a rigid anchored skull, soft brain. Pulling the scalp
// outward far beyond what it can stretch stops against the skull: the scalp moves, no skull
// element does, and every link stays within its tissue's limits.
TEST(Anchored, PulledScalpStopsAgainstTheAnchoredSkull)
{
  constexpr int n = 24;
  Grid grid;
  grid.Dims[0] = grid.Dims[1] = grid.Dims[2] = n;
  auto input = MakeStructuredGrid(grid, true);
  vtkNew<vtkIntArray> labels;
  labels->SetName("Label");
  labels->SetNumberOfTuples(grid.Size());
  const double c = 0.5 * (n - 1);
  for (int k = 0; k < n; ++k)
  {
    for (int j = 0; j < n; ++j)
    {
      for (int i = 0; i < n; ++i)
      {
        const double r = std::sqrt((i - c) * (i - c) + (j - c) * (j - c) + (k - c) * (k - c));
        labels->SetValue(grid.Id(i, j, k), r > 11.5 ? 0 : r > 9.5 ? 1 : r > 7.5 ? 3 : 2);
      }
    }
  }
  input->GetPointData()->AddArray(labels);
  vtkNew<vtkChainMailTissueTable> table;
  ASSERT_TRUE(table->ParseJSON(R"({"tissues": [
    {"label": 1, "name": "scalp", "compression": 0.7, "stretch": 1.4, "shear": 0.25},
    {"label": 2, "name": "brain", "compression": 0.7, "stretch": 1.4, "shear": 0.25},
    {"label": 3, "name": "skull", "compression": 1, "stretch": 1, "shear": 0,
     "anchored": true}]})"))
    << table->GetLastError();
  vtkNew<vtkChainMailFilter> filter;
  filter->SetInputData(input);
  filter->SetLabelArrayName("Label");
  filter->SetTissueTable(table);
  filter->Update();
  ASSERT_TRUE(filter->GetLastError().empty()) << filter->GetLastError();
  vtkIdType skull = 0;
  for (vtkIdType id = 0; id < grid.Size(); ++id)
  {
    skull += labels->GetValue(id) == 3;
  }
  ASSERT_GT(skull, 1000);
  EXPECT_EQ(skull, filter->GetNumberOfPinned());

  // The outermost scalp element of the middle row, dragged outward along -x in 16 steps.
  const int j = n / 2, k = n / 2;
  int gi = 0;
  while (labels->GetValue(grid.Id(gi, j, k)) == 0)
  {
    ++gi;
  }
  ASSERT_EQ(1, labels->GetValue(grid.Id(gi, j, k)));
  const std::vector<Vec3> rest = Positions(filter->GetLattice()->GetPoints());
  double x[3];
  filter->GetLattice()->GetPoints()->GetPoint(grid.Id(gi, j, k), x);
  double last = 1.0;
  for (int step = 0; step < 16; ++step)
  {
    x[0] -= 0.5;
    last = filter->MoveElement(gi, j, k, x);
    ASSERT_GE(last, 0.0) << filter->GetLastError();
    filter->Update();
    filter->GetLattice()->GetPoints()->GetPoint(grid.Id(gi, j, k), x);
  }
  EXPECT_LT(last, 1.0); // stopped: the skull holds the scalp back
  const std::vector<Vec3> after = Positions(filter->GetLattice()->GetPoints());
  const Vec3& pulled = after[grid.Id(gi, j, k)];
  EXPECT_LT(pulled[0], rest[grid.Id(gi, j, k)][0] - 0.5); // the scalp moved outward
  // Whatever the scalp stretches, its 2 layers to the skull cannot exceed 1.4 links each.
  EXPECT_GE(pulled[0], rest[grid.Id(gi, j, k)][0] - 3 * 0.4 - 1e-3);
  vtkIdType scalpMoved = 0;
  for (vtkIdType id = 0; id < grid.Size(); ++id)
  {
    if (labels->GetValue(id) == 3)
    {
      ASSERT_EQ(rest[id], after[id]) << "skull element " << id << " moved";
    }
    scalpMoved += labels->GetValue(id) == 1 && after[id] != rest[id];
  }
  EXPECT_GT(scalpMoved, 1);
  EXPECT_LE(filter->GetLattice()->GetMaxLimitViolation(), 1e-5);
  // The output shows the same state.
  double shown[3];
  filter->GetOutput()->GetPoint(grid.Id(gi, j, k), shown);
  EXPECT_FLOAT_EQ(static_cast<float>(pulled[0]), static_cast<float>(shown[0]));
}
