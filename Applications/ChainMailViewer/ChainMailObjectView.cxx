#include "ChainMailObjectView.h"

#include "ChainMailSessionGrabRepresentation.h"
#include "ChainMailVisibleLabels.h"

#include "vtkActor.h"
#include "vtkCallbackCommand.h"
#include "vtkCamera.h"
#include "vtkChainMailFilter.h"
#include "vtkChainMailGeometryFilter.h"
#include "vtkChainMailGrabWidget.h"
#include "vtkChainMailLattice.h"
#include "vtkChainMailRenderHelper.h"
#include "vtkChainMailSession.h"
#include "vtkChainMailTissueTable.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkGenericOpenGLRenderWindow.h"
#include "vtkInteractorStyleTrackballCamera.h"
#include "vtkPlaneSource.h"
#include "vtkPoints.h"
#include "vtkPolyDataMapper.h"
#include "vtkProperty.h"
#include "vtkRenderWindowInteractor.h"
#include "vtkRenderer.h"
#include "vtkScalarBarActor.h"
#include "vtkSphereSource.h"
#include "vtkStructuredGrid.h"
#include "vtkTimerLog.h"
#include "vtkUnsignedCharArray.h"

#include <QCursor>
#include <QMouseEvent>

#include <algorithm>
#include <cmath>
#include <cstdlib>

ChainMailObjectView::ChainMailObjectView(QWidget* parent)
  : QVTKOpenGLNativeWidget(parent)
  , GrabRep(vtkSmartPointer<ChainMailSessionGrabRepresentation>::New())
{
  this->setRenderWindow(this->Window);
  this->Window->AddRenderer(this->Renderer);
  this->Window->SetMultiSamples(0);
  this->Renderer->SetBackground(0.10, 0.11, 0.14);
  this->Renderer->SetBackground2(0.30, 0.32, 0.38);
  this->Renderer->GradientBackgroundOn();
  this->interactor()->SetInteractorStyle(this->Style);

  this->Helper->SetMode(vtkChainMailGeometryFilter::Surface);
  this->Helper->GetGeometryFilter()->SetLabelArrayName("Visible");
  this->Helper->GetGeometryFilter()->SetMaskArrayName(nullptr);
  this->Helper->SetColorMode(vtkChainMailRenderHelper::Tissue);
  this->GrabRep->SetPickActor(this->Helper->GetActor());
  this->Grab->SetInteractor(this->interactor());
  this->Grab->SetRepresentation(this->GrabRep);
  this->GrabObserver->SetCallback(&ChainMailObjectView::OnGrabEvent);
  this->GrabObserver->SetClientData(this);
  for (unsigned long event : { vtkCommand::StartInteractionEvent, vtkCommand::InteractionEvent,
         vtkCommand::EndInteractionEvent })
  {
    this->Grab->AddObserver(event, this->GrabObserver);
  }
  this->RenderObserver->SetCallback(&ChainMailObjectView::OnRenderEvent);
  this->RenderObserver->SetClientData(this);
  this->Window->AddObserver(vtkCommand::StartEvent, this->RenderObserver);
  this->Window->AddObserver(vtkCommand::EndEvent, this->RenderObserver);
  this->setFocusPolicy(Qt::StrongFocus);
}

ChainMailObjectView::~ChainMailObjectView()
{
  this->Grab->SetEnabled(0);
}

void ChainMailObjectView::SetSession(vtkChainMailSession* session)
{
  this->Session = session;
  this->GrabRep->SetSession(session);
  this->ObjectChanged();
}

std::set<int> ChainMailObjectView::HiddenTissues(vtkChainMailTissueTable* table)
{
  std::set<int> hidden;
  for (int t = 0; table && t < table->GetNumberOfTissues(); ++t)
  {
    if (!table->GetTissue(t).Visible)
    {
      hidden.insert(table->GetTissue(t).Label);
    }
  }
  return hidden;
}

void ChainMailObjectView::TissuesChanged()
{
  if (this->Session)
  {
    this->Visible->SetHiddenLabels(HiddenTissues(this->Session->GetTissueTable()));
  }
}

