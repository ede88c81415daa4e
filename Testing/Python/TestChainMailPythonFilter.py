"""A VTK pipeline from VTK's own sources, deformed by vtkChainMailFilter, checked against
the closed form of Documentation/Algorithm.md (every element ends at clamp(rest, T + R(offset))) with
numpy, independently of the C++ code under test."""
import sys

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkFiltersGeneral import vtkImageDataToPointSet
from vtkmodules.vtkImagingCore import vtkImageChangeInformation
from vtkmodules.vtkImagingCore import vtkRTAnalyticSource

from chainmail import vtkChainMailFilter

DIMS = (9, 7, 5)
SPACING = (1.0, 1.5, 2.0)
COMPRESSION = (0.8, 0.7, 0.9)
STRETCH = (1.2, 1.3, 1.1)
SHEAR = (0.1, 0.2, 0.05)


def reach_box(offset):
    """R(offset): the Minkowski sum of the step boxes along the lattice path."""
    lo = np.zeros(3)
    hi = np.zeros(3)
    for a in range(3):
        n = abs(offset[a])
        if n == 0:
            continue
        h = SPACING[a]
        l = np.full(3, -SHEAR[a] * h)
        u = np.full(3, SHEAR[a] * h)
        l[a] = COMPRESSION[a] * h
        u[a] = STRETCH[a] * h
        if offset[a] < 0:
            l, u = -u, -l
        lo += n * l
        hi += n * u
    return lo, hi


def closed_form(rest, grabbed, target):
    x = rest.copy()
    gi, gj, gk = grabbed
    for k in range(DIMS[2]):
        for j in range(DIMS[1]):
            for i in range(DIMS[0]):
                lo, hi = reach_box((i - gi, j - gj, k - gk))
                pid = i + DIMS[0] * (j + DIMS[1] * k)
                x[pid] = np.minimum(np.maximum(rest[pid], target + lo), target + hi)
    return x


def main():
    source = vtkRTAnalyticSource()
    source.SetWholeExtent(0, DIMS[0] - 1, 0, DIMS[1] - 1, 0, DIMS[2] - 1)
    spacing = vtkImageChangeInformation()
    spacing.SetInputConnection(source.GetOutputPort())
    spacing.SetOutputSpacing(*SPACING)
    spacing.SetOutputOrigin(0.0, 0.0, 0.0)
    to_grid = vtkImageDataToPointSet()
    to_grid.SetInputConnection(spacing.GetOutputPort())

    chainmail = vtkChainMailFilter()
    chainmail.SetInputConnection(to_grid.GetOutputPort())
    chainmail.SetCompression(*COMPRESSION)
    chainmail.SetStretch(*STRETCH)
    chainmail.SetShear(*SHEAR)
    chainmail.Update()
    rest = vtk_to_numpy(to_grid.GetOutput().GetPoints().GetData()).astype(float).copy()

    grabbed = (8, 3, 2)
    target = rest[grabbed[0] + DIMS[0] * (grabbed[1] + DIMS[1] * grabbed[2])] + (1.0, 0.3, -0.2)
    fraction = chainmail.MoveElement(*grabbed, *target)
    assert fraction == 1.0, fraction
    chainmail.Update()
    out = chainmail.GetOutput()
    assert out.GetDimensions() == DIMS, out.GetDimensions()

    x = vtk_to_numpy(out.GetPoints().GetData()).astype(float)
    expected = closed_form(rest, grabbed, target)
    error = np.abs(x - expected).max()
    assert error < 1e-4, "closed form differs by %g" % error
    # Elements the move displaced by more than float rounding: the same in both.
    moved = int(np.count_nonzero(np.any(np.abs(expected - rest) > 1e-5, axis=1)))
    assert moved == int(np.count_nonzero(np.any(np.abs(x - rest) > 1e-5, axis=1)))
    assert chainmail.GetLastMovedCount() >= moved
    assert 1 < moved < x.shape[0], moved

    # Displacement is deformed - rest; the source's scalars pass through.
    u = vtk_to_numpy(out.GetPointData().GetArray("Displacement")).astype(float)
    assert np.abs(u - (x - rest)).max() < 1e-5
    assert out.GetPointData().GetArray("RTData") is not None

    # A changed source rebuilds the rest shape: back to rest.
    source.SetMaximum(100.0)
    chainmail.Update()
    x = vtk_to_numpy(chainmail.GetOutput().GetPoints().GetData()).astype(float)
    assert np.abs(x - rest).max() == 0.0
    print("closed form holds; %d of %d elements moved" % (moved, x.shape[0]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
