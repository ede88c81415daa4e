/**
 * @class   vtkChainMailImageToGrid
 * @brief   build the ChainMail object of a scan: one element per (kept) voxel
 *
 * Input 0 is the scan (vtkImageData with scalars), input 1 an optional label map. The output
 * vtkStructuredGrid has one point per kept voxel at its world position (the image's origin,
 * spacing and direction matrix), and point data:
 * - "Intensity": the scan's value (its voxel type);
 * - "Label" and "Mask" (Label != 0) when there is a label map: vtkChainMailFilter's
 *   LabelArrayName and MaskArrayName;
 * - "Color": 3 unsigned chars, the element colour: the tissue's colour when a TissueTable
 *   has the label, else the intensity as a grey level over the scan's range.
 *
 * Grid axes follow world +x, +y, +z (see AlignAxes). Voxels are kept with a Stride per axis (voxels
 * 0, s, 2s, ... of the region), or the smallest uniform stride that keeps at most
 * TargetElementCount elements; the region is the VOI (voxel index bounds, inclusive), or the
 * bounding box of the non-zero labels with CropToLabels. The label map must have the scan's
 * geometry (size, spacing, origin, direction, within GeometryTolerance relative to the spacing)
 * unless ResampleLabels is on: then each voxel takes the label nearest to it in world space (0
 * outside the map).
 *
 * Pipeline: RequestInformation announces the output's whole extent from the inputs'
 * pipeline information alone (the scan's whole extent and direction, the VOI, the stride or
 * target count) and updates no producer; the data is requested and read in RequestData.
 * CropToLabels needs the labels' data for its bounding box, so the rule is: information
 * passes announce the box found by the last execution while the label map (same data
 * object, same modification time), the searched region and ResampleLabels are unchanged,
 * and the uncropped region otherwise; an execution that finds another box announces the
 * extent it delivered (whole extent = delivered extent after every execution).
 *
 * A grid of more than MaximumBytes (physical memory when 0) is refused before anything is
 * allocated. At full resolution the arrays share the images' memory. Errors leave an empty
 * output and report with vtkErrorMacro and GetLastError().
 */

#ifndef vtkChainMailImageToGrid_h
#define vtkChainMailImageToGrid_h

#include "ChainMailImageIOModule.h" // For export macro
#include "vtkStructuredGridAlgorithm.h"

#include <string> // For std::string

class vtkChainMailTissueTable;
class vtkImageData;

