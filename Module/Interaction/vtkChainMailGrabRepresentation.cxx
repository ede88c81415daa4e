#include "vtkChainMailGrabRepresentation.h"

#include "vtkActor.h"
#include "vtkCellArray.h"
#include "vtkCellPicker.h"
#include "vtkChainMailFilter.h"
#include "vtkChainMailLattice.h"
#include "vtkDataSet.h"
#include "vtkIdTypeArray.h"
#include "vtkInteractorObserver.h"
#include "vtkObjectFactory.h"
#include "vtkPickingManager.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkPolyDataMapper.h"
#include "vtkPropCollection.h"
#include "vtkProperty.h"
#include "vtkRenderer.h"
#include "vtkSphereSource.h"
#include "vtkUnsignedCharArray.h"

#include <algorithm>
#include <cmath>

vtkStandardNewMacro(vtkChainMailGrabRepresentation);
vtkCxxSetObjectMacro(vtkChainMailGrabRepresentation, ChainMailFilter, vtkChainMailFilter);

//------------------------------------------------------------------------------
vtkChainMailGrabRepresentation::vtkChainMailGrabRepresentation()
{
  this->InteractionState = Outside;
  this->Picker->PickFromListOn();
  this->Picker->SetTolerance(0.005);

  this->Sphere->SetThetaResolution(16);
  this->Sphere->SetPhiResolution(12);
  this->SphereMapper->SetInputConnection(this->Sphere->GetOutputPort());
  this->SphereActor->SetMapper(this->SphereMapper);
  this->SphereActor->VisibilityOff();
  this->SphereActor->PickableOff();

  this->HoverProperty = vtkProperty::New();
  this->HoverProperty->SetColor(1.0, 0.9, 0.1);
  this->GrabProperty = vtkProperty::New();
  this->GrabProperty->SetColor(1.0, 0.15, 0.15);
  this->PinnedProperty = vtkProperty::New();
  this->PinnedProperty->SetColor(0.1, 0.3, 1.0);
  this->PinnedProperty->SetPointSize(7);
  this->PinnedProperty->LightingOff();
  this->SphereActor->SetProperty(this->HoverProperty);

  this->PinnedMapper->SetInputData(this->Pinned);
  this->PinnedActor->SetMapper(this->PinnedMapper);
  this->PinnedActor->SetProperty(this->PinnedProperty);
  this->PinnedActor->PickableOff();
}

vtkChainMailGrabRepresentation::~vtkChainMailGrabRepresentation()
{
  this->SetChainMailFilter(nullptr);
  this->SetPickActor(nullptr);
  this->HoverProperty->Delete();
  this->GrabProperty->Delete();
  this->PinnedProperty->Delete();
}

void vtkChainMailGrabRepresentation::SetPickActor(vtkActor* actor)
{
  if (actor == this->PickActor)
  {
    return;
  }
  if (this->PickActor)
  {
    this->PickActor->UnRegister(this);
  }
  this->PickActor = actor;
  if (actor)
  {
    actor->Register(this);
  }
  this->Picker->InitializePickList();
  if (actor)
  {
    this->Picker->AddPickList(actor);
  }
  this->Modified();
}

void vtkChainMailGrabRepresentation::SetPickTolerance(double tolerance)
{
  this->Picker->SetTolerance(tolerance);
  this->Modified();
}

double vtkChainMailGrabRepresentation::GetPickTolerance()
{
  return this->Picker->GetTolerance();
}

void vtkChainMailGrabRepresentation::SetConstrained(bool constrained)
{
  if (!constrained)
  {
    this->ConstraintAxis = -1;
  }
  if (constrained != this->Constrained)
  {
    this->Constrained = constrained;
    this->Modified();
  }
}

void vtkChainMailGrabRepresentation::RegisterPickers()
{
  if (vtkPickingManager* pm = this->GetPickingManager())
  {
    pm->AddPicker(this->Picker, this);
  }
}

