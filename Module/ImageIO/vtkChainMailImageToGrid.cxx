#include "vtkChainMailImageToGrid.h"

#include "vtkAlgorithmOutput.h"
#include "vtkCellData.h"
#include "vtkChainMailImageIOPipeline.h"
#include "vtkChainMailScanITK.h"
#include "vtkChainMailTissueTable.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMatrix3x3.h"
#include "vtkMatrix4x4.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkSMPTools.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkStructuredGrid.h"
#include "vtkUnsignedCharArray.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <unordered_map>

vtkStandardNewMacro(vtkChainMailImageToGrid);
vtkCxxSetObjectMacro(vtkChainMailImageToGrid, TissueTable, vtkChainMailTissueTable);

namespace
{
std::string Triple(const double v[3])
{
  std::ostringstream text;
  text << v[0] << "," << v[1] << "," << v[2];
  return text.str();
}

// Elements kept along an axis of `n` voxels with stride `s`: voxels 0, s, 2s, ...
vtkIdType Kept(int n, int s)
{
  return n <= 0 ? 0 : (n - 1) / s + 1;
}

// Where the grid lies in the scan: the voxel region, the stride and the axis order, and the
// voxel of each grid point.
struct GridLayout
{
  int Region[6];
  int Stride[3];
  int Kept[3];
  int Perm[3];  // grid axis Perm[a] (world x, y or z) runs along image axis a...
  bool Flip[3]; // ...reversed when Flip[a]
  int Dims[3];

  vtkIdType Count() const
  {
    return static_cast<vtkIdType>(this->Dims[0]) * this->Dims[1] * this->Dims[2];
  }
  bool ImageOrder() const
  {
    return this->Perm[0] == 0 && this->Perm[1] == 1 && this->Perm[2] == 2 && !this->Flip[0] &&
      !this->Flip[1] && !this->Flip[2];
  }
  // The voxel of grid point p.
  void Voxel(vtkIdType p, int ijk[3]) const
  {
    const vtkIdType gx = this->Dims[0], gxy = static_cast<vtkIdType>(this->Dims[0]) * this->Dims[1];
    const int g[3] = { static_cast<int>(p % gx), static_cast<int>((p / gx) % this->Dims[1]),
      static_cast<int>(p / gxy) };
    for (int a = 0; a < 3; ++a)
    {
      const int t = this->Flip[a] ? this->Kept[a] - 1 - g[this->Perm[a]] : g[this->Perm[a]];
      ijk[a] = this->Region[2 * a] + t * this->Stride[a];
    }
  }
  // What the filter reports of the last build.
  void Report(int region[6], int strideUsed[3], int gridAxis[3]) const
  {
    std::copy(this->Region, this->Region + 6, region);
    std::copy(this->Stride, this->Stride + 3, strideUsed);
    for (int a = 0; a < 3; ++a)
    {
      gridAxis[a] = this->Flip[a] ? -(this->Perm[a] + 1) : this->Perm[a] + 1;
    }
  }
};

// The whole image, or the VOI when `useVOI`; a message for a VOI outside the image.
std::string RegionOf(const int dims[3], bool useVOI, const int voi[6], int region[6])
{
  for (int a = 0; a < 3; ++a)
  {
    region[2 * a] = 0;
    region[2 * a + 1] = dims[a] - 1;
  }
  for (int a = 0; a < 3 && useVOI; ++a)
  {
    const int lo = voi[2 * a], hi = voi[2 * a + 1];
    if (lo < 0 || hi >= dims[a] || lo > hi)
    {
      return "Crop " + std::to_string(lo) + ".." + std::to_string(hi) + " along axis " +
        std::to_string(a) + " is outside the image's 0.." + std::to_string(dims[a] - 1) + ".";
    }
    region[2 * a] = lo;
    region[2 * a + 1] = hi;
  }
  return std::string();
}

// The scan's one-component intensity and the label map's integer labels (nullptr without a
// map); a message for anything else.
std::string CheckScalars(
  vtkImageData* scan, vtkImageData* labelMap, vtkDataArray*& intensity, vtkDataArray*& labels)
{
  intensity = scan->GetPointData()->GetScalars();
  labels = nullptr;
  if (!intensity)
  {
    return "The scan has no scalars.";
  }
  if (intensity->GetNumberOfComponents() != 1)
  {
    return "The scan has " + std::to_string(intensity->GetNumberOfComponents()) +
      " components per voxel; one is needed.";
  }
  if (labelMap)
  {
    labels = labelMap->GetPointData()->GetScalars();
    if (!labels || labels->GetNumberOfComponents() != 1 || labelMap->GetNumberOfPoints() == 0)
    {
      return "The label map has no scalars of one component.";
    }
    if (labels->GetDataType() == VTK_FLOAT || labels->GetDataType() == VTK_DOUBLE)
    {
      return std::string("The label map holds ") + labels->GetDataTypeAsString() +
        " values; labels must be integers.";
    }
  }
  return std::string();
}

// The label-map tuple of each scan voxel: the map's own voxel, or with Resample the one
// nearest in world space (-1 outside the map: label 0).
struct LabelLookup
{
  vtkIdType Sx = 0, Sxy = 0; // the scan's
  bool Resample = false;
  double ToLabel[12] = { 0 }; // scan voxel index -> label continuous index
  int LabelDims[3] = { 0, 0, 0 };

