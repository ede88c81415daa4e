// The numerical core against the spec: limits after every move, the closed form, rigid
// bodies, the paper's chain, pins and the largest permissible step.
#include "ChainMailTestUtilities.h"

#include "vtkChainMailLattice.h"
#include "vtkChainMailTissueTable.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkPoints.h"
#include "vtkUnsignedCharArray.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace chainmail_test;

namespace
{

Vec3 RandomTarget(std::mt19937& rng, const Grid& grid)
{
  Vec3 t;
  for (int a = 0; a < 3; ++a)
  {
    const double extent = grid.Dims[a] * grid.Spacing[a];
    std::uniform_real_distribution<double> u(grid.Origin[a] - extent, grid.Origin[a] + 2 * extent);
    t[a] = u(rng);
  }
  return t;
}

double MinSpacing(const Grid& grid)
{
  return std::min({ grid.Spacing[0], grid.Spacing[1], grid.Spacing[2] });
}

void ExpectNear(const std::vector<Vec3>& expected, const std::vector<Vec3>& actual, double tol)
{
  ASSERT_EQ(expected.size(), actual.size());
  for (size_t id = 0; id < expected.size(); ++id)
  {
    for (int c = 0; c < 3; ++c)
    {
      ASSERT_NEAR(expected[id][c], actual[id][c], tol) << "element " << id << " component " << c;
    }
  }
}
}

// Random grids (1 to 12 points per axis), random spacings, random anisotropic limits and
// random move sequences: every link holds after every move, the target is reached exactly,
// and every element sits where the closed form says.
TEST(Lattice, RandomMovesHoldLimitsAndMatchClosedForm)
{
  std::mt19937 rng(20261214);
  for (int trial = 0; trial < 300; ++trial)
  {
    const Grid grid = RandomGrid(rng);
    const Limits limits = RandomLimits(rng);
    auto lattice = MakeLattice(grid, limits);
    std::uniform_int_distribution<int> pick(0, 1 << 20);
    for (int move = 0; move < 8; ++move)
    {
      const int g[3] = { pick(rng) % grid.Dims[0], pick(rng) % grid.Dims[1],
        pick(rng) % grid.Dims[2] };
      const Vec3 target = RandomTarget(rng, grid);
      const std::vector<Vec3> before = Positions(lattice->GetPoints());
      ASSERT_EQ(1.0, lattice->Move(g[0], g[1], g[2], target.data()));
      const std::vector<Vec3> after = Positions(lattice->GetPoints());

      const Vec3& reached = after[grid.Id(g[0], g[1], g[2])];
      EXPECT_EQ(target, reached) << "trial " << trial << " move " << move;
      EXPECT_LE(MaxViolation(grid, limits, after), 1e-5) << "trial " << trial << " move " << move;
      ExpectNear(
        ClosedForm(grid, limits, before, g[0], g[1], g[2], target), after, 1e-5 * MinSpacing(grid));

      long changed = 0;
      for (size_t id = 0; id < after.size(); ++id)
      {
        changed += after[id] != before[id];
      }
      EXPECT_EQ(changed, lattice->GetLastMovedCount());
      EXPECT_LE(lattice->GetMaxLimitViolation(), 1e-5);
    }
  }
}

// The same in float precision (the common case for scans): limits hold to float rounding.
TEST(Lattice, FloatPointsHoldLimits)
{
  std::mt19937 rng(7);
  for (int trial = 0; trial < 100; ++trial)
  {
    const Grid grid = RandomGrid(rng);
    const Limits limits = RandomLimits(rng);
    auto lattice = MakeLattice(grid, limits, true);
    ASSERT_EQ(VTK_FLOAT, lattice->GetPoints()->GetDataType());
    for (int move = 0; move < 6; ++move)
    {
      const int g[3] = { static_cast<int>(rng() % grid.Dims[0]),
        static_cast<int>(rng() % grid.Dims[1]), static_cast<int>(rng() % grid.Dims[2]) };
      const Vec3 target = RandomTarget(rng, grid);
      const std::vector<Vec3> before = Positions(lattice->GetPoints());
      ASSERT_EQ(1.0, lattice->Move(g[0], g[1], g[2], target.data()));
      const std::vector<Vec3> after = Positions(lattice->GetPoints());
      EXPECT_LE(MaxViolation(grid, limits, after), 1e-5);
      ExpectNear(ClosedForm(grid, limits, before, g[0], g[1], g[2], target), after, 1e-5 * 100.0);
    }
  }
}

