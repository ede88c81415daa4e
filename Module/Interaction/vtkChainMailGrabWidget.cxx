#include "vtkChainMailGrabWidget.h"

#include "vtkCallbackCommand.h"
#include "vtkChainMailGrabRepresentation.h"
#include "vtkCommand.h"
#include "vtkEvent.h"
#include "vtkObjectFactory.h"
#include "vtkRenderWindow.h"
#include "vtkRenderWindowInteractor.h"
#include "vtkWidgetCallbackMapper.h"
#include "vtkWidgetEvent.h"

vtkStandardNewMacro(vtkChainMailGrabWidget);

//------------------------------------------------------------------------------
vtkChainMailGrabWidget::vtkChainMailGrabWidget()
{
  this->ManagesCursor = 1;
  this->CallbackMapper->SetCallbackMethod(vtkCommand::MouseMoveEvent, vtkEvent::AnyModifier, 0, 0,
    nullptr, vtkWidgetEvent::Move, this, vtkChainMailGrabWidget::MoveAction);
  this->CallbackMapper->SetCallbackMethod(vtkCommand::LeftButtonPressEvent, vtkEvent::AnyModifier,
    0, 0, nullptr, vtkWidgetEvent::Select, this, vtkChainMailGrabWidget::SelectAction);
  this->CallbackMapper->SetCallbackMethod(vtkCommand::LeftButtonReleaseEvent, vtkEvent::AnyModifier,
    0, 0, nullptr, vtkWidgetEvent::EndSelect, this, vtkChainMailGrabWidget::EndSelectAction);
  // The character event, so that the style's own 'p' (pick a prop) does not also run.
  this->CallbackMapper->SetCallbackMethod(vtkCommand::CharEvent, vtkEvent::AnyModifier, 'p', 0,
    nullptr, vtkWidgetEvent::ModifyEvent, this, vtkChainMailGrabWidget::TogglePinAction);
}

vtkChainMailGrabWidget::~vtkChainMailGrabWidget() = default;

void vtkChainMailGrabWidget::SetRepresentation(vtkChainMailGrabRepresentation* rep)
{
  this->Superclass::SetWidgetRepresentation(rep);
}

vtkChainMailGrabRepresentation* vtkChainMailGrabWidget::GetChainMailGrabRepresentation()
{
  return vtkChainMailGrabRepresentation::SafeDownCast(this->WidgetRep);
}

void vtkChainMailGrabWidget::CreateDefaultRepresentation()
{
  if (!this->WidgetRep)
  {
    this->WidgetRep = vtkChainMailGrabRepresentation::New();
  }
}

//------------------------------------------------------------------------------
void vtkChainMailGrabWidget::MoveAction(vtkAbstractWidget* w)
{
  auto* self = static_cast<vtkChainMailGrabWidget*>(w);
  auto* rep = self->GetChainMailGrabRepresentation();
  if (!rep || !self->Interactor)
  {
    return;
  }
  const int* xy = self->Interactor->GetEventPosition();
  if (self->WidgetState == Start)
  {
    // Hover: highlight, but let the style see the motion too.
    const vtkIdType before = rep->GetHoveredElement();
    const int state = rep->ComputeInteractionState(xy[0], xy[1]);
    self->RequestCursorShape(
      state == vtkChainMailGrabRepresentation::OverElement ? VTK_CURSOR_HAND : VTK_CURSOR_DEFAULT);
    if (rep->GetHoveredElement() != before)
    {
      self->Render();
    }
    return;
  }
  rep->SetConstrained(self->Interactor->GetShiftKey() != 0);
  double e[2] = { static_cast<double>(xy[0]), static_cast<double>(xy[1]) };
  rep->WidgetInteraction(e);
  self->EventCallbackCommand->SetAbortFlag(1);
  self->InvokeEvent(vtkCommand::InteractionEvent, nullptr);
  self->Render();
}

void vtkChainMailGrabWidget::SelectAction(vtkAbstractWidget* w)
{
  auto* self = static_cast<vtkChainMailGrabWidget*>(w);
  auto* rep = self->GetChainMailGrabRepresentation();
  if (!rep || !self->Interactor || self->WidgetState == Active)
  {
    return;
  }
  const int* xy = self->Interactor->GetEventPosition();
  if (rep->ComputeInteractionState(xy[0], xy[1]) != vtkChainMailGrabRepresentation::OverElement)
  {
    return; // not on the object: the style moves the camera
  }
  double e[2] = { static_cast<double>(xy[0]), static_cast<double>(xy[1]) };
  rep->SetConstrained(self->Interactor->GetShiftKey() != 0);
  rep->StartWidgetInteraction(e);
  if (rep->GetGrabbedElement() < 0)
  {
    return;
  }
  self->WidgetState = Active;
  self->GrabFocus(self->EventCallbackCommand);
  self->EventCallbackCommand->SetAbortFlag(1);
  self->StartInteraction();
  self->InvokeEvent(vtkCommand::StartInteractionEvent, nullptr);
  self->Render();
}

void vtkChainMailGrabWidget::EndSelectAction(vtkAbstractWidget* w)
{
  auto* self = static_cast<vtkChainMailGrabWidget*>(w);
  auto* rep = self->GetChainMailGrabRepresentation();
  if (!rep || self->WidgetState != Active)
  {
    return;
  }
  const int* xy = self->Interactor->GetEventPosition();
  double e[2] = { static_cast<double>(xy[0]), static_cast<double>(xy[1]) };
  rep->EndWidgetInteraction(e);
  self->WidgetState = Start;
  self->ReleaseFocus();
  self->EventCallbackCommand->SetAbortFlag(1);
  self->EndInteraction();
  self->InvokeEvent(vtkCommand::EndInteractionEvent, nullptr);
  self->Render();
}

void vtkChainMailGrabWidget::SetEnabled(int enabling)
{
  // Disabled mid-drag: end the drag, so that a later enable starts from hovering.
  if (!enabling && this->WidgetState == Active)
  {
    if (auto* rep = this->GetChainMailGrabRepresentation())
    {
      rep->EndWidgetInteraction(nullptr);
    }
    this->WidgetState = Start;
    this->ReleaseFocus();
    this->EndInteraction();
    this->InvokeEvent(vtkCommand::EndInteractionEvent, nullptr);
  }
  this->Superclass::SetEnabled(enabling);
}

void vtkChainMailGrabWidget::TogglePinAction(vtkAbstractWidget* w)
{
  auto* self = static_cast<vtkChainMailGrabWidget*>(w);
  auto* rep = self->GetChainMailGrabRepresentation();
  if (!rep || !self->Interactor || self->WidgetState == Active)
  {
    return;
  }
  const int* xy = self->Interactor->GetEventPosition();
  rep->ComputeInteractionState(xy[0], xy[1]);
  self->EventCallbackCommand->SetAbortFlag(1);
  if (rep->ToggleHoveredPin() >= 0)
  {
    self->InvokeEvent(vtkCommand::WidgetValueChangedEvent, nullptr);
    self->Render();
  }
}

//------------------------------------------------------------------------------
void vtkChainMailGrabWidget::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "WidgetState: " << (this->WidgetState == Active ? "Active" : "Start") << "\n";
}
