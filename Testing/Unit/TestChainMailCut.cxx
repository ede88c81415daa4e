// Issue 13: cutting and tearing. Severed links, the scalpel sweep, pieces, tearing by
// overstretch, and the exact definition over the surviving links.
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

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>

using namespace chainmail_test;

namespace
{
vtkChainMailTissueTable::Tissue MakeTissue(int label, const Limits& l, double tear = 0.0)
{
  vtkChainMailTissueTable::Tissue t;
  t.Label = label;
  std::copy(l.Compression.begin(), l.Compression.end(), t.Compression);
  std::copy(l.Stretch.begin(), l.Stretch.end(), t.Stretch);
  std::copy(l.Shear.begin(), l.Shear.end(), t.Shear);
  t.TearStretch = tear;
  return t;
}

// A plane x = x0 as a blade swept across the whole y-z extent [-m, m]^2.
vtkIdType CutPlaneX(
  vtkChainMailLattice* lattice, double x0, double ylo, double yhi, double zlo, double zhi)
{
  const double a0[3] = { x0, ylo, zlo }, b0[3] = { x0, ylo, zhi };
  const double a1[3] = { x0, yhi, zlo }, b1[3] = { x0, yhi, zhi };
  return lattice->Cut(a0, b0, a1, b1);
}

std::function<bool(long, int)> SeveredOf(vtkChainMailLattice* lattice)
{
  return [lattice](long e, int a) { return lattice->IsSevered(e, a); };
}
}

//------------------------------------------------------------------------------
// A full planar cut through a bar: the number severed equals the links crossing the plane;
// pulling one half moves none of the other; every surviving link holds; two pieces.
TEST(Cut, FullPlanarCutSeparatesTheBar)
{
  for (bool useFloat : { false, true })
  {
    Grid grid;
    grid.Dims[0] = 12;
    grid.Dims[1] = 4;
    grid.Dims[2] = 3;
    auto lattice = MakeLattice(grid, Limits(), useFloat);
    // Between i = 5 and 6: one +i link per (j, k) crosses it.
    const vtkIdType severed = CutPlaneX(lattice, 5.5, -1, 4, -1, 3);
    EXPECT_EQ(severed, grid.Dims[1] * grid.Dims[2]);
    EXPECT_EQ(lattice->GetNumberOfSeveredLinks(), severed);
    EXPECT_TRUE(lattice->GetLastError().empty());
    EXPECT_FALSE(lattice->IsUniform());
    for (int k = 0; k < grid.Dims[2]; ++k)
    {
      for (int j = 0; j < grid.Dims[1]; ++j)
      {
        EXPECT_TRUE(lattice->IsSevered(grid.Id(5, j, k), 0));
        EXPECT_FALSE(lattice->IsSevered(grid.Id(4, j, k), 0));
        EXPECT_FALSE(lattice->IsSevered(grid.Id(5, j, k), 1));
      }
    }
    // The same sweep again finds nothing left to cut.
    EXPECT_EQ(CutPlaneX(lattice, 5.5, -1, 4, -1, 3), 0);
    vtkNew<vtkIntArray> ids;
    EXPECT_EQ(lattice->ComputeComponents(ids), 2);
    EXPECT_NE(ids->GetValue(grid.Id(0, 0, 0)), ids->GetValue(grid.Id(11, 0, 0)));

    const std::vector<Vec3> rest = Positions(lattice->GetPoints());
    const Vec3 far = { { 11 + 6.0, 1.5, 0.5 } };
    ASSERT_EQ(1.0, lattice->Move(11, 1, 1, far.data()));
    const std::vector<Vec3> after = Positions(lattice->GetPoints());
    for (int k = 0; k < grid.Dims[2]; ++k)
    {
      for (int j = 0; j < grid.Dims[1]; ++j)
      {
        for (int i = 0; i < grid.Dims[0]; ++i)
        {
          const long e = grid.Id(i, j, k);
          if (i <= 5)
          {
            EXPECT_EQ(rest[e], after[e]) << i << " " << j << " " << k;
          }
          else
          {
            EXPECT_GT(after[e][0], rest[e][0] + 1.0) << i << " " << j << " " << k;
          }
        }
      }
    }
    std::vector<int> label(grid.Size(), 1);
    const std::vector<Limits> byLabel = { Limits(), Limits() };
    EXPECT_LE(MaxViolationMixed(grid, byLabel, label, after, SeveredOf(lattice)), 1e-5);
    EXPECT_LE(lattice->GetMaxLimitViolation(), 1e-5);
    // Relaxation pulls nothing across the cut either.
    lattice->Relax(50, 1e-9);
    const std::vector<Vec3> relaxed = Positions(lattice->GetPoints());
    for (int k = 0; k < grid.Dims[2]; ++k)
    {
      for (int j = 0; j < grid.Dims[1]; ++j)
      {
        for (int i = 0; i <= 5; ++i)
        {
          EXPECT_EQ(rest[grid.Id(i, j, k)], relaxed[grid.Id(i, j, k)]);
        }
      }
    }
    EXPECT_LE(MaxViolationMixed(grid, byLabel, label, relaxed, SeveredOf(lattice)), 1e-5);
  }
}

