// vtkChainMailLattice::SetState: element positions set directly (undo, session files), with
// every cache kept as a move would keep it.
#include "vtkChainMailLatticeInternals.h"

#include "vtkDataArray.h"
#include "vtkIdList.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <type_traits>

namespace
{
using Box3 = chainmail::Box3;

// Write `n` positions (ids[m], or m when ids is null) from `positions` into X; the old
// values go into `old` so that a refused state can be put back. Returns false for a
// non-finite coordinate (nothing written then).
template <typename T>
bool Assign(vtkChainMailLattice::vtkInternals& in, T* X, const vtkIdType* ids, vtkIdType n,
  vtkDataArray* positions, std::vector<T>& old, Box3& box, std::string& why)
{
  for (vtkIdType m = 0; m < n; ++m)
  {
    double x[3];
    positions->GetTuple(m, x);
    if (!std::isfinite(x[0]) || !std::isfinite(x[1]) || !std::isfinite(x[2]))
    {
      std::ostringstream err;
      err << "position " << m << " is not finite";
      why = err.str();
      return false;
    }
  }
  old.resize(3 * static_cast<size_t>(n));
  for (vtkIdType m = 0; m < n; ++m)
  {
    const vtkIdType id = ids ? ids[m] : m;
    double x[3];
    positions->GetTuple(m, x);
    bool changed = false;
    for (int c = 0; c < 3; ++c)
    {
      old[3 * m + c] = X[3 * id + c];
      const T v = static_cast<T>(x[c]);
      changed |= v != X[3 * id + c];
      X[3 * id + c] = v;
    }
    if (changed)
    {
      int ijk[3];
      in.Ijk(id, ijk);
      box.Add(ijk[0], ijk[1], ijk[2]);
    }
  }
  return true;
}

struct LocalWorst : chainmail::Violation
{
  double Norm = 0.0; // the largest |coordinate| met, for the rounding allowance
};

// The worst link violation among links with an end in `box` (MaxViolation's measure).
template <typename T>
LocalWorst LocalViolation(const vtkChainMailLattice::vtkInternals& in, const T* X, const Box3& box)
{
  LocalWorst worst;
  for (int k = box.Min[2]; k <= box.Max[2]; ++k)
  {
    for (int j = box.Min[1]; j <= box.Max[1]; ++j)
    {
      for (int i = box.Min[0]; i <= box.Max[0]; ++i)
      {
        const vtkIdType e = i + j * in.Stride[1] + k * in.Stride[2];
        if (!in.Exists(e))
        {
          continue;
        }
        for (int c = 0; c < 3; ++c)
        {
          worst.Norm = std::max(worst.Norm, std::abs(static_cast<double>(X[3 * e + c])));
        }
        const int ijk[3] = { i, j, k };
        for (int a = 0; a < 3; ++a)
        {
          const vtkIdType nb = e + in.Stride[a];
          if (ijk[a] + 1 >= in.Dims[a] || !in.Exists(nb) || in.Limits.IsSevered(e, a))
          {
            continue;
          }
          const chainmail::LinkBox& link = in.Limits.Link(e, nb, a);
          for (int c = 0; c < 3; ++c)
          {
            const double d = static_cast<double>(X[3 * nb + c]) - static_cast<double>(X[3 * e + c]);
            const double v = std::max(link.Lo[c] - d, d - link.Hi[c]) / in.RestLength[a];
            if (v > worst.Amount || std::isnan(d))
            {
              worst.Amount = std::isnan(d) ? HUGE_VAL : v;
              worst.Element = e;
              worst.Axis = a;
            }
          }
        }
      }
    }
  }
  return worst;
}

template <typename T>
void PutBack(T* X, const vtkIdType* ids, vtkIdType n, const std::vector<T>& old)
{
  for (vtkIdType m = 0; m < n; ++m)
  {
    const vtkIdType id = ids ? ids[m] : m;
    for (int c = 0; c < 3; ++c)
    {
      X[3 * id + c] = old[3 * m + c];
    }
  }
}
}

