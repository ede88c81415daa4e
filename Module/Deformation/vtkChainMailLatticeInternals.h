// Private to ChainMail::Deformation: the flat-array state of vtkChainMailLattice and the
// loops over it, shared by the propagation, collision and relaxation translation units.
#ifndef vtkChainMailLatticeInternals_h
#define vtkChainMailLatticeInternals_h

#include "vtkChainMailLattice.h"

#include "vtkPoints.h"
#include "vtkSmartPointer.h"
#include "vtkTimeStamp.h"

#include <algorithm>
#include <climits>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

class vtkImplicitFunction;

namespace chainmail
{
// Axis-aligned bounds of a link vector d = neighbour(+a) - element along lattice axis a:
// the deformation limits and the elastic range (dead zone), in world units.
struct LinkBox
{
  double Lo[3];
  double Hi[3];
  double ElasticLo[3];
  double ElasticHi[3];
};

// Per-material ratios (index 0 is "no element").
struct Material
{
  double Compression[3], Stretch[3], Shear[3];
  double ElasticCompression[3], ElasticStretch[3], ElasticShear[3];
  double Relaxation;
  double Tear; // tear_stretch ratio along every axis; 0 = never tears
};

struct Box3
{
  int Min[3];
  int Max[3];
  static Box3 Empty()
  {
    Box3 b;
    b.SetEmpty();
    return b;
  }
  void SetEmpty()
  {
    for (int a = 0; a < 3; ++a)
    {
      this->Min[a] = std::numeric_limits<int>::max();
      this->Max[a] = -1;
    }
  }
  bool IsEmpty() const
  {
    return this->Max[0] < this->Min[0] || this->Max[1] < this->Min[1] ||
      this->Max[2] < this->Min[2];
  }
  void Add(const Box3& o)
  {
    for (int a = 0; a < 3; ++a)
    {
      this->Min[a] = std::min(this->Min[a], o.Min[a]);
      this->Max[a] = std::max(this->Max[a], o.Max[a]);
    }
  }
  void Add(int i, int j, int k)
  {
    const int p[3] = { i, j, k };
    for (int a = 0; a < 3; ++a)
    {
      this->Min[a] = std::min(this->Min[a], p[a]);
      this->Max[a] = std::max(this->Max[a], p[a]);
    }
  }
  // Grow by `n` layers, clipped to the lattice.
  Box3 Dilated(int n, const int dims[3]) const
  {
    if (this->IsEmpty())
    {
      return *this;
    }
    Box3 b;
    for (int a = 0; a < 3; ++a)
    {
      b.Min[a] = std::max(0, this->Min[a] - n);
      b.Max[a] = std::min(dims[a] - 1, this->Max[a] + n);
    }
    return b;
  }
};

struct Violation
{
  double Amount = 0.0; // relative to the rest length of the link's axis
  vtkIdType Element = -1;
  int Axis = -1;
};

// An element waiting in the exact search's bucket queue: the bound it was queued with
// (stale once the element's bound tightens) and its reduced key, which orders the queue.
struct QueueEntry
{
  double Value;
  double Key;
  vtkIdType Id;
};

// A link box is stated for the link from an element to its neighbour along +axis; seen
// from the neighbour (toward -axis) it is negated and swapped. The one place that orients a
// box: the bounds on x(n) - x(e) for n one step from e toward -axis when `minus`, else
// toward +axis; `elastic` picks the elastic range instead of the deformation limits.
inline void OrientLinkBox(const LinkBox& box, bool minus, bool elastic, double lo[3], double hi[3])
{
  const double* l = elastic ? box.ElasticLo : box.Lo;
  const double* h = elastic ? box.ElasticHi : box.Hi;
  for (int c = 0; c < 3; ++c)
  {
    lo[c] = minus ? -h[c] : l[c];
    hi[c] = minus ? -l[c] : h[c];
  }
}

// Materials and the link limits between them (vtkChainMailLattice.cxx builds them).
// MaterialOf is empty for a full lattice of material 1; otherwise one entry per element,
// 0 where there is no element.
struct PairLimits
{
  std::vector<Material> Materials; // [0] unused
  std::vector<uint16_t> MaterialOf;
  std::vector<LinkBox> Boxes; // [(mu * M + mv) * 3 + axis]
  // A full lattice whose links all have the same limits: the fast path applies.
  bool FastPath = true;
  int SoleMaterial = 1; // the material index of every element when FastPath
  // The largest sum of a box's upper bounds (stretch plus both shears, times h) over all
  // pairs and axes: how far a cell of links can reach from one of its corners.
  double LargestLinkReach = 0.0;
  // The boxes oriented (OrientLinkBox) per direction, [((dir * M + mp) * M + me) * 3 + axis]
  // * 6, lo[3] then hi[3], in the points' precision: the sweeps' table.
  std::vector<float> OrientedF;
  std::vector<double> OrientedD;

