/**
 * @class   vtkChainMailLattice
 * @brief   the numerical core of 3D ChainMail on a structured lattice
 *
 * Every point of a structured grid is an element linked to its lattice neighbours along
 * i, j and k (fewer for 2D and 1D grids). The rest shape gives each lattice axis a its rest
 * length h_a (the mean along-axis extent of its links). A link along a constrains
 * d = neighbour(+a) - element: compression_a*h_a <= d_a <= stretch_a*h_a along a, and
 * |d_c| <= shear_a*h_a for each other component c.
 *
 * Move() grabs one element and sends it to a target; the neighbours that then violate a
 * link are clamped against their sponsor and sponsor their own neighbours (Gibson 1997,
 * section 3.3), in the paper's order: along i first, then j, then k. That order gives each
 * element a unique sponsor, so propagation is a sweep, plane by plane, over flat arrays,
 * with no queue and no allocation. Pinned elements never move: a move that would move one
 * is undone from the moved list and retried with a smaller step (bisection), so the
 * grabbed element ends at the largest permissible step toward its target.
 *
 * The state is stored in the rest points' precision (float or double); GetPoints() shares
 * it, so a pipeline output can show it without a copy. The class keeps no pipeline
 * plumbing: vtkChainMailFilter is its pipeline face.
 *
 * @sa vtkChainMailFilter
 */

#ifndef vtkChainMailLattice_h
#define vtkChainMailLattice_h

#include "ChainMailDeformationModule.h" // For export macro
#include "vtkChainMailTissueTable.h"    // For the uniform material
#include "vtkObject.h"

#include <memory> // For std::unique_ptr
#include <string> // For std::string

namespace chainmail
{
struct Material;
}
class vtkDataArray;
class vtkIdList;
class vtkImplicitFunction;
class vtkIntArray;
class vtkPoints;
class vtkUnsignedCharArray;

