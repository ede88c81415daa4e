// Cutting and tearing (issue 13): the severed-link mask, the scalpel sweep, connected
// components over the surviving links, and the demand test that tears overstretched links.
#include "vtkChainMailLatticeInternals.h"

#include "vtkDataArray.h"
#include "vtkIntArray.h"
#include "vtkUnsignedCharArray.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <type_traits>

using chainmail::Box3;
using Internals = vtkChainMailLattice::vtkInternals;

namespace
{
void Sub(const double a[3], const double b[3], double out[3])
{
  for (int c = 0; c < 3; ++c)
  {
    out[c] = a[c] - b[c];
  }
}

void Cross(const double a[3], const double b[3], double out[3])
{
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

double Dot(const double a[3], const double b[3])
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

double Norm(const double a[3])
{
  return std::sqrt(Dot(a, a));
}

// Whether link p-q (p its -axis end) crosses triangle (v0, v1, v2), the triangle closed and
// the link half-open: a crossing at p counts, one at q does not, so a blade lying exactly on a
// plane of nodes severs one layer of links, not the two that meet there. A link in the
// triangle's plane does not cross the surface. The side of each end is tested first, with
// ends within a rounding distance of the plane on it, so that the rule does not hang on
// the rounding of a computed t.
bool SegmentHitsTriangle(
  const double p[3], const double q[3], const double v0[3], const double v1[3], const double v2[3])
{
  double d[3], e1[3], e2[3], h[3], s[3], qv[3], n[3], sq[3];
  Sub(q, p, d);
  Sub(v1, v0, e1);
  Sub(v2, v0, e2);
  Cross(e1, e2, n);
  Sub(p, v0, s);
  Sub(q, v0, sq);
  const double touch = 1e-9 * Norm(n) * Norm(d);
  double dp = Dot(n, s), dq = Dot(n, sq);
  dp = std::abs(dp) <= touch ? 0.0 : dp;
  dq = std::abs(dq) <= touch ? 0.0 : dq;
  if (dq == 0.0 || (dp != 0.0 && (dp > 0.0) == (dq > 0.0)))
  {
    return false; // q on the plane (or both ends in it), or both ends on one side
  }
  // Where the link meets the plane (Moeller-Trumbore's barycentric coordinates).
  Cross(d, e2, h);
  const double det = Dot(e1, h);
  if (!(std::abs(det) > 1e-12 * Norm(d) * Norm(e1) * Norm(e2)))
  {
    return false; // a degenerate triangle
  }
  const double f = 1.0 / det;
  const double u = f * Dot(s, h);
  if (u < 0.0 || u > 1.0)
  {
    return false;
  }
  Cross(s, e1, qv);
  const double v = f * Dot(d, qv);
  return v >= 0.0 && u + v <= 1.0;
}

bool Inside(const Box3& b, int i, int j, int k)
{
  return i >= b.Min[0] && i <= b.Max[0] && j >= b.Min[1] && j <= b.Max[1] && k >= b.Min[2] &&
    k <= b.Max[2];
}
}

//------------------------------------------------------------------------------
bool Internals::Sever(vtkIdType e, int axis)
{
  int ijk[3];
  this->Ijk(e, ijk);
  if (ijk[axis] + 1 >= this->Dims[axis] || !this->Exists(e) ||
    !this->Exists(e + this->Stride[axis]) || this->Limits.IsSevered(e, axis))
  {
    return false;
  }
  if (this->Limits.Severed.empty())
  {
    this->Limits.Severed.assign(this->N, 0); // the first cut; a tearing object has it already
  }
  this->Limits.Severed[e] |= static_cast<unsigned char>(1u << axis);
  ++this->Limits.SeveredCount;
  return true;
}

void Internals::AfterSevering(const Box3& where)
{
  if (this->Limits.FastPath || (this->Limits.SeveredCount > 0 && this->Limits.MaterialOf.empty()))
  {
    this->BuildPairBoxes(); // leaves the fast path, which does not know links
    this->ReserveMoveLog();
  }
  // The kept distance field and the sweep's conflict memory came from the old links.
  this->Search.Field.Valid = false;
  this->Search.SkipOctantSweep = 0;
  this->Hash.Time = 0; // cells with a cut link stop being solid
  // Forces across the cut are gone: the elements beside it may be out of equilibrium.
  this->Changes.RelaxBox.Add(where);
  this->SeveredTime.Modified();
  this->LastSeveredBox.Add(where);
}

bool Internals::CellIntact(vtkIdType c) const
{
  if (this->Limits.Severed.empty())
  {
    return true;
  }
  const vtkIdType s1 = this->Stride[1], s2 = this->Stride[2];
  const unsigned char* m = this->Limits.Severed.data();
  // The cell's 12 edges: 4 along each axis, owned by the corners on the axis' low face.
  return !(m[c] & 7) && !(m[c + 1] & 6) && !(m[c + s1] & 5) && !(m[c + s2] & 3) &&
    !(m[c + 1 + s1] & 4) && !(m[c + 1 + s2] & 2) && !(m[c + s1 + s2] & 1);
}

//------------------------------------------------------------------------------
bool Internals::ReadSeveredMask(
  vtkDataArray* mask, std::vector<unsigned char>& next, vtkIdType& count, std::string& why) const
{
  next.clear();
  count = 0;
  if (!mask)
  {
    return true;
  }
  if (mask->GetNumberOfTuples() != this->N || mask->GetNumberOfComponents() != 1)
  {
    std::ostringstream err;
    err << "the severed-links mask has " << mask->GetNumberOfTuples() << " tuples of "
        << mask->GetNumberOfComponents() << " components; it needs " << this->N << " of 1";
    why = err.str();
    return false;
  }
  next.assign(this->N, 0);
  for (vtkIdType id = 0; id < this->N; ++id)
  {
    const double v = mask->GetComponent(id, 0);
    if (!(v >= 0.0 && v <= 7.0) || v != std::floor(v))
    {
      std::ostringstream err;
      err << "severed-links value " << v << " at point " << id
          << " is not a bit mask of the +i, +j, +k links (0..7)";
      why = err.str();
      return false;
    }
    int ijk[3];
    this->Ijk(id, ijk);
    unsigned char bits = 0;
    for (int a = 0; a < 3; ++a)
    {
      // Only links that exist can be cut; other bits are dropped.
      if ((static_cast<int>(v) >> a & 1) && ijk[a] + 1 < this->Dims[a] && this->Exists(id) &&
        this->Exists(id + this->Stride[a]))
      {
        bits |= static_cast<unsigned char>(1u << a);
        ++count;
      }
    }
    next[id] = bits;
  }
  return true;
}

//------------------------------------------------------------------------------
vtkIdType vtkChainMailLattice::Cut(
  const double a0[3], const double b0[3], const double a1[3], const double b1[3])
{
  this->LastError.clear();
  if (!this->Internals)
  {
    this->LastError = "the lattice is not initialized";
    return 0;
  }
  const double* pts[4] = { a0, b0, a1, b1 };
  double lo[3] = { HUGE_VAL, HUGE_VAL, HUGE_VAL }, hi[3] = { -HUGE_VAL, -HUGE_VAL, -HUGE_VAL };
  for (const double* p : pts)
  {
    for (int c = 0; c < 3; ++c)
    {
      if (!std::isfinite(p[c]))
      {
        this->LastError = "the blade is not finite";
        return 0;
      }
      // The crossing test multiplies three coordinate differences: beyond this it overflows.
      if (std::abs(p[c]) > 1e100)
      {
        this->LastError = "the blade's coordinates are too large (beyond 1e100)";
        return 0;
      }
      lo[c] = std::min(lo[c], p[c]);
      hi[c] = std::max(hi[c], p[c]);
    }
  }
  // The swept quad a0 b0 b1 a1 as two triangles; it must have an area.
  // Measured on the blade scaled to a unit box, so that neither tiny nor large blades under-
  // or overflow.
  const double size = std::max({ hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2] });
  double u[3], v[3], w[3], n0[3], n1[3];
  for (int c = 0; c < 3; ++c)
  {
    const double scale = size > 0.0 ? 1.0 / size : 0.0;
    u[c] = (b0[c] - a0[c]) * scale;
    v[c] = (b1[c] - a0[c]) * scale;
    w[c] = (a1[c] - a0[c]) * scale;
  }
  Cross(u, v, n0);
  Cross(v, w, n1);
  if (!(size > 0.0) || !(Norm(n0) + Norm(n1) > 1e-12))
  {
    this->LastError = "the blade sweeps no area (a point, or a blade moved along itself)";
    return 0;
  }

