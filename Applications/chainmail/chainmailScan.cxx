#include "chainmailScan.h"

#include "chainmailFiles.h"
#include "chainmailGrid.h"
#include "chainmailParse.h"

#include "vtkAlgorithmOutput.h"
#include "vtkChainMailDeformedImage.h"
#include "vtkChainMailImageToGrid.h"
#include "vtkChainMailScanReader.h"
#include "vtkChainMailScanSegmentation.h"
#include "vtkChainMailScanWriter.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkMatrix3x3.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkStructuredGrid.h"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdio>
#include <map>
#include <sys/stat.h>
#include <type_traits>

namespace chainmail
{
namespace
{
bool IsFileFormat(const std::string& path)
{
  return !vtkChainMailScanReader::GetFileFormat(path).empty();
}

// A list of `count` integers for `option` ("3" or "3,3,3" style), each >= lo.
std::vector<int> ParseInts(
  const std::string& option, const std::string& text, const std::string& layout, int count, int lo)
{
  std::vector<double> values(count);
  ParseNumbers(option, text, layout, values.data());
  std::vector<int> out(count);
  for (int n = 0; n < count; ++n)
  {
    if (values[n] != std::floor(values[n]) || values[n] < lo || values[n] > 1e9)
    {
      throw Failure(option + " " + Quote(text) + ": " +
        (values[n] < lo ? "values must be >= " + std::to_string(lo)
                        : std::string("values must be integers")));
    }
    out[n] = static_cast<int>(values[n]);
  }
  return out;
}

// The leading "i,j,k" of an already parsed list: non-negative integers.
void SeedIndex(const std::string& option, const std::string& text, const double* v, int ijk[3])
{
  for (int a = 0; a < 3; ++a)
  {
    if (v[a] != std::floor(v[a]) || v[a] < 0 || v[a] > 1e9)
    {
      throw Failure(option + " " + Quote(text) + ": i,j,k must be voxel indices (integers >= 0)");
    }
    ijk[a] = static_cast<int>(v[a]);
  }
}

std::vector<int> ParseStride(const std::string& text)
{
  if (text.find(',') == std::string::npos)
  {
    const int s = ParseInts("--stride", text, "s", 1, 1)[0];
    return { s, s, s };
  }
  return ParseInts("--stride", text, "si,sj,sk", 3, 1);
}

std::string Joined(const double* v, int n)
{
  std::string text;
  char number[64];
  for (int c = 0; c < n; ++c)
  {
    // 7 digits: NIfTI keeps geometry in single precision. No "-0".
    std::snprintf(number, sizeof(number), "%.7g", v[c] == 0 ? 0.0 : v[c]);
    text += (c ? " " : "") + std::string(number);
  }
  return text;
}

// Exact text of a voxel value: chars as numbers, 64-bit integers without a detour via double.
template <typename T>
std::string ValueText(T v)
{
  if (std::is_floating_point<T>::value)
  {
    char text[32];
    std::snprintf(text, sizeof(text), "%.17g", static_cast<double>(v));
    return text;
  }
  return std::is_signed<T>::value ? std::to_string(static_cast<long long>(v))
                                  : std::to_string(static_cast<unsigned long long>(v));
}

// The voxel count of each label value, keyed by its exact text, in numeric order.
template <typename T>
std::vector<std::pair<std::string, long long>> CountValues(const T* v, vtkIdType n)
{
  std::map<T, long long> counts;
  for (vtkIdType p = 0; p < n;)
  {
    vtkIdType q = p + 1;
    while (q < n && v[q] == v[p])
    {
      ++q;
    }
    counts[v[p]] += q - p;
    p = q;
  }
  std::vector<std::pair<std::string, long long>> out;
  for (const auto& c : counts)
  {
    out.emplace_back(ValueText(c.first), c.second);
  }
  return out;
}

std::vector<std::pair<std::string, long long>> CountLabels(vtkDataArray* labels)
{
  std::vector<std::pair<std::string, long long>> counts;
  switch (labels->GetDataType())
  {
    vtkTemplateMacro(counts = CountValues(static_cast<VTK_TT*>(labels->GetVoidPointer(0)),
                       labels->GetNumberOfTuples()));
  }
  return counts;
}

template <typename T>
void LabelExtremes(const T* v, vtkIdType n, std::string& low, std::string& high, bool& fits)
{
  if (n == 0)
  {
    return;
  }
  const auto range = std::minmax_element(v, v + n);
  low = ValueText(*range.first);
  high = ValueText(*range.second);
  fits = static_cast<long double>(*range.first) >= INT_MIN &&
    static_cast<long double>(*range.second) <= INT_MAX;
}

// A filter's sentence as the tail of ours: "Crop 0..30 ... ." -> "crop 0..30 ...".
std::string AsTail(std::string why)
{
  while (!why.empty() && (why.back() == '.' || why.back() == ' '))
  {
    why.pop_back();
  }
  if (!why.empty())
  {
    why[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(why[0])));
  }
  return why;
}

// Update `filter` with VTK's own messages dropped (the filters keep their reason); returns
// the filter's GetLastError(), empty when it succeeded.
template <typename Filter>
std::string UpdateQuietly(Filter* filter)
{
  TakeVTKError();
  filter->Update();
  TakeVTKError();
  return filter->GetLastError();
}

// Write the image of `image` with vtkChainMailScanWriter (format by extension). Throws Failure.
void WriteImage(vtkAlgorithmOutput* image, const std::string& path, const ProtectedPaths& inputs)
{
  vtkNew<vtkChainMailScanWriter> writer;
  for (const auto& p : inputs)
  {
    writer->AddProtectedPath(p.first, p.second);
  }
  writer->SetInputConnection(image);
  writer->SetFileName(path.c_str());
  writer->Write();
  TakeVTKError();
  if (!writer->GetLastError().empty())
  {
    throw Failure(writer->GetLastError());
  }
}

// Warnings go to stderr as "chainmail: warning: ..." lines, once each (a folder listed twice
// warns once).
void PrintWarnings(const std::vector<std::string>& warnings)
{
  static std::vector<std::string> printed;
  for (const std::string& w : warnings)
  {
    if (std::find(printed.begin(), printed.end(), w) == printed.end())
    {
      printed.push_back(w);
      std::string line = "chainmail: warning: " + w;
      for (char& c : line)
      {
        c = (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) ? '?' : c;
      }
      std::fprintf(stderr, "%s\n", line.c_str());
    }
  }
}

void CheckIntegerLabels(
  vtkImageData* labels, const std::string& path, const std::string& role = "label map")
{
  vtkDataArray* scalars = labels->GetPointData()->GetScalars();
  if (scalars->GetDataType() == VTK_FLOAT || scalars->GetDataType() == VTK_DOUBLE)
  {
    throw Failure(role + " " + Quote(path) + " holds " + scalars->GetDataTypeAsString() +
      " voxels; " + (role == "label map" ? "labels" : "its values") + " must be integers");
  }
}

// --pinned IMAGE of a scan input: an integer image on the scan's geometry (the label map's
// check), non-zero = pinned, gathered onto the grid's elements as `build` gathered the scan
// (same region, stride and axis order) into a "Pinned" point-data array.
void AddPinImage(const std::string& path, vtkImageData* scan, vtkChainMailImageToGrid* build,
  vtkStructuredGrid* grid)
{
  const std::string what = "--pinned " + Quote(path);
  vtkSmartPointer<vtkImageData> pins = ReadScan(path, "", "pin image");
  CheckIntegerLabels(pins, path, "pin image");
  std::string why;
  if (!vtkChainMailImageToGrid::SameGeometry(scan, pins, build->GetGeometryTolerance(), why))
  {
    throw Failure(what + ": the pin image does not match the scan: its " + why);
  }
  vtkNew<vtkChainMailImageToGrid> gather;
  gather->SetInputData(pins);
  gather->GenerateElementArraysOff();
  gather->PassPointDataOn();
  gather->SetVOI(build->GetRegion());
  gather->SetStride(build->GetStrideUsed());
  gather->SetAlignAxes(build->GetAlignAxes());
  why = AsTail(UpdateQuietly(gather.Get()));
  vtkPointData* gathered = gather->GetOutput()->GetPointData();
  vtkDataArray* values = gathered->GetNumberOfArrays() == 1 ? gathered->GetArray(0) : nullptr;
  if (!why.empty() || !values)
  {
    throw Failure(what + ": " + (why.empty() ? std::string("the image has no voxel values") : why));
  }
  vtkSmartPointer<vtkDataArray> pinned = values;
  if (values->GetNumberOfTuples() != grid->GetNumberOfPoints())
  {
    throw Failure(what + ": the pin image gives " + std::to_string(values->GetNumberOfTuples()) +
      " elements, the scan " + std::to_string(grid->GetNumberOfPoints()));
  }
  pinned->SetName("Pinned");
  grid->GetPointData()->AddArray(pinned);
}
}

