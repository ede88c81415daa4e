/**
 * @class   vtkChainMailGeometryFilter
 * @brief   renderable geometry of a ChainMail object, updated incrementally after moves
 *
 * Input: a vtkStructuredGrid whose points are elements, normally the output of a
 * vtkChainMailFilter. Output: a vtkPolyData in one of these modes:
 *
 * - Points: every element as a vertex.
 * - SurfacePoints: the elements with a missing face neighbour (outside the grid or not part
 *   of the object), as vertices: the paper's 3D view.
 * - Links: a line per link between existing neighbours (the grid lines).
 * - Surface: the outer boundary as quads, with point normals: every face of a cell whose 8
 *   corners exist and whose neighbour cell across that face does not (or lies outside the
 *   grid). This is the boundary of non-convex objects too, holes included. On a
 *   single-layer grid Surface is the same as Cells2D.
 * - Cells2D: a single-layer object (one dimension of 1) as one quad per cell whose 4 corners
 *   exist, with point normals (the paper's Figure 6).
 *
 * Which elements exist follows vtkChainMailFilter: label != 0 and mask != 0 for the arrays
 * named LabelArrayName and MaskArrayName. When the input comes from a vtkChainMailFilter
 * (directly or through pass-through filters) the names its output's field data carries are
 * used (see vtkChainMailFilter::GetArrayNamesFieldName); otherwise this filter's own.
 *
 * Every output point carries "ElementId" (a vtkIdTypeArray): the point id of its element in
 * the input, so that a pick maps back to (i, j, k). Points and Links share the input's
 * vtkPoints (no copy: a vtkChainMailFilter's output points are its solver state). The other
 * modes hold their own float points (only the elements they show) and gather the input's
 * point arrays; "Displacement" is gathered again wherever a point moved.
 *
 * Incremental updates: the topology (cells, element ids, the point-to-quad links) is built
 * once and reused while the dimensions, the mode and the label and mask arrays stay the
 * same. Later executions only compare the shown elements with their previous positions and
 * update the points that moved, the face normals of the quads around them and the point
 * normals of those quads' corners. The comparison is over the shown elements, not the
 * volume: the lattice's dirty region is consumed by vtkChainMailFilter for its displacement,
 * and the surface is what the mapper uploads anyway. Points and Links have nothing to update.
 */

#ifndef vtkChainMailGeometryFilter_h
#define vtkChainMailGeometryFilter_h

#include "ChainMailInteractionModule.h" // For export macro
#include "vtkPolyDataAlgorithm.h"
#include "vtkSmartPointer.h" // For vtkSmartPointer members

#include <vector> // For std::vector

class vtkCellArray;
class vtkDataArray;
class vtkFloatArray;
class vtkIdTypeArray;
class vtkPoints;
class vtkStructuredGrid;

