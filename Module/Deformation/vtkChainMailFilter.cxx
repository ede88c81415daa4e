#include "vtkChainMailFilter.h"

#include "vtkCellData.h"
#include "vtkChainMailTissueTable.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkImplicitFunction.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPointSet.h"
#include "vtkPoints.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkStringArray.h"
#include "vtkStructuredGrid.h"
#include "vtkUnsignedCharArray.h"

#include <algorithm>
#include <sstream>
#include <vector>

vtkStandardNewMacro(vtkChainMailFilter);

namespace
{
// The input's modification time but for the pinned array's: an edit of the pins is not a new
// rest shape, so it must not throw the deformation away.
vtkMTimeType RestShapeTime(vtkStructuredGrid* input, vtkDataArray* pins)
{
  if (!pins)
  {
    return input->GetMTime();
  }
  vtkPointData* pd = input->GetPointData();
  vtkMTimeType t = std::max(input->vtkObject::GetMTime(), pd->vtkObject::GetMTime());
  t = std::max(t, input->GetCellData()->GetMTime());
  if (input->GetPoints())
  {
    t = std::max(t, input->GetPoints()->GetMTime());
  }
  for (int n = 0; n < pd->GetNumberOfArrays(); ++n)
  {
    vtkAbstractArray* array = pd->GetAbstractArray(n);
    if (array && array != pins)
    {
      t = std::max(t, array->GetMTime());
    }
  }
  return t;
}
}

//------------------------------------------------------------------------------
vtkChainMailFilter::vtkChainMailFilter() = default;

vtkChainMailFilter::~vtkChainMailFilter()
{
  this->SetPinnedArrayName(nullptr);
  this->SetLabelArrayName(nullptr);
  this->SetMaskArrayName(nullptr);
  this->SetTissueTable(nullptr);
}

void vtkChainMailFilter::SetPinnedMask(vtkDataArray* mask)
{
  if (this->PinnedMask != mask)
  {
    this->PinnedMask = mask;
    this->AppliedPins.Valid = false;
    this->Modified();
  }
}

vtkIdType vtkChainMailFilter::GetNumberOfPinned() const
{
  return this->Lattice->GetNumberOfPinned();
}

vtkCxxSetObjectMacro(vtkChainMailFilter, TissueTable, vtkChainMailTissueTable);

bool vtkChainMailFilter::Fail(const std::string& message)
{
  this->LastError = message;
  vtkErrorMacro(<< message);
  return false;
}

void vtkChainMailFilter::SetElasticLimits(
  const double compression[3], const double stretch[3], const double shear[3])
{
  vtkChainMailTissueTable::Tissue candidate;
  std::copy_n(this->Compression, 3, candidate.Compression);
  std::copy_n(this->Stretch, 3, candidate.Stretch);
  std::copy_n(this->Shear, 3, candidate.Shear);
  std::copy_n(compression, 3, candidate.ElasticCompression);
  std::copy_n(stretch, 3, candidate.ElasticStretch);
  std::copy_n(shear, 3, candidate.ElasticShear);
  std::string why;
  if (!vtkChainMailLattice::ValidateLimits(candidate, why))
  {
    vtkErrorMacro("Invalid elastic limits: " << why);
    return;
  }
  std::copy_n(compression, 3, this->ElasticCompression);
  std::copy_n(stretch, 3, this->ElasticStretch);
  std::copy_n(shear, 3, this->ElasticShear);
  this->Modified();
}

void vtkChainMailFilter::GetElasticLimits(
  double compression[3], double stretch[3], double shear[3]) const
{
  std::copy_n(this->ElasticCompression, 3, compression);
  std::copy_n(this->ElasticStretch, 3, stretch);
  std::copy_n(this->ElasticShear, 3, shear);
}

void vtkChainMailFilter::AddObstacle(vtkImplicitFunction* obstacle)
{
  if (obstacle)
  {
    this->Obstacles.emplace_back(obstacle);
    this->ConstraintTime.Modified();
    this->Modified();
  }
}

void vtkChainMailFilter::RemoveAllObstacles()
{
  this->Obstacles.clear();
  this->ConstraintTime.Modified();
  this->Modified();
}

