// Issue 3: per-voxel materials (Enhanced ChainMail), non-convex objects, elastic and
// plastic relaxation, collisions, and the tissue table.
#include "ChainMailTestUtilities.h"

#include "vtkBox.h"
#include "vtkChainMailLattice.h"
#include "vtkChainMailTissueTable.h"
#include "vtkCylinder.h"
#include "vtkDoubleArray.h"
#include "vtkImplicitBoolean.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPlane.h"
#include "vtkPlanes.h"
#include "vtkPoints.h"
#include "vtkQuadric.h"
#include "vtkSMPTools.h"
#include "vtkSOADataArrayTemplate.h"
#include "vtkSphere.h"
#include "vtkTransform.h"
#include "vtkUnsignedCharArray.h"

#include <gtest/gtest.h>

#include <cstdlib>

#include <array>
#include <cmath>
#include <cstdio>
#include <deque>
#include <fstream>
#include <random>

using namespace chainmail_test;

namespace
{
vtkChainMailTissueTable::Tissue MakeTissue(int label, const Limits& l, double relaxation = 0.5)
{
  vtkChainMailTissueTable::Tissue t;
  t.Label = label;
  std::copy(l.Compression.begin(), l.Compression.end(), t.Compression);
  std::copy(l.Stretch.begin(), l.Stretch.end(), t.Stretch);
  std::copy(l.Shear.begin(), l.Shear.end(), t.Shear);
  t.Relaxation = relaxation;
  return t;
}

Limits Rigid()
{
  Limits r;
  r.Compression = { { 1, 1, 1 } };
  r.Stretch = { { 1, 1, 1 } };
  r.Shear = { { 0, 0, 0 } };
  return r;
}

}

//------------------------------------------------------------------------------
// Two tissues with the same limits force the general path; it must equal the closed form.
TEST(Tissue, UniformTableThroughGeneralPathMatchesClosedForm)
{
  std::mt19937 rng(99);
  for (int trial = 0; trial < 150; ++trial)
  {
    const Grid grid = RandomGrid(rng, 9);
    const Limits limits = RandomLimits(rng);
    auto lattice = MakeLattice(grid, limits);
    vtkNew<vtkChainMailTissueTable> table;
    ASSERT_TRUE(table->SetTissue(MakeTissue(1, limits)));
    ASSERT_TRUE(table->SetTissue(MakeTissue(2, limits)));
    std::vector<int> label(grid.Size());
    for (int& l : label)
    {
      l = 1 + static_cast<int>(rng() % 2);
    }
    label[0] = 1;
    label[grid.Size() - 1] = 2;
    ASSERT_TRUE(lattice->SetMaterials(Labels(grid, label), table, nullptr))
      << lattice->GetLastError();
    ASSERT_FALSE(lattice->IsUniform());
    for (int move = 0; move < 5; ++move)
    {
      const int g[3] = { static_cast<int>(rng() % grid.Dims[0]),
        static_cast<int>(rng() % grid.Dims[1]), static_cast<int>(rng() % grid.Dims[2]) };
      const Vec3 target = RandomTarget(rng, grid, 0.5);
      const std::vector<Vec3> before = Positions(lattice->GetPoints());
      ASSERT_EQ(1.0, lattice->Move(g[0], g[1], g[2], target.data()));
      const std::vector<Vec3> after = Positions(lattice->GetPoints());
      const std::vector<Vec3> expected = ClosedForm(grid, limits, before, g[0], g[1], g[2], target);
      for (size_t id = 0; id < after.size(); ++id)
      {
        for (int c = 0; c < 3; ++c)
        {
          ASSERT_NEAR(expected[id][c], after[id][c], 1e-5 * grid.Spacing[c] + 1e-9)
            << "trial " << trial << " move " << move << " element " << id;
        }
      }
    }
  }
}

// Random inhomogeneous, non-convex objects and random moves: every existing link holds,
// absent grid points keep their input positions, the grabbed element reaches its target.
TEST(Tissue, RandomInhomogeneousNonConvexHoldLimits)
{
  std::mt19937 rng(1234);
  int completed = 0;
  for (int trial = 0; trial < 120; ++trial)
  {
    const Grid grid = RandomGrid(rng, 9);
    std::vector<Limits> byLabel = { Limits(), RandomLimits(rng), RandomLimits(rng), Rigid() };
    auto lattice = MakeLattice(grid, Limits());
    vtkNew<vtkChainMailTissueTable> table;
    for (int l = 1; l <= 3; ++l)
    {
      ASSERT_TRUE(table->SetTissue(MakeTissue(l, byLabel[l])));
    }
    std::vector<int> label(grid.Size());
    for (int& l : label)
    {
      const unsigned r = rng() % 10;
      l = r < 2 ? 0 : (r < 6 ? 1 : (r < 9 ? 2 : 3));
    }
    ASSERT_TRUE(lattice->SetMaterials(Labels(grid, label), table, nullptr))
      << lattice->GetLastError();
    const std::vector<Vec3> rest = Positions(lattice->GetPoints());
    for (int move = 0; move < 6; ++move)
    {
      long g = rng() % grid.Size();
      if (!label[g])
      {
        continue;
      }
      int ijk[3] = { static_cast<int>(g % grid.Dims[0]),
        static_cast<int>((g / grid.Dims[0]) % grid.Dims[1]),
        static_cast<int>(g / (grid.Dims[0] * grid.Dims[1])) };
      const Vec3 target = RandomTarget(rng, grid, 0.3);
      const std::vector<Vec3> before = Positions(lattice->GetPoints());
      const double f = lattice->Move(ijk[0], ijk[1], ijk[2], target.data());
      ASSERT_GE(f, 0.0);
      const std::vector<Vec3> after = Positions(lattice->GetPoints());
      ASSERT_LE(MaxViolationMixed(grid, byLabel, label, after), 1e-5)
        << "trial " << trial << " move " << move;
      for (long id = 0; id < grid.Size(); ++id)
      {
        if (!label[id])
        {
          ASSERT_EQ(rest[id], after[id]);
        }
      }
      if (f == 1.0)
      {
        ++completed;
        EXPECT_EQ(target, after[g]);
      }
    }
  }
  EXPECT_GT(completed, 300);
}

// Random inhomogeneous non-convex objects: two random tissues and rigid tissue, holes
// (label 0) that cut the object into several components; double and float points. Every
// move must give the exact definition: double to 1e-9 of a rest length, float to a few ulps
// of the coordinates along a path.
TEST(Tissue, RandomObjectsEqualTheExactDefinition)
{
  std::mt19937 rng(4321);
  int compared = 0, moved = 0;
  for (int trial = 0; trial < 160; ++trial)
  {
    const bool useFloat = trial % 2 == 1;
    const Grid grid = RandomGrid(rng, 10);
    std::vector<Limits> byLabel = { Limits(), RandomLimits(rng), RandomLimits(rng), Rigid() };
    auto lattice = MakeLattice(grid, Limits(), useFloat);
    vtkNew<vtkChainMailTissueTable> table;
    for (int l = 1; l <= 3; ++l)
    {
      ASSERT_TRUE(table->SetTissue(MakeTissue(l, byLabel[l])));
    }
    std::vector<int> label(grid.Size());
    for (int& l : label)
    {
      const unsigned r = rng() % 10;
      l = r < 2 ? 0 : (r < 6 ? 1 : (r < 8 ? 2 : 3));
    }
    ASSERT_TRUE(lattice->SetMaterials(Labels(grid, label), table, nullptr))
      << lattice->GetLastError();
    for (int move = 0; move < 8; ++move)
    {
      const RandomMove m =
        RandomMoveAgainstExactDefinition(lattice, grid, byLabel, label, useFloat, rng);
      ASSERT_TRUE(m.Failure.empty()) << "trial " << trial << " move " << move << ": " << m.Failure;
      compared += m.Drawn;
      moved += m.MovedCount > 1;
    }
  }
  EXPECT_GT(compared, 800);
  EXPECT_GT(moved, 400);
}

