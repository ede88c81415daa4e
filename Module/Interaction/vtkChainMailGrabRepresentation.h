/**
 * @class   vtkChainMailGrabRepresentation
 * @brief   the representation of vtkChainMailGrabWidget: picks, highlights and drags elements
 *
 * Holds the vtkChainMailFilter to deform and the actor that shows it (PickActor, e.g.
 * vtkChainMailRenderHelper::GetActor). Picking is on what is rendered: a vtkCellPicker
 * restricted to PickActor finds the cell under the cursor, its point closest to the pick
 * position, and that point's "ElementId" (vtkChainMailGeometryFilter's point array; geometry
 * without it is no ChainMail rendering and picks no element). So every render mode picks,
 * surface-only ones included.
 *
 * The hovered element gets a sphere (HoverProperty); a grabbed one turns GrabProperty.
 * Pinned elements are shown as points (PinnedProperty).
 *
 * Dragging moves the grabbed element's target in the plane through the element parallel to
 * the view plane: the mouse position is taken to world coordinates at the element's
 * display depth (as vtkHandleRepresentation does), and the target is the element's start
 * position plus the mouse's world motion since the grab, so the element does not jump to
 * the cursor. Every WidgetInteraction() calls vtkChainMailFilter::MoveElement(), which
 * goes as far toward the target as the limits, pins and obstacles allow.
 *
 * With Constrained on (the widget sets it while Shift is held) the motion is kept to the
 * world axis along which it is largest, chosen at the first constrained motion and kept
 * until Constrained goes off.
 *
 * Pin toggling uses vtkChainMailLattice::SetPinned with the lattice's current pins, one
 * flipped: O(elements) per toggle, and the pins last until the filter rebuilds its lattice
 * (a new input) or reads its PinnedArrayName again.
 */

#ifndef vtkChainMailGrabRepresentation_h
#define vtkChainMailGrabRepresentation_h

#include "ChainMailInteractionModule.h" // For export macro
#include "vtkNew.h"                     // For vtkNew members
#include "vtkWidgetRepresentation.h"

class vtkActor;
class vtkCellPicker;
class vtkChainMailFilter;
class vtkPolyData;
class vtkPolyDataMapper;
class vtkProperty;
class vtkSphereSource;

class CHAINMAILINTERACTION_EXPORT vtkChainMailGrabRepresentation : public vtkWidgetRepresentation
{
public:
  static vtkChainMailGrabRepresentation* New();
  vtkTypeMacro(vtkChainMailGrabRepresentation, vtkWidgetRepresentation);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum InteractionStateType
  {
    Outside = 0,
    OverElement,
    Grabbing
  };

  ///@{
  /** The ChainMail object to deform (reference counted). */
  void SetChainMailFilter(vtkChainMailFilter* filter);
  vtkGetObjectMacro(ChainMailFilter, vtkChainMailFilter);
  ///@}

  ///@{
  /** The rendered actor of the object; picks see only it (reference counted). */
  void SetPickActor(vtkActor* actor);
  vtkGetObjectMacro(PickActor, vtkActor);
  ///@}