class CHAINMAILINTERACTION_EXPORT vtkChainMailGeometryFilter : public vtkPolyDataAlgorithm
{
public:
  static vtkChainMailGeometryFilter* New();
  vtkTypeMacro(vtkChainMailGeometryFilter, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum Modes
  {
    Points = 0,
    SurfacePoints,
    Links,
    Surface,
    Cells2D
  };

  ///@{
  /** What to draw (default Surface). */
  vtkSetClampMacro(Mode, int, Points, Cells2D);
  vtkGetMacro(Mode, int);
  void SetModeToPoints() { this->SetMode(Points); }
  void SetModeToSurfacePoints() { this->SetMode(SurfacePoints); }
  void SetModeToLinks() { this->SetMode(Links); }
  void SetModeToSurface() { this->SetMode(Surface); }
  void SetModeToCells2D() { this->SetMode(Cells2D); }
  static const char* GetModeAsString(int mode);
  ///@}

  ///@{
  /** Existence arrays for an input that carries no vtkChainMailFilter array names. */
  vtkSetStringMacro(LabelArrayName);
  vtkGetStringMacro(LabelArrayName);
  vtkSetStringMacro(MaskArrayName);
  vtkGetStringMacro(MaskArrayName);
  ///@}

  ///@{
  /**
   * Whether the compact modes gather the input's "Displacement" (default on). Off, the output
   * has none and a move costs no displacement reads: for views not coloured by it.
   */
  vtkSetMacro(PassDisplacement, bool);
  vtkGetMacro(PassDisplacement, bool);
  vtkBooleanMacro(PassDisplacement, bool);
  ///@}

  /**
   * Shown elements the last execution compared with their previous positions: those in the
   * extent the upstream vtkChainMailFilter logged as moved (vtkChainMailFilter::
   * GetChangedExtent), or every shown element when there is no such filter or it cannot tell.
   */
  vtkGetMacro(LastComparedPointCount, vtkIdType);

  /** How many times the topology was built (for tests and profiling). */
  vtkGetMacro(TopologyBuildCount, int);
  /** How many times a cut was shown by updating only the cells around it. */
  vtkGetMacro(CutUpdateCount, int);

  /** Output points whose position changed in the last execution (all of them after a build). */
  vtkGetMacro(LastUpdatedPointCount, vtkIdType);

protected:
  vtkChainMailGeometryFilter();
  ~vtkChainMailGeometryFilter() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  // Whether the cached topology was built for this input; updates the key otherwise.
  bool TopologyIsCurrent(vtkStructuredGrid* input, vtkDataArray* labels, vtkDataArray* mask);
  bool BuildTopology(vtkStructuredGrid* input, const std::vector<unsigned char>& exists);
  void BuildQuads(const int dims[3], const std::vector<unsigned char>& exists, bool flat,
    vtkPoints* points, std::vector<vtkIdType>& corners);
  // Cell solidity (8 corners, 12 intact links) and the boundary faces in a cell region
  // (imin, imax, ...); FinishQuads builds the output from QuadInput and Elements.
  void UpdateCells(const int region[6]);
  void EmitFaces(const int region[6], std::vector<vtkIdType>& corners);
  void FinishQuads();
  // After the severed links changed in the point region `changed`: only the cells around it
  // are looked at again. False when the mode needs a rebuild instead.
  bool UpdateAfterCut(const int changed[6]);
  void GatherStaticArrays(vtkStructuredGrid* input, bool force);
  void UpdatePoints(vtkStructuredGrid* input, bool all);
  void UpdateNormals(bool all);

  int Mode = Surface;
  char* LabelArrayName = nullptr;
  char* MaskArrayName = nullptr;
  int TopologyBuildCount = 0;
  int CutUpdateCount = 0;
  vtkIdType LastUpdatedPointCount = 0;
  vtkIdType LastComparedPointCount = 0;
  bool PassDisplacement = true;
  vtkMTimeType SourceTime = 0; // the upstream vtkChainMailFilter's change time at the last update

  // The topology key: what the cached cells were built from.
  int BuiltMode = -1;
  int BuiltDims[3] = { 0, 0, 0 };
  vtkDataArray* BuiltLabels = nullptr; // compared by address and time, never dereferenced
  vtkDataArray* BuiltMask = nullptr;
  vtkMTimeType BuiltLabelsTime = 0;
  vtkMTimeType BuiltMaskTime = 0;
  // The input's SeveredLinks when the topology was last made (compared by address and time).
  vtkDataArray* BuiltSevered = nullptr;
  vtkMTimeType BuiltSeveredTime = 0;
  std::vector<unsigned char> SeveredCopy; // its values then (empty: no cut)
  std::vector<unsigned char> ExistsCopy;  // the existence rule's result then
  std::vector<unsigned char> CellSolid;   // per cell (Surface mode on 3D grids)
  bool RightHanded = true;
  std::vector<vtkIdType> QuadInput; // quad corners as input point ids
  std::vector<vtkIdType> QuadOwner; // per quad: the min corner of the cell (or quad) it shows
  std::vector<int> Uses;            // per input point: quads it is a corner of
  std::vector<vtkIdType> Map;       // per input point: its output point, -1 when not shown

  // The cached output.
  bool SharesPoints = false;            // Points and Links show the input's points
  std::vector<vtkIdType> Elements;      // output point -> input point (compact modes)
  std::vector<vtkIdType> RowStart;      // per input row (j, k) + 1: its first output point
  vtkSmartPointer<vtkPoints> OutPoints; // compact modes: float copies of the shown elements
  vtkSmartPointer<vtkCellArray> Verts;
  vtkSmartPointer<vtkCellArray> Lines;
  vtkSmartPointer<vtkCellArray> Polys;
  vtkSmartPointer<vtkIdTypeArray> ElementIds;
  vtkSmartPointer<vtkFloatArray> Normals;
  vtkSmartPointer<vtkDataArray> OutDisplacement;
  struct GatheredArray
  {
    vtkDataArray* Source; // compared by address and time, never dereferenced
    vtkMTimeType SourceTime;
    vtkSmartPointer<vtkDataArray> Output;
  };
  std::vector<GatheredArray> Gathered;

  // Quads (4 output point ids each), their area-weighted normals, and point -> quads.
  std::vector<vtkIdType> QuadCorners;
  std::vector<float> FaceNormals;
  std::vector<vtkIdType> PointQuadStart; // CSR offsets, one per output point + 1
  std::vector<vtkIdType> PointQuads;
  // Scratch of an incremental update: changed points, dirty quads, stamps.
  std::vector<vtkIdType> ChangedPoints;
  std::vector<vtkIdType> Candidates; // the shown elements in the moved extent
  std::vector<vtkIdType> DirtyQuads;
  std::vector<unsigned int> QuadStamp, PointStamp;
  unsigned int Stamp = 0;

private:
  vtkChainMailGeometryFilter(const vtkChainMailGeometryFilter&) = delete;
  void operator=(const vtkChainMailGeometryFilter&) = delete;
};

#endif