  vtkInternals& in = *this->Internals;
  vtkIdType count = 0;
  Box3 cut = Box3::Empty();
  in.Dispatch(
    [&](auto* X, const auto* R)
    {
      auto test = [&](vtkIdType e, int a, int i, int j, int k)
      {
        const vtkIdType nb = e + in.Stride[a];
        if (in.Limits.IsSevered(e, a) || !in.Exists(e) || !in.Exists(nb))
        {
          return;
        }
        double p[3], q[3];
        for (int c = 0; c < 3; ++c)
        {
          p[c] = X[3 * e + c];
          q[c] = X[3 * nb + c];
          if (std::max(p[c], q[c]) < lo[c] || std::min(p[c], q[c]) > hi[c])
          {
            return;
          }
        }
        if ((SegmentHitsTriangle(p, q, a0, b0, b1) || SegmentHitsTriangle(p, q, a0, b1, a1)) &&
          in.Sever(e, a))
        {
          ++count;
          cut.Add(i, j, k);
          const int o[3] = { i + (a == 0), j + (a == 1), k + (a == 2) };
          cut.Add(o[0], o[1], o[2]);
        }
      };
      // The links that may have left their rest place lie in the box of everything moved
      // since the rest shape; the others are where the rest grid says, so only the grid
      // cells under the sweep's bounds are looked at: the cost follows the sweep.
      const Box3& moved = in.Changes.EverMoved;
      Box3 rest = Box3{ { 0, 0, 0 }, { in.Dims[0] - 1, in.Dims[1] - 1, in.Dims[2] - 1 } };
      if (in.RestIsRegular)
      {
        vtkIdType first = 0;
        while (first < in.N && !in.Exists(first))
        {
          ++first;
        }
        int f[3];
        in.Ijk(first, f);
        double origin[3];
        for (int c = 0; c < 3; ++c)
        {
          origin[c] = static_cast<double>(R[3 * first + c]) - f[c] * in.RestLength[c];
        }
        for (int c = 0; c < 3; ++c)
        {
          const double h = in.RestLength[c] > 0.0 ? in.RestLength[c] : 1.0;
          // A rest link from index q along c spans [q, q + 1] h: it can meet [lo, hi] only
          // from q = ceil(lo / h) - 1 to floor(hi / h) (links across c sit at q h itself).
          // The slack covers rounding of the rest coordinates.
          const double from = std::ceil((lo[c] - origin[c]) / h - 1e-6) - 1.0;
          const double to = std::floor((hi[c] - origin[c]) / h + 1e-6);
          rest.Min[c] = static_cast<int>(std::max(0.0, std::min(from, in.Dims[c] - 1.0)));
          rest.Max[c] = static_cast<int>(std::max(-1.0, std::min(to, in.Dims[c] - 1.0)));
          if (to < 0.0 || from > in.Dims[c] - 1.0)
          {
            rest.SetEmpty();
            break;
          }
        }
      }
      for (int k = rest.Min[2]; k <= rest.Max[2]; ++k)
      {
        for (int j = rest.Min[1]; j <= rest.Max[1]; ++j)
        {
          for (int i = rest.Min[0]; i <= rest.Max[0]; ++i)
          {
            const vtkIdType e = i + j * in.Stride[1] + k * in.Stride[2];
            const bool eMoved = Inside(moved, i, j, k);
            for (int a = 0; a < 3; ++a)
            {
              const int o[3] = { i + (a == 0), j + (a == 1), k + (a == 2) };
              if (o[a] < in.Dims[a] &&
                (!in.RestIsRegular || (!eMoved && !Inside(moved, o[0], o[1], o[2]))))
              {
                test(e, a, i, j, k);
              }
            }
          }
        }
      }
      if (!in.RestIsRegular || moved.IsEmpty())
      {
        return;
      }
      // Links with an end in the moved box: its owners lie in the box grown by one toward -.
      Box3 owners = moved;
      for (int c = 0; c < 3; ++c)
      {
        owners.Min[c] = std::max(0, owners.Min[c] - 1);
      }
      for (int k = owners.Min[2]; k <= owners.Max[2]; ++k)
      {
        for (int j = owners.Min[1]; j <= owners.Max[1]; ++j)
        {
          for (int i = owners.Min[0]; i <= owners.Max[0]; ++i)
          {
            const vtkIdType e = i + j * in.Stride[1] + k * in.Stride[2];
            const bool eMoved = Inside(moved, i, j, k);
            for (int a = 0; a < 3; ++a)
            {
              const int o[3] = { i + (a == 0), j + (a == 1), k + (a == 2) };
              if (o[a] < in.Dims[a] && (eMoved || Inside(moved, o[0], o[1], o[2])))
              {
                test(e, a, i, j, k);
              }
            }
          }
        }
      }
    });
  if (count > 0)
  {
    in.AfterSevering(cut);
    this->Modified();
  }
  this->LastCutCount = count;
  return count;
}

