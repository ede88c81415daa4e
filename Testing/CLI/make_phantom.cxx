// Generator of the shipped Data/phantom.vts: a 20x20x10 abdomen-like phantom of unit spacing
// (float points) with an int point array "Label" (0 outside the object, then the labels of
// Data/tissues/abdomen.json: 1 soft tissue, 2 muscle, 3 fat, 4 bone) and an unsigned char
// array "Pinned" on the object's bottom face. Run once, commit the output:
//   make_phantom Data/phantom.vts

#include "GeneratorOptions.h"

#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkStructuredGrid.h"
#include "vtkUnsignedCharArray.h"
#include "vtkXMLStructuredGridWriter.h"

#include <string>

namespace
{
const int Dims[3] = { 20, 20, 10 };

// Label of point (i, j, k); Data/README.md describes the layout.
int Label(int i, int j, int k)
{
  // Rounded corners in the x-y outline (radius 4), so the outline is not a box.
  const double r = 4.0;
  const double ci = i < r ? r : (i > Dims[0] - 1 - r ? Dims[0] - 1 - r : i);
  const double cj = j < r ? r : (j > Dims[1] - 1 - r ? Dims[1] - 1 - r : j);
  if ((i - ci) * (i - ci) + (j - cj) * (j - cj) > r * r + 1e-9)
  {
    return 0;
  }
  // A U-shaped trench along y cut into the top: a non-convex cross-section in x-z.
  const double di = i - 9.5;
  if ((k >= 6 && di * di <= 2.5 * 2.5) || di * di + (k - 6.0) * (k - 6.0) <= 2.5 * 2.5)
  {
    return 0;
  }
  // A rigid rod along y under the trench (a spine).
  if (i >= 9 && i <= 10 && k >= 1 && k <= 2 && j >= 3 && j <= 16)
  {
    return 4;
  }
  if (k >= 8)
  {
    return 3; // subcutaneous fat on top
  }
  if (k >= 6)
  {
    return 2; // the muscle layer of the wall, fibres along x (lattice axis i)
  }
  return 1; // soft tissue (organs)
}
}

int main(int argc, char** argv)
{
  std::string output;
  int status = 0;
  if (!chainmail::ParseGeneratorOutput(argc, argv, "make_phantom",
        "Write the shipped Data/phantom.vts: a 20x20x10 abdomen-like phantom with tissue labels.",
        output, status))
  {
    return status;
  }
  vtkNew<vtkPoints> points;
  points->SetDataTypeToFloat();
  vtkNew<vtkIntArray> labels;
  labels->SetName("Label");
  vtkNew<vtkUnsignedCharArray> pinned;
  pinned->SetName("Pinned");
  for (int k = 0; k < Dims[2]; ++k)
  {
    for (int j = 0; j < Dims[1]; ++j)
    {
      for (int i = 0; i < Dims[0]; ++i)
      {
        const int label = Label(i, j, k);
        points->InsertNextPoint(i, j, k);
        labels->InsertNextValue(label);
        pinned->InsertNextValue(k == 0 && label != 0 ? 1 : 0);
      }
    }
  }
  vtkNew<vtkStructuredGrid> grid;
  grid->SetDimensions(Dims);
  grid->SetPoints(points);
  grid->GetPointData()->AddArray(labels);
  grid->GetPointData()->AddArray(pinned);

  vtkNew<vtkXMLStructuredGridWriter> writer;
  writer->SetInputData(grid);
  writer->SetFileName(output.c_str());
  // ASCII: small for integer coordinates and readable in a diff.
  writer->SetDataModeToAscii();
  return writer->Write() ? 0 : 1;
}
