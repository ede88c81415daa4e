// Regression images of every render mode, before and after a scripted deformation, on a 3D
// block, a single-layer sheet, a non-convex U and the inhomogeneous phantom.
#include "ChainMailRenderingTestScene.h"
#include "ChainMailRenderingTestUtilities.h"

#include "vtkActor.h"
#include "vtkChainMailFilter.h"
#include "vtkChainMailGeometryFilter.h"
#include "vtkChainMailRenderHelper.h"
#include "vtkChainMailTissueTable.h"
#include "vtkProperty.h"
#include "vtkStructuredGrid.h"

#include <gtest/gtest.h>

using namespace chainmail_render_test;
using Geometry = vtkChainMailGeometryFilter;
using Helper = vtkChainMailRenderHelper;

namespace
{
// The block: 9 x 9 x 6 elements, bottom pinned; the top centre pulled up and sideways.
vtkSmartPointer<vtkChainMailFilter> Block()
{
  auto grid = MakeGrid(9, 9, 6);
  AddPinnedBottom(grid);
  auto filter = MakeFilter(grid, "Pinned");
  SetSoftMaterial(filter);
  return filter;
}

void DeformBlock(vtkChainMailFilter* filter)
{
  for (int s = 1; s <= 5; ++s)
  {
    ASSERT_GT(filter->MoveElement(4, 4, 5, 4 + 0.1 * s, 4 + 0.05 * s, 5 + 0.28 * s), 0.0);
  }
}

const double BlockBounds[6] = { 0, 8.6, 0, 8.3, 0, 7.2 };
const double BlockView[3] = { 1.0, -1.7, 1.1 };

// The sheet: 13 x 13 x 1 with a checkerboard "Color" and a pinned border; the centre
// dragged in its plane.
vtkSmartPointer<vtkChainMailFilter> Sheet()
{
  auto grid = MakeGrid(13, 13, 1);
  AddCheckerColors(grid);
  AddPinnedBorder(grid);
  auto filter = MakeFilter(grid, "Pinned");
  SetSoftMaterial(filter);
  return filter;
}

void DeformSheet(vtkChainMailFilter* filter)
{
  for (int s = 1; s <= 5; ++s)
  {
    ASSERT_GT(filter->MoveElement(6, 6, 0, 6 + 0.3 * s, 6 + 0.2 * s, 0.0), 0.0);
  }
}

const double SheetBounds[6] = { 0, 12, 0, 12, 0, 0 };
const double SheetView[3] = { 0, 0, 1 };
const double SheetUp[3] = { 0, 1, 0 };

// The U: 12 x 4 x 10 elements with a slot in the top middle, bottom pinned; the top of the
// right arm pulled outward.
vtkSmartPointer<vtkChainMailFilter> UShape()
{
  auto grid = MakeGrid(12, 4, 10);
  AddULabels(grid);
  AddPinnedBottom(grid);
  auto filter = MakeFilter(grid, "Pinned", "Label");
  SetSoftMaterial(filter);
  return filter;
}

void DeformUShape(vtkChainMailFilter* filter)
{
  for (int s = 1; s <= 5; ++s)
  {
    ASSERT_GT(filter->MoveElement(10, 2, 9, 10 + 0.4 * s, 2, 9 + 0.2 * s), 0.0);
  }
}

const double UBounds[6] = { 0, 13, 0, 3, 0, 10 };
const double UView[3] = { 0.45, -1.6, 0.5 };

// The phantom's left arm dragged up and out (Data/phantom_moves.txt, then further).
void DeformPhantom(vtkChainMailFilter* filter)
{
  for (int s = 1; s <= 6; ++s)
  {
    ASSERT_GE(filter->MoveElement(3, 10, 9, 3 - 0.3 * s, 10 + 0.2 * s, 9 + 0.5 * s), 0.0);
  }
}

const double PhantomBounds[6] = { 0, 19, 0, 19, 0, 12 };
const double PhantomView[3] = { 0.8, -1.5, 1.2 };

// One picture: the object in `mode` coloured by `colorMode`.
int Picture(vtkChainMailFilter* filter, int mode, int colorMode, const double bounds[6],
  const double view[3], const double* up = nullptr, vtkChainMailTissueTable* table = nullptr)
{
  Scene scene;
  vtkNew<Helper> helper;
  helper->SetInputConnection(filter->GetOutputPort());
  helper->SetMode(mode);
  helper->SetColorMode(colorMode);
  helper->SetTissueTable(table);
  helper->SetDisplacementRange(2.0);
  if (mode == Geometry::Cells2D)
  {
    helper->GetActor()->GetProperty()->EdgeVisibilityOn();
    helper->GetActor()->GetProperty()->SetEdgeColor(0.15, 0.15, 0.15);
  }
  if (mode == Geometry::Links)
  {
    helper->GetActor()->GetProperty()->SetColor(0.95, 0.95, 0.85);
  }
  helper->AddToRenderer(scene.Renderer);
  scene.SetCamera(bounds, view, up);
  return scene.Compare();
}
}