void vtkChainMailFilter::AddCollider(vtkChainMailFilter* other)
{
  if (other && other != this)
  {
    this->Colliders.push_back(other);
    this->ConstraintTime.Modified();
    this->Modified();
  }
}

int vtkChainMailFilter::GetNumberOfColliders() const
{
  return static_cast<int>(std::count_if(this->Colliders.begin(), this->Colliders.end(),
    [](const vtkWeakPointer<vtkChainMailFilter>& other) { return other != nullptr; }));
}

vtkMTimeType vtkChainMailFilter::GetMTime()
{
  // Like vtkCutter with its implicit function: what the filter refers to is part of it. A
  // collider's moves are read live at the next move; only its rebuilds count here.
  vtkMTimeType t = this->Superclass::GetMTime();
  if (this->TissueTable)
  {
    t = std::max(t, this->TissueTable->GetMTime());
  }
  // Pins edited in place: the input's array behind a reader's output, the caller's mask.
  for (vtkDataArray* pins : { this->AppliedPinnedArray.GetPointer(), this->PinnedMask.Get() })
  {
    if (pins)
    {
      t = std::max(t, pins->GetMTime());
    }
  }
  for (const auto& other : this->Colliders)
  {
    if (other)
    {
      t = std::max(t, other->BuildTime.GetMTime());
    }
  }
  return t;
}

void vtkChainMailFilter::RemoveAllColliders()
{
  this->Colliders.clear();
  this->ConstraintTime.Modified();
  this->Modified();
}

void vtkChainMailFilter::SetWalls(const double bounds[6])
{
  std::copy_n(bounds, 6, this->Walls);
  this->HasWalls = true;
  this->ConstraintTime.Modified();
  this->Modified();
}

void vtkChainMailFilter::RemoveWalls()
{
  this->HasWalls = false;
  this->ConstraintTime.Modified();
  this->Modified();
}

//------------------------------------------------------------------------------
void vtkChainMailFilter::SetLimit(double* member, const char* name, double i, double j, double k)
{
  const double v[3] = { i, j, k };
  // Validate through the lattice's own rule, against the other current limits (with the
  // default elastic range: the current one is clipped to the new limits below).
  vtkChainMailTissueTable::Tissue candidate;
  std::copy_n(this->Compression, 3, candidate.Compression);
  std::copy_n(this->Stretch, 3, candidate.Stretch);
  std::copy_n(this->Shear, 3, candidate.Shear);
  std::copy_n(v, 3,
    member == this->Compression ? candidate.Compression
                                : (member == this->Stretch ? candidate.Stretch : candidate.Shear));
  std::string why;
  if (!vtkChainMailLattice::ValidateLimits(candidate, why))
  {
    vtkErrorMacro("Invalid " << name << ": " << why);
    return;
  }
  if (!std::equal(v, v + 3, member))
  {
    std::copy_n(v, 3, member);
    // The elastic range stays inside the limits, as the lattice keeps it.
    for (int a = 0; a < 3; ++a)
    {
      this->ElasticCompression[a] = std::max(this->ElasticCompression[a], this->Compression[a]);
      this->ElasticStretch[a] = std::min(this->ElasticStretch[a], this->Stretch[a]);
      this->ElasticShear[a] = std::min(this->ElasticShear[a], this->Shear[a]);
    }
    this->Modified();
  }
}

void vtkChainMailFilter::SetCompression(double i, double j, double k)
{
  this->SetLimit(this->Compression, "Compression", i, j, k);
}

void vtkChainMailFilter::SetStretch(double i, double j, double k)
{
  this->SetLimit(this->Stretch, "Stretch", i, j, k);
}

void vtkChainMailFilter::SetShear(double i, double j, double k)
{
  this->SetLimit(this->Shear, "Shear", i, j, k);
}