void ChainMailObjectView::ObjectChanged()
{
  this->Grab->SetEnabled(0);
  this->Renderer->RemoveActor(this->Helper->GetActor());
  this->Renderer->RemoveActor2D(this->Helper->GetScalarBar());
  vtkChainMailFilter* filter = this->Session ? this->Session->GetFilter() : nullptr;
  this->GrabRep->SetChainMailFilter(filter);
  this->Preparing = false;
  if (filter && this->Session->HasObject())
  {
    this->Visible->SetInputConnection(filter->GetOutputPort());
    vtkChainMailTissueTable* table = this->Session->GetTissueTable();
    this->Visible->SetHiddenLabels(HiddenTissues(table));
    this->Helper->SetInputConnection(this->Visible->GetOutputPort());
    this->Helper->SetTissueTable(table);
    // Displacement colours over a tenth of the object's size.
    double bounds[6];
    this->Session->GetRestGrid()->GetBounds(bounds);
    double size = std::max({ bounds[1] - bounds[0], bounds[3] - bounds[2], bounds[5] - bounds[4] });
    this->Helper->SetDisplacementRange(std::max(0.1 * size, 1e-6));
    this->Preparing = true;
  }
  this->ConstraintsChanged();
}

void ChainMailObjectView::PrepareGeometry()
{
  if (this->Preparing)
  {
    // The surface, the mapper's set-up and its colours: everything of the first frame but
    // the upload to OpenGL.
    this->Helper->Update();
    this->Helper->GetMapper()->Update();
    this->Helper->GetMapper()->MapScalars(1.0);
  }
}

void ChainMailObjectView::FinishObject()
{
  if (!this->Preparing)
  {
    return;
  }
  this->Preparing = false;
  this->Helper->AddToRenderer(this->Renderer);
  this->Grab->SetEnabled(1);
  // A new object (another scan, crop or session) gets the camera fitted to it; a rebuild of
  // the same box (other materials or stride) keeps the camera the user chose.
  double bounds[6];
  this->Session->GetRestGrid()->GetBounds(bounds);
  double size = 0.0;
  for (int a = 0; a < 3; ++a)
  {
    size = std::max(size, bounds[2 * a + 1] - bounds[2 * a]);
  }
  bool same = this->FittedBounds[0] <= this->FittedBounds[1];
  for (int n = 0; n < 6 && same; ++n)
  {
    same = std::fabs(bounds[n] - this->FittedBounds[n]) <= 0.05 * size;
  }
  if (!same)
  {
    std::copy_n(bounds, 6, this->FittedBounds);
    this->ResetCamera();
  }
}

void ChainMailObjectView::ConstraintsChanged()
{
  for (auto& actor : this->ObstacleActors)
  {
    this->Renderer->RemoveActor(actor);
  }
  this->ObstacleActors.clear();
  if (!this->Session || !this->Session->HasObject())
  {
    return;
  }
  double bounds[6];
  this->Session->GetRestGrid()->GetBounds(bounds);
  double size = std::max({ bounds[1] - bounds[0], bounds[3] - bounds[2], bounds[5] - bounds[4] });
  for (int n = 0; n < this->Session->GetNumberOfObstacles(); ++n)
  {
    const vtkChainMailSession::Obstacle& o = this->Session->GetObstacle(n);
    vtkNew<vtkPolyDataMapper> mapper;
    auto actor = vtkSmartPointer<vtkActor>::New();
    if (o.Type == vtkChainMailSession::SPHERE)
    {
      vtkNew<vtkSphereSource> sphere;
      sphere->SetCenter(o.Center[0], o.Center[1], o.Center[2]);
      sphere->SetRadius(o.Radius);
      sphere->SetThetaResolution(32);
      sphere->SetPhiResolution(24);
      mapper->SetInputConnection(sphere->GetOutputPort());
      actor->GetProperty()->SetColor(0.35, 0.75, 0.95);
    }
    else
    {
      vtkNew<vtkPlaneSource> plane;
      plane->SetCenter(o.Center[0], o.Center[1], o.Center[2]);
      plane->SetNormal(o.Normal[0], o.Normal[1], o.Normal[2]);
      // vtkPlaneSource keeps its default unit size: scale it to the object.
      double p1[3], p2[3], origin[3];
      plane->GetOrigin(origin);
      plane->GetPoint1(p1);
      plane->GetPoint2(p2);
      const double s = 1.5 * size;
      for (int c = 0; c < 3; ++c)
      {
        double u = p1[c] - origin[c], v = p2[c] - origin[c];
        origin[c] = o.Center[c] - 0.5 * s * (u + v);
        p1[c] = origin[c] + s * u;
        p2[c] = origin[c] + s * v;
      }
      plane->SetOrigin(origin);
      plane->SetPoint1(p1);
      plane->SetPoint2(p2);
      mapper->SetInputConnection(plane->GetOutputPort());
      actor->GetProperty()->SetColor(0.95, 0.80, 0.35);
    }
    actor->SetMapper(mapper);
    actor->GetProperty()->SetOpacity(0.35);
    actor->PickableOff();
    this->Renderer->AddActor(actor);
    this->ObstacleActors.push_back(actor);
  }
}

