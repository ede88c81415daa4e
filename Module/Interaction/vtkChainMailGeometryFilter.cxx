#include "vtkChainMailGeometryFilter.h"

#include "vtkCellArray.h"
#include "vtkChainMailFilter.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkIdTypeArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkStringArray.h"
#include "vtkStructuredGrid.h"
#include "vtkUnsignedCharArray.h"

#include <algorithm>
#include <cmath>
#include <cstring>

vtkStandardNewMacro(vtkChainMailGeometryFilter);

namespace
{
const char* const DisplacementName = "Displacement";

// A cell array of `n` cells of `size` points each, from flat connectivity.
vtkSmartPointer<vtkCellArray> MakeCells(const std::vector<vtkIdType>& connectivity, int size)
{
  vtkNew<vtkIdTypeArray> conn;
  conn->SetNumberOfValues(static_cast<vtkIdType>(connectivity.size()));
  std::copy(connectivity.begin(), connectivity.end(), conn->GetPointer(0));
  const vtkIdType n = static_cast<vtkIdType>(connectivity.size()) / size;
  vtkNew<vtkIdTypeArray> offsets;
  offsets->SetNumberOfValues(n + 1);
  for (vtkIdType c = 0; c <= n; ++c)
  {
    offsets->SetValue(c, c * size);
  }
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  cells->SetData(offsets, conn);
  return cells;
}

// Copy the coordinates of the shown elements `candidates` (output point ids, all of them when
// null) into `out`, recording the output points that changed.
template <typename T>
void Gather(const T* x, const std::vector<vtkIdType>& elements,
  const std::vector<vtkIdType>* candidates, float* out, bool all, std::vector<vtkIdType>& changed)
{
  const vtkIdType n = static_cast<vtkIdType>(candidates ? candidates->size() : elements.size());
  for (vtkIdType c = 0; c < n; ++c)
  {
    const vtkIdType p = candidates ? (*candidates)[c] : c;
    const T* src = x + 3 * elements[p];
    float* dst = out + 3 * p;
    const float v[3] = { static_cast<float>(src[0]), static_cast<float>(src[1]),
      static_cast<float>(src[2]) };
    if (all || v[0] != dst[0] || v[1] != dst[1] || v[2] != dst[2])
    {
      std::copy_n(v, 3, dst);
      changed.push_back(p);
    }
  }
}
}

//------------------------------------------------------------------------------
vtkChainMailGeometryFilter::vtkChainMailGeometryFilter() = default;

vtkChainMailGeometryFilter::~vtkChainMailGeometryFilter()
{
  this->SetLabelArrayName(nullptr);
  this->SetMaskArrayName(nullptr);
}

const char* vtkChainMailGeometryFilter::GetModeAsString(int mode)
{
  switch (mode)
  {
    case Points:
      return "Points";
    case SurfacePoints:
      return "SurfacePoints";
    case Links:
      return "Links";
    case Surface:
      return "Surface";
    case Cells2D:
      return "Cells2D";
    default:
      return "Unknown";
  }
}

int vtkChainMailGeometryFilter::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkStructuredGrid");
  return 1;
}

//------------------------------------------------------------------------------
bool vtkChainMailGeometryFilter::TopologyIsCurrent(
  vtkStructuredGrid* input, vtkDataArray* labels, vtkDataArray* mask)
{
  int dims[3];
  input->GetDimensions(dims);
  const vtkMTimeType labelsTime = labels ? labels->GetMTime() : 0;
  const vtkMTimeType maskTime = mask ? mask->GetMTime() : 0;
  if (this->BuiltMode == this->Mode && std::equal(dims, dims + 3, this->BuiltDims) &&
    this->BuiltLabels == labels && this->BuiltLabelsTime == labelsTime && this->BuiltMask == mask &&
    this->BuiltMaskTime == maskTime)
  {
    return true;
  }
  this->BuiltMode = this->Mode;
  std::copy_n(dims, 3, this->BuiltDims);
  this->BuiltLabels = labels;
  this->BuiltLabelsTime = labelsTime;
  this->BuiltMask = mask;
  this->BuiltMaskTime = maskTime;
  return false;
}