// A blade lying exactly on a plane of nodes: links count as crossing with t in [0, 1) along
// their own direction, so only the links leaving the plane toward +i are cut (one layer, two
// pieces), and the links lying in the plane are not. On a spacing that does not round
// exactly too, and a tilted blade through one node plane.
TEST(Cut, BladeOnANodePlaneSeversOneLayer)
{
  for (const double spacing : { 1.0, 0.1 })
  {
    Grid grid;
    grid.Dims[0] = 9;
    grid.Dims[1] = 4;
    grid.Dims[2] = 3;
    grid.Spacing = { { spacing, spacing, spacing } };
    grid.Origin = { { 0.3, -0.2, 0.7 } };
    auto lattice = MakeLattice(grid, Limits());
    const double x0 = grid.Origin[0] + 4 * spacing; // the nodes i = 4
    const double m = 10.0 * spacing;
    const vtkIdType severed = CutPlaneX(lattice, x0, -m, m, -m, m);
    EXPECT_EQ(severed, grid.Dims[1] * grid.Dims[2]) << spacing;
    for (int k = 0; k < grid.Dims[2]; ++k)
    {
      for (int j = 0; j < grid.Dims[1]; ++j)
      {
        EXPECT_TRUE(lattice->IsSevered(grid.Id(4, j, k), 0));
        EXPECT_FALSE(lattice->IsSevered(grid.Id(3, j, k), 0));
        EXPECT_FALSE(lattice->IsSevered(grid.Id(4, j, k), 1));
        EXPECT_FALSE(lattice->IsSevered(grid.Id(4, j, k), 2));
      }
    }
    vtkNew<vtkIntArray> ids;
    EXPECT_EQ(lattice->ComputeComponents(ids), 2) << spacing;
  }
  // A diagonal blade in the plane i + j = 4 (unit grid) passes through nodes: each +i and +j
  // link leaving the plane toward i + j = 5 is cut once, none ending on it.
  Grid grid;
  grid.Dims[0] = 6;
  grid.Dims[1] = 6;
  grid.Dims[2] = 2;
  auto lattice = MakeLattice(grid, Limits());
  const double a0[3] = { -2, 6, -1 }, b0[3] = { -2, 6, 2 }, a1[3] = { 6, -2, -1 },
               b1[3] = { 6, -2, 2 };
  vtkIdType crossing = 0;
  for (int j = 0; j < grid.Dims[1]; ++j)
  {
    for (int i = 0; i < grid.Dims[0]; ++i)
    {
      crossing += (i + j == 4 && i + 1 < grid.Dims[0]) + (i + j == 4 && j + 1 < grid.Dims[1]);
    }
  }
  crossing *= grid.Dims[2];
  EXPECT_EQ(lattice->Cut(a0, b0, a1, b1), crossing);
  vtkNew<vtkIntArray> ids;
  EXPECT_EQ(lattice->ComputeComponents(ids), 2);
}

// A partial incision: the motion goes round it, through the links that survive, and equals
// the exact definition over them.
TEST(Cut, PartialIncisionPassesMotionOnlyThroughSurvivingLinks)
{
  Grid grid;
  grid.Dims[0] = 12;
  grid.Dims[1] = 6;
  grid.Dims[2] = 2;
  auto lattice = MakeLattice(grid, Limits());
  // The lower half of the rows (j = 0..2) is cut between i = 5 and 6.
  EXPECT_EQ(CutPlaneX(lattice, 5.5, -1, 2.5, -1, 2), 3 * 2);
  vtkNew<vtkIntArray> ids;
  EXPECT_EQ(lattice->ComputeComponents(ids), 1);
  const std::vector<Vec3> before = Positions(lattice->GetPoints());
  const Vec3 target = { { 11 + 4.0, 0.0, 0.0 } };
  ASSERT_EQ(1.0, lattice->Move(11, 0, 0, target.data()));
  const std::vector<Vec3> after = Positions(lattice->GetPoints());
  std::vector<int> label(grid.Size(), 1);
  const std::vector<Limits> byLabel = { Limits(), Limits() };
  const std::vector<Vec3> expected =
    ExactDefinition(grid, byLabel, label, before, grid.Id(11, 0, 0), target, SeveredOf(lattice));
  long where = -1;
  EXPECT_LE(MaxDifference(after, expected, where), 1e-9) << where;
  // Across the cut the left side moved only by the rows that are still linked: the cut row's
  // left element lags the linked row's.
  const double dCut = after[grid.Id(5, 0, 0)][0] - before[grid.Id(5, 0, 0)][0];
  const double dLinked = after[grid.Id(5, 5, 0)][0] - before[grid.Id(5, 5, 0)][0];
  EXPECT_GT(dLinked, 0.0);
  EXPECT_LT(dCut, dLinked);
  // Without the cut the same move drags the cut row's element as far as the linked one.
  auto whole = MakeLattice(grid, Limits());
  ASSERT_EQ(1.0, whole->Move(11, 0, 0, target.data()));
  const std::vector<Vec3> uncut = Positions(whole->GetPoints());
  EXPECT_GT(uncut[grid.Id(5, 0, 0)][0] - before[grid.Id(5, 0, 0)][0], dCut);
}

