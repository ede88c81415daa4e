// vtkChainMailGeometryFilter without rendering: what each mode extracts, outward normals on
// convex and non-convex objects, and incremental updates equal to a full rebuild.
#include "ChainMailRenderingTestUtilities.h"

#include "vtkCallbackCommand.h"
#include "vtkCellArray.h"
#include "vtkChainMailFilter.h"
#include "vtkChainMailGeometryFilter.h"
#include "vtkChainMailLattice.h"
#include "vtkChainMailTissueTable.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkIdList.h"
#include "vtkIdTypeArray.h"
#include "vtkNew.h"
#include "vtkPassThrough.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkStringArray.h"
#include "vtkStructuredGrid.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

using namespace chainmail_render_test;

namespace
{
vtkSmartPointer<vtkChainMailGeometryFilter> Geometry(vtkChainMailFilter* filter, int mode)
{
  auto geometry = vtkSmartPointer<vtkChainMailGeometryFilter>::New();
  geometry->SetInputConnection(filter->GetOutputPort());
  geometry->SetMode(mode);
  geometry->Update();
  return geometry;
}

// Exact equality of points, normals and displacement of two outputs.
void ExpectSameGeometry(vtkPolyData* a, vtkPolyData* b)
{
  ASSERT_EQ(a->GetNumberOfPoints(), b->GetNumberOfPoints());
  ASSERT_EQ(a->GetNumberOfCells(), b->GetNumberOfCells());
  for (vtkIdType p = 0; p < a->GetNumberOfPoints(); ++p)
  {
    double x[3], y[3];
    a->GetPoint(p, x);
    b->GetPoint(p, y);
    for (int c = 0; c < 3; ++c)
    {
      ASSERT_EQ(x[c], y[c]) << "point " << p;
    }
  }
  for (const char* name : { "Normals", "Displacement", "ElementId" })
  {
    vtkDataArray* u = a->GetPointData()->GetArray(name);
    vtkDataArray* v = b->GetPointData()->GetArray(name);
    ASSERT_EQ(u == nullptr, v == nullptr) << name;
    if (!u)
    {
      continue;
    }
    for (vtkIdType p = 0; p < a->GetNumberOfPoints(); ++p)
    {
      for (int c = 0; c < u->GetNumberOfComponents(); ++c)
      {
        ASSERT_EQ(u->GetComponent(p, c), v->GetComponent(p, c)) << name << " of point " << p;
      }
    }
  }
}

// Independent count of boundary faces: faces of full cells whose neighbour cell is not full.
vtkIdType BruteForceBoundaryFaces(const int d[3], const std::vector<bool>& exists)
{
  auto full = [&](int i, int j, int k)
  {
    if (i < 0 || j < 0 || k < 0 || i >= d[0] - 1 || j >= d[1] - 1 || k >= d[2] - 1)
    {
      return false;
    }
    for (int c = 0; c < 8; ++c)
    {
      const int ii = i + (c & 1), jj = j + ((c >> 1) & 1), kk = k + ((c >> 2) & 1);
      if (!exists[ii + d[0] * (jj + d[1] * kk)])
      {
        return false;
      }
    }
    return true;
  };
  vtkIdType faces = 0;
  for (int k = 0; k < d[2] - 1; ++k)
  {
    for (int j = 0; j < d[1] - 1; ++j)
    {
      for (int i = 0; i < d[0] - 1; ++i)
      {
        if (full(i, j, k))
        {
          faces += !full(i - 1, j, k) + !full(i + 1, j, k) + !full(i, j - 1, k) +
            !full(i, j + 1, k) + !full(i, j, k - 1) + !full(i, j, k + 1);
        }
      }
    }
  }
  return faces;
}

// Whether world point x lies inside a full cell of the rest grid (unit spacing at origin).
bool InsideFullCell(const double x[3], const int d[3], const std::vector<bool>& exists)
{
  int c0[3];
  for (int a = 0; a < 3; ++a)
  {
    c0[a] = static_cast<int>(std::floor(x[a]));
    if (c0[a] < 0 || c0[a] >= d[a] - 1)
    {
      return false;
    }
  }
  for (int c = 0; c < 8; ++c)
  {
    const int i = c0[0] + (c & 1), j = c0[1] + ((c >> 1) & 1), k = c0[2] + ((c >> 2) & 1);
    if (!exists[i + d[0] * (j + d[1] * k)])
    {
      return false;
    }
  }
  return true;
}

void ExpectOutwardQuads(vtkPolyData* surface, const int d[3], const std::vector<bool>& exists)
{
  vtkCellArray* polys = surface->GetPolys();
  vtkIdType npts = 0;
  const vtkIdType* pts = nullptr;
  polys->InitTraversal();
  vtkIdType q = 0;
  while (polys->GetNextCell(npts, pts))
  {
    ASSERT_EQ(npts, 4);
    double x[4][3], centre[3] = { 0, 0, 0 };
    for (int v = 0; v < 4; ++v)
    {
      surface->GetPoint(pts[v], x[v]);
      for (int c = 0; c < 3; ++c)
      {
        centre[c] += 0.25 * x[v][c];
      }
    }
    double d1[3], d2[3], n[3];
    for (int c = 0; c < 3; ++c)
    {
      d1[c] = x[2][c] - x[0][c];
      d2[c] = x[3][c] - x[1][c];
    }
    n[0] = d1[1] * d2[2] - d1[2] * d2[1];
    n[1] = d1[2] * d2[0] - d1[0] * d2[2];
    n[2] = d1[0] * d2[1] - d1[1] * d2[0];
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    ASSERT_GT(len, 0.0);
    double in[3], out[3];
    for (int c = 0; c < 3; ++c)
    {
      in[c] = centre[c] - 0.25 * n[c] / len;
      out[c] = centre[c] + 0.25 * n[c] / len;
    }
    EXPECT_TRUE(InsideFullCell(in, d, exists)) << "quad " << q << " is not on a cell";
    EXPECT_FALSE(InsideFullCell(out, d, exists)) << "quad " << q << " faces inward";
    ++q;
  }
}
}

