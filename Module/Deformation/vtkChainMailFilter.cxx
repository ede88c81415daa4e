#include "vtkChainMailFilter.h"

#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkStructuredGrid.h"

#include <algorithm>

vtkStandardNewMacro(vtkChainMailFilter);

//------------------------------------------------------------------------------
vtkChainMailFilter::vtkChainMailFilter() = default;

vtkChainMailFilter::~vtkChainMailFilter()
{
  this->SetPinnedArrayName(nullptr);
}

//------------------------------------------------------------------------------
void vtkChainMailFilter::SetLimit(double* member, const char* name, double i, double j, double k)
{
  const double v[3] = { i, j, k };
  // Validate through the lattice's own rule, against the other current limits.
  double c[3], s[3], h[3];
  std::copy_n(this->Compression, 3, c);
  std::copy_n(this->Stretch, 3, s);
  std::copy_n(this->Shear, 3, h);
  double* candidate = member == this->Compression ? c : (member == this->Stretch ? s : h);
  std::copy_n(v, 3, candidate);
  vtkNew<vtkChainMailLattice> check;
  if (!check->SetLimits(c, s, h))
  {
    vtkErrorMacro("Invalid " << name << ": " << check->GetLastError());
    return;
  }
  if (!std::equal(v, v + 3, member))
  {
    std::copy_n(v, 3, member);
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
  if (std::equal(c, c + 3, this->Compression) && std::equal(s, s + 3, this->Stretch) &&
    std::equal(h, h + 3, this->Shear))
  {
    return true;
  }
  if (this->Lattice->SetLimits(this->Compression, this->Stretch, this->Shear))
  {
    return true;
  }
  // The deformed state breaks the tighter limits: start again from rest.
  vtkWarningMacro("Resetting to the rest shape: " << this->Lattice->GetLastError());
  this->Lattice->Reset();
  if (!this->Lattice->SetLimits(this->Compression, this->Stretch, this->Shear))
  {
    vtkErrorMacro("The rest shape violates the limits: " << this->Lattice->GetLastError());
    return false;
  }
  return true;
}

bool vtkChainMailFilter::UpdateLattice(vtkStructuredGrid* input)
{
  const std::string pinnedName = this->PinnedArrayName ? this->PinnedArrayName : "";
  int dims[3];
  input->GetDimensions(dims);
  const int* built = this->Lattice->GetDimensions();
  const bool rebuild = !this->Lattice->IsInitialized() || input->GetMTime() > this->BuildTime ||
    !std::equal(dims, dims + 3, built);
  if (rebuild)
  {
    this->Displacement = nullptr;
    // The limits go in first so that the rest shape is checked against them.
    this->Lattice->ReleaseState();
    if (!this->Lattice->SetLimits(this->Compression, this->Stretch, this->Shear) ||
      !this->Lattice->Initialize(dims, input->GetPoints()))
    {
      vtkErrorMacro("Cannot deform this grid: " << this->Lattice->GetLastError());
      return false;
    }
    this->AppliedPinnedName = "\x01"; // force the pins to be read
    this->BuildTime.Modified();
  }
  else if (!this->ApplyLimits())
  {
    return false;
  }

  if (pinnedName != this->AppliedPinnedName)
  {
    vtkDataArray* mask = nullptr;
    if (!pinnedName.empty())
    {
      mask = input->GetPointData()->GetArray(pinnedName.c_str());
      if (!mask)
      {
        vtkErrorMacro("The input has no point-data array named \"" << pinnedName << "\".");
        return false;
      }
      const int type = mask->GetDataType();
      if (type == VTK_FLOAT || type == VTK_DOUBLE || mask->GetNumberOfComponents() != 1)
      {
        vtkErrorMacro("The pinned array \"" << pinnedName
                                            << "\" must be an integer array of one component.");
        return false;
      }
    }
    if (!this->Lattice->SetPinned(mask))
    {
      vtkErrorMacro("Bad pinned array: " << this->Lattice->GetLastError());
      return false;
    }
    this->AppliedPinnedName = pinnedName;
  }
  return true;
}

//------------------------------------------------------------------------------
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
    vtkErrorMacro("The input grid has no points.");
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

  vtkPoints* state = this->Lattice->GetPoints();
  const bool full = !this->Displacement;
  if (full)
  {
    this->Displacement.TakeReference(state->GetData()->NewInstance());
    this->Displacement->SetName("Displacement");
    this->Displacement->SetNumberOfComponents(3);
    this->Displacement->SetNumberOfTuples(state->GetNumberOfPoints());
  }
  this->Lattice->UpdateDisplacement(this->Displacement, full);

  output->SetDimensions(input->GetDimensions());
  output->SetPoints(state);
  output->GetPointData()->PassData(input->GetPointData());
  output->GetPointData()->AddArray(this->Displacement);
  output->GetCellData()->PassData(input->GetCellData());
  output->GetFieldData()->PassData(input->GetFieldData());
  this->UpdateProgress(1.0);
  return 1;
}

//------------------------------------------------------------------------------
double vtkChainMailFilter::MoveElement(int i, int j, int k, const double target[3])
{
  this->Update();
  if (!this->Lattice->IsInitialized())
  {
    vtkErrorMacro("MoveElement: the filter has no usable input grid.");
    return -1.0;
  }
  const double fraction = this->Lattice->Move(i, j, k, target);
  if (fraction < 0.0)
  {
    vtkErrorMacro("MoveElement: " << this->Lattice->GetLastError());
  }
  else if (this->Lattice->GetLastMovedCount() > 0)
  {
    this->Modified();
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

void vtkChainMailFilter::Reset()
{
  if (this->Lattice->IsInitialized())
  {
    this->Lattice->Reset();
    this->Modified();
  }
}

vtkIdType vtkChainMailFilter::GetLastMovedCount() const
{
  return this->Lattice->GetLastMovedCount();
}

//------------------------------------------------------------------------------
void vtkChainMailFilter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Compression: " << this->Compression[0] << " " << this->Compression[1] << " "
     << this->Compression[2] << "\n";
  os << indent << "Stretch: " << this->Stretch[0] << " " << this->Stretch[1] << " "
     << this->Stretch[2] << "\n";
  os << indent << "Shear: " << this->Shear[0] << " " << this->Shear[1] << " " << this->Shear[2]
     << "\n";
  os << indent << "PinnedArrayName: " << (this->PinnedArrayName ? this->PinnedArrayName : "(none)")
     << "\n";
  os << indent << "Lattice:\n";
  this->Lattice->PrintSelf(os, indent.GetNextIndent());
}