// The skull's geometry: a thin rigid shell around a soft core inside a soft layer, in air,
// on an anisotropic grid; drags of scalp, shell and core elements far enough to carry the
// shell, and back, each equal to the exact definition.
TEST(Tissue, ThinRigidShellAroundSoftCoreEqualsTheExactDefinition)
{
  std::mt19937 rng(77);
  for (int variant = 0; variant < 4; ++variant)
  {
    const bool useFloat = variant % 2 == 1;
    Grid grid;
    grid.Dims[0] = 17;
    grid.Dims[1] = 15;
    grid.Dims[2] = 11;
    grid.Spacing = { { 0.96, 0.96, 1.5 } };
    Limits soft;
    soft.Compression = { { 0.7, 0.7, 0.7 } };
    soft.Stretch = { { 1.4, 1.4, 1.4 } };
    soft.Shear = { { 0.25, 0.25, 0.25 } };
    Limits core = variant < 2 ? soft : RandomLimits(rng);
    std::vector<Limits> byLabel = { Limits(), soft, core, Rigid() };
    auto lattice = MakeLattice(grid, Limits(), useFloat);
    vtkNew<vtkChainMailTissueTable> table;
    for (int l = 1; l <= 3; ++l)
    {
      ASSERT_TRUE(table->SetTissue(MakeTissue(l, byLabel[l])));
    }
    // Ellipsoid depth in voxels: scalp 2 layers, shell 1 (variant 0, 1) or 2 layers, core.
    const int shell = variant < 2 ? 1 : 2;
    std::vector<int> label(grid.Size(), 0);
    for (int k = 0; k < grid.Dims[2]; ++k)
    {
      for (int j = 0; j < grid.Dims[1]; ++j)
      {
        for (int i = 0; i < grid.Dims[0]; ++i)
        {
          const double q[3] = { (i - 8.0) / 8.0, (j - 7.0) / 7.0, (k - 5.0) / 5.0 };
          const double depth = (1.0 - std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2])) * 7.0;
          label[grid.Id(i, j, k)] = depth < 0 ? 0 : (depth < 2 ? 1 : (depth < 2 + shell ? 3 : 2));
        }
      }
    }
    ASSERT_TRUE(lattice->SetMaterials(Labels(grid, label), table, nullptr))
      << lattice->GetLastError();
    const std::vector<Vec3> rest = Positions(lattice->GetPoints());
    const double tolerance = useFloat ? 64 * 1.2e-7 * 40.0 : 1e-9;
    // The outermost element of the middle row dragged out 16 half-millimetre steps, then
    // random drags of random elements.
    int gi = 0;
    while (!label[grid.Id(gi, 7, 5)])
    {
      ++gi;
    }
    bool shellMoved = false;
    for (int step = 0; step < 40; ++step)
    {
      long g = grid.Id(gi, 7, 5);
      Vec3 target;
      if (step < 16)
      {
        target = Positions(lattice->GetPoints())[g];
        target[0] -= 0.5;
      }
      else
      {
        do
        {
          g = rng() % grid.Size();
        } while (!label[g]);
        target = Positions(lattice->GetPoints())[g];
        std::uniform_real_distribution<double> d(-4.0, 4.0);
        for (double& v : target)
        {
          v += d(rng);
        }
      }
      if (useFloat)
      {
        for (double& v : target)
        {
          v = static_cast<float>(v);
        }
      }
      const int ijk[3] = { static_cast<int>(g % grid.Dims[0]),
        static_cast<int>((g / grid.Dims[0]) % grid.Dims[1]),
        static_cast<int>(g / (grid.Dims[0] * grid.Dims[1])) };
      const std::vector<Vec3> before = Positions(lattice->GetPoints());
      ASSERT_EQ(1.0, lattice->Move(ijk[0], ijk[1], ijk[2], target.data()));
      const std::vector<Vec3> after = Positions(lattice->GetPoints());
      const std::vector<Vec3> expected = ExactDefinition(grid, byLabel, label, before, g, target);
      long where = -1;
      ASSERT_LE(MaxDifference(after, expected, where), tolerance)
        << "variant " << variant << " step " << step << " element " << where;
      ASSERT_LE(MaxViolationMixed(grid, byLabel, label, after), useFloat ? 1e-5 : 1e-9);
      for (long id = 0; id < grid.Size(); ++id)
      {
        shellMoved = shellMoved || (label[id] == 3 && after[id] != rest[id]);
      }
    }
    EXPECT_TRUE(shellMoved) << "variant " << variant;
  }
}

// Drags: the same element moved on and on in one direction, so that each step can start
// from the previous step's distances, with relaxation (the state changes, the distances do
// not), tissue-table edits (the distances change), Reset, turns and other elements in
// between. Every step must still equal the exact definition.
TEST(Tissue, DragsWithRelaxationAndTableEditsEqualTheExactDefinition)
{
  std::mt19937 rng(2024);
  int compared = 0, edits = 0;
  for (int variant = 0; variant < 6; ++variant)
  {
    const bool useFloat = variant % 2 == 1;
    Grid grid;
    grid.Dims[0] = 15;
    grid.Dims[1] = 13;
    grid.Dims[2] = 9;
    grid.Spacing = { { 0.96, 0.96, 1.5 } };
    Limits soft;
    soft.Compression = { { 0.7, 0.7, 0.7 } };
    soft.Stretch = { { 1.4, 1.4, 1.4 } };
    soft.Shear = { { 0.25, 0.25, 0.25 } };
    std::vector<Limits> byLabel = { Limits(), soft, RandomLimits(rng), Rigid() };
    auto lattice = MakeLattice(grid, Limits(), useFloat);
    auto tableOf = [&](const std::vector<Limits>& limits)
    {
      auto table = vtkSmartPointer<vtkChainMailTissueTable>::New();
      for (int l = 1; l <= 3; ++l)
      {
        EXPECT_TRUE(table->SetTissue(MakeTissue(l, limits[l], 0.7)));
      }
      return table;
    };
    // Variants 0, 1: a skull-like shell (scalp, rigid shell, core); the others: random
    // labels with holes.
    std::vector<int> label(grid.Size(), 0);
    for (int k = 0; k < grid.Dims[2]; ++k)
    {
      for (int j = 0; j < grid.Dims[1]; ++j)
      {
        for (int i = 0; i < grid.Dims[0]; ++i)
        {
          const double q[3] = { (i - 7.0) / 7.0, (j - 6.0) / 6.0, (k - 4.0) / 4.0 };
          const double depth = (1.0 - std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2])) * 6.0;
          const unsigned r = rng() % 10;
          label[grid.Id(i, j, k)] = variant < 2
            ? (depth < 0 ? 0 : (depth < 1.5 ? 1 : (depth < 2.5 ? 3 : 2)))
            : (r < 2 ? 0 : (r < 6 ? 1 : (r < 8 ? 2 : 3)));
        }
      }
    }
    ASSERT_TRUE(lattice->SetMaterials(Labels(grid, label), tableOf(byLabel), nullptr))
      << lattice->GetLastError();
    const double tolerance = useFloat ? 64 * 1.2e-7 * 40.0 : 1e-9;
    long g = -1;
    do
    {
      g = rng() % grid.Size();
    } while (!label[g]);
    int axis = 0;
    double stepLength = -0.5;
    for (int step = 0; step < 60; ++step)
    {
      const unsigned what = rng() % 12;
      if (what == 0)
      {
        // Loosen or stiffen one tissue; a stiffening the state does not allow is refused.
        std::vector<Limits> edited = byLabel;
        const int l = 1 + static_cast<int>(rng() % 2);
        const bool looser = rng() % 3 != 0;
        std::uniform_real_distribution<double> f(looser ? 1.0 : 0.8, 1.25);
        for (int a = 0; a < 3; ++a)
        {
          edited[l].Compression[a] = std::min(1.0, edited[l].Compression[a] / f(rng));
          edited[l].Stretch[a] = std::max(1.0, edited[l].Stretch[a] * f(rng));
          edited[l].Shear[a] = edited[l].Shear[a] * f(rng);
        }
        if (lattice->SetMaterials(Labels(grid, label), tableOf(edited), nullptr))
        {
          byLabel = edited;
          ++edits;
        }
      }
      else if (what == 1)
      {
        lattice->Reset();
      }
      else if (what == 2)
      {
        do // another element for a while
        {
          g = rng() % grid.Size();
        } while (!label[g]);
      }
      else if (what == 3)
      {
        axis = static_cast<int>(rng() % 3); // turn
        stepLength = rng() % 2 ? 0.5 : -0.5;
      }
      if (what % 3 == 1)
      {
        lattice->Relax(1 + static_cast<int>(rng() % 4), 1e-6, g);
      }
      Vec3 target = Positions(lattice->GetPoints())[g];
      target[axis] += stepLength;
      if (what == 4)
      {
        target[(axis + 1) % 3] += 0.3; // a diagonal step: two components
      }
      if (useFloat)
      {
        for (double& v : target)
        {
          v = static_cast<float>(v);
        }
      }
      const int ijk[3] = { static_cast<int>(g % grid.Dims[0]),
        static_cast<int>((g / grid.Dims[0]) % grid.Dims[1]),
        static_cast<int>(g / (grid.Dims[0] * grid.Dims[1])) };
      const std::vector<Vec3> before = Positions(lattice->GetPoints());
      ASSERT_EQ(1.0, lattice->Move(ijk[0], ijk[1], ijk[2], target.data()));
      const std::vector<Vec3> after = Positions(lattice->GetPoints());
      const std::vector<Vec3> expected = ExactDefinition(grid, byLabel, label, before, g, target);
      long where = -1;
      ASSERT_LE(MaxDifference(after, expected, where), tolerance)
        << "variant " << variant << " step " << step << " element " << where;
      ASSERT_LE(MaxViolationMixed(grid, byLabel, label, after), useFloat ? 1e-5 : 1e-9);
      ++compared;
    }
  }
  EXPECT_EQ(360, compared);
  EXPECT_GT(edits, 5);
}