bool vtkChainMailLattice::SeverLink(int i, int j, int k, int axis)
{
  this->LastError.clear();
  if (!this->Internals || axis < 0 || axis > 2 || i < 0 || j < 0 || k < 0 ||
    i >= this->Dimensions[0] || j >= this->Dimensions[1] || k >= this->Dimensions[2])
  {
    this->LastError = "no such link";
    return false;
  }
  vtkInternals& in = *this->Internals;
  if (!in.Sever(this->ElementId(i, j, k), axis))
  {
    return false;
  }
  Box3 where = Box3::Empty();
  where.Add(i, j, k);
  where.Add(i + (axis == 0), j + (axis == 1), k + (axis == 2));
  in.AfterSevering(where);
  this->Modified();
  return true;
}

bool vtkChainMailLattice::IsSevered(vtkIdType id, int axis) const
{
  return this->Internals && id >= 0 && id < this->Internals->N && axis >= 0 && axis < 3 &&
    this->Internals->Limits.IsSevered(id, axis);
}

bool vtkChainMailLattice::CanTear() const
{
  return this->Internals && this->Internals->Limits.Tears;
}

vtkIdType vtkChainMailLattice::GetNumberOfSeveredLinks() const
{
  return this->Internals ? this->Internals->Limits.SeveredCount : 0;
}