class CHAINMAILIMAGEIO_EXPORT vtkChainMailImageToGrid : public vtkStructuredGridAlgorithm
{
public:
  static vtkChainMailImageToGrid* New();
  vtkTypeMacro(vtkChainMailImageToGrid, vtkStructuredGridAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /** The label map (optional): input port 1. */
  void SetLabelsConnection(vtkAlgorithmOutput* output) { this->SetInputConnection(1, output); }
  void SetLabelsData(vtkImageData* labels);

  ///@{
  /** Keep every Stride-th voxel per axis (>= 1). */
  vtkSetVector3Macro(Stride, int);
  vtkGetVector3Macro(Stride, int);
  ///@}

  ///@{
  /** When > 0, the smallest uniform stride keeping at most this many elements. */
  vtkSetClampMacro(TargetElementCount, vtkIdType, 0, VTK_ID_MAX);
  vtkGetMacro(TargetElementCount, vtkIdType);
  ///@}

  ///@{
  /** Region of interest, voxel indices i0, i1, j0, j1, k0, k1 inclusive. */
  void SetVOI(int i0, int i1, int j0, int j1, int k0, int k1);
  void SetVOI(const int voi[6]) { this->SetVOI(voi[0], voi[1], voi[2], voi[3], voi[4], voi[5]); }
  void RemoveVOI();
  vtkGetVector6Macro(VOI, int);
  vtkGetMacro(UseVOI, bool);
  ///@}

  ///@{
  /** Crop (inside the VOI) to the bounding box of the non-zero labels. */
  vtkSetMacro(CropToLabels, bool);
  vtkGetMacro(CropToLabels, bool);
  vtkBooleanMacro(CropToLabels, bool);
  ///@}

  ///@{
  /**
   * Order the grid's axes along world +x, +y, +z (default on), which vtkChainMailFilter
   * needs: when the direction matrix is a signed permutation (LPS/RAS flips, axial/coronal
   * storage), grid axis i runs along the image axis nearest to +x, reversed if that axis
   * points along -x, and so on. GetGridAxis() tells how the last output was ordered.
   */
  vtkSetMacro(AlignAxes, bool);
  vtkGetMacro(AlignAxes, bool);
  vtkBooleanMacro(AlignAxes, bool);
  ///@}

  /**
   * For image axis a (0, 1, 2): the grid axis it became in the last output, 1-based
   * (1 = i, 2 = j, 3 = k), negative when reversed.
   */
  vtkGetVector3Macro(GridAxis, int);

  /** The GridAxis that AlignAxes gives an image of this direction matrix (row-major). */
  static void GridAxesOf(const double direction[9], int gridAxis[3]);

  ///@{
  /** Resample a label map of another geometry (nearest neighbour) instead of failing. */
  vtkSetMacro(ResampleLabels, bool);
  vtkGetMacro(ResampleLabels, bool);
  vtkBooleanMacro(ResampleLabels, bool);
  vtkSetClampMacro(GeometryTolerance, double, 0.0, 1.0);
  vtkGetMacro(GeometryTolerance, double);
  ///@}

  ///@{
  /**
   * PassPointData (default off): also carry every point-data array of the scan over to the
   * elements (gathered like "Intensity"; the element arrays keep their names), its field
   * data, and its cell data when the grid is the image as stored (full resolution, image
   * axes). GenerateElementArrays (default on): "Intensity", "Color", "Label" and "Mask";
   * off, the output has the points (and what PassPointData passes) only, the scan needs no
   * scalars and a label map is not read: the plain image-to-grid conversion that the CLI's
   * .vti input uses, with the same axes as the scan path.
   */
  vtkSetMacro(PassPointData, bool);
  vtkGetMacro(PassPointData, bool);
  vtkBooleanMacro(PassPointData, bool);
  vtkSetMacro(GenerateElementArrays, bool);
  vtkGetMacro(GenerateElementArrays, bool);
  vtkBooleanMacro(GenerateElementArrays, bool);
  ///@}

  ///@{
  /** Tissue colours for the "Color" array (optional). */
  void SetTissueTable(vtkChainMailTissueTable* table);
  vtkGetObjectMacro(TissueTable, vtkChainMailTissueTable);
  ///@}

  ///@{
  /** Largest grid accepted, in bytes; 0 means the machine's physical memory. */
  vtkSetClampMacro(MaximumBytes, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(MaximumBytes, double);
  ///@}

  /**
   * Whether two images share size, spacing, origin and direction: spacing and origin within
   * `tolerance` of the smallest spacing (relative), direction within `tolerance`. When not,
   * `why` names the first difference.
   */
  static bool SameGeometry(vtkImageData* a, vtkImageData* b, double tolerance, std::string& why);

  /** Region (voxel bounds) and stride of the last output. */
  vtkGetVector6Macro(Region, int);
  vtkGetVector3Macro(StrideUsed, int);

  /** Why the last update failed; empty when it succeeded. */
  const std::string& GetLastError() const { return this->LastError; }

protected:
  vtkChainMailImageToGrid();
  ~vtkChainMailImageToGrid() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  bool Build(vtkImageData* scan, vtkImageData* labels, vtkStructuredGrid* output);
  bool BuildGeometry(vtkImageData* scan, vtkStructuredGrid* output);
  // Stride, kept voxels per image axis, axis order and grid dimensions of `region`.
  void Layout(const int region[6], const double direction[9], int stride[3], int kept[3],
    int perm[3], bool flip[3], int gdims[3]) const;
  // The region (VOI or whole image) from the scan's pipeline information.
  bool InformationRegion(vtkInformation* scanInfo, int region[6]) const;
  // The output extent from the inputs' pipeline information; false when it has none.
  bool AnnouncedExtent(vtkInformation* scanInfo, vtkDataObject* labels, int extent[6]) const;

  int Stride[3] = { 1, 1, 1 };
  vtkIdType TargetElementCount = 0;
  int VOI[6] = { 0, -1, 0, -1, 0, -1 };
  bool UseVOI = false;
  bool CropToLabels = false;
  bool AlignAxes = true;
  bool PassPointData = false;
  bool GenerateElementArrays = true;
  int GridAxis[3] = { 1, 2, 3 };
  bool ResampleLabels = false;
  double GeometryTolerance = 1e-3;
  vtkChainMailTissueTable* TissueTable = nullptr;
  double MaximumBytes = 0.0;
  // The labels' bounding box of the last execution, and what it was found from.
  int CropBox[6] = { 0, -1, 0, -1, 0, -1 };
  int CropSearched[6] = { 0, -1, 0, -1, 0, -1 };
  vtkDataObject* CropLabels = nullptr; // compared only, never dereferenced
  vtkMTimeType CropLabelsTime = 0;
  bool CropResampled = false;
  int Region[6] = { 0, -1, 0, -1, 0, -1 };
  int StrideUsed[3] = { 1, 1, 1 };
  std::string LastError;

private:
  vtkChainMailImageToGrid(const vtkChainMailImageToGrid&) = delete;
  void operator=(const vtkChainMailImageToGrid&) = delete;
};

#endif
