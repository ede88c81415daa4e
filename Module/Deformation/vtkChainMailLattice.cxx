#include "vtkChainMailLattice.h"

#include "vtkChainMailLatticeInternals.h"
#include "vtkChainMailTissueTable.h"
#include "vtkDataArray.h"
#include "vtkImplicitFunction.h"
#include "vtkObjectFactory.h"
#include "vtkPoints.h"
#include "vtkSmartPointer.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <map>
#include <sstream>

vtkStandardNewMacro(vtkChainMailLattice);

using chainmail::Box3;
using chainmail::LinkBox;
using chainmail::Violation;

namespace
{
constexpr double FractionTolerance = 1e-3; // the blocked-step search stops within 0.1%
const char AxisName[3] = { 'i', 'j', 'k' };

chainmail::Material MaterialFrom(const vtkChainMailTissueTable::Tissue& t)
{
  chainmail::Material m;
  std::copy_n(t.Compression, 3, m.Compression);
  std::copy_n(t.Stretch, 3, m.Stretch);
  std::copy_n(t.Shear, 3, m.Shear);
  std::copy_n(t.ElasticCompression, 3, m.ElasticCompression);
  std::copy_n(t.ElasticStretch, 3, m.ElasticStretch);
  std::copy_n(t.ElasticShear, 3, m.ElasticShear);
  m.Relaxation = t.Relaxation;
  m.Tear = t.TearStretch;
  return m;
}

std::string ElementName(const vtkChainMailLattice::vtkInternals& in, vtkIdType id)
{
  int ijk[3];
  in.Ijk(id, ijk);
  std::ostringstream os;
  os << "element (" << ijk[0] << "," << ijk[1] << "," << ijk[2] << ")";
  return os.str();
}
}

namespace
{
bool BuildMaterials(const vtkChainMailLattice::vtkInternals& in, vtkDataArray* labels,
  vtkChainMailTissueTable* table, vtkDataArray* mask, const chainmail::Material& uniform,
  std::vector<chainmail::Material>& materials, std::vector<uint16_t>& materialOf, std::string& why);
}

//------------------------------------------------------------------------------
vtkChainMailLattice::vtkInternals::vtkInternals(const int dims[3], vtkPoints* rest)
  : N(static_cast<vtkIdType>(dims[0]) * dims[1] * dims[2])
  , Rest(rest)
{
  std::copy_n(dims, 3, this->Dims);
  this->Stride[0] = 1;
  this->Stride[1] = dims[0];
  this->Stride[2] = static_cast<vtkIdType>(dims[0]) * dims[1];
  vtkSmartPointer<vtkDataArray> state;
  state.TakeReference(rest->GetData()->NewInstance());
  state->DeepCopy(rest->GetData());
  this->State = vtkSmartPointer<vtkPoints>::New();
  this->State->SetData(state);
  this->UseFloat = rest->GetDataType() == VTK_FLOAT;
  this->X = state->GetVoidPointer(0);
  this->R = rest->GetData()->GetVoidPointer(0);
  this->Sweep.Allocate(this->Stride[2]);
  this->Changes.Allocate(this->Dims);
}

void vtkChainMailLattice::vtkInternals::GetPosition(vtkIdType id, double x[3]) const
{
  this->Dispatch(
    [&](const auto* X, const auto*)
    {
      for (int c = 0; c < 3; ++c)
      {
        x[c] = X[3 * id + c];
      }
    });
}

void chainmail::PairLimits::Build(const double h[3])
{
  const size_t m = this->Materials.size();
  this->Boxes.resize(m * m * 3);
  this->LargestLinkReach = 0.0;
  for (size_t u = 1; u < m; ++u)
  {
    for (size_t v = 1; v < m; ++v)
    {
      const chainmail::Material& a = this->Materials[u];
      const chainmail::Material& b = this->Materials[v];
      for (int axis = 0; axis < 3; ++axis)
      {
        // A link between two tissues takes the mean of each ratio.
        auto mean = [&](const double* x, const double* y) { return 0.5 * (x[axis] + y[axis]); };
        const double c = mean(a.Compression, b.Compression), s = mean(a.Stretch, b.Stretch);
        const double sh = mean(a.Shear, b.Shear);
        const double ec = mean(a.ElasticCompression, b.ElasticCompression);
        const double es = mean(a.ElasticStretch, b.ElasticStretch);
        const double esh = mean(a.ElasticShear, b.ElasticShear);
        LinkBox& box = this->Boxes[(u * m + v) * 3 + axis];
        for (int comp = 0; comp < 3; ++comp)
        {
          const bool along = comp == axis;
          box.Lo[comp] = along ? c * h[axis] : -sh * h[axis];
          box.Hi[comp] = along ? s * h[axis] : sh * h[axis];
          box.ElasticLo[comp] = along ? ec * h[axis] : -esh * h[axis];
          box.ElasticHi[comp] = along ? es * h[axis] : esh * h[axis];
        }
        this->LargestLinkReach =
          std::max(this->LargestLinkReach, box.Hi[0] + box.Hi[1] + box.Hi[2]);
      }
    }
  }

  this->OrientedF.resize(2 * m * m * 3 * 6);
  this->OrientedD.resize(2 * m * m * 3 * 6);
  for (int dir = 0; dir < 2; ++dir)
  {
    for (size_t u = 0; u < m; ++u)
    {
      for (size_t v = 0; v < m; ++v)
      {
        for (int axis = 0; axis < 3; ++axis)
        {
          const size_t at = (((dir * m + u) * m + v) * 3 + axis) * 6;
          double lo[3] = { 0, 0, 0 }, hi[3] = { 0, 0, 0 }; // 0: a link to no element
          if (u && v)
          {
            chainmail::OrientLinkBox(this->PairBox(u, v, axis), dir == 1, false, lo, hi);
          }
          for (int c = 0; c < 3; ++c)
          {
            this->OrientedD[at + c] = lo[c];
            this->OrientedD[at + 3 + c] = hi[c];
            this->OrientedF[at + c] = static_cast<float>(lo[c]);
            this->OrientedF[at + 3 + c] = static_cast<float>(hi[c]);
          }
        }
      }
    }
  }

  // The fast path applies to a full lattice whose links all have the same limits.
  bool full = true, single = true;
  int first = 0;
  for (vtkIdType id = 0; id < static_cast<vtkIdType>(this->MaterialOf.size()); ++id)
  {
    const int mat = this->MaterialOf[id];
    full = full && mat != 0;
    if (mat && !first)
    {
      first = mat;
    }
    single = single && (mat == first || mat == 0);
  }
  this->Tears = false;
  for (size_t u = 1; u < m; ++u)
  {
    this->Tears = this->Tears || this->Materials[u].Tear > 0.0;
  }
  // A cut or a tearing tissue takes the general path: its sweeps and searches know links.
  this->FastPath = full && single && this->SeveredCount == 0 && !this->Tears;
  this->SoleMaterial = first ? first : 1;
}

