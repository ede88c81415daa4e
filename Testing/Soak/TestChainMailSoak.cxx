// Soak (issue 12): many random drags with relaxation on a 32^3 object of two tissues, inside
// walls and beside a second object, the invariants checked after every move and the memory
// checked not to grow. CHAINMAIL_SOAK_MOVES sets the number of moves (default 300; the
// "long" ctest entry runs 100000).
#include "ChainMailInvariants.h"

#include "vtkChainMailLattice.h"
#include "vtkChainMailTissueTable.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkPoints.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>

namespace
{
// Resident memory in bytes (Linux).
double ResidentBytes()
{
  std::ifstream statm("/proc/self/statm");
  double pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * 4096.0;
}

vtkSmartPointer<vtkPoints> Block(const int d[3], double h, const double origin[3])
{
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  for (int k = 0; k < d[2]; ++k)
  {
    for (int j = 0; j < d[1]; ++j)
    {
      for (int i = 0; i < d[0]; ++i)
      {
        points->InsertNextPoint(origin[0] + i * h, origin[1] + j * h, origin[2] + k * h);
      }
    }
  }
  return points;
}
}

TEST(Soak, RandomDragsKeepEveryInvariant)
{
  const char* env = std::getenv("CHAINMAIL_SOAK_MOVES");
  const long moves = env ? std::atol(env) : 300;
  ASSERT_GT(moves, 0);
  constexpr int N = 32;
  const double h = 1.0;
  const int dims[3] = { N, N, N };
  const double origin[3] = { 0, 0, 0 };

  // Two tissues: a soft outer shell, a stiff core.
  vtkNew<vtkChainMailTissueTable> table;
  ASSERT_TRUE(table->ParseJSON(R"({"tissues": [
    {"label": 1, "compression": 0.7, "stretch": 1.4, "shear": 0.3, "relaxation": 0.5},
    {"label": 2, "compression": 0.95, "stretch": 1.05, "shear": 0.05, "relaxation": 0.3}]})"))
    << table->GetLastError();
  vtkNew<vtkIntArray> labels;
  labels->SetNumberOfTuples(N * N * N);
  for (int k = 0; k < N; ++k)
  {
    for (int j = 0; j < N; ++j)
    {
      for (int i = 0; i < N; ++i)
      {
        const bool core = i > 10 && i < 21 && j > 10 && j < 21 && k > 10 && k < 21;
        labels->SetValue(i + N * (j + N * k), core ? 2 : 1);
      }
    }
  }
  vtkNew<vtkChainMailLattice> lattice;
  ASSERT_TRUE(lattice->Initialize(dims, Block(dims, h, origin), labels, table))
    << lattice->GetLastError();

  chainmail_invariants::Constraints c;
  c.HasWalls = true;
  const double walls[6] = { -4, N + 8, -4, N + 3, -4, N + 3 };
  std::copy(walls, walls + 6, c.Walls);
  ASSERT_TRUE(lattice->SetWalls(walls)) << lattice->GetLastError();
  // A second object beside the +x face, 2 rest lengths away.
  vtkNew<vtkChainMailLattice> other;
  const int od[3] = { 6, 6, 6 };
  const double oo[3] = { N - 1 + 2.0 * h, 12, 12 };
  ASSERT_TRUE(other->Initialize(od, Block(od, h, oo)));
  ASSERT_TRUE(lattice->AddCollider(other)) << lattice->GetLastError();
  c.SetOther(other);

  std::mt19937_64 random(12);
  std::uniform_int_distribution<int> index(0, N - 1);
  std::uniform_real_distribution<double> step(-1.5 * h, 1.5 * h);
  double baseline = 0.0;
  long checked = 0;
  for (long m = 0; m < moves; ++m)
  {
    const int i = index(random), j = index(random), k = index(random);
    const vtkIdType id = lattice->ElementId(i, j, k);
    double x[3];
    lattice->GetPoints()->GetPoint(id, x);
    const double target[3] = { x[0] + step(random), x[1] + step(random), x[2] + step(random) };
    const double reached = lattice->Move(i, j, k, target);
    ASSERT_GE(reached, 0.0) << "move " << m;
    lattice->Relax(3, 1e-9, id);
    const std::string broken = chainmail_invariants::Check(lattice, c, 1e-6);
    ASSERT_EQ(broken, "") << "after move " << m << " of element (" << i << "," << j << "," << k
                          << ")";
    ++checked;
    if (m == moves / 10)
    {
      baseline = ResidentBytes();
    }
    // Now and then drop back to rest, so that drags keep meeting the walls and the object.
    if (m % 5000 == 4999)
    {
      lattice->Reset();
    }
  }
  const double growth = ResidentBytes() - baseline;
  std::printf("soak: %ld moves, invariants checked after each (%ld), resident memory grew by "
              "%.1f MiB after the first 10%%\n",
    moves, checked, growth / (1 << 20));
  EXPECT_LT(growth, 16.0 * (1 << 20)) << "memory grows with the moves";
}