//------------------------------------------------------------------------------
bool vtkChainMailFilter::ApplyLimits()
{
  double c[3], s[3], h[3];
  this->Lattice->GetLimits(c, s, h);
  double ec[3], es[3], eh[3];
  this->Lattice->GetElasticLimits(ec, es, eh);
  if (std::equal(c, c + 3, this->Compression) && std::equal(s, s + 3, this->Stretch) &&
    std::equal(h, h + 3, this->Shear) && std::equal(ec, ec + 3, this->ElasticCompression) &&
    std::equal(es, es + 3, this->ElasticStretch) && std::equal(eh, eh + 3, this->ElasticShear))
  {
    return true;
  }
  if (this->Lattice->SetLimits(this->Compression, this->Stretch, this->Shear) &&
    this->Lattice->SetElasticLimits(
      this->ElasticCompression, this->ElasticStretch, this->ElasticShear))
  {
    return true;
  }
  // The deformed state breaks the tighter limits: start again from rest.
  vtkWarningMacro("Resetting to the rest shape: " << this->Lattice->GetLastError());
  this->Lattice->Reset();
  if (!this->Lattice->SetLimits(this->Compression, this->Stretch, this->Shear) ||
    !this->Lattice->SetElasticLimits(
      this->ElasticCompression, this->ElasticStretch, this->ElasticShear))
  {
    return this->Fail("The rest shape violates the limits: " + this->Lattice->GetLastError());
  }
  return true;
}

bool vtkChainMailFilter::UpdateLattice(vtkStructuredGrid* input)
{
  this->LastError.clear();
  int dims[3];
  input->GetDimensions(dims);
  const int* built = this->Lattice->GetDimensions();
  vtkDataArray* pins = this->PinnedArrayName && *this->PinnedArrayName
    ? input->GetPointData()->GetArray(this->PinnedArrayName)
    : nullptr;
  const bool rebuild = !this->Lattice->IsInitialized() ||
    RestShapeTime(input, pins) > this->BuildTime || !std::equal(dims, dims + 3, built);
  if (rebuild)
  {
    this->Displacement = nullptr;
    // The limits go in first so that the rest shape is checked against them.
    this->Lattice->ReleaseState();
    vtkDataArray* labels = nullptr;
    vtkDataArray* mask = nullptr;
    if (!this->FindMaterialArrays(input, labels, mask))
    {
      return false;
    }
    if (!this->Lattice->SetLimits(this->Compression, this->Stretch, this->Shear) ||
      !this->Lattice->SetElasticLimits(
        this->ElasticCompression, this->ElasticStretch, this->ElasticShear) ||
      // A grid written by this filter keeps its cuts (and its severed links are not checked).
      !this->Lattice->Initialize(dims, input->GetPoints(), labels, this->TissueTable, mask,
        input->GetPointData()->GetArray(GetSeveredLinksArrayName())))
    {
      return this->Fail("Cannot deform this grid: " + this->Lattice->GetLastError());
    }
    this->AppliedPins.Valid = false; // force pins and constraints to be read
    this->AppliedMaterials = this->MaterialsKey();
    this->AppliedConstraintTime = vtkTimeStamp();
    this->BuildTime.Modified();
    this->ChangeLog.clear();
    this->ChangeTime.Modified();
    this->ChangeLogStart = this->ChangeTime.GetMTime();
  }
  else if (!this->ApplyLimits())
  {
    return false;
  }
  this->Lattice->SetRelaxationRate(this->RelaxationRate);
  if (!this->ApplyMaterials(input) || !this->ApplyPins(input))
  {
    return false;
  }
  return this->ApplyConstraints();
}

