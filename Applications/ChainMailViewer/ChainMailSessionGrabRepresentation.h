// vtkChainMailGrabRepresentation whose drags go through a vtkChainMailSession instead of
// straight to the filter: the session records the drag as one undo step, times it and
// updates the deformed scan. Picking, highlighting and the drag plane are the base class's.
#ifndef ChainMailSessionGrabRepresentation_h
#define ChainMailSessionGrabRepresentation_h

#include "vtkChainMailGrabRepresentation.h"

class vtkChainMailSession;

class ChainMailSessionGrabRepresentation : public vtkChainMailGrabRepresentation
{
public:
  static ChainMailSessionGrabRepresentation* New();
  vtkTypeMacro(ChainMailSessionGrabRepresentation, vtkChainMailGrabRepresentation);

  void SetSession(vtkChainMailSession* session) { this->Session = session; }

  // (i, j, k) of an element id of the session's object.
  bool ElementIndex(vtkIdType id, int ijk[3]);

  // Forget the hovered element and hide its marker (outside a drag): after an undo or redo the
  // element is elsewhere, and the marker would float where it was until the mouse moves.
  void ClearHover();

  void StartWidgetInteraction(double eventPos[2]) override;
  void WidgetInteraction(double eventPos[2]) override;
  void EndWidgetInteraction(double eventPos[2]) override;

protected:
  ChainMailSessionGrabRepresentation() = default;
  ~ChainMailSessionGrabRepresentation() override = default;

  // The drag goes to the session (one undo step per drag), not straight to the filter.
  double MoveGrabbedElement(const int ijk[3], const double target[3]) override;

  vtkChainMailSession* Session = nullptr;
  bool SessionDragging = false;

private:
  ChainMailSessionGrabRepresentation(const ChainMailSessionGrabRepresentation&) = delete;
  void operator=(const ChainMailSessionGrabRepresentation&) = delete;
};

#endif