//------------------------------------------------------------------------------
bool vtkChainMailGrabRepresentation::ElementPosition(vtkIdType id, double x[3])
{
  if (!this->ChainMailFilter || id < 0)
  {
    return false;
  }
  vtkChainMailLattice* lattice = this->ChainMailFilter->GetLattice();
  if (!lattice->IsInitialized() || id >= lattice->GetNumberOfElements())
  {
    return false;
  }
  lattice->GetPoints()->GetPoint(id, x);
  return true;
}

void vtkChainMailGrabRepresentation::ElementIjk(vtkIdType id, int ijk[3])
{
  const int* d = this->ChainMailFilter->GetLattice()->GetDimensions();
  ijk[0] = static_cast<int>(id % d[0]);
  ijk[1] = static_cast<int>((id / d[0]) % d[1]);
  ijk[2] = static_cast<int>(id / (static_cast<vtkIdType>(d[0]) * d[1]));
}

vtkIdType vtkChainMailGrabRepresentation::PickElement(int X, int Y)
{
  if (!this->Renderer || !this->PickActor || !this->ChainMailFilter)
  {
    return -1;
  }
  if (!this->GetAssemblyPath(X, Y, 0.0, this->Picker))
  {
    return -1;
  }
  vtkDataSet* data = this->Picker->GetDataSet();
  const vtkIdType point = this->Picker->GetPointId();
  if (!data || point < 0 || point >= data->GetNumberOfPoints())
  {
    return -1;
  }
  auto* ids = vtkIdTypeArray::SafeDownCast(data->GetPointData()->GetArray("ElementId"));
  // Without ids the picked geometry is not a ChainMail rendering: no element.
  if (!ids)
  {
    return -1;
  }
  const vtkIdType element = ids->GetValue(point);
  vtkChainMailLattice* lattice = this->ChainMailFilter->GetLattice();
  if (!lattice->IsInitialized() || element < 0 || element >= lattice->GetNumberOfElements() ||
    !lattice->IsElement(element))
  {
    return -1;
  }
  return element;
}

//------------------------------------------------------------------------------
int vtkChainMailGrabRepresentation::ComputeInteractionState(int X, int Y, int)
{
  if (this->GrabbedElement >= 0)
  {
    this->InteractionState = Grabbing;
    return this->InteractionState;
  }
  const vtkIdType hovered = this->PickElement(X, Y);
  if (hovered != this->HoveredElement)
  {
    this->HoveredElement = hovered;
    this->Modified();
  }
  this->InteractionState = hovered >= 0 ? OverElement : Outside;
  this->BuildRepresentation();
  return this->InteractionState;
}

void vtkChainMailGrabRepresentation::StartWidgetInteraction(double e[2])
{
  if (this->HoveredElement < 0)
  {
    this->HoveredElement =
      this->PickElement(static_cast<int>(std::lround(e[0])), static_cast<int>(std::lround(e[1])));
  }
  if (this->HoveredElement < 0 || !this->Renderer ||
    !this->ElementPosition(this->HoveredElement, this->StartElement))
  {
    return;
  }
  this->GrabbedElement = this->HoveredElement;
  this->LastGrabbedElement = this->GrabbedElement;
  double display[3];
  vtkInteractorObserver::ComputeWorldToDisplay(
    this->Renderer, this->StartElement[0], this->StartElement[1], this->StartElement[2], display);
  this->Depth = display[2];
  double world[4];
  vtkInteractorObserver::ComputeDisplayToWorld(this->Renderer, e[0], e[1], this->Depth, world);
  std::copy_n(world, 3, this->StartWorld);
  std::copy_n(this->StartElement, 3, this->LastTarget);
  this->ConstraintAxis = -1;
  this->InteractionState = Grabbing;
  this->BuildRepresentation();
}

