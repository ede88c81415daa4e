#include "vtkChainMailDeformedImage.h"

#include "vtkChainMailFilter.h"
#include "vtkChainMailImageIOPipeline.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationDoubleVectorKey.h"
#include "vtkInformationIntegerVectorKey.h"
#include "vtkInformationVector.h"
#include "vtkMatrix3x3.h"
#include "vtkMatrix4x4.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkStructuredGrid.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>

vtkStandardNewMacro(vtkChainMailDeformedImage);

namespace
{
using Vec = std::array<double, 3>;
using Hex = std::array<Vec, 8>; // corner (r, s, t) is bit 0, 1, 2 of the index

Vec Trilinear(const Hex& h, double r, double s, double t)
{
  Vec x{ 0, 0, 0 };
  for (int k = 0; k < 8; ++k)
  {
    const double w = ((k & 1) ? r : 1 - r) * ((k & 2) ? s : 1 - s) * ((k & 4) ? t : 1 - t);
    for (int c = 0; c < 3; ++c)
    {
      x[c] += w * h[k][c];
    }
  }
  return x;
}

// Parametric coordinates of x in the hexahedron h by Newton's method; false when x is
// outside it (or the cell is degenerate there).
bool Invert(const Hex& h, const Vec& x, Vec& rst)
{
  rst = { 0.5, 0.5, 0.5 };
  for (int iteration = 0; iteration < 16; ++iteration)
  {
    const double r = rst[0], s = rst[1], t = rst[2];
    const Vec f = Trilinear(h, r, s, t);
    double j[3][3] = { { 0 } }; // j[c][p] = d x_c / d p
    for (int k = 0; k < 8; ++k)
    {
      const double wr = (k & 1) ? 1 : -1, ws = (k & 2) ? 1 : -1, wt = (k & 4) ? 1 : -1;
      const double fr = (k & 1) ? r : 1 - r, fs = (k & 2) ? s : 1 - s, ft = (k & 4) ? t : 1 - t;
      for (int c = 0; c < 3; ++c)
      {
        j[c][0] += wr * fs * ft * h[k][c];
        j[c][1] += fr * ws * ft * h[k][c];
        j[c][2] += fr * fs * wt * h[k][c];
      }
    }
    const double det = j[0][0] * (j[1][1] * j[2][2] - j[1][2] * j[2][1]) -
      j[0][1] * (j[1][0] * j[2][2] - j[1][2] * j[2][0]) +
      j[0][2] * (j[1][0] * j[2][1] - j[1][1] * j[2][0]);
    if (std::abs(det) < 1e-12)
    {
      return false;
    }
    const Vec e{ x[0] - f[0], x[1] - f[1], x[2] - f[2] };
    // Cramer's rule: J d = e.
    Vec d;
    for (int p = 0; p < 3; ++p)
    {
      double m[3][3];
      for (int c = 0; c < 3; ++c)
      {
        for (int q = 0; q < 3; ++q)
        {
          m[c][q] = q == p ? e[c] : j[c][q];
        }
      }
      d[p] = (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
               m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
               m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])) /
        det;
    }
    for (int p = 0; p < 3; ++p)
    {
      rst[p] += d[p];
    }
    if (std::abs(d[0]) + std::abs(d[1]) + std::abs(d[2]) < 1e-9)
    {
      break;
    }
    if (std::abs(rst[0] - 0.5) > 4 || std::abs(rst[1] - 0.5) > 4 || std::abs(rst[2] - 0.5) > 4)
    {
      return false;
    }
  }
  const double eps = 1e-6;
  return rst[0] >= -eps && rst[0] <= 1 + eps && rst[1] >= -eps && rst[1] <= 1 + eps &&
    rst[2] >= -eps && rst[2] <= 1 + eps;
}

// The first voxel index >= v and the last <= v (with rounding slack), clamped to [-1, dim]
// before the conversion so that far-away (or non-finite) coordinates cannot overflow an int.
int VoxelAtOrAbove(double v, int dim)
{
  const double c = std::ceil(v - 1e-6);
  return c > dim ? dim : (c >= -1 ? static_cast<int>(c) : -1);
}

int VoxelAtOrBelow(double v, int dim)
{
  const double f = std::floor(v + 1e-6);
  return f < -1 ? -1 : (f <= dim ? static_cast<int>(f) : dim);
}

bool IsIntegral(int type)
{
  return type != VTK_FLOAT && type != VTK_DOUBLE;
}
}

//------------------------------------------------------------------------------
vtkChainMailDeformedImage::vtkChainMailDeformedImage()
{
  this->SetNumberOfInputPorts(3);
  this->SetNumberOfOutputPorts(2);
}

vtkChainMailDeformedImage::~vtkChainMailDeformedImage() = default;

void vtkChainMailDeformedImage::SetScanData(vtkImageData* scan)
{
  this->SetInputData(1, scan);
}

void vtkChainMailDeformedImage::SetBackgroundValue(double value)
{
  if (this->BackgroundFromScan || this->BackgroundValue != value)
  {
    this->BackgroundValue = value;
    this->BackgroundFromScan = false;
    this->Modified();
  }
}

void vtkChainMailDeformedImage::UseScanMinimumAsBackground()
{
  if (!this->BackgroundFromScan)
  {
    this->BackgroundFromScan = true;
    this->Modified();
  }
}

int vtkChainMailDeformedImage::FillInputPortInformation(int port, vtkInformation* info)
{
  info->Set(
    vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), port == 0 ? "vtkStructuredGrid" : "vtkImageData");
  if (port == 2)
  {
    info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1);
  }
  return 1;
}

void vtkChainMailDeformedImage::SetLabelsData(vtkImageData* labels)
{
  this->SetInputData(2, labels);
}