//------------------------------------------------------------------------------
void CheckLabelRange(vtkDataArray* labels, const std::string& what)
{
  if (!labels || labels->GetNumberOfComponents() != 1)
  {
    return;
  }
  std::string low, high;
  bool fits = true;
  switch (labels->GetDataType())
  {
    vtkTemplateMacro(LabelExtremes(static_cast<VTK_TT*>(labels->GetVoidPointer(0)),
      labels->GetNumberOfTuples(), low, high, fits));
  }
  if (!fits)
  {
    throw Failure(what + " holds labels " + low + ".." + high + ", outside the label range " +
      std::to_string(INT_MIN) + ".." + std::to_string(INT_MAX));
  }
}

//------------------------------------------------------------------------------
void ProtectScan(ProtectedPaths& paths, const std::string& path, const std::string& role)
{
  paths.emplace_back(path, role);
  for (const std::string& file : vtkChainMailScanReader::GetDataFiles(path))
  {
    paths.emplace_back(file, "data file of the " + role);
  }
}

bool IsScanPath(const std::string& path)
{
  struct stat info;
  if (::stat(path.c_str(), &info) == 0 && S_ISDIR(info.st_mode))
  {
    return true;
  }
  return IsFileFormat(path);
}

vtkSmartPointer<vtkImageData> ReadScan(
  const std::string& path, const std::string& series, const char* role, std::string* format)
{
  vtkNew<vtkChainMailScanReader> reader;
  reader->SetFileName(path.c_str());
  if (!series.empty())
  {
    if (series.find_first_not_of("0123456789") == std::string::npos && series.size() < 6)
    {
      reader->SetSeriesIndex(std::stoi(series));
    }
    else
    {
      reader->SetSeriesIdentifier(series.c_str());
    }
  }
  // A single-file scan has one series: --series there is a mistake, not a no-op (as on .vts).
  struct stat info;
  if (!series.empty() && (::stat(path.c_str(), &info) != 0 || !S_ISDIR(info.st_mode)))
  {
    throw Failure("--series applies to a DICOM directory, not to " + Quote(path));
  }
  std::string why = UpdateQuietly(reader.Get());
  PrintWarnings(reader->GetWarnings());
  if (!why.empty())
  {
    // The reader names the file first ("x.nrrd: ..."), or not at all ("no file name").
    if (!path.empty() && why.compare(0, path.size(), path) == 0)
    {
      why = why.substr(path.size());
    }
    else
    {
      why = ": " + why;
    }
    throw Failure(std::string(role) + " " + Quote(path) + why);
  }
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->ShallowCopy(reader->GetOutput());
  if (format)
  {
    *format = reader->GetFormat();
    if (!reader->GetSeriesRead().empty())
    {
      *format += " series " + reader->GetSeriesRead();
    }
  }
  return image;
}

