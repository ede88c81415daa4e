/**
 * @class   vtkChainMailDeformedImage
 * @brief   resample a scan through a ChainMail deformation onto its own image grid
 *
 * Input 0 is the deformed grid (vtkChainMailFilter's output: deformed points and the
 * "Displacement" array, so rest = point - displacement); input 1 is the scan the grid was
 * built from. The output has the scan's geometry and voxel type: every voxel covered by a
 * deformed cell takes the scan's value (trilinear) at the rest position the deformation
 * maps it from; voxels the object left and nothing covers take BackgroundValue (the scan's
 * minimum unless set: air in CT); all other voxels keep the scan's value. Slice views and
 * volume rendering of the deformed anatomy read it like any image.
 *
 * Updates are incremental: only the box of voxels around the cells whose points moved since
 * the last update (old and new positions) is recomputed; a new scan or grid structure
 * recomputes everything. The grid must be vtkChainMailFilter's output (its points move only
 * with its Displacement); 3D grids only.
 *
 * Only what is asked for is computed: a request for a sub-extent (VTK streaming, e.g. one
 * slice) recomputes the changed voxels inside it and produces that extent; the changed
 * voxels outside it stay pending until a later request covers them. SetSlices() makes a
 * whole-extent request (a plain Update()) compute only three orthogonal planes, for slice
 * views that read the whole image: then only those planes are up to date (see
 * GetPendingVoxels()); ClearSlices() and Update() complete the volume. Whatever the order of
 * requests, every voxel computed equals the same voxel of a full recompute. The deformed
 * cells are kept with their voxel bounds, updated for the cells whose points moved, so a
 * request costs in proportion to the deformed cells crossing it.
 */

#ifndef vtkChainMailDeformedImage_h
#define vtkChainMailDeformedImage_h

#include "ChainMailImageIOModule.h" // For export macro
#include "vtkImageAlgorithm.h"
#include "vtkNew.h"          // For vtkNew
#include "vtkSmartPointer.h" // For vtkSmartPointer

#include <algorithm> // For std::copy_n
#include <array>     // For std::array
#include <string>    // For std::string
#include <vector>    // For std::vector

class vtkDataArray;
class vtkImageData;
class vtkStructuredGrid;