void vtkChainMailGrabRepresentation::WidgetInteraction(double e[2])
{
  if (this->GrabbedElement < 0 || !this->Renderer)
  {
    return;
  }
  double world[4];
  vtkInteractorObserver::ComputeDisplayToWorld(this->Renderer, e[0], e[1], this->Depth, world);
  double delta[3];
  for (int c = 0; c < 3; ++c)
  {
    delta[c] = world[c] - this->StartWorld[c];
  }
  if (this->Constrained)
  {
    if (this->ConstraintAxis < 0 && (delta[0] != 0.0 || delta[1] != 0.0 || delta[2] != 0.0))
    {
      int axis = 0;
      for (int c = 1; c < 3; ++c)
      {
        if (std::abs(delta[c]) > std::abs(delta[axis]))
        {
          axis = c;
        }
      }
      this->ConstraintAxis = axis;
    }
    for (int c = 0; c < 3; ++c)
    {
      if (c != this->ConstraintAxis)
      {
        delta[c] = 0.0;
      }
    }
  }
  double target[3];
  for (int c = 0; c < 3; ++c)
  {
    target[c] = this->StartElement[c] + delta[c];
  }
  int ijk[3];
  this->ElementIjk(this->GrabbedElement, ijk);
  this->LastFraction = this->MoveGrabbedElement(ijk, target);
  std::copy_n(target, 3, this->LastTarget);
  ++this->NumberOfMoves;
  this->BuildRepresentation();
}

double vtkChainMailGrabRepresentation::MoveGrabbedElement(const int ijk[3], const double target[3])
{
  return this->ChainMailFilter->MoveElement(ijk[0], ijk[1], ijk[2], target);
}

void vtkChainMailGrabRepresentation::EndWidgetInteraction(double*)
{
  if (this->GrabbedElement >= 0)
  {
    this->HoveredElement = this->GrabbedElement;
  }
  this->GrabbedElement = -1;
  this->ConstraintAxis = -1;
  this->InteractionState = this->HoveredElement >= 0 ? OverElement : Outside;
  this->BuildRepresentation();
}

//------------------------------------------------------------------------------
int vtkChainMailGrabRepresentation::ToggleHoveredPin()
{
  if (!this->ChainMailFilter || this->HoveredElement < 0)
  {
    return -1;
  }
  vtkChainMailLattice* lattice = this->ChainMailFilter->GetLattice();
  if (!lattice->IsInitialized())
  {
    this->ChainMailFilter->Update();
  }
  const vtkIdType n = lattice->IsInitialized() ? lattice->GetNumberOfElements() : 0;
  const vtkIdType id = this->HoveredElement;
  if (id >= n || !lattice->IsElement(id))
  {
    return -1;
  }
  vtkNew<vtkUnsignedCharArray> pins;
  pins->SetNumberOfValues(n);
  for (vtkIdType e = 0; e < n; ++e)
  {
    pins->SetValue(e, lattice->IsPinned(e) ? 1 : 0);
  }
  const int pinned = lattice->IsPinned(id) ? 0 : 1;
  pins->SetValue(id, static_cast<unsigned char>(pinned));
  if (!lattice->SetPinned(pins))
  {
    vtkErrorMacro("Cannot pin: " << lattice->GetLastError());
    return -1;
  }
  this->PinnedMarkerTime = 0;
  this->BuildRepresentation();
  return pinned;
}

void vtkChainMailGrabRepresentation::UpdatePinnedMarkers()
{
  vtkChainMailLattice* lattice =
    this->ChainMailFilter ? this->ChainMailFilter->GetLattice() : nullptr;
  const bool ready = lattice && lattice->IsInitialized();
  const vtkMTimeType time = ready ? lattice->GetPinnedTime() : 0;
  if (time == this->PinnedMarkerTime)
  {
    return;
  }
  this->PinnedMarkerTime = time;
  const vtkIdType count = ready ? lattice->GetNumberOfPinned() : 0;
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> verts;
  if (count > 0)
  {
    vtkPoints* state = lattice->GetPoints();
    const vtkIdType n = lattice->GetNumberOfElements();
    for (vtkIdType e = 0; e < n; ++e)
    {
      if (lattice->IsPinned(e))
      {
        verts->InsertNextCell(1);
        verts->InsertCellPoint(points->InsertNextPoint(state->GetPoint(e)));
      }
    }
  }
  this->Pinned->SetPoints(points);
  this->Pinned->SetVerts(verts);
}