void vtkChainMailGeometryFilter::BuildQuads(const int dims[3],
  const std::vector<unsigned char>& exists, bool flat, vtkPoints* points,
  std::vector<vtkIdType>& corners)
{
  const vtkIdType sj = dims[0];
  const vtkIdType sk = static_cast<vtkIdType>(dims[0]) * dims[1];
  const vtkIdType stride[3] = { 1, sj, sk };
  auto id = [&](int i, int j, int k) { return i + sj * j + sk * k; };
  corners.clear();
  if (flat)
  {
    // One quad per cell of the two axes with more than one layer.
    int axes[2], n = 0;
    for (int a = 0; a < 3 && n < 2; ++a)
    {
      if (dims[a] > 1)
      {
        axes[n++] = a;
      }
    }
    if (n < 2)
    {
      return;
    }
    const int b = axes[0], c = axes[1];
    for (int v = 0; v + 1 < dims[c]; ++v)
    {
      for (int u = 0; u + 1 < dims[b]; ++u)
      {
        const vtkIdType p0 = u * stride[b] + v * stride[c];
        const vtkIdType q[4] = { p0, p0 + stride[b], p0 + stride[b] + stride[c], p0 + stride[c] };
        // A quad with a cut edge opens, like a cut cell.
        const bool cut = !this->SeveredCopy.empty() &&
          (((this->SeveredCopy[q[0]] >> b) & 1) || ((this->SeveredCopy[q[0]] >> c) & 1) ||
            ((this->SeveredCopy[q[1]] >> c) & 1) || ((this->SeveredCopy[q[3]] >> b) & 1));
        if (exists[q[0]] && exists[q[1]] && exists[q[2]] && exists[q[3]] && !cut)
        {
          corners.insert(corners.end(), q, q + 4);
          this->QuadOwner.push_back(p0);
        }
      }
    }
    return;
  }

  // A cell is solid when its 8 corners exist and none of its 12 links is cut; a face of a
  // solid cell is on the boundary when the cell across it is not solid. A cut opens the
  // cells it crosses, so the faces of the solid cells beside it are the exposed faces.
  const int cd[3] = { dims[0] - 1, dims[1] - 1, dims[2] - 1 };
  const vtkIdType ncells = static_cast<vtkIdType>(cd[0]) * cd[1] * cd[2];
  this->ExistsCopy = exists;
  this->CellSolid.assign(ncells, 0);
  const int all[6] = { 0, cd[0] - 1, 0, cd[1] - 1, 0, cd[2] - 1 };
  this->UpdateCells(all);
  // The lattice axes map onto +x, +y, +z in some order; cells never invert, so one cell
  // says whether (i, j, k) is right-handed, and that fixes every face's outward winding.
  vtkIdType origin = -1;
  for (vtkIdType c = 0; c < ncells && origin < 0; ++c)
  {
    if (this->CellSolid[c])
    {
      const int i = static_cast<int>(c % cd[0]), j = static_cast<int>((c / cd[0]) % cd[1]),
                k = static_cast<int>(c / (static_cast<vtkIdType>(cd[0]) * cd[1]));
      origin = id(i, j, k);
    }
  }
  if (origin < 0)
  {
    return;
  }
  double p0[3], e[3][3];
  points->GetPoint(origin, p0);
  for (int a = 0; a < 3; ++a)
  {
    points->GetPoint(origin + stride[a], e[a]);
    for (int c = 0; c < 3; ++c)
    {
      e[a][c] -= p0[c];
    }
  }
  const double det = e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1]) -
    e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0]) +
    e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0]);
  this->RightHanded = det >= 0.0;
  this->EmitFaces(all, corners);
}

void vtkChainMailGeometryFilter::UpdateCells(const int region[6])
{
  const int* dims = this->BuiltDims;
  const int cd[3] = { dims[0] - 1, dims[1] - 1, dims[2] - 1 };
  const vtkIdType sj = dims[0], sk = static_cast<vtkIdType>(dims[0]) * dims[1];
  const unsigned char* m = this->SeveredCopy.empty() ? nullptr : this->SeveredCopy.data();
  for (int k = region[4]; k <= region[5]; ++k)
  {
    for (int j = region[2]; j <= region[3]; ++j)
    {
      for (int i = region[0]; i <= region[1]; ++i)
      {
        const vtkIdType p = i + sj * j + sk * k;
        bool solid = true;
        for (int c = 0; c < 8 && solid; ++c)
        {
          solid = this->ExistsCopy[p + (c & 1) + ((c >> 1) & 1) * sj + ((c >> 2) & 1) * sk] != 0;
        }
        // The 12 edges: 4 along each axis, owned by the corners on that axis' low face.
        solid = solid &&
          (!m ||
            (!(m[p] & 7) && !(m[p + 1] & 6) && !(m[p + sj] & 5) && !(m[p + sk] & 3) &&
              !(m[p + 1 + sj] & 4) && !(m[p + 1 + sk] & 2) && !(m[p + sj + sk] & 1)));
        this->CellSolid[i + cd[0] * (j + static_cast<vtkIdType>(cd[1]) * k)] = solid;
      }
    }
  }
}

