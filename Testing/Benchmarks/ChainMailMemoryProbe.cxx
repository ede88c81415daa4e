// Memory probe: builds an n^3 float vtkStructuredGrid (spacing 1), runs vtkChainMailFilter
// (Update, a few worst-case MoveElement calls, Update again so that the output's
// Displacement exists) and exits. Run it under /usr/bin/time -v at a large and a tiny n:
// the difference of the maximum resident set sizes over the difference of the element
// counts is the memory per element of the filter with its input and output.
//
// Usage: chainmail_memory_probe [n] [moves]   (defaults 256 and 4)
// Prints one line of key=value pairs, including the process's own peak RSS (VmHWM).

#include "ChainMailBenchmarkGrid.h"
#include "vtkChainMailFilter.h"

#include "vtkDataArray.h"
#include "vtkFloatArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkStructuredGrid.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <string>

namespace
{
// A field of /proc/self/status in kB (VmHWM: peak resident set), -1 when unavailable.
long StatusKiB(const std::string& field)
{
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
  {
    if (line.compare(0, field.size() + 1, field + ":") == 0)
    {
      return std::strtol(line.c_str() + field.size() + 1, nullptr, 10);
    }
  }
  return -1;
}
}

int main(int argc, char* argv[])
{
  const int n = argc > 1 ? std::atoi(argv[1]) : 256;
  const int moves = argc > 2 ? std::atoi(argv[2]) : 4;
  if (n < 2 || moves < 0)
  {
    std::cerr << "usage: " << argv[0] << " [n >= 2] [moves >= 0]\n";
    return 2;
  }
  const auto t0 = std::chrono::steady_clock::now();

  const vtkIdType count = static_cast<vtkIdType>(n) * n * n;
  vtkSmartPointer<vtkPoints> points = MakeGridPoints(n);
  vtkNew<vtkStructuredGrid> grid;
  grid->SetDimensions(n, n, n);
  grid->SetPoints(points);

  vtkNew<vtkChainMailFilter> filter;
  filter->SetCompression(0.8);
  filter->SetStretch(1.2);
  filter->SetShear(0.1);
  filter->SetInputData(grid);
  filter->Update();

  const double a = 0.5 * n;
  vtkIdType minMoved = count;
  for (int m = 0; m < moves; ++m)
  {
    const double s = m % 2 == 0 ? a : -a;
    if (filter->MoveElement(0, 0, 0, s, s, s) < 0.0)
    {
      std::cerr << "MoveElement failed\n";
      return 1;
    }
    minMoved = std::min(minMoved, filter->GetLastMovedCount());
  }
  filter->Update();

  vtkStructuredGrid* output = filter->GetOutput();
  vtkDataArray* displacement = output->GetPointData()->GetArray("Displacement");
  if (output->GetNumberOfPoints() != count || !displacement ||
    displacement->GetNumberOfTuples() != count)
  {
    std::cerr << "the output has no full Displacement array\n";
    return 1;
  }
  const double violation = filter->GetLattice()->GetMaxLimitViolation();
  const double seconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "n=" << n << " elements=" << count << " moves=" << moves
            << " min_moved=" << (moves > 0 ? minMoved : 0) << " max_violation=" << violation
            << " vm_hwm_kib=" << StatusKiB("VmHWM") << " vm_rss_kib=" << StatusKiB("VmRSS")
            << " seconds=" << seconds << std::endl;
  // A float state rounds: allow a few ulps of the coordinates (up to about 1.5 n).
  return violation > 1e-5 + 8.0 * std::numeric_limits<float>::epsilon() * 1.5 * n ? 1 : 0;
}
