#include "ChainMailTestUtilities.h"

#include "vtkChainMailLattice.h"
#include "vtkIntArray.h"
#include "vtkPoints.h"

#include "vtkStructuredGrid.h"
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <deque>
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
// The exact per-component definition (Documentation/Algorithm.md, "What the general path
// computes"), computed independently: every
// coordinate of x(n) - x(e) over a link lies in [lo, hi], so per component the grabbed
// element's connected component goes to clamp(old, t + L, t + U), L and U the longest and
// shortest constraint paths from g (Bellman-Ford with a FIFO queue, in double); every other
// element stays.
std::vector<Vec3> ExactDefinition(const Grid& grid, const std::vector<Limits>& byLabel,
  const std::vector<int>& label, const std::vector<Vec3>& x, long g, const Vec3& t,
  const std::function<bool(long, int)>& severed)
{
  const long n = grid.Size();
  std::vector<Vec3> out = x;
  struct Link
  {
    long To;
    int Axis;
    int Dir;
  };
  auto links = [&](long e, std::vector<Link>& nb)
  {
    nb.clear();
    const int ijk[3] = { static_cast<int>(e % grid.Dims[0]),
      static_cast<int>((e / grid.Dims[0]) % grid.Dims[1]),
      static_cast<int>(e / (static_cast<long>(grid.Dims[0]) * grid.Dims[1])) };
    const long stride[3] = { 1, grid.Dims[0], static_cast<long>(grid.Dims[0]) * grid.Dims[1] };
    for (int a = 0; a < 3; ++a)
    {
      if (ijk[a] + 1 < grid.Dims[a] && label[e + stride[a]] && !(severed && severed(e, a)))
      {
        nb.push_back(Link{ e + stride[a], a, 1 });
      }
      if (ijk[a] > 0 && label[e - stride[a]] && !(severed && severed(e - stride[a], a)))
      {
        nb.push_back(Link{ e - stride[a], a, -1 });
      }
    }
  };
  // Bounds on x(to) - x(from) for a link along `axis` with `to` on the `dir` side.
  auto range = [&](long from, long to, int axis, int dir, int c, double& lo, double& hi)
  {
    const Limits& u = byLabel[label[from]];
    const Limits& v = byLabel[label[to]];
    const double h = grid.Spacing[axis];
    const double l = c == axis ? 0.5 * (u.Compression[axis] + v.Compression[axis]) * h
                               : -0.5 * (u.Shear[axis] + v.Shear[axis]) * h;
    const double m = c == axis ? 0.5 * (u.Stretch[axis] + v.Stretch[axis]) * h
                               : 0.5 * (u.Shear[axis] + v.Shear[axis]) * h;
    lo = dir > 0 ? l : -m;
    hi = dir > 0 ? m : -l;
  };
  std::vector<Link> nb;
  for (int c = 0; c < 3; ++c)
  {
    for (int upper = 0; upper < 2; ++upper)
    {
      const double sign = upper ? 1.0 : -1.0; // minimise sign * bound
      std::vector<double> b(n, HUGE_VAL);
      std::vector<char> queued(n, 0);
      std::deque<long> queue;
      b[g] = sign * t[c];
      queue.push_back(g);
      queued[g] = 1;
      while (!queue.empty())
      {
        const long e = queue.front();
        queue.pop_front();
        queued[e] = 0;
        links(e, nb);
        for (const Link& l : nb)
        {
          double lo, hi;
          range(e, l.To, l.Axis, l.Dir, c, lo, hi);
          const double candidate = b[e] + (upper ? hi : -lo);
          if (candidate < b[l.To])
          {
            b[l.To] = candidate;
            if (!queued[l.To])
            {
              queued[l.To] = 1;
              queue.push_back(l.To);
            }
          }
        }
      }
      for (long e = 0; e < n; ++e)
      {
        if (b[e] == HUGE_VAL)
        {
          continue;
        }
        const double bound = sign * b[e];
        out[e][c] = upper ? std::min(out[e][c], bound) : std::max(out[e][c], bound);
      }
    }
  }
  out[g] = t;
  return out;
}

Vec3 RandomTarget(std::mt19937& rng, const Grid& grid, double reach)
{
  Vec3 t;
  for (int a = 0; a < 3; ++a)
  {
    const double extent = grid.Dims[a] * grid.Spacing[a];
    std::uniform_real_distribution<double> u(-reach * extent, (1 + reach) * extent);
    t[a] = grid.Origin[a] + u(rng);
  }
  return t;
}