void vtkChainMailGeometryFilter::EmitFaces(const int region[6], std::vector<vtkIdType>& corners)
{
  const int* dims = this->BuiltDims;
  const int cd[3] = { dims[0] - 1, dims[1] - 1, dims[2] - 1 };
  const vtkIdType sj = dims[0], sk = static_cast<vtkIdType>(dims[0]) * dims[1];
  const vtkIdType stride[3] = { 1, sj, sk };
  auto cellExists = [&](int i, int j, int k)
  {
    return i >= 0 && j >= 0 && k >= 0 && i < cd[0] && j < cd[1] && k < cd[2] &&
      this->CellSolid[i + cd[0] * (j + static_cast<vtkIdType>(cd[1]) * k)];
  };
  for (int k = region[4]; k <= region[5]; ++k)
  {
    for (int j = region[2]; j <= region[3]; ++j)
    {
      for (int i = region[0]; i <= region[1]; ++i)
      {
        if (!cellExists(i, j, k))
        {
          continue;
        }
        const int ijk[3] = { i, j, k };
        const vtkIdType owner = i + sj * j + sk * k;
        for (int a = 0; a < 3; ++a)
        {
          for (int s = 0; s < 2; ++s)
          {
            int n[3] = { i, j, k };
            n[a] += s ? 1 : -1;
            if (cellExists(n[0], n[1], n[2]))
            {
              continue;
            }
            const int b = (a + 1) % 3, c = (a + 2) % 3;
            const vtkIdType base = owner + s * stride[a];
            vtkIdType q[4] = { base, base + stride[b], base + stride[b] + stride[c],
              base + stride[c] };
            // (b, c) order winds toward +a: reverse it for the -a face, and for a
            // left-handed lattice.
            if ((s == 0) == this->RightHanded)
            {
              std::swap(q[1], q[3]);
            }
            corners.insert(corners.end(), q, q + 4);
            this->QuadOwner.push_back(owner);
          }
        }
        (void)ijk;
      }
    }
  }
}

bool vtkChainMailGeometryFilter::BuildTopology(
  vtkStructuredGrid* input, const std::vector<unsigned char>& exists)
{
  ++this->TopologyBuildCount;
  int dims[3];
  input->GetDimensions(dims);
  const vtkIdType sj = dims[0];
  const vtkIdType sk = static_cast<vtkIdType>(dims[0]) * dims[1];
  const vtkIdType n = input->GetNumberOfPoints();
  const vtkIdType stride[3] = { 1, sj, sk };
  const bool flat = dims[0] == 1 || dims[1] == 1 || dims[2] == 1;

  this->Verts = nullptr;
  this->Lines = nullptr;
  this->Polys = nullptr;
  this->Normals = nullptr;
  this->OutPoints = nullptr;
  this->OutDisplacement = nullptr;
  this->Gathered.clear();
  this->Elements.clear();
  this->QuadCorners.clear();
  this->FaceNormals.clear();
  this->PointQuadStart.clear();
  this->PointQuads.clear();
  this->ElementIds = vtkSmartPointer<vtkIdTypeArray>::New();
  this->ElementIds->SetName("ElementId");
  this->SharesPoints = this->Mode == Points || this->Mode == Links;

  if (this->SharesPoints)
  {
    this->ElementIds->SetNumberOfValues(n);
    for (vtkIdType id = 0; id < n; ++id)
    {
      this->ElementIds->SetValue(id, id);
    }
    std::vector<vtkIdType> conn;
    if (this->Mode == Points)
    {
      for (vtkIdType id = 0; id < n; ++id)
      {
        if (exists[id])
        {
          conn.push_back(id);
        }
      }
      this->Verts = MakeCells(conn, 1);
    }
    else
    {
      for (int k = 0; k < dims[2]; ++k)
      {
        for (int j = 0; j < dims[1]; ++j)
        {
          for (int i = 0; i < dims[0]; ++i)
          {
            const int ijk[3] = { i, j, k };
            const vtkIdType id = i + sj * j + sk * k;
            for (int a = 0; a < 3; ++a)
            {
              if (exists[id] && ijk[a] + 1 < dims[a] && exists[id + stride[a]] &&
                (this->SeveredCopy.empty() || !((this->SeveredCopy[id] >> a) & 1)))
              {
                conn.push_back(id);
                conn.push_back(id + stride[a]);
              }
            }
          }
        }
      }
      this->Lines = MakeCells(conn, 2);
    }
    return true;
  }

  // Compact modes: choose the shown elements, in element id order.
  std::vector<vtkIdType> map(n, -1);
  if (this->Mode == SurfacePoints)
  {
    for (int k = 0; k < dims[2]; ++k)
    {
      for (int j = 0; j < dims[1]; ++j)
      {
        for (int i = 0; i < dims[0]; ++i)
        {
          const vtkIdType id = i + sj * j + sk * k;
          if (!exists[id])
          {
            continue;
          }
          const int ijk[3] = { i, j, k };
          bool surface = false;
          for (int a = 0; a < 3 && !surface; ++a)
          {
            surface = ijk[a] == 0 || ijk[a] + 1 >= dims[a] || !exists[id - stride[a]] ||
              !exists[id + stride[a]];
          }
          if (surface)
          {
            map[id] = 0;
          }
        }
      }
    }
  }
  else
  {
    if (this->Mode == Cells2D && !flat)
    {
      vtkErrorMacro("Cells2D needs a single-layer grid; this one is " << dims[0] << "x" << dims[1]
                                                                      << "x" << dims[2] << ".");
      return false;
    }
    this->QuadInput.clear();
    this->QuadOwner.clear();
    this->BuildQuads(dims, exists, flat, input->GetPoints(), this->QuadInput);
    this->Uses.assign(n, 0);
    for (vtkIdType e : this->QuadInput)
    {
      ++this->Uses[e];
    }
    this->Map.assign(n, -1);
    for (vtkIdType id = 0; id < n; ++id)
    {
      if (this->Uses[id])
      {
        this->Elements.push_back(id);
      }
    }
    this->FinishQuads();
    return true;
  }
  for (vtkIdType id = 0; id < n; ++id)
  {
    if (map[id] == 0)
    {
      map[id] = static_cast<vtkIdType>(this->Elements.size());
      this->Elements.push_back(id);
    }
  }
  const vtkIdType np = static_cast<vtkIdType>(this->Elements.size());
  const vtkIdType rows = static_cast<vtkIdType>(dims[1]) * dims[2];
  this->RowStart.assign(rows + 1, np);
  for (vtkIdType p = np; p-- > 0;)
  {
    this->RowStart[this->Elements[p] / dims[0]] = p;
  }
  for (vtkIdType r = rows; r-- > 0;)
  {
    this->RowStart[r] = std::min(this->RowStart[r], this->RowStart[r + 1]);
  }
  this->ElementIds->SetNumberOfValues(np);
  std::copy(this->Elements.begin(), this->Elements.end(), this->ElementIds->GetPointer(0));
  this->OutPoints = vtkSmartPointer<vtkPoints>::New();
  this->OutPoints->SetDataTypeToFloat();
  this->OutPoints->SetNumberOfPoints(np);

  if (this->Mode == SurfacePoints)
  {
    std::vector<vtkIdType> conn(np);
    for (vtkIdType p = 0; p < np; ++p)
    {
      conn[p] = p;
    }
    this->Verts = MakeCells(conn, 1);
    return true;
  }

  return true;
}

