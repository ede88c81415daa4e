// The invariants every ChainMail state must keep, shared by the deformation fuzzer and the
// soak test: finite positions, every link within its limits, pinned elements at rest, no
// element outside the walls, inside a sphere obstacle or inside the other object.
#ifndef ChainMailInvariants_h
#define ChainMailInvariants_h

#include "vtkChainMailLattice.h"
#include "vtkPoints.h"

#include <cmath>
#include <string>
#include <vector>

namespace chainmail_invariants
{
struct Constraints
{
  bool HasWalls = false;
  double Walls[6] = { 0, 0, 0, 0, 0, 0 };
  std::vector<std::vector<double>> Spheres; // cx, cy, cz, r
  vtkChainMailLattice* Other = nullptr;     // a collider whose cells no element may enter
  // Bounds of Other's points (it does not move): elements outside them cannot be inside it.
  double OtherBounds[6] = { 1, -1, 1, -1, 1, -1 };
  void SetOther(vtkChainMailLattice* other)
  {
    this->Other = other;
    other->GetPoints()->GetBounds(this->OtherBounds);
  }
};

// Empty when all hold, else what broke. `tolerance` is relative to the rest length for the
// links, absolute (world units) for the constraints.
inline std::string Check(vtkChainMailLattice* lattice, const Constraints& c, double tolerance)
{
  const double violation = lattice->GetMaxLimitViolation();
  if (!(violation <= tolerance))
  {
    return "a link breaks its limits by " + std::to_string(violation) + " rest lengths";
  }
  vtkPoints* points = lattice->GetPoints();
  vtkPoints* rest = lattice->GetRestPoints();
  const vtkIdType n = lattice->GetNumberOfElements();
  for (vtkIdType id = 0; id < n; ++id)
  {
    if (!lattice->IsElement(id))
    {
      continue;
    }
    double x[3], r[3];
    points->GetPoint(id, x);
    if (!std::isfinite(x[0]) || !std::isfinite(x[1]) || !std::isfinite(x[2]))
    {
      return "element " + std::to_string(id) + " is not finite";
    }
    if (lattice->IsPinned(id))
    {
      rest->GetPoint(id, r);
      if (x[0] != r[0] || x[1] != r[1] || x[2] != r[2])
      {
        return "pinned element " + std::to_string(id) + " moved";
      }
    }
    if (c.HasWalls)
    {
      for (int a = 0; a < 3; ++a)
      {
        if (x[a] < c.Walls[2 * a] - tolerance || x[a] > c.Walls[2 * a + 1] + tolerance)
        {
          return "element " + std::to_string(id) + " is outside the walls";
        }
      }
    }
    for (const std::vector<double>& s : c.Spheres)
    {
      const double d = std::sqrt((x[0] - s[0]) * (x[0] - s[0]) + (x[1] - s[1]) * (x[1] - s[1]) +
        (x[2] - s[2]) * (x[2] - s[2]));
      if (d < s[3] - tolerance)
      {
        return "element " + std::to_string(id) + " is inside a sphere obstacle";
      }
    }
    const double* ob = c.OtherBounds;
    if (c.Other && x[0] >= ob[0] && x[0] <= ob[1] && x[1] >= ob[2] && x[1] <= ob[3] &&
      x[2] >= ob[4] && x[2] <= ob[5] && c.Other->ContainsPoint(x))
    {
      return "element " + std::to_string(id) + " is inside the other object";
    }
  }
  return std::string();
}
}

#endif