// A rigid inclusion inside soft tissue moves as a body while the tissue around deforms.
TEST(Tissue, RigidInclusionStaysRigid)
{
  Grid grid;
  grid.Dims[0] = grid.Dims[1] = grid.Dims[2] = 12;
  auto lattice = MakeLattice(grid, Limits());
  vtkNew<vtkChainMailTissueTable> table;
  Limits soft;
  soft.Compression = { { 0.6, 0.6, 0.6 } };
  soft.Stretch = { { 1.5, 1.5, 1.5 } };
  soft.Shear = { { 0.3, 0.3, 0.3 } };
  ASSERT_TRUE(table->SetTissue(MakeTissue(1, soft)));
  ASSERT_TRUE(table->SetTissue(MakeTissue(2, Rigid())));
  std::vector<int> label(grid.Size(), 1);
  for (int k = 4; k < 8; ++k)
  {
    for (int j = 4; j < 8; ++j)
    {
      for (int i = 4; i < 8; ++i)
      {
        label[grid.Id(i, j, k)] = 2;
      }
    }
  }
  ASSERT_TRUE(lattice->SetMaterials(Labels(grid, label), table, nullptr));
  const std::vector<Vec3> rest = Positions(lattice->GetPoints());
  // Drag a soft corner far enough that the inclusion has to follow.
  const double target[3] = { 25.0, 20.0, 18.0 };
  ASSERT_EQ(1.0, lattice->Move(11, 11, 11, target));
  const std::vector<Vec3> x = Positions(lattice->GetPoints());
  const Vec3 shift = { { x[grid.Id(4, 4, 4)][0] - rest[grid.Id(4, 4, 4)][0],
    x[grid.Id(4, 4, 4)][1] - rest[grid.Id(4, 4, 4)][1],
    x[grid.Id(4, 4, 4)][2] - rest[grid.Id(4, 4, 4)][2] } };
  EXPECT_GT(std::abs(shift[0]) + std::abs(shift[1]) + std::abs(shift[2]), 1.0);
  for (long id = 0; id < grid.Size(); ++id)
  {
    if (label[id] == 2)
    {
      for (int c = 0; c < 3; ++c)
      {
        ASSERT_NEAR(rest[id][c] + shift[c], x[id][c], 1e-9) << "inclusion element " << id;
      }
    }
  }
  // The soft tissue did deform: some soft link is off its rest vector.
  double softStrain = 0.0;
  for (int i = 0; i + 1 < 12; ++i)
  {
    softStrain =
      std::max(softStrain, std::abs(x[grid.Id(i + 1, 11, 11)][0] - x[grid.Id(i, 11, 11)][0] - 1.0));
  }
  EXPECT_GT(softStrain, 0.2);
  std::vector<Limits> byLabel = { Limits(), soft, Rigid() };
  EXPECT_LE(MaxViolationMixed(grid, byLabel, label, x), 1e-9);
}

// A U shape: pulling one arm reaches the other arm around the bend; a separate block that
// touches nothing stays where it is.
TEST(Tissue, MotionReachesAroundUShapeAndNotDisconnectedParts)
{
  Grid grid;
  grid.Dims[0] = 12;
  grid.Dims[1] = 10;
  grid.Dims[2] = 3;
  std::vector<int> mask(grid.Size(), 0);
  for (int k = 0; k < 3; ++k)
  {
    for (int j = 0; j < 10; ++j)
    {
      for (int i = 0; i < 12; ++i)
      {
        const bool bottom = j < 3 && i < 9;
        const bool leftArm = i < 3 && j < 10;
        const bool rightArm = i >= 6 && i < 9 && j < 10;
        const bool island = i >= 10 && j >= 4 && j < 7;
        mask[grid.Id(i, j, k)] = (bottom || leftArm || rightArm || island) ? 1 : 0;
      }
    }
  }
  Limits limits;
  auto lattice = MakeLattice(grid, limits);
  vtkNew<vtkUnsignedCharArray> maskArray;
  maskArray->SetNumberOfTuples(grid.Size());
  for (long id = 0; id < grid.Size(); ++id)
  {
    maskArray->SetValue(id, mask[id]);
  }
  ASSERT_TRUE(lattice->SetMaterials(nullptr, nullptr, maskArray));
  const std::vector<Vec3> rest = Positions(lattice->GetPoints());
  // Pull the top of the left arm upward: the bottom and then the right arm must follow.
  const double target[3] = { 1.0, 30.0, 1.0 };
  ASSERT_EQ(1.0, lattice->Move(1, 9, 1, target));
  const std::vector<Vec3> x = Positions(lattice->GetPoints());
  EXPECT_GT(x[grid.Id(7, 9, 1)][1] - rest[grid.Id(7, 9, 1)][1], 1.0) << "right arm tip";
  for (long id = 0; id < grid.Size(); ++id)
  {
    const int i = static_cast<int>(id % 12);
    if (!mask[id] || i >= 10)
    {
      EXPECT_EQ(rest[id], x[id]) << "element " << id << " moved without a link to the grab";
    }
  }
  std::vector<Limits> byLabel = { Limits(), limits };
  EXPECT_LE(MaxViolationMixed(grid, byLabel, mask, x), 1e-9);
}

// A ring (a square with a hole): motion goes around the hole both ways.
TEST(Tissue, RingAroundAHole)
{
  Grid grid;
  grid.Dims[0] = grid.Dims[1] = 9;
  std::vector<int> mask(grid.Size(), 1);
  for (int j = 2; j < 7; ++j)
  {
    for (int i = 2; i < 7; ++i)
    {
      mask[grid.Id(i, j, 0)] = 0;
    }
  }
  auto lattice = MakeLattice(grid, Limits());
  ASSERT_TRUE(lattice->SetMaterials(Labels(grid, mask), nullptr, nullptr));
  const double target[3] = { 4.0, -12.0, 0.0 };
  ASSERT_EQ(1.0, lattice->Move(4, 0, 0, target));
  const std::vector<Vec3> x = Positions(lattice->GetPoints());
  EXPECT_LT(x[grid.Id(4, 8, 0)][1], 8.0 - 1.0); // the far side came along
  std::vector<Limits> byLabel = { Limits(), Limits() };
  EXPECT_LE(MaxViolationMixed(grid, byLabel, mask, x), 1e-9);
  EXPECT_EQ(4.0, x[grid.Id(4, 4, 0)][1]); // a grid point in the hole keeps its position
}

TEST(Tissue, LabelMissingFromTableIsRefused)
{
  Grid grid;
  grid.Dims[0] = grid.Dims[1] = 3;
  auto lattice = MakeLattice(grid, Limits());
  vtkNew<vtkChainMailTissueTable> table;
  ASSERT_TRUE(table->SetTissue(MakeTissue(1, Limits())));
  std::vector<int> label(grid.Size(), 1);
  label[4] = 7;
  EXPECT_FALSE(lattice->SetMaterials(Labels(grid, label), table, nullptr));
  EXPECT_NE(std::string::npos, lattice->GetLastError().find("label 7"));
}

