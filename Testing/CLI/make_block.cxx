// Generator of the shipped Data/block.vts: a 16x16x8 block of unit spacing with an unsigned
// char point array "Pinned" set on the bottom face (k = 0). Run once, commit the output:
//   make_block Data/block.vts

#include "GeneratorOptions.h"

#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkStructuredGrid.h"
#include "vtkUnsignedCharArray.h"
#include "vtkXMLStructuredGridWriter.h"

#include <string>

int main(int argc, char** argv)
{
  std::string output;
  int status = 0;
  if (!chainmail::ParseGeneratorOutput(argc, argv, "make_block",
        "Write the shipped Data/block.vts: a 16x16x8 block with the bottom face pinned.", output,
        status))
  {
    return status;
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
  writer->SetFileName(output.c_str());
  // ASCII: small for integer coordinates and readable in a diff.
  writer->SetDataModeToAscii();
  return writer->Write() ? 0 : 1;
}
