// Synthetic CT-like phantoms for the scan tests: Hounsfield units, a body of soft tissue in a
// layer of fat, a bone rod inside, air around. Written by the tests in every format.
#ifndef ChainMailScanPhantom_h
#define ChainMailScanPhantom_h

#include "vtkSmartPointer.h"

#include <string>

class vtkImageData;

namespace chainmail_test
{
// HU values of the phantom's materials.
constexpr short AirHU = -1000;
constexpr short FatHU = -100;
constexpr short SoftHU = 40;
constexpr short BoneHU = 700;

struct PhantomGeometry
{
  int Dims[3] = { 24, 20, 16 };
  double Spacing[3] = { 0.8, 0.9, 1.5 };
  double Origin[3] = { -10, 5, 2 };
  double Direction[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
};

// int16 CT phantom: air outside an ellipsoid body, fat in its outer 15%, soft tissue inside,
// a bone rod along k through the centre.
vtkSmartPointer<vtkImageData> MakeCTPhantom(const PhantomGeometry& g = PhantomGeometry());

// The CT preset's labels for the phantom, computed from its HU values (0 air, 1 fat, 2 soft,
// 3 bone), as unsigned char.
vtkSmartPointer<vtkImageData> PhantomLabels(vtkImageData* ct);

// An image of `type` (VTK_SHORT, VTK_FLOAT, ...) with value i + 2 j + 3 k - 7.
vtkSmartPointer<vtkImageData> MakeRamp(int type, const PhantomGeometry& g = PhantomGeometry());

// Write with vtkChainMailScanWriter (a directory for ".dcm"); the test fails on error.
void WriteScan(vtkImageData* image, const std::string& path, const std::string& prefix = "IM",
  const std::string& description = "phantom");

// Read with vtkChainMailScanReader; nullptr (and `error`) on failure.
vtkSmartPointer<vtkImageData> ReadScan(const std::string& path, std::string* error = nullptr,
  int seriesIndex = -1, const std::string& seriesUID = "");

// A fresh, empty temporary directory for one test.
std::string TempDirectory(const std::string& name);

// Write `bytes` bytes of `text`-then-zeros, or truncate a file to `size` bytes.
void WriteText(const std::string& path, const std::string& text);
void Truncate(const std::string& path, long size);
long FileSize(const std::string& path);
}

#endif
