# The README's Python example, run as a test on the MR head Debian ships.
import sys
from chainmail import (vtkChainMailDeformedImage, vtkChainMailFilter,
                       vtkChainMailImageToGrid, vtkChainMailScanReader)

data = sys.argv[1]  # insighttoolkit5-examples' examples/Data folder
scan = vtkChainMailScanReader()
scan.SetFileName(data + "/KmeansTest_T1UCharRaw.nii.gz")
labels = vtkChainMailScanReader()
labels.SetFileName(data + "/KmeansTest_T1KmeansPrelimSegmentation.nii.gz")
grid = vtkChainMailImageToGrid()
grid.SetInputConnection(scan.GetOutputPort())
grid.SetLabelsConnection(labels.GetOutputPort())
deform = vtkChainMailFilter()
deform.SetInputConnection(grid.GetOutputPort())
deform.SetLabelArrayName("Label")          # label 0 (outside the head) stays put
deform.SetCompression(0.7); deform.SetStretch(1.4); deform.SetShear(0.25)
deform.Update()
i, j, k = (n // 2 for n in deform.GetOutput().GetDimensions())  # grid axes: world x, y, z
x, y, z = deform.GetOutput().GetPoint(deform.GetLattice().ElementId(i, j, k))
print("moved", deform.MoveElement(i, j, k, x + 4.0, y, z), "of the step,",
      deform.GetLastMovedCount(), "elements")
image = vtkChainMailDeformedImage()        # the scan resampled through the deformation
image.SetInputConnection(deform.GetOutputPort())
image.SetScanConnection(scan.GetOutputPort())
image.Update()
assert deform.GetLastMovedCount() > 1 and image.GetOutput().GetDimensions() == (128, 128, 62)
