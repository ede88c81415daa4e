// libFuzzer: the deformation itself. The input picks a small grid (2..6 per axis, spacing,
// shear of the rest shape), limits, pins, walls, a sphere obstacle, a second object and a
// sequence of moves with relaxation; after every move the invariants must hold (links
// within limits, pins at rest, no element in an obstacle or the other object, no NaN), and
// without pins or constraints the grabbed element must reach its target exactly.
#include "ChainMailInvariants.h"

#include "vtkChainMailLattice.h"
#include "vtkNew.h"
#include "vtkPoints.h"
#include "vtkSphere.h"
#include "vtkUnsignedCharArray.h"

#include <cstdio>
#include <cstdlib>
#include <vector>

namespace
{
struct Bytes
{
  const unsigned char* Data;
  std::size_t Size, At = 0;
  unsigned Next() { return At < Size ? Data[At++] : 0; }
  double Unit() { return Next() / 255.0; } // [0, 1]
  bool More() const { return At < Size; }
};

vtkSmartPointer<vtkPoints> Block(const int d[3], double h, double x0)
{
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  for (int k = 0; k < d[2]; ++k)
  {
    for (int j = 0; j < d[1]; ++j)
    {
      for (int i = 0; i < d[0]; ++i)
      {
        points->InsertNextPoint(x0 + i * h, j * h, k * h);
      }
    }
  }
  return points;
}
}

extern "C" int LLVMFuzzerTestOneInput(const unsigned char* data, std::size_t size)
{
  Bytes in{ data, size };
  const int d[3] = { 2 + static_cast<int>(in.Next() % 5), 2 + static_cast<int>(in.Next() % 5),
    2 + static_cast<int>(in.Next() % 5) };
  const double h = 0.25 + 2.0 * in.Unit();
  double compression[3], stretch[3], shear[3];
  for (int a = 0; a < 3; ++a)
  {
    compression[a] = 0.3 + 0.7 * in.Unit();
    stretch[a] = 1.0 + 1.5 * in.Unit();
    shear[a] = 0.6 * in.Unit();
  }
  vtkNew<vtkChainMailLattice> lattice;
  vtkSmartPointer<vtkPoints> rest = Block(d, h, 0.0);
  if (!lattice->Initialize(d, rest))
  {
    std::abort(); // a regular block is always a valid rest shape
  }
  if (!lattice->SetLimits(compression, stretch, shear))
  {
    std::abort();
  }
  const vtkIdType n = lattice->GetNumberOfElements();
  const unsigned pinEvery = in.Next() % 8; // 0: no pins
  if (pinEvery)
  {
    vtkNew<vtkUnsignedCharArray> pins;
    pins->SetNumberOfTuples(n);
    for (vtkIdType id = 0; id < n; ++id)
    {
      pins->SetValue(id, id % (pinEvery + 3) == 0 ? 1 : 0);
    }
    lattice->SetPinned(pins);
  }
  chainmail_invariants::Constraints c;
  const unsigned flags = in.Next();
  const double size3[3] = { (d[0] - 1) * h, (d[1] - 1) * h, (d[2] - 1) * h };
  if (flags & 1)
  {
    c.HasWalls = true;
    for (int a = 0; a < 3; ++a)
    {
      c.Walls[2 * a] = -h * 2.0 * in.Unit();
      c.Walls[2 * a + 1] = size3[a] + h * 2.0 * in.Unit();
    }
    if (!lattice->SetWalls(c.Walls))
    {
      std::abort();
    }
  }
  if (flags & 2)
  {
    // A sphere beside the block, never touching it at rest.
    const double r = h * (0.5 + in.Unit());
    c.Spheres.push_back(
      { size3[0] + r + h * (0.1 + in.Unit()), size3[1] * in.Unit(), size3[2] * in.Unit(), r });
    vtkNew<vtkSphere> sphere;
    sphere->SetCenter(c.Spheres[0][0], c.Spheres[0][1], c.Spheres[0][2]);
    sphere->SetRadius(r);
    if (!lattice->AddObstacle(sphere))
    {
      std::abort();
    }
  }
  vtkNew<vtkChainMailLattice> other;
  if (flags & 4)
  {
    const int od[3] = { 2, 2, 2 };
    other->Initialize(od, Block(od, h, -3.0 * h));
    if (!lattice->AddCollider(other))
    {
      std::abort();
    }
    c.SetOther(other);
  }
  const int relax = static_cast<int>(in.Next() % 4);
  while (in.More())
  {
    const int ijk[3] = { static_cast<int>(in.Next() % d[0]), static_cast<int>(in.Next() % d[1]),
      static_cast<int>(in.Next() % d[2]) };
    double x[3];
    lattice->GetPoints()->GetPoint(lattice->ElementId(ijk[0], ijk[1], ijk[2]), x);
    double target[3];
    for (int a = 0; a < 3; ++a)
    {
      target[a] = x[a] + (in.Unit() - 0.5) * 4.0 * h;
    }
    const double reached = lattice->Move(ijk[0], ijk[1], ijk[2], target);
    if (!(reached >= 0.0 && reached <= 1.0))
    {
      std::abort();
    }
    const vtkIdType id = lattice->ElementId(ijk[0], ijk[1], ijk[2]);
    // Closed form: with nothing in the way, the grabbed element reaches its target exactly.
    if (!pinEvery && !(flags & 7) &&
      (reached != 1.0 || lattice->GetPoints()->GetPoint(id)[0] != target[0] ||
        lattice->GetPoints()->GetPoint(id)[1] != target[1] ||
        lattice->GetPoints()->GetPoint(id)[2] != target[2]))
    {
      std::fprintf(stderr, "unconstrained move missed its target\n");
      std::abort();
    }
    if (relax)
    {
      lattice->Relax(relax, 1e-9, id);
    }
    const std::string broken = chainmail_invariants::Check(lattice, c, 1e-6);
    if (!broken.empty())
    {
      std::fprintf(stderr, "invariant broken: %s\n", broken.c_str());
      std::abort();
    }
  }
  return 0;
}