  // Severed links (cutting, tearing): bit a of Severed[e] is set when the link from e to its
  // neighbour along +a is cut. Empty while nothing is cut, which keeps the fast path and
  // costs the uncut paths one emptiness test.
  std::vector<unsigned char> Severed;
  vtkIdType SeveredCount = 0;
  // Some material tears (Material::Tear > 0): moves measure the demand on their links.
  bool Tears = false;

  bool Exists(vtkIdType id) const { return this->MaterialOf.empty() || this->MaterialOf[id]; }
  // Whether the link from `from` to its neighbour along +axis is cut.
  bool IsSevered(vtkIdType from, int axis) const
  {
    return !this->Severed.empty() && ((this->Severed[from] >> axis) & 1);
  }
  int MaterialIndex(vtkIdType id) const
  {
    return this->MaterialOf.empty() ? 1 : this->MaterialOf[id];
  }
  const LinkBox& PairBox(int mu, int mv, int axis) const
  {
    return this->Boxes[(mu * this->Materials.size() + mv) * 3 + axis];
  }
  // The box of the link from `from` to its neighbour `to` along +axis.
  const LinkBox& Link(vtkIdType from, vtkIdType to, int axis) const
  {
    return this->PairBox(this->MaterialIndex(from), this->MaterialIndex(to), axis);
  }
  const float* Oriented(const float*, int dir, int mp, int me, int axis) const
  {
    const size_t m = this->Materials.size();
    return this->OrientedF.data() + (((dir * m + mp) * m + me) * 3 + axis) * 6;
  }
  const double* Oriented(const double*, int dir, int mp, int me, int axis) const
  {
    const size_t m = this->Materials.size();
    return this->OrientedD.data() + (((dir * m + mp) * m + me) * 3 + axis) * 6;
  }
  // Boxes, the oriented tables and LargestLinkReach from the materials and the rest
  // lengths; FastPath.
  void Build(const double restLength[3]);
};

// Pinned elements: a flag per element (empty when none) and their ids.
struct PinSet
{
  std::vector<unsigned char> Flags;
  std::vector<vtkIdType> Ids;
  vtkIdType Count = 0;
  vtkTimeStamp Time; // set by SetPinned and at construction
};

// What else constrains a move: obstacles, walls and other objects.
struct Constraints
{
  // The object stays where each function is >= 0, and inside the walls.
  std::vector<vtkSmartPointer<vtkImplicitFunction>> Obstacles;
  bool HasWalls = false;
  double Walls[6] = { 0, 0, 0, 0, 0, 0 };
  std::vector<vtkChainMailLattice*> Colliders; // not owned: the scene keeps them
  // World bounds of the object (xmin, xmax, ...), kept conservative across moves so that a
  // move whose reach cannot meet any obstacle skips the moved list and the checks.
  double ObjectBounds[6] = { 0, -1, 0, -1, 0, -1 };
  double ReachBounds[6] = { 0, -1, 0, -1, 0, -1 }; // of the last MayCollide query
  bool ObjectBoundsValid = false;
  bool ObjectBoundsInflated = false; // grown by reach bounds rather than exact moved bounds
  bool Any() const
  {
    return !this->Obstacles.empty() || this->HasWalls || !this->Colliders.empty();
  }
};

// The moved list of one propagation attempt: ids and old positions, for undo.
// Allocated once for every element and left uninitialised, so that pages a move never
// reaches cost no memory; Size entries are in use.
struct MoveLog
{
  std::unique_ptr<vtkIdType[]> Ids;
  std::unique_ptr<float[]> OldF; // old positions in the points' precision
  std::unique_ptr<double[]> OldD;
  size_t Size = 0;
  // Whether the exact search must log what it moves: only a pin or a collision check can
  // undo it (the octant sweep always logs, since a conflict undoes it).
  bool ExactSearch = true;
  float* Old(float*) { return this->OldF.get(); }
  double* Old(double*) { return this->OldD.get(); }
  // Once, when something can first block a move.
  void Reserve(vtkIdType n, bool useFloat)
  {
    if (this->Ids)
    {
      return;
    }
    this->Ids.reset(new vtkIdType[n]);
    if (useFloat)
    {
      this->OldF.reset(new float[3 * n]);
    }
    else
    {
      this->OldD.reset(new double[3 * n]);
    }
  }
};

// What changed: by the current attempt, and since the displacement update and relaxation
// last looked.
struct ChangeTracking
{
  vtkIdType AttemptMoved = 0; // elements the current attempt moved (not MoveLog::Size)
  bool HitPin = false;        // the fast sweep met a pinned element
  Box3 AttemptBox;
  Box3 DirtyBox; // changed since the last displacement update
  // The rows (j, k) the fast path changed since the last displacement update, each with the
  // span of i that changed, so that the displacement costs what moved rather than its box.
  // Valid while nothing else changed the state (DirtyRowsOnly); sized once, at Initialize.
  std::vector<int> RowLo, RowHi;    // per row j + k * dims[1]; RowHi < RowLo when clean
  std::vector<vtkIdType> DirtyRows; // the rows marked, each once
  bool DirtyRowsOnly = true;
  int RowsPerPlane = 0; // dims[1]
  Box3 RelaxBox;        // may be out of equilibrium
  // Everything moved since the rest shape (Reset empties it): outside it every element is at
  // its rest position, which lets a cut find its links from the rest grid.
  Box3 EverMoved;