// Random objects with holes, random tissues and random severed links: every move equals
// the exact definition over the surviving links, and every surviving link holds after each
// move and each relaxation sweep.
TEST(Cut, RandomCutObjectsEqualTheExactDefinition)
{
  std::mt19937 rng(1313);
  int compared = 0, moved = 0;
  for (int trial = 0; trial < 120; ++trial)
  {
    const bool useFloat = trial % 2 == 1;
    const Grid grid = RandomGrid(rng, 9);
    std::vector<Limits> byLabel = { Limits(), RandomLimits(rng), RandomLimits(rng) };
    auto lattice = MakeLattice(grid, Limits(), useFloat);
    std::vector<int> label(grid.Size(), 1);
    if (trial % 3 != 0) // a third stay full lattices of one material: the uniform path's case
    {
      vtkNew<vtkChainMailTissueTable> table;
      for (int l = 1; l <= 2; ++l)
      {
        ASSERT_TRUE(table->SetTissue(MakeTissue(l, byLabel[l])));
      }
      for (int& l : label)
      {
        const unsigned r = rng() % 10;
        l = r < 1 ? 0 : (r < 6 ? 1 : 2);
      }
      ASSERT_TRUE(lattice->SetMaterials(Labels(grid, label), table, nullptr))
        << lattice->GetLastError();
    }
    else
    {
      byLabel[1] = Limits();
    }
    for (int i = 0; i < grid.Dims[0]; ++i)
    {
      for (int j = 0; j < grid.Dims[1]; ++j)
      {
        for (int k = 0; k < grid.Dims[2]; ++k)
        {
          for (int a = 0; a < 3; ++a)
          {
            if (rng() % 6 == 0)
            {
              lattice->SeverLink(i, j, k, a);
            }
          }
        }
      }
    }
    const auto severed = SeveredOf(lattice);
    for (int move = 0; move < 8; ++move)
    {
      const RandomMove m =
        RandomMoveAgainstExactDefinition(lattice, grid, byLabel, label, useFloat, rng, severed);
      if (!m.Drawn)
      {
        continue;
      }
      ASSERT_TRUE(m.Failure.empty()) << "trial " << trial << " move " << move << ": " << m.Failure;
      ASSERT_LE(MaxViolationMixed(grid, byLabel, label, m.After, severed), 1e-5);
      ++compared;
      moved += m.MovedCount > 1;
      // A few relaxation sweeps, each keeping every surviving link.
      for (int sweep = 0; sweep < 3; ++sweep)
      {
        lattice->Relax(1, 0.0);
        ASSERT_LE(
          MaxViolationMixed(grid, byLabel, label, Positions(lattice->GetPoints()), severed), 1e-5)
          << "trial " << trial << " sweep " << sweep;
      }
    }
  }
  EXPECT_GT(compared, 600);
  EXPECT_GT(moved, 300);
}

//------------------------------------------------------------------------------
// Tearing: a uniform bar dragged slowly follows whole; a yank past tear_stretch breaks the
// most demanded link (the oracle: the move without tearing, each link's demand its near end's
// new position against its far end's old one), and the far end stops following.
TEST(Cut, TearingBreaksTheMostStretchedLink)
{
  Grid grid;
  grid.Dims[0] = 10;
  auto lattice = MakeLattice(grid, Limits());
  Limits soft;
  vtkNew<vtkChainMailTissueTable> table;
  ASSERT_TRUE(table->SetTissue(MakeTissue(1, soft, 1.5)));
  std::vector<int> label(grid.Size(), 1);
  ASSERT_TRUE(lattice->SetMaterials(Labels(grid, label), table, nullptr))
    << lattice->GetLastError();
  const double x0 = Positions(lattice->GetPoints())[0][0];
  // Slow drag: 0.1 a step, never more than 1.3 demanded of a link, so nothing tears and the
  // far end follows once every link is at its stretch limit (1.2).
  Vec3 target = { { 9.0, 0.0, 0.0 } };
  for (int step = 0; step < 25; ++step)
  {
    target[0] += 0.1;
    ASSERT_EQ(1.0, lattice->Move(9, 0, 0, target.data()));
    ASSERT_EQ(lattice->GetLastTornCount(), 0);
  }
  const std::vector<Vec3> before = Positions(lattice->GetPoints());
  EXPECT_GT(before[0][0], x0 + 0.1) << "the far end follows a slow drag";
  EXPECT_EQ(lattice->GetNumberOfSeveredLinks(), 0);

  // The yank, and what it would do without tearing (closed form of the uniform bar).
  target[0] += 0.6;
  const std::vector<Vec3> untorn = ClosedForm(grid, soft, before, 9, 0, 0, target);
  long expectedOwner = -1;
  double most = 0.0;
  for (long e = 8; e >= 0; --e) // from the grabbed end: ties go to the nearest
  {
    if (untorn[e][0] == before[e][0])
    {
      continue; // not dragged
    }
    const double demand = untorn[e + 1][0] - before[e][0];
    if (demand > 1.5 && demand > most * (1 + 1e-9))
    {
      most = demand;
      expectedOwner = e;
    }
  }
  ASSERT_GE(expectedOwner, 0) << "the yank must demand more than tear_stretch";
  ASSERT_EQ(1.0, lattice->Move(9, 0, 0, target.data()));
  EXPECT_GE(lattice->GetLastTornCount(), 1);
  EXPECT_TRUE(lattice->IsSevered(expectedOwner, 0));
  const std::vector<Vec3> after = Positions(lattice->GetPoints());
  EXPECT_EQ(after[9], target);
  EXPECT_EQ(after[0], before[0]) << "the far end stops following";
  // Every link that survives holds, and only tears that the yank demanded happened.
  const std::vector<Limits> byLabel = { Limits(), soft };
  EXPECT_LE(MaxViolationMixed(grid, byLabel, label, after, SeveredOf(lattice)), 1e-9);
  EXPECT_EQ(lattice->GetNumberOfSeveredLinks(), lattice->GetLastTornCount());
}

