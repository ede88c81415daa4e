#include "ChainMailSliceView.h"

#include "vtkActor.h"
#include "vtkCamera.h"
#include "vtkCellArray.h"
#include "vtkDataArray.h"
#include "vtkGenericOpenGLRenderWindow.h"
#include "vtkImageData.h"
#include "vtkImageProperty.h"
#include "vtkImageSlice.h"
#include "vtkImageSliceMapper.h"
#include "vtkImageStack.h"
#include "vtkInteractorStyleImage.h"
#include "vtkLookupTable.h"
#include "vtkMatrix3x3.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkPolyDataMapper.h"
#include "vtkProperty.h"
#include "vtkRenderWindowInteractor.h"
#include "vtkRenderer.h"

#include <QMouseEvent>
#include <QWheelEvent>

#include <algorithm>
#include <cmath>

namespace
{
// Camera of each world axis (LPS): the direction it looks along and its up vector. Axial
// looks from the feet with anterior up, coronal from the front, sagittal from the left.
const double LookAlong[3][3] = { { -1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } };
const double ViewUp[3][3] = { { 0, 0, 1 }, { 0, 0, 1 }, { 0, -1, 0 } };

// The image in voxel-index space scaled by the spacing: origin 0, identity direction.
vtkSmartPointer<vtkImageData> IndexSpace(vtkImageData* image)
{
  if (!image)
  {
    return nullptr;
  }
  auto out = vtkSmartPointer<vtkImageData>::New();
  out->ShallowCopy(image);
  int extent[6];
  image->GetExtent(extent);
  out->SetExtent(0, extent[1] - extent[0], 0, extent[3] - extent[2], 0, extent[5] - extent[4]);
  out->SetOrigin(0, 0, 0);
  out->SetDirectionMatrix(1, 0, 0, 0, 1, 0, 0, 0, 1);
  return out;
}
}

ChainMailSliceView::ChainMailSliceView(int axis, QWidget* parent)
  : QVTKOpenGLNativeWidget(parent)
  , ViewAxis(std::min(std::max(axis, 0), 2))
  , SliceAxis(ViewAxis)
{
  this->setRenderWindow(this->Window);
  this->Window->AddRenderer(this->Renderer);
  this->Window->SetMultiSamples(0);
  this->Renderer->SetBackground(0, 0, 0);
  this->Renderer->GetActiveCamera()->ParallelProjectionOn();

  std::copy(LookAlong[this->ViewAxis], LookAlong[this->ViewAxis] + 3, this->Look);
  std::copy(ViewUp[this->ViewAxis], ViewUp[this->ViewAxis] + 3, this->Up);
  this->ImageMapper->SetOrientation(this->SliceAxis);
  this->ImageSlice->SetMapper(this->ImageMapper);
  this->ImageSlice->GetProperty()->SetInterpolationTypeToLinear();

  this->LabelMapper->SetOrientation(this->SliceAxis);
  // Labels are coloured through the slice's lookup table, so only the shown plane is mapped.
  this->LabelSlice->SetMapper(this->LabelMapper);
  this->LabelSlice->GetProperty()->SetInterpolationTypeToNearest();
  this->LabelSlice->GetProperty()->SetLayerNumber(1);
  this->LabelSlice->GetProperty()->SetOpacity(0.5);
  this->LabelSlice->VisibilityOff();
  this->Stack->AddImage(this->ImageSlice);
  this->Stack->SetActiveLayer(0);
  this->Stack->VisibilityOff();
  this->Renderer->AddViewProp(this->Stack);

  vtkNew<vtkCellArray> lines;
  this->CursorPoints->SetNumberOfPoints(4);
  for (vtkIdType p = 0; p < 4; ++p)
  {
    this->CursorPoints->SetPoint(p, 0, 0, 0);
  }
  vtkIdType l0[2] = { 0, 1 }, l1[2] = { 2, 3 };
  lines->InsertNextCell(2, l0);
  lines->InsertNextCell(2, l1);
  this->CursorLines->SetPoints(this->CursorPoints);
  this->CursorLines->SetLines(lines);
  vtkNew<vtkPolyDataMapper> cursorMapper;
  cursorMapper->SetInputData(this->CursorLines);
  this->CursorActor->SetMapper(cursorMapper);
  this->CursorActor->GetProperty()->SetColor(1.0, 0.85, 0.1);
  this->CursorActor->GetProperty()->SetLighting(false);
  this->CursorActor->PickableOff();
  this->CursorActor->VisibilityOff();
  this->Renderer->AddActor(this->CursorActor);
  vtkNew<vtkInteractorStyleImage> style;
  this->interactor()->SetInteractorStyle(style);
  this->setFocusPolicy(Qt::StrongFocus);
}