void vtkChainMailLattice::vtkInternals::BuildPairBoxes()
{
  this->Search.Field.Valid = false; // the kept distances come from the old limits
  if (this->Limits.SeveredCount > 0 && this->Limits.MaterialOf.empty())
  {
    this->Limits.MaterialOf.assign(this->N, 1); // the general path reads materials per element
  }
  this->Limits.Build(this->RestLength);
  if (this->Limits.Tears && this->Limits.Severed.empty())
  {
    this->Limits.Severed.assign(this->N, 0); // so that a tear inside a move allocates nothing
  }
  if (!this->Limits.FastPath)
  {
    this->Search.Allocate(this->N, this->Dims);
  }
}

//------------------------------------------------------------------------------
vtkChainMailLattice::vtkChainMailLattice() = default;
vtkChainMailLattice::~vtkChainMailLattice() = default;

bool vtkChainMailLattice::IsInitialized() const
{
  return this->Internals != nullptr;
}

vtkIdType vtkChainMailLattice::GetNumberOfElements() const
{
  return static_cast<vtkIdType>(this->Dimensions[0]) * this->Dimensions[1] * this->Dimensions[2];
}

vtkIdType vtkChainMailLattice::ElementId(int i, int j, int k) const
{
  return i + this->Dimensions[0] * (j + static_cast<vtkIdType>(this->Dimensions[1]) * k);
}

vtkPoints* vtkChainMailLattice::GetPoints()
{
  return this->Internals ? this->Internals->State.Get() : nullptr;
}

vtkPoints* vtkChainMailLattice::GetRestPoints()
{
  return this->Internals ? this->Internals->Rest.Get() : nullptr;
}

bool vtkChainMailLattice::IsElement(vtkIdType id) const
{
  return this->Internals && id >= 0 && id < this->Internals->N && this->Internals->Exists(id);
}

bool vtkChainMailLattice::IsUniform() const
{
  return this->Internals && this->Internals->Limits.FastPath;
}

