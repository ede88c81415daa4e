"""The installed Python package: import it as a user would and deform a small grid."""
import os
import sys

import chainmail
from chainmail import vtkChainMailFilter
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import vtkStructuredGrid

# It must be the installed copy, not the build tree's.
prefix = os.path.realpath(sys.argv[1])
assert os.path.realpath(chainmail.__file__).startswith(prefix), chainmail.__file__

points = vtkPoints()
for k in range(4):
    for j in range(4):
        for i in range(4):
            points.InsertNextPoint(i, j, k)
grid = vtkStructuredGrid()
grid.SetDimensions(4, 4, 4)
grid.SetPoints(points)
deform = vtkChainMailFilter()
deform.SetInputData(grid)
assert deform.MoveElement(3, 3, 3, 6.0, 3.0, 3.0) == 1.0
deform.Update()
assert deform.GetOutput().GetPoint(63) == (6.0, 3.0, 3.0)
print("installed package %s: moved %d elements" % (chainmail.__file__, deform.GetLastMovedCount()))
