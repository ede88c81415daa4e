// Objects shared by the ChainMail::Interaction tests: a block, a sheet, a U shape and the
// shipped phantom, each as a vtkChainMailFilter over its rest grid.
#ifndef ChainMailRenderingTestUtilities_h
#define ChainMailRenderingTestUtilities_h

#include "vtkSmartPointer.h"

#include <string>

class vtkChainMailFilter;
class vtkChainMailTissueTable;
class vtkStructuredGrid;

namespace chainmail_render_test
{
// nx x ny x nz points at (i, j, k) * spacing, float points.
vtkSmartPointer<vtkStructuredGrid> MakeGrid(int nx, int ny, int nz, double spacing = 1.0);

// Point arrays: "Pinned" (1 on the k = 0 layer), "Label" (1 in a U: the middle columns
// of the upper part are 0) and "Color" (an RGB checkerboard of 2x2 elements).
void AddPinnedBottom(vtkStructuredGrid* grid);
// "Pinned" on the outer ring of a single-layer grid (i or j at its first or last value).
void AddPinnedBorder(vtkStructuredGrid* grid);
// Softer than the defaults (compression 0.7, stretch 1.3, shear 0.3), so that a pull makes
// a local bump instead of lifting the whole object.
void SetSoftMaterial(vtkChainMailFilter* filter);
void AddULabels(vtkStructuredGrid* grid);
void AddCheckerColors(vtkStructuredGrid* grid);

// A filter over `grid` with the default limits and the given pinned and label arrays.
vtkSmartPointer<vtkChainMailFilter> MakeFilter(
  vtkStructuredGrid* grid, const char* pinned = nullptr, const char* labels = nullptr);

// The shipped phantom (Data/phantom.vts) with Data/tissues/abdomen.json.
vtkSmartPointer<vtkChainMailFilter> MakePhantomFilter(vtkChainMailTissueTable* table);
}

#endif