class CHAINMAILDEFORMATION_EXPORT vtkChainMailLattice : public vtkObject
{
public:
  static vtkChainMailLattice* New();
  vtkTypeMacro(vtkChainMailLattice, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /**
   * Build the lattice with `rest` (dims[0]*dims[1]*dims[2] points, i fastest) as the rest
   * shape and the current state. The rest points are referenced, not copied; float points
   * stay float. Labels, a tissue table and a mask (optional, see SetMaterials) say which
   * points are elements and of what material; only elements are checked. `severed`
   * (optional, as GetSeveredLinks writes it) starts the object with those links cut: they
   * are left out of the rest-shape check, as a deformed cut object's are off. Returns false,
   * with GetLastError() set, when the grid cannot be a ChainMail object (too few points,
   * non-finite coordinates, an axis whose links do not point along +x, +y or +z, or a rest
   * shape that violates its limits).
   */
  bool Initialize(const int dims[3], vtkPoints* rest, vtkDataArray* labels = nullptr,
    vtkChainMailTissueTable* table = nullptr, vtkDataArray* mask = nullptr,
    vtkDataArray* severed = nullptr);

  /**
   * Set the link limits, per lattice axis, as ratios of the rest length: compression in
   * (0, 1], stretch >= 1, shear >= 0. Returns false, leaving the limits unchanged, when a
   * value is out of range or when the current state would violate them.
   */
  bool SetLimits(const double compression[3], const double stretch[3], const double shear[3]);
  void GetLimits(double compression[3], double stretch[3], double shear[3]) const;

  ///@{
  /**
   * Elastic range of the default material (used when no tissue table is set): the dead
   * zone of relaxation, ratios like the limits and inside them. 1, 1, 0 (the default) is
   * fully elastic; equal to the limits is fully plastic. Relaxation rate in [0, 1].
   */
  bool SetElasticLimits(
    const double compression[3], const double stretch[3], const double shear[3]);
  void GetElasticLimits(double compression[3], double stretch[3], double shear[3]) const;
  void SetRelaxationRate(double rate);
  double GetRelaxationRate() const { return this->DefaultTissue.Relaxation; }
  ///@}

  /**
   * The one check of a set of limits and elastic range without a tissue table (the rule of
   * vtkChainMailTissueTable::Validate, reported without a tissue label): SetLimits,
   * SetElasticLimits and vtkChainMailFilter's setters all go through it.
   */
  static bool ValidateLimits(const vtkChainMailTissueTable::Tissue& limits, std::string& why);

  /**
   * Per-element materials and non-convex objects. An element exists where `labels` (an
   * integer point-data array) is non-zero and `mask` is non-zero (either may be nullptr);
   * links join existing neighbours only. With a tissue table each label takes its tissue's
   * limits, elastic range and relaxation rate; a link between two tissues takes the mean of
   * each ratio. Without a table every element has the default limits. Returns false (and
   * keeps the previous materials) for a label missing from the table, arrays of the wrong
   * size, or a current state that violates the new limits. Rest lengths stay those that
   * Initialize() measured.
   */
  bool SetMaterials(vtkDataArray* labels, vtkChainMailTissueTable* table, vtkDataArray* mask);
  bool IsElement(vtkIdType id) const;
  /** Whether moves take the homogeneous fast path (full lattice, one set of limits). */
  bool IsUniform() const;

  /**
   * Pin elements: non-zero entries of a one-component array with one tuple per element
   * never move. nullptr clears all pins. Returns false for a mask of the wrong size.
   */
  bool SetPinned(vtkDataArray* mask);
  bool IsPinned(vtkIdType id) const;
  vtkIdType GetNumberOfPinned() const;
  /** When the pins last changed (SetPinned, or a new lattice): for displays of them. */
  vtkMTimeType GetPinnedTime() const;

  ///@{
  /**
   * Collisions (Gibson 1997, section 3.5). Obstacles: the object stays where each implicit
   * function is >= 0 (outside a vtkSphere, on the normal's side of a vtkPlane, ...). Walls:
   * an axis-aligned box (xmin, xmax, ymin, ymax, zmin, zmax) the object stays inside.
   * Colliders: other 3D lattices whose cells this object's elements must not enter, nor
   * their elements this object's cells (not owned; remove them before they are deleted).
   * A move that would collide is undone and retried with a smaller step. Adding a
   * constraint that the current state already breaks fails, naming the element.
   */
  bool AddObstacle(vtkImplicitFunction* obstacle);
  bool SetWalls(const double bounds[6]);
  bool AddCollider(vtkChainMailLattice* other);
  void RemoveAllConstraints();
  int GetNumberOfObstacles() const;
  ///@}

  /** Whether world point p lies inside one of this object's cells (3D lattices). */
  bool ContainsPoint(const double p[3]);

  /**
   * Move element (i, j, k) toward `target` (world coordinates). Returns the fraction of the
   * step that was reached: 1 when the target is permissible, less when a pinned element
   * blocked it (the largest permissible step, within 0.1% of the step), or -1 for an index
   * out of range, a non-finite target or one the points' precision cannot resolve
   * (IsResolvable(); nothing moves then, GetLastError says why).
   */
  double Move(int i, int j, int k, const double target[3]);

  /**
   * Whether coordinates up to `reach` from the origin resolve to 1/1000 of `restLength` in
   * float (`floatPoints`) or double. Beyond that rounding alone breaks link limits (or gives
   * inf): Move() refuses such targets, and callers check their input grids with it. On
   * failure `why` says how fine the precision is there.
   */
  static bool IsResolvable(double reach, double restLength, bool floatPoints, std::string& why);
  /** The shortest rest length of the axes with more than one layer. */
  double GetFinestRestLength() const;

  /**
   * Elastic relaxation (Documentation/Algorithm.md, "Elastic relaxation"): red-black sweeps in
   * which every element moves, by its relaxation rate, toward where its links' elastic ranges want
   * it; links inside their elastic range pull with no force. Grabbed (`held`, -1 for none) and
   * pinned elements do not move; every deformation limit and constraint keeps holding. Runs at most
   * `maxSweeps` sweeps, stopping early once the largest element move of a sweep is below
   * `tolerance` (world units); sweeps only the region that is not at rest. Deterministic for any
   * number of threads (vtkSMPTools). Returns the sweeps done.
   */
  int Relax(int maxSweeps, double tolerance, vtkIdType held = -1);

  /**
   * The lattice-index region (imin, imax, jmin, jmax, kmin, kmax) that may be out of
   * equilibrium; the next sweep covers it grown by one layer. Empty (imin > imax) at rest.
   */
  void GetRelaxationRegion(int extent[6]) const;

  /** The largest element move of the last relaxation sweep. */
  double GetLastRelaxationMove() const { return this->LastRelaxationMove; }

  /**
   * Elastic energy: the sum over links of the squared distance (world units) of the link
   * vector from its elastic range. 0 at rest and for any shape of a fully plastic object.
   */
  double GetEnergy() const;

  /** Drop the lattice and its state; IsInitialized() is false until Initialize(). */
  void ReleaseState();

  /** Return every element to its rest position. */
  void Reset();

  /** Elements whose position changed in the last Move() (the grabbed one included). */
  vtkIdType GetLastMovedCount() const { return this->LastMovedCount; }

  /** Number of propagation attempts the last Move() needed (1 unless blocked). */
  int GetLastAttemptCount() const { return this->LastAttemptCount; }

  /** The current element positions; shares memory with the solver state. */
  vtkPoints* GetPoints();
  vtkPoints* GetRestPoints();

  const int* GetDimensions() const { return this->Dimensions; }
  vtkIdType GetNumberOfElements() const;
  vtkIdType ElementId(int i, int j, int k) const;
  bool IsInitialized() const;

  /** Rest length h_a of lattice axis a (0 for an axis with a single layer). */
  double GetRestLength(int axis) const
  {
    return axis >= 0 && axis < 3 ? this->RestLength[axis] : 0.0;
  }

  /**
   * The largest link-limit violation over all links of the current state, relative to the
   * rest length of the link's axis; 0 when every link holds. O(number of elements).
   */
  double GetMaxLimitViolation() const;

  /**
   * Write state - rest into `displacement` (3 components, one tuple per element) over the
   * region that moved since the last call, or everywhere when `full` is set.
   */
  void UpdateDisplacement(vtkDataArray* displacement, bool full);

  /**
   * The lattice-index region (imin, imax, jmin, jmax, kmin, kmax) that changed since the
   * last UpdateDisplacement(): what the next one writes. Empty (imin > imax) when nothing did.
   */
  void GetDisplacementRegion(int extent[6]) const;

  ///@{
  /**
   * Set element positions directly (undo, session files): every element (`positions`: 3
   * components, one tuple per element), or the elements `ids` to the tuples of `positions`
   * in order. Every cache follows (displacement region, relaxation region, object bounds,
   * the collision hash), so later moves and relaxation behave as if the state had been
   * reached by moves. Returns false, with the state unchanged, for arrays of the wrong
   * size, an id out of range, non-finite coordinates, or a state that breaks the limits.
   * Obstacles, walls and colliders are not checked.
   */
  bool SetState(vtkDataArray* positions);
  bool SetState(vtkIdList* ids, vtkDataArray* positions);
  ///@}

  ///@{
  /**
   * Cutting (Documentation/Algorithm.md, "Cutting and tearing"). Cut() sweeps a blade from
   * segment (a0, b0) to segment (a1, b1) and severs every link whose current segment crosses
   * the swept quad (triangles a0 b0 b1 and a0 b1 a1); it returns the number severed: 0 for a
   * sweep that meets no link, and 0 with GetLastError() set for a non-finite or degenerate
   * blade (one that sweeps no area). Its cost follows the links under the sweep and the
   * region moved since the rest shape, not the object's size. No move, relaxation sweep or
   * collision acts across a severed link: each side keeps its own limits and the pieces move
   * apart freely; the result of a move is the per-component shortest-path definition over
   * the surviving links. A cut object takes the general path.
   */
  vtkIdType Cut(const double a0[3], const double b0[3], const double a1[3], const double b1[3]);
  /** Sever the link from element (i, j, k) to its neighbour along +axis; false if none. */
  bool SeverLink(int i, int j, int k, int axis);
  bool IsSevered(vtkIdType id, int axis) const;
  vtkIdType GetNumberOfSeveredLinks() const;
  /** Links the last Move() tore (tissues with tear_stretch). */
  vtkIdType GetLastTornCount() const { return this->LastTornCount; }
  /** Whether some tissue of the object sets tear_stretch (its moves may tear links). */
  bool CanTear() const;
  ///@}

  ///@{
  /**
   * The severed links as one value per point: bit a (1 = +i, 2 = +j, 4 = +k) set when the
   * link to the neighbour along +a is cut. SetSeveredLinks(nullptr) heals every link. It
   * refuses (state unchanged) a mask of the wrong size, values outside 0..7, or one that
   * restores a link the current state breaks: to undo a cut, restore the positions
   * (SetState) first, then the mask; to redo, the mask first.
   */
  void GetSeveredLinks(vtkUnsignedCharArray* mask) const;
  bool SetSeveredLinks(vtkDataArray* mask);
  /** When the severed links last changed (Cut, tearing, SetSeveredLinks, a new lattice). */
  vtkMTimeType GetSeveredTime() const;
  /**
   * The lattice-index region (imin, imax, jmin, jmax, kmin, kmax) whose links were severed
   * since the region was last cleared (`clear`); empty (imin > imax) when none were.
   */
  void GetSeveredRegion(int extent[6], bool clear);
  ///@}

  /**
   * Label the connected components over the surviving links: `ids` (optional) gets one
   * value per point, the component of the element (0, 1, ...) or -1 where there is no
   * element. Returns the number of components. O(number of points).
   */
  int ComputeComponents(vtkIntArray* ids) const;

  /** The message of the last failed call, empty when it succeeded. */
  const std::string& GetLastError() const { return this->LastError; }

  class vtkInternals; // the state in the points' precision (implementation detail)

protected:
  vtkChainMailLattice();
  ~vtkChainMailLattice() override;

  int Dimensions[3] = { 0, 0, 0 };
  // The material of every element when no tissue table is set (the Tissue defaults).
  vtkChainMailTissueTable::Tissue DefaultTissue;
  double RestLength[3] = { 0, 0, 0 };
  double LastRelaxationMove = 0.0;
  vtkIdType LastMovedCount = 0;
  int LastAttemptCount = 0;
  vtkIdType LastCutCount = 0;
  vtkIdType LastTornCount = 0;
  std::string LastError;

private:
  vtkChainMailLattice(const vtkChainMailLattice&) = delete;
  void operator=(const vtkChainMailLattice&) = delete;

  std::unique_ptr<vtkInternals> Internals;
  bool HasTissueTable = false;
  chainmail::Material DefaultMaterial() const;
  // Tear the links a move demands too much of (tear_stretch), redoing the move after each;
  // returns whether the move is still blocked.
  bool Tear(int i, int j, int k, const double step[3], bool blocked);
};

#endif
