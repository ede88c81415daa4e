// Generator of the shipped Data/block.vts: a 16x16x8 block of unit spacing with an unsigned
// char point array "Pinned" set on the bottom face (k = 0). Run once, commit the output:
//   make_block Data/block.vts

#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkStructuredGrid.h"
#include "vtkUnsignedCharArray.h"
#include "vtkXMLStructuredGridWriter.h"

#include <cstdio>

int main(int argc, char** argv)
{
  if (argc != 2)
  {
    std::fprintf(stderr, "usage: make_block OUTPUT.vts\n");
    return 2;
  }
  const int dims[3] = { 16, 16, 8 };
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkUnsignedCharArray> pinned;
  pinned->SetName("Pinned");
  for (int k = 0; k < dims[2]; ++k)
  {
    for (int j = 0; j < dims[1]; ++j)
    {
      for (int i = 0; i < dims[0]; ++i)
      {
        points->InsertNextPoint(i, j, k);
        pinned->InsertNextValue(k == 0 ? 1 : 0);
      }
    }
  }
  vtkNew<vtkStructuredGrid> grid;
  grid->SetDimensions(dims);
  grid->SetPoints(points);
  grid->GetPointData()->AddArray(pinned);

  vtkNew<vtkXMLStructuredGridWriter> writer;
  writer->SetInputData(grid);
  writer->SetFileName(argv[1]);
  // ASCII: small for integer coordinates and readable in a diff.
  writer->SetDataModeToAscii();
  return writer->Write() ? 0 : 1;
}