vtkImageData* vtkChainMailDeformedImage::GetLabelsOutput()
{
  return vtkImageData::SafeDownCast(this->GetOutputDataObject(1));
}

int vtkChainMailDeformedImage::RequestInformation(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  // Both outputs are on the scan's grid; each has its input's voxel type.
  vtkInformation* scanInfo = inputVector[1]->GetInformationObject(0);
  if (!scanInfo)
  {
    return 1;
  }
  for (int port = 0; port < 2; ++port)
  {
    vtkInformation* outInfo = outputVector->GetInformationObject(port);
    vtkInformation* valuesInfo = port == 0 ? scanInfo : inputVector[2]->GetInformationObject(0);
    outInfo->CopyEntry(scanInfo, vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT());
    outInfo->CopyEntry(scanInfo, vtkDataObject::SPACING());
    outInfo->CopyEntry(scanInfo, vtkDataObject::ORIGIN());
    outInfo->CopyEntry(scanInfo, vtkDataObject::DIRECTION());
    vtkChainMailImageIOPipeline::ZeroBasedInformation(outInfo); // as RequestData indexes it
    vtkInformation* scalarInfo = valuesInfo
      ? vtkDataObject::GetActiveFieldInformation(
          valuesInfo, vtkDataObject::FIELD_ASSOCIATION_POINTS, vtkDataSetAttributes::SCALARS)
      : nullptr;
    if (scalarInfo)
    {
      vtkDataObject::SetPointDataActiveScalarInfo(
        outInfo, scalarInfo->Get(vtkDataObject::FIELD_ARRAY_TYPE()), 1);
    }
  }
  return 1;
}

int vtkChainMailDeformedImage::RequestUpdateExtent(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector*)
{
  vtkChainMailImageIOPipeline::RequestWholeInputs(inputVector, 3);
  return 1;
}

namespace
{
// `output` = the extent `request` of `image` (its geometry, a copy of those voxels).
void CopyExtent(vtkImageData* image, const int request[6], vtkImageData* output)
{
  output->Initialize();
  output->SetExtent(const_cast<int*>(request));
  output->SetSpacing(image->GetSpacing());
  output->SetOrigin(image->GetOrigin());
  output->SetDirectionMatrix(image->GetDirectionMatrix());
  vtkDataArray* from = image->GetPointData()->GetScalars();
  if (!from)
  {
    return;
  }
  vtkSmartPointer<vtkDataArray> to = vtk::TakeSmartPointer(from->NewInstance());
  to->SetName(from->GetName());
  to->SetNumberOfComponents(1);
  const vtkIdType nx = request[1] - request[0] + 1;
  if (request[1] >= request[0] && request[3] >= request[2] && request[5] >= request[4])
  {
    to->SetNumberOfTuples(nx * (request[3] - request[2] + 1) * (request[5] - request[4] + 1));
    int dims[3];
    image->GetDimensions(dims);
    vtkIdType at = 0;
    for (int k = request[4]; k <= request[5]; ++k)
    {
      for (int j = request[2]; j <= request[3]; ++j, at += nx)
      {
        to->InsertTuples(
          at, nx, request[0] + dims[0] * (j + static_cast<vtkIdType>(dims[1]) * k), from);
      }
    }
  }
  output->GetPointData()->SetScalars(to);
}
}

int vtkChainMailDeformedImage::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkStructuredGrid* grid = vtkStructuredGrid::GetData(inputVector[0]);
  vtkImageData* scanInput = vtkImageData::GetData(inputVector[1]);
  vtkSmartPointer<vtkImageData> scan =
    scanInput ? vtkChainMailImageIOPipeline::ZeroBased(scanInput) : nullptr;
  vtkImageData* labelsInput = vtkImageData::GetData(inputVector[2]);
  vtkSmartPointer<vtkImageData> labels =
    labelsInput ? vtkChainMailImageIOPipeline::ZeroBased(labelsInput) : nullptr;
  vtkImageData* outputs[2] = { vtkImageData::GetData(outputVector, 0),
    vtkImageData::GetData(outputVector, 1) };
  this->LastError.clear();
  // Each output's requested extent, in the zero-based index space of RequestInformation; the
  // update computes their union.
  int asked[2][6], request[6] = { 0, -1, 0, -1, 0, -1 };
  bool whole[2] = { true, true };
  if (scan)
  {
    int dims[3];
    scan->GetDimensions(dims);
    for (int port = 0; port < 2; ++port)
    {
      vtkInformation* outInfo = outputVector->GetInformationObject(port);
      int e[6] = { 0, dims[0] - 1, 0, dims[1] - 1, 0, dims[2] - 1 };
      if (outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT()))
      {
        outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(), e);
      }
      for (int c = 0; c < 3; ++c)
      {
        asked[port][2 * c] = std::max(0, e[2 * c]);
        asked[port][2 * c + 1] = std::min(dims[c] - 1, e[2 * c + 1]);
        whole[port] =
          whole[port] && asked[port][2 * c] == 0 && asked[port][2 * c + 1] == dims[c] - 1;
      }
    }
    const int use = whole[0] || !labels ? 0 : (whole[1] ? 1 : -1);
    for (int c = 0; c < 6; ++c)
    {
      request[c] = use >= 0
        ? asked[use][c]
        : (c % 2 ? std::max(asked[0][c], asked[1][c]) : std::min(asked[0][c], asked[1][c]));
    }
  }
  const bool wholeRequest = whole[0] || (labels && whole[1]);
  if (labels)
  {
    int scanDims[3], labelDims[3];
    scan->GetDimensions(scanDims);
    labels->GetDimensions(labelDims);
    vtkDataArray* values = labels->GetPointData()->GetScalars();
    if (!std::equal(scanDims, scanDims + 3, labelDims) || !values ||
      values->GetNumberOfComponents() != 1)
    {
      vtkErrorMacro(<< "The labels (input 2) need one component on the scan's grid; ignored.");
      labels = nullptr;
    }
  }
  if (!this->Execute(grid, scan, scanInput ? scanInput->GetMTime() : 0, labels,
        labelsInput ? labelsInput->GetMTime() : 0, request, wholeRequest))
  {
    vtkErrorMacro(<< this->LastError);
    this->Image->Initialize();
    this->Labels->Initialize();
    this->Applied = nullptr;
    this->RestSample.clear();
    this->Cells.clear();
    this->CellSlot.clear();
    this->Queued.clear();
    this->Queue.clear();
    this->QueuedBox = Box{ 0, -1, 0, -1, 0, -1 };
    this->ComputePending = false;
    this->Pending.clear();
    outputs[0]->Initialize();
    outputs[1]->Initialize();
    return 1;
  }
  vtkImageData* images[2] = { this->Image, this->Labels };
  for (int port = 0; port < 2; ++port)
  {
    if (port == 1 && !labels)
    {
      outputs[1]->Initialize();
    }
    else if (whole[port])
    {
      outputs[port]->ShallowCopy(images[port]);
    }
    else
    {
      // A sub-extent (one slice): a copy of it, the size of the request.
      CopyExtent(images[port], asked[port], outputs[port]);
    }
  }
  return 1;
}