void vtkChainMailGrabRepresentation::BuildRepresentation()
{
  const vtkIdType shown = this->GrabbedElement >= 0 ? this->GrabbedElement : this->HoveredElement;
  double x[3];
  if (shown >= 0 && this->ElementPosition(shown, x))
  {
    double radius = this->HighlightRadius;
    if (radius <= 0.0)
    {
      vtkChainMailLattice* lattice = this->ChainMailFilter->GetLattice();
      double sum = 0.0;
      int axes = 0;
      for (int a = 0; a < 3; ++a)
      {
        if (lattice->GetRestLength(a) > 0.0)
        {
          sum += lattice->GetRestLength(a);
          ++axes;
        }
      }
      radius = 0.6 * (axes ? sum / axes : 1.0);
    }
    this->Sphere->SetCenter(x);
    this->Sphere->SetRadius(radius);
    this->SphereActor->SetProperty(
      this->GrabbedElement >= 0 ? this->GrabProperty : this->HoverProperty);
    this->SphereActor->VisibilityOn();
  }
  else
  {
    this->SphereActor->VisibilityOff();
  }
  this->UpdatePinnedMarkers();
  this->BuildTime.Modified();
}

void vtkChainMailGrabRepresentation::PlaceWidget(double bounds[6])
{
  // The object itself is the widget: nothing to place; keep the bounds for reference.
  std::copy_n(bounds, 6, this->InitialBounds);
  this->PlaceFactor = 1.0;
}

//------------------------------------------------------------------------------
void vtkChainMailGrabRepresentation::GetActors(vtkPropCollection* pc)
{
  pc->AddItem(this->SphereActor);
  pc->AddItem(this->PinnedActor);
}

void vtkChainMailGrabRepresentation::ReleaseGraphicsResources(vtkWindow* w)
{
  this->SphereActor->ReleaseGraphicsResources(w);
  this->PinnedActor->ReleaseGraphicsResources(w);
}

int vtkChainMailGrabRepresentation::RenderOpaqueGeometry(vtkViewport* viewport)
{
  int count = 0;
  if (this->SphereActor->GetVisibility())
  {
    count += this->SphereActor->RenderOpaqueGeometry(viewport);
  }
  if (this->Pinned->GetNumberOfPoints() > 0)
  {
    count += this->PinnedActor->RenderOpaqueGeometry(viewport);
  }
  return count;
}

int vtkChainMailGrabRepresentation::RenderTranslucentPolygonalGeometry(vtkViewport*)
{
  return 0;
}

vtkTypeBool vtkChainMailGrabRepresentation::HasTranslucentPolygonalGeometry()
{
  return 0;
}

//------------------------------------------------------------------------------
void vtkChainMailGrabRepresentation::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "ChainMailFilter: " << this->ChainMailFilter << "\n";
  os << indent << "PickActor: " << this->PickActor << "\n";
  os << indent << "HighlightRadius: " << this->HighlightRadius << "\n";
  os << indent << "PickTolerance: " << this->Picker->GetTolerance() << "\n";
  os << indent << "Constrained: " << this->Constrained << "\n";
  os << indent << "ConstraintAxis: " << this->ConstraintAxis << "\n";
  os << indent << "HoveredElement: " << this->HoveredElement << "\n";
  os << indent << "GrabbedElement: " << this->GrabbedElement << "\n";
  os << indent << "LastFraction: " << this->LastFraction << "\n";
  os << indent << "NumberOfMoves: " << this->NumberOfMoves << "\n";
}
