// Independent oracles for the ChainMail tests: they re-derive limits and the closed form
// from the spec (Documentation/Algorithm.md) instead of asking the code under test.
#ifndef ChainMailTestUtilities_h
#define ChainMailTestUtilities_h

#include "vtkSmartPointer.h"

#include <array>
#include <functional>
#include <random>
#include <string>
#include <vector>

class vtkChainMailLattice;
class vtkIntArray;
class vtkPoints;
class vtkStructuredGrid;

namespace chainmail_test
{
using Vec3 = std::array<double, 3>;

struct Limits
{
  Vec3 Compression{ { 0.8, 0.8, 0.8 } };
  Vec3 Stretch{ { 1.2, 1.2, 1.2 } };
  Vec3 Shear{ { 0.1, 0.1, 0.1 } };
};

struct Grid
{
  int Dims[3] = { 1, 1, 1 };
  Vec3 Spacing{ { 1, 1, 1 } };
  Vec3 Origin{ { 0, 0, 0 } };
  long Id(int i, int j, int k) const { return i + Dims[0] * (j + static_cast<long>(Dims[1]) * k); }
  long Size() const { return static_cast<long>(Dims[0]) * Dims[1] * Dims[2]; }
};

// A lattice with these limits and the regular rest points of `grid` (the test fails if the
// lattice refuses them).
vtkSmartPointer<vtkChainMailLattice> MakeLattice(
  const Grid& grid, const Limits& limits, bool useFloat = false);

// Regular rest points of `grid`, float or double.
vtkSmartPointer<vtkPoints> MakePoints(const Grid& grid, bool useFloat = false);
vtkSmartPointer<vtkStructuredGrid> MakeStructuredGrid(const Grid& grid, bool useFloat = false);

std::vector<Vec3> Positions(vtkPoints* points);

// Largest violation of any link of `x`, relative to the rest length of its axis.
double MaxViolation(const Grid& grid, const Limits& limits, const std::vector<Vec3>& x);

// Documentation/Algorithm.md, "Why checking only the sponsor is enough: the closed form":
// every element ends at clamp(old, P + R(offset)).
std::vector<Vec3> ClosedForm(const Grid& grid, const Limits& limits, const std::vector<Vec3>& old,
  int gi, int gj, int gk, const Vec3& target);

// Largest t in [0, 1] for which the grabbed element at `start` can go to
// start + t (target - start) without moving any pinned element (closed form).
double LargestPermissibleStep(const Grid& grid, const Limits& limits, const std::vector<Vec3>& old,
  const std::vector<char>& pinned, int gi, int gj, int gk, const Vec3& target);

// The exact per-component definition (Documentation/Algorithm.md, "What the general path
// computes"): per component, the grabbed element's connected component over the surviving
// links goes to clamp(old, t + L, t + U) (Bellman-Ford); every other element stays.
// byLabel[label[e]] are element e's limits (a link takes the mean of each ratio), label 0 is
// no element; `severed(e, a)` says whether the link from e along +a is cut (empty: none).
std::vector<Vec3> ExactDefinition(const Grid& grid, const std::vector<Limits>& byLabel,
  const std::vector<int>& label, const std::vector<Vec3>& x, long g, const Vec3& t,
  const std::function<bool(long, int)>& severed = {});

Grid RandomGrid(std::mt19937& rng, int maxPerAxis = 12);

// Largest violation of any link between two elements (label != 0) of `x`, each link taking
// the mean of its two elements' limits, relative to its rest length; links `severed` cuts
// (none when empty) are skipped.
double MaxViolationMixed(const Grid& grid, const std::vector<Limits>& byLabel,
  const std::vector<int>& label, const std::vector<Vec3>& x,
  const std::function<bool(long, int)>& severed = {});

// A point within `reach` (a fraction of the extent) around the grid on every side.
Vec3 RandomTarget(std::mt19937& rng, const Grid& grid, double reach);

// A "Label" array of `values`, one per grid point.
vtkSmartPointer<vtkIntArray> Labels(const Grid& grid, const std::vector<int>& values);

// Largest component difference between `a` and `b`; `where` is its point id (-1 if none).
double MaxDifference(const std::vector<Vec3>& a, const std::vector<Vec3>& b, long& where);

// One random grab of `lattice` (built on `grid` with per-label limits) compared with
// ExactDefinition: an element drawn at random goes toward a random target within 0.3 of the
// extent, in full (the object is unpinned). Drawn is false when the draw hit no element
// (label 0: nothing moved); Failure says how the result differs, empty when it is exact
// within the rounding of the point type.
struct RandomMove
{
  bool Drawn = false;
  std::string Failure;
  long MovedCount = 0;
  std::vector<Vec3> After;
};
RandomMove RandomMoveAgainstExactDefinition(vtkChainMailLattice* lattice, const Grid& grid,
  const std::vector<Limits>& byLabel, const std::vector<int>& label, bool useFloat,
  std::mt19937& rng, const std::function<bool(long, int)>& severed = {});
Limits RandomLimits(std::mt19937& rng);
}

#endif