//------------------------------------------------------------------------------
bool vtkChainMailLattice::Initialize(const int dims[3], vtkPoints* rest, vtkDataArray* labels,
  vtkChainMailTissueTable* table, vtkDataArray* mask, vtkDataArray* severed)
{
  this->LastError.clear();
  this->ReleaseState();

  std::ostringstream err;
  if (!rest || dims[0] < 1 || dims[1] < 1 || dims[2] < 1)
  {
    this->LastError = "the grid has no points";
    return false;
  }
  const vtkIdType n = static_cast<vtkIdType>(dims[0]) * dims[1] * dims[2];
  if (rest->GetNumberOfPoints() != n)
  {
    err << "the grid has " << rest->GetNumberOfPoints() << " points, its dimensions " << dims[0]
        << "x" << dims[1] << "x" << dims[2] << " need " << n;
    this->LastError = err.str();
    return false;
  }
  if (n < 2)
  {
    this->LastError = "the grid has fewer than 2 points: nothing to link";
    return false;
  }

  // Keep float and double points as they are (no copy); convert anything else, and arrays
  // not laid out as xyz tuples (whose GetVoidPointer is a temporary copy), to double.
  vtkSmartPointer<vtkPoints> restPoints = rest;
  if ((rest->GetDataType() != VTK_FLOAT && rest->GetDataType() != VTK_DOUBLE) ||
    !rest->GetData()->HasStandardMemoryLayout())
  {
    restPoints = vtkSmartPointer<vtkPoints>::New();
    restPoints->SetDataTypeToDouble();
    restPoints->DeepCopy(rest);
  }
  vtkDataArray* restData = restPoints->GetData();
  std::unique_ptr<vtkInternals> in(new vtkInternals(dims, restPoints));
  in->Pins.Time.Modified(); // a new lattice: whatever was shown of the old pins is stale

  // Materials first: points outside the object (label 0, mask 0) are not checked.
  std::vector<chainmail::Material> materials;
  if (!BuildMaterials(*in, labels, table, mask, this->DefaultMaterial(), materials,
        in->Limits.MaterialOf, this->LastError))
  {
    return false;
  }
  in->Limits.Materials = materials;
  double extent = 0.0;
  for (vtkIdType id = 0; id < n; ++id)
  {
    if (!in->Exists(id))
    {
      continue;
    }
    double x[3];
    restData->GetTuple(id, x);
    if (!std::isfinite(x[0]) || !std::isfinite(x[1]) || !std::isfinite(x[2]))
    {
      err << "point " << id << " has a non-finite coordinate (" << x[0] << ", " << x[1] << ", "
          << x[2] << ")";
      this->LastError = err.str();
      return false;
    }
    extent = std::max({ extent, std::abs(x[0]), std::abs(x[1]), std::abs(x[2]) });
  }
  // Cut links before anything measures links: a deformed cut object's severed links are off
  // their limits, and the rest lengths and the rest-shape check are over surviving links.
  std::string why;
  if (!in->ReadSeveredMask(severed, in->Limits.Severed, in->Limits.SeveredCount, why))
  {
    this->LastError = "bad SeveredLinks array: " + why;
    return false;
  }
  if (in->Limits.SeveredCount == 0)
  {
    in->Limits.Severed.clear(); // BuildPairBoxes allocates it for a tissue that tears
  }
  in->SeveredTime.Modified(); // a new mask: whatever was shown of the old one is stale

  // Rest length per axis: the mean along-axis extent of its links.
  double sum[3] = { 0, 0, 0 };
  vtkIdType count[3] = { 0, 0, 0 };
  in->ForEachLink(
    [&](vtkIdType id, vtkIdType, int a)
    {
      sum[a] += restData->GetComponent(id + in->Stride[a], a) - restData->GetComponent(id, a);
      ++count[a];
    });
  // An axis whose links are all cut still needs a length (for a later heal): its cut links'.
  if (in->Limits.SeveredCount > 0 && (!count[0] || !count[1] || !count[2]))
  {
    double cutSum[3] = { 0, 0, 0 };
    vtkIdType cutCount[3] = { 0, 0, 0 };
    for (vtkIdType id = 0; id < n; ++id)
    {
      for (int a = 0; a < 3; ++a)
      {
        if (in->Limits.IsSevered(id, a))
        {
          cutSum[a] +=
            restData->GetComponent(id + in->Stride[a], a) - restData->GetComponent(id, a);
          ++cutCount[a];
        }
      }
    }
    for (int a = 0; a < 3; ++a)
    {
      if (!count[a])
      {
        sum[a] = cutSum[a];
        count[a] = cutCount[a];
      }
    }
  }
  for (int a = 0; a < 3; ++a)
  {
    in->RestLength[a] = count[a] ? sum[a] / count[a] : 0.0;
    if (count[a] && !(in->RestLength[a] > 0.0))
    {
      err << "links along lattice axis " << AxisName[a] << " do not point along +"
          << static_cast<char>('x' + a) << " (mean extent " << in->RestLength[a]
          << "); ChainMail needs lattice axes i, j, k along +x, +y, +z";
      this->LastError = err.str();
      return false;
    }
  }
  if (!count[0] && !count[1] && !count[2])
  {
    this->LastError = "the object has no links: no two neighbouring elements";
    return false;
  }
  in->BuildPairBoxes();
  const double maxLength = std::max({ in->RestLength[0], in->RestLength[1], in->RestLength[2] });
  in->Eps = (in->UseFloat ? 4.0 * 1.2e-7 : 64.0 * 2.3e-16) * (extent + 3.0 * maxLength);

  const Violation v = in->MaxViolation();
  // Rounding of the rest coordinates alone must not count as a violation.
  const double eps = in->UseFloat ? 1.2e-7 : 2.3e-16;
  const double tolerance = 1e-6 + 8.0 * eps * extent / maxLength;
  if (v.Amount > tolerance)
  {
    err << "the rest shape violates the limits: the link from " << ElementName(*in, v.Element)
        << " along " << AxisName[v.Axis] << " is off by " << v.Amount << " of its rest length";
    this->LastError = err.str();
    return false;
  }

  // A regular rest grid lets relaxation use constant rest offsets.
  in->RestIsRegular = true;
  in->ForEachLink(
    [&](vtkIdType id, vtkIdType, int a)
    {
      for (int c = 0; c < 3; ++c)
      {
        const double d =
          restData->GetComponent(id + in->Stride[a], c) - restData->GetComponent(id, c);
        if (std::abs(d - (c == a ? in->RestLength[a] : 0.0)) > 1e-6 * in->RestLength[a])
        {
          in->RestIsRegular = false;
        }
      }
    });

  std::copy_n(dims, 3, this->Dimensions);
  std::copy_n(in->RestLength, 3, this->RestLength);
  this->HasTissueTable = table != nullptr;
  if (!in->Limits.FastPath)
  {
    in->ReserveMoveLog();
  }
  this->Internals = std::move(in);
  return true;
}

void vtkChainMailLattice::ReleaseState()
{
  this->Internals.reset();
  std::fill_n(this->Dimensions, 3, 0);
  std::fill_n(this->RestLength, 3, 0.0);
  this->LastMovedCount = 0;
  this->HasTissueTable = false;
  this->Modified();
}

//------------------------------------------------------------------------------
namespace
{
// Swap in new materials; keep them only if the current state satisfies their limits.
bool ReplaceMaterials(vtkChainMailLattice::vtkInternals& in,
  std::vector<chainmail::Material>& materials, std::vector<uint16_t>& materialOf, std::string& why)
{
  std::swap(in.Limits.Materials, materials);
  std::swap(in.Limits.MaterialOf, materialOf);
  in.BuildPairBoxes();
  const Violation v = in.MaxViolation();
  // Links at a limit are off by rounding of the coordinates: allow for it, as Initialize does.
  double shortest = HUGE_VAL;
  for (double h : in.RestLength)
  {
    shortest = h > 0.0 ? std::min(shortest, h) : shortest;
  }
  const double eps = in.UseFloat ? 1.2e-7 : 2.3e-16;
  const double tolerance = 1e-5 + 8.0 * eps * in.State->GetData()->GetMaxNorm() / shortest;
  if (v.Amount > tolerance)
  {
    std::ostringstream err;
    err << "the current shape violates the limits: the link from " << ElementName(in, v.Element)
        << " along " << AxisName[v.Axis] << " is off by " << v.Amount << " of its rest length";
    why = err.str();
    std::swap(in.Limits.Materials, materials);
    std::swap(in.Limits.MaterialOf, materialOf);
    in.BuildPairBoxes();
    return false;
  }
  return true;
}
}