TEST(GeometryFilter, BlockSurfaceIsItsSixFacesWithOutwardNormals)
{
  auto grid = MakeGrid(5, 4, 3);
  auto filter = MakeFilter(grid);
  auto geometry = Geometry(filter, vtkChainMailGeometryFilter::Surface);
  vtkPolyData* out = geometry->GetOutput();
  const int d[3] = { 5, 4, 3 };
  EXPECT_EQ(out->GetNumberOfPolys(), 2 * (4 * 3 + 4 * 2 + 3 * 2));
  EXPECT_EQ(out->GetNumberOfPoints(), 5 * 4 * 3 - 3 * 2 * 1); // all but the interior
  ExpectOutwardQuads(out, d, std::vector<bool>(60, true));
  // Point normals: at a face centre element, the face's outward axis.
  auto* ids = vtkIdTypeArray::SafeDownCast(out->GetPointData()->GetArray("ElementId"));
  ASSERT_NE(ids, nullptr);
  vtkDataArray* normals = out->GetPointData()->GetNormals();
  ASSERT_NE(normals, nullptr);
  for (vtkIdType p = 0; p < out->GetNumberOfPoints(); ++p)
  {
    if (ids->GetValue(p) == 2 + 5 * (2 + 4 * 2)) // (2, 2, 2): middle of the top face
    {
      EXPECT_NEAR(normals->GetComponent(p, 2), 1.0, 1e-6);
    }
  }
}

TEST(GeometryFilter, NonConvexSurfaceIsTheBoundaryOfTheExistingCells)
{
  auto grid = MakeGrid(9, 3, 9);
  AddULabels(grid);
  auto filter = MakeFilter(grid, nullptr, "Label");
  auto geometry = Geometry(filter, vtkChainMailGeometryFilter::Surface);
  vtkPolyData* out = geometry->GetOutput();
  const int d[3] = { 9, 3, 9 };
  vtkDataArray* labels = grid->GetPointData()->GetArray("Label");
  std::vector<bool> exists(grid->GetNumberOfPoints());
  for (vtkIdType id = 0; id < grid->GetNumberOfPoints(); ++id)
  {
    exists[id] = labels->GetComponent(id, 0) != 0;
  }
  EXPECT_EQ(out->GetNumberOfPolys(), BruteForceBoundaryFaces(d, exists));
  ExpectOutwardQuads(out, d, exists);
  auto* ids = vtkIdTypeArray::SafeDownCast(out->GetPointData()->GetArray("ElementId"));
  for (vtkIdType p = 0; p < out->GetNumberOfPoints(); ++p)
  {
    EXPECT_TRUE(exists[ids->GetValue(p)]);
  }
  // The mask array restricts the object the same way as the labels.
  auto masked = MakeGrid(9, 3, 9);
  AddULabels(masked);
  auto maskFilter = vtkSmartPointer<vtkChainMailFilter>::New();
  maskFilter->SetInputData(masked);
  maskFilter->SetMaskArrayName("Label");
  auto maskGeometry = Geometry(maskFilter, vtkChainMailGeometryFilter::Surface);
  EXPECT_EQ(maskGeometry->GetOutput()->GetNumberOfPolys(), out->GetNumberOfPolys());
}