// A bar pinned at one end: pulling the other past its reach stretches every link to its
// limit; pulling further than tear_stretch demands tears it, and the free piece follows.
TEST(Cut, PinnedBarTearsWhenPulledPastTearStretch)
{
  Grid grid;
  grid.Dims[0] = 8;
  grid.Dims[1] = 2;
  auto lattice = MakeLattice(grid, Limits());
  vtkNew<vtkChainMailTissueTable> table;
  ASSERT_TRUE(table->SetTissue(MakeTissue(1, Limits(), 1.4)));
  std::vector<int> label(grid.Size(), 1);
  ASSERT_TRUE(lattice->SetMaterials(Labels(grid, label), table, nullptr));
  vtkNew<vtkUnsignedCharArray> pins;
  pins->SetNumberOfTuples(grid.Size());
  pins->FillValue(0);
  pins->SetValue(grid.Id(0, 0, 0), 1);
  pins->SetValue(grid.Id(0, 1, 0), 1);
  ASSERT_TRUE(lattice->SetPinned(pins));
  // Within reach (7 links of at most 1.2), dragged slowly: no tear.
  Vec3 target = { { 7.0, 0.0, 0.0 } };
  while (target[0] < 8.4 - 1e-9)
  {
    target[0] = std::min(8.4, target[0] + 0.05);
    EXPECT_EQ(1.0, lattice->Move(7, 0, 0, target.data()));
  }
  EXPECT_EQ(lattice->GetNumberOfSeveredLinks(), 0);
  // Past reach, by less than tear_stretch asks of one link: held at the largest step.
  target[0] = 8.4 + 0.1;
  EXPECT_LT(lattice->Move(7, 0, 0, target.data()), 1.0);
  EXPECT_EQ(lattice->GetNumberOfSeveredLinks(), 0);
  // Much further: links tear and the grabbed side reaches the target; the pins stay.
  target[0] = 8.4 + 2.0;
  EXPECT_EQ(1.0, lattice->Move(7, 0, 0, target.data()));
  EXPECT_GT(lattice->GetNumberOfSeveredLinks(), 0);
  const std::vector<Vec3> after = Positions(lattice->GetPoints());
  EXPECT_EQ(after[grid.Id(7, 0, 0)], target);
  EXPECT_EQ(after[grid.Id(0, 0, 0)][0], 0.0);
  EXPECT_LE(lattice->GetMaxLimitViolation(), 1e-9);
  vtkNew<vtkIntArray> ids;
  EXPECT_GE(lattice->ComputeComponents(ids), 2);
}

TEST(Cut, TearStretchInTheTissueTable)
{
  vtkNew<vtkChainMailTissueTable> table;
  ASSERT_TRUE(table->ParseJSON(
    R"({"tissues": [{"label": 1, "stretch": 1.2, "tear_stretch": 1.6}, {"label": 2}]})"))
    << table->GetLastError();
  EXPECT_EQ(table->GetTissue(0).TearStretch, 1.6);
  EXPECT_EQ(table->GetTissue(1).TearStretch, 0.0);
  vtkNew<vtkChainMailTissueTable> back;
  ASSERT_TRUE(back->ParseJSON(table->ToJSON()));
  EXPECT_EQ(back->GetTissue(0).TearStretch, 1.6);
  EXPECT_EQ(back->GetTissue(1).TearStretch, 0.0);
  vtkNew<vtkChainMailTissueTable> bad;
  EXPECT_FALSE(
    bad->ParseJSON(R"({"tissues": [{"label": 1, "stretch": 1.2, "tear_stretch": 1.1}]})"));
  const std::string rule = ", must be > stretch, 1.2 (leave it out: never tears)";
  EXPECT_NE(bad->GetLastError().find(": tear_stretch is 1.1" + rule), std::string::npos)
    << bad->GetLastError();
  // 0 (what absence means, written out) reads the same way, naming its value.
  EXPECT_FALSE(bad->ParseJSON(R"({"tissues": [{"label": 1, "stretch": 1.2, "tear_stretch": 0}]})"));
  EXPECT_NE(bad->GetLastError().find(": tear_stretch is 0" + rule), std::string::npos)
    << bad->GetLastError();
  vtkNew<vtkChainMailTissueTable> direct;
  vtkChainMailTissueTable::Tissue negative = MakeTissue(1, Limits(), -2.0);
  EXPECT_FALSE(direct->SetTissue(negative));
  EXPECT_NE(direct->GetLastError().find(": tear_stretch is -2" + rule), std::string::npos)
    << direct->GetLastError();
  // Anisotropic stretch: the axis and the limit it failed against.
  EXPECT_FALSE(bad->ParseJSON(
    R"({"tissues": [{"label": 1, "stretch": [1.2, 1.5, 1.3], "tear_stretch": 1.4}]})"));
  EXPECT_NE(bad->GetLastError().find(
              ": tear_stretch is 1.4, must be > stretch along j, 1.5 (leave it out: never tears)"),
    std::string::npos)
    << bad->GetLastError();
  EXPECT_FALSE(bad->ParseJSON(R"({"tissues": [{"label": 1, "tear_stretch": "far"}]})"));
  EXPECT_NE(bad->GetLastError().find("tear_stretch"), std::string::npos);
}