bool vtkChainMailLattice::SetState(vtkDataArray* positions)
{
  this->LastError.clear();
  if (!this->Internals)
  {
    this->LastError = "the lattice is not initialized";
    return false;
  }
  if (!positions || positions->GetNumberOfComponents() != 3 ||
    positions->GetNumberOfTuples() != this->Internals->N)
  {
    std::ostringstream err;
    err << "SetState needs 3 components and " << this->Internals->N << " tuples";
    if (positions)
    {
      err << ", got " << positions->GetNumberOfComponents() << " and "
          << positions->GetNumberOfTuples();
    }
    this->LastError = err.str();
    return false;
  }
  return this->SetState(nullptr, positions);
}

bool vtkChainMailLattice::SetState(vtkIdList* ids, vtkDataArray* positions)
{
  this->LastError.clear();
  if (!this->Internals)
  {
    this->LastError = "the lattice is not initialized";
    return false;
  }
  vtkInternals& in = *this->Internals;
  const vtkIdType n = ids ? ids->GetNumberOfIds() : in.N;
  if (!positions || positions->GetNumberOfComponents() != 3 || positions->GetNumberOfTuples() != n)
  {
    std::ostringstream err;
    err << "SetState needs one 3-component position per id (" << n << ")";
    this->LastError = err.str();
    return false;
  }
  const vtkIdType* idp = ids ? ids->GetPointer(0) : nullptr;
  for (vtkIdType m = 0; idp && m < n; ++m)
  {
    if (idp[m] < 0 || idp[m] >= in.N)
    {
      std::ostringstream err;
      err << "SetState: element id " << idp[m] << " is outside the lattice (0.." << in.N - 1 << ")";
      this->LastError = err.str();
      return false;
    }
  }

  Box3 box = Box3::Empty();
  const bool ok = in.Dispatch(
    [&](auto* X, const auto*)
    {
      using T = std::remove_pointer_t<decltype(X)>;
      std::vector<T> old;
      if (!Assign(in, X, idp, n, positions, old, box, this->LastError))
      {
        return false;
      }
      if (box.IsEmpty())
      {
        return true;
      }
      // Only links touching a changed element can have started to break: check those (the
      // changed box grown by one layer), with the allowance for rounding SetMaterials gives.
      const LocalWorst v = LocalViolation(in, X, box.Dilated(1, in.Dims));
      double shortest = HUGE_VAL;
      for (double h : in.RestLength)
      {
        shortest = h > 0.0 ? std::min(shortest, h) : shortest;
      }
      const double eps = in.UseFloat ? 1.2e-7 : 2.3e-16;
      const double tolerance = 1e-5 + 8.0 * eps * v.Norm / shortest;
      if (v.Amount > tolerance)
      {
        int ijk[3];
        in.Ijk(v.Element, ijk);
        std::ostringstream err;
        err << "the state violates the limits: the link from element (" << ijk[0] << ", " << ijk[1]
            << ", " << ijk[2] << ") along lattice axis "
            << "ijk"[v.Axis] << " is off by " << v.Amount << " of its rest length";
        this->LastError = err.str();
        PutBack(X, idp, n, old);
        return false;
      }
      return true;
    });
  if (!ok || box.IsEmpty())
  {
    return ok;
  }
  // As after a move: the displacement and relaxation regions grow by what changed, and the
  // object bounds and collision hash are recomputed when next needed.
  in.Changes.DirtyBox.Add(box);
  in.Changes.DirtyRowsOnly = false; // the changed elements are not on the fast path's row marks
  in.Changes.RelaxBox.Add(box);
  in.Changes.EverMoved.Add(box);
  in.Hash.Time = 0;
  in.Constraints.ObjectBoundsValid = false;
  in.State->GetData()->Modified();
  in.State->Modified();
  this->Modified();
  return true;
}