ChainMailSliceView::~ChainMailSliceView() = default;

QString ChainMailSliceView::AxisName(int axis)
{
  switch (axis)
  {
    case 0:
      return QStringLiteral("Sagittal");
    case 1:
      return QStringLiteral("Coronal");
    default:
      return QStringLiteral("Axial");
  }
}

void ChainMailSliceView::SetImage(vtkImageData* image)
{
  int dims[3] = { 0, 0, 0 };
  if (image)
  {
    image->GetDimensions(dims);
  }
  bool sameShape = std::equal(dims, dims + 3, this->Dims);
  this->Display = IndexSpace(image);
  if (!this->Display || dims[0] * dims[1] * dims[2] == 0)
  {
    this->Display = nullptr;
    std::fill(this->Dims, this->Dims + 3, 0);
    this->Stack->VisibilityOff();
    this->CursorActor->VisibilityOff();
    return;
  }
  std::copy(dims, dims + 3, this->Dims);
  image->GetSpacing(this->Spacing);
  // The voxel axis closest to the view's world axis, and the camera in index space (D^T v).
  const double* d = image->GetDirectionMatrix()->GetData();
  double direction[9];
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 3; ++c)
    {
      direction[3 * r + c] = d[3 * r + c];
    }
  }
  if (!std::equal(direction, direction + 9, this->Direction))
  {
    sameShape = false;
    std::copy(direction, direction + 9, this->Direction);
  }
  int best = 0;
  for (int a = 1; a < 3; ++a)
  {
    if (std::abs(direction[3 * this->ViewAxis + a]) >
      std::abs(direction[3 * this->ViewAxis + best]))
    {
      best = a;
    }
  }
  this->SliceAxis = best;
  this->ImageMapper->SetOrientation(best);
  this->LabelMapper->SetOrientation(best);
  for (int a = 0; a < 3; ++a)
  {
    this->Look[a] = this->Up[a] = 0.0;
    for (int w = 0; w < 3; ++w)
    {
      this->Look[a] += direction[3 * w + a] * LookAlong[this->ViewAxis][w];
      this->Up[a] += direction[3 * w + a] * ViewUp[this->ViewAxis][w];
    }
  }
  this->ImageMapper->SetInputData(this->Display);
  this->Stack->VisibilityOn();
  this->CursorActor->VisibilityOn();
  if (!sameShape)
  {
    double range[2];
    image->GetScalarRange(range);
    this->AutoWindow[0] = std::max(range[1] - range[0], 1e-6);
    this->AutoWindow[1] = 0.5 * (range[0] + range[1]);
    this->AutoWindowLevel();
    for (int a = 0; a < 3; ++a)
    {
      this->Cursor[a] = dims[a] / 2;
    }
    this->UpdateSlice();
    this->ResetView();
  }
  else
  {
    this->UpdateSlice();
  }
}