bool vtkChainMailFilter::ApplyPins(vtkStructuredGrid* input)
{
  PinSources now;
  now.Valid = true;
  vtkDataArray* array = nullptr;
  if (this->PinnedArrayName && *this->PinnedArrayName)
  {
    array = input->GetPointData()->GetArray(this->PinnedArrayName);
    if (!array)
    {
      return this->Fail(
        std::string("The input has no point-data array named \"") + this->PinnedArrayName + "\".");
    }
    const int type = array->GetDataType();
    if (type == VTK_FLOAT || type == VTK_DOUBLE || array->GetNumberOfComponents() != 1)
    {
      return this->Fail(std::string("The pinned array \"") + this->PinnedArrayName +
        "\" must be an integer array of one component.");
    }
  }
  now.Array = array;
  now.ArrayTime = array ? array->GetMTime() : 0;
  bool anchored = false;
  for (int n = 0; this->TissueTable && n < this->TissueTable->GetNumberOfTissues(); ++n)
  {
    anchored = anchored || this->TissueTable->GetTissue(n).Anchored;
  }
  vtkDataArray* labels = anchored && this->LabelArrayName
    ? input->GetPointData()->GetArray(this->LabelArrayName)
    : nullptr;
  now.Labels = labels;
  now.LabelsTime = labels ? labels->GetMTime() : 0;
  now.TableTime = labels ? this->TissueTable->GetMTime() : 0;
  vtkDataArray* mask = this->PinnedMask;
  now.MaskTime = mask ? mask->GetMTime() : 0;
  now.Materials = this->MaterialsApplied;
  if (now == this->AppliedPins)
  {
    return true; // every move but the first after an edit
  }
  const vtkIdType n = input->GetNumberOfPoints();
  if (mask && (mask->GetNumberOfTuples() != n || mask->GetNumberOfComponents() != 1))
  {
    return this->Fail("The pinned mask has " + std::to_string(mask->GetNumberOfTuples()) +
      " tuples of " + std::to_string(mask->GetNumberOfComponents()) + " components; it needs " +
      std::to_string(n) + " of 1.");
  }
  vtkDataArray* pinned = nullptr;
  if (array && array->GetNumberOfTuples() != n)
  {
    pinned = array; // the lattice says what is wrong with it
  }
  else if (array || labels || mask)
  {
    if (!this->PinUnion)
    {
      this->PinUnion = vtkSmartPointer<vtkUnsignedCharArray>::New();
      this->PinUnion->SetName("Pinned");
    }
    this->PinUnion->SetNumberOfTuples(n);
    unsigned char* out = this->PinUnion->GetPointer(0);
    std::vector<double> anchoredLabels; // only when the sources change, never in a move
    for (int t = 0; labels && t < this->TissueTable->GetNumberOfTissues(); ++t)
    {
      const auto& tissue = this->TissueTable->GetTissue(t);
      if (tissue.Anchored)
      {
        anchoredLabels.push_back(tissue.Label);
      }
    }
    for (vtkIdType id = 0; id < n; ++id)
    {
      bool on =
        (array && array->GetComponent(id, 0) != 0.0) || (mask && mask->GetComponent(id, 0) != 0.0);
      if (!on && labels)
      {
        const double label = labels->GetComponent(id, 0);
        on = std::find(anchoredLabels.begin(), anchoredLabels.end(), label) != anchoredLabels.end();
      }
      out[id] = on ? 1 : 0;
    }
    pinned = this->PinUnion;
  }
  if (!this->Lattice->SetPinned(pinned))
  {
    return this->Fail("Bad pinned array: " + this->Lattice->GetLastError());
  }
  this->AppliedPins = now;
  this->AppliedPinnedArray = array;
  return true;
}

std::string vtkChainMailFilter::MaterialsKey() const
{
  std::ostringstream key;
  key << (this->LabelArrayName ? this->LabelArrayName : "") << '\n'
      << (this->MaskArrayName ? this->MaskArrayName : "") << '\n'
      << this->TissueTable << '\n'
      << (this->TissueTable ? this->TissueTable->GetMTime() : 0);
  return key.str();
}

bool vtkChainMailFilter::FindMaterialArrays(
  vtkStructuredGrid* input, vtkDataArray*& labels, vtkDataArray*& mask)
{
  const char* names[2] = { this->LabelArrayName, this->MaskArrayName };
  vtkDataArray* arrays[2] = { nullptr, nullptr };
  for (int n = 0; n < 2; ++n)
  {
    if (!names[n] || !*names[n])
    {
      continue;
    }
    arrays[n] = input->GetPointData()->GetArray(names[n]);
    if (!arrays[n])
    {
      return this->Fail(
        std::string("The input has no point-data array named \"") + names[n] + "\".");
    }
  }
  const int type = arrays[0] ? arrays[0]->GetDataType() : VTK_INT;
  if (type == VTK_FLOAT || type == VTK_DOUBLE)
  {
    return this->Fail(
      std::string("The label array \"") + names[0] + "\" must be an integer array.");
  }
  if (this->TissueTable && !arrays[0])
  {
    return this->Fail("A tissue table needs LabelArrayName.");
  }
  labels = arrays[0];
  mask = arrays[1];
  return true;
}