//------------------------------------------------------------------------------
void vtkChainMailDeformedImage::SetSlices(int i, int j, int k)
{
  if (!this->SlicesEnabled || this->Slices[0] != i || this->Slices[1] != j || this->Slices[2] != k)
  {
    this->SlicesEnabled = true;
    this->Slices[0] = i;
    this->Slices[1] = j;
    this->Slices[2] = k;
    this->Modified();
  }
}

void vtkChainMailDeformedImage::ClearSlices()
{
  if (this->SlicesEnabled)
  {
    this->SlicesEnabled = false;
    this->Modified();
  }
}

bool vtkChainMailDeformedImage::ContinueUpdate()
{
  if (!this->IsUpdatePending())
  {
    return false;
  }
  // The inputs did not change: only this filter knows that work is left.
  this->Modified();
  this->Update();
  return true;
}

vtkIdType vtkChainMailDeformedImage::GetPendingVoxels() const
{
  vtkIdType n = 0;
  for (const Box& b : this->Pending)
  {
    n += static_cast<vtkIdType>(b[1] - b[0] + 1) * (b[3] - b[2] + 1) * (b[5] - b[4] + 1);
  }
  return n;
}

namespace
{
using Box = std::array<int, 6>;

bool IsEmpty(const Box& b)
{
  return b[0] > b[1] || b[2] > b[3] || b[4] > b[5];
}

Box Intersect(const Box& a, const Box& b)
{
  return { std::max(a[0], b[0]), std::min(a[1], b[1]), std::max(a[2], b[2]), std::min(a[3], b[3]),
    std::max(a[4], b[4]), std::min(a[5], b[5]) };
}

Box Union(const Box& a, const Box& b)
{
  if (IsEmpty(a))
  {
    return b;
  }
  if (IsEmpty(b))
  {
    return a;
  }
  return { std::min(a[0], b[0]), std::max(a[1], b[1]), std::min(a[2], b[2]), std::max(a[3], b[3]),
    std::min(a[4], b[4]), std::max(a[5], b[5]) };
}

// a minus b as disjoint boxes (at most 6), appended to `out`.
void Subtract(Box a, const Box& b, std::vector<Box>& out)
{
  if (IsEmpty(Intersect(a, b)))
  {
    out.push_back(a);
    return;
  }
  for (int c = 0; c < 3; ++c)
  {
    if (a[2 * c] < b[2 * c])
    {
      Box below = a;
      below[2 * c + 1] = b[2 * c] - 1;
      out.push_back(below);
      a[2 * c] = b[2 * c];
    }
    if (a[2 * c + 1] > b[2 * c + 1])
    {
      Box above = a;
      above[2 * c] = b[2 * c + 1] + 1;
      out.push_back(above);
      a[2 * c + 1] = b[2 * c + 1];
    }
  }
}

// The voxel box of hexahedron h, clamped to the image (empty when outside it).
Box VoxelBox(const Hex& h, const int dims[3])
{
  Box b;
  for (int c = 0; c < 3; ++c)
  {
    double l = VTK_DOUBLE_MAX, u = VTK_DOUBLE_MIN;
    for (const Vec& v : h)
    {
      l = std::min(l, v[c]);
      u = std::max(u, v[c]);
    }
    b[2 * c] = std::max(0, VoxelAtOrAbove(l, dims[c]));
    b[2 * c + 1] = std::min(dims[c] - 1, VoxelAtOrBelow(u, dims[c]));
  }
  return b;
}

struct IndexTransform
{
  double M[12];
  explicit IndexTransform(vtkImageData* scan)
  {
    vtkMatrix4x4* m = scan->GetPhysicalToIndexMatrix();
    for (int r = 0; r < 3; ++r)
    {
      for (int c = 0; c < 4; ++c)
      {
        this->M[4 * r + c] = m->GetElement(r, c);
      }
    }
    // Aligned: each index axis r follows one world axis Axis[r] (a diagonal or permuted
    // direction matrix, flips included).
    this->Aligned = true;
    for (int r = 0; r < 3; ++r)
    {
      int nonzero = 0;
      for (int c = 0; c < 3; ++c)
      {
        if (this->M[4 * r + c] != 0)
        {
          this->Axis[r] = c;
          ++nonzero;
        }
      }
      this->Aligned = this->Aligned && nonzero == 1;
    }
  }
  bool Aligned;
  int Axis[3] = { 0, 1, 2 };
  Vec operator()(const double x[3]) const
  {
    Vec v;
    for (int r = 0; r < 3; ++r)
    {
      v[r] = this->M[4 * r] * x[0] + this->M[4 * r + 1] * x[1] + this->M[4 * r + 2] * x[2] +
        this->M[4 * r + 3];
    }
    return v;
  }
};

// Reads a 3-component array as doubles: float and double arrays directly (the bookkeeping
// of a large move reads millions of tuples), others through GetTuple (same values).
class TupleReader
{
public:
  explicit TupleReader(vtkDataArray* a)
    : Array(a)
  {
    if (a && a->HasStandardMemoryLayout() && a->GetNumberOfComponents() == 3)
    {
      if (a->GetDataType() == VTK_FLOAT)
      {
        this->Float = static_cast<const float*>(a->GetVoidPointer(0));
      }
      else if (a->GetDataType() == VTK_DOUBLE)
      {
        this->Double = static_cast<const double*>(a->GetVoidPointer(0));
      }
    }
  }
  // False (and zeros) without an array.
  bool Get(vtkIdType p, double x[3]) const
  {
    if (this->Float)
    {
      const float* f = this->Float + 3 * p;
      x[0] = f[0];
      x[1] = f[1];
      x[2] = f[2];
    }
    else if (this->Double)
    {
      std::copy_n(this->Double + 3 * p, 3, x);
    }
    else if (this->Array)
    {
      this->Array->GetTuple(p, x);
    }
    else
    {
      x[0] = x[1] = x[2] = 0;
      return false;
    }
    return true;
  }

private:
  vtkDataArray* Array;
  const float* Float = nullptr;
  const double* Double = nullptr;
};

// The deformed and rest hexahedra of `cell` (lowest corner's id) in index space; returns
// whether a corner is displaced.
bool CellHexes(const TupleReader& points, const TupleReader& displacement,
  const IndexTransform& index, vtkIdType cell, vtkIdType gx, vtkIdType gxy, Hex& now, Hex& rest)
{
  bool displaced = false;
  for (int k = 0; k < 8; ++k)
  {
    const vtkIdType p = cell + ((k & 1) ? 1 : 0) + ((k & 2) ? gx : 0) + ((k & 4) ? gxy : 0);
    double x[3], d[3], r[3];
    points.Get(p, x);
    displacement.Get(p, d);
    displaced = displaced || d[0] != 0 || d[1] != 0 || d[2] != 0;
    for (int c = 0; c < 3; ++c)
    {
      r[c] = x[c] - d[c];
    }
    now[k] = index(x);
    rest[k] = index(r);
  }
  return displaced;
}
}

