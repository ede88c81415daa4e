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
 * (deformed - rest), updated only where elements moved.
 *
 * Limits are ratios of each axis' rest length, one value or one per lattice axis
 * (anisotropic material): Compression in (0, 1], Stretch >= 1, Shear >= 0. Defaults 0.8,
 * 1.2, 0.1 (soft tissue). Compression = Stretch = 1, Shear = 0 is rigid.
 *
 * PinnedArrayName names an integer point-data array of the input; elements where it is
 * non-zero never move, and a move they block ends at the largest permissible step.
 *
 * @sa vtkChainMailLattice
 */

#ifndef vtkChainMailFilter_h
#define vtkChainMailFilter_h

#include "ChainMailDeformationModule.h" // For export macro
#include "vtkChainMailLattice.h"         // For vtkNew member
#include "vtkNew.h"                     // For vtkNew
#include "vtkSmartPointer.h"            // For vtkSmartPointer
#include "vtkStructuredGridAlgorithm.h"

#include <string> // For std::string

class vtkDataArray;
class vtkDoubleArray;
class vtkIntArray;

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
  /** Name of the input point-data array that pins elements (non-zero = pinned). */
  vtkSetStringMacro(PinnedArrayName);
  vtkGetStringMacro(PinnedArrayName);
  ///@}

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

  /** Return the object to its rest shape (the input). */
  void Reset();

  /** Elements moved by the last MoveElement(). */
  vtkIdType GetLastMovedCount() const;

  /** The solver, for embedding code that needs more than moves (limit checks, ...). */
  vtkChainMailLattice* GetLattice() { return this->Lattice; }

protected:
  vtkChainMailFilter();
  ~vtkChainMailFilter() override;

  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  // Bring the lattice up to date with the input and parameters; false when unusable.
  bool UpdateLattice(vtkStructuredGrid* input);
  bool ApplyLimits();
  void SetLimit(double* member, const char* name, double i, double j, double k);

  double Compression[3] = { 0.8, 0.8, 0.8 };
  double Stretch[3] = { 1.2, 1.2, 1.2 };
  double Shear[3] = { 0.1, 0.1, 0.1 };
  char* PinnedArrayName = nullptr;

  vtkNew<vtkChainMailLattice> Lattice;
  vtkSmartPointer<vtkDataArray> Displacement;
  vtkTimeStamp BuildTime;        // when the lattice was last built from the input
  std::string AppliedPinnedName; // the pins the lattice holds

private:
  vtkChainMailFilter(const vtkChainMailFilter&) = delete;
  void operator=(const vtkChainMailFilter&) = delete;
};

#endif
