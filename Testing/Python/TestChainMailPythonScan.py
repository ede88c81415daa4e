"""A scan through the Python package: write a synthetic CT (air, soft tissue, a rigid bone
block) and its label map, read them back, build the grid with tissues, drag the outermost
soft element outward, and resample the deformed image. With an argument: a directory to
write into (ctest passes its own)."""
import os
import sys
import tempfile

import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkCommonDataModel import vtkImageData

from chainmail import (vtkChainMailDeformedImage, vtkChainMailFilter,
                       vtkChainMailImageToGrid, vtkChainMailScanReader,
                       vtkChainMailScanWriter, vtkChainMailTissueTable)

N = (24, 20, 16)  # voxels, x fastest
SPACING = (0.8, 0.8, 1.5)
AIR, SOFT, BONE = -1000, 40, 1000


def image(values, vtk_type_array):
    img = vtkImageData()
    img.SetDimensions(*N)
    img.SetSpacing(*SPACING)
    img.SetOrigin(-10.0, -8.0, -12.0)
    scalars = numpy_to_vtk(values.ravel(), deep=True, array_type=vtk_type_array)
    scalars.SetName("scalars")
    img.GetPointData().SetScalars(scalars)
    return img


def write(img, path):
    writer = vtkChainMailScanWriter()
    writer.SetInputData(img)
    writer.SetFileName(path)
    writer.Write()
    assert os.path.exists(path), path


def read(path):
    reader = vtkChainMailScanReader()
    reader.SetFileName(path)
    return reader


def main(folder):
    from vtkmodules.vtkCommonCore import VTK_SHORT, VTK_UNSIGNED_CHAR
    z, y, x = np.mgrid[0:N[2], 0:N[1], 0:N[0]]
    ct = np.full((N[2], N[1], N[0]), AIR, dtype=np.int16)
    labels = np.zeros(ct.shape, dtype=np.uint8)
    soft = (x >= 4) & (x < 20) & (y >= 4) & (y < 16) & (z >= 3) & (z < 13)
    bone = (x >= 8) & (x < 12) & (y >= 8) & (y < 12) & (z >= 6) & (z < 10)
    ct[soft] = SOFT
    labels[soft] = 1
    ct[bone] = BONE
    labels[bone] = 2
    write(image(ct, VTK_SHORT), os.path.join(folder, "ct.mha"))
    write(image(labels, VTK_UNSIGNED_CHAR), os.path.join(folder, "labels.mha"))

    scan = read(os.path.join(folder, "ct.mha"))
    label_map = read(os.path.join(folder, "labels.mha"))
    table = vtkChainMailTissueTable()
    assert table.ParseJSON("""{"tissues": [
        {"label": 1, "name": "soft", "compression": 0.7, "stretch": 1.4, "shear": 0.25},
        {"label": 2, "name": "bone", "compression": 1, "stretch": 1, "shear": 0}]}""")
    to_grid = vtkChainMailImageToGrid()
    to_grid.SetInputConnection(scan.GetOutputPort())
    to_grid.SetLabelsConnection(label_map.GetOutputPort())
    to_grid.SetTissueTable(table)
    chainmail = vtkChainMailFilter()
    chainmail.SetInputConnection(to_grid.GetOutputPort())
    chainmail.SetLabelArrayName("Label")
    chainmail.SetMaskArrayName("Mask")
    chainmail.SetTissueTable(table)
    chainmail.Update()
    grid = chainmail.GetOutput()
    assert grid.GetDimensions() == N, grid.GetDimensions()
    assert chainmail.GetLastError() == "", chainmail.GetLastError()

    # The outermost soft element of the middle row (+x face), dragged 3 mm outward.
    i, j, k = 19, 10, 8
    pid = i + N[0] * (j + N[1] * k)
    start = np.array(grid.GetPoint(pid))
    fraction = chainmail.MoveElement(i, j, k, *(start + (3.0, 0.0, 0.0)))
    assert fraction == 1.0, (fraction, chainmail.GetLastError())
    moved = chainmail.GetLastMovedCount()
    assert moved > 1, moved
    chainmail.Update()
    x = vtk_to_numpy(chainmail.GetOutput().GetPoints().GetData()).astype(float)
    rest = vtk_to_numpy(to_grid.GetOutput().GetPoints().GetData()).astype(float)
    lab = labels.ravel()
    # Air (label 0) is not part of the object and the rigid bone keeps its shape.
    assert np.abs(x[lab == 0] - rest[lab == 0]).max() == 0.0
    b = x[lab == 2] - rest[lab == 2]
    assert np.abs(b - b[0]).max() < 1e-5

    deformed = vtkChainMailDeformedImage()
    deformed.SetInputConnection(chainmail.GetOutputPort())
    deformed.SetScanConnection(scan.GetOutputPort())
    deformed.Update()
    out = deformed.GetOutput()
    assert out.GetDimensions() == N
    values = vtk_to_numpy(out.GetPointData().GetScalars()).reshape(ct.shape)
    # Tissue now reaches into the air voxels beyond the dragged face (rest x = 5.2 mm,
    # now 8.2 mm) ...
    assert (ct[k, j, 20:23] == AIR).all()
    assert values[k, j, 20:23].max() > -500, values[k, j, 14:]
    assert values[k, j, 23] == AIR
    # ... far away nothing changed.
    assert (values[:, :, :3] == ct[:, :, :3]).all()
    assert (values[0] == ct[0]).all()
    print("scan %s: %d elements moved, deformed image resampled" % (str(N), moved))
    return 0


if __name__ == "__main__":
    if len(sys.argv) > 1:
        os.makedirs(sys.argv[1], exist_ok=True)
        sys.exit(main(sys.argv[1]))
    with tempfile.TemporaryDirectory() as folder:
        sys.exit(main(folder))