//------------------------------------------------------------------------------
namespace
{
// Distance of x from the rest shape translated by the mean displacement (best fit).
double DistanceToTranslatedRest(const std::vector<Vec3>& rest, const std::vector<Vec3>& x)
{
  Vec3 mean = { { 0, 0, 0 } };
  for (size_t id = 0; id < x.size(); ++id)
  {
    for (int c = 0; c < 3; ++c)
    {
      mean[c] += (x[id][c] - rest[id][c]) / x.size();
    }
  }
  double worst = 0.0;
  for (size_t id = 0; id < x.size(); ++id)
  {
    double d2 = 0.0;
    for (int c = 0; c < 3; ++c)
    {
      const double d = x[id][c] - rest[id][c] - mean[c];
      d2 += d * d;
    }
    worst = std::max(worst, std::sqrt(d2));
  }
  return worst;
}

vtkSmartPointer<vtkChainMailLattice> Deformed(const Grid& grid, const double ec[3],
  const double es[3], const double esh[3], double rate, bool useFloat = false)
{
  auto lattice = MakeLattice(grid, Limits(), useFloat);
  EXPECT_TRUE(lattice->SetElasticLimits(ec, es, esh)) << lattice->GetLastError();
  lattice->SetRelaxationRate(rate);
  const double pull[3] = { 14.0, 12.0, 9.0 };
  EXPECT_EQ(1.0, lattice->Move(9, 9, 5, pull));
  const double push[3] = { 2.0, -1.0, 1.0 };
  EXPECT_EQ(1.0, lattice->Move(0, 0, 0, push));
  return lattice;
}
}

TEST(Relaxation, FullyElasticReturnsToRestAndEnergyNeverIncreases)
{
  Grid grid;
  grid.Dims[0] = grid.Dims[1] = 10;
  grid.Dims[2] = 6;
  const double ec[3] = { 1, 1, 1 }, es[3] = { 1, 1, 1 }, esh[3] = { 0, 0, 0 };
  auto lattice = Deformed(grid, ec, es, esh, 1.0);
  const std::vector<Vec3> rest = Positions(lattice->GetRestPoints());
  EXPECT_GT(DistanceToTranslatedRest(rest, Positions(lattice->GetPoints())), 1.0);
  double energy = lattice->GetEnergy();
  EXPECT_GT(energy, 1.0);
  Limits limits;
  int sweeps = 0;
  while (sweeps < 5000)
  {
    const int done = lattice->Relax(1, 1e-9);
    if (done == 0)
    {
      break;
    }
    sweeps += done;
    const double e = lattice->GetEnergy();
    ASSERT_LE(e, energy * (1 + 1e-12) + 1e-15) << "sweep " << sweeps;
    energy = e;
    ASSERT_LE(MaxViolation(grid, limits, Positions(lattice->GetPoints())), 1e-9);
  }
  EXPECT_LT(DistanceToTranslatedRest(rest, Positions(lattice->GetPoints())), 1e-3);
  EXPECT_LT(energy, 1e-6);
}

// Float lattices relax through the vectorised interior-row kernel: the same properties, and
// the same result as the double (scalar) kernel up to float rounding.
TEST(Relaxation, FloatKernelMatchesDoubleAndKeepsTheProperties)
{
  Grid grid;
  grid.Dims[0] = 17; // odd and even rows, blocks and tails
  grid.Dims[1] = 10;
  grid.Dims[2] = 7;
  const double ec[3] = { 0.95, 1, 1 }, es[3] = { 1.05, 1, 1 }, esh[3] = { 0.02, 0, 0 };
  auto single = Deformed(grid, ec, es, esh, 0.8, true);
  auto twice = Deformed(grid, ec, es, esh, 0.8, false);
  double energy = single->GetEnergy();
  const Vec3 heldAt = Positions(single->GetPoints())[grid.Id(9, 9, 5)];
  for (int sweep = 0; sweep < 60; ++sweep)
  {
    single->Relax(1, 0.0, grid.Id(9, 9, 5));
    twice->Relax(1, 0.0, grid.Id(9, 9, 5));
    const double e = single->GetEnergy();
    ASSERT_LE(e, energy * (1 + 1e-5) + 1e-9) << "sweep " << sweep;
    energy = e;
    ASSERT_LE(single->GetMaxLimitViolation(), 1e-4);
  }
  const std::vector<Vec3> a = Positions(single->GetPoints());
  const std::vector<Vec3> b = Positions(twice->GetPoints());
  const std::vector<Vec3> start = Positions(Deformed(grid, ec, es, esh, 0.8, true)->GetPoints());
  auto worstChange = [&](const std::vector<Vec3>& x)
  {
    double most = 0.0;
    for (size_t id = 0; id < x.size(); ++id)
    {
      for (int c = 0; c < 3; ++c)
      {
        most = std::max(most, std::abs(x[id][c] - start[id][c]));
      }
    }
    return most;
  };
  double worst = 0.0;
  for (size_t id = 0; id < a.size(); ++id)
  {
    for (int c = 0; c < 3; ++c)
    {
      worst = std::max(worst, std::abs(a[id][c] - b[id][c]));
    }
  }
  EXPECT_LT(worst, 1e-3);
  EXPECT_EQ(heldAt, a[grid.Id(9, 9, 5)]); // the held element stays
  EXPECT_GT(worstChange(a), 0.1);
  // Deterministic for any number of threads, also in float.
  std::vector<std::vector<Vec3>> runs;
  for (int threads : { 1, 2 })
  {
    vtkSMPTools::Initialize(threads);
    auto lattice = Deformed(grid, ec, es, esh, 0.8, true);
    lattice->Relax(20, 0.0);
    runs.push_back(Positions(lattice->GetPoints()));
  }
  EXPECT_EQ(runs[0], runs[1]);
}

TEST(Relaxation, WideKernelsEqualTheFourLaneKernel)
{
  // Long interior rows (16-, 8- and 4-lane blocks, scalar tails) and a held element in the
  // middle of one; CHAINMAIL_NO_AVX512 stops at 8 lanes, CHAINMAIL_NO_AVX at 4.
  Grid grid;
  grid.Dims[0] = 61;
  grid.Dims[1] = 10;
  grid.Dims[2] = 8;
  const double ec[3] = { 0.95, 1, 1 }, es[3] = { 1.05, 1, 1 }, esh[3] = { 0.02, 0, 0 };
  const vtkIdType held = grid.Id(30, 4, 4);
  std::vector<std::vector<Vec3>> runs;
  for (const char* disable : { "", "CHAINMAIL_NO_AVX512", "CHAINMAIL_NO_AVX" })
  {
    if (*disable)
    {
      ::setenv(disable, "1", 1);
    }
    auto lattice = Deformed(grid, ec, es, esh, 0.8, true);
    lattice->Relax(25, 0.0, held);
    runs.push_back(Positions(lattice->GetPoints()));
    if (*disable)
    {
      ::unsetenv(disable);
    }
  }
  EXPECT_EQ(runs[0], runs[2]);
  EXPECT_EQ(runs[1], runs[2]);
  EXPECT_EQ(runs[0][held], Positions(Deformed(grid, ec, es, esh, 0.8, true)->GetPoints())[held]);
}

TEST(Relaxation, FullyPlasticKeepsItsShape)
{
  Grid grid;
  grid.Dims[0] = grid.Dims[1] = 10;
  grid.Dims[2] = 6;
  const Limits l;
  auto lattice = Deformed(grid, l.Compression.data(), l.Stretch.data(), l.Shear.data(), 1.0);
  const std::vector<Vec3> before = Positions(lattice->GetPoints());
  EXPECT_EQ(0.0, lattice->GetEnergy());
  lattice->Relax(100, 1e-9);
  EXPECT_EQ(before, Positions(lattice->GetPoints()));
}