vtkMTimeType vtkChainMailLattice::GetSeveredTime() const
{
  return this->Internals ? this->Internals->SeveredTime.GetMTime() : 0;
}

void vtkChainMailLattice::GetSeveredRegion(int extent[6], bool clear)
{
  Box3 b = Box3::Empty();
  if (this->Internals)
  {
    b = this->Internals->LastSeveredBox;
    if (clear)
    {
      this->Internals->LastSeveredBox.SetEmpty();
    }
  }
  for (int c = 0; c < 3; ++c)
  {
    extent[2 * c] = b.IsEmpty() ? 0 : b.Min[c];
    extent[2 * c + 1] = b.IsEmpty() ? -1 : b.Max[c];
  }
}

void vtkChainMailLattice::GetSeveredLinks(vtkUnsignedCharArray* mask) const
{
  if (!mask)
  {
    return;
  }
  const vtkIdType n = this->Internals ? this->Internals->N : 0;
  mask->SetNumberOfComponents(1);
  mask->SetNumberOfTuples(n);
  if (n == 0)
  {
    return;
  }
  const std::vector<unsigned char>& s = this->Internals->Limits.Severed;
  if (s.empty())
  {
    std::fill_n(mask->GetPointer(0), n, 0);
  }
  else
  {
    std::copy(s.begin(), s.end(), mask->GetPointer(0));
  }
}