//------------------------------------------------------------------------------
int Info(const InfoOptions& opt)
{
  struct stat st;
  std::string listing;
  if (::stat(opt.Scan.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
  {
    vtkNew<vtkChainMailScanReader> reader;
    reader->SetFileName(opt.Scan.c_str());
    std::vector<vtkChainMailScanReader::SeriesInfo> series;
    const bool listed = reader->GetSeries(series);
    PrintWarnings(reader->GetWarnings());
    if (!listed)
    {
      throw Failure("scan " + Quote(opt.Scan) + reader->GetLastError().substr(opt.Scan.size()));
    }
    // Printed once the series reads: a failure leaves stdout empty.
    listing = "series: " + std::to_string(series.size()) + "\n";
    for (std::size_t s = 0; s < series.size(); ++s)
    {
      listing += "series " + std::to_string(s) + ": " + series[s].Identifier + " (" +
        std::to_string(series[s].Files) + " files" +
        (series[s].Modality.empty() ? "" : ", " + series[s].Modality) +
        (series[s].Description.empty() ? "" : ", " + series[s].Description) + ")\n";
    }
    if (series.size() > 1 && opt.Series.empty())
    {
      std::printf("%spick a series with --series INDEX|UID for its details\n", listing.c_str());
      return 0;
    }
  }
  std::string format;
  vtkSmartPointer<vtkImageData> scan = ReadScan(opt.Scan, opt.Series, "scan", &format);
  vtkSmartPointer<vtkImageData> labels;
  if (opt.UseLabels)
  {
    labels = ReadScan(opt.Labels, "", "label map");
    CheckIntegerLabels(labels, opt.Labels);
  }
  std::printf("%s", listing.c_str());
  int dims[3];
  scan->GetDimensions(dims);
  vtkDataArray* scalars = scan->GetPointData()->GetScalars();
  double range[2];
  scalars->GetRange(range, 0);
  std::printf("file: %s\n", opt.Scan.c_str());
  std::printf("format: %s\n", format.c_str());
  std::printf("dimensions: %d %d %d\n", dims[0], dims[1], dims[2]);
  std::printf("spacing: %s\n", Joined(scan->GetSpacing(), 3).c_str());
  std::printf("origin: %s\n", Joined(scan->GetOrigin(), 3).c_str());
  std::printf("direction: %s\n", Joined(scan->GetDirectionMatrix()->GetData(), 9).c_str());
  std::printf("voxel type: %s\n", scalars->GetDataTypeAsString());
  // How deform orders its grid (its axes follow world +x, +y, +z), for writing MOVES.
  int gridAxis[3];
  vtkChainMailImageToGrid::GridAxesOf(scan->GetDirectionMatrix()->GetData(), gridAxis);
  std::string order;
  for (int a = 0; a < 3; ++a)
  {
    order += std::string(a ? ", " : "") + "image axis " + std::to_string(a) + " -> grid " +
      "ijk"[std::abs(gridAxis[a]) - 1] + (gridAxis[a] < 0 ? " (reversed)" : "");
  }
  std::printf("grid axes: %s\n", order.c_str());
  std::printf("value range: %s\n", Joined(range, 2).c_str());
  if (labels)
  {
    std::string why;
    const bool same = vtkChainMailImageToGrid::SameGeometry(scan, labels, 1e-3, why);
    std::printf("labels: %s\n", opt.Labels.c_str());
    std::printf(
      "labels geometry: %s\n", same ? "same as the scan" : ("differs: its " + why).c_str());
    const auto counts = CountLabels(labels->GetPointData()->GetScalars());
    std::printf("label values: %zu\n", counts.size());
    for (const auto& c : counts)
    {
      std::printf("label %s: %lld voxels\n", c.first.c_str(), c.second);
    }
  }
  return 0;
}

//------------------------------------------------------------------------------
SegmentMethod ParseSegmentMethod(const SegmentOptions& opt)
{
  const int methods = (opt.Thresholds.empty() ? 0 : 1) + (opt.CTPreset ? 1 : 0) +
    (opt.Otsu.empty() ? 0 : 1) + (opt.Seed.empty() ? 0 : 1) + (opt.SeedConfidence.empty() ? 0 : 1);
  if (methods != 1)
  {
    throw Failure(std::string(methods ? "choose one" : "choose a") +
      " segmentation method: --threshold lo,hi,label (repeatable), --ct-preset, --otsu N, "
      "--seed i,j,k,lo,hi or --seed-confidence i,j,k,multiplier");
  }
  SegmentMethod m;
  for (const std::string& rule : opt.Thresholds)
  {
    double v[3];
    ParseNumbers("--threshold", rule, "lo,hi,label", v);
    if (!(v[0] < v[1]))
    {
      throw Failure("--threshold " + Quote(rule) + ": lo must be less than hi");
    }
    if (v[2] != std::floor(v[2]) || v[2] < 1 || v[2] > 65535)
    {
      throw Failure("--threshold " + Quote(rule) + ": the label must be an integer in 1..65535");
    }
    m.Thresholds.push_back(SegmentMethod::Rule{ v[0], v[1], static_cast<int>(v[2]) });
  }
  m.CTPreset = opt.CTPreset;
  if (!opt.Otsu.empty())
  {
    m.OtsuThresholds = ParseInts("--otsu", opt.Otsu, "N", 1, 1)[0];
    if (m.OtsuThresholds > 32)
    {
      throw Failure("--otsu " + Quote(opt.Otsu) + ": at most 32 thresholds");
    }
  }
  if (!opt.Seed.empty())
  {
    double v[5];
    ParseNumbers("--seed", opt.Seed, "i,j,k,lo,hi", v);
    SeedIndex("--seed", opt.Seed, v, m.Seed);
    if (!(v[3] <= v[4]))
    {
      throw Failure("--seed " + Quote(opt.Seed) + ": lo must not exceed hi");
    }
    m.Seeded = true;
    m.SeedLower = v[3];
    m.SeedUpper = v[4];
  }
  if (!opt.SeedConfidence.empty())
  {
    double v[4];
    const std::string& s = opt.SeedConfidence;
    ParseNumbers("--seed-confidence", s, "i,j,k,multiplier", v);
    SeedIndex("--seed-confidence", s, v, m.Seed);
    if (!(v[3] > 0))
    {
      throw Failure("--seed-confidence " + Quote(s) + ": the multiplier must be positive");
    }
    m.Seeded = m.Confidence = true;
    m.Multiplier = v[3];
  }
  if (!opt.Smooth.empty())
  {
    ParseNumbers("--smooth", opt.Smooth, "sigma", &m.Sigma);
    if (m.Sigma < 0)
    {
      throw Failure("--smooth " + Quote(opt.Smooth) + ": sigma must be >= 0");
    }
  }
  return m;
}

int Segment(const SegmentOptions& opt)
{
  const SegmentMethod& m = opt.Method;
  CheckScanOutput("output", opt.Output);
  ProtectedPaths inputs;
  ProtectScan(inputs, opt.Scan, "scan");
  CheckOutput("", opt.Output, inputs);
  vtkNew<vtkChainMailScanSegmentation> segmentation;
  for (const SegmentMethod::Rule& rule : m.Thresholds)
  {
    segmentation->AddThreshold(rule.Lower, rule.Upper, rule.Label);
  }
  if (m.CTPreset)
  {
    segmentation->SetMethodToCTPreset();
  }
  if (m.OtsuThresholds > 0)
  {
    segmentation->SetMethodToOtsu();
    segmentation->SetNumberOfOtsuThresholds(m.OtsuThresholds);
  }
  if (m.Seeded)
  {
    segmentation->SetSeed(m.Seed[0], m.Seed[1], m.Seed[2]);
    if (m.Confidence)
    {
      segmentation->SetMethodToConfidenceConnected();
      segmentation->SetConfidenceMultiplier(m.Multiplier);
    }
    else
    {
      segmentation->SetMethodToConnectedThreshold();
      segmentation->SetSeedLower(m.SeedLower);
      segmentation->SetSeedUpper(m.SeedUpper);
    }
  }
  if (m.Sigma > 0)
  {
    segmentation->SetSmoothingSigma(m.Sigma);
  }
  segmentation->SetFillHoles(opt.FillHoles);
  segmentation->SetKeepLargestComponent(opt.Largest);

  vtkSmartPointer<vtkImageData> scan = ReadScan(opt.Scan, opt.Series, "scan");
  segmentation->SetInputData(scan);
  const std::string why = UpdateQuietly(segmentation.Get());
  if (!why.empty())
  {
    throw Failure("segmentation of " + Quote(opt.Scan) + " failed: " + AsTail(why));
  }
  // An all-zero label map is refused rather than written: deform would fail on it anyway.
  vtkDataArray* labels = segmentation->GetOutput()->GetPointData()->GetScalars();
  double range[2] = { 0, 0 };
  if (labels)
  {
    labels->GetRange(range, 0);
  }
  if (range[0] == 0 && range[1] == 0)
  {
    throw Failure("the segmentation labelled no voxel of " + Quote(opt.Scan) +
      " (nothing in the threshold range, or a seed voxel outside it); nothing written");
  }
  WriteImage(segmentation->GetOutputPort(), opt.Output, inputs);
  return 0;
}

//------------------------------------------------------------------------------
void CheckScanOutput(const std::string& option, const std::string& path)
{
  if (!IsFileFormat(path))
  {
    throw Failure(option + " " + Quote(path) +
      " has an unsupported type; expected .nrrd, .nhdr, .mha, .mhd, .nii or .nii.gz");
  }
}

void WriteDeformedImage(
  vtkStructuredGrid* deformed, vtkImageData* scan, const std::string& path, OutputFile& output)
{
  vtkNew<vtkChainMailDeformedImage> image;
  image->SetInputData(deformed);
  image->SetScanData(scan);
  const std::string why = UpdateQuietly(image.Get());
  if (!why.empty())
  {
    throw Failure("--deformed-image " + Quote(path) + ": " + AsTail(why));
  }
  vtkNew<vtkChainMailScanWriter> writer;
  writer->SetStagedOutput(output.Get());
  writer->SetInputConnection(image->GetOutputPort());
  writer->SetFileName(path.c_str());
  writer->Write();
  TakeVTKError();
  if (!writer->GetLastError().empty())
  {
    throw Failure(writer->GetLastError());
  }
}

//------------------------------------------------------------------------------
void CheckStride(const std::string& text)
{
  ParseStride(text);
}

void CheckCrop(const std::string& text)
{
  if (text == "labels")
  {
    return;
  }
  const std::vector<int> c = ParseInts("--crop", text, "i0,i1,j0,j1,k0,k1", 6, 0);
  for (int a = 0; a < 3; ++a)
  {
    if (c[2 * a] > c[2 * a + 1])
    {
      throw Failure("--crop " + Quote(text) + ": the range along axis " + std::to_string(a) +
        " is empty (its first index is past its last)");
    }
  }
}

void CheckScanGridOptions(const ScanGridOptions& opt)
{
  if (!opt.Stride.empty())
  {
    CheckStride(opt.Stride);
  }
  if (opt.Crop == "labels" && opt.Labels.empty())
  {
    throw Failure("--crop labels needs --labels (the label map whose bounding box to crop to)");
  }
  if (!opt.Crop.empty())
  {
    CheckCrop(opt.Crop);
  }
}

vtkSmartPointer<vtkStructuredGrid> BuildScanGrid(
  const ScanGridOptions& opt, double& ms, vtkSmartPointer<vtkImageData>& scan)
{
  CheckScanGridOptions(opt);
  const auto start = std::chrono::steady_clock::now();
  scan = ReadScan(opt.Scan, opt.Series, "scan");
  int dims[3];
  scan->GetDimensions(dims);
  if (dims[2] < 2 || dims[1] < 2 || dims[0] < 2)
  {
    throw Failure("scan " + Quote(opt.Scan) + " is a 2D image (" + std::to_string(dims[0]) + "x" +
      std::to_string(dims[1]) + "x" + std::to_string(dims[2]) + "); deform needs a 3D volume");
  }
  vtkNew<vtkChainMailImageToGrid> build;
  build->SetInputData(scan);
  vtkSmartPointer<vtkImageData> labels;
  if (!opt.Labels.empty())
  {
    labels = ReadScan(opt.Labels, "", "label map");
    CheckIntegerLabels(labels, opt.Labels);
    CheckLabelRange(labels->GetPointData()->GetScalars(), "label map " + Quote(opt.Labels));
    build->SetLabelsData(labels);
  }
  if (!opt.Stride.empty())
  {
    const std::vector<int> s = ParseStride(opt.Stride);
    build->SetStride(s[0], s[1], s[2]);
  }
  if (opt.Crop == "labels")
  {
    build->CropToLabelsOn();
  }
  else if (!opt.Crop.empty())
  {
    const std::vector<int> c = ParseInts("--crop", opt.Crop, "i0,i1,j0,j1,k0,k1", 6, 0);
    build->SetVOI(c.data());
  }
  build->SetResampleLabels(opt.ResampleLabels);
  build->SetTissueTable(opt.Tissues);
  std::string why = AsTail(UpdateQuietly(build.Get()));
  if (!why.empty())
  {
    // The option that caused it, when one did.
    if (why.compare(0, 4, "crop") == 0)
    {
      why = "--crop " + Quote(opt.Crop) + ": " + why;
    }
    else if (why.compare(0, 6, "stride") == 0)
    {
      why = "--stride " + Quote(opt.Stride) + ": " + why;
    }
    throw Failure("scan " + Quote(opt.Scan) + ": " + why);
  }
  auto grid = vtkSmartPointer<vtkStructuredGrid>::New();
  grid->ShallowCopy(build->GetOutput());
  if (!opt.Pinned.empty())
  {
    AddPinImage(opt.Pinned, scan, build, grid);
  }
  ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return grid;
}
}