bool vtkChainMailLattice::ValidateLimits(
  const vtkChainMailTissueTable::Tissue& limits, std::string& why)
{
  vtkChainMailTissueTable::Tissue t = limits;
  t.Label = 1; // the default material has no label to check or name
  vtkChainMailTissueTable::Problem problem;
  if (!vtkChainMailTissueTable::Check(t, problem))
  {
    why = problem.Describe();
    return false;
  }
  return true;
}

bool vtkChainMailLattice::SetLimits(
  const double compression[3], const double stretch[3], const double shear[3])
{
  this->LastError.clear();
  // The new limits with the default (fully elastic) range: the current range is clipped.
  vtkChainMailTissueTable::Tissue limits;
  std::copy_n(compression, 3, limits.Compression);
  std::copy_n(stretch, 3, limits.Stretch);
  std::copy_n(shear, 3, limits.Shear);
  if (!ValidateLimits(limits, this->LastError))
  {
    return false;
  }
  vtkChainMailTissueTable::Tissue candidate = this->DefaultTissue;
  std::copy_n(compression, 3, candidate.Compression);
  std::copy_n(stretch, 3, candidate.Stretch);
  std::copy_n(shear, 3, candidate.Shear);
  for (int a = 0; a < 3; ++a) // the elastic range must stay inside the limits: clip it
  {
    candidate.ElasticCompression[a] = std::max(candidate.ElasticCompression[a], compression[a]);
    candidate.ElasticStretch[a] = std::min(candidate.ElasticStretch[a], stretch[a]);
    candidate.ElasticShear[a] = std::min(candidate.ElasticShear[a], shear[a]);
  }
  if (this->Internals && !this->HasTissueTable)
  {
    std::vector<chainmail::Material> materials(
      this->Internals->Limits.Materials.size(), MaterialFrom(candidate));
    std::vector<uint16_t> materialOf = this->Internals->Limits.MaterialOf;
    if (!ReplaceMaterials(*this->Internals, materials, materialOf, this->LastError))
    {
      this->LastError += " (Reset() first)";
      return false;
    }
  }
  this->DefaultTissue = candidate;
  this->Modified();
  return true;
}

void vtkChainMailLattice::GetLimits(double compression[3], double stretch[3], double shear[3]) const
{
  std::copy_n(this->DefaultTissue.Compression, 3, compression);
  std::copy_n(this->DefaultTissue.Stretch, 3, stretch);
  std::copy_n(this->DefaultTissue.Shear, 3, shear);
}

bool vtkChainMailLattice::SetElasticLimits(
  const double compression[3], const double stretch[3], const double shear[3])
{
  vtkChainMailTissueTable::Tissue candidate = this->DefaultTissue;
  std::copy_n(compression, 3, candidate.ElasticCompression);
  std::copy_n(stretch, 3, candidate.ElasticStretch);
  std::copy_n(shear, 3, candidate.ElasticShear);
  if (!ValidateLimits(candidate, this->LastError))
  {
    return false;
  }
  this->DefaultTissue = candidate;
  if (this->Internals && !this->HasTissueTable)
  {
    // Elastic ranges do not constrain the state: no check, just a new equilibrium.
    std::fill(this->Internals->Limits.Materials.begin() + 1,
      this->Internals->Limits.Materials.end(), MaterialFrom(candidate));
    this->Internals->BuildPairBoxes();
    this->Internals->Changes.RelaxBox = Box3{ { 0, 0, 0 },
      { this->Dimensions[0] - 1, this->Dimensions[1] - 1, this->Dimensions[2] - 1 } };
  }
  this->Modified();
  return true;
}

void vtkChainMailLattice::GetElasticLimits(
  double compression[3], double stretch[3], double shear[3]) const
{
  std::copy_n(this->DefaultTissue.ElasticCompression, 3, compression);
  std::copy_n(this->DefaultTissue.ElasticStretch, 3, stretch);
  std::copy_n(this->DefaultTissue.ElasticShear, 3, shear);
}

void vtkChainMailLattice::SetRelaxationRate(double rate)
{
  rate = std::min(1.0, std::max(0.0, rate));
  this->DefaultTissue.Relaxation = rate;
  if (this->Internals && !this->HasTissueTable)
  {
    for (size_t m = 1; m < this->Internals->Limits.Materials.size(); ++m)
    {
      this->Internals->Limits.Materials[m].Relaxation = rate;
    }
  }
  this->Modified();
}

namespace
{
// Element existence and material index from labels, a tissue table and a mask; the uniform
// material (index 1) where there is no table.
bool BuildMaterials(const vtkChainMailLattice::vtkInternals& in, vtkDataArray* labels,
  vtkChainMailTissueTable* table, vtkDataArray* mask, const chainmail::Material& uniform,
  std::vector<chainmail::Material>& materials, std::vector<uint16_t>& materialOf, std::string& why)
{
  std::ostringstream err;
  for (vtkDataArray* array : { labels, mask })
  {
    if (array && (array->GetNumberOfTuples() != in.N || array->GetNumberOfComponents() != 1))
    {
      err << "array \"" << (array->GetName() ? array->GetName() : "") << "\" has "
          << array->GetNumberOfTuples() << " tuples of " << array->GetNumberOfComponents()
          << " components; it needs " << in.N << " of 1";
      why = err.str();
      return false;
    }
  }
  if (table && !labels)
  {
    why = "a tissue table needs a label array";
    return false;
  }
  materials.assign(1, uniform);
  materialOf.clear();
  std::map<long long, uint16_t> index; // label -> material index
  if (table)
  {
    if (table->GetNumberOfTissues() > 255)
    {
      // Link limits are tabulated per tissue pair: 255 tissues take about 50 MB.
      why = "the tissue table has more than 255 tissues";
      return false;
    }
    for (int t = 0; t < table->GetNumberOfTissues(); ++t)
    {
      index[table->GetTissue(t).Label] = static_cast<uint16_t>(materials.size());
      materials.push_back(MaterialFrom(table->GetTissue(t)));
    }
  }
  else
  {
    materials.push_back(uniform);
  }
  if (!labels && !mask)
  {
    return true;
  }
  materialOf.assign(in.N, 1);
  for (vtkIdType id = 0; id < in.N; ++id)
  {
    if (mask && mask->GetComponent(id, 0) == 0.0)
    {
      materialOf[id] = 0;
      continue;
    }
    if (!labels)
    {
      continue;
    }
    const double value = labels->GetComponent(id, 0);
    const long long label = static_cast<long long>(value);
    if (value != static_cast<double>(label))
    {
      err << "label " << value << " (at " << ElementName(in, id) << ") is not an integer";
      why = err.str();
      return false;
    }
    if (label == 0)
    {
      materialOf[id] = 0;
    }
    else if (table)
    {
      auto it = index.find(label);
      if (it == index.end())
      {
        err << "label " << value << " (at " << ElementName(in, id)
            << ") is not in the tissue table";
        why = err.str();
        return false;
      }
      materialOf[id] = it->second;
    }
  }
  return true;
}
}