// The compact output of the quad modes from QuadInput and Elements (sorted input ids): what
// a build and an update after a cut share. O(surface).
void vtkChainMailGeometryFilter::FinishQuads()
{
  const int* dims = this->BuiltDims;
  const vtkIdType np = static_cast<vtkIdType>(this->Elements.size());
  for (vtkIdType p = 0; p < np; ++p)
  {
    this->Map[this->Elements[p]] = p;
  }
  const vtkIdType rows = static_cast<vtkIdType>(dims[1]) * dims[2];
  this->RowStart.assign(rows + 1, np);
  for (vtkIdType p = np; p-- > 0;)
  {
    this->RowStart[this->Elements[p] / dims[0]] = p;
  }
  for (vtkIdType r = rows; r-- > 0;)
  {
    this->RowStart[r] = std::min(this->RowStart[r], this->RowStart[r + 1]);
  }
  // New arrays: a consumer may still hold the old ones.
  this->ElementIds = vtkSmartPointer<vtkIdTypeArray>::New();
  this->ElementIds->SetName("ElementId");
  this->ElementIds->SetNumberOfValues(np);
  std::copy(this->Elements.begin(), this->Elements.end(), this->ElementIds->GetPointer(0));
  this->OutPoints = vtkSmartPointer<vtkPoints>::New();
  this->OutPoints->SetDataTypeToFloat();
  this->OutPoints->SetNumberOfPoints(np);
  this->Gathered.clear();
  this->OutDisplacement = nullptr;

  this->QuadCorners.resize(this->QuadInput.size());
  for (size_t c = 0; c < this->QuadInput.size(); ++c)
  {
    this->QuadCorners[c] = this->Map[this->QuadInput[c]];
  }
  this->Polys = MakeCells(this->QuadCorners, 4);
  const vtkIdType nq = static_cast<vtkIdType>(this->QuadCorners.size()) / 4;
  this->FaceNormals.assign(3 * nq, 0.0f);
  this->PointQuadStart.assign(np + 1, 0);
  for (vtkIdType v : this->QuadCorners)
  {
    ++this->PointQuadStart[v + 1];
  }
  for (vtkIdType p = 0; p < np; ++p)
  {
    this->PointQuadStart[p + 1] += this->PointQuadStart[p];
  }
  this->PointQuads.resize(this->QuadCorners.size());
  std::vector<vtkIdType> fill(this->PointQuadStart.begin(), this->PointQuadStart.end() - 1);
  for (vtkIdType q = 0; q < nq; ++q)
  {
    for (int c = 0; c < 4; ++c)
    {
      this->PointQuads[fill[this->QuadCorners[4 * q + c]]++] = q;
    }
  }
  this->Normals = vtkSmartPointer<vtkFloatArray>::New();
  this->Normals->SetName("Normals");
  this->Normals->SetNumberOfComponents(3);
  this->Normals->SetNumberOfTuples(np);
  this->QuadStamp.assign(nq, 0);
  this->PointStamp.assign(np, 0);
  this->Stamp = 0;
}