TEST(Lattice, RigidObjectTranslatesExactly)
{
  Grid grid;
  grid.Dims[0] = 7;
  grid.Dims[1] = 5;
  grid.Dims[2] = 4;
  grid.Spacing = { { 0.5, 1.0, 2.0 } };
  Limits rigid;
  rigid.Compression = { { 1, 1, 1 } };
  rigid.Stretch = { { 1, 1, 1 } };
  rigid.Shear = { { 0, 0, 0 } };
  auto lattice = MakeLattice(grid, rigid);
  const std::vector<Vec3> rest = Positions(lattice->GetPoints());
  const Vec3 target = { { 10.25, -3.5, 7.0 } };
  const Vec3& grabbed = rest[grid.Id(3, 2, 1)];
  const Vec3 shift = { { target[0] - grabbed[0], target[1] - grabbed[1], target[2] - grabbed[2] } };
  ASSERT_EQ(1.0, lattice->Move(3, 2, 1, target.data()));
  EXPECT_EQ(grid.Size(), lattice->GetLastMovedCount());
  const std::vector<Vec3> after = Positions(lattice->GetPoints());
  for (size_t id = 0; id < rest.size(); ++id)
  {
    for (int c = 0; c < 3; ++c)
    {
      EXPECT_NEAR(rest[id][c] + shift[c], after[id][c], 1e-12);
    }
  }
}

// Gibson 1997, Figure 1: a chain whose selected link moves right; the neighbour ahead is
// pushed to the compression limit, the one behind pulled to the stretch limit, and the
// motion stops where links absorb it.
TEST(Lattice, PaperFigure1Chain)
{
  Grid grid;
  grid.Dims[0] = 5;
  Limits limits;
  limits.Compression = { { 0.5, 0.5, 0.5 } };
  limits.Stretch = { { 1.5, 1.5, 1.5 } };
  limits.Shear = { { 0.2, 0.2, 0.2 } };
  auto lattice = MakeLattice(grid, limits);
  const double target[3] = { 3.0, 0.0, 0.0 };
  ASSERT_EQ(1.0, lattice->Move(2, 0, 0, target));
  const std::vector<Vec3> x = Positions(lattice->GetPoints());
  const double expected[5] = { 0.0, 1.5, 3.0, 3.5, 4.0 };
  for (int i = 0; i < 5; ++i)
  {
    EXPECT_DOUBLE_EQ(expected[i], x[i][0]) << "element " << i;
    EXPECT_EQ(0.0, x[i][1]);
  }
  EXPECT_EQ(3, lattice->GetLastMovedCount());

  // Lifting the end sideways: shear lets each link take 0.2 before it drags the next.
  const double lift[3] = { 4.0, 1.0, 0.0 };
  ASSERT_EQ(1.0, lattice->Move(4, 0, 0, lift));
  const std::vector<Vec3> y = Positions(lattice->GetPoints());
  const double expectedY[5] = { 0.2, 0.4, 0.6, 0.8, 1.0 };
  for (int i = 0; i < 5; ++i)
  {
    EXPECT_NEAR(expectedY[i], y[i][1], 1e-12) << "element " << i;
  }
}

// A small move in slack material stays local; the same move in a stretched one travels.
TEST(Lattice, SlackAbsorbsSmallMoves)
{
  Grid grid;
  grid.Dims[0] = grid.Dims[1] = grid.Dims[2] = 20;
  auto lattice = MakeLattice(grid, Limits());
  const double small[3] = { 10.1, 10.0, 10.0 };
  ASSERT_EQ(1.0, lattice->Move(10, 10, 10, small));
  EXPECT_EQ(1, lattice->GetLastMovedCount());
  const double large[3] = { 30.0, 10.0, 10.0 };
  ASSERT_EQ(1.0, lattice->Move(10, 10, 10, large));
  EXPECT_EQ(grid.Size(), lattice->GetLastMovedCount());
}

