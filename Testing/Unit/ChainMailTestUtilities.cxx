#include "ChainMailTestUtilities.h"

#include "vtkChainMailLattice.h"
#include "vtkPoints.h"

#include "vtkStructuredGrid.h"
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace chainmail_test
{
vtkSmartPointer<vtkChainMailLattice> MakeLattice(
  const Grid& grid, const Limits& limits, bool useFloat)
{
  auto lattice = vtkSmartPointer<vtkChainMailLattice>::New();
  EXPECT_TRUE(
    lattice->SetLimits(limits.Compression.data(), limits.Stretch.data(), limits.Shear.data()));
  EXPECT_TRUE(lattice->Initialize(grid.Dims, MakePoints(grid, useFloat)))
    << lattice->GetLastError();
  return lattice;
}

vtkSmartPointer<vtkPoints> MakePoints(const Grid& grid, bool useFloat)
{
  auto points = vtkSmartPointer<vtkPoints>::New();
  if (useFloat)
  {
    points->SetDataTypeToFloat();
  }
  else
  {
    points->SetDataTypeToDouble();
  }
  points->SetNumberOfPoints(grid.Size());
  for (int k = 0; k < grid.Dims[2]; ++k)
  {
    for (int j = 0; j < grid.Dims[1]; ++j)
    {
      for (int i = 0; i < grid.Dims[0]; ++i)
      {
        points->SetPoint(grid.Id(i, j, k), grid.Origin[0] + i * grid.Spacing[0],
          grid.Origin[1] + j * grid.Spacing[1], grid.Origin[2] + k * grid.Spacing[2]);
      }
    }
  }
  return points;
}

vtkSmartPointer<vtkStructuredGrid> MakeStructuredGrid(const Grid& grid, bool useFloat)
{
  auto sg = vtkSmartPointer<vtkStructuredGrid>::New();
  sg->SetDimensions(grid.Dims);
  sg->SetPoints(MakePoints(grid, useFloat));
  return sg;
}

std::vector<Vec3> Positions(vtkPoints* points)
{
  std::vector<Vec3> x(points->GetNumberOfPoints());
  for (vtkIdType id = 0; id < points->GetNumberOfPoints(); ++id)
  {
    points->GetPoint(id, x[id].data());
  }
  return x;
}

namespace
{
// Displacement box of one link step along +a (sign +1) or -a (sign -1).
void StepBox(const Grid& grid, const Limits& limits, int a, int sign, Vec3& lo, Vec3& hi)
{
  const double h = grid.Spacing[a];
  for (int c = 0; c < 3; ++c)
  {
    const double l = c == a ? limits.Compression[a] * h : -limits.Shear[a] * h;
    const double u = c == a ? limits.Stretch[a] * h : limits.Shear[a] * h;
    lo[c] = sign > 0 ? l : -u;
    hi[c] = sign > 0 ? u : -l;
  }
}

// R(offset): the Minkowski sum of the step boxes along the lattice path.
void ReachBox(const Grid& grid, const Limits& limits, const int offset[3], Vec3& lo, Vec3& hi)
{
  lo = { { 0, 0, 0 } };
  hi = { { 0, 0, 0 } };
  for (int a = 0; a < 3; ++a)
  {
    if (offset[a] == 0)
    {
      continue;
    }
    Vec3 l, u;
    StepBox(grid, limits, a, offset[a] > 0 ? 1 : -1, l, u);
    for (int c = 0; c < 3; ++c)
    {
      lo[c] += std::abs(offset[a]) * l[c];
      hi[c] += std::abs(offset[a]) * u[c];
    }
  }
}
}

double MaxViolation(const Grid& grid, const Limits& limits, const std::vector<Vec3>& x)
{
  double worst = 0.0;
  for (int k = 0; k < grid.Dims[2]; ++k)
  {
    for (int j = 0; j < grid.Dims[1]; ++j)
    {
      for (int i = 0; i < grid.Dims[0]; ++i)
      {
        const int ijk[3] = { i, j, k };
        for (int a = 0; a < 3; ++a)
        {
          if (ijk[a] + 1 >= grid.Dims[a])
          {
            continue;
          }
          int n[3] = { i, j, k };
          ++n[a];
          const Vec3& p = x[grid.Id(i, j, k)];
          const Vec3& q = x[grid.Id(n[0], n[1], n[2])];
          Vec3 lo, hi;
          StepBox(grid, limits, a, 1, lo, hi);
          for (int c = 0; c < 3; ++c)
          {
            const double d = q[c] - p[c];
            if (!std::isfinite(d))
            {
              return std::numeric_limits<double>::infinity();
            }
            worst = std::max(worst, std::max(lo[c] - d, d - hi[c]) / grid.Spacing[a]);
          }
        }
      }
    }
  }
  return worst;
}

std::vector<Vec3> ClosedForm(const Grid& grid, const Limits& limits, const std::vector<Vec3>& old,
  int gi, int gj, int gk, const Vec3& target)
{
  std::vector<Vec3> x(old.size());
  for (int k = 0; k < grid.Dims[2]; ++k)
  {
    for (int j = 0; j < grid.Dims[1]; ++j)
    {
      for (int i = 0; i < grid.Dims[0]; ++i)
      {
        const int offset[3] = { i - gi, j - gj, k - gk };
        Vec3 lo, hi;
        ReachBox(grid, limits, offset, lo, hi);
        const long id = grid.Id(i, j, k);
        for (int c = 0; c < 3; ++c)
        {
          x[id][c] = std::min(std::max(old[id][c], target[c] + lo[c]), target[c] + hi[c]);
        }
      }
    }
  }
  return x;
}

double LargestPermissibleStep(const Grid& grid, const Limits& limits, const std::vector<Vec3>& old,
  const std::vector<char>& pinned, int gi, int gj, int gk, const Vec3& target)
{
  const Vec3& start = old[grid.Id(gi, gj, gk)];
  double t = 1.0;
  for (int k = 0; k < grid.Dims[2]; ++k)
  {
    for (int j = 0; j < grid.Dims[1]; ++j)
    {
      for (int i = 0; i < grid.Dims[0]; ++i)
      {
        const long id = grid.Id(i, j, k);
        if (!pinned[id])
        {
          continue;
        }
        const int offset[3] = { i - gi, j - gj, k - gk };
        Vec3 lo, hi;
        ReachBox(grid, limits, offset, lo, hi);
        // A pinned q stays iff P in [q - hi, q - lo]; P(t) = start + t d, interval in t.
        for (int c = 0; c < 3; ++c)
        {
          const double d = target[c] - start[c];
          const double pmin = old[id][c] - hi[c], pmax = old[id][c] - lo[c];
          if (d > 0)
          {
            t = std::min(t, (pmax - start[c]) / d);
          }
          else if (d < 0)
          {
            t = std::min(t, (pmin - start[c]) / d);
          }
        }
        if (offset[0] == 0 && offset[1] == 0 && offset[2] == 0)
        {
          t = 0.0; // the grabbed element itself is pinned
        }
      }
    }
  }
  return std::max(0.0, t);
}

Grid RandomGrid(std::mt19937& rng, int maxPerAxis)
{
  std::uniform_int_distribution<int> dim(1, maxPerAxis);
  std::uniform_real_distribution<double> spacing(0.25, 3.0), origin(-10.0, 10.0);
  Grid grid;
  do
  {
    for (int a = 0; a < 3; ++a)
    {
      grid.Dims[a] = dim(rng);
    }
  } while (grid.Size() < 2);
  for (int a = 0; a < 3; ++a)
  {
    grid.Spacing[a] = spacing(rng);
    grid.Origin[a] = origin(rng);
  }
  return grid;
}

Limits RandomLimits(std::mt19937& rng)
{
  std::uniform_real_distribution<double> compression(0.3, 1.0), stretch(1.0, 2.0), shear(0.0, 0.5);
  Limits limits;
  for (int a = 0; a < 3; ++a)
  {
    limits.Compression[a] = compression(rng);
    limits.Stretch[a] = stretch(rng);
    limits.Shear[a] = shear(rng);
  }
  return limits;
}
}