//------------------------------------------------------------------------------
TEST(Cut, BadBladesAndCutsOutsideTheObject)
{
  Grid grid;
  grid.Dims[0] = grid.Dims[1] = grid.Dims[2] = 5;
  auto lattice = MakeLattice(grid, Limits());
  const double a[3] = { 2.5, -1, -1 }, b[3] = { 2.5, 6, 6 };
  // A point blade, and a blade moved along itself: no area.
  EXPECT_EQ(lattice->Cut(a, a, b, b), 0);
  EXPECT_NE(lattice->GetLastError().find("no area"), std::string::npos) << lattice->GetLastError();
  const double c[3] = { 2.5, 0, 0 }, d[3] = { 2.5, 1, 1 };
  EXPECT_EQ(lattice->Cut(a, c, d, b), 0);
  EXPECT_FALSE(lattice->GetLastError().empty());
  const double nan[3] = { std::numeric_limits<double>::quiet_NaN(), 0, 0 };
  const double e[3] = { 2.5, 6, -1 };
  EXPECT_EQ(lattice->Cut(a, nan, e, b), 0);
  EXPECT_NE(lattice->GetLastError().find("not finite"), std::string::npos);
  // Finite but huge: its products would overflow; named as such, not as "no area".
  for (const double big : { 1e160, 1e308, -1e308 })
  {
    const double h0[3] = { big, -1, -1 }, h1[3] = { big, 6, -1 }, h2[3] = { -big, -1, 6 },
                 h3[3] = { -big, 6, 6 };
    EXPECT_EQ(lattice->Cut(h0, h1, h2, h3), 0);
    EXPECT_NE(
      lattice->GetLastError().find("the blade's coordinates are too large"), std::string::npos)
      << big << ": " << lattice->GetLastError();
  }
  // A tiny blade has an area all the same (scaled before the test): no error.
  const double t0[3] = { 1e-200, 0, 0 }, t1[3] = { 2e-200, 0, 0 }, t2[3] = { 1e-200, 1e-200, 0 },
               t3[3] = { 2e-200, 1e-200, 0 };
  EXPECT_EQ(lattice->Cut(t0, t1, t2, t3), 0);
  EXPECT_TRUE(lattice->GetLastError().empty()) << lattice->GetLastError();
  // Far away: nothing, and no error.
  const double f0[3] = { 50, -1, -1 }, f1[3] = { 50, 6, -1 }, f2[3] = { 50, -1, 6 },
               f3[3] = { 50, 6, 6 };
  EXPECT_EQ(lattice->Cut(f0, f1, f2, f3), 0);
  EXPECT_TRUE(lattice->GetLastError().empty());
  EXPECT_EQ(lattice->GetNumberOfSeveredLinks(), 0);
  EXPECT_TRUE(lattice->IsUniform()) << "an object no cut reached keeps the fast path";
}

// Cuts follow the deformed shape: a blade through where a moved part now is cuts it there.
TEST(Cut, BladeCutsTheDeformedShape)
{
  Grid grid;
  grid.Dims[0] = 10;
  grid.Dims[1] = 3;
  grid.Dims[2] = 3;
  auto lattice = MakeLattice(grid, Limits());
  const Vec3 t = { { 9.0, 0.0, 5.0 } };
  for (int s = 1; s <= 50; ++s)
  {
    const Vec3 step = { { 9.0, 0.0, 5.0 * s / 50.0 } };
    ASSERT_EQ(1.0, lattice->Move(9, 0, 0, step.data()));
  }
  (void)t;
  const std::vector<Vec3> x = Positions(lattice->GetPoints());
  // A plane y-z at x = 8.5 (rest): count the links crossing it now, independently.
  int crossing = 0;
  for (long e = 0; e < grid.Size(); ++e)
  {
    const int i = static_cast<int>(e % grid.Dims[0]);
    if (i + 1 < grid.Dims[0])
    {
      const double p = x[e][0] - 8.5, q = x[e + 1][0] - 8.5;
      crossing += (p < 0) != (q < 0);
    }
    for (int a = 1; a < 3; ++a)
    {
      const int o = a == 1 ? static_cast<int>((e / grid.Dims[0]) % grid.Dims[1])
                           : static_cast<int>(e / (grid.Dims[0] * grid.Dims[1]));
      const long stride = a == 1 ? grid.Dims[0] : grid.Dims[0] * grid.Dims[1];
      if (o + 1 < grid.Dims[a])
      {
        const double p = x[e][0] - 8.5, q = x[e + stride][0] - 8.5;
        crossing += (p < 0) != (q < 0);
      }
    }
  }
  EXPECT_EQ(CutPlaneX(lattice, 8.5, -10, 10, -10, 10), crossing);
  EXPECT_GT(crossing, 0);
}