// The names reach the geometry through pipeline data (the chainmail output's field data),
// not by asking the upstream object: a pass-through filter in between changes nothing.
TEST(GeometryFilter, ArrayNamesComeThroughThePipeline)
{
  auto grid = MakeGrid(9, 3, 9);
  AddULabels(grid);
  auto filter = MakeFilter(grid, nullptr, "Label");
  auto direct = Geometry(filter, vtkChainMailGeometryFilter::Surface);
  vtkNew<vtkPassThrough> pass;
  pass->SetInputConnection(filter->GetOutputPort());
  vtkNew<vtkChainMailGeometryFilter> geometry;
  geometry->SetInputConnection(pass->GetOutputPort());
  geometry->SetMode(vtkChainMailGeometryFilter::Surface);
  geometry->Update();
  EXPECT_EQ(direct->GetOutput()->GetNumberOfPolys(), geometry->GetOutput()->GetNumberOfPolys());
  auto* names = vtkStringArray::SafeDownCast(filter->GetOutput()->GetFieldData()->GetAbstractArray(
    vtkChainMailFilter::GetArrayNamesFieldName()));
  ASSERT_NE(nullptr, names);
  EXPECT_EQ("Label", names->GetValue(0));
  EXPECT_EQ("", names->GetValue(1));
  // A name changed on the chainmail filter reaches the geometry with the next update.
  filter->SetLabelArrayName(nullptr);
  geometry->Update();
  EXPECT_EQ(2 * (8 * 2 + 2 * 8 + 8 * 8), geometry->GetOutput()->GetNumberOfPolys());
}

TEST(GeometryFilter, StandaloneGridUsesItsOwnLabelName)
{
  auto grid = MakeGrid(9, 3, 9);
  AddULabels(grid);
  vtkNew<vtkChainMailGeometryFilter> geometry;
  geometry->SetInputData(grid);
  geometry->SetLabelArrayName("Label");
  geometry->Update();
  auto filter = MakeFilter(grid, nullptr, "Label");
  auto reference = Geometry(filter, vtkChainMailGeometryFilter::Surface);
  EXPECT_EQ(geometry->GetOutput()->GetNumberOfPolys(), reference->GetOutput()->GetNumberOfPolys());
}

TEST(GeometryFilter, PointModesAndLinks)
{
  auto grid = MakeGrid(4, 3, 5);
  auto filter = MakeFilter(grid);
  auto points = Geometry(filter, vtkChainMailGeometryFilter::Points);
  EXPECT_EQ(points->GetOutput()->GetNumberOfVerts(), 60);
  // Shared with the solver state: no copy.
  EXPECT_EQ(points->GetOutput()->GetPoints(), filter->GetLattice()->GetPoints());
  auto surfacePoints = Geometry(filter, vtkChainMailGeometryFilter::SurfacePoints);
  EXPECT_EQ(surfacePoints->GetOutput()->GetNumberOfVerts(), 60 - 2 * 1 * 3);
  auto links = Geometry(filter, vtkChainMailGeometryFilter::Links);
  EXPECT_EQ(links->GetOutput()->GetNumberOfLines(), 3 * 3 * 5 + 4 * 2 * 5 + 4 * 3 * 4);
  EXPECT_EQ(links->GetOutput()->GetPoints(), filter->GetLattice()->GetPoints());

  // Links join existing elements only.
  auto u = MakeGrid(9, 3, 9);
  AddULabels(u);
  auto uFilter = MakeFilter(u, nullptr, "Label");
  auto uLinks = Geometry(uFilter, vtkChainMailGeometryFilter::Links);
  vtkDataArray* labels = u->GetPointData()->GetArray("Label");
  vtkCellArray* lines = uLinks->GetOutput()->GetLines();
  vtkIdType npts = 0;
  const vtkIdType* pts = nullptr;
  lines->InitTraversal();
  while (lines->GetNextCell(npts, pts))
  {
    ASSERT_EQ(npts, 2);
    EXPECT_NE(labels->GetComponent(pts[0], 0), 0.0);
    EXPECT_NE(labels->GetComponent(pts[1], 0), 0.0);
  }
}

