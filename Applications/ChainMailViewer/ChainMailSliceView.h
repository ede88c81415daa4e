// One slice view of the viewer: an axial, coronal or sagittal plane of the scan, the label
// map over it, and the linked cursor. The image is drawn in voxel-index space scaled by the
// spacing (origin and direction dropped), so slices are whole voxel planes: the view cuts
// along the voxel axis closest to its world axis, and its camera is turned by the scan's
// direction matrix so that anatomy keeps the radiological orientation (LPS world).
#ifndef ChainMailSliceView_h
#define ChainMailSliceView_h

#include <QVTKOpenGLNativeWidget.h>

#include "vtkNew.h"
#include "vtkSmartPointer.h"

class vtkActor;
class vtkGenericOpenGLRenderWindow;
class vtkImageData;
class vtkImageSlice;
class vtkImageSliceMapper;
class vtkImageStack;
class vtkLookupTable;
class vtkPoints;
class vtkPolyData;
class vtkRenderer;

class ChainMailSliceView : public QVTKOpenGLNativeWidget
{
  Q_OBJECT
public:
  // worldAxis: the world axis normal to the slices (2 axial, 1 coronal, 0 sagittal).
  explicit ChainMailSliceView(int worldAxis, QWidget* parent = nullptr);
  ~ChainMailSliceView() override;

  int WorldAxis() const { return this->ViewAxis; }
  // The voxel axis the slices are normal to (the one closest to WorldAxis()).
  int Axis() const { return this->SliceAxis; }
  static QString AxisName(int axis);

  // The image shown (the scan, or the deformed scan); keeps the slice and the camera when
  // the dimensions stay the same. nullptr clears the view.
  void SetImage(vtkImageData* image);
  // The label overlay (same dimensions as the image) and its colours (entry i: label i).
  void SetLabels(vtkImageData* labels, vtkLookupTable* colors);
  void SetOverlayOpacity(double opacity);
  // Whether the label overlay is drawn.
  bool ShowsLabels() const;
  // The label image the overlay shows (in index space; shares the labels' scalars), or null.
  vtkImageData* LabelImage() const;
  double OverlayOpacity() const;
  // Grey-level window of the scan.
  void SetWindowLevel(double window, double level);
  void GetWindowLevel(double& window, double& level) const;
  // Back to the image's full range (what a new image starts with).
  void AutoWindowLevel();

  // The cursor (voxel indices); moves this view's slice to cursor[Axis()].
  void SetCursor(const int ijk[3]);
  void GetCursor(int ijk[3]) const;
  int Slice() const { return this->Cursor[this->SliceAxis]; }
  int NumberOfSlices() const;

  // Active view: a coloured frame.
  void SetActive(bool active);

  void ResetView();
  void RenderNow();
  // Display (widget pixel) position -> voxel indices; false outside the image.
  bool PickVoxel(int x, int y, int ijk[3]);
  vtkRenderer* GetRenderer() { return this->Renderer; }
  vtkGenericOpenGLRenderWindow* GetWindow() { return this->Window; }

signals:
  // Left click or drag on the image at voxel ijk.
  void VoxelClicked(int i, int j, int k);
  // Wheel or keys asked for another slice.
  void SliceStepped(int delta);
  void Activated(int axis);

protected:
  // QVTKOpenGLNativeWidget::event() hands every event to the interactor: the left button and
  // the wheel are taken here before that (picking and slice stepping, not window/level).
  bool event(QEvent* event) override;

private:
  void UpdateSlice();
  void UpdateCursorLines();

  int ViewAxis;
  int SliceAxis;
  double Direction[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
  double Look[3] = { 0, 0, 1 }; // the camera's direction and up in index space
  double Up[3] = { 0, -1, 0 };
  int Cursor[3] = { 0, 0, 0 };
  int Dims[3] = { 0, 0, 0 };
  double Spacing[3] = { 1, 1, 1 };
  bool LeftDown = false;
  bool Active = false;
  vtkNew<vtkGenericOpenGLRenderWindow> Window;
  vtkNew<vtkRenderer> Renderer;
  vtkSmartPointer<vtkImageData> Display;       // the image with origin 0, no direction
  vtkSmartPointer<vtkImageData> LabelsDisplay; // the same for the labels
  vtkNew<vtkImageSliceMapper> ImageMapper;
  vtkNew<vtkImageSlice> ImageSlice;
  vtkNew<vtkImageSliceMapper> LabelMapper;
  vtkNew<vtkImageSlice> LabelSlice;
  double AutoWindow[2] = { 1, 0.5 }; // window, level of the image's full range
  vtkNew<vtkImageStack> Stack;
  vtkNew<vtkPoints> CursorPoints;
  vtkNew<vtkPolyData> CursorLines;
  vtkNew<vtkActor> CursorActor;
};

#endif