//------------------------------------------------------------------------------
TEST(Cut, SeveredLinksRoundTripAndUndoOrder)
{
  Grid grid;
  grid.Dims[0] = 8;
  grid.Dims[1] = 3;
  grid.Dims[2] = 3;
  auto lattice = MakeLattice(grid, Limits());
  vtkNew<vtkUnsignedCharArray> none;
  lattice->GetSeveredLinks(none);
  auto restState = vtkSmartPointer<vtkPoints>::New();
  restState->DeepCopy(lattice->GetPoints());
  ASSERT_EQ(CutPlaneX(lattice, 3.5, -1, 3, -1, 3), 9);
  vtkNew<vtkUnsignedCharArray> mask;
  lattice->GetSeveredLinks(mask);
  EXPECT_EQ(mask->GetValue(grid.Id(3, 1, 1)), 1);
  EXPECT_EQ(mask->GetValue(grid.Id(2, 1, 1)), 0);
  const Vec3 far = { { 7 + 5.0, 1, 1 } };
  ASSERT_EQ(1.0, lattice->Move(7, 1, 1, far.data()));
  // Healing while the pieces are apart would break the restored links: refused.
  EXPECT_FALSE(lattice->SetSeveredLinks(none));
  EXPECT_NE(lattice->GetLastError().find("breaks the limits"), std::string::npos);
  EXPECT_EQ(lattice->GetNumberOfSeveredLinks(), 9);
  // Undo: positions first, then the mask; redo: the mask, then the positions.
  ASSERT_TRUE(lattice->SetState(restState->GetData()));
  ASSERT_TRUE(lattice->SetSeveredLinks(none)) << lattice->GetLastError();
  EXPECT_EQ(lattice->GetNumberOfSeveredLinks(), 0);
  EXPECT_TRUE(lattice->IsUniform());
  ASSERT_TRUE(lattice->SetSeveredLinks(mask));
  EXPECT_EQ(lattice->GetNumberOfSeveredLinks(), 9);
  // Bad masks.
  vtkNew<vtkUnsignedCharArray> small;
  small->SetNumberOfTuples(3);
  EXPECT_FALSE(lattice->SetSeveredLinks(small));
  vtkNew<vtkIntArray> wild;
  wild->SetNumberOfTuples(grid.Size());
  wild->FillValue(0);
  wild->SetValue(0, 9);
  EXPECT_FALSE(lattice->SetSeveredLinks(wild));
  EXPECT_NE(lattice->GetLastError().find("0..7"), std::string::npos);
  EXPECT_EQ(lattice->GetNumberOfSeveredLinks(), 9);
}

namespace
{
class ErrorCatcher
{
public:
  explicit ErrorCatcher(vtkObject* object)
  {
    this->Callback->SetClientData(this);
    this->Callback->SetCallback([](vtkObject*, unsigned long, void* clientData, void* callData)
      { static_cast<ErrorCatcher*>(clientData)->Errors += static_cast<const char*>(callData); });
    object->AddObserver(vtkCommand::ErrorEvent, this->Callback);
  }
  std::string Errors;

private:
  vtkNew<vtkCallbackCommand> Callback;
};
}