TEST(Render, BlockPoints)
{
  auto filter = Block();
  EXPECT_EQ(
    Picture(filter, Geometry::Points, Helper::Solid, BlockBounds, BlockView), vtkTesting::PASSED);
}

TEST(Render, BlockSurfacePointsDeformed)
{
  auto filter = Block();
  DeformBlock(filter);
  EXPECT_EQ(Picture(filter, Geometry::SurfacePoints, Helper::Solid, BlockBounds, BlockView),
    vtkTesting::PASSED);
}

TEST(Render, BlockLinksDeformed)
{
  auto filter = Block();
  DeformBlock(filter);
  EXPECT_EQ(
    Picture(filter, Geometry::Links, Helper::Solid, BlockBounds, BlockView), vtkTesting::PASSED);
}

TEST(Render, BlockSurface)
{
  auto filter = Block();
  EXPECT_EQ(
    Picture(filter, Geometry::Surface, Helper::Solid, BlockBounds, BlockView), vtkTesting::PASSED);
}

TEST(Render, BlockSurfaceDeformed)
{
  auto filter = Block();
  DeformBlock(filter);
  EXPECT_EQ(
    Picture(filter, Geometry::Surface, Helper::Solid, BlockBounds, BlockView), vtkTesting::PASSED);
}

TEST(Render, BlockDisplacementDeformed)
{
  auto filter = Block();
  DeformBlock(filter);
  EXPECT_EQ(
    Picture(filter, Geometry::Surface, Helper::DisplacementMagnitude, BlockBounds, BlockView),
    vtkTesting::PASSED);
}

TEST(Render, SheetCells2D)
{
  auto filter = Sheet();
  EXPECT_EQ(
    Picture(filter, Geometry::Cells2D, Helper::ElementColor, SheetBounds, SheetView, SheetUp),
    vtkTesting::PASSED);
}

TEST(Render, SheetCells2DDeformed)
{
  auto filter = Sheet();
  DeformSheet(filter);
  EXPECT_EQ(
    Picture(filter, Geometry::Cells2D, Helper::ElementColor, SheetBounds, SheetView, SheetUp),
    vtkTesting::PASSED);
}

TEST(Render, SheetDisplacementDeformed)
{
  auto filter = Sheet();
  DeformSheet(filter);
  EXPECT_EQ(Picture(filter, Geometry::Cells2D, Helper::DisplacementMagnitude, SheetBounds,
              SheetView, SheetUp),
    vtkTesting::PASSED);
}

TEST(Render, UShapeSurface)
{
  auto filter = UShape();
  EXPECT_EQ(Picture(filter, Geometry::Surface, Helper::Solid, UBounds, UView), vtkTesting::PASSED);
}

TEST(Render, UShapeSurfaceDeformed)
{
  auto filter = UShape();
  DeformUShape(filter);
  EXPECT_EQ(Picture(filter, Geometry::Surface, Helper::Solid, UBounds, UView), vtkTesting::PASSED);
}

TEST(Render, UShapeLinksDeformed)
{
  auto filter = UShape();
  DeformUShape(filter);
  EXPECT_EQ(Picture(filter, Geometry::Links, Helper::Solid, UBounds, UView), vtkTesting::PASSED);
}

TEST(Render, PhantomTissue)
{
  vtkNew<vtkChainMailTissueTable> table;
  auto filter = MakePhantomFilter(table);
  EXPECT_EQ(
    Picture(filter, Geometry::Surface, Helper::Tissue, PhantomBounds, PhantomView, nullptr, table),
    vtkTesting::PASSED);
}

TEST(Render, PhantomTissueDeformed)
{
  vtkNew<vtkChainMailTissueTable> table;
  auto filter = MakePhantomFilter(table);
  DeformPhantom(filter);
  EXPECT_EQ(
    Picture(filter, Geometry::Surface, Helper::Tissue, PhantomBounds, PhantomView, nullptr, table),
    vtkTesting::PASSED);
}

TEST(Render, PhantomSurfacePointsDeformed)
{
  vtkNew<vtkChainMailTissueTable> table;
  auto filter = MakePhantomFilter(table);
  DeformPhantom(filter);
  // No "Color" array in the phantom: element colours are the tissues'.
  EXPECT_EQ(Picture(filter, Geometry::SurfacePoints, Helper::ElementColor, PhantomBounds,
              PhantomView, nullptr, table),
    vtkTesting::PASSED);
}