// A single-layer 2D object: in-plane moves deform it, out-of-plane moves bend it by shear.
TEST(Lattice, SingleLayer2D)
{
  Grid grid;
  grid.Dims[0] = 9;
  grid.Dims[1] = 6;
  Limits limits;
  auto lattice = MakeLattice(grid, limits);
  EXPECT_EQ(0.0, lattice->GetRestLength(2));
  const std::vector<Vec3> rest = Positions(lattice->GetPoints());
  const double inPlane[3] = { 12.0, 8.0, 0.0 };
  ASSERT_EQ(1.0, lattice->Move(4, 3, 0, inPlane));
  std::vector<Vec3> x = Positions(lattice->GetPoints());
  EXPECT_LE(MaxViolation(grid, limits, x), 1e-9);
  ExpectNear(ClosedForm(grid, limits, rest, 4, 3, 0, { { 12.0, 8.0, 0.0 } }), x, 1e-9);
  for (const Vec3& p : x)
  {
    EXPECT_EQ(0.0, p[2]);
  }
  const double outOfPlane[3] = { 12.0, 8.0, 2.0 };
  const std::vector<Vec3> before = x;
  ASSERT_EQ(1.0, lattice->Move(4, 3, 0, outOfPlane));
  x = Positions(lattice->GetPoints());
  EXPECT_LE(MaxViolation(grid, limits, x), 1e-9);
  ExpectNear(ClosedForm(grid, limits, before, 4, 3, 0, { { 12.0, 8.0, 2.0 } }), x, 1e-9);
  EXPECT_NEAR(2.0 - 4 * 0.1, x[grid.Id(0, 3, 0)][2], 1e-9); // 4 links of shear 0.1 behind
}

TEST(Lattice, Full3DCubeCornerDrag)
{
  Grid grid;
  grid.Dims[0] = grid.Dims[1] = grid.Dims[2] = 10;
  Limits limits;
  limits.Compression = { { 0.9, 0.7, 0.5 } }; // anisotropic
  limits.Stretch = { { 1.1, 1.3, 1.6 } };
  limits.Shear = { { 0.05, 0.2, 0.3 } };
  auto lattice = MakeLattice(grid, limits);
  const std::vector<Vec3> rest = Positions(lattice->GetPoints());
  const Vec3 target = { { 15.0, 14.0, 20.0 } };
  ASSERT_EQ(1.0, lattice->Move(9, 9, 9, target.data()));
  const std::vector<Vec3> x = Positions(lattice->GetPoints());
  EXPECT_LE(MaxViolation(grid, limits, x), 1e-9);
  ExpectNear(ClosedForm(grid, limits, rest, 9, 9, 9, target), x, 1e-9);
  // Stretch along k is the softest: the far corner's k-column reaches furthest.
  EXPECT_GT(x[grid.Id(0, 0, 0)][2], 0.0);
}

TEST(Lattice, ResetReturnsToRest)
{
  Grid grid;
  grid.Dims[0] = grid.Dims[1] = grid.Dims[2] = 6;
  auto lattice = MakeLattice(grid, Limits());
  const std::vector<Vec3> rest = Positions(lattice->GetPoints());
  const double target[3] = { -4.0, 9.0, 1.0 };
  lattice->Move(0, 0, 0, target);
  EXPECT_NE(rest, Positions(lattice->GetPoints()));
  lattice->Reset();
  EXPECT_EQ(rest, Positions(lattice->GetPoints()));
}