  LabelLookup(vtkImageData* scan)
  {
    int dims[3];
    scan->GetDimensions(dims);
    this->Sx = dims[0];
    this->Sxy = static_cast<vtkIdType>(dims[0]) * dims[1];
  }
  void ResampleFrom(vtkImageData* scan, vtkImageData* labelMap)
  {
    this->Resample = true;
    labelMap->GetDimensions(this->LabelDims);
    vtkNew<vtkMatrix4x4> m;
    vtkMatrix4x4::Multiply4x4(
      labelMap->GetPhysicalToIndexMatrix(), scan->GetIndexToPhysicalMatrix(), m);
    for (int r = 0; r < 3; ++r)
    {
      for (int c = 0; c < 4; ++c)
      {
        this->ToLabel[4 * r + c] = m->GetElement(r, c);
      }
    }
  }
  vtkIdType Tuple(int i, int j, int k) const
  {
    if (!this->Resample)
    {
      return i + j * this->Sx + k * this->Sxy;
    }
    vtkIdType idx[3];
    for (int r = 0; r < 3; ++r)
    {
      const double* t = this->ToLabel + 4 * r;
      const double c = t[0] * i + t[1] * j + t[2] * k + t[3];
      idx[r] = static_cast<vtkIdType>(std::floor(c + 0.5));
      if (idx[r] < 0 || idx[r] >= this->LabelDims[r])
      {
        return -1;
      }
    }
    const vtkIdType lx = this->LabelDims[0];
    const vtkIdType lxy = static_cast<vtkIdType>(this->LabelDims[0]) * this->LabelDims[1];
    return idx[0] + idx[1] * lx + idx[2] * lxy;
  }
};

// Shrink `region` to the box of the non-zero labels in it; false when there are none.
bool CropToNonZeroLabels(vtkDataArray* labels, const LabelLookup& lookup, int region[6])
{
  int box[6] = { VTK_INT_MAX, VTK_INT_MIN, VTK_INT_MAX, VTK_INT_MIN, VTK_INT_MAX, VTK_INT_MIN };
  for (int k = region[4]; k <= region[5]; ++k)
  {
    for (int j = region[2]; j <= region[3]; ++j)
    {
      for (int i = region[0]; i <= region[1]; ++i)
      {
        const vtkIdType t = lookup.Tuple(i, j, k);
        if (t >= 0 && labels->GetComponent(t, 0) != 0)
        {
          const int ijk[3] = { i, j, k };
          for (int a = 0; a < 3; ++a)
          {
            box[2 * a] = std::min(box[2 * a], ijk[a]);
            box[2 * a + 1] = std::max(box[2 * a + 1], ijk[a]);
          }
        }
      }
    }
  }
  if (box[0] > box[1])
  {
    return false;
  }
  std::copy(box, box + 6, region);
  return true;
}

// Float points at the voxels' world positions.
vtkSmartPointer<vtkPoints> VoxelPoints(vtkImageData* scan, const GridLayout& layout)
{
  const vtkIdType n = layout.Count();
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToFloat();
  points->SetNumberOfPoints(n);
  float* x = static_cast<vtkFloatArray*>(points->GetData())->GetPointer(0);
  vtkMatrix4x4* m = scan->GetIndexToPhysicalMatrix();
  double a[12];
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 4; ++c)
    {
      a[4 * r + c] = m->GetElement(r, c);
    }
  }
  vtkSMPTools::For(0, n,
    [&](vtkIdType begin, vtkIdType end)
    {
      for (vtkIdType p = begin; p < end; ++p)
      {
        int ijk[3];
        layout.Voxel(p, ijk);
        for (int r = 0; r < 3; ++r)
        {
          x[3 * p + r] = static_cast<float>(
            a[4 * r] * ijk[0] + a[4 * r + 1] * ijk[1] + a[4 * r + 2] * ijk[2] + a[4 * r + 3]);
        }
      }
    });
  return points;
}

