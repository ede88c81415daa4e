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
 */

#ifndef vtkChainMailDeformedImage_h
#define vtkChainMailDeformedImage_h

#include "ChainMailImageIOModule.h" // For export macro
#include "vtkImageAlgorithm.h"
#include "vtkNew.h" // For vtkNew

#include <string> // For std::string
#include <vector> // For std::vector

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
  /** Value of voxels the object left; the scan's minimum unless set. */
  void SetBackgroundValue(double value);
  double GetBackgroundValue() const { return this->BackgroundValue; }
  void UseScanMinimumAsBackground();
  ///@}

  /** Voxels recomputed by the last update (for the incremental update's cost). */
  vtkIdType GetLastUpdatedVoxels() const { return this->LastUpdatedVoxels; }

  /** Why the last update failed; empty when it succeeded. */
  const std::string& GetLastError() const { return this->LastError; }

protected:
  vtkChainMailDeformedImage();
  ~vtkChainMailDeformedImage() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  bool Execute(vtkStructuredGrid* grid, vtkImageData* scan, vtkMTimeType scanTime);

  double BackgroundValue = 0.0;
  bool BackgroundFromScan = true;
  vtkIdType LastUpdatedVoxels = 0;
  std::string LastError;

  // State of the last update: the image, and the displaced points (sorted ids, with their
  // displacement) it was computed for.
  vtkNew<vtkImageData> Image;
  std::vector<vtkIdType> DisplacedIds;
  std::vector<double> DisplacedBy;
  vtkMTimeType ScanTime = 0;
  int GridDims[3] = { 0, 0, 0 };
  std::vector<double> RestSample; // rest positions of every (n / 61)-th point
  double AppliedBackground = 0.0;

private:
  vtkChainMailDeformedImage(const vtkChainMailDeformedImage&) = delete;
  void operator=(const vtkChainMailDeformedImage&) = delete;
};

#endif