//------------------------------------------------------------------------------
// Pins: pinned elements never move, limits always hold, and a blocked move ends at the
// largest permissible step (closed form) within 0.1% of the step. Odd trials give the same
// limits to two labels, which takes the general path and its bisection instead of the
// fast path's exact step.
TEST(Lattice, PinsBlockAndLargestStep)
{
  std::mt19937 rng(42);
  int blocked = 0;
  for (int trial = 0; trial < 200; ++trial)
  {
    const Grid grid = RandomGrid(rng, 8);
    const Limits limits = RandomLimits(rng);
    auto lattice = MakeLattice(grid, limits);
    if (trial % 2 && grid.Size() > 1)
    {
      vtkNew<vtkChainMailTissueTable> table;
      for (int label = 1; label <= 2; ++label)
      {
        vtkChainMailTissueTable::Tissue t;
        t.Label = label;
        std::copy(limits.Compression.begin(), limits.Compression.end(), t.Compression);
        std::copy(limits.Stretch.begin(), limits.Stretch.end(), t.Stretch);
        std::copy(limits.Shear.begin(), limits.Shear.end(), t.Shear);
        ASSERT_TRUE(table->SetTissue(t));
      }
      vtkNew<vtkIntArray> labels;
      labels->SetNumberOfTuples(grid.Size());
      for (long id = 0; id < grid.Size(); ++id)
      {
        labels->SetValue(id, 1 + id % 2);
      }
      ASSERT_TRUE(lattice->SetMaterials(labels, table, nullptr)) << lattice->GetLastError();
      ASSERT_FALSE(lattice->IsUniform());
    }
    std::vector<char> pinned(grid.Size(), 0);
    vtkNew<vtkUnsignedCharArray> mask;
    mask->SetNumberOfTuples(grid.Size());
    for (long id = 0; id < grid.Size(); ++id)
    {
      pinned[id] = rng() % 10 == 0;
      mask->SetValue(id, pinned[id]);
    }
    ASSERT_TRUE(lattice->SetPinned(mask));
    for (int move = 0; move < 6; ++move)
    {
      const int g[3] = { static_cast<int>(rng() % grid.Dims[0]),
        static_cast<int>(rng() % grid.Dims[1]), static_cast<int>(rng() % grid.Dims[2]) };
      const Vec3 target = RandomTarget(rng, grid);
      const std::vector<Vec3> before = Positions(lattice->GetPoints());
      const double tmax =
        LargestPermissibleStep(grid, limits, before, pinned, g[0], g[1], g[2], target);
      const double fraction = lattice->Move(g[0], g[1], g[2], target.data());
      const std::vector<Vec3> after = Positions(lattice->GetPoints());
      ASSERT_GE(fraction, 0.0);
      ASSERT_LE(fraction, tmax + 1e-9) << "trial " << trial << " move " << move;
      ASSERT_GE(fraction, tmax - 1e-3) << "trial " << trial << " move " << move;
      blocked += fraction < 1.0;

      // The grabbed element lies on the segment to its target, at that fraction.
      const Vec3& start = before[grid.Id(g[0], g[1], g[2])];
      const Vec3& reached = after[grid.Id(g[0], g[1], g[2])];
      for (int c = 0; c < 3; ++c)
      {
        EXPECT_NEAR(start[c] + fraction * (target[c] - start[c]), reached[c], 1e-9);
      }
      for (long id = 0; id < grid.Size(); ++id)
      {
        if (pinned[id])
        {
          ASSERT_EQ(before[id], after[id]) << "pinned element " << id << " moved";
        }
      }
      EXPECT_LE(MaxViolation(grid, limits, after), 1e-5);
      ExpectNear(ClosedForm(grid, limits, before, g[0], g[1], g[2], reached), after,
        1e-5 * MinSpacing(grid));
    }
  }
  EXPECT_GT(blocked, 100); // the test exercises the blocked path
}

TEST(Lattice, PinnedBottomFaceStopsDrag)
{
  Grid grid;
  grid.Dims[0] = grid.Dims[1] = grid.Dims[2] = 8;
  Limits limits;
  auto lattice = MakeLattice(grid, limits);
  vtkNew<vtkUnsignedCharArray> mask;
  mask->SetNumberOfTuples(grid.Size());
  mask->FillValue(0);
  for (int j = 0; j < 8; ++j)
  {
    for (int i = 0; i < 8; ++i)
    {
      mask->SetValue(grid.Id(i, j, 0), 1);
    }
  }
  ASSERT_TRUE(lattice->SetPinned(mask));
  EXPECT_EQ(64, lattice->GetNumberOfPinned());
  // Pull the top centre up by far more than the column can stretch: 7 links of 1.2.
  const double target[3] = { 4.0, 4.0, 100.0 };
  const double fraction = lattice->Move(4, 4, 7, target);
  const std::vector<Vec3> x = Positions(lattice->GetPoints());
  const double reachedZ = x[grid.Id(4, 4, 7)][2];
  EXPECT_LE(reachedZ, 7 * 1.2 + 1e-9);
  EXPECT_GE(reachedZ, 7 * 1.2 - 1e-3 * (100.0 - 7.0));
  EXPECT_NEAR(7.0 + fraction * 93.0, reachedZ, 1e-9);
  EXPECT_EQ(1, lattice->GetLastAttemptCount()); // the closed form gives the step directly

  // A pinned element cannot be grabbed away.
  const double away[3] = { 0.0, 0.0, -5.0 };
  EXPECT_EQ(0.0, lattice->Move(0, 0, 0, away));
  EXPECT_EQ(0, lattice->GetLastMovedCount());
}

