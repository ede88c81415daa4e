// Relaxation with colliders, obstacles and walls, as ThreadSanitizer sees it (CHAINMAIL_TSAN):
// the parallel sweeps only read the other object's spatial hash, built before them. The other
// object moves between relaxations, so its hash is stale each time a sweep starts.
#include "ChainMailInvariants.h"

#include "vtkChainMailLattice.h"
#include "vtkNew.h"
#include "vtkPoints.h"
#include "vtkSmartPointer.h"
#include "vtkSphere.h"

#include <gtest/gtest.h>

namespace
{
vtkSmartPointer<vtkPoints> Block(int n, double h, double x0)
{
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  for (int k = 0; k < n; ++k)
  {
    for (int j = 0; j < n; ++j)
    {
      for (int i = 0; i < n; ++i)
      {
        points->InsertNextPoint(x0 + i * h, j * h, k * h);
      }
    }
  }
  return points;
}
}

TEST(Races, RelaxationWithCollidersObstaclesAndWalls)
{
  const int n = 20, m = 8;
  const int dims[3] = { n, n, n }, odims[3] = { m, m, m };
  vtkNew<vtkChainMailLattice> a, b;
  ASSERT_TRUE(a->Initialize(dims, Block(n, 1.0, 0.0)));
  ASSERT_TRUE(b->Initialize(odims, Block(m, 1.0, n + 1.0)));
  const double loose[3] = { 0.5, 0.5, 0.5 }, stretchy[3] = { 1.6, 1.6, 1.6 },
               shear[3] = { 0.4, 0.4, 0.4 };
  ASSERT_TRUE(a->SetLimits(loose, stretchy, shear));
  const double one[3] = { 1, 1, 1 }, none[3] = { 0, 0, 0 };
  ASSERT_TRUE(a->SetElasticLimits(one, one, none)); // every deformed link pulls
  a->SetRelaxationRate(0.5);
  ASSERT_TRUE(a->AddCollider(b));
  ASSERT_TRUE(b->AddCollider(a));
  vtkNew<vtkSphere> sphere;
  sphere->SetCenter(n / 2.0, n / 2.0, -6.0);
  sphere->SetRadius(4.0);
  ASSERT_TRUE(a->AddObstacle(sphere));
  const double walls[6] = { -3, 2.0 * n + 10, -3, n + 3, -3, n + 3 };
  ASSERT_TRUE(a->SetWalls(walls));
  chainmail_invariants::Constraints c;
  c.HasWalls = true;
  std::copy(walls, walls + 6, c.Walls);
  c.Spheres.push_back({ n / 2.0, n / 2.0, -6.0, 4.0 });
  for (int step = 0; step < 6; ++step)
  {
    // This object is dragged, then the other one moves (its hash goes stale: this object's
    // move built it), then this one relaxes.
    const double target[3] = { n - 1.0 + 0.5 * step, n / 2.0, n / 2.0 };
    const vtkIdType grabbed = a->ElementId(n - 1, n / 2, n / 2);
    EXPECT_GE(a->Move(n - 1, n / 2, n / 2, target), 0.0);
    const double bTarget[3] = { n + 1.0 + 0.2 * step, 0.0, 0.0 };
    EXPECT_GE(b->Move(0, 0, 0, bTarget), 0.0);
    EXPECT_GT(a->Relax(10, 1e-9, grabbed), 0);
    c.SetOther(b);
    EXPECT_EQ(chainmail_invariants::Check(a, c, 1e-6), "") << "step " << step;
  }
}