// `from` (one component) at each grid point's voxel: tupleOf(ijk) is its tuple, -1 for 0.
template <typename TupleOf>
vtkSmartPointer<vtkDataArray> Sampled(
  vtkDataArray* from, const GridLayout& layout, const TupleOf& tupleOf)
{
  const vtkIdType n = layout.Count();
  vtkSmartPointer<vtkDataArray> out = vtkSmartPointer<vtkDataArray>::Take(from->NewInstance());
  out->SetNumberOfTuples(n);
  vtkSMPTools::For(0, n,
    [&](vtkIdType begin, vtkIdType end)
    {
      for (vtkIdType p = begin; p < end; ++p)
      {
        int ijk[3];
        layout.Voxel(p, ijk);
        const vtkIdType t = tupleOf(ijk);
        if (t >= 0)
        {
          out->SetTuple(p, t, from);
        }
        else
        {
          out->SetComponent(p, 0, 0.0);
        }
      }
    });
  return out;
}

// "Color" (the tissue's colour, else the intensity as grey over the scan's range) and, with
// labels, "Mask" (label != 0), for n elements.
void AddColourAndMask(vtkDataArray* intensity, vtkDataArray* scanIntensity, vtkDataArray* labels,
  vtkChainMailTissueTable* table, vtkIdType n, vtkPointData* out)
{
  double range[2];
  scanIntensity->GetRange(range, 0);
  const double scale = range[1] > range[0] ? 255.0 / (range[1] - range[0]) : 0.0;
  std::unordered_map<long long, std::array<unsigned char, 3>> palette;
  if (table && labels)
  {
    for (int t = 0; t < table->GetNumberOfTissues(); ++t)
    {
      const vtkChainMailTissueTable::Tissue& tissue = table->GetTissue(t);
      std::array<unsigned char, 3> rgb;
      for (int c = 0; c < 3; ++c)
      {
        rgb[c] = static_cast<unsigned char>(
          std::lround(255.0 * std::min(1.0, std::max(0.0, tissue.Color[c]))));
      }
      palette[tissue.Label] = rgb;
    }
  }
  vtkNew<vtkUnsignedCharArray> color;
  color->SetName("Color");
  color->SetNumberOfComponents(3);
  color->SetNumberOfTuples(n);
  vtkNew<vtkUnsignedCharArray> mask;
  if (labels)
  {
    mask->SetName("Mask");
    mask->SetNumberOfTuples(n);
  }
  unsigned char* rgb = color->GetPointer(0);
  unsigned char* inside = labels ? mask->GetPointer(0) : nullptr;
  vtkSMPTools::For(0, n,
    [&](vtkIdType begin, vtkIdType end)
    {
      for (vtkIdType p = begin; p < end; ++p)
      {
        const long long label = labels ? static_cast<long long>(labels->GetComponent(p, 0)) : 0;
        if (inside)
        {
          inside[p] = label != 0;
        }
        auto found = palette.empty() ? palette.end() : palette.find(label);
        if (found != palette.end())
        {
          std::copy(found->second.begin(), found->second.end(), rgb + 3 * p);
        }
        else
        {
          const double v = (intensity->GetComponent(p, 0) - range[0]) * scale;
          std::fill(rgb + 3 * p, rgb + 3 * p + 3,
            static_cast<unsigned char>(std::min(255.0, std::max(0.0, std::round(v)))));
        }
      }
    });
  out->AddArray(color);
  if (labels)
  {
    out->AddArray(mask);
  }
}