bool vtkChainMailLattice::SetMaterials(
  vtkDataArray* labels, vtkChainMailTissueTable* table, vtkDataArray* mask)
{
  this->LastError.clear();
  if (!this->Internals)
  {
    this->LastError = "the lattice is not initialized";
    return false;
  }
  vtkInternals& in = *this->Internals;
  std::vector<chainmail::Material> materials;
  std::vector<uint16_t> materialOf;
  if (!BuildMaterials(
        in, labels, table, mask, this->DefaultMaterial(), materials, materialOf, this->LastError))
  {
    return false;
  }
  if (!ReplaceMaterials(in, materials, materialOf, this->LastError))
  {
    return false;
  }
  this->HasTissueTable = table != nullptr;
  if (!in.Limits.FastPath)
  {
    in.ReserveMoveLog();
  }
  this->Modified();
  return true;
}

chainmail::Material vtkChainMailLattice::DefaultMaterial() const
{
  return MaterialFrom(this->DefaultTissue);
}

double vtkChainMailLattice::GetMaxLimitViolation() const
{
  return this->Internals ? std::max(0.0, this->Internals->MaxViolation().Amount) : 0.0;
}

//------------------------------------------------------------------------------
bool vtkChainMailLattice::SetPinned(vtkDataArray* mask)
{
  this->LastError.clear();
  if (!this->Internals)
  {
    this->LastError = "the lattice is not initialized";
    return false;
  }
  vtkInternals& in = *this->Internals;
  if (!mask)
  {
    in.Pins.Flags.clear();
    in.Pins.Ids.clear();
    in.Pins.Count = 0;
    in.Pins.Time.Modified();
    this->Modified();
    return true;
  }
  if (mask->GetNumberOfTuples() != in.N || mask->GetNumberOfComponents() != 1)
  {
    std::ostringstream err;
    err << "the pinned mask has " << mask->GetNumberOfTuples() << " tuples of "
        << mask->GetNumberOfComponents() << " components; it needs " << in.N << " of 1";
    this->LastError = err.str();
    return false;
  }
  in.Pins.Flags.assign(in.N, 0);
  in.Pins.Ids.clear();
  in.Pins.Count = 0;
  for (vtkIdType id = 0; id < in.N; ++id)
  {
    // A pin where there is no element (label 0, masked out) holds nothing and is not counted.
    if (mask->GetComponent(id, 0) != 0.0 && in.Limits.Exists(id))
    {
      in.Pins.Flags[id] = 1;
      ++in.Pins.Count;
      in.Pins.Ids.push_back(id);
    }
  }
  if (in.Pins.Count > 0)
  {
    in.ReserveMoveLog();
  }
  in.Pins.Time.Modified();
  this->Modified();
  return true;
}

bool vtkChainMailLattice::IsPinned(vtkIdType id) const
{
  return this->Internals && !this->Internals->Pins.Flags.empty() && id >= 0 &&
    id < this->Internals->N && this->Internals->Pins.Flags[id];
}

vtkIdType vtkChainMailLattice::GetNumberOfPinned() const
{
  return this->Internals ? this->Internals->Pins.Count : 0;
}

vtkMTimeType vtkChainMailLattice::GetPinnedTime() const
{
  return this->Internals ? this->Internals->Pins.Time.GetMTime() : 0;
}

//------------------------------------------------------------------------------
bool vtkChainMailLattice::AddObstacle(vtkImplicitFunction* obstacle)
{
  this->LastError.clear();
  if (!this->Internals || !obstacle)
  {
    this->LastError = !obstacle ? "no obstacle given" : "the lattice is not initialized";
    return false;
  }
  this->Internals->Constraints.Obstacles.emplace_back(obstacle);
  if (this->Internals->RestCollides(this->LastError))
  {
    this->Internals->Constraints.Obstacles.pop_back();
    return false;
  }
  this->Internals->ReserveMoveLog();
  this->Internals->Constraints.ObjectBoundsValid = false;
  this->Modified();
  return true;
}

bool vtkChainMailLattice::SetWalls(const double bounds[6])
{
  this->LastError.clear();
  if (!this->Internals)
  {
    this->LastError = "the lattice is not initialized";
    return false;
  }
  for (int a = 0; a < 3; ++a)
  {
    if (!std::isfinite(bounds[2 * a]) || !std::isfinite(bounds[2 * a + 1]) ||
      bounds[2 * a] > bounds[2 * a + 1])
    {
      this->LastError = "walls need finite bounds with min <= max on every axis";
      return false;
    }
  }
  vtkInternals& in = *this->Internals;
  const bool had = in.Constraints.HasWalls;
  double old[6];
  std::copy_n(in.Constraints.Walls, 6, old);
  std::copy_n(bounds, 6, in.Constraints.Walls);
  in.Constraints.HasWalls = true;
  if (in.RestCollides(this->LastError))
  {
    in.Constraints.HasWalls = had;
    std::copy_n(old, 6, in.Constraints.Walls);
    return false;
  }
  in.ReserveMoveLog();
  in.Constraints.ObjectBoundsValid = false;
  this->Modified();
  return true;
}