bool vtkChainMailFilter::ApplyMaterials(vtkStructuredGrid* input)
{
  const std::string key = this->MaterialsKey();
  if (key == this->AppliedMaterials)
  {
    return true;
  }
  vtkDataArray* labels = nullptr;
  vtkDataArray* mask = nullptr;
  if (!this->FindMaterialArrays(input, labels, mask))
  {
    return false;
  }
  if (!this->Lattice->SetMaterials(labels, this->TissueTable, mask))
  {
    return this->Fail("Bad tissue labels: " + this->Lattice->GetLastError());
  }
  this->AppliedMaterials = key;
  ++this->MaterialsApplied;
  return true;
}

bool vtkChainMailFilter::ApplyConstraints()
{
  if (this->AppliedConstraintTime > this->ConstraintTime)
  {
    return true;
  }
  this->Lattice->RemoveAllConstraints();
  for (vtkImplicitFunction* obstacle : this->Obstacles)
  {
    if (!this->Lattice->AddObstacle(obstacle))
    {
      return this->Fail("Bad obstacle: " + this->Lattice->GetLastError());
    }
  }
  if (this->HasWalls && !this->Lattice->SetWalls(this->Walls))
  {
    return this->Fail("Bad walls: " + this->Lattice->GetLastError());
  }
  bool complete = true;
  for (const auto& other : this->Colliders)
  {
    // The other object's lattice as it stands; one not built yet is added once it is.
    if (!other)
    {
      continue;
    }
    if (!other->GetLattice()->IsInitialized())
    {
      complete = false;
      continue;
    }
    if (!this->Lattice->AddCollider(other->GetLattice()))
    {
      return this->Fail("Bad collider: " + this->Lattice->GetLastError());
    }
  }
  this->CollidersPending = !complete;
  if (complete)
  {
    this->AppliedConstraintTime.Modified();
  }
  return true;
}

bool vtkChainMailFilter::RefreshColliders()
{
  // A deleted collider's lattice is gone with it: the lattice must forget it before it
  // moves or relaxes again.
  const size_t before = this->Colliders.size();
  this->Colliders.erase(
    std::remove(this->Colliders.begin(), this->Colliders.end(), nullptr), this->Colliders.end());
  bool stale = this->Colliders.size() != before || this->CollidersPending;
  for (const auto& other : this->Colliders)
  {
    stale = stale || other->BuildTime > this->AppliedConstraintTime;
  }
  if (!stale)
  {
    return true;
  }
  this->ConstraintTime.Modified();
  return this->ApplyConstraints();
}

void vtkChainMailFilter::RecordChange()
{
  ChangeRecord r;
  this->Lattice->GetDisplacementRegion(r.Extent);
  if (r.Extent[0] > r.Extent[1] || r.Extent[2] > r.Extent[3] || r.Extent[4] > r.Extent[5])
  {
    return;
  }
  this->ChangeTime.Modified();
  r.Time = this->ChangeTime.GetMTime();
  // Bounded: the two oldest merge into one (a larger extent, never a missed element).
  if (this->ChangeLog.size() >= 64)
  {
    ChangeRecord& a = this->ChangeLog[0];
    const ChangeRecord& b = this->ChangeLog[1];
    for (int c = 0; c < 3; ++c)
    {
      a.Extent[2 * c] = std::min(a.Extent[2 * c], b.Extent[2 * c]);
      a.Extent[2 * c + 1] = std::max(a.Extent[2 * c + 1], b.Extent[2 * c + 1]);
    }
    a.Time = b.Time;
    this->ChangeLog.erase(this->ChangeLog.begin() + 1);
  }
  this->ChangeLog.push_back(r);
}