namespace
{
// The voxel boxes of `cell`'s deformed hexahedron and, when `restBox` is given, of its rest
// one; returns whether a corner is displaced. For axis-aligned scans (the usual case, axes
// permuted or flipped too) only each axis's extremes are transformed: the same boxes as VoxelBox of
// CellHexes (the transform is monotonic per axis, and its rounding too), for a fraction of the
// cost.
bool CellBoxes(const TupleReader& points, const TupleReader& displacement,
  const IndexTransform& index, vtkIdType cell, vtkIdType gx, vtkIdType gxy, const int dims[3],
  Box& nowBox, Box* restBox)
{
  if (!index.Aligned)
  {
    Hex now, rest;
    const bool displaced = CellHexes(points, displacement, index, cell, gx, gxy, now, rest);
    nowBox = VoxelBox(now, dims);
    if (restBox)
    {
      *restBox = VoxelBox(rest, dims);
    }
    return displaced;
  }
  double lo[3] = { VTK_DOUBLE_MAX, VTK_DOUBLE_MAX, VTK_DOUBLE_MAX };
  double hi[3] = { VTK_DOUBLE_MIN, VTK_DOUBLE_MIN, VTK_DOUBLE_MIN };
  double rlo[3] = { VTK_DOUBLE_MAX, VTK_DOUBLE_MAX, VTK_DOUBLE_MAX };
  double rhi[3] = { VTK_DOUBLE_MIN, VTK_DOUBLE_MIN, VTK_DOUBLE_MIN };
  bool displaced = false;
  for (int k = 0; k < 8; ++k)
  {
    const vtkIdType p = cell + ((k & 1) ? 1 : 0) + ((k & 2) ? gx : 0) + ((k & 4) ? gxy : 0);
    double x[3], d[3];
    points.Get(p, x);
    displacement.Get(p, d);
    displaced = displaced || d[0] != 0 || d[1] != 0 || d[2] != 0;
    for (int c = 0; c < 3; ++c)
    {
      lo[c] = std::min(lo[c], x[c]);
      hi[c] = std::max(hi[c], x[c]);
      const double r = x[c] - d[c];
      rlo[c] = std::min(rlo[c], r);
      rhi[c] = std::max(rhi[c], r);
    }
  }
  auto box = [&](const double* l, const double* u, Box& b)
  {
    for (int c = 0; c < 3; ++c)
    {
      const int w = index.Axis[c];
      const double a = index.M[4 * c + w], shift = index.M[4 * c + 3];
      const double v0 = a * l[w] + shift, v1 = a * u[w] + shift;
      b[2 * c] = std::max(0, VoxelAtOrAbove(std::min(v0, v1), dims[c]));
      b[2 * c + 1] = std::min(dims[c] - 1, VoxelAtOrBelow(std::max(v0, v1), dims[c]));
    }
  };
  box(lo, hi, nowBox);
  if (restBox)
  {
    box(rlo, rhi, *restBox);
  }
  return displaced;
}
}

