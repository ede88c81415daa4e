// Collisions (Gibson 1997, section 3.5): implicit obstacles, walls, and other ChainMail
// objects. Checked on the moved list of each propagation attempt; obstacles whose region
// cannot reach the moved elements' bounding box are skipped without evaluating them.
#include "vtkChainMailLatticeInternals.h"

#include "vtkBox.h"
#include "vtkCylinder.h"
#include "vtkImplicitBoolean.h"
#include "vtkImplicitFunction.h"
#include "vtkImplicitFunctionCollection.h"
#include "vtkLinearTransform.h"
#include "vtkNew.h"
#include "vtkPlane.h"
#include "vtkPlanes.h"
#include "vtkQuadric.h"
#include "vtkSphere.h"

#include <algorithm>
#include <cmath>
#include <sstream>

using Internals = vtkChainMailLattice::vtkInternals;

namespace
{
// A lower bound of the quadric a0 x^2 + a1 y^2 + a2 z^2 + a3 xy + a4 yz + a5 xz + a6 x + a7 y +
// a8 z + a9 over the box [lo, hi], by interval arithmetic term by term.
double QuadricLowerBound(const double a[10], const double lo[3], const double hi[3])
{
  auto square = [&](int c, double& l, double& h)
  {
    const double p = lo[c] * lo[c], q = hi[c] * hi[c];
    l = lo[c] >= 0 || hi[c] <= 0 ? std::min(p, q) : 0.0;
    h = std::max(p, q);
  };
  auto product = [&](int c, int d, double& l, double& h)
  {
    const double v[4] = { lo[c] * lo[d], lo[c] * hi[d], hi[c] * lo[d], hi[c] * hi[d] };
    l = std::min(std::min(v[0], v[1]), std::min(v[2], v[3]));
    h = std::max(std::max(v[0], v[1]), std::max(v[2], v[3]));
  };
  auto least = [](double coefficient, double l, double h)
  { return coefficient >= 0 ? coefficient * l : coefficient * h; };
  double bound = a[9];
  double l, h;
  for (int c = 0; c < 3; ++c)
  {
    square(c, l, h);
    bound += least(a[c], l, h);
    bound += least(a[6 + c], lo[c], hi[c]);
  }
  const int pairs[3][2] = { { 0, 1 }, { 1, 2 }, { 0, 2 } }; // a3 xy, a4 yz, a5 xz
  for (int t = 0; t < 3; ++t)
  {
    product(pairs[t][0], pairs[t][1], l, h);
    bound += least(a[3 + t], l, h);
  }
  return bound;
}

bool MayReachUntransformed(vtkImplicitFunction* f, const double lo[3], const double hi[3]);

// Whether an obstacle's region (f < 0) can meet the box [lo, hi]; false only when sure.
// vtkImplicitFunction::FunctionValue evaluates f at T(x): an affine T maps the box onto a
// parallelepiped, bounded by the box of its eight transformed corners.
bool MayReach(vtkImplicitFunction* f, const double lo[3], const double hi[3])
{
  vtkAbstractTransform* transform = f->GetTransform();
  if (!transform)
  {
    return MayReachUntransformed(f, lo, hi);
  }
  auto* affine = vtkLinearTransform::SafeDownCast(transform);
  if (!affine)
  {
    return true;
  }
  double tlo[3] = { VTK_DOUBLE_MAX, VTK_DOUBLE_MAX, VTK_DOUBLE_MAX };
  double thi[3] = { VTK_DOUBLE_MIN, VTK_DOUBLE_MIN, VTK_DOUBLE_MIN };
  for (int corner = 0; corner < 8; ++corner)
  {
    double p[3] = { (corner & 1) ? hi[0] : lo[0], (corner & 2) ? hi[1] : lo[1],
      (corner & 4) ? hi[2] : lo[2] };
    affine->TransformPoint(p, p);
    for (int c = 0; c < 3; ++c)
    {
      tlo[c] = std::min(tlo[c], p[c]);
      thi[c] = std::max(thi[c], p[c]);
    }
  }
  return MayReachUntransformed(f, tlo, thi);
}

// MayReach for f's own coordinates (its transform, if any, already applied to the box).
bool MayReachUntransformed(vtkImplicitFunction* f, const double lo[3], const double hi[3])
{
  if (auto* sphere = vtkSphere::SafeDownCast(f))
  {
    double d2 = 0.0;
    for (int c = 0; c < 3; ++c)
    {
      const double v = sphere->GetCenter()[c];
      const double e = v < lo[c] ? lo[c] - v : (v > hi[c] ? v - hi[c] : 0.0);
      d2 += e * e;
    }
    return d2 < sphere->GetRadius() * sphere->GetRadius();
  }
  if (auto* boolean = vtkImplicitBoolean::SafeDownCast(f))
  {
    // Union: any part may reach; intersection: every part must; difference: the first must.
    vtkImplicitFunctionCollection* parts = boolean->GetFunction();
    const int op = boolean->GetOperationType();
    if (op == vtkImplicitBoolean::VTK_UNION_OF_MAGNITUDES || parts->GetNumberOfItems() == 0)
    {
      return true;
    }
    vtkCollectionSimpleIterator it;
    parts->InitTraversal(it);
    bool any = false, all = true;
    int index = 0;
    while (vtkImplicitFunction* part = parts->GetNextImplicitFunction(it))
    {
      const bool may = MayReach(part, lo, hi);
      if (op == vtkImplicitBoolean::VTK_DIFFERENCE && index++ == 0)
      {
        return may;
      }
      any = any || may;
      all = all && may;
    }
    return op == vtkImplicitBoolean::VTK_UNION ? any : all;
  }
  if (auto* plane = vtkPlane::SafeDownCast(f))
  {
    // Linear: its minimum over the box is at the corner furthest against the normal.
    double corner[3];
    for (int c = 0; c < 3; ++c)
    {
      corner[c] = plane->GetNormal()[c] >= 0.0 ? lo[c] : hi[c];
    }
    return plane->EvaluateFunction(corner) < 0.0;
  }
  if (auto* box = vtkBox::SafeDownCast(f))
  {
    // Negative inside its bounds only.
    const double* b = box->GetBounds();
    for (int c = 0; c < 3; ++c)
    {
      if (hi[c] < b[2 * c] || lo[c] > b[2 * c + 1])
      {
        return false;
      }
    }
    return true;
  }
  if (auto* planes = vtkPlanes::SafeDownCast(f))
  {
    // The inside of every plane: a box outside one of them is outside the region.
    const int n = planes->GetNumberOfPlanes();
    vtkNew<vtkPlane> one;
    for (int i = 0; i < n; ++i)
    {
      planes->GetPlane(i, one);
      if (!MayReach(one, lo, hi))
      {
        return false;
      }
    }
    return n > 0;
  }
  if (auto* quadric = vtkQuadric::SafeDownCast(f))
  {
    return QuadricLowerBound(quadric->GetCoefficients(), lo, hi) < 0.0;
  }
  if (auto* cylinder = vtkCylinder::SafeDownCast(f))
  {
    // F = |u|^2 - (a.u)^2 / (a.a) - R^2 with u = x - center: a quadric in u over the box
    // shifted by the center.
    const double* a = cylinder->GetAxis();
    const double aa = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
    if (std::abs(aa - 1.0) > 1e-9)
    {
      return true; // vtkCylinder keeps a unit axis; anything else is not the bounded form
    }
    const double* center = cylinder->GetCenter();
    double ulo[3], uhi[3];
    for (int c = 0; c < 3; ++c)
    {
      ulo[c] = lo[c] - center[c];
      uhi[c] = hi[c] - center[c];
    }
    const double r = cylinder->GetRadius();
    const double q[10] = { 1 - a[0] * a[0] / aa, 1 - a[1] * a[1] / aa, 1 - a[2] * a[2] / aa,
      -2 * a[0] * a[1] / aa, -2 * a[1] * a[2] / aa, -2 * a[0] * a[2] / aa, 0, 0, 0, -r * r };
    return QuadricLowerBound(q, ulo, uhi) < 0.0;
  }
  return true;
}

// Point in the closed tetrahedron (a, b, c, d): touching counts as inside, so objects keep
// a gap and a point on a face shared by two cells is inside one of them.
double Det(const double* a, const double* b, const double* c, const double* p)
{
  const double u[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
  const double v[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
  const double w[3] = { p[0] - a[0], p[1] - a[1], p[2] - a[2] };
  return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
    u[2] * (v[0] * w[1] - v[1] * w[0]);
}

bool InTetrahedron(
  const double* a, const double* b, const double* c, const double* d, const double* p)
{
  const double vol = Det(a, b, c, d);
  if (vol == 0.0)
  {
    return false;
  }
  const double margin = -1e-9 * std::abs(vol);
  const double s = vol > 0 ? 1.0 : -1.0;
  return s * Det(p, b, c, d) >= margin && s * Det(a, p, c, d) >= margin &&
    s * Det(a, b, p, d) >= margin && s * Det(a, b, c, p) >= margin;
}
}

//------------------------------------------------------------------------------
bool Internals::CellContains(vtkIdType minCorner, const double p[3]) const
{
  int ijk[3];
  this->Ijk(minCorner, ijk);
  if (ijk[0] + 1 >= this->Dims[0] || ijk[1] + 1 >= this->Dims[1] || ijk[2] + 1 >= this->Dims[2])
  {
    return false;
  }
  double v[8][3];
  for (int b = 0; b < 8; ++b)
  {
    const vtkIdType id =
      minCorner + (b & 1) + ((b >> 1) & 1) * this->Stride[1] + ((b >> 2) & 1) * this->Stride[2];
    if (!this->Exists(id))
    {
      return false;
    }
    this->GetPosition(id, v[b]);
  }
  if (!this->CellIntact(minCorner))
  {
    return false; // a cut cell is no solid: its sides move apart
  }
  // Six tetrahedra around the diagonal 0-7 (corner bits: x = 1, y = 2, z = 4).
  static const int tets[6][2] = { { 1, 3 }, { 3, 2 }, { 2, 6 }, { 6, 4 }, { 4, 5 }, { 5, 1 } };
  for (const auto& t : tets)
  {
    if (InTetrahedron(v[0], v[t[0]], v[t[1]], v[7], p))
    {
      return true;
    }
  }
  return false;
}

void Internals::BuildHash()
{
  const vtkMTimeType now = this->State->GetMTime();
  if (this->Hash.Time == now && !this->Hash.Start.empty())
  {
    return;
  }
  double lo[3] = { HUGE_VAL, HUGE_VAL, HUGE_VAL }, hi[3] = { -HUGE_VAL, -HUGE_VAL, -HUGE_VAL };
  double cell = 0.0;
  for (vtkIdType id = 0; id < this->N; ++id)
  {
    if (!this->Exists(id))
    {
      continue;
    }
    double x[3];
    this->GetPosition(id, x);
    int ijk[3];
    this->Ijk(id, ijk);
    for (int c = 0; c < 3; ++c)
    {
      lo[c] = std::min(lo[c], x[c]);
      hi[c] = std::max(hi[c], x[c]);
    }
    // Buckets must hold a whole cell around its min corner: the largest link extent.
    for (int a = 0; a < 3; ++a)
    {
      if (ijk[a] + 1 < this->Dims[a] && this->Exists(id + this->Stride[a]) &&
        !this->Limits.IsSevered(id, a)) // a cut link may stretch without bound: not a cell
      {
        double y[3];
        this->GetPosition(id + this->Stride[a], y);
        for (int c = 0; c < 3; ++c)
        {
          cell = std::max(cell, std::abs(y[c] - x[c]));
        }
      }
    }
  }
  cell = std::max(cell * 3.0, 1e-12); // a cell spans at most three link extents per axis
  for (int c = 0; c < 3; ++c)
  {
    cell = std::max(cell, (hi[c] - lo[c]) / 256.0); // bound the bucket count
  }
  this->Hash.Cell = cell;
  vtkIdType buckets = 1;
  for (int c = 0; c < 3; ++c)
  {
    this->Hash.Origin[c] = lo[c];
    this->Hash.Dims[c] = std::max(1, static_cast<int>((hi[c] - lo[c]) / cell) + 1);
    buckets *= this->Hash.Dims[c];
  }
  this->Hash.Start.assign(buckets + 1, 0);
  auto bucketOf = [&](const double x[3])
  {
    vtkIdType b = 0;
    for (int c = 2; c >= 0; --c)
    {
      const int q = std::min(this->Hash.Dims[c] - 1,
        std::max(0, static_cast<int>((x[c] - this->Hash.Origin[c]) / this->Hash.Cell)));
      b = b * this->Hash.Dims[c] + q;
    }
    return b;
  };
  for (vtkIdType id = 0; id < this->N; ++id)
  {
    if (this->Exists(id))
    {
      double x[3];
      this->GetPosition(id, x);
      ++this->Hash.Start[bucketOf(x) + 1];
    }
  }
  for (vtkIdType b = 0; b < buckets; ++b)
  {
    this->Hash.Start[b + 1] += this->Hash.Start[b];
  }
  this->Hash.Ids.resize(this->Hash.Start[buckets]);
  std::vector<vtkIdType> fill(this->Hash.Start.begin(), this->Hash.Start.end() - 1);
  for (vtkIdType id = 0; id < this->N; ++id)
  {
    if (this->Exists(id))
    {
      double x[3];
      this->GetPosition(id, x);
      this->Hash.Ids[fill[bucketOf(x)]++] = id;
    }
  }
  this->Hash.Time = now;
}

template <typename F>
void Internals::ForElementsNear(const double lo[3], const double hi[3], F&& f) const
{
  int q0[3], q1[3];
  for (int c = 0; c < 3; ++c)
  {
    const double a = (lo[c] - this->Hash.Origin[c]) / this->Hash.Cell;
    const double b = (hi[c] - this->Hash.Origin[c]) / this->Hash.Cell;
    if (b < -1.0 || a > this->Hash.Dims[c] + 1.0)
    {
      return;
    }
    q0[c] = std::max(0, static_cast<int>(std::floor(a)));
    q1[c] = std::min(this->Hash.Dims[c] - 1, static_cast<int>(std::floor(b)));
  }
  for (int z = q0[2]; z <= q1[2]; ++z)
  {
    for (int y = q0[1]; y <= q1[1]; ++y)
    {
      for (int x = q0[0]; x <= q1[0]; ++x)
      {
        const vtkIdType b =
          x + this->Hash.Dims[0] * (y + static_cast<vtkIdType>(this->Hash.Dims[1]) * z);
        for (vtkIdType n = this->Hash.Start[b]; n < this->Hash.Start[b + 1]; ++n)
        {
          if (f(this->Hash.Ids[n]))
          {
            return;
          }
        }
      }
    }
  }
}

//------------------------------------------------------------------------------
namespace
{
// Whether p lies inside a cell of `other` (whose hash is current).
bool InsideCells(const Internals& other, const double p[3])
{
  // A cell's min corner is within one bucket size of any point inside the cell.
  const double lo[3] = { p[0] - other.Hash.Cell, p[1] - other.Hash.Cell, p[2] - other.Hash.Cell };
  const double hi[3] = { p[0] + other.Hash.Cell, p[1] + other.Hash.Cell, p[2] + other.Hash.Cell };
  bool inside = false;
  other.ForElementsNear(lo, hi,
    [&](vtkIdType corner)
    {
      inside = other.CellContains(corner, p);
      return inside;
    });
  return inside;
}

// Whether an element of `other` lies inside one of the cells of `self` that touch `id`.
bool CellsAroundContainOther(const Internals& self, vtkIdType id, const Internals& other)
{
  int ijk[3];
  self.Ijk(id, ijk);
  for (int b = 0; b < 8; ++b)
  {
    const int c[3] = { ijk[0] - (b & 1), ijk[1] - ((b >> 1) & 1), ijk[2] - ((b >> 2) & 1) };
    if (c[0] < 0 || c[1] < 0 || c[2] < 0 || c[0] + 1 >= self.Dims[0] || c[1] + 1 >= self.Dims[1] ||
      c[2] + 1 >= self.Dims[2])
    {
      continue;
    }
    const vtkIdType corner = c[0] + c[1] * self.Stride[1] + c[2] * self.Stride[2];
    double lo[3] = { HUGE_VAL, HUGE_VAL, HUGE_VAL }, hi[3] = { -HUGE_VAL, -HUGE_VAL, -HUGE_VAL };
    bool exists = true;
    for (int v = 0; v < 8 && exists; ++v)
    {
      const vtkIdType vid =
        corner + (v & 1) + ((v >> 1) & 1) * self.Stride[1] + ((v >> 2) & 1) * self.Stride[2];
      exists = self.Exists(vid);
      double x[3];
      self.GetPosition(vid, x);
      for (int k = 0; k < 3; ++k)
      {
        lo[k] = std::min(lo[k], x[k]);
        hi[k] = std::max(hi[k], x[k]);
      }
    }
    if (!exists || !self.CellIntact(corner))
    {
      continue;
    }
    bool found = false;
    other.ForElementsNear(lo, hi,
      [&](vtkIdType e)
      {
        double p[3];
        other.GetPosition(e, p);
        found = p[0] >= lo[0] && p[0] <= hi[0] && p[1] >= lo[1] && p[1] <= hi[1] && p[2] >= lo[2] &&
          p[2] <= hi[2] && self.CellContains(corner, p);
        return found;
      });
    if (found)
    {
      return true;
    }
  }
  return false;
}
}

void Internals::BuildColliderHashes() const
{
  for (vtkChainMailLattice* other : this->Constraints.Colliders)
  {
    if (other->Internals)
    {
      other->Internals->BuildHash();
    }
  }
}

// Called from vtkSMPTools::For (relaxation): it only reads, the hashes built beforehand.
bool Internals::PositionCollides(const double x[3]) const
{
  if (this->Constraints.HasWalls)
  {
    for (int c = 0; c < 3; ++c)
    {
      if (x[c] < this->Constraints.Walls[2 * c] || x[c] > this->Constraints.Walls[2 * c + 1])
      {
        return true;
      }
    }
  }
  for (const auto& f : this->Constraints.Obstacles)
  {
    if (f->FunctionValue(x) < 0.0)
    {
      return true;
    }
  }
  for (vtkChainMailLattice* other : this->Constraints.Colliders)
  {
    if (!other->Internals)
    {
      continue; // the other object has no state (its input failed): nothing to hit
    }
    const vtkInternals& o = *other->Internals;
    if (InsideCells(o, x))
    {
      return true;
    }
  }
  return false;
}

void Internals::ComputeObjectBounds()
{
  double* b = this->Constraints.ObjectBounds;
  b[0] = b[2] = b[4] = HUGE_VAL;
  b[1] = b[3] = b[5] = -HUGE_VAL;
  this->Dispatch(
    [&](const auto* X, const auto*)
    {
      for (vtkIdType id = 0; id < this->N; ++id)
      {
        for (int c = 0; c < 3; ++c)
        {
          b[2 * c] = std::min(b[2 * c], static_cast<double>(X[3 * id + c]));
          b[2 * c + 1] = std::max(b[2 * c + 1], static_cast<double>(X[3 * id + c]));
        }
      }
    });
  this->Constraints.ObjectBoundsValid = true;
  this->Constraints.ObjectBoundsInflated = false;
}

bool Internals::MayCollide(const double p[3], const int g[3])
{
  if (!this->Constraints.Colliders.empty())
  {
    return true;
  }
  for (int attempt = 0; attempt < 2; ++attempt)
  {
    if (!this->Constraints.ObjectBoundsValid)
    {
      this->ComputeObjectBounds();
    }
    // Where moved elements can end up: where they were, or within the reach of the target
    // along lattice paths. A path's lower bounds along c add up to at most its net offset
    // times h (compression <= 1 <= stretch), for any tissue and any path, so the object laid
    // out at its rest spacing around the target bounds the reach.
    double* r = this->Constraints.ReachBounds;
    for (int c = 0; c < 3; ++c)
    {
      const double h = this->RestLength[c];
      r[2 * c] = std::min(this->Constraints.ObjectBounds[2 * c], p[c] - g[c] * h);
      r[2 * c + 1] =
        std::max(this->Constraints.ObjectBounds[2 * c + 1], p[c] + (this->Dims[c] - 1 - g[c]) * h);
    }
    const double lo[3] = { r[0], r[2], r[4] }, hi[3] = { r[1], r[3], r[5] };
    bool may = false;
    for (int c = 0; c < 3 && this->Constraints.HasWalls; ++c)
    {
      may =
        may || lo[c] < this->Constraints.Walls[2 * c] || hi[c] > this->Constraints.Walls[2 * c + 1];
    }
    for (size_t f = 0; f < this->Constraints.Obstacles.size() && !may; ++f)
    {
      may = MayReach(this->Constraints.Obstacles[f], lo, hi);
    }
    if (!may || !this->Constraints.ObjectBoundsInflated)
    {
      return may;
    }
    // The bounds grew from reach estimates: measure them again before giving up the skip.
    this->Constraints.ObjectBoundsValid = false;
    this->Constraints.ObjectBoundsInflated = false;
  }
  return true;
}

bool Internals::MovedCollide()
{
  if (this->Constraints.Obstacles.empty() && !this->Constraints.HasWalls &&
    this->Constraints.Colliders.empty())
  {
    return false;
  }
  const size_t n = this->Log.Size;
  if (n == 0)
  {
    return false;
  }
  return this->Dispatch(
    [&](const auto* X, const auto*)
    {
      double lo[3] = { HUGE_VAL, HUGE_VAL, HUGE_VAL }, hi[3] = { -HUGE_VAL, -HUGE_VAL, -HUGE_VAL };
      for (size_t m = 0; m < n; ++m)
      {
        const auto* x = X + 3 * this->Log.Ids[m];
        for (int c = 0; c < 3; ++c)
        {
          lo[c] = std::min(lo[c], static_cast<double>(x[c]));
          hi[c] = std::max(hi[c], static_cast<double>(x[c]));
        }
      }
      for (int c = 0; c < 3 && this->Constraints.ObjectBoundsValid; ++c)
      {
        this->Constraints.ObjectBounds[2 * c] =
          std::min(this->Constraints.ObjectBounds[2 * c], lo[c]);
        this->Constraints.ObjectBounds[2 * c + 1] =
          std::max(this->Constraints.ObjectBounds[2 * c + 1], hi[c]);
      }
      auto anyMoved = [&](auto&& test)
      {
        for (size_t m = 0; m < n; ++m)
        {
          const auto* xm = X + 3 * this->Log.Ids[m];
          const double x[3] = { static_cast<double>(xm[0]), static_cast<double>(xm[1]),
            static_cast<double>(xm[2]) };
          if (test(x, this->Log.Ids[m]))
          {
            return true;
          }
        }
        return false;
      };
      if (this->Constraints.HasWalls)
      {
        const double* w = this->Constraints.Walls;
        if (lo[0] < w[0] || hi[0] > w[1] || lo[1] < w[2] || hi[1] > w[3] || lo[2] < w[4] ||
          hi[2] > w[5])
        {
          return true; // the box of moved elements is exact: one of them is outside
        }
      }
      for (const auto& f : this->Constraints.Obstacles)
      {
        if (MayReach(f, lo, hi) &&
          anyMoved([&](const double* x, vtkIdType) { return f->FunctionValue(x) < 0.0; }))
        {
          return true;
        }
      }
      for (vtkChainMailLattice* other : this->Constraints.Colliders)
      {
        if (!other->Internals)
        {
          continue;
        }
        vtkInternals& o = *other->Internals;
        o.BuildHash();
        const double* ol = o.Hash.Origin;
        bool apart = false;
        // Pad by both objects' cell sizes: a moved element's cells reach that far from it.
        const double pad = o.Hash.Cell + 3.0 * this->Limits.LargestLinkReach;
        for (int c = 0; c < 3; ++c)
        {
          const double ohi = ol[c] + o.Hash.Dims[c] * o.Hash.Cell;
          apart = apart || hi[c] + pad < ol[c] || lo[c] - pad > ohi;
        }
        if (apart)
        {
          continue;
        }
        if (anyMoved([&](const double* x, vtkIdType id)
              { return InsideCells(o, x) || CellsAroundContainOther(*this, id, o); }))
        {
          return true;
        }
      }
      return false;
    });
}

bool Internals::RestCollides(std::string& why) const
{
  this->BuildColliderHashes();
  for (vtkIdType id = 0; id < this->N; ++id)
  {
    if (!this->Exists(id))
    {
      continue;
    }
    double x[3];
    this->GetPosition(id, x);
    bool hit = this->PositionCollides(x);
    for (vtkChainMailLattice* other : this->Constraints.Colliders)
    {
      hit = hit || (other->Internals && CellsAroundContainOther(*this, id, *other->Internals));
    }
    if (hit)
    {
      int ijk[3];
      this->Ijk(id, ijk);
      std::ostringstream err;
      err << "the object already collides at element (" << ijk[0] << "," << ijk[1] << "," << ijk[2]
          << ") at (" << x[0] << ", " << x[1] << ", " << x[2] << ")";
      why = err.str();
      return true;
    }
  }
  return false;
}

//------------------------------------------------------------------------------
bool vtkChainMailLattice::ContainsPoint(const double p[3])
{
  if (!this->Internals || this->Dimensions[0] < 2 || this->Dimensions[1] < 2 ||
    this->Dimensions[2] < 2)
  {
    return false;
  }
  this->Internals->BuildHash();
  return InsideCells(*this->Internals, p);
}