TEST(GeometryFilter, Cells2DDrawsEveryCellOfASheet)
{
  auto grid = MakeGrid(6, 1, 4); // the sheet in the x-z plane
  auto filter = MakeFilter(grid);
  auto cells = Geometry(filter, vtkChainMailGeometryFilter::Cells2D);
  EXPECT_EQ(cells->GetOutput()->GetNumberOfPolys(), 5 * 3);
  EXPECT_NE(cells->GetOutput()->GetPointData()->GetNormals(), nullptr);
  // Surface on a single layer is the same.
  auto surface = Geometry(filter, vtkChainMailGeometryFilter::Surface);
  EXPECT_EQ(surface->GetOutput()->GetNumberOfPolys(), 5 * 3);

  // A grid of several layers has no Cells2D: an error and an empty output.
  auto block = MakeGrid(3, 3, 3);
  auto blockFilter = MakeFilter(block);
  vtkNew<vtkChainMailGeometryFilter> bad;
  bad->SetInputConnection(blockFilter->GetOutputPort());
  bad->SetModeToCells2D();
  int errors = 0;
  vtkNew<vtkCallbackCommand> onError;
  onError->SetClientData(&errors);
  onError->SetCallback(
    [](vtkObject*, unsigned long, void* count, void*) { ++*static_cast<int*>(count); });
  bad->AddObserver(vtkCommand::ErrorEvent, onError);
  bad->Update();
  EXPECT_EQ(errors, 1);
  EXPECT_EQ(bad->GetOutput()->GetNumberOfCells(), 0);
}

TEST(GeometryFilter, MovesUpdateIncrementallyWithoutRebuildingTopology)
{
  auto grid = MakeGrid(12, 12, 12);
  AddPinnedBottom(grid);
  auto filter = MakeFilter(grid, "Pinned");
  auto geometry = Geometry(filter, vtkChainMailGeometryFilter::Surface);
  vtkPolyData* out = geometry->GetOutput();
  vtkCellArray* polys = out->GetPolys();
  const vtkMTimeType polysTime = polys->GetMTime();
  const vtkIdType shown = out->GetNumberOfPoints();
  ASSERT_EQ(geometry->GetTopologyBuildCount(), 1);

  // A local drag of the top centre element: a few small steps.
  for (int step = 1; step <= 6; ++step)
  {
    ASSERT_GT(filter->MoveElement(6, 6, 11, 6 + 0.15 * step, 6, 11 + 0.2 * step), 0.0);
    geometry->Update();
    EXPECT_EQ(geometry->GetTopologyBuildCount(), 1);
    EXPECT_EQ(out->GetPolys(), polys);
    EXPECT_EQ(out->GetPolys()->GetMTime(), polysTime);
    EXPECT_GT(geometry->GetLastUpdatedPointCount(), 0);
    EXPECT_LT(geometry->GetLastUpdatedPointCount(), shown);

    // Equal to a filter that builds everything from the current state.
    auto fresh = Geometry(filter, vtkChainMailGeometryFilter::Surface);
    ExpectSameGeometry(out, fresh->GetOutput());
  }
  // The shown points are the grid's: each equals its element's position.
  auto* ids = vtkIdTypeArray::SafeDownCast(out->GetPointData()->GetArray("ElementId"));
  vtkPoints* state = filter->GetLattice()->GetPoints();
  for (vtkIdType p = 0; p < out->GetNumberOfPoints(); ++p)
  {
    double x[3], y[3];
    out->GetPoint(p, x);
    state->GetPoint(ids->GetValue(p), y);
    for (int c = 0; c < 3; ++c)
    {
      ASSERT_NEAR(x[c], y[c], 1e-6);
    }
  }
  // Nothing moved: nothing to update.
  filter->Modified();
  geometry->Update();
  EXPECT_EQ(geometry->GetLastUpdatedPointCount(), 0);
  // A new mode rebuilds.
  geometry->SetModeToSurfacePoints();
  geometry->Update();
  EXPECT_EQ(geometry->GetTopologyBuildCount(), 2);
}