bool vtkChainMailLattice::AddCollider(vtkChainMailLattice* other)
{
  this->LastError.clear();
  if (!this->Internals || !other || !other->Internals || other == this)
  {
    this->LastError = "a collider must be another initialized lattice";
    return false;
  }
  if (this->Dimensions[2] < 2 || other->Dimensions[2] < 2 || this->Dimensions[1] < 2 ||
    other->Dimensions[1] < 2 || this->Dimensions[0] < 2 || other->Dimensions[0] < 2)
  {
    this->LastError = "collisions between objects need 3D lattices (cells with volume)";
    return false;
  }
  this->Internals->Constraints.Colliders.push_back(other);
  if (this->Internals->RestCollides(this->LastError))
  {
    this->Internals->Constraints.Colliders.pop_back();
    return false;
  }
  this->Internals->ReserveMoveLog();
  this->Internals->Constraints.ObjectBoundsValid = false;
  this->Modified();
  return true;
}

void vtkChainMailLattice::RemoveAllConstraints()
{
  if (this->Internals)
  {
    this->Internals->Constraints.Obstacles.clear();
    this->Internals->Constraints.Colliders.clear();
    this->Internals->Constraints.HasWalls = false;
    this->Internals->Constraints.ObjectBoundsValid = false; // not kept while nothing needed them
    this->Modified();
  }
}

int vtkChainMailLattice::GetNumberOfObstacles() const
{
  return this->Internals ? static_cast<int>(this->Internals->Constraints.Obstacles.size()) : 0;
}

//------------------------------------------------------------------------------
bool vtkChainMailLattice::IsResolvable(
  double reach, double restLength, bool floatPoints, std::string& why)
{
  const double epsilon = floatPoints ? 1.0 / (1 << 23) : 1.0 / (1LL << 52);
  const double finest = 1e-3 * restLength;
  if (!(std::fabs(reach) * epsilon <= finest))
  {
    std::ostringstream err;
    err << (floatPoints ? "float" : "double") << " points resolve only "
        << std::fabs(reach) * epsilon << " at " << std::fabs(reach)
        << " from the origin, more than 1/1000 of the rest length " << restLength;
    why = err.str();
    return false;
  }
  return true;
}

double vtkChainMailLattice::GetFinestRestLength() const
{
  double h = 0.0;
  for (int a = 0; a < 3; ++a)
  {
    if (this->Dimensions[a] > 1 && this->RestLength[a] > 0.0)
    {
      h = h > 0.0 ? std::min(h, this->RestLength[a]) : this->RestLength[a];
    }
  }
  return h;
}

double vtkChainMailLattice::Move(int i, int j, int k, const double target[3])
{
  this->LastError.clear();
  this->LastMovedCount = 0;
  this->LastAttemptCount = 0;
  this->LastTornCount = 0;
  if (!this->Internals)
  {
    this->LastError = "the lattice is not initialized";
    return -1.0;
  }
  const int* d = this->Dimensions;
  if (i < 0 || j < 0 || k < 0 || i >= d[0] || j >= d[1] || k >= d[2])
  {
    std::ostringstream err;
    err << "element (" << i << "," << j << "," << k << ") is outside the lattice " << d[0] << "x"
        << d[1] << "x" << d[2];
    this->LastError = err.str();
    return -1.0;
  }
  if (!std::isfinite(target[0]) || !std::isfinite(target[1]) || !std::isfinite(target[2]))
  {
    this->LastError = "the target is not finite";
    return -1.0;
  }
  vtkInternals& in = *this->Internals;
  const double far = std::max({ std::fabs(target[0]), std::fabs(target[1]), std::fabs(target[2]) });
  std::string why;
  if (!IsResolvable(far, this->GetFinestRestLength(), in.UseFloat, why))
  {
    std::ostringstream err;
    err << "the target (" << target[0] << ", " << target[1] << ", " << target[2]
        << ") is too far from the origin for the object's points: " << why;
    this->LastError = err.str();
    return -1.0;
  }
  if (!in.Exists(this->ElementId(i, j, k)))
  {
    std::ostringstream err;
    err << "element (" << i << "," << j << "," << k << ") is not part of the object";
    this->LastError = err.str();
    return -1.0;
  }

  double fraction = 1.0;
  double step[3] = { target[0], target[1], target[2] };
  const double exact = in.LargestPinnedStep(i, j, k, target);
  in.Changes.AttemptMoved = 0;
  in.Changes.AttemptBox.SetEmpty();
  if (exact < 1.0)
  {
    // Pins alone limit this move and the closed form says how far: go there, short by 0.01%
    // of the step so that rounding along the sponsor chain cannot reach the pin.
    double start[3];
    in.GetPosition(this->ElementId(i, j, k), start);
    fraction = std::max(0.0, exact - 1e-4);
    for (int c = 0; c < 3; ++c)
    {
      step[c] = start[c] + fraction * (target[c] - start[c]);
    }
  }
  // On the general path, walls that the move may reach are checked only after a whole
  // propagation: a dry run of the exact search first says how far the move may go.
  bool dry = false;
  const int g[3] = { i, j, k };
  if (!in.Limits.FastPath && in.Constraints.HasWalls && in.Constraints.Obstacles.empty() &&
    in.Constraints.Colliders.empty() && in.MayCollide(target, g))
  {
    dry = true;
    const double largest = in.LargestExactStep(i, j, k, target);
    if (largest < 1.0)
    {
      double start[3];
      in.GetPosition(this->ElementId(i, j, k), start);
      fraction = std::max(0.0, largest - 1e-4); // short of the wall, as above
      for (int c = 0; c < 3; ++c)
      {
        step[c] = start[c] + fraction * (target[c] - start[c]);
      }
    }
  }
  ++this->LastAttemptCount;
  bool blocked = fraction > 0.0 && in.Propagate(i, j, k, step) != vtkInternals::Done;
  if (in.Limits.Tears && fraction > 0.0)
  {
    blocked = this->Tear(i, j, k, step, blocked);
  }
  // Blocked by pins alone, the general path bisects (below): each trial stops at the first pin
  // it would move, while a dry run searches everything the full step reaches, which for a
  // scalp dragged against an anchored skull is the whole scalp (issue 14: 277 ms against
  // 0.02 ms a step on 7 M elements).
  if (blocked && !in.Limits.FastPath && !dry && in.Constraints.HasWalls)
  {
    // The general path blocked by walls (and pins): a dry run of the exact search says how far
    // the move may go (1 where obstacles or other objects constrain: those bisect below).
    in.Restore();
    const double largest = in.LargestExactStep(i, j, k, target);
    if (largest < 1.0)
    {
      double start[3];
      in.GetPosition(this->ElementId(i, j, k), start);
      fraction = std::max(0.0, largest - 1e-4); // short of the wall or pin, as above
      for (int c = 0; c < 3; ++c)
      {
        step[c] = start[c] + fraction * (target[c] - start[c]);
      }
      ++this->LastAttemptCount;
      blocked = fraction > 0.0 && in.Propagate(i, j, k, step) != vtkInternals::Done;
    }
  }
  if (blocked)
  {
    fraction = 1.0;
    // Blocked: bisect the step toward the target, undoing each trial from the moved list.
    in.Restore();
    double start[3], trial[3];
    in.GetPosition(this->ElementId(i, j, k), start);
    auto at = [&](double t)
    {
      for (int c = 0; c < 3; ++c)
      {
        trial[c] = start[c] + t * (target[c] - start[c]);
      }
      ++this->LastAttemptCount;
      return in.Propagate(i, j, k, trial) == vtkInternals::Done;
    };
    double lo = 0.0, hi = 1.0;
    while (hi - lo > FractionTolerance)
    {
      const double mid = 0.5 * (lo + hi);
      (at(mid) ? lo : hi) = mid;
      in.Restore();
    }
    fraction = lo;
    if (lo > 0.0 && !at(lo))
    {
      in.Restore(); // cannot happen for a deterministic propagation; stay valid anyway
      fraction = 0.0;
    }
  }
  this->LastMovedCount = in.Changes.AttemptMoved;
  if (in.Changes.AttemptMoved > 0)
  {
    in.Changes.EverMoved.Add(in.Changes.AttemptBox);
    in.Changes.DirtyBox.Add(in.Changes.AttemptBox);
    in.Changes.DirtyRowsOnly =
      in.Changes.DirtyRowsOnly && in.Limits.FastPath; // only the fast path marks rows
    in.Changes.RelaxBox.Add(in.Changes.AttemptBox);
    in.State->Modified();
    this->Modified();
  }
  return fraction;
}

