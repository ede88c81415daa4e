#include "ChainMailSessionGrabRepresentation.h"

#include "vtkChainMailFilter.h"
#include "vtkChainMailSession.h"
#include "vtkInteractorObserver.h"
#include "vtkObjectFactory.h"
#include "vtkRenderer.h"

#include <algorithm>
#include <cmath>

vtkStandardNewMacro(ChainMailSessionGrabRepresentation);

bool ChainMailSessionGrabRepresentation::ElementIndex(vtkIdType id, int ijk[3])
{
  int dims[3] = { 0, 0, 0 };
  if (this->Session)
  {
    this->Session->GetDimensions(dims);
  }
  if (id < 0 || dims[0] * dims[1] * dims[2] <= id)
  {
    return false;
  }
  ijk[0] = static_cast<int>(id % dims[0]);
  ijk[1] = static_cast<int>((id / dims[0]) % dims[1]);
  ijk[2] = static_cast<int>(id / (static_cast<vtkIdType>(dims[0]) * dims[1]));
  return true;
}

void ChainMailSessionGrabRepresentation::ClearHover()
{
  if (this->GrabbedElement >= 0)
  {
    return;
  }
  this->HoveredElement = -1;
  this->BuildRepresentation();
}

void ChainMailSessionGrabRepresentation::StartWidgetInteraction(double e[2])
{
  this->Superclass::StartWidgetInteraction(e);
  int ijk[3];
  this->SessionDragging = this->Session && this->GrabbedElement >= 0 &&
    this->ElementIndex(this->GrabbedElement, ijk) &&
    this->Session->BeginDrag(ijk[0], ijk[1], ijk[2]);
  if (!this->SessionDragging)
  {
    this->GrabbedElement = -1;
  }
}

void ChainMailSessionGrabRepresentation::WidgetInteraction(double e[2])
{
  if (this->SessionDragging)
  {
    this->Superclass::WidgetInteraction(e); // the drag plane; the move comes back below
  }
}

double ChainMailSessionGrabRepresentation::MoveGrabbedElement(const int*, const double target[3])
{
  return this->Session->DragTo(target[0], target[1], target[2]);
}

void ChainMailSessionGrabRepresentation::EndWidgetInteraction(double e[2])
{
  if (this->SessionDragging && this->Session)
  {
    this->Session->EndDrag();
  }
  this->SessionDragging = false;
  this->Superclass::EndWidgetInteraction(e);
}