bool vtkChainMailGeometryFilter::UpdateAfterCut(const int changed[6])
{
  const int* dims = this->BuiltDims;
  const bool flat = dims[0] == 1 || dims[1] == 1 || dims[2] == 1;
  if (this->Mode != Surface || flat || this->CellSolid.empty())
  {
    return false; // the caller rebuilds
  }
  ++this->CutUpdateCount;
  const int cd[3] = { dims[0] - 1, dims[1] - 1, dims[2] - 1 };
  // The cells holding a changed link (its owner is their corner on the low side), and the
  // cells beside those, whose faces toward them may open or close.
  int cells[6], faces[6];
  for (int a = 0; a < 3; ++a)
  {
    cells[2 * a] = std::max(0, changed[2 * a] - 1);
    cells[2 * a + 1] = std::min(cd[a] - 1, changed[2 * a + 1]);
    faces[2 * a] = std::max(0, cells[2 * a] - 1);
    faces[2 * a + 1] = std::min(cd[a] - 1, cells[2 * a + 1] + 1);
    if (cells[2 * a] > cells[2 * a + 1])
    {
      return true; // no cell there: nothing to show changes
    }
  }
  this->UpdateCells(cells);
  const vtkIdType sj = dims[0], sk = static_cast<vtkIdType>(dims[0]) * dims[1];
  auto inFaces = [&](vtkIdType owner)
  {
    const int i = static_cast<int>(owner % sj), j = static_cast<int>((owner / sj) % dims[1]),
              k = static_cast<int>(owner / sk);
    return i >= faces[0] && i <= faces[1] && j >= faces[2] && j <= faces[3] && k >= faces[4] &&
      k <= faces[5];
  };
  // Drop the quads of the cells around the cut, then emit theirs again.
  std::vector<vtkIdType> gone, added;
  size_t keep = 0;
  const size_t nq = this->QuadOwner.size();
  for (size_t q = 0; q < nq; ++q)
  {
    if (inFaces(this->QuadOwner[q]))
    {
      for (int c = 0; c < 4; ++c)
      {
        const vtkIdType e = this->QuadInput[4 * q + c];
        if (--this->Uses[e] == 0)
        {
          gone.push_back(e);
        }
      }
      continue;
    }
    if (keep != q)
    {
      this->QuadOwner[keep] = this->QuadOwner[q];
      std::copy_n(&this->QuadInput[4 * q], 4, &this->QuadInput[4 * keep]);
    }
    ++keep;
  }
  this->QuadOwner.resize(keep);
  this->QuadInput.resize(4 * keep);
  this->EmitFaces(faces, this->QuadInput);
  for (size_t c = 4 * keep; c < this->QuadInput.size(); ++c)
  {
    const vtkIdType e = this->QuadInput[c];
    if (this->Uses[e]++ == 0)
    {
      added.push_back(e);
    }
  }
  // Elements stay in input id order: merge the survivors with the newly shown.
  std::sort(added.begin(), added.end());
  added.erase(std::unique(added.begin(), added.end()), added.end());
  for (vtkIdType e : gone)
  {
    this->Map[e] = -1;
  }
  std::vector<vtkIdType> elements;
  elements.reserve(this->Elements.size() + added.size());
  auto next = added.begin();
  for (vtkIdType e : this->Elements)
  {
    for (; next != added.end() && *next < e; ++next)
    {
      if (this->Uses[*next] > 0)
      {
        elements.push_back(*next);
      }
    }
    if (next != added.end() && *next == e)
    {
      ++next; // shown before and after
    }
    if (this->Uses[e] > 0)
    {
      elements.push_back(e);
    }
  }
  for (; next != added.end(); ++next)
  {
    if (this->Uses[*next] > 0)
    {
      elements.push_back(*next);
    }
  }
  this->Elements.swap(elements);
  this->FinishQuads();
  return true;
}

//------------------------------------------------------------------------------
void vtkChainMailGeometryFilter::GatherStaticArrays(vtkStructuredGrid* input, bool force)
{
  vtkPointData* pd = input->GetPointData();
  std::vector<GatheredArray> kept;
  const vtkIdType np = static_cast<vtkIdType>(this->Elements.size());
  for (int a = 0; a < pd->GetNumberOfArrays(); ++a)
  {
    vtkDataArray* source = pd->GetArray(a);
    if (!source || !source->GetName() || !std::strcmp(source->GetName(), DisplacementName) ||
      source->GetNumberOfTuples() != input->GetNumberOfPoints())
    {
      continue;
    }
    auto previous = std::find_if(this->Gathered.begin(), this->Gathered.end(),
      [&](const GatheredArray& g) { return g.Source == source; });
    if (!force && previous != this->Gathered.end() && previous->SourceTime == source->GetMTime())
    {
      kept.push_back(*previous);
      continue;
    }
    GatheredArray g{ source, source->GetMTime(), nullptr };
    g.Output.TakeReference(source->NewInstance());
    g.Output->SetName(source->GetName());
    g.Output->SetNumberOfComponents(source->GetNumberOfComponents());
    g.Output->SetNumberOfTuples(np);
    for (vtkIdType p = 0; p < np; ++p)
    {
      g.Output->SetTuple(p, this->Elements[p], source);
    }
    kept.push_back(g);
  }
  this->Gathered.swap(kept);
}