TEST(Relaxation, PartlyPlasticKeepsPartOfTheDeformation)
{
  Grid grid;
  grid.Dims[0] = grid.Dims[1] = 10;
  grid.Dims[2] = 6;
  const double ec[3] = { 0.9, 0.9, 0.9 }, es[3] = { 1.1, 1.1, 1.1 }, esh[3] = { 0.05, 0.05, 0.05 };
  auto lattice = Deformed(grid, ec, es, esh, 1.0);
  const std::vector<Vec3> rest = Positions(lattice->GetRestPoints());
  const double deformed = DistanceToTranslatedRest(rest, Positions(lattice->GetPoints()));
  lattice->Relax(5000, 1e-10);
  const double kept = DistanceToTranslatedRest(rest, Positions(lattice->GetPoints()));
  EXPECT_LT(kept, 0.9 * deformed);
  EXPECT_GT(kept, 0.1);
  EXPECT_LT(lattice->GetEnergy(), 1e-6);
  // Every link ends inside its elastic range (the dead zone), up to the tolerance.
  const std::vector<Vec3> x = Positions(lattice->GetPoints());
  Limits elastic;
  elastic.Compression = { { 0.9, 0.9, 0.9 } };
  elastic.Stretch = { { 1.1, 1.1, 1.1 } };
  elastic.Shear = { { 0.05, 0.05, 0.05 } };
  EXPECT_LE(MaxViolation(grid, elastic, x), 1e-3);
}

TEST(Relaxation, RigidMovesNothing)
{
  Grid grid;
  grid.Dims[0] = grid.Dims[1] = grid.Dims[2] = 6;
  const Limits r = Rigid();
  auto lattice = MakeLattice(grid, r);
  const double target[3] = { 3, 4, 5 };
  lattice->Move(2, 2, 2, target);
  const std::vector<Vec3> before = Positions(lattice->GetPoints());
  lattice->Relax(50, 0.0);
  EXPECT_EQ(before, Positions(lattice->GetPoints()));
}

TEST(Relaxation, HeldAndPinnedElementsStayAndLimitsHold)
{
  Grid grid;
  grid.Dims[0] = grid.Dims[1] = 8;
  grid.Dims[2] = 5;
  auto lattice = MakeLattice(grid, Limits());
  vtkNew<vtkUnsignedCharArray> pins;
  pins->SetNumberOfTuples(grid.Size());
  pins->FillValue(0);
  pins->SetValue(0, 1);
  ASSERT_TRUE(lattice->SetPinned(pins));
  const double target[3] = { 8.0, 8.0, 4.5 }; // within reach of the pinned corner
  ASSERT_EQ(1.0, lattice->Move(7, 7, 4, target));
  const vtkIdType held = grid.Id(7, 7, 4);
  EXPECT_GT(lattice->Relax(200, 1e-9, held), 0);
  const std::vector<Vec3> x = Positions(lattice->GetPoints());
  EXPECT_EQ((Vec3{ { 8.0, 8.0, 4.5 } }), x[held]);
  EXPECT_EQ((Vec3{ { 0.0, 0.0, 0.0 } }), x[0]);
  EXPECT_LE(MaxViolation(grid, Limits(), x), 1e-9);
}

TEST(Relaxation, DeterministicForAnyThreadCount)
{
  Grid grid;
  grid.Dims[0] = grid.Dims[1] = grid.Dims[2] = 16;
  std::vector<std::vector<Vec3>> results;
  for (int threads : { 1, 2, 4 })
  {
    vtkSMPTools::Initialize(threads);
    const double ec[3] = { 1, 1, 1 }, es[3] = { 1, 1, 1 }, esh[3] = { 0, 0, 0 };
    auto lattice = Deformed(grid, ec, es, esh, 0.7);
    lattice->Relax(25, 0.0);
    results.push_back(Positions(lattice->GetPoints()));
  }
  vtkSMPTools::Initialize(0);
  EXPECT_EQ(results[0], results[1]);
  EXPECT_EQ(results[0], results[2]);
}

TEST(Relaxation, OnlyTheDeformedRegionIsSwept)
{
  Grid grid;
  grid.Dims[0] = grid.Dims[1] = grid.Dims[2] = 21;
  auto lattice = MakeLattice(grid, Limits());
  EXPECT_EQ(0, lattice->Relax(10, 1e-9)); // at rest: nothing to do
  // A nudge beyond the shear slack moves the grabbed element and its four j/k neighbours.
  const double nudge[3] = { 10.15, 10.0, 10.0 };
  ASSERT_EQ(1.0, lattice->Move(10, 10, 10, nudge));
  EXPECT_EQ(5, lattice->GetLastMovedCount());
  int region[6];
  lattice->GetRelaxationRegion(region);
  EXPECT_EQ((std::array<int, 6>{ { 10, 10, 9, 11, 9, 11 } }),
    (std::array<int, 6>{ { region[0], region[1], region[2], region[3], region[4], region[5] } }));
  const vtkIdType held = grid.Id(10, 10, 10);
  for (int sweep = 1; sweep <= 4; ++sweep)
  {
    ASSERT_EQ(1, lattice->Relax(1, 1e-12, held));
    lattice->GetRelaxationRegion(region);
    // The region grows by at most one layer a sweep.
    EXPECT_GE(region[0], 10 - sweep);
    EXPECT_LE(region[1], 10 + sweep);
    EXPECT_GE(region[2], 9 - sweep);
    EXPECT_LE(region[5], 11 + sweep);
  }
  const std::vector<Vec3> x = Positions(lattice->GetPoints());
  EXPECT_EQ((Vec3{ { 0, 0, 0 } }), x[0]); // far corner untouched so far
  EXPECT_LE(MaxViolation(grid, Limits(), x), 1e-9);
}

//------------------------------------------------------------------------------
TEST(Collision, WallsStopTheObjectAtTheLargestStep)
{
  Grid grid;
  grid.Dims[0] = grid.Dims[1] = grid.Dims[2] = 5;
  auto lattice = MakeLattice(grid, Rigid());
  const double walls[6] = { -1, 10, -1, 6, -1, 6 };
  ASSERT_TRUE(lattice->SetWalls(walls));
  const double target[3] = { 20.0, 0.0, 0.0 }; // the rigid body can go 6 of 20 in x
  const double f = lattice->Move(0, 0, 0, target);
  EXPECT_NEAR(6.0 / 20.0, f, 1e-3);
  EXPECT_LE(f, 6.0 / 20.0 + 1e-12);
  const std::vector<Vec3> x = Positions(lattice->GetPoints());
  for (const Vec3& p : x)
  {
    EXPECT_LE(p[0], 10.0);
  }
  const double tight[6] = { -1, 8, -1, 6, -1, 6 };
  EXPECT_FALSE(lattice->SetWalls(tight)); // the current shape is not inside
  EXPECT_NE(std::string::npos, lattice->GetLastError().find("collides"));
}