// The filter: Cut, the SeveredLinks and ComponentId arrays, a free piece dragged alone, and a
// grid written with SeveredLinks starting with its cuts.
TEST(Cut, FilterCutsAndCarriesTheMask)
{
  Grid grid;
  grid.Dims[0] = 10;
  grid.Dims[1] = 3;
  grid.Dims[2] = 3;
  auto input = MakeStructuredGrid(grid);
  vtkNew<vtkChainMailFilter> filter;
  filter->SetInputData(input);
  filter->Update();
  {
    // Uncut, the arrays are there all the same: nothing severed, one piece.
    vtkPointData* pd = filter->GetOutput()->GetPointData();
    auto* none = vtkUnsignedCharArray::SafeDownCast(pd->GetArray("SeveredLinks"));
    auto* one = vtkIntArray::SafeDownCast(pd->GetArray("ComponentId"));
    ASSERT_NE(none, nullptr);
    ASSERT_NE(one, nullptr);
    ASSERT_EQ(none->GetNumberOfTuples(), grid.Size());
    ASSERT_EQ(one->GetNumberOfTuples(), grid.Size());
    for (long e = 0; e < grid.Size(); ++e)
    {
      EXPECT_EQ(none->GetValue(e), 0);
      EXPECT_EQ(one->GetValue(e), 0);
    }
    EXPECT_EQ(filter->GetNumberOfComponents(), 1);
  }
  ErrorCatcher errors(filter);
  const double a[3] = { 6.5, -1, -1 }, b[3] = { 6.5, -1, 4 }, c[3] = { 6.5, 4, -1 },
               d[3] = { 6.5, 4, 4 };
  EXPECT_EQ(filter->Cut(a, b, c, d), 9);
  EXPECT_TRUE(errors.Errors.empty());
  filter->Update();
  vtkStructuredGrid* out = filter->GetOutput();
  auto* severed = vtkUnsignedCharArray::SafeDownCast(out->GetPointData()->GetArray("SeveredLinks"));
  auto* pieces = vtkIntArray::SafeDownCast(out->GetPointData()->GetArray("ComponentId"));
  ASSERT_NE(severed, nullptr);
  ASSERT_NE(pieces, nullptr);
  EXPECT_EQ(filter->GetNumberOfComponents(), 2);
  EXPECT_EQ(severed->GetValue(grid.Id(6, 0, 0)), 1);
  std::set<int> left, right;
  for (long e = 0; e < grid.Size(); ++e)
  {
    (e % grid.Dims[0] <= 6 ? left : right).insert(pieces->GetValue(e));
  }
  EXPECT_EQ(left.size(), 1u);
  EXPECT_EQ(right.size(), 1u);
  EXPECT_NE(*left.begin(), *right.begin());
  // The free piece (i = 7..9) dragged alone.
  const std::vector<Vec3> rest = Positions(out->GetPoints());
  EXPECT_EQ(1.0, filter->MoveElement(8, 1, 1, 8.0, 1.0, 9.0));
  const std::vector<Vec3> moved = Positions(filter->GetOutput()->GetPoints());
  for (long e = 0; e < grid.Size(); ++e)
  {
    if (e % grid.Dims[0] <= 6)
    {
      EXPECT_EQ(rest[e], moved[e]);
    }
    else
    {
      EXPECT_GT(moved[e][2], rest[e][2] + 5.0);
    }
  }
  // Bad blades: one error line, nothing cut.
  EXPECT_EQ(filter->Cut(a, a, d, d), 0);
  EXPECT_NE(errors.Errors.find("Cut: "), std::string::npos);
  EXPECT_EQ(filter->GetLattice()->GetNumberOfSeveredLinks(), 9);

  // The output (as a file would keep it) as a new input: the cuts come back.
  filter->Update();
  vtkNew<vtkStructuredGrid> saved;
  saved->DeepCopy(filter->GetOutput());
  saved->SetPoints(input->GetPoints()); // the rest shape, with the mask
  vtkNew<vtkChainMailFilter> again;
  again->SetInputData(saved);
  again->Update();
  EXPECT_EQ(again->GetLattice()->GetNumberOfSeveredLinks(), 9);
  EXPECT_EQ(again->GetNumberOfComponents(), 2);

  // The deformed output itself as a new input (a deform of a deformed cut file): its severed
  // links are far off their limits, and are not checked; the surviving ones are.
  vtkNew<vtkStructuredGrid> deformed;
  deformed->DeepCopy(filter->GetOutput());
  vtkNew<vtkChainMailFilter> onward;
  ErrorCatcher onwardErrors(onward);
  onward->SetInputData(deformed);
  onward->Update();
  EXPECT_TRUE(onwardErrors.Errors.empty()) << onwardErrors.Errors;
  ASSERT_TRUE(onward->GetLattice()->IsInitialized());
  EXPECT_EQ(onward->GetLattice()->GetNumberOfSeveredLinks(), 9);
  EXPECT_EQ(onward->GetNumberOfComponents(), 2);
  EXPECT_LE(onward->GetLattice()->GetMaxLimitViolation(), 1e-6);
  // The free piece still moves alone from there.
  const std::vector<Vec3> start = Positions(onward->GetOutput()->GetPoints());
  EXPECT_EQ(1.0, onward->MoveElement(8, 1, 1, 8.0, 1.0, 4.0));
  const std::vector<Vec3> next = Positions(onward->GetOutput()->GetPoints());
  for (long e = 0; e < grid.Size(); ++e)
  {
    if (e % grid.Dims[0] <= 6)
    {
      EXPECT_EQ(start[e], next[e]);
    }
  }
  // The same grid with the mask cleared is a rest shape that breaks its limits, as before.
  vtkNew<vtkStructuredGrid> unmasked;
  unmasked->DeepCopy(deformed);
  unmasked->GetPointData()->RemoveArray("SeveredLinks");
  vtkNew<vtkChainMailFilter> strict;
  ErrorCatcher strictErrors(strict);
  strict->SetInputData(unmasked);
  strict->Update();
  EXPECT_NE(strictErrors.Errors.find("the rest shape violates the limits"), std::string::npos)
    << strictErrors.Errors;
}

// An input whose every link along an axis is cut still measures that axis' rest length (from
// the cut links), so healing one later has a length to hold.
TEST(Cut, FilterInputWithAnAxisCutEverywhere)
{
  Grid grid;
  grid.Dims[0] = 2;
  grid.Dims[1] = grid.Dims[2] = 3;
  grid.Spacing = { { 0.5, 1, 1 } };
  vtkNew<vtkChainMailFilter> filter;
  filter->SetInputData(MakeStructuredGrid(grid));
  filter->Update();
  const double a[3] = { 0.25, -1, -1 }, b[3] = { 0.25, -1, 4 }, c[3] = { 0.25, 4, -1 },
               d[3] = { 0.25, 4, 4 };
  ASSERT_EQ(filter->Cut(a, b, c, d), 9);
  filter->Update();
  vtkNew<vtkStructuredGrid> saved;
  saved->DeepCopy(filter->GetOutput());
  vtkNew<vtkChainMailFilter> again;
  again->SetInputData(saved);
  again->Update();
  ASSERT_TRUE(again->GetLattice()->IsInitialized());
  EXPECT_EQ(again->GetLattice()->GetNumberOfSeveredLinks(), 9);
  EXPECT_DOUBLE_EQ(again->GetLattice()->GetRestLength(0), 0.5);
  EXPECT_EQ(again->GetNumberOfComponents(), 2);
}