void vtkChainMailGeometryFilter::UpdatePoints(vtkStructuredGrid* input, bool all)
{
  this->ChangedPoints.clear();
  // Compare only the shown elements in the extent that the filter upstream logged as moved
  // since the last update (a move costs what it moved, not the surface), else all of them.
  vtkChainMailFilter* source = vtkChainMailFilter::FindSource(this, input);
  int extent[6];
  const std::vector<vtkIdType>* candidates = nullptr;
  if (!all && source && source->GetChangedExtent(this->SourceTime, extent))
  {
    this->Candidates.clear();
    const int* d = this->BuiltDims;
    for (int k = std::max(0, extent[4]); k <= std::min(d[2] - 1, extent[5]); ++k)
    {
      for (int j = std::max(0, extent[2]); j <= std::min(d[1] - 1, extent[3]); ++j)
      {
        const vtkIdType row = j + static_cast<vtkIdType>(d[1]) * k, first = row * d[0];
        for (vtkIdType p = this->RowStart[row]; p < this->RowStart[row + 1]; ++p)
        {
          const vtkIdType i = this->Elements[p] - first;
          if (i >= extent[0] && i <= extent[1])
          {
            this->Candidates.push_back(p);
          }
        }
      }
    }
    candidates = &this->Candidates;
  }
  this->SourceTime = source ? source->GetChangeTime() : 0;
  this->LastComparedPointCount =
    static_cast<vtkIdType>(candidates ? candidates->size() : this->Elements.size());
  vtkDataArray* x = input->GetPoints()->GetData();
  float* out = vtkFloatArray::FastDownCast(this->OutPoints->GetData())->GetPointer(0);
  if (auto* f = vtkFloatArray::FastDownCast(x))
  {
    Gather(f->GetPointer(0), this->Elements, candidates, out, all, this->ChangedPoints);
  }
  else if (auto* dx = vtkDoubleArray::FastDownCast(x))
  {
    Gather(dx->GetPointer(0), this->Elements, candidates, out, all, this->ChangedPoints);
  }
  else
  {
    // Points of another type: copy them to double first (rare; not the solver's state).
    vtkNew<vtkDoubleArray> copy;
    copy->DeepCopy(x);
    Gather(copy->GetPointer(0), this->Elements, candidates, out, all, this->ChangedPoints);
  }
  this->LastUpdatedPointCount = static_cast<vtkIdType>(this->ChangedPoints.size());
  if (!this->ChangedPoints.empty())
  {
    this->OutPoints->Modified();
  }

  vtkDataArray* disp = input->GetPointData()->GetArray(DisplacementName);
  if (!this->PassDisplacement || !disp || disp->GetNumberOfComponents() != 3 ||
    disp->GetNumberOfTuples() != input->GetNumberOfPoints())
  {
    this->OutDisplacement = nullptr;
    return;
  }
  if (this->ChangedPoints.empty() && this->OutDisplacement)
  {
    return;
  }
  if (!this->OutDisplacement)
  {
    this->OutDisplacement = vtkSmartPointer<vtkFloatArray>::New();
    this->OutDisplacement->SetName(DisplacementName);
    this->OutDisplacement->SetNumberOfComponents(3);
    this->OutDisplacement->SetNumberOfTuples(static_cast<vtkIdType>(this->Elements.size()));
    all = true;
  }
  if (all)
  {
    for (vtkIdType p = 0; p < static_cast<vtkIdType>(this->Elements.size()); ++p)
    {
      this->OutDisplacement->SetTuple(p, disp->GetTuple(this->Elements[p]));
    }
  }
  else
  {
    for (vtkIdType p : this->ChangedPoints)
    {
      this->OutDisplacement->SetTuple(p, disp->GetTuple(this->Elements[p]));
    }
  }
  this->OutDisplacement->Modified();
}

