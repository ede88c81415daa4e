// Issue 13: regression images of a cut bar (the exposed faces show the core tissue inside)
// and of a bar torn by overstretch.
#include "ChainMailRenderingTestScene.h"
#include "ChainMailRenderingTestUtilities.h"

#include "vtkChainMailFilter.h"
#include "vtkChainMailGeometryFilter.h"
#include "vtkChainMailLattice.h"
#include "vtkChainMailRenderHelper.h"
#include "vtkChainMailTissueTable.h"
#include "vtkIntArray.h"
#include "vtkPointData.h"
#include "vtkStructuredGrid.h"

#include <gtest/gtest.h>

using namespace chainmail_render_test;
using Helper = vtkChainMailRenderHelper;

namespace
{
// A 16 x 5 x 5 bar: label 2 (red core) inside label 1 (pale skin). With `tear`, the slice
// i = 7, 8 is a weak band of the same tissues (labels 3, 4) that tears at that ratio.
vtkSmartPointer<vtkChainMailFilter> Bar(vtkChainMailTissueTable* table, double tear)
{
  auto grid = MakeGrid(16, 5, 5);
  vtkNew<vtkIntArray> labels;
  labels->SetName("Label");
  vtkNew<vtkIntArray> pinned;
  pinned->SetName("Pinned");
  for (int k = 0; k < 5; ++k)
  {
    for (int j = 0; j < 5; ++j)
    {
      for (int i = 0; i < 16; ++i)
      {
        const bool core = j >= 1 && j <= 3 && k >= 1 && k <= 3;
        const bool band = tear > 0.0 && (i == 7 || i == 8);
        labels->InsertNextValue((core ? 2 : 1) + (band ? 2 : 0));
        pinned->InsertNextValue(i == 0 ? 1 : 0);
      }
    }
  }
  grid->GetPointData()->AddArray(labels);
  grid->GetPointData()->AddArray(pinned);
  vtkChainMailTissueTable::Tissue skin, core;
  skin.Label = 1;
  skin.Color[0] = 0.9, skin.Color[1] = 0.8, skin.Color[2] = 0.65;
  core.Label = 2;
  core.Color[0] = 0.8, core.Color[1] = 0.15, core.Color[2] = 0.15;
  for (auto* t : { &skin, &core })
  {
    for (int a = 0; a < 3; ++a)
    {
      t->Compression[a] = 0.7;
      t->Stretch[a] = 1.3;
      t->Shear[a] = 0.3;
    }
    table->SetTissue(*t);
    if (tear > 0.0)
    {
      vtkChainMailTissueTable::Tissue weak = *t;
      weak.Label += 2;
      weak.TearStretch = tear;
      table->SetTissue(weak);
    }
  }
  auto filter = MakeFilter(grid, "Pinned", "Label");
  filter->SetTissueTable(table);
  return filter;
}

int Picture(vtkChainMailFilter* filter, vtkChainMailTissueTable* table)
{
  Scene scene;
  vtkNew<Helper> helper;
  helper->SetInputConnection(filter->GetOutputPort());
  helper->SetMode(vtkChainMailGeometryFilter::Surface);
  helper->SetColorMode(Helper::Tissue);
  helper->SetTissueTable(table);
  helper->AddToRenderer(scene.Renderer);
  const double bounds[6] = { 0, 30, -2, 6, 0, 8 };
  const double view[3] = { 0.9, -1.6, 0.9 };
  scene.SetCamera(bounds, view);
  return scene.Compare();
}
}

// Cut through at x = 7.5, the free piece dragged away and up: both cut faces show the core.
TEST(Render, CutBarExposedFaces)
{
  vtkNew<vtkChainMailTissueTable> table;
  auto filter = Bar(table, 0.0);
  const double a0[3] = { 7.5, -1, -1 }, b0[3] = { 7.5, -1, 5 }, a1[3] = { 7.5, 5, -1 },
               b1[3] = { 7.5, 5, 5 };
  ASSERT_EQ(filter->Cut(a0, b0, a1, b1), 25);
  for (int s = 1; s <= 10; ++s)
  {
    ASSERT_EQ(filter->MoveElement(15, 2, 2, 15 + 0.6 * s, 2, 2 + 0.3 * s), 1.0);
  }
  EXPECT_EQ(Picture(filter, table), vtkTesting::PASSED);
}

// Pinned at x = 0 and pulled at x = 15 far past its reach: the weak band tears once the pull
// demands more than its tear_stretch (1.6), and the torn piece follows the grab while the
// pinned piece stays.
TEST(Render, TornBar)
{
  vtkNew<vtkChainMailTissueTable> table;
  auto filter = Bar(table, 1.6);
  filter->Update();
  for (int s = 1; s <= 24; ++s)
  {
    ASSERT_GE(filter->MoveElement(15, 2, 2, 15 + 0.5 * s, 2, 2 + 0.1 * s), 0.0);
  }
  EXPECT_GT(filter->GetLattice()->GetNumberOfSeveredLinks(), 0);
  EXPECT_EQ(Picture(filter, table), vtkTesting::PASSED);
}
