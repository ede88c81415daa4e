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
  if (!this->SessionDragging || this->GrabbedElement < 0 || !this->Renderer)
  {
    return;
  }
  // The base class's drag plane: the element's display depth, motion since the grab.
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
  this->LastFraction = this->Session->DragTo(target[0], target[1], target[2]);
  std::copy_n(target, 3, this->LastTarget);
  ++this->NumberOfMoves;
  this->BuildRepresentation();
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