void vtkChainMailGeometryFilter::UpdateNormals(bool all)
{
  if (!this->Normals || (!all && this->ChangedPoints.empty()))
  {
    return;
  }
  const float* x = vtkFloatArray::FastDownCast(this->OutPoints->GetData())->GetPointer(0);
  float* normals = this->Normals->GetPointer(0);
  const vtkIdType nq = static_cast<vtkIdType>(this->QuadCorners.size()) / 4;
  const vtkIdType np = static_cast<vtkIdType>(this->Elements.size());

  // Area-weighted: the cross product of the diagonals is twice the quad's vector area.
  auto faceNormal = [&](vtkIdType q)
  {
    const vtkIdType* v = &this->QuadCorners[4 * q];
    double d1[3], d2[3];
    for (int c = 0; c < 3; ++c)
    {
      d1[c] = static_cast<double>(x[3 * v[2] + c]) - x[3 * v[0] + c];
      d2[c] = static_cast<double>(x[3 * v[3] + c]) - x[3 * v[1] + c];
    }
    float* n = &this->FaceNormals[3 * q];
    n[0] = static_cast<float>(d1[1] * d2[2] - d1[2] * d2[1]);
    n[1] = static_cast<float>(d1[2] * d2[0] - d1[0] * d2[2]);
    n[2] = static_cast<float>(d1[0] * d2[1] - d1[1] * d2[0]);
  };
  auto pointNormal = [&](vtkIdType p)
  {
    double s[3] = { 0, 0, 0 };
    for (vtkIdType e = this->PointQuadStart[p]; e < this->PointQuadStart[p + 1]; ++e)
    {
      const float* n = &this->FaceNormals[3 * this->PointQuads[e]];
      s[0] += n[0];
      s[1] += n[1];
      s[2] += n[2];
    }
    const double len = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    float* out = normals + 3 * p;
    if (len > 0.0)
    {
      out[0] = static_cast<float>(s[0] / len);
      out[1] = static_cast<float>(s[1] / len);
      out[2] = static_cast<float>(s[2] / len);
    }
    else
    {
      out[0] = out[1] = 0.0f;
      out[2] = 1.0f;
    }
  };

  // A move that changed most of the surface is cheaper to redo in one pass.
  if (all || 4 * static_cast<vtkIdType>(this->ChangedPoints.size()) > np)
  {
    for (vtkIdType q = 0; q < nq; ++q)
    {
      faceNormal(q);
    }
    for (vtkIdType p = 0; p < np; ++p)
    {
      pointNormal(p);
    }
    this->Normals->Modified();
    return;
  }

  if (++this->Stamp == 0)
  {
    std::fill(this->QuadStamp.begin(), this->QuadStamp.end(), 0u);
    std::fill(this->PointStamp.begin(), this->PointStamp.end(), 0u);
    this->Stamp = 1;
  }
  const unsigned int stamp = this->Stamp;
  this->DirtyQuads.clear();
  for (vtkIdType p : this->ChangedPoints)
  {
    for (vtkIdType e = this->PointQuadStart[p]; e < this->PointQuadStart[p + 1]; ++e)
    {
      const vtkIdType q = this->PointQuads[e];
      if (this->QuadStamp[q] != stamp)
      {
        this->QuadStamp[q] = stamp;
        this->DirtyQuads.push_back(q);
        faceNormal(q);
      }
    }
  }
  for (vtkIdType q : this->DirtyQuads)
  {
    for (int c = 0; c < 4; ++c)
    {
      const vtkIdType p = this->QuadCorners[4 * q + c];
      if (this->PointStamp[p] != stamp)
      {
        this->PointStamp[p] = stamp;
        pointNormal(p);
      }
    }
  }
  this->Normals->Modified();
}