TEST(GeometryFilter, IncrementalCells2DAndPhantomMatchAFullRebuild)
{
  auto sheet = MakeGrid(10, 10, 1);
  auto sheetFilter = MakeFilter(sheet);
  auto cells = Geometry(sheetFilter, vtkChainMailGeometryFilter::Cells2D);
  vtkNew<vtkChainMailTissueTable> table;
  auto phantom = MakePhantomFilter(table);
  auto surface = Geometry(phantom, vtkChainMailGeometryFilter::Surface);
  for (int step = 1; step <= 4; ++step)
  {
    sheetFilter->MoveElement(5, 5, 0, 5 + 0.3 * step, 5 + 0.1 * step, 0.2 * step);
    cells->Update();
    ExpectSameGeometry(
      cells->GetOutput(), Geometry(sheetFilter, vtkChainMailGeometryFilter::Cells2D)->GetOutput());
    phantom->MoveElement(3, 10, 9, 3 - 0.2 * step, 10 + 0.2 * step, 9 + 0.5 * step);
    surface->Update();
    ExpectSameGeometry(
      surface->GetOutput(), Geometry(phantom, vtkChainMailGeometryFilter::Surface)->GetOutput());
  }
  EXPECT_EQ(cells->GetTopologyBuildCount(), 1);
  EXPECT_EQ(surface->GetTopologyBuildCount(), 1);
  // The labels pass through to the surface, for tissue colours.
  EXPECT_NE(surface->GetOutput()->GetPointData()->GetArray("Label"), nullptr);
}

TEST(GeometryFilter, MovesCompareOnlyTheExtentTheFilterLoggedAndStayExact)
{
  // A local move of a corner of a 24^3 block moves a small region: only the shown elements
  // in the extent the filter logged are compared, through a pass-through filter too, and
  // the result equals a full rebuild, also after a state set on the lattice directly.
  auto grid = MakeGrid(24, 24, 24);
  auto filter = MakeFilter(grid);
  vtkNew<vtkPassThrough> pass;
  pass->SetInputConnection(filter->GetOutputPort());
  vtkNew<vtkChainMailGeometryFilter> geometry;
  geometry->SetInputConnection(pass->GetOutputPort());
  geometry->Update();
  const vtkIdType shown = geometry->GetOutput()->GetNumberOfPoints();
  for (int step = 1; step <= 4; ++step)
  {
    ASSERT_GT(filter->MoveElement(0, 0, 0, -0.1 * step, -0.05 * step, 0.0), 0.0);
    geometry->Update();
    EXPECT_GT(geometry->GetLastUpdatedPointCount(), 0);
    EXPECT_GE(geometry->GetLastComparedPointCount(), geometry->GetLastUpdatedPointCount());
    EXPECT_LT(geometry->GetLastComparedPointCount(), shown / 4);
    ExpectSameGeometry(
      geometry->GetOutput(), Geometry(filter, vtkChainMailGeometryFilter::Surface)->GetOutput());
  }
  // Undo-like: the far corner set on the lattice itself, then the pipeline updated.
  vtkNew<vtkIdList> ids;
  vtkNew<vtkDoubleArray> positions;
  positions->SetNumberOfComponents(3);
  const vtkIdType far = filter->GetLattice()->ElementId(23, 23, 23);
  ids->InsertNextId(far);
  double x[3];
  filter->GetLattice()->GetPoints()->GetPoint(far, x);
  positions->InsertNextTuple3(x[0] + 0.05, x[1] + 0.05, x[2]);
  ASSERT_TRUE(filter->GetLattice()->SetState(ids, positions));
  filter->Modified();
  geometry->Update();
  EXPECT_GT(geometry->GetLastUpdatedPointCount(), 0);
  ExpectSameGeometry(
    geometry->GetOutput(), Geometry(filter, vtkChainMailGeometryFilter::Surface)->GetOutput());

  // No Displacement unless asked for; asked for again, it is the input's.
  geometry->PassDisplacementOff();
  geometry->Update();
  EXPECT_EQ(geometry->GetOutput()->GetPointData()->GetArray("Displacement"), nullptr);
  ASSERT_GT(filter->MoveElement(0, 0, 0, -0.5, -0.25, 0.0), 0.0);
  geometry->Update();
  EXPECT_EQ(geometry->GetOutput()->GetPointData()->GetArray("Displacement"), nullptr);
  geometry->PassDisplacementOn();
  geometry->Update();
  ExpectSameGeometry(
    geometry->GetOutput(), Geometry(filter, vtkChainMailGeometryFilter::Surface)->GetOutput());
}
