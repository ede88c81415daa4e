// Scan-to-grid speed and memory (issue: read a 256x256x108 CT and build its full-resolution
// grid in <= 3 s, peak memory <= 2 x (scan + grid)).
//
//   chainmail_scan_probe write DIR [NX NY NZ]   write a CT phantom as DIR/ct.nrrd, ct.nii.gz,
//                                               ct.mha and the DICOM series DIR/ct.dcm
//   chainmail_scan_probe build SCAN [LABELS]    read, (segment with the CT preset unless
//                                               LABELS is given,) build; print times and
//                                               the peak memory added over the scan + grid
//
// One measurement per process, so that the peak resident set is this run's.
#include "vtkChainMailImageToGrid.h"
#include "vtkChainMailScanReader.h"
#include "vtkChainMailScanSegmentation.h"
#include "vtkChainMailScanWriter.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkShortArray.h"
#include "vtkStructuredGrid.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <sys/resource.h>

namespace
{
double PeakMiB()
{
  rusage usage;
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0; // KiB on Linux
}

double Seconds(std::chrono::steady_clock::time_point start)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

double ArraysMiB(vtkDataSet* data)
{
  double bytes = 0;
  vtkPointData* pd = data->GetPointData();
  for (int a = 0; a < pd->GetNumberOfArrays(); ++a)
  {
    bytes += pd->GetArray(a)->GetDataSize() * pd->GetArray(a)->GetDataTypeSize();
  }
  return bytes / (1024.0 * 1024.0);
}

int Write(const std::string& dir, int nx, int ny, int nz)
{
  vtkNew<vtkImageData> ct;
  ct->SetDimensions(nx, ny, nz);
  ct->SetSpacing(0.7, 0.7, 1.25);
  vtkNew<vtkShortArray> hu;
  hu->SetNumberOfTuples(static_cast<vtkIdType>(nx) * ny * nz);
  vtkIdType id = 0;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
      {
        const double x = (i - nx / 2.0) / (0.45 * nx), y = (j - ny / 2.0) / (0.35 * ny);
        const double r = std::sqrt(x * x + y * y);
        short v = -1000;
        if (r < 1)
        {
          v = r > 0.9 ? -100 : static_cast<short>(40 + (i * 7 + j * 3 + k) % 20);
          if ((x - 0.3) * (x - 0.3) + y * y < 0.02 || (x + 0.3) * (x + 0.3) + y * y < 0.02)
          {
            v = 900;
          }
        }
        hu->SetValue(id++, v);
      }
  ct->GetPointData()->SetScalars(hu);
  for (const char* name : { "ct.nrrd", "ct.nii.gz", "ct.mha", "ct.dcm" })
  {
    vtkNew<vtkChainMailScanWriter> writer;
    writer->SetInputData(ct);
    writer->SetFileName((dir + "/" + name).c_str());
    writer->SetDICOMSeries(std::string(name) == "ct.dcm");
    writer->Write();
    if (!writer->GetLastError().empty())
    {
      std::fprintf(stderr, "%s\n", writer->GetLastError().c_str());
      return 1;
    }
  }
  return 0;
}

int Build(const std::string& scanPath, const char* labelsPath)
{
  const double baseline = PeakMiB();
  const auto start = std::chrono::steady_clock::now();
  vtkNew<vtkChainMailScanReader> reader;
  reader->SetFileName(scanPath.c_str());
  reader->Update();
  const double readSeconds = Seconds(start);
  if (!reader->GetLastError().empty())
  {
    std::fprintf(stderr, "%s\n", reader->GetLastError().c_str());
    return 1;
  }
  vtkNew<vtkChainMailImageToGrid> build;
  build->SetInputConnection(reader->GetOutputPort());
  vtkNew<vtkChainMailScanReader> labelReader;
  vtkNew<vtkChainMailScanSegmentation> segment;
  if (labelsPath)
  {
    labelReader->SetFileName(labelsPath);
    build->SetLabelsConnection(labelReader->GetOutputPort());
  }
  else
  {
    segment->SetInputConnection(reader->GetOutputPort());
    segment->SetMethodToCTPreset();
    build->SetLabelsConnection(segment->GetOutputPort());
  }
  const auto buildStart = std::chrono::steady_clock::now();
  build->Update();
  const double buildSeconds = Seconds(buildStart);
  const double total = Seconds(start);
  if (!build->GetLastError().empty())
  {
    std::fprintf(stderr, "%s\n", build->GetLastError().c_str());
    return 1;
  }
  vtkStructuredGrid* grid = build->GetOutput();
  const double scanMiB = ArraysMiB(reader->GetOutput());
  const double gridMiB = ArraysMiB(grid) +
    grid->GetPoints()->GetData()->GetDataSize() * 4 / (1024.0 * 1024.0) -
    (grid->GetPointData()->GetArray("Intensity")->GetVoidPointer(0) ==
          reader->GetOutput()->GetPointData()->GetScalars()->GetVoidPointer(0)
        ? ArraysMiB(reader->GetOutput())
        : 0.0); // shared with the scan
  const double added = PeakMiB() - baseline;
  int dims[3];
  grid->GetDimensions(dims);
  std::printf("scan=%s grid=%dx%dx%d read_s=%.3f segment_build_s=%.3f total_s=%.3f "
              "scan_mib=%.1f grid_mib=%.1f peak_added_mib=%.1f ratio=%.2f\n",
    reader->GetFormat().c_str(), dims[0], dims[1], dims[2], readSeconds, buildSeconds, total,
    scanMiB, gridMiB, added, added / (scanMiB + gridMiB));
  return 0;
}
}

int main(int argc, char** argv)
{
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "write" && argc >= 3)
  {
    return Write(argv[2], argc > 3 ? std::atoi(argv[3]) : 256, argc > 4 ? std::atoi(argv[4]) : 256,
      argc > 5 ? std::atoi(argv[5]) : 108);
  }
  if (mode == "build" && argc >= 3)
  {
    return Build(argv[2], argc > 3 ? argv[3] : nullptr);
  }
  std::fprintf(stderr, "usage: chainmail_scan_probe write DIR [NX NY NZ] | build SCAN [LABELS]\n");
  return 2;
}
