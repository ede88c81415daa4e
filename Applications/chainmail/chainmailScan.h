// Scans for the chainmail tool: read them (ChainMail::ImageIO), describe them (info), segment
// them (segment), and build the grid that deform moves.

#ifndef chainmailScan_h
#define chainmailScan_h

#include "chainmailFiles.h"
#include "vtkSmartPointer.h"

#include <string>
#include <vector>

class vtkChainMailTissueTable;
class vtkDataArray;
class vtkImageData;
class vtkStructuredGrid;

namespace chainmail
{
class OutputFile;
// A directory (DICOM series) or a file with a scan extension (.nrrd, .nhdr, .mha, .mhd, .nii,
// .nii.gz).
bool IsScanPath(const std::string& path);

// Protect a scan input and the files it is read from (a header's data files, a DICOM
// folder's slices): no output may replace them, also through links.
void ProtectScan(ProtectedPaths& paths, const std::string& path, const std::string& role);

// Read a scan; `series` picks a DICOM series (an index, or a UID or its prefix; empty: the
// only one). `role` names it in messages ("scan", "label map"); `format` receives the format
// read. Throws Failure.
vtkSmartPointer<vtkImageData> ReadScan(const std::string& path, const std::string& series,
  const char* role, std::string* format = nullptr);

struct InfoOptions
{
  std::string Scan;
  std::string Series;
  std::string Labels;
  bool UseLabels = false;
};
// chainmail info: print the scan's geometry, voxel type, value range (and label counts).
int Info(const InfoOptions& opt);

// The segmentation a `segment` command line asks for, parsed and checked.
struct SegmentMethod
{
  struct Rule
  {
    double Lower, Upper; // Lower <= value < Upper
    int Label;           // 1..65535
  };
  std::vector<Rule> Thresholds;
  bool CTPreset = false;
  int OtsuThresholds = 0; // 0: not Otsu
  bool Seeded = false;    // --seed or --seed-confidence
  bool Confidence = false;
  int Seed[3] = { 0, 0, 0 };
  double SeedLower = 0.0, SeedUpper = 0.0; // --seed
  double Multiplier = 0.0;                 // --seed-confidence
  double Sigma = 0.0;                      // --smooth; 0: none
};

struct SegmentOptions
{
  std::string Scan;
  std::string Series;
  std::string Output;
  std::vector<std::string> Thresholds;
  bool CTPreset = false;
  std::string Otsu;
  std::string Seed;
  std::string SeedConfidence;
  std::string Smooth;
  bool FillHoles = false;
  bool Largest = false;
  SegmentMethod Method; // ParseSegmentMethod of the above, filled while the command line parses
};
// The method and its values from the options' text: exactly one method, every value in range
// (throws Failure naming the option and the value). Needs no file: a usage error.
SegmentMethod ParseSegmentMethod(const SegmentOptions& opt);
// chainmail segment: write a label map.
int Segment(const SegmentOptions& opt);

struct ScanGridOptions
{
  std::string Scan;
  std::string Series;
  std::string Labels; // a label-map file; empty: none
  std::string Stride; // "s" or "si,sj,sk"; empty: 1
  std::string Crop;   // "i0,i1,j0,j1,k0,k1"; empty: the whole scan
  bool ResampleLabels = false;
  vtkChainMailTissueTable* Tissues = nullptr;
  std::string Pinned; // a pin image on the scan's geometry (--pinned); empty: none
};
// The value of --stride ("s" or "si,sj,sk", integers >= 1) and of --crop ("labels", or
// "i0,i1,j0,j1,k0,k1" with i0 <= i1 ...): throw Failure naming the option and the value.
void CheckStride(const std::string& text);
void CheckCrop(const std::string& text);
// The scan options that the command line alone decides (throws Failure), so that they fail
// before anything is read.
void CheckScanGridOptions(const ScanGridOptions& opt);
// Read the scan (and labels) and build the grid; `ms` receives the time taken, `scan` the scan.
vtkSmartPointer<vtkStructuredGrid> BuildScanGrid(
  const ScanGridOptions& opt, double& ms, vtkSmartPointer<vtkImageData>& scan);

// Throw Failure when the integer labels of `labels` do not fit the deformation's label type
// (int); the message gives the exact extremes. `what` names the array.
void CheckLabelRange(vtkDataArray* labels, const std::string& what);

// Throw Failure unless `path` names a scan file format that can be written.
void CheckScanOutput(const std::string& option, const std::string& path);

// Write the scan resampled through the deformed grid (vtkChainMailDeformedImage) into
// `output`, opened for `path`, without committing it (the caller commits it with the grid).
void WriteDeformedImage(
  vtkStructuredGrid* deformed, vtkImageData* scan, const std::string& path, OutputFile& output);
}

#endif