//------------------------------------------------------------------------------
bool vtkChainMailDeformedImage::Execute(vtkStructuredGrid* grid, vtkImageData* scan,
  vtkMTimeType scanTime, vtkImageData* labels, vtkMTimeType labelsTime, const int request[6],
  bool wholeRequest)
{
  vtkDataArray* values = scan ? scan->GetPointData()->GetScalars() : nullptr;
  if (!values || values->GetNumberOfComponents() != 1)
  {
    this->LastError = "The scan (input 1) has no scalars of one component.";
    return false;
  }
  int gd[3];
  grid->GetDimensions(gd);
  if (!grid->GetPoints() || gd[0] < 2 || gd[1] < 2 || gd[2] < 2)
  {
    this->LastError = "The deformed image needs a 3D grid (at least 2 points per axis).";
    return false;
  }
  vtkDataArray* displacement = grid->GetPointData()->GetArray("Displacement");
  if (displacement && displacement->GetNumberOfComponents() != 3)
  {
    this->LastError = "The grid's \"Displacement\" array must have 3 components.";
    return false;
  }
  const vtkIdType n = grid->GetNumberOfPoints();
  int dims[3];
  scan->GetDimensions(dims);
  const Box wholeBox{ 0, dims[0] - 1, 0, dims[1] - 1, 0, dims[2] - 1 };
  const int wholeGrid[6] = { 0, gd[0] - 1, 0, gd[1] - 1, 0, gd[2] - 1 };

  double background = this->BackgroundValue;
  if (this->BackgroundFromScan)
  {
    background = values->GetRange(0)[0];
  }
  // The last update's state is reusable only for the same scan and the same rest grid: a
  // rebuilt grid (another stride, crop, input) may keep its point count, so compare its
  // dimensions and a sample of its rest positions too.
  std::vector<double> restSample;
  const vtkIdType sampleStep = std::max<vtkIdType>(1, n / 61);
  for (vtkIdType p = 0; p < n; p += sampleStep)
  {
    double x[3], d[3] = { 0, 0, 0 };
    grid->GetPoint(p, x);
    if (displacement)
    {
      displacement->GetTuple(p, d);
    }
    for (int c = 0; c < 3; ++c)
    {
      restSample.push_back(x[c] - d[c]);
    }
  }
  bool sameRest =
    restSample.size() == this->RestSample.size() && std::equal(gd, gd + 3, this->GridDims);
  for (std::size_t c = 0; sameRest && c < restSample.size(); ++c)
  {
    // Rest = point - displacement is rounded anew each time: compare with a tolerance.
    sameRest =
      std::abs(restSample[c] - this->RestSample[c]) <= 1e-5 * (1.0 + std::abs(restSample[c]));
  }
  const bool full = this->Image->GetNumberOfPoints() == 0 || this->ScanTime != scanTime ||
    !sameRest || this->AppliedBackground != background ||
    this->AppliedInterpolation != this->InterpolationMode ||
    (labels ? labelsTime : 0) != this->LabelsTime;
  const vtkIdType gx = gd[0], gxy = static_cast<vtkIdType>(gd[0]) * gd[1];
  const vtkIdType numberOfCells = gxy * gd[2];
  if (full)
  {
    this->Image->DeepCopy(scan);
    if (labels)
    {
      this->Labels->DeepCopy(labels);
    }
    else
    {
      this->Labels->Initialize();
    }
    this->LabelsTime = labels ? labelsTime : 0;
    this->Applied = nullptr;
    this->ScanTime = scanTime;
    this->AppliedBackground = background;
    this->AppliedInterpolation = this->InterpolationMode;
    std::copy(gd, gd + 3, this->GridDims);
    this->RestSample.swap(restSample);
    this->GridTime = 0;
    this->Cells.clear();
    this->CellSlot.assign(numberOfCells, -1); // by lowest corner id (the last layers unused)
    this->Queued.assign(numberOfCells, 0);
    this->Queue.clear();
    this->QueuedBox = Box{ 0, -1, 0, -1, 0, -1 };
    this->ComputePending = false;
    this->Pending.clear();
  }
  vtkDataArray* out = this->Image->GetPointData()->GetScalars();
  const bool integral = IsIntegral(out->GetDataType());
  vtkPoints* points = grid->GetPoints();
  const IndexTransform index(scan);
  this->LastUpdatedVoxels = 0;
  this->LastScannedPoints = 0;
  this->LastBookedCells = 0;

  // The points moved since the last update. The pass over every point is skipped when
  // neither the points nor the displacement changed (the other slices of the same move).
  const vtkMTimeType gridTime =
    std::max(points->GetMTime(), displacement ? displacement->GetMTime() : vtkMTimeType(0));
  if (gridTime != this->GridTime)
  {
    this->GridTime = gridTime;
    // The points whose displacement changed since the last update: compared with the
    // displacement that update used, over the extent the filter logged as moved since then
    // (in proportion to the move), or over every point when it cannot tell.
    std::vector<vtkIdType>& changed = this->Changed;
    changed.clear();
    int extent[6] = { 0, gd[0] - 1, 0, gd[1] - 1, 0, gd[2] - 1 };
    vtkChainMailFilter* source = vtkChainMailFilter::FindSource(this, grid);
    const bool fresh = !this->Applied || !displacement ||
      this->Applied->GetDataType() != displacement->GetDataType() ||
      this->Applied->GetNumberOfTuples() != n;
    if (fresh && displacement)
    {
      // Zeros: every displaced point counts as changed (the image was a copy of the scan).
      this->Applied.TakeReference(displacement->NewInstance());
      this->Applied->SetNumberOfComponents(3);
      this->Applied->SetNumberOfTuples(n);
      this->Applied->Fill(0.0);
      // A new array: only the image's previous state tells what it was computed for.
      for (const DeformedCell& c : this->Cells)
      {
        for (int corner = 0; corner < 8; ++corner)
        {
          changed.push_back(
            c.Id + ((corner & 1) ? 1 : 0) + ((corner & 2) ? gx : 0) + ((corner & 4) ? gxy : 0));
        }
      }
    }
    else if (!displacement && this->Applied)
    {
      for (const DeformedCell& c : this->Cells)
      {
        changed.push_back(c.Id);
      }
      this->Applied = nullptr;
    }
    if (displacement &&
      (full || fresh || !source || !source->GetChangedExtent(this->SourceTime, extent)))
    {
      std::copy_n(wholeGrid, 6, extent);
    }
    this->SourceTime = source ? source->GetChangeTime() : 0;
    if (displacement && extent[0] <= extent[1] && extent[2] <= extent[3] && extent[4] <= extent[5])
    {
      auto compare = [&](const auto* x, auto* applied)
      {
        for (int k = std::max(0, extent[4]); k <= std::min(gd[2] - 1, extent[5]); ++k)
        {
          for (int j = std::max(0, extent[2]); j <= std::min(gd[1] - 1, extent[3]); ++j)
          {
            const vtkIdType row = j * gx + k * gxy;
            for (vtkIdType p = row + std::max(0, extent[0]);
                 p <= row + std::min(gd[0] - 1, extent[1]); ++p)
            {
              const auto* xp = x + 3 * p;
              auto* ap = applied + 3 * p;
              if (xp[0] != ap[0] || xp[1] != ap[1] || xp[2] != ap[2])
              {
                changed.push_back(p);
                ap[0] = xp[0];
                ap[1] = xp[1];
                ap[2] = xp[2];
              }
            }
            this->LastScannedPoints += std::min(gd[0] - 1, extent[1]) - std::max(0, extent[0]) + 1;
          }
        }
      };
      const int type = displacement->GetDataType();
      if (type == VTK_FLOAT && displacement->HasStandardMemoryLayout())
      {
        compare(static_cast<const float*>(displacement->GetVoidPointer(0)),
          static_cast<float*>(this->Applied->GetVoidPointer(0)));
      }
      else if (type == VTK_DOUBLE && displacement->HasStandardMemoryLayout())
      {
        compare(static_cast<const double*>(displacement->GetVoidPointer(0)),
          static_cast<double*>(this->Applied->GetVoidPointer(0)));
      }
      else
      {
        for (vtkIdType p = 0; p < n; ++p)
        {
          double d[3], was[3];
          displacement->GetTuple(p, d);
          this->Applied->GetTuple(p, was);
          if (!std::equal(d, d + 3, was))
          {
            changed.push_back(p);
            this->Applied->SetTuple(p, d);
          }
        }
        this->LastScannedPoints = n;
      }
    }
    // The cells (by their lowest corner's id) touching a changed point join the queue, each
    // once (a flag per cell rather than sorting millions of ids after a large move).
    for (vtkIdType p : changed)
    {
      const int i = static_cast<int>(p % gx), j = static_cast<int>((p / gx) % gd[1]),
                k = static_cast<int>(p / gxy);
      for (int dk = -1; dk <= 0; ++dk)
      {
        for (int dj = -1; dj <= 0; ++dj)
        {
          for (int di = -1; di <= 0; ++di)
          {
            const int a = i + di, b = j + dj, c = k + dk;
            if (a < 0 || b < 0 || c < 0 || a >= gd[0] - 1 || b >= gd[1] - 1 || c >= gd[2] - 1)
            {
              continue;
            }
            const vtkIdType cell = a + b * gx + c * gxy;
            if (!this->Queued[cell])
            {
              this->Queued[cell] = 1;
              this->Queue.push_back(cell);
            }
          }
        }
      }
    }
  }
  if (!this->Queue.empty())
  {
    // Book the queued cells (all, or MaximumCellsPerUpdate of them): the voxels they covered
    // before (their last boxes: deformed, or at rest), cover now and at rest are the changed
    // voxels, and the bound index follows them. A cell booked in a later update reads the
    // points then, so a queue that spans several updates stays exact.
    const TupleReader pointReader(points->GetData()), displacementReader(displacement);
    const std::size_t count = this->MaximumCellsPerUpdate > 0
      ? std::min<std::size_t>(this->Queue.size(), this->MaximumCellsPerUpdate)
      : this->Queue.size();
    // The changed voxels' box grows by plain min / max from an inverted box (no emptiness
    // test of the accumulator per cell: three per booked cell added up to 5 % of a slice update).
    const int big = std::numeric_limits<int>::max();
    Box changedBox{ big, -big, big, -big, big, -big };
    auto grow = [&changedBox](const Box& b)
    {
      if (b[0] <= b[1] && b[2] <= b[3] && b[4] <= b[5])
      {
        for (int c = 0; c < 3; ++c)
        {
          changedBox[2 * c] = std::min(changedBox[2 * c], b[2 * c]);
          changedBox[2 * c + 1] = std::max(changedBox[2 * c + 1], b[2 * c + 1]);
        }
      }
    };
    grow(this->QueuedBox);
    for (std::size_t m = 0; m < count; ++m)
    {
      const vtkIdType cell = this->Queue.back();
      this->Queue.pop_back();
      this->Queued[cell] = 0;
      int& slot = this->CellSlot[cell];
      // A cell's rest box never changes: computed once, when it first deforms.
      Box nowBox, restBox;
      const bool deformed = CellBoxes(pointReader, displacementReader, index, cell, gx, gxy, dims,
        nowBox, slot >= 0 ? nullptr : &restBox);
      if (slot >= 0)
      {
        restBox = this->Cells[slot].Rest;
      }
      grow(slot >= 0 ? this->Cells[slot].Now : restBox);
      grow(nowBox);
      grow(restBox);
      if (deformed)
      {
        if (slot < 0)
        {
          slot = static_cast<int>(this->Cells.size());
          this->Cells.push_back({ cell, {}, {} });
        }
        DeformedCell& entry = this->Cells[slot];
        entry.Now = nowBox;
        entry.Rest = restBox;
      }
      else if (slot >= 0)
      {
        // Swap-remove.
        const DeformedCell last = this->Cells.back();
        this->Cells[slot] = last;
        this->CellSlot[last.Id] = slot;
        this->Cells.pop_back();
        slot = -1;
      }
    }
    this->LastBookedCells = static_cast<vtkIdType>(count);
    if (!this->Queue.empty())
    {
      // Until the queue is empty the bound index is partly old: compute nothing, so that the
      // output stays the last complete state (ContinueUpdate() goes on).
      this->QueuedBox = changedBox;
      return true;
    }
    this->QueuedBox = Box{ 0, -1, 0, -1, 0, -1 };
    if (!IsEmpty(changedBox))
    {
      this->Pending.push_back(changedBox);
    }
    // A large share of the limit booked: the voxels (their inversions) are the next update's.
    if (this->MaximumCellsPerUpdate > 0 &&
      static_cast<vtkIdType>(count) > this->MaximumCellsPerUpdate / 2)
    {
      this->ComputePending = true;
      return true;
    }
  }
  this->ComputePending = false;
  if (this->Pending.empty())
  {
    return true;
  }

  // What to compute now: the request, or (a whole request with slices) the three planes.
  std::vector<Box> targets;
  if (wholeRequest && this->SlicesEnabled)
  {
    for (int c = 0; c < 3; ++c)
    {
      if (this->Slices[c] >= 0 && this->Slices[c] < dims[c])
      {
        Box plane = wholeBox;
        plane[2 * c] = plane[2 * c + 1] = this->Slices[c];
        targets.push_back(plane);
      }
    }
  }
  else
  {
    targets.push_back({ request[0], request[1], request[2], request[3], request[4], request[5] });
  }
  // Within the voxel type's range (a CT background of -1000 in an unsigned image is 0).
  const double fill = std::min(out->GetDataTypeMax(),
    std::max(out->GetDataTypeMin(), integral ? std::round(background) : background));
  std::vector<Box> regions;
  for (const Box& target : targets)
  {
    Box region{ 0, -1, 0, -1, 0, -1 };
    for (const Box& b : this->Pending)
    {
      region = Union(region, Intersect(b, target));
    }
    if (!IsEmpty(region))
    {
      regions.push_back(region);
    }
    std::vector<Box> left;
    for (const Box& b : this->Pending)
    {
      Subtract(b, region, left);
    }
    this->Pending.swap(left);
  }
  // Many small pieces cost more to track than to recompute: merge them.
  if (this->Pending.size() > 64)
  {
    Box merged{ 0, -1, 0, -1, 0, -1 };
    for (const Box& b : this->Pending)
    {
      merged = Union(merged, b);
    }
    this->Pending.assign(1, merged);
  }
  // The deformed cells crossing each region, in one pass over the bound index.
  // An overlap test that stops at the first separating axis (most cells are off a plane); an
  // empty box may pass it, and then draws nothing.
  auto overlaps = [](const Box& a, const Box& b)
  {
    return a[4] <= b[5] && b[4] <= a[5] && a[2] <= b[3] && b[2] <= a[3] && a[0] <= b[1] &&
      b[0] <= a[1];
  };
  std::vector<std::vector<vtkIdType>> crossing(regions.size());
  for (const DeformedCell& c : this->Cells)
  {
    for (std::size_t r = 0; r < regions.size(); ++r)
    {
      if (overlaps(c.Now, regions[r]) || overlaps(c.Rest, regions[r]))
      {
        crossing[r].push_back(c.Id);
      }
    }
  }
  for (std::size_t r = 0; r < regions.size(); ++r)
  {
    this->ComputeRegion(grid, scan, labels, regions[r], fill, crossing[r]);
  }
  if (!regions.empty())
  {
    out->Modified();
    if (labels)
    {
      this->Labels->GetPointData()->GetScalars()->Modified();
    }
  }
  return true;
}