//------------------------------------------------------------------------------
TEST(Lattice, RejectsBadInput)
{
  vtkNew<vtkChainMailLattice> lattice;
  Grid one;
  EXPECT_FALSE(lattice->Initialize(one.Dims, MakePoints(one)));
  EXPECT_NE(std::string::npos, lattice->GetLastError().find("fewer than 2"));

  Grid grid;
  grid.Dims[0] = 4;
  grid.Dims[1] = 3;
  auto points = MakePoints(grid);
  points->SetPoint(5, std::nan(""), 0, 0);
  EXPECT_FALSE(lattice->Initialize(grid.Dims, points));
  EXPECT_NE(std::string::npos, lattice->GetLastError().find("non-finite"));
  points->SetPoint(5, std::numeric_limits<double>::infinity(), 0, 0);
  EXPECT_FALSE(lattice->Initialize(grid.Dims, points));

  // Points that do not match the dimensions.
  const int wrong[3] = { 5, 3, 1 };
  EXPECT_FALSE(lattice->Initialize(wrong, MakePoints(grid)));

  // A rest shape that already breaks the limits: one point displaced far.
  points = MakePoints(grid);
  points->SetPoint(5, 1.0, 1.9, 0.0);
  EXPECT_FALSE(lattice->Initialize(grid.Dims, points));
  EXPECT_NE(std::string::npos, lattice->GetLastError().find("violates the limits"));

  // Axes reversed: i runs along -x.
  grid.Spacing[0] = -1.0;
  EXPECT_FALSE(lattice->Initialize(grid.Dims, MakePoints(grid)));
  EXPECT_NE(std::string::npos, lattice->GetLastError().find("+x"));

  const double c[3] = { 0.0, 0.8, 0.8 }, s[3] = { 1.2, 1.2, 1.2 }, h[3] = { 0.1, 0.1, 0.1 };
  EXPECT_FALSE(lattice->SetLimits(c, s, h));
  EXPECT_NE(std::string::npos, lattice->GetLastError().find("compression"));
  const double c2[3] = { 0.8, 0.8, 0.8 }, s2[3] = { 1.2, 0.9, 1.2 }, h2[3] = { 0.1, 0.1, -1 };
  EXPECT_FALSE(lattice->SetLimits(c2, s2, h));
  EXPECT_FALSE(lattice->SetLimits(c2, s, h2));
  const double cnan[3] = { std::nan(""), 0.8, 0.8 };
  EXPECT_FALSE(lattice->SetLimits(cnan, s, h));
  const double c3[3] = { 1.1, 0.8, 0.8 };
  EXPECT_FALSE(lattice->SetLimits(c3, s, h));
}

TEST(Lattice, RejectsBadMoves)
{
  Grid grid;
  grid.Dims[0] = grid.Dims[1] = 4;
  auto lattice = MakeLattice(grid, Limits());
  const double target[3] = { 1, 1, 0 };
  EXPECT_EQ(-1.0, lattice->Move(4, 0, 0, target));
  EXPECT_NE(std::string::npos, lattice->GetLastError().find("outside"));
  EXPECT_EQ(-1.0, lattice->Move(0, -1, 0, target));
  EXPECT_EQ(-1.0, lattice->Move(0, 0, 1, target));
  const double bad[3] = { 1, std::nan(""), 0 };
  EXPECT_EQ(-1.0, lattice->Move(0, 0, 0, bad));
  EXPECT_NE(std::string::npos, lattice->GetLastError().find("finite"));
  vtkNew<vtkUnsignedCharArray> small;
  small->SetNumberOfTuples(3);
  EXPECT_FALSE(lattice->SetPinned(small));
}

TEST(Lattice, TighterLimitsRefusedOnDeformedState)
{
  Grid grid;
  grid.Dims[0] = grid.Dims[1] = grid.Dims[2] = 5;
  auto lattice = MakeLattice(grid, Limits());
  const double target[3] = { 12.0, 0.0, 0.0 };
  lattice->Move(4, 0, 0, target); // stretches the i links to 1.2
  const double c[3] = { 0.9, 0.9, 0.9 }, s[3] = { 1.1, 1.1, 1.1 }, h[3] = { 0.1, 0.1, 0.1 };
  EXPECT_FALSE(lattice->SetLimits(c, s, h));
  lattice->Reset();
  EXPECT_TRUE(lattice->SetLimits(c, s, h));
}