class CHAINMAILIMAGEIO_EXPORT vtkChainMailDeformedImage : public vtkImageAlgorithm
{
public:
  static vtkChainMailDeformedImage* New();
  vtkTypeMacro(vtkChainMailDeformedImage, vtkImageAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /** The scan (input port 1). */
  void SetScanConnection(vtkAlgorithmOutput* output) { this->SetInputConnection(1, output); }
  void SetScanData(vtkImageData* scan);

  ///@{
  /**
   * An optional label map on the scan's grid (input port 2). Output port 1 is then the label
   * map deformed in the same pass as the scan (each voxel the label nearest to the rest
   * position it shows, 0 where the object left), for an overlay over the deformed anatomy:
   * the bookkeeping and the cell inversions serve both images. Requests, slices and pending
   * voxels apply to both. A label map of other dimensions is ignored with an error.
   */
  void SetLabelsConnection(vtkAlgorithmOutput* output) { this->SetInputConnection(2, output); }
  void SetLabelsData(vtkImageData* labels);
  vtkImageData* GetLabelsOutput();
  ///@}

  ///@{
  /** Value of voxels the object left; the scan's minimum unless set. */
  void SetBackgroundValue(double value);
  double GetBackgroundValue() const { return this->BackgroundValue; }
  void UseScanMinimumAsBackground();
  ///@}

  enum InterpolationModes
  {
    Linear = 0,
    NearestNeighbor
  };

  ///@{
  /**
   * How a deformed voxel samples the scan at its rest position: trilinear (the default), or
   * the nearest voxel, for label images (no label between two labels). A change recomputes
   * the whole image at the next update.
   */
  vtkSetClampMacro(InterpolationMode, int, Linear, NearestNeighbor);
  vtkGetMacro(InterpolationMode, int);
  void SetInterpolationModeToLinear() { this->SetInterpolationMode(Linear); }
  void SetInterpolationModeToNearestNeighbor() { this->SetInterpolationMode(NearestNeighbor); }
  ///@}

  ///@{
  /**
   * The slices the views show (voxel indices i, j, k of the scan, zero-based; a negative or
   * out-of-range index shows no plane along that axis): a whole-extent update computes only
   * these planes. ClearSlices() returns to whole-volume updates (the default).
   */
  void SetSlices(int i, int j, int k);
  void SetSlices(const int ijk[3]) { this->SetSlices(ijk[0], ijk[1], ijk[2]); }
  void ClearSlices();
  bool GetSlicesEnabled() const { return this->SlicesEnabled; }
  void GetSlices(int ijk[3]) const { std::copy_n(this->Slices, 3, ijk); }
  ///@}

  /**
   * Voxels changed by the deformation but not yet recomputed (outside the requested extent or
   * the slices), counted by their bounding boxes (an upper bound); 0 when the whole output is
   * up to date.
   */
  vtkIdType GetPendingVoxels() const;

  ///@{
  /**
   * The most cells whose bound-index entry one update books (0, the default: no limit).
   * After a large move (an undo of a drag that moved millions of elements) the bookkeeping
   * costs about a third of a microsecond per changed cell; with a limit an update books at
   * most this many and, while cells are left (GetQueuedCells() > 0), computes no voxel and
   * leaves the output as it was (the last complete state), so that a GUI thread can spread
   * the work over several turns of its event loop with ContinueUpdate(). Later moves join
   * the queue; once it is empty, an update computes the voxels as without a limit, except
   * after booking more than half the limit: then the voxels wait for the next update
   * (IsUpdatePending()), so that no update does both large parts.
   */
  vtkSetClampMacro(MaximumCellsPerUpdate, vtkIdType, 0, VTK_ID_MAX);
  vtkGetMacro(MaximumCellsPerUpdate, vtkIdType);
  ///@}

  /** Cells whose bookkeeping is still queued. */
  vtkIdType GetQueuedCells() const { return static_cast<vtkIdType>(this->Queue.size()); }

  /** Whether an update left work for ContinueUpdate() (queued cells, or their voxels). */
  bool IsUpdatePending() const { return !this->Queue.empty() || this->ComputePending; }

  /**
   * Book the next MaximumCellsPerUpdate queued cells (and, once none is left, compute the
   * voxels): Modified() and Update(). Returns false, doing nothing, when nothing is pending.
   */
  bool ContinueUpdate();

  /** Cells the last update booked (its share of the queue). */
  vtkIdType GetLastBookedCells() const { return this->LastBookedCells; }

  /** Deformed cells (cells with a displaced corner) in the bound index. */
  vtkIdType GetNumberOfDeformedCells() const { return static_cast<vtkIdType>(this->Cells.size()); }

  /** Voxels recomputed by the last update (for the incremental update's cost). */
  vtkIdType GetLastUpdatedVoxels() const { return this->LastUpdatedVoxels; }

  /**
   * Grid points whose displacement the last update compared with the previous one: the
   * extent the upstream vtkChainMailFilter logged as moved (GetChangedExtent), or every point
   * when there is no such filter or it cannot tell.
   */
  vtkIdType GetLastScannedPoints() const { return this->LastScannedPoints; }

  /** Why the last update failed; empty when it succeeded. */
  const std::string& GetLastError() const { return this->LastError; }

protected:
  vtkChainMailDeformedImage();
  ~vtkChainMailDeformedImage() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  using Box = std::array<int, 6>; // voxel index extent, inclusive

  bool Execute(vtkStructuredGrid* grid, vtkImageData* scan, vtkMTimeType scanTime,
    vtkImageData* labels, vtkMTimeType labelsTime, const int request[6], bool wholeRequest);
  // Recompute the voxels of `region` from the scan and the deformed cells crossing it
  // (`crossing`, any order; sorted here).
  void ComputeRegion(vtkStructuredGrid* grid, vtkImageData* scan, vtkImageData* labels,
    const Box& region, double fill, std::vector<vtkIdType>& crossing);

  double BackgroundValue = 0.0;
  bool BackgroundFromScan = true;
  vtkIdType LastUpdatedVoxels = 0;
  std::string LastError;

  // State of the last update: the image, and the displacement it was computed for (in the
  // displacement's type; nullptr before the first update or without one).
  vtkNew<vtkImageData> Image;
  vtkNew<vtkImageData> Labels; // the deformed label map (empty without one)
  vtkMTimeType LabelsTime = 0;
  vtkSmartPointer<vtkDataArray> Applied;
  vtkMTimeType SourceTime = 0; // the upstream vtkChainMailFilter's change time then
  vtkIdType LastScannedPoints = 0;
  vtkMTimeType ScanTime = 0;
  int GridDims[3] = { 0, 0, 0 };
  std::vector<double> RestSample; // rest positions of every (n / 61)-th point
  double AppliedBackground = 0.0;
  int InterpolationMode = Linear;
  int AppliedInterpolation = Linear;
  vtkMTimeType GridTime = 0; // of the points and displacement the state was computed for

  // The bound index: every deformed cell (by its lowest corner's id) with the voxel boxes
  // of its deformed and rest hexahedra (empty when outside the image); CellSlot maps a
  // cell id to its place in Cells or -1.
  struct DeformedCell
  {
    vtkIdType Id;
    Box Now;
    Box Rest;
  };
  std::vector<DeformedCell> Cells;
  std::vector<int> CellSlot;
  // Cells whose points moved, not yet booked (each once: Queued is 1 for a cell in Queue),
  // and the changed voxels of the cells booked so far.
  std::vector<vtkIdType> Queue;
  std::vector<unsigned char> Queued;
  Box QueuedBox{ { 0, -1, 0, -1, 0, -1 } };
  vtkIdType MaximumCellsPerUpdate = 0;
  vtkIdType LastBookedCells = 0;
  bool ComputePending = false; // the queue is booked, its voxels not yet computed

  std::vector<vtkIdType> Changed;  // scratch of Execute
  std::vector<unsigned char> Mark; // ComputeRegion's per-voxel state (kept: no reallocation)

  // Changed voxels not yet recomputed.
  std::vector<Box> Pending;

  bool SlicesEnabled = false;
  int Slices[3] = { -1, -1, -1 };

private:
  vtkChainMailDeformedImage(const vtkChainMailDeformedImage&) = delete;
  void operator=(const vtkChainMailDeformedImage&) = delete;
};

#endif