bool vtkChainMailLattice::Tear(int i, int j, int k, const double step[3], bool blocked)
{
  vtkInternals& in = *this->Internals;
  const vtkIdType g = this->ElementId(i, j, k);
  // Bounded so that a move through a thick section costs at most this many propagations; the
  // next move goes on tearing where this one stopped.
  constexpr int MaxTearsPerMove = 256;
  Box3 torn = Box3::Empty();
  for (int n = 0; n < MaxTearsPerMove; ++n)
  {
    bool measured = !blocked;
    if (blocked && in.Pins.Count > 0)
    {
      // Held by pins: the demand is that of the move the pins stop, measured without them.
      // (Swapping the flags out allocates nothing.)
      in.Restore();
      std::vector<unsigned char> flags;
      std::swap(flags, in.Pins.Flags);
      const vtkIdType count = in.Pins.Count;
      in.Pins.Count = 0;
      ++this->LastAttemptCount;
      measured = in.Propagate(i, j, k, step) == vtkInternals::Done;
      std::swap(flags, in.Pins.Flags);
      in.Pins.Count = count;
    }
    vtkIdType owner = -1;
    int axis = -1;
    if (!measured || !in.MostDemandedTear(g, owner, axis))
    {
      if (measured && blocked)
      {
        in.Restore(); // the measuring move; the caller bisects the real one
      }
      break;
    }
    in.Restore();
    in.Sever(owner, axis);
    ++this->LastTornCount;
    int ijk[3];
    in.Ijk(owner, ijk);
    torn.Add(ijk[0], ijk[1], ijk[2]);
    torn.Add(ijk[0] + (axis == 0), ijk[1] + (axis == 1), ijk[2] + (axis == 2));
    // The search's caches follow the new links before the move is redone.
    in.Search.Field.Valid = false;
    in.Search.SkipOctantSweep = 0;
    ++this->LastAttemptCount;
    blocked = in.Propagate(i, j, k, step) != vtkInternals::Done;
  }
  if (!torn.IsEmpty())
  {
    in.AfterSevering(torn);
  }
  return blocked;
}

void vtkChainMailLattice::Reset()
{
  if (!this->Internals)
  {
    return;
  }
  vtkInternals& in = *this->Internals;
  in.Dispatch([&](auto* X, const auto* R) { std::copy_n(R, 3 * in.N, X); });
  in.Changes.DirtyBox = Box3{ { 0, 0, 0 }, { in.Dims[0] - 1, in.Dims[1] - 1, in.Dims[2] - 1 } };
  in.Changes.DirtyRowsOnly = false;
  in.Changes.RelaxBox.SetEmpty();
  in.Changes.EverMoved.SetEmpty();
  in.Hash.Time = 0;
  in.Constraints.ObjectBoundsValid = false;
  in.State->Modified();
  this->Modified();
}