bool vtkChainMailFilter::GetChangedExtent(vtkMTimeType since, int extent[6]) const
{
  for (int c = 0; c < 3; ++c)
  {
    extent[2 * c] = 0;
    extent[2 * c + 1] = -1;
  }
  if (since == 0 || since < this->ChangeLogStart || !this->Lattice->IsInitialized())
  {
    return false;
  }
  auto add = [extent](const int e[6])
  {
    if (e[0] > e[1] || e[2] > e[3] || e[4] > e[5])
    {
      return;
    }
    const bool empty = extent[0] > extent[1];
    for (int c = 0; c < 3; ++c)
    {
      extent[2 * c] = empty ? e[2 * c] : std::min(extent[2 * c], e[2 * c]);
      extent[2 * c + 1] = empty ? e[2 * c + 1] : std::max(extent[2 * c + 1], e[2 * c + 1]);
    }
  };
  for (const ChangeRecord& r : this->ChangeLog)
  {
    if (r.Time > since)
    {
      add(r.Extent);
    }
  }
  // Changes made on the lattice itself and not yet logged (SetState before an Update).
  int pending[6];
  this->Lattice->GetDisplacementRegion(pending);
  add(pending);
  return true;
}

vtkChainMailFilter* vtkChainMailFilter::FindSource(vtkAlgorithm* consumer, vtkPointSet* grid)
{
  vtkAlgorithm* a = consumer;
  for (int depth = 0; a && grid && depth < 16; ++depth)
  {
    if (a->GetNumberOfInputPorts() < 1 || a->GetNumberOfInputConnections(0) < 1)
    {
      return nullptr;
    }
    a = a->GetInputAlgorithm(0, 0);
    if (vtkChainMailFilter* filter = vtkChainMailFilter::SafeDownCast(a))
    {
      return grid->GetPoints() && grid->GetPoints() == filter->Lattice->GetPoints() ? filter
                                                                                    : nullptr;
    }
  }
  return nullptr;
}

void vtkChainMailFilter::SyncDisplacement(bool full)
{
  this->RecordChange();
  vtkPoints* state = this->Lattice->GetPoints();
  if (!state || !this->ComputeDisplacement)
  {
    this->Displacement = nullptr; // computed in full once asked for again
    return;
  }
  if (!this->Displacement)
  {
    this->Displacement.TakeReference(state->GetData()->NewInstance());
    this->Displacement->SetName("Displacement");
    this->Displacement->SetNumberOfComponents(3);
    this->Displacement->SetNumberOfTuples(state->GetNumberOfPoints());
    full = true;
  }
  this->Lattice->UpdateDisplacement(this->Displacement, full);
}

//------------------------------------------------------------------------------
int vtkChainMailFilter::RequestUpdateExtent(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector*)
{
  // The object deforms as a whole: whatever downstream asks for, read all of it.
  vtkInformation* inInfo = inputVector[0]->GetInformationObject(0);
  if (!inInfo)
  {
    return 1;
  }
  if (inInfo->Has(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()))
  {
    int whole[6];
    inInfo->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), whole);
    inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(), whole, 6);
  }
  inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER(), 0);
  inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES(), 1);
  inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_GHOST_LEVELS(), 0);
  return 1;
}

int vtkChainMailFilter::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkStructuredGrid* input = vtkStructuredGrid::GetData(inputVector[0]);
  vtkStructuredGrid* output = vtkStructuredGrid::GetData(outputVector);
  if (!input || !output)
  {
    return 0;
  }
  output->Initialize();
  if (input->GetNumberOfPoints() == 0)
  {
    this->Fail("The input grid has no points.");
    return 1;
  }

  this->UpdateProgress(0.0);
  if (!this->UpdateLattice(input))
  {
    this->Lattice->ReleaseState();
    return 1;
  }
  if (this->GetAbortExecute())
  {
    return 1;
  }
  this->UpdateProgress(0.5);

  // Moves wrote their displacement already; a rebuild or a reset writes it here.
  this->SyncDisplacement(false);

  output->SetDimensions(input->GetDimensions());
  output->SetPoints(this->Lattice->GetPoints());
  output->GetPointData()->PassData(input->GetPointData());
  if (this->Displacement)
  {
    output->GetPointData()->AddArray(this->Displacement);
  }
  this->AddCutArrays(output);
  output->GetCellData()->PassData(input->GetCellData());
  output->GetFieldData()->PassData(input->GetFieldData());
  vtkNew<vtkStringArray> names;
  names->SetName(GetArrayNamesFieldName());
  names->InsertNextValue(this->LabelArrayName ? this->LabelArrayName : "");
  names->InsertNextValue(this->MaskArrayName ? this->MaskArrayName : "");
  output->GetFieldData()->AddArray(names);
  this->UpdateProgress(1.0);
  return 1;
}

