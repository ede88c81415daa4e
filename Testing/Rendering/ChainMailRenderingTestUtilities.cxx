#include "ChainMailRenderingTestUtilities.h"

#include "vtkChainMailFilter.h"
#include "vtkChainMailTissueTable.h"
#include "vtkFloatArray.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkStructuredGrid.h"
#include "vtkUnsignedCharArray.h"
#include "vtkXMLStructuredGridReader.h"

#include <gtest/gtest.h>

namespace chainmail_render_test
{
vtkSmartPointer<vtkStructuredGrid> MakeGrid(int nx, int ny, int nz, double spacing)
{
  vtkNew<vtkPoints> points;
  points->SetDataTypeToFloat();
  points->SetNumberOfPoints(static_cast<vtkIdType>(nx) * ny * nz);
  vtkIdType id = 0;
  for (int k = 0; k < nz; ++k)
  {
    for (int j = 0; j < ny; ++j)
    {
      for (int i = 0; i < nx; ++i)
      {
        points->SetPoint(id++, i * spacing, j * spacing, k * spacing);
      }
    }
  }
  auto grid = vtkSmartPointer<vtkStructuredGrid>::New();
  grid->SetDimensions(nx, ny, nz);
  grid->SetPoints(points);
  return grid;
}

void AddPinnedBottom(vtkStructuredGrid* grid)
{
  int d[3];
  grid->GetDimensions(d);
  vtkNew<vtkUnsignedCharArray> pinned;
  pinned->SetName("Pinned");
  pinned->SetNumberOfValues(grid->GetNumberOfPoints());
  for (vtkIdType id = 0; id < grid->GetNumberOfPoints(); ++id)
  {
    pinned->SetValue(id, id < static_cast<vtkIdType>(d[0]) * d[1] ? 1 : 0);
  }
  grid->GetPointData()->AddArray(pinned);
}

void AddPinnedBorder(vtkStructuredGrid* grid)
{
  int d[3];
  grid->GetDimensions(d);
  vtkNew<vtkUnsignedCharArray> pinned;
  pinned->SetName("Pinned");
  pinned->SetNumberOfValues(grid->GetNumberOfPoints());
  for (vtkIdType id = 0; id < grid->GetNumberOfPoints(); ++id)
  {
    const int i = static_cast<int>(id % d[0]);
    const int j = static_cast<int>((id / d[0]) % d[1]);
    pinned->SetValue(id, i == 0 || j == 0 || i == d[0] - 1 || j == d[1] - 1 ? 1 : 0);
  }
  grid->GetPointData()->AddArray(pinned);
}

void SetSoftMaterial(vtkChainMailFilter* filter)
{
  filter->SetCompression(0.7);
  filter->SetStretch(1.3);
  filter->SetShear(0.3);
  filter->Update();
}

void AddULabels(vtkStructuredGrid* grid)
{
  int d[3];
  grid->GetDimensions(d);
  vtkNew<vtkIntArray> labels;
  labels->SetName("Label");
  labels->SetNumberOfValues(grid->GetNumberOfPoints());
  vtkIdType id = 0;
  for (int k = 0; k < d[2]; ++k)
  {
    for (int j = 0; j < d[1]; ++j)
    {
      for (int i = 0; i < d[0]; ++i)
      {
        const bool slot = i >= d[0] / 3 && i < d[0] - d[0] / 3 && k >= d[2] / 3;
        labels->SetValue(id++, slot ? 0 : 1);
      }
    }
  }
  grid->GetPointData()->AddArray(labels);
}

void AddCheckerColors(vtkStructuredGrid* grid)
{
  int d[3];
  grid->GetDimensions(d);
  vtkNew<vtkUnsignedCharArray> colors;
  colors->SetName("Color");
  colors->SetNumberOfComponents(3);
  colors->SetNumberOfTuples(grid->GetNumberOfPoints());
  for (vtkIdType id = 0; id < grid->GetNumberOfPoints(); ++id)
  {
    const int i = static_cast<int>(id % d[0]);
    const int j = static_cast<int>((id / d[0]) % d[1]);
    const bool dark = ((i / 2) + (j / 2)) % 2 != 0;
    colors->SetTypedComponent(id, 0, dark ? 60 : 230);
    colors->SetTypedComponent(id, 1, dark ? 110 : 200);
    colors->SetTypedComponent(id, 2, dark ? 200 : 120);
  }
  grid->GetPointData()->AddArray(colors);
}

vtkSmartPointer<vtkChainMailFilter> MakeFilter(
  vtkStructuredGrid* grid, const char* pinned, const char* labels)
{
  auto filter = vtkSmartPointer<vtkChainMailFilter>::New();
  filter->SetInputData(grid);
  filter->SetPinnedArrayName(pinned);
  filter->SetLabelArrayName(labels);
  filter->Update();
  EXPECT_TRUE(filter->GetLastError().empty()) << filter->GetLastError();
  return filter;
}

vtkSmartPointer<vtkChainMailFilter> MakePhantomFilter(vtkChainMailTissueTable* table)
{
  EXPECT_TRUE(table->ReadJSON(CHAINMAIL_DATA_DIR "/tissues/abdomen.json")) << table->GetLastError();
  vtkNew<vtkXMLStructuredGridReader> reader;
  reader->SetFileName(CHAINMAIL_DATA_DIR "/phantom.vts");
  reader->Update();
  auto grid = vtkSmartPointer<vtkStructuredGrid>::New();
  grid->ShallowCopy(reader->GetOutput());
  auto filter = vtkSmartPointer<vtkChainMailFilter>::New();
  filter->SetInputData(grid);
  filter->SetLabelArrayName("Label");
  filter->SetTissueTable(table);
  filter->SetPinnedArrayName("Pinned");
  filter->Update();
  EXPECT_TRUE(filter->GetLastError().empty()) << filter->GetLastError();
  return filter;
}
}
