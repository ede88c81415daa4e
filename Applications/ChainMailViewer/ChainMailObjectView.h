// The 3D view of the viewer: the object through vtkChainMailRenderHelper, the grab widget that
// drags it, pin toggling and the obstacles. Drags go through vtkChainMailSession (BeginDrag /
// DragTo / EndDrag), so undo, statistics and the deformed scan follow the mouse exactly as
// they follow --play.
#ifndef ChainMailObjectView_h
#define ChainMailObjectView_h

#include <QVTKOpenGLNativeWidget.h>

#include "ChainMailSessionGrabRepresentation.h" // For vtkSmartPointer of it
#include "vtkNew.h"
#include "vtkSmartPointer.h"

#include <set>
#include <vector>

class ChainMailVisibleLabels;
class vtkActor;
class vtkCallbackCommand;
class vtkChainMailGrabWidget;
class vtkChainMailRenderHelper;
class vtkChainMailSession;
class vtkChainMailTissueTable;
class vtkGenericOpenGLRenderWindow;
class vtkInteractorStyleTrackballCamera;
class vtkObject;
class vtkRenderer;

class ChainMailObjectView : public QVTKOpenGLNativeWidget
{
  Q_OBJECT
public:
  explicit ChainMailObjectView(QWidget* parent = nullptr);
  ~ChainMailObjectView() override;

  // The session whose object this view shows and drags (not owned; set once).
  void SetSession(vtkChainMailSession* session);
  // The session built a new object or dropped it: reconnect the pipeline. The object is not
  // drawn (nor grabbable) until FinishObject(): PrepareGeometry() in between builds the
  // surface of a large object and may run on a worker thread (it only updates the pipeline,
  // which nothing on the GUI thread touches meanwhile).
  void ObjectChanged();
  // The tissue table changed: hide the tissues whose Visible flag is off.
  void TissuesChanged();
  // The labels of the table's tissues that are not drawn in 3D.
  static std::set<int> HiddenTissues(vtkChainMailTissueTable* table);
  void PrepareGeometry();
  void FinishObject();
  bool IsPreparing() const { return this->Preparing; }
  // Obstacles or pins changed: redraw the obstacles.
  void ConstraintsChanged();

  // Labels not drawn (they still deform): by default the tissues named "air ...".
  void SetHiddenLabels(const std::set<int>& labels);
  std::set<int> HiddenLabels() const;

  // vtkChainMailGeometryFilter::Modes and vtkChainMailRenderHelper::ColorModes.
  void SetRenderMode(int mode);
  int RenderMode() const;
  void SetColorMode(int mode);
  int ColorMode() const;

  void ResetCamera();
  void RenderNow();
  bool IsDragging() const;
  // Pin or free the element under the cursor (the P key); false when none is hovered.
  bool TogglePinUnderCursor();

  // The scalpel (the Deform panel's toggle): while on, a left-button drag cuts instead of
  // grabbing, and never turns the camera. The blade is the line of sight through the stroke's
  // first point on the object (the press point, or where a stroke from the background first
  // crosses it), swept to the line of sight through the release point (at that point's depth),
  // as deep as the object: one vtkChainMailSession::Cut, one undo step.
  void SetScalpel(bool on);
  bool Scalpel() const { return this->ScalpelOn; }
  // The cut of a stroke from display point `from` to `to` (VTK display coordinates, origin
  // bottom left); the links severed, 0 when the stroke misses the object, -1 on error.
  vtkIdType CutAlong(int fromX, int fromY, int toX, int toY);

  vtkRenderer* GetRenderer() { return this->Renderer; }
  vtkGenericOpenGLRenderWindow* GetWindow() { return this->Window; }
  vtkChainMailRenderHelper* GetHelper() { return this->Helper; }
  vtkChainMailGrabWidget* GetGrabWidget() { return this->Grab; }
  ChainMailSessionGrabRepresentation* GetGrabRepresentation() { return this->GrabRep; }

signals:
  void DragStarted();
  void DragMoved();
  void DragEnded();
  void PinToggled();
  void CutMade(long long severed);

protected:
  // The scalpel's strokes are taken here, before QVTKOpenGLNativeWidget hands mouse events
  // to the VTK interactor (the grab widget, the camera).
  bool event(QEvent* event) override;

private:
  static void OnGrabEvent(vtkObject* caller, unsigned long event, void* self, void*);
  static void OnRenderEvent(vtkObject* caller, unsigned long event, void* self, void*);

  vtkChainMailSession* Session = nullptr;
  double RenderStart = 0.0;
  bool Preparing = false;
  vtkNew<vtkGenericOpenGLRenderWindow> Window;
  vtkNew<vtkRenderer> Renderer;
  double FittedBounds[6] = { 1, 0, 1, 0, 1, 0 }; // the object's rest box the camera fits
  vtkNew<ChainMailVisibleLabels> Visible;
  vtkNew<vtkChainMailRenderHelper> Helper;
  vtkNew<vtkInteractorStyleTrackballCamera> Style;
  vtkNew<vtkChainMailGrabWidget> Grab;
  vtkSmartPointer<ChainMailSessionGrabRepresentation> GrabRep;
  vtkNew<vtkCallbackCommand> GrabObserver;
  vtkNew<vtkCallbackCommand> RenderObserver;
  std::vector<vtkSmartPointer<vtkActor>> ObstacleActors;
  bool ScalpelOn = false;
  bool Cutting = false;      // a scalpel stroke is in progress
  int CutFrom[2] = { 0, 0 }; // its press point, display coordinates
};

#endif