bool vtkChainMailLattice::SetSeveredLinks(vtkDataArray* mask)
{
  this->LastError.clear();
  if (!this->Internals)
  {
    this->LastError = "the lattice is not initialized";
    return false;
  }
  vtkInternals& in = *this->Internals;
  std::vector<unsigned char> next;
  vtkIdType count = 0;
  if (!in.ReadSeveredMask(mask, next, count, this->LastError))
  {
    return false;
  }
  if (count == 0 && !in.Limits.Tears)
  {
    next.clear();
  }
  else if (next.empty())
  {
    next.assign(in.N, 0);
  }
  std::swap(in.Limits.Severed, next);
  std::swap(in.Limits.SeveredCount, count);
  // Links that come back must hold in the current state (an undo restores positions first).
  const chainmail::Violation worst = in.MaxViolation();
  double shortest = HUGE_VAL;
  for (double h : in.RestLength)
  {
    shortest = h > 0.0 ? std::min(shortest, h) : shortest;
  }
  const double eps = in.UseFloat ? 1.2e-7 : 2.3e-16;
  const double tolerance = 1e-5 + 8.0 * eps * in.State->GetData()->GetMaxNorm() / shortest;
  if (worst.Amount > tolerance)
  {
    int ijk[3];
    in.Ijk(worst.Element, ijk);
    std::ostringstream err;
    err << "a link the mask restores breaks the limits in the current state: the link from "
        << "element (" << ijk[0] << ", " << ijk[1] << ", " << ijk[2] << ") along "
        << "ijk"[worst.Axis] << " is off by " << worst.Amount << " of its rest length";
    this->LastError = err.str();
    std::swap(in.Limits.Severed, next);
    std::swap(in.Limits.SeveredCount, count);
    return false;
  }
  // Back onto the fast path when the last cut heals, off it when the first comes.
  in.BuildPairBoxes();
  if (!in.Limits.FastPath)
  {
    in.ReserveMoveLog();
  }
  in.Search.SkipOctantSweep = 0;
  in.Hash.Time = 0;
  const Box3 all{ { 0, 0, 0 }, { in.Dims[0] - 1, in.Dims[1] - 1, in.Dims[2] - 1 } };
  in.Changes.RelaxBox = all;
  in.SeveredTime.Modified();
  in.LastSeveredBox = all;
  this->Modified();
  return true;
}

int vtkChainMailLattice::ComputeComponents(vtkIntArray* ids) const
{
  if (!this->Internals)
  {
    if (ids)
    {
      ids->SetNumberOfTuples(0);
    }
    return 0;
  }
  const vtkInternals& in = *this->Internals;
  if (in.Limits.Severed.empty() && in.Limits.MaterialOf.empty())
  {
    // Uncut and every point an element: one piece, and no union-find memory to keep.
    if (ids)
    {
      ids->SetNumberOfComponents(1);
      ids->SetNumberOfTuples(in.N);
      std::fill_n(ids->GetPointer(0), in.N, 0);
    }
    return 1;
  }
  // Union-find in one pass over the lattice in memory order (each element joins its -i, -j,
  // -k neighbours across surviving links), then the roots numbered in order of first
  // appearance: no queue, no index division.
  // Kept between calls: fresh pages for 8 bytes an element cost more than the labelling.
  std::vector<vtkIdType>& parent = in.ComponentParent;
  parent.assign(in.N, -1);
  auto find = [&](vtkIdType e)
  {
    while (parent[e] != e)
    {
      parent[e] = parent[parent[e]]; // path halving
      e = parent[e];
    }
    return e;
  };
  auto unite = [&](vtkIdType a, vtkIdType b)
  {
    a = find(a);
    b = find(b);
    if (a != b)
    {
      parent[std::max(a, b)] = std::min(a, b); // the lower id stays the root
    }
  };
  const vtkIdType s1 = in.Stride[1], s2 = in.Stride[2];
  const bool cut = !in.Limits.Severed.empty();
  const unsigned char* m = cut ? in.Limits.Severed.data() : nullptr;
  vtkIdType e = 0;
  for (int k = 0; k < in.Dims[2]; ++k)
  {
    for (int j = 0; j < in.Dims[1]; ++j)
    {
      for (int i = 0; i < in.Dims[0]; ++i, ++e)
      {
        if (!in.Exists(e))
        {
          continue;
        }
        parent[e] = e;
        if (i > 0 && parent[e - 1] >= 0 && !(m && (m[e - 1] & 1)))
        {
          unite(e - 1, e);
        }
        if (j > 0 && parent[e - s1] >= 0 && !(m && (m[e - s1] & 2)))
        {
          unite(e - s1, e);
        }
        if (k > 0 && parent[e - s2] >= 0 && !(m && (m[e - s2] & 4)))
        {
          unite(e - s2, e);
        }
      }
    }
  }
  // Roots are the least id of their component, so one pass in id order numbers them (the
  // root's number is kept in its parent slot, as -2 - number).
  int count = 0;
  int* label = nullptr;
  if (ids)
  {
    ids->SetNumberOfComponents(1);
    ids->SetNumberOfTuples(in.N);
    label = ids->GetPointer(0);
  }
  for (vtkIdType id = 0; id < in.N; ++id)
  {
    int value = -1;
    if (parent[id] == id)
    {
      value = count++;
    }
    else if (parent[id] >= 0)
    {
      const vtkIdType root = find(id);
      value = label ? label[root] : -1;
    }
    if (label)
    {
      label[id] = value;
    }
  }
  return count;
}