void ChainMailObjectView::SetHiddenLabels(const std::set<int>& labels)
{
  this->Visible->SetHiddenLabels(labels);
}

std::set<int> ChainMailObjectView::HiddenLabels() const
{
  return this->Visible->GetHiddenLabels();
}

void ChainMailObjectView::SetRenderMode(int mode)
{
  this->Helper->SetMode(mode);
  if (this->Session && this->Session->HasObject() && !this->Preparing)
  {
    this->Helper->Update();
  }
}

int ChainMailObjectView::RenderMode() const
{
  return this->Helper->GetMode();
}

void ChainMailObjectView::SetColorMode(int mode)
{
  this->Renderer->RemoveActor2D(this->Helper->GetScalarBar());
  this->Helper->SetColorMode(mode);
  if (this->Session && this->Session->HasObject() && !this->Preparing)
  {
    this->Helper->Update();
    this->Renderer->RemoveActor(this->Helper->GetActor());
    this->Helper->AddToRenderer(this->Renderer);
  }
}

int ChainMailObjectView::ColorMode() const
{
  return this->Helper->GetColorMode();
}

void ChainMailObjectView::ResetCamera()
{
  vtkCamera* camera = this->Renderer->GetActiveCamera();
  camera->SetFocalPoint(0, 0, 0);
  camera->SetPosition(0.9, -1.6, 0.7);
  camera->SetViewUp(0, 0, 1);
  this->Renderer->ResetCamera();
  camera->Zoom(1.3);
  this->Renderer->ResetCameraClippingRange();
}

void ChainMailObjectView::RenderNow()
{
  this->Renderer->ResetCameraClippingRange();
  this->Window->Render();
}

bool ChainMailObjectView::IsDragging() const
{
  return this->Grab->IsGrabbing();
}

bool ChainMailObjectView::TogglePinUnderCursor()
{
  if (!this->Session || !this->Session->HasObject())
  {
    return false;
  }
  vtkIdType id = this->GrabRep->GetHoveredElement();
  if (id < 0)
  {
    // No mouse motion since the last pick: pick at the cursor now.
    QPoint p = this->mapFromGlobal(QCursor::pos());
    const double ratio = this->devicePixelRatioF();
    id = this->GrabRep->PickElement(
      static_cast<int>(p.x() * ratio), static_cast<int>((this->height() - 1 - p.y()) * ratio));
  }
  int ijk[3];
  if (id < 0 || !this->GrabRep->ElementIndex(id, ijk))
  {
    return false;
  }
  if (!this->Session->TogglePin(ijk[0], ijk[1], ijk[2]))
  {
    return false;
  }
  emit this->PinToggled();
  return true;
}

void ChainMailObjectView::SetScalpel(bool on)
{
  this->ScalpelOn = on;
  this->Cutting = false;
  this->setCursor(on ? Qt::CrossCursor : Qt::ArrowCursor);
}