  ///@{
  /** Radius of the highlight sphere in world units; 0 (default): 0.6 rest lengths. */
  vtkSetClampMacro(HighlightRadius, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(HighlightRadius, double);
  ///@}

  ///@{
  /** Cell picker tolerance, as a fraction of the window diagonal (default 0.005). */
  void SetPickTolerance(double tolerance);
  double GetPickTolerance();
  ///@}

  ///@{
  /** Keep the drag to one world axis (set by the widget while Shift is held). */
  void SetConstrained(bool constrained);
  vtkGetMacro(Constrained, bool);
  /** The axis of a constrained drag (0, 1, 2), -1 when not chosen yet or not constrained. */
  vtkGetMacro(ConstraintAxis, int);
  ///@}

  /** The element under the cursor at the last ComputeInteractionState, -1 for none. */
  vtkGetMacro(HoveredElement, vtkIdType);
  /** The element being dragged, -1 outside a drag. */
  vtkGetMacro(GrabbedElement, vtkIdType);
  /** The element of the last drag (kept after release), -1 before any. */
  vtkGetMacro(LastGrabbedElement, vtkIdType);
  /** The target of the last MoveElement call and the fraction of the step it reached. */
  vtkGetVector3Macro(LastTarget, double);
  vtkGetMacro(LastFraction, double);
  /** MoveElement calls since the representation was made. */
  vtkGetMacro(NumberOfMoves, int);

  /** The element shown at display position (X, Y), or -1. */
  vtkIdType PickElement(int X, int Y);

  /**
   * Pin the hovered element if it is free, free it if pinned. Returns the new state (1
   * pinned, 0 free) or -1 when nothing is hovered or the filter has no lattice.
   */
  int ToggleHoveredPin();

  ///@{
  /** Looks of the highlight and the pinned elements. */
  vtkGetObjectMacro(HoverProperty, vtkProperty);
  vtkGetObjectMacro(GrabProperty, vtkProperty);
  vtkGetObjectMacro(PinnedProperty, vtkProperty);
  ///@}

  ///@{
  /** vtkWidgetRepresentation API. */
  void BuildRepresentation() override;
  void PlaceWidget(double bounds[6]) override;
  int ComputeInteractionState(int X, int Y, int modify = 0) override;
  void StartWidgetInteraction(double eventPos[2]) override;
  void WidgetInteraction(double eventPos[2]) override;
  void EndWidgetInteraction(double eventPos[2]) override;
  void GetActors(vtkPropCollection* pc) override;
  void ReleaseGraphicsResources(vtkWindow* w) override;
  int RenderOpaqueGeometry(vtkViewport* viewport) override;
  int RenderTranslucentPolygonalGeometry(vtkViewport* viewport) override;
  vtkTypeBool HasTranslucentPolygonalGeometry() override;
  void RegisterPickers() override;
  ///@}

protected:
  vtkChainMailGrabRepresentation();
  ~vtkChainMailGrabRepresentation() override;

  bool ElementPosition(vtkIdType id, double x[3]);
  void UpdatePinnedMarkers();
  void ElementIjk(vtkIdType id, int ijk[3]);
  /**
   * Move the grabbed element (i, j, k) toward the drag's target; returns the fraction reached.
   * Calls vtkChainMailFilter::MoveElement; a subclass routes it elsewhere (an undo history).
   */
  virtual double MoveGrabbedElement(const int ijk[3], const double target[3]);

  vtkChainMailFilter* ChainMailFilter = nullptr;
  vtkActor* PickActor = nullptr;
  double HighlightRadius = 0.0;
  bool Constrained = false;
  int ConstraintAxis = -1;
  vtkIdType HoveredElement = -1;
  vtkIdType GrabbedElement = -1;
  vtkIdType LastGrabbedElement = -1;
  double LastTarget[3] = { 0, 0, 0 };
  double LastFraction = 0.0;
  int NumberOfMoves = 0;

  // The drag: the element's start position, the mouse's world start, the display depth.
  double StartElement[3] = { 0, 0, 0 };
  double StartWorld[3] = { 0, 0, 0 };
  double Depth = 0.0;

  vtkNew<vtkCellPicker> Picker;
  vtkNew<vtkSphereSource> Sphere;
  vtkNew<vtkPolyDataMapper> SphereMapper;
  vtkNew<vtkActor> SphereActor;
  vtkProperty* HoverProperty;
  vtkProperty* GrabProperty;
  vtkProperty* PinnedProperty;
  vtkNew<vtkPolyData> Pinned;
  vtkNew<vtkPolyDataMapper> PinnedMapper;
  vtkNew<vtkActor> PinnedActor;
  vtkMTimeType PinnedMarkerTime = 0; // the lattice's GetPinnedTime() when the markers were built

private:
  vtkChainMailGrabRepresentation(const vtkChainMailGrabRepresentation&) = delete;
  void operator=(const vtkChainMailGrabRepresentation&) = delete;
};

#endif