  void Allocate(const int dims[3])
  {
    this->AttemptBox.SetEmpty();
    this->DirtyBox.SetEmpty();
    this->RelaxBox.SetEmpty();
    this->EverMoved.SetEmpty();
    this->RowsPerPlane = dims[1];
    const size_t rows = static_cast<size_t>(dims[1]) * dims[2];
    this->RowLo.assign(rows, 0);
    this->RowHi.assign(rows, -1);
    this->DirtyRows.clear();
    this->DirtyRows.reserve(rows);
    this->DirtyRowsOnly = true;
  }
  void MarkRow(int j, int k, int lo, int hi)
  {
    const vtkIdType r = j + static_cast<vtkIdType>(k) * this->RowsPerPlane;
    if (this->RowHi[r] < this->RowLo[r])
    {
      this->DirtyRows.push_back(r);
      this->RowLo[r] = lo;
      this->RowHi[r] = hi;
    }
    else
    {
      this->RowLo[r] = std::min(this->RowLo[r], lo);
      this->RowHi[r] = std::max(this->RowHi[r], hi);
    }
  }
};

// Per element, the exact search's bound and the stamp of the search that set it, packed
// in 12 bytes (the double kept as bits, so the slot needs only 4-byte alignment): one
// cache line per neighbour looked at, and 4 bytes per element less than 16.
struct SearchSlot
{
  uint32_t BoundBits[2];
  uint32_t Visit;
  double GetBound() const
  {
    double b;
    std::memcpy(&b, this->BoundBits, sizeof(b));
    return b;
  }
  void SetBound(double b) { std::memcpy(this->BoundBits, &b, sizeof(b)); }
};

// The last exact search's distance field, kept in the slots for the next move of the same
// element in the same component and direction (a drag): its bounds depend only on the
// materials and the grabbed element, never on the state. Each search takes two stamps:
// Run (offered a distance, did not move) and Run + 1 (moved: its distance is exact and it
// offered it to every neighbour). Any other search, a dry run short of the full step, a
// stamp wrap or a material change drops it.
struct DistanceField
{
  bool Valid = false;
  vtkIdType Grabbed = -1;
  int Component = -1;
  double Sign = 0.0;
  uint32_t Run = 0;
  double Frame = 0.0; // bounds are kept as Frame + distance (Frame: sign * first target)
  // Rows (j + k * Dims[1]) that hold elements at Run + 1, and per row their i extent
  // (ExpandedLo/Hi), so that the pass of a reused field walks only those extents.
  vtkIdType FirstRow = std::numeric_limits<vtkIdType>::max();
  vtkIdType LastRow = -1;
};

// The general path's scratch (vtkChainMailLatticePropagation.cxx): stamps of the current
// attempt, the exact search's slots, its kept field and its bucket queue. They keep their
// capacity between moves, so a move allocates only while they first grow.
struct SearchScratch
{
  std::vector<uint32_t> Stamp;
  std::vector<SearchSlot> Slots;
  DistanceField Field;
  std::vector<int> ExpandedLo, ExpandedHi; // 8 bytes per row
  std::vector<QueueEntry> Seeds;           // a reused field's frontier, by key
  std::vector<int> RowReachA, RowReachB;   // the octant sweep's row extents, one per row
  uint32_t CurrentStamp = 0;
  // The exact search's bucket queue (Dial's, over reduced keys): circular buckets, the
  // elements found at the current key, and the per-run weights of one component and side.
  std::vector<std::vector<QueueEntry>> Buckets;
  std::vector<QueueEntry> Now;
  std::vector<double> RunWeights;
  std::vector<unsigned char> BucketSorts, RunFloods;
  // Moves left before the octant sweep is tried again after it met a conflict (the exact
  // search gives the same result; the sweep is only the cheaper way when it succeeds).
  int SkipOctantSweep = 0;