void ChainMailSliceView::SetLabels(vtkImageData* labels, vtkLookupTable* colors)
{
  int dims[3] = { 0, 0, 0 };
  if (labels)
  {
    labels->GetDimensions(dims);
  }
  if (!labels || !colors || !std::equal(dims, dims + 3, this->Dims))
  {
    this->LabelsDisplay = nullptr;
    this->LabelSlice->VisibilityOff();
    this->Stack->RemoveImage(this->LabelSlice);
    return;
  }
  this->LabelsDisplay = IndexSpace(labels);
  this->LabelMapper->SetInputData(this->LabelsDisplay);
  this->LabelSlice->GetProperty()->SetLookupTable(colors);
  this->LabelSlice->GetProperty()->UseLookupTableScalarRangeOn();
  this->LabelSlice->VisibilityOn();
  if (!this->Stack->HasImage(this->LabelSlice))
  {
    this->Stack->AddImage(this->LabelSlice);
  }
  this->UpdateSlice();
}

vtkImageData* ChainMailSliceView::LabelImage() const
{
  return this->LabelsDisplay;
}

bool ChainMailSliceView::ShowsLabels() const
{
  return this->LabelsDisplay && this->LabelSlice->GetVisibility() &&
    this->Stack->HasImage(this->LabelSlice);
}

void ChainMailSliceView::SetOverlayOpacity(double opacity)
{
  this->LabelSlice->GetProperty()->SetOpacity(std::min(std::max(opacity, 0.0), 1.0));
}

double ChainMailSliceView::OverlayOpacity() const
{
  return this->LabelSlice->GetProperty()->GetOpacity();
}

void ChainMailSliceView::GetWindowLevel(double& window, double& level) const
{
  window = this->ImageSlice->GetProperty()->GetColorWindow();
  level = this->ImageSlice->GetProperty()->GetColorLevel();
}

void ChainMailSliceView::AutoWindowLevel()
{
  this->SetWindowLevel(this->AutoWindow[0], this->AutoWindow[1]);
}

void ChainMailSliceView::SetWindowLevel(double window, double level)
{
  this->ImageSlice->GetProperty()->SetColorWindow(window);
  this->ImageSlice->GetProperty()->SetColorLevel(level);
}

void ChainMailSliceView::SetCursor(const int ijk[3])
{
  for (int a = 0; a < 3; ++a)
  {
    this->Cursor[a] = this->Dims[a] > 0 ? std::min(std::max(ijk[a], 0), this->Dims[a] - 1) : 0;
  }
  this->UpdateSlice();
}

void ChainMailSliceView::GetCursor(int ijk[3]) const
{
  std::copy(this->Cursor, this->Cursor + 3, ijk);
}

int ChainMailSliceView::NumberOfSlices() const
{
  return this->Dims[this->SliceAxis];
}

void ChainMailSliceView::SetActive(bool active)
{
  this->Active = active;
  if (active)
  {
    this->Renderer->SetBackground(0.08, 0.12, 0.22);
  }
  else
  {
    this->Renderer->SetBackground(0, 0, 0);
  }
}

void ChainMailSliceView::UpdateSlice()
{
  if (!this->Display)
  {
    return;
  }
  int slice = this->Cursor[this->SliceAxis];
  this->ImageMapper->SetSliceNumber(slice);
  this->LabelMapper->SetSliceNumber(slice);
  this->UpdateCursorLines();
}

void ChainMailSliceView::UpdateCursorLines()
{
  const int a = this->SliceAxis;
  const int u = (a + 1) % 3, v = (a + 2) % 3;
  double c[3], lo[3], hi[3];
  for (int d = 0; d < 3; ++d)
  {
    c[d] = this->Cursor[d] * this->Spacing[d];
    lo[d] = -0.5 * this->Spacing[d];
    hi[d] = (this->Dims[d] - 0.5) * this->Spacing[d];
  }
  // In front of the slice, toward the camera.
  c[a] -= (this->Look[a] >= 0 ? 1.0 : -1.0) * 0.5 * this->Spacing[a];
  double p[3];
  std::copy(c, c + 3, p);
  p[u] = lo[u];
  this->CursorPoints->SetPoint(0, p);
  p[u] = hi[u];
  this->CursorPoints->SetPoint(1, p);
  std::copy(c, c + 3, p);
  p[v] = lo[v];
  this->CursorPoints->SetPoint(2, p);
  p[v] = hi[v];
  this->CursorPoints->SetPoint(3, p);
  this->CursorPoints->Modified();
}