//------------------------------------------------------------------------------
void vtkChainMailDeformedImage::ComputeRegion(vtkStructuredGrid* grid, vtkImageData* scan,
  vtkImageData* labels, const Box& box, double fill, std::vector<vtkIdType>& crossing)
{
  vtkDataArray* values = scan->GetPointData()->GetScalars();
  vtkDataArray* out = this->Image->GetPointData()->GetScalars();
  vtkDataArray* labelValues = labels ? labels->GetPointData()->GetScalars() : nullptr;
  vtkDataArray* labelOut = labels ? this->Labels->GetPointData()->GetScalars() : nullptr;
  vtkDataArray* displacement = grid->GetPointData()->GetArray("Displacement");
  vtkPoints* points = grid->GetPoints();
  const bool integral = IsIntegral(out->GetDataType());
  const IndexTransform index(scan);
  int dims[3];
  scan->GetDimensions(dims);
  const vtkIdType gx = this->GridDims[0],
                  gxy = static_cast<vtkIdType>(this->GridDims[0]) * this->GridDims[1];
  const vtkIdType sx = dims[0], sxy = static_cast<vtkIdType>(dims[0]) * dims[1];
  for (int k = box[4]; k <= box[5]; ++k)
  {
    for (int j = box[2]; j <= box[3]; ++j)
    {
      for (int i = box[0]; i <= box[1]; ++i)
      {
        const vtkIdType v = i + j * sx + k * sxy;
        out->SetComponent(v, 0, values->GetComponent(v, 0));
        if (labelOut)
        {
          labelOut->SetComponent(v, 0, labelValues->GetComponent(v, 0));
        }
      }
    }
  }
  this->LastUpdatedVoxels +=
    static_cast<vtkIdType>(box[1] - box[0] + 1) * (box[3] - box[2] + 1) * (box[5] - box[4] + 1);

  auto nearestVoxel = [&](const Vec& x)
  {
    vtkIdType v = 0;
    const vtkIdType step[3] = { 1, sx, sxy };
    for (int c = 0; c < 3; ++c)
    {
      const double clamped = std::min<double>(dims[c] - 1, std::max(0.0, x[c]));
      v += static_cast<vtkIdType>(std::floor(clamped + 0.5)) * step[c];
    }
    return v;
  };
  const bool nearest = this->AppliedInterpolation == NearestNeighbor;
  auto sample = [&](const Vec& x)
  {
    if (nearest)
    {
      return values->GetComponent(nearestVoxel(x), 0);
    }
    double f[3];
    int i0[3];
    for (int c = 0; c < 3; ++c)
    {
      const double clamped = std::min<double>(dims[c] - 1, std::max(0.0, x[c]));
      i0[c] = std::min(dims[c] - 2, static_cast<int>(std::floor(clamped)));
      i0[c] = std::max(0, i0[c]);
      f[c] = dims[c] > 1 ? clamped - i0[c] : 0.0;
    }
    double value = 0;
    for (int k = 0; k < 8; ++k)
    {
      const int o[3] = { (k & 1) ? 1 : 0, (k & 2) ? 1 : 0, (k & 4) ? 1 : 0 };
      double w = 1;
      vtkIdType v = 0;
      const vtkIdType step[3] = { 1, sx, sxy };
      for (int c = 0; c < 3; ++c)
      {
        const int at = std::min(dims[c] - 1, i0[c] + o[c]);
        w *= o[c] ? f[c] : 1 - f[c];
        v += at * step[c];
      }
      if (w != 0)
      {
        value += w * values->GetComponent(v, 0);
      }
    }
    return value;
  };
  // A mark per voxel of the region: 1 drawn by a deformed cell (final), 2 vacated.
  const vtkIdType mx = box[1] - box[0] + 1, mxy = mx * (box[3] - box[2] + 1);
  this->Mark.assign(static_cast<std::size_t>(mxy * (box[5] - box[4] + 1)), 0);
  // Visit the unmarked voxels of `b` (the hexahedron's voxel box within the region) inside
  // h; they get `mark`.
  auto rasterize = [&](const Hex& h, const Box& b, unsigned char mark, auto&& visit)
  {
    for (int k = b[4]; k <= b[5]; ++k)
    {
      for (int j = b[2]; j <= b[3]; ++j)
      {
        for (int i = b[0]; i <= b[1]; ++i)
        {
          unsigned char& m = this->Mark[(i - box[0]) + (j - box[2]) * mx + (k - box[4]) * mxy];
          Vec rst;
          if (m == 0 && Invert(h, Vec{ double(i), double(j), double(k) }, rst))
          {
            m = mark;
            visit(i + j * sx + k * sxy, rst);
          }
        }
      }
    }
  };
  // The deformed cells crossing the region. A voxel takes the value of the last deformed cell
  // (in id order) containing it, else the background where a rest place was vacated: draw
  // the cells in descending id order, each voxel once, then vacate the voxels left. The same
  // values as drawing every cell in id order over the vacated places, with fewer inversions.
  std::sort(crossing.begin(), crossing.end());
  std::vector<Hex> nowHex(crossing.size()), restHex(crossing.size());
  const TupleReader pointReader(points->GetData()), displacementReader(displacement);
  for (std::size_t c = 0; c < crossing.size(); ++c)
  {
    CellHexes(pointReader, displacementReader, index, crossing[c], gx, gxy, nowHex[c], restHex[c]);
  }
  for (std::size_t c = crossing.size(); c-- > 0;)
  {
    const Hex& rest = restHex[c];
    const Box b = Intersect(this->Cells[this->CellSlot[crossing[c]]].Now, box);
    rasterize(nowHex[c], b, 1,
      [&](vtkIdType v, const Vec& rst)
      {
        const Vec from = Trilinear(rest, rst[0], rst[1], rst[2]);
        const double value = sample(from);
        out->SetComponent(v, 0, integral ? std::round(value) : value);
        if (labelOut)
        {
          labelOut->SetComponent(v, 0, labelValues->GetComponent(nearestVoxel(from), 0));
        }
      });
  }
  for (std::size_t c = 0; c < crossing.size(); ++c)
  {
    const Box b = Intersect(this->Cells[this->CellSlot[crossing[c]]].Rest, box);
    rasterize(restHex[c], b, 2,
      [&](vtkIdType v, const Vec&)
      {
        out->SetComponent(v, 0, fill);
        if (labelOut)
        {
          labelOut->SetComponent(v, 0, 0);
        }
      });
  }
}

//------------------------------------------------------------------------------
void vtkChainMailDeformedImage::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "BackgroundValue: "
     << (this->BackgroundFromScan ? std::string("(scan minimum)")
                                  : std::to_string(this->BackgroundValue))
     << "\n";
  os << indent << "InterpolationMode: "
     << (this->InterpolationMode == NearestNeighbor ? "NearestNeighbor" : "Linear") << "\n";
  os << indent << "LastUpdatedVoxels: " << this->LastUpdatedVoxels << "\n";
  os << indent << "LastScannedPoints: " << this->LastScannedPoints << "\n";
  os << indent << "LastBookedCells: " << this->LastBookedCells << "\n";
  os << indent << "MaximumCellsPerUpdate: " << this->MaximumCellsPerUpdate << "\n";
  os << indent << "QueuedCells: " << this->Queue.size() << "\n";
  os << indent << "Slices: ";
  if (this->SlicesEnabled)
  {
    os << this->Slices[0] << " " << this->Slices[1] << " " << this->Slices[2] << "\n";
  }
  else
  {
    os << "(whole volume)\n";
  }
  os << indent << "DeformedCells: " << this->Cells.size() << "\n";
  os << indent << "PendingVoxels: " << this->GetPendingVoxels() << "\n";
}