// The scan's own arrays on the elements.
void PassArrays(vtkImageData* scan, vtkStructuredGrid* output, const GridLayout& layout, bool whole)
{
  int dims[3];
  scan->GetDimensions(dims);
  const vtkIdType sx = dims[0], sxy = static_cast<vtkIdType>(dims[0]) * dims[1];
  const vtkIdType n = output->GetNumberOfPoints();
  vtkPointData* in = scan->GetPointData();
  vtkPointData* out = output->GetPointData();
  for (int a = 0; a < in->GetNumberOfArrays(); ++a)
  {
    vtkAbstractArray* array = in->GetAbstractArray(a);
    if (!array->GetName() || out->GetAbstractArray(array->GetName()))
    {
      continue; // the element arrays keep their names
    }
    if (whole)
    {
      out->AddArray(array); // shared, as the image's point data would be
      continue;
    }
    vtkSmartPointer<vtkAbstractArray> copy =
      vtkSmartPointer<vtkAbstractArray>::Take(array->NewInstance());
    copy->SetNumberOfComponents(array->GetNumberOfComponents());
    copy->SetNumberOfTuples(n);
    for (vtkIdType p = 0; p < n; ++p)
    {
      int ijk[3];
      layout.Voxel(p, ijk);
      copy->SetTuple(p, ijk[0] + ijk[1] * sx + ijk[2] * sxy, array);
    }
    copy->SetName(array->GetName());
    out->AddArray(copy);
  }
  // Cells follow the points' order only when the grid is the image as it is stored.
  if (whole)
  {
    output->GetCellData()->ShallowCopy(scan->GetCellData());
  }
  output->GetFieldData()->ShallowCopy(scan->GetFieldData());
}
}

//------------------------------------------------------------------------------
vtkChainMailImageToGrid::vtkChainMailImageToGrid()
{
  this->SetNumberOfInputPorts(2);
}

vtkChainMailImageToGrid::~vtkChainMailImageToGrid()
{
  this->SetTissueTable(nullptr);
}

void vtkChainMailImageToGrid::SetLabelsData(vtkImageData* labels)
{
  this->SetInputData(1, labels);
}

void vtkChainMailImageToGrid::SetVOI(int i0, int i1, int j0, int j1, int k0, int k1)
{
  const int voi[6] = { i0, i1, j0, j1, k0, k1 };
  if (!this->UseVOI || !std::equal(voi, voi + 6, this->VOI))
  {
    std::copy(voi, voi + 6, this->VOI);
    this->UseVOI = true;
    this->Modified();
  }
}

void vtkChainMailImageToGrid::RemoveVOI()
{
  if (this->UseVOI)
  {
    this->UseVOI = false;
    this->Modified();
  }
}

int vtkChainMailImageToGrid::FillInputPortInformation(int port, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
  if (port == 1)
  {
    info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1);
  }
  return 1;
}

//------------------------------------------------------------------------------
void vtkChainMailImageToGrid::GridAxesOf(const double direction[9], int gridAxis[3])
{
  // Each image axis goes to the world axis its direction is nearest to, when that makes a
  // permutation; oblique images at 45 degrees keep the image's order.
  int taken = 0;
  int candidate[3];
  for (int a = 0; a < 3; ++a)
  {
    int best = 0;
    for (int w = 1; w < 3; ++w)
    {
      if (std::abs(direction[3 * w + a]) > std::abs(direction[3 * best + a]))
      {
        best = w;
      }
    }
    candidate[a] = best;
    taken |= 1 << best;
  }
  for (int a = 0; a < 3; ++a)
  {
    const int w = taken == 7 ? candidate[a] : a;
    gridAxis[a] = direction[3 * w + a] < 0 && taken == 7 ? -(w + 1) : w + 1;
  }
}