  // Sized once, when the lattice first leaves the fast path.
  void Allocate(vtkIdType n, const int dims[3])
  {
    if (this->Stamp.size() == static_cast<size_t>(n))
    {
      return;
    }
    this->Stamp.assign(n, 0);
    this->Slots.assign(n, SearchSlot{ { 0, 0 }, 0 });
    this->RowReachA.assign(dims[1], -1);
    this->RowReachB.assign(dims[1], -1);
    this->ExpandedLo.assign(static_cast<size_t>(dims[1]) * dims[2], INT_MAX);
    this->ExpandedHi.assign(static_cast<size_t>(dims[1]) * dims[2], -1);
    this->Field.FirstRow = std::numeric_limits<vtkIdType>::max();
    this->Field.LastRow = -1;
    this->CurrentStamp = 0;
  }
  // A fresh stamp for "touched in this pass" marks, clearing them when the counter wraps.
  // (It wraps early, so that the seven stamps of one general-path move never straddle it.)
  uint32_t NextStamp()
  {
    if (this->CurrentStamp >= 0xFFFFFFF0u)
    {
      std::fill(this->Stamp.begin(), this->Stamp.end(), 0);
      std::fill(this->Slots.begin(), this->Slots.end(), SearchSlot{ { 0, 0 }, 0 });
      this->CurrentStamp = 0;
      this->Field.Valid = false;
    }
    return ++this->CurrentStamp;
  }
  uint32_t NextSearchRun()
  {
    const uint32_t run = this->NextStamp();
    this->CurrentStamp += 1;
    return run;
  }
};

// Flags of the fast path's plane sweep, one plane each.
struct SweepFlags
{
  std::vector<unsigned char> Base, Ping, Pong;
  int BaseBox[4] = { 0, -1, 0, -1 };
  void Allocate(vtkIdType planeSize)
  {
    this->Base.assign(planeSize, 0);
    this->Ping.assign(planeSize, 0);
    this->Pong.assign(planeSize, 0);
  }
};

// Spatial hash of element positions, for other objects' collision queries
// (vtkChainMailLatticeCollision.cxx).
struct SpatialHash
{
  std::vector<vtkIdType> Start, Ids;
  double Origin[3] = { 0, 0, 0 };
  double Cell = 1.0;
  int Dims[3] = { 0, 0, 0 };
  vtkMTimeType Time = 0;
};
}

//------------------------------------------------------------------------------
class vtkChainMailLattice::vtkInternals
{
public:
  using LinkBox = chainmail::LinkBox;
  using Box3 = chainmail::Box3;

  vtkInternals(const int dims[3], vtkPoints* rest);

  int Dims[3];
  vtkIdType Stride[3];
  vtkIdType N;
  vtkSmartPointer<vtkPoints> Rest;
  vtkSmartPointer<vtkPoints> State;
  bool UseFloat;
  void* X;
  const void* R;

  // Call f(X, R) with the state and rest coordinates in their own precision.
  template <typename F>
  decltype(auto) Dispatch(F&& f)
  {
    if (this->UseFloat)
    {
      return f(static_cast<float*>(this->X), static_cast<const float*>(this->R));
    }
    return f(static_cast<double*>(this->X), static_cast<const double*>(this->R));
  }
  template <typename F>
  decltype(auto) Dispatch(F&& f) const
  {
    if (this->UseFloat)
    {
      return f(static_cast<const float*>(this->X), static_cast<const float*>(this->R));
    }
    return f(static_cast<const double*>(this->X), static_cast<const double*>(this->R));
  }

  double RestLength[3] = { 0, 0, 0 };
  double Eps = 0.0;           // absolute slack for rounding in the general path's violation tests
  bool RestIsRegular = false; // every rest link is exactly (h_a along a)

  chainmail::PairLimits Limits;
  chainmail::PinSet Pins;
  chainmail::Constraints Constraints;
  chainmail::MoveLog Log;
  chainmail::ChangeTracking Changes;
  chainmail::SearchScratch Search;
  chainmail::SweepFlags Sweep;
  chainmail::SpatialHash Hash;

  // Limits.Build(), then what depends on the limits: the kept distance field and, off the
  // fast path, the search's scratch.
  void BuildPairBoxes();

