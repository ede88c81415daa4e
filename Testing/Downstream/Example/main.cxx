// Deform a small grid through the installed ChainMail::Deformation package, and build one
// from an image with ChainMail::ImageIO.
#include <vtkChainMailFilter.h>
#include <vtkChainMailImageToGrid.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkStructuredGrid.h>

#include <cstdio>

int main()
{
  vtkNew<vtkPoints> points;
  for (int k = 0; k < 4; ++k)
  {
    for (int j = 0; j < 4; ++j)
    {
      for (int i = 0; i < 4; ++i)
      {
        points->InsertNextPoint(i, j, k);
      }
    }
  }
  vtkNew<vtkStructuredGrid> grid;
  grid->SetDimensions(4, 4, 4);
  grid->SetPoints(points);

  vtkNew<vtkChainMailFilter> chainmail;
  chainmail->SetInputData(grid);
  if (chainmail->MoveElement(3, 3, 3, 6.0, 3.0, 3.0) != 1.0)
  {
    std::fprintf(stderr, "move failed\n");
    return 1;
  }
  chainmail->Update();
  double p[3];
  chainmail->GetOutput()->GetPoint(63, p);
  std::printf("moved %lld elements; grabbed element at %g %g %g\n",
    static_cast<long long>(chainmail->GetLastMovedCount()), p[0], p[1], p[2]);
  vtkNew<vtkImageData> image;
  image->SetDimensions(3, 3, 3);
  image->AllocateScalars(VTK_SHORT, 1);
  vtkNew<vtkChainMailImageToGrid> fromImage;
  fromImage->SetInputData(image);
  fromImage->Update();
  std::printf("grid from an image: %lld points\n",
    static_cast<long long>(fromImage->GetOutput()->GetNumberOfPoints()));
  return p[0] == 6.0 && fromImage->GetOutput()->GetNumberOfPoints() == 27 ? 0 : 1;
}