// The general path against walls and pins (two tissues, a hole): the move goes the largest
// permissible step (from a dry run of the exact search, not a bisection), and what it does
// is the exact definition at that step; 1% further is blocked.
TEST(Collision, GeneralPathWallsAndPinsGoTheLargestStep)
{
  std::mt19937 rng(99);
  Grid grid;
  grid.Dims[0] = 9;
  grid.Dims[1] = 8;
  grid.Dims[2] = 7;
  std::vector<Limits> byLabel = { Limits(), Limits(), RandomLimits(rng), Rigid() };
  std::vector<int> label(grid.Size());
  for (int& l : label)
  {
    const unsigned r = rng() % 10;
    l = r < 1 ? 0 : (r < 6 ? 1 : (r < 9 ? 2 : 3));
  }
  auto make = [&]()
  {
    auto lattice = MakeLattice(grid, Limits());
    vtkNew<vtkChainMailTissueTable> table;
    for (int l = 1; l <= 3; ++l)
    {
      EXPECT_TRUE(table->SetTissue(MakeTissue(l, byLabel[l])));
    }
    EXPECT_TRUE(lattice->SetMaterials(Labels(grid, label), table, nullptr));
    const double walls[6] = { -2, 10, -2, 9, -1.5, 7.5 };
    EXPECT_TRUE(lattice->SetWalls(walls));
    vtkNew<vtkUnsignedCharArray> pins;
    pins->SetNumberOfTuples(grid.Size());
    pins->FillValue(0);
    pins->SetValue(grid.Id(0, 7, 6), 1);
    EXPECT_TRUE(lattice->SetPinned(pins));
    return lattice;
  };
  auto lattice = make();
  std::vector<std::pair<std::array<int, 3>, Vec3>> history; // the steps taken
  int blocked = 0;
  for (int move = 0; move < 60; ++move)
  {
    long g;
    do
    {
      g = rng() % grid.Size();
    } while (!label[g] || g == grid.Id(0, 7, 6));
    const int ijk[3] = { static_cast<int>(g % grid.Dims[0]),
      static_cast<int>((g / grid.Dims[0]) % grid.Dims[1]),
      static_cast<int>(g / (grid.Dims[0] * grid.Dims[1])) };
    const std::vector<Vec3> before = Positions(lattice->GetPoints());
    Vec3 target = before[g];
    std::uniform_real_distribution<double> d(-6.0, 6.0);
    for (double& v : target)
    {
      v += d(rng);
    }
    const double f = lattice->Move(ijk[0], ijk[1], ijk[2], target.data());
    ASSERT_GE(f, 0.0);
    const std::vector<Vec3> after = Positions(lattice->GetPoints());
    Vec3 reached;
    for (int c = 0; c < 3; ++c)
    {
      reached[c] = before[g][c] + f * (target[c] - before[g][c]);
    }
    if (f > 0.0)
    {
      const std::vector<Vec3> expected = ExactDefinition(grid, byLabel, label, before, g, reached);
      long where = -1;
      ASSERT_LE(MaxDifference(after, expected, where), 1e-9) << "move " << move << " at " << where;
    }
    ASSERT_EQ(before[grid.Id(0, 7, 6)], after[grid.Id(0, 7, 6)]);
    for (long id = 0; id < grid.Size(); ++id)
    {
      ASSERT_TRUE(!label[id] ||
        (after[id][0] >= -2 && after[id][0] <= 10 && after[id][1] >= -2 && after[id][1] <= 9 &&
          after[id][2] >= -1.5 && after[id][2] <= 7.5));
    }
    if (f < 1.0)
    {
      ++blocked;
      EXPECT_LE(lattice->GetLastAttemptCount(), 2) << "move " << move;
      Vec3 further;
      for (int c = 0; c < 3; ++c)
      {
        further[c] = before[g][c] + std::min(1.0, f + 0.01) * (target[c] - before[g][c]);
      }
      // A fresh object replays the steps taken so far, then tries 1% further.
      auto probe = make();
      for (const auto& h : history)
      {
        ASSERT_EQ(1.0, probe->Move(h.first[0], h.first[1], h.first[2], h.second.data()));
      }
      ASSERT_EQ(before, Positions(probe->GetPoints()));
      EXPECT_LT(probe->Move(ijk[0], ijk[1], ijk[2], further.data()), 1.0) << "move " << move;
    }
    history.push_back({ { ijk[0], ijk[1], ijk[2] }, reached });
  }
  EXPECT_GT(blocked, 10);
}

TEST(Collision, SpherePlaneAndBooleanObstacles)
{
  std::mt19937 rng(5);
  Grid grid;
  grid.Dims[0] = grid.Dims[1] = 8;
  grid.Dims[2] = 4;
  vtkNew<vtkSphere> sphere;
  sphere->SetCenter(3.5, 3.5, 9.0);
  sphere->SetRadius(3.0);
  vtkNew<vtkPlane> floor;
  floor->SetOrigin(0, 0, -2.0);
  floor->SetNormal(0, 0, 1);
  vtkNew<vtkSphere> a, b;
  a->SetCenter(-6, 3.5, 1.5);
  a->SetRadius(3);
  b->SetCenter(-6, 3.5, 4.5);
  b->SetRadius(3);
  vtkNew<vtkImplicitBoolean> pair; // the union of two balls: inside is where min < 0
  pair->SetOperationTypeToUnion();
  pair->AddFunction(a);
  pair->AddFunction(b);
  int blocked = 0;
  for (int trial = 0; trial < 40; ++trial)
  {
    auto lattice = MakeLattice(grid, RandomLimits(rng));
    ASSERT_TRUE(lattice->AddObstacle(sphere));
    ASSERT_TRUE(lattice->AddObstacle(floor));
    ASSERT_TRUE(lattice->AddObstacle(pair));
    for (int move = 0; move < 5; ++move)
    {
      const int g[3] = { static_cast<int>(rng() % 8), static_cast<int>(rng() % 8),
        static_cast<int>(rng() % 4) };
      const Vec3 target = RandomTarget(rng, grid, 0.8);
      const double f = lattice->Move(g[0], g[1], g[2], target.data());
      ASSERT_GE(f, 0.0);
      blocked += f < 1.0;
      for (const Vec3& p : Positions(lattice->GetPoints()))
      {
        ASSERT_GE(sphere->EvaluateFunction(p[0], p[1], p[2]), 0.0);
        ASSERT_GE(floor->EvaluateFunction(p[0], p[1], p[2]), 0.0);
        ASSERT_GE(pair->EvaluateFunction(p[0], p[1], p[2]), 0.0);
      }
      ASSERT_LE(lattice->GetMaxLimitViolation(), 1e-9);
    }
  }
  EXPECT_GT(blocked, 10);
}

namespace
{
// Counts its evaluations: an obstacle the reach bound culls is never evaluated during a move.
template <typename Base>
class Counting : public Base
{
public:
  static Counting* New()
  {
    auto* f = new Counting;
    f->InitializeObjectBase();
    return f;
  }
  using Base::EvaluateFunction;
  double EvaluateFunction(double x[3]) override
  {
    ++this->Calls;
    return this->Base::EvaluateFunction(x);
  }
  long Calls = 0;
};

vtkSmartPointer<vtkPlanes> Slab(double x0, double x1)
{
  // x0 <= x <= x1, as inward-pointing... vtkPlanes' inside is where every plane is negative.
  vtkNew<vtkPoints> points;
  points->InsertNextPoint(x0, 0, 0);
  points->InsertNextPoint(x1, 0, 0);
  vtkNew<vtkDoubleArray> normals;
  normals->SetNumberOfComponents(3);
  normals->InsertNextTuple3(-1, 0, 0);
  normals->InsertNextTuple3(1, 0, 0);
  auto planes = vtkSmartPointer<vtkPlanes>::New();
  planes->SetPoints(points);
  planes->SetNormals(normals);
  return planes;
}
}

TEST(Collision, BoxPlanesQuadricCylinderObstacles)
{
  // Each stops the object when it lies in the way, and is never evaluated during a move when
  // the reach bound rules it out.
  std::mt19937 rng(11);
  Grid grid;
  grid.Dims[0] = grid.Dims[1] = grid.Dims[2] = 6;
  auto box = vtkSmartPointer<Counting<vtkBox>>::New();
  auto planes = vtkSmartPointer<Counting<vtkPlanes>>::New();
  auto quadric = vtkSmartPointer<Counting<vtkQuadric>>::New();
  auto cylinder = vtkSmartPointer<Counting<vtkCylinder>>::New();
  auto place = [&](double shift)
  {
    box->SetBounds(7 + shift, 9 + shift, -10, 20, -10, 20);           // a wall of a box at +x
    vtkSmartPointer<vtkPlanes> slab = Slab(-4 - shift, -2.5 - shift); // a slab at -x
    planes->SetPoints(slab->GetPoints());
    planes->SetNormals(slab->GetNormals());
    // Inside a ball at +y as a quadric: (x-2.5)^2 + (y-9-s)^2 + (z-2.5)^2 - 9.
    const double cy = 9 + shift;
    quadric->SetCoefficients(1, 1, 1, 0, 0, 0, -5, -2 * cy, -5, 2.5 * 2.5 * 2 + cy * cy - 9);
    cylinder->SetCenter(2.5, -4 - shift, 2.5); // a cylinder along z at -y
    cylinder->SetAxis(0, 0, 1);
    cylinder->SetRadius(2.0);
  };
  for (double shift : { 0.0, 1000.0 })
  {
    place(shift);
    int blocked = 0;
    for (int trial = 0; trial < 20; ++trial)
    {
      auto lattice = MakeLattice(grid, RandomLimits(rng));
      for (vtkImplicitFunction* f :
        std::initializer_list<vtkImplicitFunction*>{ box, planes, quadric, cylinder })
      {
        ASSERT_TRUE(lattice->AddObstacle(f))
          << f->GetClassName() << ": " << lattice->GetLastError();
      }
      box->Calls = planes->Calls = quadric->Calls = cylinder->Calls = 0;
      for (int move = 0; move < 4; ++move)
      {
        const int g[3] = { static_cast<int>(rng() % 6), static_cast<int>(rng() % 6),
          static_cast<int>(rng() % 6) };
        const Vec3 target = RandomTarget(rng, grid, 1.2);
        const double f = lattice->Move(g[0], g[1], g[2], target.data());
        ASSERT_GE(f, 0.0);
        blocked += f < 1.0;
        for (const Vec3& p : Positions(lattice->GetPoints()))
        {
          for (vtkImplicitFunction* o :
            std::initializer_list<vtkImplicitFunction*>{ box, planes, quadric, cylinder })
          {
            ASSERT_GE(o->FunctionValue(p[0], p[1], p[2]), 0.0) << o->GetClassName();
          }
        }
      }
      if (shift > 0)
      {
        // FunctionValue above counts too: only the moves' evaluations matter here.
        EXPECT_EQ(box->Calls + planes->Calls + quadric->Calls + cylinder->Calls,
          4L * 4 * static_cast<long>(grid.Size()));
      }
    }
    if (shift == 0)
    {
      EXPECT_GT(blocked, 5);
    }
  }
}