//------------------------------------------------------------------------------
// Tearing. The demand on a link is the length, along its axis, it would need for the element
// the move dragged through it to have stayed where it was: the near end's new position
// against the far end's old one. A link that the move left at its stretch limit while its
// demand passes the link's tear ratio breaks; the most demanded first (ties: the one nearest
// the grabbed element), and the move is then redone without it.
bool Internals::MostDemandedTear(vtkIdType g, vtkIdType& owner, int& axis) const
{
  owner = -1;
  axis = -1;
  if (!this->Limits.Tears)
  {
    return false;
  }
  int gijk[3];
  this->Ijk(g, gijk);
  double best = 0.0;
  long bestDistance = 0;
  this->Dispatch(
    [&](const auto* X, const auto*)
    {
      using T = std::remove_const_t<std::remove_pointer_t<decltype(X)>>;
      const T* old = nullptr;
      if constexpr (std::is_same<T, float>::value)
      {
        old = this->Log.OldF.get();
      }
      else
      {
        old = this->Log.OldD.get();
      }
      for (size_t m = 0; m < this->Log.Size; ++m)
      {
        const vtkIdType e = this->Log.Ids[m];
        if (e == g)
        {
          continue; // the grabbed element is put, not dragged
        }
        const auto* oe = old + 3 * m;
        int ijk[3];
        this->Ijk(e, ijk);
        const int me = this->Limits.MaterialIndex(e);
        for (int a = 0; a < 3; ++a)
        {
          const double h = this->RestLength[a];
          if (X[3 * e + a] == oe[a] || !(h > 0.0))
          {
            continue;
          }
          for (int dir = -1; dir <= 1; dir += 2)
          {
            if (ijk[a] + dir < 0 || ijk[a] + dir >= this->Dims[a])
            {
              continue;
            }
            const vtkIdType nb = e + dir * this->Stride[a];
            const vtkIdType from = dir > 0 ? e : nb;
            if (!this->Exists(nb) || this->Limits.IsSevered(from, a))
            {
              continue;
            }
            const int mn = this->Limits.MaterialIndex(nb);
            const double tu = this->Limits.Materials[me].Tear, tv = this->Limits.Materials[mn].Tear;
            if (!(tu > 0.0 && tv > 0.0))
            {
              continue;
            }
            const double tear = 0.5 * (tu + tv);
            const chainmail::LinkBox& box = this->Limits.PairBox(this->Limits.MaterialIndex(from),
              this->Limits.MaterialIndex(from + this->Stride[a]), a);
            // Lengths along the link's axis, oriented from its -a end to its +a end.
            const double now = dir * (static_cast<double>(X[3 * nb + a]) - X[3 * e + a]);
            const double demand = dir * (static_cast<double>(X[3 * nb + a]) - oe[a]);
            // At the limit up to rounding of the coordinates (Eps: a few ulps of them).
            if (now < box.Hi[a] - std::max(1e-6 * h, 4.0 * this->Eps) || !(demand > tear * h))
            {
              continue;
            }
            const double ratio = demand / h;
            int nijk[3];
            this->Ijk(nb, nijk);
            const long distance = std::abs(nijk[0] - gijk[0]) + std::abs(nijk[1] - gijk[1]) +
              std::abs(nijk[2] - gijk[2]);
            const bool better = owner < 0 || ratio > best * (1.0 + 1e-9) ||
              (ratio >= best * (1.0 - 1e-9) && distance < bestDistance);
            if (better)
            {
              best = ratio;
              bestDistance = distance;
              owner = from;
              axis = a;
            }
          }
        }
      }
    });
  return owner >= 0;
}