vtkIdType ChainMailObjectView::CutAlong(int fromX, int fromY, int toX, int toY)
{
  if (!this->Session || !this->Session->HasObject() || this->Preparing)
  {
    return 0;
  }
  vtkIdType id = this->GrabRep->PickElement(fromX, fromY);
  if (id < 0)
  {
    // A stroke that starts in the background cuts from where it first crosses the object.
    const int steps = std::min(256, std::max(std::abs(toX - fromX), std::abs(toY - fromY)) / 2);
    for (int n = 1; n <= steps && id < 0; ++n)
    {
      const int x = fromX + (toX - fromX) * n / steps;
      const int y = fromY + (toY - fromY) * n / steps;
      id = this->GrabRep->PickElement(x, y);
    }
    if (id < 0)
    {
      return 0;
    }
  }
  double p[3];
  this->Session->GetFilter()->GetLattice()->GetPoints()->GetPoint(id, p);
  // The release point at the press point's depth, through the renderer's display transform.
  this->Renderer->SetWorldPoint(p[0], p[1], p[2], 1.0);
  this->Renderer->WorldToDisplay();
  double display[3];
  this->Renderer->GetDisplayPoint(display);
  this->Renderer->SetDisplayPoint(toX, toY, display[2]);
  this->Renderer->DisplayToWorld();
  double world[4];
  this->Renderer->GetWorldPoint(world);
  if (world[3] == 0.0)
  {
    return 0;
  }
  const double q[3] = { world[0] / world[3], world[1] / world[3], world[2] / world[3] };
  double v[3];
  this->Renderer->GetActiveCamera()->GetDirectionOfProjection(v);
  double bounds[6];
  this->Session->GetRestGrid()->GetBounds(bounds);
  const double depth = std::sqrt(std::pow(bounds[1] - bounds[0], 2) +
    std::pow(bounds[3] - bounds[2], 2) + std::pow(bounds[5] - bounds[4], 2));
  double a0[3], b0[3], a1[3], b1[3];
  for (int c = 0; c < 3; ++c)
  {
    a0[c] = p[c] - depth * v[c];
    b0[c] = p[c] + depth * v[c];
    a1[c] = q[c] - depth * v[c];
    b1[c] = q[c] + depth * v[c];
  }
  const vtkIdType severed = this->Session->Cut(a0, b0, a1, b1);
  emit this->CutMade(static_cast<long long>(severed));
  return severed;
}

bool ChainMailObjectView::event(QEvent* event)
{
  const QEvent::Type type = event->type();
  if (type != QEvent::MouseButtonPress && type != QEvent::MouseButtonDblClick &&
    type != QEvent::MouseMove && type != QEvent::MouseButtonRelease)
  {
    return QVTKOpenGLNativeWidget::event(event);
  }
  auto* mouse = static_cast<QMouseEvent*>(event);
  const double ratio = this->devicePixelRatioF();
  const int x = static_cast<int>(mouse->pos().x() * ratio);
  const int y = static_cast<int>((this->height() - 1 - mouse->pos().y()) * ratio);
  // In Scalpel mode the left button only ever cuts: wherever a stroke starts (a double click
  // too), the camera stays.
  if ((type == QEvent::MouseButtonPress || type == QEvent::MouseButtonDblClick) &&
    this->ScalpelOn && mouse->button() == Qt::LeftButton)
  {
    this->CutFrom[0] = x;
    this->CutFrom[1] = y;
    this->Cutting = true;
    return true;
  }
  if (type == QEvent::MouseMove &&
    (this->Cutting || (this->ScalpelOn && (mouse->buttons() & Qt::LeftButton))))
  {
    return true; // the stroke is cut on release; the camera stays
  }
  if (type == QEvent::MouseButtonRelease && this->Cutting && mouse->button() == Qt::LeftButton)
  {
    this->Cutting = false;
    this->CutAlong(this->CutFrom[0], this->CutFrom[1], x, y);
    return true;
  }
  return QVTKOpenGLNativeWidget::event(event);
}

void ChainMailObjectView::OnGrabEvent(vtkObject*, unsigned long event, void* self, void*)
{
  auto* view = static_cast<ChainMailObjectView*>(self);
  switch (event)
  {
    case vtkCommand::StartInteractionEvent:
      emit view->DragStarted();
      break;
    case vtkCommand::InteractionEvent:
    {
      // The geometry of the move, timed apart from the render that follows.
      if (view->Session && view->Session->HasObject())
      {
        vtkNew<vtkTimerLog> timer;
        timer->StartTimer();
        view->Helper->GetGeometryFilter()->Update();
        timer->StopTimer();
        view->Session->RecordGeometryTime(1000.0 * timer->GetElapsedTime());
      }
      emit view->DragMoved();
      break;
    }
    default:
      emit view->DragEnded();
      break;
  }
}

void ChainMailObjectView::OnRenderEvent(vtkObject*, unsigned long event, void* self, void*)
{
  auto* view = static_cast<ChainMailObjectView*>(self);
  if (event == vtkCommand::StartEvent)
  {
    view->RenderStart = vtkTimerLog::GetUniversalTime();
  }
  else if (view->Session)
  {
    view->Session->RecordRenderTime(1000.0 * (vtkTimerLog::GetUniversalTime() - view->RenderStart));
  }
}
