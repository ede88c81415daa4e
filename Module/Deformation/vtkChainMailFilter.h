/**
 * @class   vtkChainMailFilter
 * @brief   deform a structured grid by 3D ChainMail
 *
 * The input grid is the rest shape: every point is an element linked to its lattice
 * neighbours (see vtkChainMailLattice for the limits). MoveElement() grabs element
 * (i, j, k) and moves it toward a world position; the object stretches, compresses and
 * shears within the limits, and the filter keeps that state across moves until Reset() or
 * until the input changes. The output has the input's dimensions and point data, the
 * deformed points (sharing memory with the solver state) and a "Displacement" vector array
 * (deformed - rest), updated only where elements moved. Because the points are shared, every
 * call that moves elements (MoveElement, ApplyMoves, Relax, Reset) brings Displacement up to
 * date before it returns: a consumer never sees points and Displacement disagree, with or
 * without an Update() in between.
 *
 * GetMTime() includes the tissue table's, so a table edited in place (ParseJSON on the same
 * object) applies from the next MoveElement() or Update(). Obstacles are evaluated live at
 * every move (an obstacle changed in place stops the next move) and do not modify the output.
 *
 * Pipeline requests: the object is deformed as a whole, so the filter always asks its input
 * for the whole extent (piece 0 of 1, no ghost levels) and keeps its state whatever
 * downstream asks for. Downstream sub-extent requests (vtkExtractGrid) get the deformed
 * state of that extent; the output always holds the whole grid, for every piece and ghost
 * level requested (the filter does not split the object into pieces).
 *
 * Limits are ratios of each axis' rest length, one value or one per lattice axis
 * (anisotropic material): Compression in (0, 1], Stretch >= 1, Shear >= 0. Defaults 0.8,
 * 1.2, 0.1 (soft tissue). Compression = Stretch = 1, Shear = 0 is rigid.
 *
 * PinnedArrayName names an integer point-data array of the input; elements where it is
 * non-zero never move, and a move they block ends at the largest permissible step. The
 * pinned elements are the union of that array, the elements of the tissue table's anchored
 * tissues (vtkChainMailTissueTable::Tissue::Anchored) and the PinnedMask (the viewer's
 * pin tool); an edit of any of them (the array or mask modified in place, the table edited,
 * PinnedArrayName changed) applies from the next move, without resetting the deformation.
 *
 * @sa vtkChainMailLattice
 */

#ifndef vtkChainMailFilter_h
#define vtkChainMailFilter_h

#include "ChainMailDeformationModule.h" // For export macro
#include "vtkChainMailLattice.h"        // For vtkNew member
#include "vtkNew.h"                     // For vtkNew
#include "vtkSmartPointer.h"            // For vtkSmartPointer
#include "vtkStructuredGridAlgorithm.h"
#include "vtkWeakPointer.h" // For vtkWeakPointer

#include <string> // For std::string
#include <vector> // For std::vector

class vtkChainMailTissueTable;
class vtkDataArray;
class vtkDoubleArray;
class vtkImplicitFunction;
class vtkIntArray;
class vtkPointSet;
class vtkUnsignedCharArray;