vtkSmartPointer<vtkIntArray> Labels(const Grid& grid, const std::vector<int>& values)
{
  auto labels = vtkSmartPointer<vtkIntArray>::New();
  labels->SetName("Label");
  labels->SetNumberOfTuples(grid.Size());
  for (long id = 0; id < grid.Size(); ++id)
  {
    labels->SetValue(id, values[id]);
  }
  return labels;
}

double MaxDifference(const std::vector<Vec3>& a, const std::vector<Vec3>& b, long& where)
{
  double worst = 0.0;
  where = -1;
  for (size_t id = 0; id < a.size(); ++id)
  {
    for (int c = 0; c < 3; ++c)
    {
      const double d = std::abs(a[id][c] - b[id][c]);
      if (d > worst)
      {
        worst = d;
        where = static_cast<long>(id);
      }
    }
  }
  return worst;
}

RandomMove RandomMoveAgainstExactDefinition(vtkChainMailLattice* lattice, const Grid& grid,
  const std::vector<Limits>& byLabel, const std::vector<int>& label, bool useFloat,
  std::mt19937& rng, const std::function<bool(long, int)>& severed)
{
  RandomMove result;
  const long g = rng() % grid.Size();
  if (!label[g])
  {
    return result;
  }
  result.Drawn = true;
  double h = 0.0, extent = 0.0;
  for (int a = 0; a < 3; ++a)
  {
    h = std::max(h, grid.Spacing[a]);
    extent += std::abs(grid.Origin[a]) + grid.Dims[a] * grid.Spacing[a] * 3.0;
  }
  const double tolerance = useFloat ? 64 * 1.2e-7 * extent : 1e-9 * h;
  const int ijk[3] = { static_cast<int>(g % grid.Dims[0]),
    static_cast<int>((g / grid.Dims[0]) % grid.Dims[1]),
    static_cast<int>(g / (grid.Dims[0] * grid.Dims[1])) };
  Vec3 target = RandomTarget(rng, grid, 0.3);
  if (useFloat)
  {
    for (double& v : target)
    {
      v = static_cast<float>(v);
    }
  }
  const std::vector<Vec3> before = Positions(lattice->GetPoints());
  const double fraction = lattice->Move(ijk[0], ijk[1], ijk[2], target.data());
  result.After = Positions(lattice->GetPoints());
  result.MovedCount = lattice->GetLastMovedCount();
  if (fraction != 1.0)
  {
    result.Failure = "moved only " + std::to_string(fraction) + " of the way";
    return result;
  }
  long where = -1;
  const double off = MaxDifference(
    result.After, ExactDefinition(grid, byLabel, label, before, g, target, severed), where);
  if (off > tolerance)
  {
    result.Failure = "element " + std::to_string(where) + " is " + std::to_string(off) +
      " from the exact definition (tolerance " + std::to_string(tolerance) + ")";
  }
  return result;
}

double MaxViolationMixed(const Grid& grid, const std::vector<Limits>& byLabel,
  const std::vector<int>& label, const std::vector<Vec3>& x,
  const std::function<bool(long, int)>& severed)
{
  double worst = 0.0;
  for (int k = 0; k < grid.Dims[2]; ++k)
  {
    for (int j = 0; j < grid.Dims[1]; ++j)
    {
      for (int i = 0; i < grid.Dims[0]; ++i)
      {
        const long e = grid.Id(i, j, k);
        const int ijk[3] = { i, j, k };
        for (int a = 0; a < 3; ++a)
        {
          if (ijk[a] + 1 >= grid.Dims[a] || (severed && severed(e, a)))
          {
            continue;
          }
          int nb[3] = { i, j, k };
          ++nb[a];
          const long n = grid.Id(nb[0], nb[1], nb[2]);
          if (!label[e] || !label[n])
          {
            continue;
          }
          const Limits& u = byLabel[label[e]];
          const Limits& v = byLabel[label[n]];
          const double h = grid.Spacing[a];
          for (int c = 0; c < 3; ++c)
          {
            const double lo = c == a ? 0.5 * (u.Compression[a] + v.Compression[a]) * h
                                     : -0.5 * (u.Shear[a] + v.Shear[a]) * h;
            const double hi = c == a ? 0.5 * (u.Stretch[a] + v.Stretch[a]) * h
                                     : 0.5 * (u.Shear[a] + v.Shear[a]) * h;
            const double d = x[n][c] - x[e][c];
            worst = std::max(worst, std::max(lo - d, d - hi) / h);
          }
        }
      }
    }
  }
  return worst;
}

}
