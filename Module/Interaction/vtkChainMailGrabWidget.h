/**
 * @class   vtkChainMailGrabWidget
 * @brief   pick an element of a ChainMail object and drag it
 *
 * The widget half of vtkChainMailGrabRepresentation (which holds the vtkChainMailFilter and
 * the rendered actor). Events:
 *
 * - Mouse move, no button: highlight the element under the cursor (the cursor becomes a
 *   hand). The event still reaches the interactor style.
 * - Left button press over an element: grab it (StartInteractionEvent). Elsewhere the press
 *   goes on to the interactor style (camera motion).
 * - Mouse move while grabbing: move the element's target in the view plane at the
 *   element's depth and call vtkChainMailFilter::MoveElement (InteractionEvent), then
 *   render. With Shift held the motion keeps to the world axis it is largest along.
 * - Left button release: end the drag (EndInteractionEvent).
 * - 'p' (the character, any modifier): pin the element under the cursor, or free it if it
 *   is pinned (WidgetValueChangedEvent). Taken from the style, whose 'p' would pick props.
 *
 * A pinned element never moves; grabbing one moves nothing.
 */

#ifndef vtkChainMailGrabWidget_h
#define vtkChainMailGrabWidget_h

#include "ChainMailInteractionModule.h" // For export macro
#include "vtkAbstractWidget.h"

class vtkChainMailGrabRepresentation;

class CHAINMAILINTERACTION_EXPORT vtkChainMailGrabWidget : public vtkAbstractWidget
{
public:
  static vtkChainMailGrabWidget* New();
  vtkTypeMacro(vtkChainMailGrabWidget, vtkAbstractWidget);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /** The representation: a vtkChainMailGrabRepresentation. */
  void SetRepresentation(vtkChainMailGrabRepresentation* rep);
  vtkChainMailGrabRepresentation* GetChainMailGrabRepresentation();
  void CreateDefaultRepresentation() override;

  /** Whether a drag is in progress. */
  bool IsGrabbing() const { return this->WidgetState == Active; }

  /** Disabling during a drag ends it (EndInteractionEvent) before the widget goes. */
  void SetEnabled(int enabling) override;

protected:
  vtkChainMailGrabWidget();
  ~vtkChainMailGrabWidget() override;

  enum WidgetStateType
  {
    Start = 0,
    Active
  };
  int WidgetState = Start;

  static void MoveAction(vtkAbstractWidget* widget);
  static void SelectAction(vtkAbstractWidget* widget);
  static void EndSelectAction(vtkAbstractWidget* widget);
  static void TogglePinAction(vtkAbstractWidget* widget);

private:
  vtkChainMailGrabWidget(const vtkChainMailGrabWidget&) = delete;
  void operator=(const vtkChainMailGrabWidget&) = delete;
};

#endif