TEST(Collision, TransformedObstaclesAreCulledThroughTheirTransform)
{
  // A box turned 30 degrees about z: in the way it stops the object; moved far off by its
  // transform it is never evaluated during a move.
  std::mt19937 rng(13);
  Grid grid;
  grid.Dims[0] = grid.Dims[1] = grid.Dims[2] = 6;
  auto box = vtkSmartPointer<Counting<vtkBox>>::New();
  box->SetBounds(-1, 1, -1, 1, -20, 20);
  for (double far : { 0.0, 500.0 })
  {
    vtkNew<vtkTransform> transform; // world -> box coordinates
    transform->RotateZ(30);
    transform->Translate(-8.5 - far, -2.5, 0);
    box->SetTransform(transform);
    int blocked = 0;
    for (int trial = 0; trial < 20; ++trial)
    {
      auto lattice = MakeLattice(grid, RandomLimits(rng));
      ASSERT_TRUE(lattice->AddObstacle(box)) << lattice->GetLastError();
      box->Calls = 0;
      for (int move = 0; move < 4; ++move)
      {
        const int g[3] = { static_cast<int>(rng() % 6), static_cast<int>(rng() % 6),
          static_cast<int>(rng() % 6) };
        Vec3 target = RandomTarget(rng, grid, 1.2);
        target[0] += 2.0;
        const double f = lattice->Move(g[0], g[1], g[2], target.data());
        ASSERT_GE(f, 0.0);
        blocked += f < 1.0;
      }
      if (far > 0)
      {
        EXPECT_EQ(box->Calls, 0);
      }
      for (const Vec3& p : Positions(lattice->GetPoints()))
      {
        ASSERT_GE(box->FunctionValue(p[0], p[1], p[2]), 0.0);
      }
    }
    if (far == 0)
    {
      EXPECT_GT(blocked, 5);
    }
  }
}

TEST(Collision, LargestStepAgainstAPlaneIsExactWithinTolerance)
{
  Grid grid;
  grid.Dims[0] = grid.Dims[1] = grid.Dims[2] = 6;
  auto lattice = MakeLattice(grid, Limits());
  vtkNew<vtkPlane> wall;
  wall->SetOrigin(0, 0, -3.0);
  wall->SetNormal(0, 0, 1);
  ASSERT_TRUE(lattice->AddObstacle(wall));
  // Push the top centre straight down; the bottom layer reaches z = -3 when the column
  // is fully compressed: top z = -3 + 5 * 0.8 = 1, a step of 4 out of 10.
  const double target[3] = { 2.0, 2.0, -5.0 };
  const double f = lattice->Move(2, 2, 5, target);
  EXPECT_LE(f, 0.4 + 1e-12);
  EXPECT_GE(f, 0.4 - 1e-3);
}

TEST(Collision, TwoObjectsDoNotInterpenetrate)
{
  Grid left, right;
  left.Dims[0] = left.Dims[1] = left.Dims[2] = 5;
  right = left;
  right.Origin = { { 6.0, 0.0, 0.0 } };
  auto a = MakeLattice(left, Limits());
  auto b = MakeLattice(right, Limits());
  ASSERT_TRUE(a->AddCollider(b));
  ASSERT_TRUE(b->AddCollider(a));
  // Drive a's right face into b.
  const double target[3] = { 12.0, 2.0, 2.0 };
  const double f = a->Move(4, 2, 2, target);
  EXPECT_LT(f, 1.0);
  EXPECT_GT(f, 0.0);
  for (const Vec3& p : Positions(a->GetPoints()))
  {
    ASSERT_FALSE(b->ContainsPoint(p.data()));
  }
  for (const Vec3& p : Positions(b->GetPoints()))
  {
    ASSERT_FALSE(a->ContainsPoint(p.data()));
  }
  const double deep[3] = { 8.0, 2.0, 2.0 };
  EXPECT_TRUE(b->ContainsPoint(deep));
  // Overlapping objects cannot be made colliders.
  Grid overlap = left;
  overlap.Origin = { { 2.5, 0.5, 0.5 } };
  auto c = MakeLattice(overlap, Limits());
  EXPECT_FALSE(c->AddCollider(a));
}

TEST(Collision, ObstacleContainingTheRestShapeIsRefused)
{
  Grid grid;
  grid.Dims[0] = grid.Dims[1] = grid.Dims[2] = 4;
  auto lattice = MakeLattice(grid, Limits());
  vtkNew<vtkSphere> sphere;
  sphere->SetCenter(1.5, 1.5, 1.5);
  sphere->SetRadius(1.0);
  EXPECT_FALSE(lattice->AddObstacle(sphere));
  EXPECT_NE(std::string::npos, lattice->GetLastError().find("collides"));
  EXPECT_EQ(0, lattice->GetNumberOfObstacles());
}

//------------------------------------------------------------------------------
TEST(TissueTable, ParsesTheDocumentedFormat)
{
  vtkNew<vtkChainMailTissueTable> table;
  ASSERT_TRUE(table->ParseJSON(R"({"tissues": [
    {"label": 1, "name": "soft tissue", "color": [0.9, 0.6, 0.5], "compression": 0.8,
     "stretch": 1.2, "shear": 0.1, "elastic_compression": 1.0, "elastic_stretch": 1.0,
     "elastic_shear": 0.0, "relaxation": 0.5},
    {"label": 4, "name": "muscle", "compression": [0.9, 0.7, 0.7], "stretch": [1.1, 1.4, 1.4],
     "shear": 0.2, "future_key": "ignored"}]})"))
    << table->GetLastError();
  ASSERT_EQ(2, table->GetNumberOfTissues());
  const auto* muscle = table->FindTissue(4);
  ASSERT_NE(nullptr, muscle);
  EXPECT_EQ("muscle", muscle->Name);
  EXPECT_EQ(0.7, muscle->Compression[1]);
  EXPECT_EQ(1.4, muscle->Stretch[2]);
  EXPECT_EQ(0.2, muscle->Shear[0]);
  EXPECT_EQ(0.5, muscle->Relaxation);
  // Round trip.
  vtkNew<vtkChainMailTissueTable> copy;
  ASSERT_TRUE(copy->ParseJSON(table->ToJSON()));
  EXPECT_EQ(table->ToJSON(), copy->ToJSON());
}

TEST(TissueTable, BadTablesNameTheProblem)
{
  vtkNew<vtkChainMailTissueTable> table;
  EXPECT_FALSE(table->ParseJSON("{\"tissues\": [ {\"label\": 1,"));
  EXPECT_NE(std::string::npos, table->GetLastError().find("invalid JSON"));
  EXPECT_FALSE(table->ParseJSON(R"({"tissues": [{"label": 3, "name": "bone", "stretch": 0.5}]})"));
  EXPECT_NE(std::string::npos, table->GetLastError().find("tissue 3"));
  EXPECT_NE(std::string::npos, table->GetLastError().find("stretch"));
  EXPECT_FALSE(table->ParseJSON(R"({"tissues": [{"label": 2, "shear": [0.1, 0.2]}]})"));
  EXPECT_NE(std::string::npos, table->GetLastError().find("shear"));
  EXPECT_FALSE(table->ParseJSON(
    R"({"tissues": [{"label": 2, "compression": 0.8, "elastic_compression": 0.5}]})"));
  EXPECT_NE(std::string::npos, table->GetLastError().find("elastic_compression"));
  EXPECT_FALSE(table->ParseJSON(R"({"tissues": [{"label": 0}]})"));
  EXPECT_FALSE(table->ParseJSON(R"({"tissues": [{"name": "x"}]})"));
  EXPECT_FALSE(table->ParseJSON(R"({"tissues": [{"label": 1, "relaxation": 2}]})"));
  EXPECT_NE(std::string::npos, table->GetLastError().find("relaxation"));
  EXPECT_FALSE(table->ParseJSON(R"({"tissues": [{"label": 1}, {"label": 1}]})"));
  EXPECT_FALSE(table->ParseJSON(R"([1, 2])"));
  EXPECT_FALSE(table->ReadJSON("/nonexistent/table.json"));
}