//------------------------------------------------------------------------------
double vtkChainMailFilter::MoveElement(int i, int j, int k, const double target[3])
{
  this->Update();
  if (!this->Lattice->IsInitialized())
  {
    if (this->LastError.empty())
    {
      this->Fail("MoveElement: the filter has no usable input grid.");
    }
    return -1.0;
  }
  if (!this->RefreshColliders())
  {
    return -1.0;
  }
  const double fraction = this->Lattice->Move(i, j, k, target);
  if (fraction < 0.0)
  {
    this->Fail("MoveElement: " + this->Lattice->GetLastError());
  }
  else
  {
    this->LastError.clear();
    if (this->Lattice->GetLastMovedCount() > 0)
    {
      this->SyncDisplacement(false);
      this->Modified();
    }
  }
  return fraction;
}

double vtkChainMailFilter::MoveElement(int i, int j, int k, double x, double y, double z)
{
  const double target[3] = { x, y, z };
  return this->MoveElement(i, j, k, target);
}

vtkIdType vtkChainMailFilter::ApplyMoves(
  vtkIntArray* indices, vtkDataArray* targets, vtkDoubleArray* fractions)
{
  if (!indices || !targets || indices->GetNumberOfComponents() != 3 ||
    targets->GetNumberOfComponents() != 3 ||
    indices->GetNumberOfTuples() != targets->GetNumberOfTuples())
  {
    vtkErrorMacro("ApplyMoves needs two 3-component arrays with one tuple per move.");
    return 0;
  }
  const vtkIdType n = indices->GetNumberOfTuples();
  if (fractions)
  {
    fractions->SetNumberOfComponents(1);
    fractions->SetNumberOfTuples(0);
  }
  this->SetAbortExecute(0);
  vtkIdType applied = 0;
  for (; applied < n && !this->GetAbortExecute(); ++applied)
  {
    const int* ijk = indices->GetPointer(3 * applied);
    double target[3];
    targets->GetTuple(applied, target);
    const double f = this->MoveElement(ijk[0], ijk[1], ijk[2], target);
    if (f < 0.0)
    {
      break;
    }
    if (fractions)
    {
      fractions->InsertNextValue(f);
    }
    this->UpdateProgress(static_cast<double>(applied + 1) / n);
  }
  return applied;
}

int vtkChainMailFilter::Relax(int maxSweeps, double tolerance, int i, int j, int k)
{
  this->Update();
  if (!this->Lattice->IsInitialized())
  {
    if (this->LastError.empty())
    {
      this->Fail("Relax: the filter has no usable input grid.");
    }
    return -1;
  }
  const int* d = this->Lattice->GetDimensions();
  const bool hold = i >= 0 || j >= 0 || k >= 0;
  if (hold && (i < 0 || j < 0 || k < 0 || i >= d[0] || j >= d[1] || k >= d[2]))
  {
    this->Fail("Relax: the held element is outside the lattice.");
    return -1;
  }
  if (!this->RefreshColliders())
  {
    return -1;
  }
  this->LastError.clear();
  const int sweeps =
    this->Lattice->Relax(maxSweeps, tolerance, hold ? this->Lattice->ElementId(i, j, k) : -1);
  if (sweeps > 0)
  {
    this->SyncDisplacement(false);
    this->Modified();
  }
  return sweeps;
}

double vtkChainMailFilter::GetEnergy()
{
  this->Update();
  return this->Lattice->GetEnergy();
}

void vtkChainMailFilter::Reset()
{
  if (this->Lattice->IsInitialized())
  {
    this->Lattice->Reset();
    this->SyncDisplacement(false);
    this->Modified();
  }
}

