/**
 * @class   vtkChainMailScanSegmentation
 * @brief   turn a CT or MR scan into a label map with ITK
 *
 * The output has the input's geometry and one scalar array "Label" (unsigned char when
 * every label fits, else unsigned short); 0 is "not part of the object". Methods:
 *
 * - Thresholds: rules lo <= value < hi -> label, applied in order (later rules win).
 * - CTPreset: Hounsfield ranges; air (< -400 HU) stays 0, fat [-400, -30) is 1, soft tissue
 *   [-30, 300) is 2, bone (>= 300) is 3: the labels of Data/tissues/ct.json.
 * - Otsu: NumberOfOtsuThresholds thresholds by Otsu's multiple-threshold method (for MR,
 *   whose intensities carry no units); the darkest class is 0, the next ones 1..N.
 * - ConnectedThreshold: region growing from Seed (voxel index) over SeedLower <= value <=
 *   SeedUpper; the region gets SeedLabel.
 * - ConfidenceConnected: region growing from Seed whose range follows the region's mean and
 *   standard deviation (ConfidenceMultiplier, ConfidenceIterations); the region gets SeedLabel.
 *
 * Before: optional Gaussian smoothing of the intensities (SmoothingSigma, in the image's
 * physical units). After: optional hole filling (background voxels enclosed by the object
 * take the label of the nearest labelled voxel) and keeping only the largest connected
 * component of the object (6-connected). Failures leave an empty output and report with
 * vtkErrorMacro and GetLastError().
 */

#ifndef vtkChainMailScanSegmentation_h
#define vtkChainMailScanSegmentation_h

#include "ChainMailImageIOModule.h" // For export macro
#include "vtkImageAlgorithm.h"

#include <string> // For std::string
#include <vector> // For std::vector

class vtkDataArray;
class vtkImageData;

class CHAINMAILIMAGEIO_EXPORT vtkChainMailScanSegmentation : public vtkImageAlgorithm
{
public:
  static vtkChainMailScanSegmentation* New();
  vtkTypeMacro(vtkChainMailScanSegmentation, vtkImageAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum Methods
  {
    THRESHOLDS = 0,
    CT_PRESET,
    OTSU,
    CONNECTED_THRESHOLD,
    CONFIDENCE_CONNECTED
  };

  ///@{
  /** The segmentation method; default THRESHOLDS. */
  vtkSetClampMacro(Method, int, THRESHOLDS, CONFIDENCE_CONNECTED);
  vtkGetMacro(Method, int);
  void SetMethodToThresholds() { this->SetMethod(THRESHOLDS); }
  void SetMethodToCTPreset() { this->SetMethod(CT_PRESET); }
  void SetMethodToOtsu() { this->SetMethod(OTSU); }
  void SetMethodToConnectedThreshold() { this->SetMethod(CONNECTED_THRESHOLD); }
  void SetMethodToConfidenceConnected() { this->SetMethod(CONFIDENCE_CONNECTED); }
  ///@}

  ///@{
  /** Threshold rules: lo <= value < hi gets label (1..65535); later rules win. */
  void AddThreshold(double lo, double hi, int label);
  void RemoveAllThresholds();
  int GetNumberOfThresholds() const { return static_cast<int>(this->Rules.size()); }
  ///@}

  ///@{
  /** Otsu: the number of thresholds (classes - 1), and histogram bins. */
  vtkSetClampMacro(NumberOfOtsuThresholds, int, 1, 32);
  vtkGetMacro(NumberOfOtsuThresholds, int);
  vtkSetClampMacro(NumberOfHistogramBins, int, 2, 4096);
  vtkGetMacro(NumberOfHistogramBins, int);
  ///@}

  ///@{
  /** Region growing: seed voxel, intensity range, label of the region. */
  vtkSetVector3Macro(Seed, int);
  vtkGetVector3Macro(Seed, int);
  vtkSetMacro(SeedLower, double);
  vtkGetMacro(SeedLower, double);
  vtkSetMacro(SeedUpper, double);
  vtkGetMacro(SeedUpper, double);
  vtkSetClampMacro(SeedLabel, int, 1, 65535);
  vtkGetMacro(SeedLabel, int);
  vtkSetClampMacro(ConfidenceMultiplier, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(ConfidenceMultiplier, double);
  vtkSetClampMacro(ConfidenceIterations, int, 0, 100);
  vtkGetMacro(ConfidenceIterations, int);
  ///@}

  ///@{
  /** Gaussian smoothing before segmenting (standard deviation, physical units; 0: none). */
  vtkSetClampMacro(SmoothingSigma, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(SmoothingSigma, double);
  ///@}

  ///@{
  /** Post-processing: fill enclosed holes; keep only the largest connected component. */
  vtkSetMacro(FillHoles, bool);
  vtkGetMacro(FillHoles, bool);
  vtkBooleanMacro(FillHoles, bool);
  vtkSetMacro(KeepLargestComponent, bool);
  vtkGetMacro(KeepLargestComponent, bool);
  vtkBooleanMacro(KeepLargestComponent, bool);
  ///@}

  /** Why the last update failed; empty when it succeeded. */
  const std::string& GetLastError() const { return this->LastError; }

protected:
  vtkChainMailScanSegmentation();
  ~vtkChainMailScanSegmentation() override = default;

  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  // The largest label the method can give: decides the output's type.
  int LargestLabel() const;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  // Why `input` cannot be segmented with the current settings; empty when it can.
  std::string CheckInput(vtkImageData* input) const;
  // Thresholds compare the voxels themselves (no smoothing), not their float copy.
  bool ExactThresholds() const;
  // THRESHOLDS and CT_PRESET: the label of the last rule each voxel (or its float copy `f`)
  // falls in.
  void Threshold(vtkDataArray* scalars, const float* f, unsigned short* labels, vtkIdType n) const;

  struct Rule
  {
    double Lo, Hi;
    int Label;
  };

  int Method = THRESHOLDS;
  std::vector<Rule> Rules;
  int NumberOfOtsuThresholds = 2;
  int NumberOfHistogramBins = 128;
  int Seed[3] = { 0, 0, 0 };
  double SeedLower = 0.0;
  double SeedUpper = 0.0;
  int SeedLabel = 1;
  double ConfidenceMultiplier = 2.5;
  int ConfidenceIterations = 3;
  double SmoothingSigma = 0.0;
  bool FillHoles = false;
  bool KeepLargestComponent = false;
  std::string LastError;

private:
  vtkChainMailScanSegmentation(const vtkChainMailScanSegmentation&) = delete;
  void operator=(const vtkChainMailScanSegmentation&) = delete;
};

#endif