TEST(Tissue, ReadJSONKeepsTheReasonApartFromThePath)
{
  vtkNew<vtkChainMailTissueTable> table;
  EXPECT_FALSE(table->ReadJSON("/nonexistent/table.json"));
  EXPECT_EQ(table->GetLastError(), "/nonexistent/table.json: cannot be read");
  EXPECT_EQ(table->GetLastErrorReason(), "cannot be read");
  const std::string path = ::testing::TempDir() + "/reason_table.json";
  std::ofstream(path) << R"({"tissues": [{"label": 1, "relaxation": 2}]})";
  EXPECT_FALSE(table->ReadJSON(path));
  EXPECT_FALSE(table->ParseJSON(R"({"tissues": [{"label": 1, "relaxation": 2}]})"));
  const std::string reason = table->GetLastError();
  EXPECT_FALSE(table->ReadJSON(path));
  EXPECT_EQ(table->GetLastErrorReason(), reason);
  EXPECT_EQ(table->GetLastError(), path + ": " + reason);
  std::ofstream(path) << R"({"tissues": [{"label": 1}]})";
  EXPECT_TRUE(table->ReadJSON(path)) << table->GetLastError();
  EXPECT_EQ(table->GetLastErrorReason(), "");
  std::remove(path.c_str());
}

// Points outside the object (label 0) are not elements: their coordinates are not checked,
// and the rest shape is checked against the table's limits, not the uniform ones.
TEST(Tissue, OnlyElementsAreCheckedAgainstTheirOwnLimits)
{
  Grid grid;
  grid.Dims[0] = 6;
  grid.Dims[1] = grid.Dims[2] = 3;
  auto points = MakePoints(grid);
  std::vector<int> label(grid.Size(), 1);
  for (int k = 0; k < 3; ++k)
  {
    for (int j = 0; j < 3; ++j)
    {
      label[grid.Id(5, j, k)] = 0;
      points->SetPoint(grid.Id(5, j, k), std::nan(""), 1e9, 0.0); // garbage outside
    }
  }
  // A stretched rest shape along i (spacing 1, 1, 1, 1.35 ...): fine for a tissue that
  // stretches 1.5, not for the uniform default 1.2.
  for (int k = 0; k < 3; ++k)
  {
    for (int j = 0; j < 3; ++j)
    {
      points->SetPoint(grid.Id(4, j, k), 4.35, j, k);
    }
  }
  vtkNew<vtkChainMailTissueTable> table;
  Limits stretchy;
  stretchy.Stretch = { { 1.5, 1.5, 1.5 } };
  ASSERT_TRUE(table->SetTissue(MakeTissue(1, stretchy)));
  vtkNew<vtkChainMailLattice> lattice;
  EXPECT_TRUE(lattice->Initialize(grid.Dims, points, Labels(grid, label), table, nullptr))
    << lattice->GetLastError();
  vtkNew<vtkChainMailLattice> uniform;
  EXPECT_FALSE(uniform->Initialize(grid.Dims, points, Labels(grid, label), nullptr, nullptr));
  EXPECT_NE(std::string::npos, uniform->GetLastError().find("violates"));
  const double target[3] = { 1.0, 1.0, 4.0 };
  EXPECT_EQ(1.0, lattice->Move(1, 1, 1, target));
}

//------------------------------------------------------------------------------
// Regressions found in review: each case once let an element through a constraint.

// The pre-move reach bound must hold for the stiffest tissue present, whatever else the
// table lists.
TEST(Collision, UnusedSoftTissueDoesNotWeakenTheWalls)
{
  Grid grid;
  grid.Dims[0] = 11;
  auto lattice = vtkSmartPointer<vtkChainMailLattice>::New();
  vtkNew<vtkChainMailTissueTable> table;
  ASSERT_TRUE(table->ParseJSON(
    R"({"tissues": [{"label": 1, "compression": 0.5}, {"label": 2, "compression": 0.95}]})"));
  ASSERT_TRUE(lattice->Initialize(
    grid.Dims, MakePoints(grid), Labels(grid, std::vector<int>(11, 2)), table, nullptr));
  const double walls[6] = { -100, 11, -1, 1, -1, 1 };
  ASSERT_TRUE(lattice->SetWalls(walls));
  const double push[3] = { 2.0, 0.0, 0.0 };
  lattice->Move(0, 0, 0, push);
  for (const Vec3& p : Positions(lattice->GetPoints()))
  {
    EXPECT_LE(p[0], 11.0);
  }
}

// Object bounds are not kept while nothing needs them; a later obstacle must not trust them.
TEST(Collision, ObstacleAddedAfterUnconstrainedMoves)
{
  Grid grid;
  grid.Dims[0] = 11;
  auto lattice = MakeLattice(grid, Limits());
  vtkNew<vtkSphere> far;
  far->SetCenter(1000, 0, 0);
  far->SetRadius(1);
  ASSERT_TRUE(lattice->AddObstacle(far));
  const double still[3] = { 0, 0, 0 };
  lattice->Move(0, 0, 0, still);
  lattice->RemoveAllConstraints();
  const double away[3] = { -100, 0, 0 };
  lattice->Move(0, 0, 0, away);
  vtkNew<vtkSphere> ball;
  ball->SetCenter(-92, 0, 0);
  ball->SetRadius(0.1);
  ASSERT_TRUE(lattice->AddObstacle(ball)) << lattice->GetLastError();
  const double back[3] = { -80, 0, 0 };
  lattice->Move(10, 0, 0, back);
  for (const Vec3& p : Positions(lattice->GetPoints()))
  {
    EXPECT_GE(ball->EvaluateFunction(p[0], p[1], p[2]), 0.0);
  }
}

// A coarse object moving onto a much finer one: its big cells must not swallow the other's
// elements.
TEST(Collision, CoarseCellsDoNotSwallowAFineObject)
{
  Grid coarse, fine;
  coarse.Dims[0] = coarse.Dims[1] = coarse.Dims[2] = 2;
  coarse.Spacing = { { 10, 10, 10 } };
  fine = coarse;
  fine.Spacing = { { 0.05, 0.05, 0.05 } };
  fine.Origin = { { 10.24, 8.99, 5.0 } };
  auto a = MakeLattice(coarse, Limits());
  auto b = MakeLattice(fine, Limits());
  ASSERT_TRUE(a->AddCollider(b));
  const double target[3] = { 10.5, 10, 10 };
  EXPECT_LT(a->Move(1, 1, 1, target), 1.0);
  for (const Vec3& p : Positions(b->GetPoints()))
  {
    EXPECT_FALSE(a->ContainsPoint(p.data()));
  }
}

// Points not stored as xyz tuples (struct of arrays) still move.
TEST(Lattice, StructOfArraysPointsMove)
{
  Grid grid;
  grid.Dims[0] = 5;
  vtkNew<vtkSOADataArrayTemplate<double>> soa;
  soa->SetNumberOfComponents(3);
  soa->SetNumberOfTuples(5);
  for (int i = 0; i < 5; ++i)
  {
    soa->SetTuple3(i, i, 0, 0);
  }
  vtkNew<vtkPoints> points;
  points->SetData(soa);
  auto lattice = vtkSmartPointer<vtkChainMailLattice>::New();
  ASSERT_TRUE(lattice->Initialize(grid.Dims, points)) << lattice->GetLastError();
  const double target[3] = { -3, 0, 0 };
  ASSERT_EQ(1.0, lattice->Move(0, 0, 0, target));
  double p[3];
  lattice->GetPoints()->GetPoint(0, p);
  EXPECT_EQ(-3.0, p[0]);
  lattice->GetPoints()->GetPoint(1, p);
  EXPECT_NEAR(-3.0 + 1.2, p[0], 1e-12);
}