vtkIdType vtkChainMailFilter::Cut(
  const double a0[3], const double b0[3], const double a1[3], const double b1[3])
{
  this->Update();
  if (!this->Lattice->IsInitialized())
  {
    if (this->LastError.empty())
    {
      this->Fail("Cut: the filter has no usable input grid.");
    }
    return 0;
  }
  const vtkIdType count = this->Lattice->Cut(a0, b0, a1, b1);
  if (!this->Lattice->GetLastError().empty())
  {
    this->Fail("Cut: " + this->Lattice->GetLastError());
    return 0;
  }
  this->LastError.clear();
  if (count > 0)
  {
    this->Modified();
  }
  return count;
}

void vtkChainMailFilter::AddCutArrays(vtkStructuredGrid* output)
{
  vtkPointData* pd = output->GetPointData();
  pd->RemoveArray(GetSeveredLinksArrayName()); // the input's, if any: the lattice's is current
  pd->RemoveArray(GetComponentIdArrayName());
  // Always there (issue 13), cut or not, so a pipeline or file need not guess: 5 bytes a
  // point, filled only when the lattice is built or its cuts change, never per move.
  const vtkMTimeType t = this->Lattice->GetSeveredTime();
  if (!this->SeveredArray || t != this->CutArraysTime)
  {
    // Only when the cuts changed: components follow the links, never the moves. The arrays
    // are refilled in place (as Displacement is): new pages cost more than the fill.
    if (!this->SeveredArray)
    {
      this->SeveredArray = vtkSmartPointer<vtkUnsignedCharArray>::New();
      this->SeveredArray->SetName(GetSeveredLinksArrayName());
      this->ComponentIds = vtkSmartPointer<vtkIntArray>::New();
      this->ComponentIds->SetName(GetComponentIdArrayName());
    }
    this->Lattice->GetSeveredLinks(this->SeveredArray);
    this->NumberOfComponents = this->Lattice->ComputeComponents(this->ComponentIds);
    this->SeveredArray->Modified();
    this->ComponentIds->Modified();
    this->CutArraysTime = t;
  }
  pd->AddArray(this->SeveredArray);
  pd->AddArray(this->ComponentIds);
}

vtkIdType vtkChainMailFilter::GetLastMovedCount() const
{
  return this->Lattice->GetLastMovedCount();
}

//------------------------------------------------------------------------------
void vtkChainMailFilter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "ChangeTime: " << this->GetChangeTime() << " (" << this->ChangeLog.size()
     << " logged changes)\n";
  os << indent << "Compression: " << this->Compression[0] << " " << this->Compression[1] << " "
     << this->Compression[2] << "\n";
  os << indent << "Stretch: " << this->Stretch[0] << " " << this->Stretch[1] << " "
     << this->Stretch[2] << "\n";
  os << indent << "Shear: " << this->Shear[0] << " " << this->Shear[1] << " " << this->Shear[2]
     << "\n";
  os << indent << "ComputeDisplacement: " << this->ComputeDisplacement << "\n";
  os << indent << "PinnedArrayName: " << (this->PinnedArrayName ? this->PinnedArrayName : "(none)")
     << "\n";
  os << indent << "LabelArrayName: " << (this->LabelArrayName ? this->LabelArrayName : "(none)")
     << "\n";
  os << indent << "MaskArrayName: " << (this->MaskArrayName ? this->MaskArrayName : "(none)")
     << "\n";
  os << indent << "PinnedMask: " << this->PinnedMask.Get() << "\n";
  os << indent << "NumberOfPinned: " << this->GetNumberOfPinned() << "\n";
  os << indent << "TissueTable: " << this->TissueTable << "\n";
  os << indent << "RelaxationRate: " << this->RelaxationRate << "\n";
  os << indent << "NumberOfObstacles: " << this->Obstacles.size() << "\n";
  os << indent << "NumberOfColliders: " << this->GetNumberOfColliders() << "\n";
  os << indent << "NumberOfComponents: " << this->NumberOfComponents << "\n";
  os << indent << "Walls: " << (this->HasWalls ? "" : "(none)");
  if (this->HasWalls)
  {
    for (double w : this->Walls)
    {
      os << w << " ";
    }
  }
  os << "\n";
  os << indent << "Lattice:\n";
  this->Lattice->PrintSelf(os, indent.GetNextIndent());
}
