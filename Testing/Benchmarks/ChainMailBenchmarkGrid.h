// The benchmarks' input grid (no Google Benchmark here: the memory probe uses it too).
#ifndef ChainMailBenchmarkGrid_h
#define ChainMailBenchmarkGrid_h

#include "vtkFloatArray.h"
#include "vtkPoints.h"
#include "vtkSmartPointer.h"

// An n^3 float lattice with unit spacing, point (i, j, k) at (i, j, k).
inline vtkSmartPointer<vtkPoints> MakeGridPoints(int n)
{
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToFloat();
  points->SetNumberOfPoints(static_cast<vtkIdType>(n) * n * n);
  float* x = static_cast<vtkFloatArray*>(points->GetData())->GetPointer(0);
  for (int k = 0; k < n; ++k)
  {
    for (int j = 0; j < n; ++j)
    {
      for (int i = 0; i < n; ++i)
      {
        *x++ = static_cast<float>(i);
        *x++ = static_cast<float>(j);
        *x++ = static_cast<float>(k);
      }
    }
  }
  return points;
}

#endif