void ChainMailSliceView::ResetView()
{
  if (!this->Display)
  {
    return;
  }
  double center[3], half = 0.0;
  const int a = this->SliceAxis;
  for (int d = 0; d < 3; ++d)
  {
    center[d] = 0.5 * (this->Dims[d] - 1) * this->Spacing[d];
    if (d != a)
    {
      half = std::max(half, 0.5 * this->Dims[d] * this->Spacing[d]);
    }
  }
  vtkCamera* camera = this->Renderer->GetActiveCamera();
  double distance = 4.0 * half + 1.0;
  camera->SetFocalPoint(center);
  camera->SetPosition(center[0] - this->Look[0] * distance, center[1] - this->Look[1] * distance,
    center[2] - this->Look[2] * distance);
  camera->SetViewUp(this->Up);
  camera->SetParallelScale(1.05 * half);
  this->Renderer->ResetCameraClippingRange();
}

void ChainMailSliceView::RenderNow()
{
  if (this->Display)
  {
    this->Renderer->ResetCameraClippingRange();
  }
  this->Window->Render();
}

bool ChainMailSliceView::PickVoxel(int x, int y, int ijk[3])
{
  if (!this->Display)
  {
    return false;
  }
  const double ratio = this->devicePixelRatioF();
  this->Renderer->SetDisplayPoint(x * ratio, (this->height() - 1 - y) * ratio, 0.0);
  this->Renderer->DisplayToWorld();
  double world[4];
  this->Renderer->GetWorldPoint(world);
  if (world[3] == 0.0)
  {
    return false;
  }
  for (int d = 0; d < 3; ++d)
  {
    if (d == this->SliceAxis)
    {
      ijk[d] = this->Cursor[d];
      continue;
    }
    ijk[d] = static_cast<int>(std::lround(world[d] / world[3] / this->Spacing[d]));
    if (ijk[d] < 0 || ijk[d] >= this->Dims[d])
    {
      return false;
    }
  }
  return true;
}

bool ChainMailSliceView::event(QEvent* event)
{
  switch (event->type())
  {
    case QEvent::MouseButtonPress:
    case QEvent::MouseButtonDblClick:
    {
      auto* mouse = static_cast<QMouseEvent*>(event);
      emit this->Activated(this->ViewAxis);
      if (mouse->button() != Qt::LeftButton)
      {
        break;
      }
      this->LeftDown = true;
      int ijk[3];
      if (this->PickVoxel(mouse->x(), mouse->y(), ijk))
      {
        emit this->VoxelClicked(ijk[0], ijk[1], ijk[2]);
      }
      return true;
    }
    case QEvent::MouseMove:
    {
      if (!this->LeftDown)
      {
        break;
      }
      auto* mouse = static_cast<QMouseEvent*>(event);
      int ijk[3];
      if (this->PickVoxel(mouse->x(), mouse->y(), ijk))
      {
        emit this->VoxelClicked(ijk[0], ijk[1], ijk[2]);
      }
      return true;
    }
    case QEvent::MouseButtonRelease:
      if (static_cast<QMouseEvent*>(event)->button() == Qt::LeftButton)
      {
        this->LeftDown = false;
        return true;
      }
      break;
    case QEvent::Wheel:
    {
      int steps = static_cast<QWheelEvent*>(event)->angleDelta().y() / 120;
      if (steps != 0)
      {
        emit this->Activated(this->ViewAxis);
        emit this->SliceStepped(steps);
      }
      return true;
    }
    default:
      break;
  }
  return QVTKOpenGLNativeWidget::event(event);
}