// The cut arrays follow a rebuilt lattice: a new, smaller, uncut input gets arrays of its
// own size.
TEST(Cut, FilterCutArraysFollowANewInput)
{
  Grid big;
  big.Dims[0] = 8;
  big.Dims[1] = big.Dims[2] = 3;
  Grid small;
  small.Dims[0] = small.Dims[1] = small.Dims[2] = 2;
  vtkNew<vtkChainMailFilter> filter;
  filter->SetInputData(MakeStructuredGrid(big));
  filter->Update();
  filter->SetInputData(MakeStructuredGrid(small));
  filter->Update();
  vtkPointData* pd = filter->GetOutput()->GetPointData();
  ASSERT_NE(pd->GetArray("SeveredLinks"), nullptr);
  EXPECT_EQ(pd->GetArray("SeveredLinks")->GetNumberOfTuples(), small.Size());
  EXPECT_EQ(pd->GetArray("ComponentId")->GetNumberOfTuples(), small.Size());
}

// Collisions: a cell with a cut link is open (no solid), the cells beside it stay solid.
TEST(Cut, CutCellsAreNotSolid)
{
  Grid grid;
  grid.Dims[0] = grid.Dims[1] = grid.Dims[2] = 5;
  auto lattice = MakeLattice(grid, Limits());
  const double inCut[3] = { 2.5, 2.5, 2.5 }, beside[3] = { 1.5, 2.5, 2.5 };
  EXPECT_TRUE(lattice->ContainsPoint(inCut));
  EXPECT_TRUE(lattice->ContainsPoint(beside));
  // The +k link of the cell's corner (3, 3, 2): one of its 12 edges.
  ASSERT_TRUE(lattice->SeverLink(3, 3, 2, 2));
  EXPECT_FALSE(lattice->SeverLink(3, 3, 2, 2)) << "already cut";
  EXPECT_FALSE(lattice->ContainsPoint(inCut));
  EXPECT_TRUE(lattice->ContainsPoint(beside));
}

// Property: on random tearing objects (two tissues, one tearing, random pins), after every move
// and every relaxation sweep each surviving link holds its limits, and a tear only ever adds
// severed links.
TEST(Cut, RandomTearingKeepsEverySurvivingLink)
{
  std::mt19937 rng(1414);
  int tore = 0;
  for (int trial = 0; trial < 40; ++trial)
  {
    const Grid grid = RandomGrid(rng, 8);
    std::vector<Limits> byLabel = { Limits(), RandomLimits(rng), RandomLimits(rng) };
    auto lattice = MakeLattice(grid, Limits(), trial % 2 == 1);
    vtkNew<vtkChainMailTissueTable> table;
    const double stretch = *std::max_element(byLabel[1].Stretch.begin(), byLabel[1].Stretch.end());
    ASSERT_TRUE(table->SetTissue(MakeTissue(1, byLabel[1], stretch + 0.1 + 0.01 * (rng() % 20))));
    ASSERT_TRUE(table->SetTissue(MakeTissue(2, byLabel[2])));
    std::vector<int> label(grid.Size());
    for (int& l : label)
    {
      l = rng() % 4 == 0 ? 2 : 1;
    }
    ASSERT_TRUE(lattice->SetMaterials(Labels(grid, label), table, nullptr))
      << lattice->GetLastError();
    vtkNew<vtkUnsignedCharArray> pins;
    pins->SetNumberOfTuples(grid.Size());
    pins->FillValue(0);
    for (int p = 0; p < 2; ++p)
    {
      pins->SetValue(rng() % grid.Size(), 1);
    }
    ASSERT_TRUE(lattice->SetPinned(pins));
    const auto severed = SeveredOf(lattice);
    vtkIdType cut = 0;
    for (int move = 0; move < 10; ++move)
    {
      const long g = rng() % grid.Size();
      const int ijk[3] = { static_cast<int>(g % grid.Dims[0]),
        static_cast<int>((g / grid.Dims[0]) % grid.Dims[1]),
        static_cast<int>(g / (grid.Dims[0] * grid.Dims[1])) };
      const Vec3 target = RandomTarget(rng, grid, 0.5);
      ASSERT_GE(lattice->Move(ijk[0], ijk[1], ijk[2], target.data()), 0.0);
      ASSERT_GE(lattice->GetNumberOfSeveredLinks(), cut);
      cut = lattice->GetNumberOfSeveredLinks();
      tore += lattice->GetLastTornCount() > 0;
      ASSERT_LE(
        MaxViolationMixed(grid, byLabel, label, Positions(lattice->GetPoints()), severed), 1e-5)
        << "trial " << trial << " move " << move;
      lattice->Relax(1, 0.0);
      ASSERT_LE(
        MaxViolationMixed(grid, byLabel, label, Positions(lattice->GetPoints()), severed), 1e-5)
        << "trial " << trial << " move " << move << " relaxed";
    }
  }
  EXPECT_GT(tore, 20);
}