//------------------------------------------------------------------------------
int vtkChainMailGeometryFilter::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkStructuredGrid* input = vtkStructuredGrid::GetData(inputVector[0]);
  vtkPolyData* output = vtkPolyData::GetData(outputVector);
  if (!input || !output)
  {
    return 0;
  }
  this->LastUpdatedPointCount = 0;
  const vtkIdType n = input->GetNumberOfPoints();
  if (n == 0 || !input->GetPoints())
  {
    this->BuiltMode = -1;
    return 1;
  }

  // The existence rule and array names of the vtkChainMailFilter upstream, as its output's
  // field data carries them (through any pass-through filters), else this filter's own.
  const char* labelName = this->LabelArrayName;
  const char* maskName = this->MaskArrayName;
  auto* names = vtkStringArray::SafeDownCast(
    input->GetFieldData()->GetAbstractArray(vtkChainMailFilter::GetArrayNamesFieldName()));
  if (names && names->GetNumberOfValues() == 2)
  {
    labelName = names->GetValue(0).c_str();
    maskName = names->GetValue(1).c_str();
  }
  vtkPointData* pd = input->GetPointData();
  vtkDataArray* labels = labelName && *labelName ? pd->GetArray(labelName) : nullptr;
  vtkDataArray* mask = maskName && *maskName ? pd->GetArray(maskName) : nullptr;
  if ((labels && labels->GetNumberOfTuples() != n) || (mask && mask->GetNumberOfTuples() != n))
  {
    vtkErrorMacro("The label or mask array does not have one tuple per point.");
    this->BuiltMode = -1;
    return 1;
  }

  // The cuts of the vtkChainMailFilter upstream (its SeveredLinks array), if any.
  vtkDataArray* severed = pd->GetArray(vtkChainMailFilter::GetSeveredLinksArrayName());
  if (severed && (severed->GetNumberOfTuples() != n || severed->GetNumberOfComponents() != 1))
  {
    severed = nullptr;
  }
  const vtkMTimeType severedTime = severed ? severed->GetMTime() : 0;
  const bool cutChanged = severed != this->BuiltSevered || severedTime != this->BuiltSeveredTime;
  this->BuiltSevered = severed;
  this->BuiltSeveredTime = severedTime;
  bool build = !this->TopologyIsCurrent(input, labels, mask);
  bool recut = false;
  if (cutChanged || build)
  {
    // The new mask, and the point region where it differs from the one shown.
    std::vector<unsigned char> next;
    int changed[6] = { 0, -1, 0, -1, 0, -1 };
    if (severed)
    {
      next.resize(n);
      auto* bytes = vtkUnsignedCharArray::FastDownCast(severed);
      for (vtkIdType id = 0; id < n; ++id)
      {
        next[id] =
          bytes ? bytes->GetValue(id) : static_cast<unsigned char>(severed->GetComponent(id, 0));
      }
    }
    if (!build)
    {
      int d[3];
      input->GetDimensions(d);
      int lo[3] = { d[0], d[1], d[2] }, hi[3] = { -1, -1, -1 };
      for (vtkIdType id = 0; id < n; ++id)
      {
        const unsigned char was = this->SeveredCopy.empty() ? 0 : this->SeveredCopy[id];
        const unsigned char now = next.empty() ? 0 : next[id];
        if (was != now)
        {
          const int ijk[3] = { static_cast<int>(id % d[0]), static_cast<int>((id / d[0]) % d[1]),
            static_cast<int>(id / (static_cast<vtkIdType>(d[0]) * d[1])) };
          for (int a = 0; a < 3; ++a)
          {
            lo[a] = std::min(lo[a], ijk[a]);
            hi[a] = std::max(hi[a], ijk[a]);
          }
        }
      }
      for (int a = 0; a < 3; ++a)
      {
        changed[2 * a] = lo[a];
        changed[2 * a + 1] = hi[a];
      }
    }
    this->SeveredCopy.swap(next);
    if (!build && changed[0] <= changed[1])
    {
      recut = this->UpdateAfterCut(changed);
      build = !recut;
    }
  }
  if (build)
  {
    std::vector<unsigned char> exists(n, 1);
    for (vtkIdType id = 0; id < n; ++id)
    {
      exists[id] = (!labels || labels->GetComponent(id, 0) != 0.0) &&
        (!mask || mask->GetComponent(id, 0) != 0.0);
    }
    if (!this->BuildTopology(input, exists))
    {
      this->BuiltMode = -1;
      return 1;
    }
  }

  if (this->SharesPoints)
  {
    this->LastUpdatedPointCount = build ? n : 0;
    output->SetPoints(input->GetPoints());
    output->GetPointData()->PassData(pd);
  }
  else
  {
    this->GatherStaticArrays(input, build || recut);
    this->UpdatePoints(input, build || recut);
    this->UpdateNormals(build || recut);
    output->SetPoints(this->OutPoints);
    for (const GatheredArray& g : this->Gathered)
    {
      output->GetPointData()->AddArray(g.Output);
    }
    if (this->OutDisplacement)
    {
      output->GetPointData()->AddArray(this->OutDisplacement);
    }
    if (this->Normals)
    {
      output->GetPointData()->SetNormals(this->Normals);
    }
  }
  output->GetPointData()->AddArray(this->ElementIds);
  if (this->Verts)
  {
    output->SetVerts(this->Verts);
  }
  if (this->Lines)
  {
    output->SetLines(this->Lines);
  }
  if (this->Polys)
  {
    output->SetPolys(this->Polys);
  }
  return 1;
}

//------------------------------------------------------------------------------
void vtkChainMailGeometryFilter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Mode: " << GetModeAsString(this->Mode) << "\n";
  os << indent << "LabelArrayName: " << (this->LabelArrayName ? this->LabelArrayName : "(none)")
     << "\n";
  os << indent << "MaskArrayName: " << (this->MaskArrayName ? this->MaskArrayName : "(none)")
     << "\n";
  os << indent << "TopologyBuildCount: " << this->TopologyBuildCount << "\n";
  os << indent << "CutUpdateCount: " << this->CutUpdateCount << "\n";
  os << indent << "LastUpdatedPointCount: " << this->LastUpdatedPointCount << "\n";
  os << indent << "LastComparedPointCount: " << this->LastComparedPointCount << "\n";
  os << indent << "PassDisplacement: " << this->PassDisplacement << "\n";
}