//------------------------------------------------------------------------------
int vtkChainMailLattice::Relax(int maxSweeps, double tolerance, vtkIdType held)
{
  this->LastRelaxationMove = 0.0;
  if (!this->Internals || maxSweeps <= 0)
  {
    return 0;
  }
  vtkInternals& in = *this->Internals;
  int sweeps = 0;
  while (sweeps < maxSweeps && !in.Changes.RelaxBox.IsEmpty())
  {
    this->LastRelaxationMove = in.RelaxSweep(held);
    ++sweeps;
    if (this->LastRelaxationMove < tolerance)
    {
      in.Changes.RelaxBox.SetEmpty();
    }
  }
  if (sweeps > 0)
  {
    in.Hash.Time = 0;
    in.Constraints.ObjectBoundsValid = false;
    in.State->Modified();
    this->Modified();
  }
  return sweeps;
}

void vtkChainMailLattice::GetRelaxationRegion(int extent[6]) const
{
  const Box3 box = this->Internals ? this->Internals->Changes.RelaxBox : Box3::Empty();
  for (int a = 0; a < 3; ++a)
  {
    extent[2 * a] = box.IsEmpty() ? 0 : box.Min[a];
    extent[2 * a + 1] = box.IsEmpty() ? -1 : box.Max[a];
  }
}

double vtkChainMailLattice::GetEnergy() const
{
  return this->Internals ? this->Internals->Energy() : 0.0;
}

//------------------------------------------------------------------------------
void vtkChainMailLattice::GetDisplacementRegion(int extent[6]) const
{
  const bool empty = !this->Internals || this->Internals->Changes.DirtyBox.IsEmpty();
  for (int a = 0; a < 3; ++a)
  {
    extent[2 * a] = empty ? 0 : this->Internals->Changes.DirtyBox.Min[a];
    extent[2 * a + 1] = empty ? -1 : this->Internals->Changes.DirtyBox.Max[a];
  }
}

void vtkChainMailLattice::UpdateDisplacement(vtkDataArray* displacement, bool full)
{
  if (!this->Internals || !displacement)
  {
    return;
  }
  vtkInternals& in = *this->Internals;
  if (displacement->GetDataType() != in.State->GetDataType() ||
    displacement->GetNumberOfComponents() != 3 || displacement->GetNumberOfTuples() != in.N)
  {
    vtkErrorMacro("UpdateDisplacement needs a 3-component array of the points' type with one "
                  "tuple per element.");
    return;
  }
  if (full)
  {
    in.Changes.DirtyBox = Box3{ { 0, 0, 0 }, { in.Dims[0] - 1, in.Dims[1] - 1, in.Dims[2] - 1 } };
    in.Changes.DirtyRowsOnly = false;
  }
  const Box3 box = in.Changes.DirtyBox;
  if (!box.IsEmpty() && in.Changes.DirtyRowsOnly)
  {
    // Only the fast path moved elements: write the rows' spans it marked.
    in.Dispatch(
      [&](const auto* X, const auto* R)
      {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(X)>>;
        T* out = static_cast<T*>(displacement->GetVoidPointer(0));
        for (const vtkIdType r : in.Changes.DirtyRows)
        {
          const vtkIdType row = 3 * r * in.Stride[1];
          for (vtkIdType c = row + 3 * in.Changes.RowLo[r]; c < row + 3 * (in.Changes.RowHi[r] + 1);
               ++c)
          {
            out[c] = X[c] - R[c];
          }
        }
      });
    displacement->Modified();
  }
  else if (!box.IsEmpty())
  {
    in.Dispatch(
      [&](const auto* X, const auto* R)
      {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(X)>>;
        T* out = static_cast<T*>(displacement->GetVoidPointer(0));
        for (int k = box.Min[2]; k <= box.Max[2]; ++k)
        {
          for (int j = box.Min[1]; j <= box.Max[1]; ++j)
          {
            const vtkIdType row = 3 * (j * in.Stride[1] + k * in.Stride[2]);
            for (vtkIdType c = row + 3 * box.Min[0]; c < row + 3 * (box.Max[0] + 1); ++c)
            {
              out[c] = X[c] - R[c];
            }
          }
        }
      });
    displacement->Modified();
  }
  in.Changes.DirtyBox.SetEmpty();
  for (const vtkIdType r : in.Changes.DirtyRows)
  {
    in.Changes.RowLo[r] = 0;
    in.Changes.RowHi[r] = -1;
  }
  in.Changes.DirtyRows.clear();
  in.Changes.DirtyRowsOnly = true;
}

//------------------------------------------------------------------------------
void vtkChainMailLattice::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  auto print3 = [&](const char* name, const double* v)
  { os << indent << name << ": " << v[0] << " " << v[1] << " " << v[2] << "\n"; };
  os << indent << "Dimensions: " << this->Dimensions[0] << " " << this->Dimensions[1] << " "
     << this->Dimensions[2] << "\n";
  print3("RestLength", this->RestLength);
  print3("Compression", this->DefaultTissue.Compression);
  print3("Stretch", this->DefaultTissue.Stretch);
  print3("Shear", this->DefaultTissue.Shear);
  print3("ElasticCompression", this->DefaultTissue.ElasticCompression);
  print3("ElasticStretch", this->DefaultTissue.ElasticStretch);
  print3("ElasticShear", this->DefaultTissue.ElasticShear);
  os << indent << "RelaxationRate: " << this->DefaultTissue.Relaxation << "\n";
  os << indent << "NumberOfSeveredLinks: " << this->GetNumberOfSeveredLinks() << "\n";
  os << indent << "LastTornCount: " << this->LastTornCount << "\n";
  os << indent << "TissueTable: " << (this->HasTissueTable ? "yes" : "no") << "\n";
  os << indent << "Uniform: " << (this->IsUniform() ? "yes" : "no") << "\n";
  os << indent << "NumberOfPinned: " << this->GetNumberOfPinned() << "\n";
  os << indent << "NumberOfObstacles: " << this->GetNumberOfObstacles() << "\n";
  os << indent << "LastMovedCount: " << this->LastMovedCount << "\n";
}