  // The largest t in [0, 1] for which moving element g to start + t (target - start) moves
  // no pinned element, from the closed form: each pin allows a box of targets. Only where
  // the closed form holds (fast path, nothing but pins constraining); 1 otherwise.
  double LargestPinnedStep(int gi, int gj, int gk, const double target[3]) const;
  // The same on the general path, for pins and walls, from a dry run of the exact search;
  // 1 where obstacles or other objects constrain (those bisect).
  double LargestExactStep(int gi, int gj, int gk, const double target[3]);

  void ComputeObjectBounds();
  // Whether a move of the grabbed element to p could bring any element into a constraint.
  bool MayCollide(const double p[3], const int g[3]);
  bool HasConstraints() const { return this->Pins.Count > 0 || this->Constraints.Any(); }
  void ReserveMoveLog() { this->Log.Reserve(this->N, this->UseFloat); }

  // Forwarded because every translation unit asks them.
  bool Exists(vtkIdType id) const { return this->Limits.Exists(id); }

  void Ijk(vtkIdType id, int ijk[3]) const
  {
    ijk[0] = static_cast<int>(id % this->Dims[0]);
    ijk[1] = static_cast<int>((id / this->Dims[0]) % this->Dims[1]);
    ijk[2] = static_cast<int>(id / this->Stride[2]);
  }
  void GetPosition(vtkIdType id, double x[3]) const;

  // Calls f(e, n, axis) for every surviving link between existing elements e and n = e + axis.
  template <typename F>
  void ForEachLink(F&& f) const
  {
    for (int k = 0; k < this->Dims[2]; ++k)
    {
      for (int j = 0; j < this->Dims[1]; ++j)
      {
        for (int i = 0; i < this->Dims[0]; ++i)
        {
          const vtkIdType e = i + j * this->Stride[1] + k * this->Stride[2];
          if (!this->Exists(e))
          {
            continue;
          }
          const int ijk[3] = { i, j, k };
          for (int a = 0; a < 3; ++a)
          {
            if (ijk[a] + 1 < this->Dims[a] && this->Exists(e + this->Stride[a]) &&
              !this->Limits.IsSevered(e, a))
            {
              f(e, e + this->Stride[a], a);
            }
          }
        }
      }
    }
  }

  // Propagation (vtkChainMailLatticePropagation.cxx).
  // Done: every link and constraint holds. Blocked: a pinned element would move or
  // something would collide.
  enum Outcome
  {
    Done,
    Blocked
  };
  Outcome Propagate(int gi, int gj, int gk, const double target[3]);
  void Restore();
  chainmail::Violation MaxViolation() const;

  // Collisions (vtkChainMailLatticeCollision.cxx). PositionCollides() reads the colliders'
  // spatial hashes and may run in parallel: BuildColliderHashes() first, serially.
  void BuildColliderHashes() const;
  bool PositionCollides(const double x[3]) const;
  bool MovedCollide();
  bool CellContains(vtkIdType minCorner, const double p[3]) const;
  void BuildHash();
  template <typename F>
  void ForElementsNear(const double lo[3], const double hi[3], F&& f) const;
  bool RestCollides(std::string& why) const;

  // Cutting (vtkChainMailLatticeCut.cxx). Sever the link from e along +axis; false when it
  // does not exist or is cut already. AfterSevering() once after a batch: the caches that
  // depend on the links (fast path, kept distance field, collision hash, relaxation region).
  bool Sever(vtkIdType e, int axis);
  void AfterSevering(const Box3& where);
  // Read a SeveredLinks bit mask (N tuples, 0..7) into `next` (empty for no mask), counting
  // the links it cuts; bits of links that do not exist are dropped. False, with `why`, when
  // the array is not such a mask.
  bool ReadSeveredMask(
    vtkDataArray* mask, std::vector<unsigned char>& next, vtkIdType& count, std::string& why) const;
  // Whether every one of the 12 links of the cell with this min corner survives.
  bool CellIntact(vtkIdType minCorner) const;
  // The link to tear after a move (the moved list holds the old positions): false if none.
  bool MostDemandedTear(vtkIdType grabbed, vtkIdType& owner, int& axis) const;
  mutable std::vector<vtkIdType> ComponentParent; // ComputeComponents' scratch
  vtkTimeStamp SeveredTime;                       // when the mask last changed
  Box3 LastSeveredBox = Box3::Empty();            // cut since GetSeveredRegion last cleared it

  // Relaxation (vtkChainMailLatticeRelaxation.cxx).
  double RelaxSweep(vtkIdType held);
  double Energy() const;
};

#endif