//------------------------------------------------------------------------------
bool vtkChainMailImageToGrid::SameGeometry(
  vtkImageData* a, vtkImageData* b, double tolerance, std::string& why)
{
  int da[3], db[3];
  a->GetDimensions(da);
  b->GetDimensions(db);
  if (!std::equal(da, da + 3, db))
  {
    why = "size " + std::to_string(db[0]) + "x" + std::to_string(db[1]) + "x" +
      std::to_string(db[2]) + " differs from " + std::to_string(da[0]) + "x" +
      std::to_string(da[1]) + "x" + std::to_string(da[2]);
    return false;
  }
  const double* sa = a->GetSpacing();
  const double* sb = b->GetSpacing();
  const double h = std::min({ std::abs(sa[0]), std::abs(sa[1]), std::abs(sa[2]) });
  for (int c = 0; c < 3; ++c)
  {
    if (std::abs(sa[c] - sb[c]) > tolerance * std::abs(sa[c]))
    {
      why = "spacing " + Triple(sb) + " differs from " + Triple(sa);
      return false;
    }
  }
  const double* oa = a->GetOrigin();
  const double* ob = b->GetOrigin();
  for (int c = 0; c < 3; ++c)
  {
    if (std::abs(oa[c] - ob[c]) > tolerance * h)
    {
      why = "origin " + Triple(ob) + " differs from " + Triple(oa);
      return false;
    }
  }
  const double* ma = a->GetDirectionMatrix()->GetData();
  const double* mb = b->GetDirectionMatrix()->GetData();
  for (int c = 0; c < 9; ++c)
  {
    if (std::abs(ma[c] - mb[c]) > tolerance)
    {
      why = "direction " + Triple(mb) + "," + Triple(mb + 3) + "," + Triple(mb + 6) +
        " differs from " + Triple(ma) + "," + Triple(ma + 3) + "," + Triple(ma + 6);
      return false;
    }
  }
  return true;
}

//------------------------------------------------------------------------------
void vtkChainMailImageToGrid::Layout(const int region[6], const double direction[9], int stride[3],
  int kept[3], int perm[3], bool flip[3], int gdims[3]) const
{
  std::copy(this->Stride, this->Stride + 3, stride);
  auto count = [region](const int s[3])
  {
    double n = 1;
    for (int a = 0; a < 3; ++a)
    {
      n *= static_cast<double>(Kept(region[2 * a + 1] - region[2 * a] + 1, s[a]));
    }
    return n;
  };
  if (this->TargetElementCount > 0)
  {
    int s = 1;
    int uniform[3] = { 1, 1, 1 };
    while (count(uniform) > static_cast<double>(this->TargetElementCount))
    {
      ++s;
      std::fill(uniform, uniform + 3, s);
    }
    std::copy(uniform, uniform + 3, stride);
  }
  for (int a = 0; a < 3; ++a)
  {
    kept[a] = static_cast<int>(Kept(region[2 * a + 1] - region[2 * a] + 1, stride[a]));
    perm[a] = a;
    flip[a] = false;
  }
  // Grid axis perm[a] (world x, y or z) runs along image axis a, reversed when flip[a].
  if (this->AlignAxes)
  {
    int gridAxis[3];
    GridAxesOf(direction, gridAxis);
    for (int a = 0; a < 3; ++a)
    {
      perm[a] = std::abs(gridAxis[a]) - 1;
      flip[a] = gridAxis[a] < 0;
    }
  }
  for (int a = 0; a < 3; ++a)
  {
    gdims[perm[a]] = kept[a];
  }
}

bool vtkChainMailImageToGrid::InformationRegion(vtkInformation* scanInfo, int region[6]) const
{
  int whole[6] = { 0, -1, 0, -1, 0, -1 };
  if (!scanInfo || !scanInfo->Has(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()))
  {
    return false;
  }
  scanInfo->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), whole);
  for (int a = 0; a < 3; ++a)
  {
    const int n = whole[2 * a + 1] - whole[2 * a] + 1;
    if (n <= 0 || this->Stride[a] < 1)
    {
      return false;
    }
    region[2 * a] = 0;
    region[2 * a + 1] = n - 1;
    if (this->UseVOI)
    {
      region[2 * a] = std::max(0, this->VOI[2 * a]);
      region[2 * a + 1] = std::min(n - 1, this->VOI[2 * a + 1]);
      if (region[2 * a] > region[2 * a + 1])
      {
        return false; // Build names the problem
      }
    }
  }
  return true;
}

