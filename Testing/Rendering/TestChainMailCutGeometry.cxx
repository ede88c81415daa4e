// Issue 13: the surface of a cut object (vtkChainMailGeometryFilter) shows the faces the cut
// exposes, and a cut updates only the cells around it, equal to a full rebuild.
#include "ChainMailRenderingTestUtilities.h"

#include "vtkCellArray.h"
#include "vtkChainMailFilter.h"
#include "vtkChainMailGeometryFilter.h"
#include "vtkChainMailLattice.h"
#include "vtkIdTypeArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkStructuredGrid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <vector>

using namespace chainmail_render_test;

namespace
{
vtkSmartPointer<vtkChainMailGeometryFilter> Surface(vtkChainMailFilter* filter)
{
  auto geometry = vtkSmartPointer<vtkChainMailGeometryFilter>::New();
  geometry->SetInputConnection(filter->GetOutputPort());
  geometry->Update();
  return geometry;
}

// The quads as input element ids (rotated to start at the least, winding kept), sorted, with
// the points where each lies: what two outputs must agree on whatever their point order.
std::vector<std::array<double, 16>> Quads(vtkPolyData* surface)
{
  auto* ids = vtkIdTypeArray::SafeDownCast(surface->GetPointData()->GetArray("ElementId"));
  std::vector<std::array<double, 16>> out;
  vtkCellArray* polys = surface->GetPolys();
  polys->InitTraversal();
  vtkIdType npts = 0;
  const vtkIdType* pts = nullptr;
  while (polys->GetNextCell(npts, pts))
  {
    EXPECT_EQ(npts, 4);
    int first = 0;
    for (int v = 1; v < 4; ++v)
    {
      first = ids->GetValue(pts[v]) < ids->GetValue(pts[first]) ? v : first;
    }
    std::array<double, 16> q{};
    for (int v = 0; v < 4; ++v)
    {
      const vtkIdType p = pts[(first + v) % 4];
      q[v] = static_cast<double>(ids->GetValue(p));
      double x[3];
      surface->GetPoint(p, x);
      std::copy_n(x, 3, q.begin() + 4 + 3 * v);
    }
    out.push_back(q);
  }
  std::sort(out.begin(), out.end());
  return out;
}

void ExpectSameSurface(vtkPolyData* a, vtkPolyData* b)
{
  ASSERT_EQ(a->GetNumberOfPoints(), b->GetNumberOfPoints());
  EXPECT_EQ(Quads(a), Quads(b));
  auto* na = a->GetPointData()->GetNormals();
  auto* nb = b->GetPointData()->GetNormals();
  ASSERT_TRUE(na && nb);
  for (vtkIdType p = 0; p < a->GetNumberOfPoints(); ++p)
  {
    for (int c = 0; c < 3; ++c)
    {
      ASSERT_EQ(na->GetComponent(p, c), nb->GetComponent(p, c)) << p;
    }
  }
}

void CutX(vtkChainMailFilter* filter, double x, double ylo, double yhi, double zlo, double zhi)
{
  const double a0[3] = { x, ylo, zlo }, b0[3] = { x, ylo, zhi }, a1[3] = { x, yhi, zlo },
               b1[3] = { x, yhi, zhi };
  filter->Cut(a0, b0, a1, b1);
}
}

// A full cut through a 10x6x6 block between i = 4 and 5: the cells it crosses open, and the
// surface is the two blocks beside them, each closed by its exposed face; one incremental
// update, equal to a rebuild, and still so while the free half moves.
TEST(CutGeometry, FullCutExposesTheFacesBesideIt)
{
  auto grid = MakeGrid(10, 6, 6);
  auto filter = MakeFilter(grid);
  auto surface = Surface(filter);
  // 9x5x5 cells: 2 (9*5 + 9*5 + 5*5) faces.
  EXPECT_EQ(surface->GetOutput()->GetNumberOfPolys(), 2 * (45 + 45 + 25));
  CutX(filter, 4.5, -1, 6, -1, 6);
  surface->Update();
  EXPECT_EQ(surface->GetTopologyBuildCount(), 1);
  EXPECT_EQ(surface->GetCutUpdateCount(), 1);
  // Cells i = 0..3 and 5..8 stay: two 4x5x5 blocks of 2 (20 + 20 + 25) faces each.
  EXPECT_EQ(surface->GetOutput()->GetNumberOfPolys(), 2 * 2 * (20 + 20 + 25));
  ExpectSameSurface(surface->GetOutput(), Surface(filter)->GetOutput());
  // The exposed faces carry the arrays of the elements they show (tissue colours).
  EXPECT_NE(surface->GetOutput()->GetPointData()->GetArray("ComponentId"), nullptr);
  for (int step = 1; step <= 3; ++step)
  {
    filter->MoveElement(9, 3, 3, 9 + 0.8 * step, 3, 3 + 0.4 * step);
    surface->Update();
    ExpectSameSurface(surface->GetOutput(), Surface(filter)->GetOutput());
  }
  EXPECT_EQ(surface->GetTopologyBuildCount(), 1);
}

// A partial incision, lengthened by a second sweep: each cut updates only its cells and
// equals a rebuild; the incision's two walls show.
TEST(CutGeometry, IncisionsUpdateIncrementally)
{
  auto grid = MakeGrid(8, 8, 5);
  auto filter = MakeFilter(grid);
  auto surface = Surface(filter);
  const vtkIdType before = surface->GetOutput()->GetNumberOfPolys();
  CutX(filter, 3.5, 2.5, 8, -1, 6); // j >= 3 cut between i = 3 and 4
  surface->Update();
  ExpectSameSurface(surface->GetOutput(), Surface(filter)->GetOutput());
  const vtkIdType once = surface->GetOutput()->GetNumberOfPolys();
  EXPECT_GT(once, before);
  CutX(filter, 3.5, 0.5, 2.5, -1, 6); // lengthened to j >= 1
  surface->Update();
  ExpectSameSurface(surface->GetOutput(), Surface(filter)->GetOutput());
  EXPECT_GT(surface->GetOutput()->GetNumberOfPolys(), once);
  EXPECT_EQ(surface->GetTopologyBuildCount(), 1);
  EXPECT_EQ(surface->GetCutUpdateCount(), 2);
  // Healing every link (undo) shows the whole block again.
  filter->GetLattice()->SetSeveredLinks(nullptr);
  filter->Modified();
  surface->Update();
  EXPECT_EQ(surface->GetOutput()->GetNumberOfPolys(), before);
  ExpectSameSurface(surface->GetOutput(), Surface(filter)->GetOutput());
}