class CHAINMAILDEFORMATION_EXPORT vtkChainMailFilter : public vtkStructuredGridAlgorithm
{
public:
  static vtkChainMailFilter* New();
  vtkTypeMacro(vtkChainMailFilter, vtkStructuredGridAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * Link limits as ratios of the rest length, per lattice axis i, j, k, or one value for
   * all three. An out-of-range value is reported with vtkErrorMacro and ignored.
   */
  void SetCompression(double i, double j, double k);
  void SetCompression(const double c[3]) { this->SetCompression(c[0], c[1], c[2]); }
  void SetCompression(double c) { this->SetCompression(c, c, c); }
  vtkGetVector3Macro(Compression, double);
  void SetStretch(double i, double j, double k);
  void SetStretch(const double s[3]) { this->SetStretch(s[0], s[1], s[2]); }
  void SetStretch(double s) { this->SetStretch(s, s, s); }
  vtkGetVector3Macro(Stretch, double);
  void SetShear(double i, double j, double k);
  void SetShear(const double s[3]) { this->SetShear(s[0], s[1], s[2]); }
  void SetShear(double s) { this->SetShear(s, s, s); }
  vtkGetVector3Macro(Shear, double);
  ///@}

  ///@{
  /**
   * Whether the output carries the "Displacement" array (default on). It costs about as
   * much as the move itself on large grids (a write per moved element); consumers that need
   * only the points (rendering the surface) can switch it off. vtkChainMailDeformedImage
   * needs it. Switched back on, it is computed in full.
   */
  vtkSetMacro(ComputeDisplacement, bool);
  vtkGetMacro(ComputeDisplacement, bool);
  vtkBooleanMacro(ComputeDisplacement, bool);
  ///@}

  ///@{
  /** Name of the input point-data array that pins elements (non-zero = pinned). */
  vtkSetStringMacro(PinnedArrayName);
  vtkGetStringMacro(PinnedArrayName);
  ///@}

  ///@{
  /**
   * Per-element pins held by the caller, not by the input (an interactive pin tool): a
   * one-component array with one tuple per input point, non-zero = pinned, part of the
   * union above. Referenced, not copied: Modified() on it applies from the next move.
   */
  void SetPinnedMask(vtkDataArray* mask);
  vtkDataArray* GetPinnedMask() const { return this->PinnedMask; }
  ///@}

  /** Elements pinned now (the union of the pinned array, anchored tissues and mask). */
  vtkIdType GetNumberOfPinned() const;

  ///@{
  /**
   * Per-voxel tissue and non-convex objects. LabelArrayName names an integer point-data
   * array; label 0 is not part of the object. With a TissueTable each label takes its
   * tissue's limits, elastic range and relaxation rate (a label missing from the table is
   * an error); without one the labels only say where the object is and the limits above
   * apply. MaskArrayName names a point-data array that also restricts the object to its
   * non-zero entries. Links join existing neighbours only.
   */
  vtkSetStringMacro(LabelArrayName);
  vtkGetStringMacro(LabelArrayName);
  vtkSetStringMacro(MaskArrayName);
  vtkGetStringMacro(MaskArrayName);
  void SetTissueTable(vtkChainMailTissueTable* table);
  vtkGetObjectMacro(TissueTable, vtkChainMailTissueTable);
  ///@}

  ///@{
  /**
   * Elastic range (dead zone of relaxation) and relaxation rate of the uniform material,
   * used without a tissue table. Defaults: 1, 1, 0 (fully elastic) and 0.5.
   */
  void SetElasticLimits(
    const double compression[3], const double stretch[3], const double shear[3]);
  void GetElasticLimits(double compression[3], double stretch[3], double shear[3]) const;
  vtkSetClampMacro(RelaxationRate, double, 0.0, 1.0);
  vtkGetMacro(RelaxationRate, double);
  ///@}

  ///@{
  /**
   * Collisions: the object stays where every obstacle's implicit function is >= 0, and
   * inside the walls (xmin, xmax, ymin, ymax, zmin, zmax) when set. A move that would
   * collide ends at the largest permissible step. An obstacle that already contains part of
   * the object is an error.
   */
  void AddObstacle(vtkImplicitFunction* obstacle);
  void RemoveAllObstacles();
  void SetWalls(const double bounds[6]);
  void RemoveWalls();
  ///@}

  ///@{
  /**
   * Another ChainMail object in the scene (3D grids): this object's elements stay out of its
   * cells and its elements out of this object's cells. Held by a weak pointer: a collider
   * that is deleted is dropped at the next move. Give each filter the other to make the check
   * both ways.
   */
  void AddCollider(vtkChainMailFilter* other);
  void RemoveAllColliders();
  ///@}

  /**
   * Elastic relaxation after moves: at most `maxSweeps` sweeps, stopping once no element
   * moves more than `tolerance` (world units). Element (i, j, k) is held (the grabbed one;
   * -1 for none). Returns the sweeps done, or -1 when the filter has no usable input.
   */
  int Relax(int maxSweeps, double tolerance, int i = -1, int j = -1, int k = -1);

  /** Elastic energy of the current state (see vtkChainMailLattice::GetEnergy). */
  double GetEnergy();

  /** The reason the last update or move failed; empty when it succeeded. */
  const std::string& GetLastError() const { return this->LastError; }

  ///@{
  /**
   * Grab element (i, j, k) and move it toward a world position. Brings the filter up to
   * date with its input first. Returns the fraction of the step reached (1 unless pinned
   * elements block it), or -1 with vtkErrorMacro for a bad index, a non-finite target or
   * an unusable input.
   */
  double MoveElement(int i, int j, int k, const double target[3]);
  double MoveElement(int i, int j, int k, double x, double y, double z);
  ///@}

  /**
   * Apply a scripted drag: move n of `indices` (3 components: i, j, k) toward the same
   * tuple of `targets`, in order, reporting progress and honouring AbortExecute between
   * moves. `fractions` (optional) receives each move's result. Returns the number of moves
   * applied; stops at the first failing move.
   */
  vtkIdType ApplyMoves(vtkIntArray* indices, vtkDataArray* targets, vtkDoubleArray* fractions);

  /**
   * Cut: sweep a blade from segment (bladeStart0, bladeEnd0) to segment (bladeStart1,
   * bladeEnd1) and sever every link whose current segment crosses the swept surface (see
   * vtkChainMailLattice::Cut). Returns the number of links severed: 0 for a sweep outside the
   * object (no error), 0 with vtkErrorMacro for a degenerate or non-finite blade. The output
   * always carries a "SeveredLinks" point-data array (unsigned char, bit a set: the link to
   * the neighbour along +a is cut; all 0 before any cut) and a "ComponentId" array (int, the
   * piece of each element over the surviving links, -1 where there is no element): 5 bytes a
   * point, refilled only when the lattice is built or its cuts change. An input grid that
   * carries SeveredLinks (a file this filter wrote) starts with those cuts, and its severed
   * links are left out of the rest-shape check.
   */
  vtkIdType Cut(const double bladeStart0[3], const double bladeEnd0[3], const double bladeStart1[3],
    const double bladeEnd1[3]);
  static const char* GetSeveredLinksArrayName() { return "SeveredLinks"; }
  static const char* GetComponentIdArrayName() { return "ComponentId"; }
  /** Pieces (connected components over the surviving links) after the last Update. */
  int GetNumberOfComponents() const { return this->NumberOfComponents; }

  /** Return the object to its rest shape (the input). */
  void Reset();

  /** Elements moved by the last MoveElement(). */
  vtkIdType GetLastMovedCount() const;

  ///@{
  /**
   * What moved, for consumers that update in proportion to it (vtkChainMailDeformedImage,
   * vtkChainMailGeometryFilter). GetChangeTime() grows with every change of the solver state.
   * GetChangedExtent(since, extent) sets the lattice-index extent (imin, imax, jmin, jmax,
   * kmin, kmax) holding every element that may have moved since GetChangeTime() returned
   * `since` (empty, imin > imax, when none did) and returns true; it returns false when the
   * filter cannot tell (`since` is 0 or older than the lattice's last build): treat every
   * element as moved then.
   */
  vtkMTimeType GetChangeTime() const { return this->ChangeTime.GetMTime(); }
  bool GetChangedExtent(vtkMTimeType since, int extent[6]) const;
  ///@}

  /**
   * The vtkChainMailFilter upstream of `consumer`'s first input (through pass-through filters)
   * whose solver state `grid` shows, its very vtkPoints; nullptr when there is none.
   */
  static vtkChainMailFilter* FindSource(vtkAlgorithm* consumer, vtkPointSet* grid);

  /** The solver, for embedding code that needs more than moves (limit checks, ...). */
  vtkChainMailLattice* GetLattice() { return this->Lattice; }

  /**
   * The output's field data carries a string array of this name with two values: the
   * LabelArrayName and MaskArrayName in effect ("" for none), so that consumers downstream
   * (vtkChainMailGeometryFilter, through any pass-through filters) apply the same existence
   * rule without asking this object.
   */
  static const char* GetArrayNamesFieldName() { return "ChainMailArrayNames"; }

  /** Number of colliders still alive (deleted ones are not counted). */
  int GetNumberOfColliders() const;

  /** Includes the tissue table's, the pins' (array and mask) and the colliders' rebuilds. */
  vtkMTimeType GetMTime() override;

protected:
  vtkChainMailFilter();
  ~vtkChainMailFilter() override;

  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  // Bring the lattice up to date with the input and parameters; false when unusable.
  bool UpdateLattice(vtkStructuredGrid* input);
  bool ApplyLimits();
  bool ApplyMaterials(vtkStructuredGrid* input);
  bool FindMaterialArrays(vtkStructuredGrid* input, vtkDataArray*& labels, vtkDataArray*& mask);
  std::string MaterialsKey() const;
  bool ApplyConstraints();
  // Feed the lattice the union of the pin sources when one of them changed.
  bool ApplyPins(vtkStructuredGrid* input);
  // Drop colliders that were deleted; true when the lattice's constraints are current.
  bool RefreshColliders();
  // Write the displacement of what moved since the last call (all of it when `full`).
  void SyncDisplacement(bool full);
  bool Fail(const std::string& message);
  // Log the lattice's region not yet written to the displacement (before that write).
  void RecordChange();
  void SetLimit(double* member, const char* name, double i, double j, double k);
  // SeveredLinks and ComponentId on the output, rebuilt only when the cuts changed.
  void AddCutArrays(vtkStructuredGrid* output);
  vtkSmartPointer<vtkUnsignedCharArray> SeveredArray;
  vtkSmartPointer<vtkIntArray> ComponentIds;
  vtkMTimeType CutArraysTime = 0;
  int NumberOfComponents = 0;

  double Compression[3] = { 0.8, 0.8, 0.8 };
  double Stretch[3] = { 1.2, 1.2, 1.2 };
  double Shear[3] = { 0.1, 0.1, 0.1 };
  bool ComputeDisplacement = true;
  char* PinnedArrayName = nullptr;
  char* LabelArrayName = nullptr;
  char* MaskArrayName = nullptr;
  vtkChainMailTissueTable* TissueTable = nullptr;
  double ElasticCompression[3] = { 1, 1, 1 };
  double ElasticStretch[3] = { 1, 1, 1 };
  double ElasticShear[3] = { 0, 0, 0 };
  double RelaxationRate = 0.5;
  std::vector<vtkSmartPointer<vtkImplicitFunction>> Obstacles;
  std::vector<vtkWeakPointer<vtkChainMailFilter>> Colliders;
  bool HasWalls = false;
  double Walls[6] = { 0, 0, 0, 0, 0, 0 };

  vtkNew<vtkChainMailLattice> Lattice;
  vtkSmartPointer<vtkDataArray> Displacement;
  vtkTimeStamp BuildTime; // when the lattice was last built from the input
  vtkSmartPointer<vtkDataArray> PinnedMask;
  vtkSmartPointer<vtkUnsignedCharArray> PinUnion; // what the lattice was given
  // What the pins the lattice holds were made of: each source and its modification time.
  struct PinSources
  {
    vtkDataArray* Array = nullptr; // compared only, never dereferenced
    vtkMTimeType ArrayTime = 0;
    vtkDataArray* Labels = nullptr; // compared only
    vtkMTimeType LabelsTime = 0;
    vtkMTimeType TableTime = 0;
    vtkMTimeType MaskTime = 0;
    unsigned long Materials = 0; // which elements exist decides which pins count
    bool Valid = false;
    bool operator==(const PinSources& o) const
    {
      return Valid && o.Valid && Array == o.Array && ArrayTime == o.ArrayTime &&
        Labels == o.Labels && LabelsTime == o.LabelsTime && TableTime == o.TableTime &&
        MaskTime == o.MaskTime && Materials == o.Materials;
    }
  };
  PinSources AppliedPins;
  vtkWeakPointer<vtkDataArray> AppliedPinnedArray; // its in-place edits count in GetMTime
  std::string AppliedMaterials;                    // labels, mask and table the lattice holds
  unsigned long MaterialsApplied = 0;              // counts SetMaterials calls
  vtkTimeStamp ConstraintTime;                     // when obstacles or walls last changed
  vtkTimeStamp AppliedConstraintTime;
  bool CollidersPending = false; // a collider had no lattice yet: add it before moving
  std::string LastError;

  // The log behind GetChangedExtent: changed extents with the time each was recorded.
  struct ChangeRecord
  {
    vtkMTimeType Time;
    int Extent[6];
  };
  std::vector<ChangeRecord> ChangeLog;
  vtkTimeStamp ChangeTime;
  vtkMTimeType ChangeLogStart = 0; // the lattice's build: older queries cannot be answered

private:
  vtkChainMailFilter(const vtkChainMailFilter&) = delete;
  void operator=(const vtkChainMailFilter&) = delete;
};

#endif