bool vtkChainMailImageToGrid::AnnouncedExtent(
  vtkInformation* scanInfo, vtkDataObject* labels, int extent[6]) const
{
  int region[6];
  if (!this->InformationRegion(scanInfo, region))
  {
    return false;
  }
  double direction[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
  if (scanInfo->Has(vtkDataObject::DIRECTION()))
  {
    scanInfo->Get(vtkDataObject::DIRECTION(), direction);
  }
  if (this->CropToLabels && labels)
  {
    // The labels' box needs their data: the box the last execution found, while the label
    // map, the region it was searched in and the resampling are unchanged. Otherwise the
    // uncropped region, which the execution then narrows (see the class comment).
    if (labels == this->CropLabels && labels->GetMTime() == this->CropLabelsTime &&
      std::equal(region, region + 6, this->CropSearched) &&
      this->ResampleLabels == this->CropResampled)
    {
      std::copy(this->CropBox, this->CropBox + 6, region);
    }
  }
  int stride[3], kept[3], perm[3], gdims[3];
  bool flip[3];
  this->Layout(region, direction, stride, kept, perm, flip, gdims);
  for (int a = 0; a < 3; ++a)
  {
    extent[2 * a] = 0;
    extent[2 * a + 1] = gdims[a] - 1;
  }
  return true;
}

//------------------------------------------------------------------------------
int vtkChainMailImageToGrid::RequestInformation(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  // The extent from the inputs' information alone (whole extent, direction, VOI, stride,
  // target count): the producers are not updated here.
  vtkInformation* scanInfo = inputVector[0]->GetInformationObject(0);
  vtkInformation* labelInfo = inputVector[1]->GetInformationObject(0);
  vtkDataObject* labels = labelInfo ? labelInfo->Get(vtkDataObject::DATA_OBJECT()) : nullptr;
  int extent[6] = { 0, -1, 0, -1, 0, -1 };
  this->AnnouncedExtent(scanInfo, labels, extent);
  outputVector->GetInformationObject(0)->Set(
    vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent, 6);
  return 1;
}

int vtkChainMailImageToGrid::RequestUpdateExtent(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector*)
{
  vtkChainMailImageIOPipeline::RequestWholeInputs(inputVector, 2);
  return 1;
}

int vtkChainMailImageToGrid::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  this->LastError.clear();
  vtkStructuredGrid* output = vtkStructuredGrid::GetData(outputVector);
  vtkImageData* scanInput = vtkImageData::GetData(inputVector[0]);
  vtkImageData* labelInput = inputVector[1]->GetNumberOfInformationObjects()
    ? vtkImageData::GetData(inputVector[1])
    : nullptr;
  // Voxel arithmetic indexes from 0: images with other extents are re-indexed.
  vtkSmartPointer<vtkImageData> scan =
    scanInput ? vtkChainMailImageIOPipeline::ZeroBased(scanInput) : nullptr;
  vtkSmartPointer<vtkImageData> labels =
    labelInput ? vtkChainMailImageIOPipeline::ZeroBased(labelInput) : nullptr;
  this->CropLabels = nullptr;
  if (!this->Build(scan, labels, output))
  {
    output->Initialize();
    vtkErrorMacro(<< this->LastError);
  }
  else if (this->CropToLabels && labelInput &&
    this->InformationRegion(inputVector[0]->GetInformationObject(0), this->CropSearched))
  {
    std::copy(this->Region, this->Region + 6, this->CropBox);
    this->CropLabels = labelInput;
    this->CropLabelsTime = labelInput->GetMTime();
    this->CropResampled = this->ResampleLabels;
  }
  // The labels' crop (the first time) or an upstream that did not announce its direction:
  // the data decides, and the whole extent announced downstream follows what was delivered.
  int extent[6] = { 0, -1, 0, -1, 0, -1 };
  if (output->GetNumberOfPoints() > 0)
  {
    output->GetExtent(extent);
  }
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  int announced[6];
  outInfo->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), announced);
  if (!std::equal(extent, extent + 6, announced))
  {
    outInfo->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent, 6);
    outInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(), extent, 6);
  }
  return 1;
}

//------------------------------------------------------------------------------
bool vtkChainMailImageToGrid::BuildGeometry(vtkImageData* scan, vtkStructuredGrid* output)
{
  // Points only (and the scan's arrays with PassPointData), in the same order and with the
  // same region, stride and axes as the full build.
  int dims[3];
  scan->GetDimensions(dims);
  GridLayout layout;
  const std::string why = RegionOf(dims, this->UseVOI, this->VOI, layout.Region);
  if (!why.empty())
  {
    this->LastError = why;
    return false;
  }
  this->Layout(layout.Region, scan->GetDirectionMatrix()->GetData(), layout.Stride, layout.Kept,
    layout.Perm, layout.Flip, layout.Dims);
  const vtkIdType n = layout.Count();
  const bool whole = n == scan->GetNumberOfPoints() && layout.ImageOrder();
  try
  {
    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    points->SetNumberOfPoints(n);
    for (vtkIdType p = 0; p < n; ++p)
    {
      int ijk[3];
      layout.Voxel(p, ijk);
      double x[3];
      scan->TransformIndexToPhysicalPoint(ijk, x);
      points->SetPoint(p, x);
    }
    output->SetExtent(0, layout.Dims[0] - 1, 0, layout.Dims[1] - 1, 0, layout.Dims[2] - 1);
    output->SetPoints(points);
    if (this->PassPointData)
    {
      PassArrays(scan, output, layout, whole);
    }
  }
  catch (const std::bad_alloc&)
  {
    this->LastError = "The grid does not fit in memory.";
    return false;
  }
  layout.Report(this->Region, this->StrideUsed, this->GridAxis);
  return true;
}

//------------------------------------------------------------------------------
bool vtkChainMailImageToGrid::Build(
  vtkImageData* scan, vtkImageData* labelMap, vtkStructuredGrid* output)
{
  auto fail = [this](const std::string& why)
  {
    this->LastError = why;
    return false;
  };
  if (!scan || scan->GetNumberOfPoints() == 0)
  {
    return fail("The scan has no voxels.");
  }
  if (!this->GenerateElementArrays)
  {
    return this->BuildGeometry(scan, output);
  }
  vtkDataArray* intensity = nullptr;
  vtkDataArray* labels = nullptr;
  std::string why = CheckScalars(scan, labelMap, intensity, labels);
  if (!why.empty())
  {
    return fail(why);
  }
  int dims[3];
  scan->GetDimensions(dims);
  for (int a = 0; a < 3; ++a)
  {
    if (this->Stride[a] < 1)
    {
      return fail("Stride " + std::to_string(this->Stride[a]) + " along axis " + std::to_string(a) +
        " must be at least 1.");
    }
  }
  GridLayout layout;
  why = RegionOf(dims, this->UseVOI, this->VOI, layout.Region);
  if (!why.empty())
  {
    return fail(why);
  }

  // Labels per scan voxel: the map's own voxel, or the one nearest in world space.
  LabelLookup lookup(scan);
  if (labels && !SameGeometry(scan, labelMap, this->GeometryTolerance, why))
  {
    if (!this->ResampleLabels)
    {
      return fail("The label map does not match the scan: its " + why +
        " (resample the labels to use it anyway).");
    }
    lookup.ResampleFrom(scan, labelMap);
  }
  if (this->CropToLabels && labels && !CropToNonZeroLabels(labels, lookup, layout.Region))
  {
    return fail("The label map has no non-zero label in the region: nothing to crop to.");
  }

  // The layout, within the memory budget.
  this->Layout(layout.Region, scan->GetDirectionMatrix()->GetData(), layout.Stride, layout.Kept,
    layout.Perm, layout.Flip, layout.Dims);
  const double elements =
    static_cast<double>(layout.Dims[0]) * layout.Dims[1] * static_cast<double>(layout.Dims[2]);
  const double perElement = 3.0 * sizeof(float) + intensity->GetDataTypeSize() + 3 +
    (labels ? labels->GetDataTypeSize() + 1 : 0);
  const double maxBytes =
    this->MaximumBytes > 0 ? this->MaximumBytes : vtkChainMailScanITK::PhysicalMemoryBytes();
  if (elements * perElement > maxBytes)
  {
    return fail("A grid of " + std::to_string(layout.Dims[0]) + "x" +
      std::to_string(layout.Dims[1]) + "x" + std::to_string(layout.Dims[2]) + " elements needs " +
      vtkChainMailScanITK::FormatBytes(elements * perElement) + ", more than the " +
      vtkChainMailScanITK::FormatBytes(maxBytes) + " allowed; use a stride or a crop.");
  }
  const vtkIdType n = layout.Count();
  const bool whole = n == scan->GetNumberOfPoints() && layout.ImageOrder();

  try
  {
    // Points at the voxels' world positions.
    output->SetExtent(0, layout.Dims[0] - 1, 0, layout.Dims[1] - 1, 0, layout.Dims[2] - 1);
    output->SetPoints(VoxelPoints(scan, layout));

    // Intensity (shared with the scan at full resolution), labels, mask.
    const vtkIdType sx = dims[0], sxy = static_cast<vtkIdType>(dims[0]) * dims[1];
    vtkSmartPointer<vtkDataArray> outIntensity;
    if (whole)
    {
      outIntensity = vtkSmartPointer<vtkDataArray>::Take(intensity->NewInstance());
      outIntensity->ShallowCopy(intensity);
    }
    else
    {
      outIntensity = Sampled(intensity, layout,
        [sx, sxy](const int ijk[3]) { return ijk[0] + ijk[1] * sx + ijk[2] * sxy; });
    }
    outIntensity->SetName("Intensity");
    output->GetPointData()->AddArray(outIntensity);

    vtkSmartPointer<vtkDataArray> outLabels;
    if (labels)
    {
      if (whole && !lookup.Resample)
      {
        outLabels = vtkSmartPointer<vtkDataArray>::Take(labels->NewInstance());
        outLabels->ShallowCopy(labels);
      }
      else
      {
        outLabels = Sampled(labels, layout,
          [&lookup](const int ijk[3]) { return lookup.Tuple(ijk[0], ijk[1], ijk[2]); });
      }
      outLabels->SetName("Label");
      output->GetPointData()->AddArray(outLabels);
    }

    // Element colours: tissue colour, or the intensity as grey over the scan's range.
    AddColourAndMask(
      outIntensity, intensity, outLabels, this->TissueTable, n, output->GetPointData());
    if (this->PassPointData)
    {
      PassArrays(scan, output, layout, whole);
    }
  }
  catch (const std::bad_alloc&)
  {
    return fail("The grid does not fit in memory.");
  }
  layout.Report(this->Region, this->StrideUsed, this->GridAxis);
  return true;
}

//------------------------------------------------------------------------------
void vtkChainMailImageToGrid::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Stride: " << this->Stride[0] << " " << this->Stride[1] << " " << this->Stride[2]
     << "\n";
  os << indent << "TargetElementCount: " << this->TargetElementCount << "\n";
  os << indent << "UseVOI: " << this->UseVOI << "\n";
  os << indent << "PassPointData: " << this->PassPointData << "\n";
  os << indent << "GenerateElementArrays: " << this->GenerateElementArrays << "\n";
  os << indent << "VOI: " << this->VOI[0] << " " << this->VOI[1] << " " << this->VOI[2] << " "
     << this->VOI[3] << " " << this->VOI[4] << " " << this->VOI[5] << "\n";
  os << indent << "CropToLabels: " << this->CropToLabels << "\n";
  os << indent << "AlignAxes: " << this->AlignAxes << "\n";
  os << indent << "ResampleLabels: " << this->ResampleLabels << "\n";
  os << indent << "GeometryTolerance: " << this->GeometryTolerance << "\n";
  os << indent << "TissueTable: " << this->TissueTable << "\n";
  os << indent << "MaximumBytes: " << this->MaximumBytes << "\n";
}
