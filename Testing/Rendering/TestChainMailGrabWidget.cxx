// vtkChainMailGrabWidget driven by recorded event logs (vtkInteractorEventRecorder): hover,
// pin, grab, drag, release; the grid must have moved as the filter says and the image must
// match its baseline.
#include "ChainMailRenderingTestScene.h"
#include "ChainMailRenderingTestUtilities.h"

#include "vtkCallbackCommand.h"
#include "vtkChainMailFilter.h"
#include "vtkChainMailGeometryFilter.h"
#include "vtkChainMailGrabRepresentation.h"
#include "vtkChainMailGrabWidget.h"
#include "vtkChainMailLattice.h"
#include "vtkChainMailRenderHelper.h"
#include "vtkInteractorEventRecorder.h"
#include "vtkInteractorObserver.h"
#include "vtkInteractorStyleTrackballCamera.h"
#include "vtkPoints.h"
#include "vtkRenderWindowInteractor.h"
#include "vtkStructuredGrid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>

using namespace chainmail_render_test;

namespace
{
const double Bounds[6] = { 0, 8.6, 0, 8.3, 0, 7.2 };
const double View[3] = { 1.0, -1.7, 1.1 };

// The block of the rendering tests, its surface, the widget on it, and event counters.
struct WidgetScene
{
  Scene View3D;
  vtkSmartPointer<vtkChainMailFilter> Filter;
  vtkNew<vtkChainMailRenderHelper> Helper;
  vtkNew<vtkRenderWindowInteractor> Interactor;
  vtkNew<vtkInteractorStyleTrackballCamera> Style;
  vtkNew<vtkChainMailGrabWidget> Widget;
  vtkNew<vtkChainMailGrabRepresentation> Representation;
  vtkNew<vtkInteractorEventRecorder> Recorder;
  vtkNew<vtkCallbackCommand> Counter;
  std::map<unsigned long, int> Events;

  explicit WidgetScene(int mode = vtkChainMailGeometryFilter::Surface)
  {
    auto grid = MakeGrid(9, 9, 6);
    AddPinnedBottom(grid);
    this->Filter = MakeFilter(grid, "Pinned");
    SetSoftMaterial(this->Filter);
    this->Helper->SetInputConnection(this->Filter->GetOutputPort());
    this->Helper->SetMode(mode);
    this->Helper->SetColorMode(vtkChainMailRenderHelper::Solid);
    this->Helper->AddToRenderer(this->View3D.Renderer);
    this->View3D.SetCamera(Bounds, View);
    this->Interactor->SetRenderWindow(this->View3D.Window);
    this->Interactor->SetInteractorStyle(this->Style);
    this->Representation->SetChainMailFilter(this->Filter);
    this->Representation->SetPickActor(this->Helper->GetActor());
    this->Widget->SetInteractor(this->Interactor);
    this->Widget->SetRepresentation(this->Representation);
    this->Widget->On();
    this->Counter->SetClientData(&this->Events);
    this->Counter->SetCallback([](vtkObject*, unsigned long event, void* events, void*)
      { ++(*static_cast<std::map<unsigned long, int>*>(events))[event]; });
    for (unsigned long e : { vtkCommand::StartInteractionEvent, vtkCommand::InteractionEvent,
           vtkCommand::EndInteractionEvent, vtkCommand::WidgetValueChangedEvent })
    {
      this->Widget->AddObserver(e, this->Counter);
    }
    this->Interactor->Initialize();
    this->View3D.Renderer->ResetCameraClippingRange();
    this->View3D.Window->Render();
    this->Recorder->SetInteractor(this->Interactor);
    this->Recorder->ReadFromInputStringOn();
  }

  ~WidgetScene() { this->Widget->Off(); }

  void Play(const char* log)
  {
    this->Recorder->SetInputString(log);
    this->Recorder->Play();
  }

  // Display position of element (i, j, k) in the current state.
  void Display(int i, int j, int k, double d[3])
  {
    double x[3];
    this->Filter->GetLattice()->GetPoints()->GetPoint(
      this->Filter->GetLattice()->ElementId(i, j, k), x);
    vtkInteractorObserver::ComputeWorldToDisplay(this->View3D.Renderer, x[0], x[1], x[2], d);
  }
};

// Hover the top corner (8, 0, 5) and pin it with 'p'; hover the top centre (4, 4, 5), grab
// it, drag it up and to the right in six mouse moves, release.
const char* GrabLog = "# StreamVersion 1.1\n"
                      "MouseMoveEvent 120 60 0 0 0 0\n"
                      "MouseMoveEvent 178 113 0 0 0 0\n"
                      "KeyPressEvent 178 113 0 112 1 p\n"
                      "CharEvent 178 113 0 112 1 p\n"
                      "KeyReleaseEvent 178 113 0 112 1 p\n"
                      "MouseMoveEvent 150 160 0 0 0 0\n"
                      "MouseMoveEvent 143 176 0 0 0 0\n"
                      "LeftButtonPressEvent 143 176 0 0 0 0\n"
                      "MouseMoveEvent 145 182 0 0 0 0\n"
                      "MouseMoveEvent 147 188 0 0 0 0\n"
                      "MouseMoveEvent 149 194 0 0 0 0\n"
                      "MouseMoveEvent 151 200 0 0 0 0\n"
                      "MouseMoveEvent 153 206 0 0 0 0\n"
                      "MouseMoveEvent 155 212 0 0 0 0\n"
                      "LeftButtonReleaseEvent 155 212 0 0 0 0\n";
}

TEST(Render, GrabWidget)
{
  WidgetScene scene;
  vtkChainMailLattice* lattice = scene.Filter->GetLattice();
  double corner[3], centre[3];
  scene.Display(8, 0, 5, corner);
  scene.Display(4, 4, 5, centre);
  // The log's positions are these elements' display positions under the fixed camera.
  ASSERT_NEAR(corner[0], 178, 2);
  ASSERT_NEAR(corner[1], 113, 2);
  ASSERT_NEAR(centre[0], 143, 2);
  ASSERT_NEAR(centre[1], 176, 2);
  const vtkIdType cornerId = lattice->ElementId(8, 0, 5);
  const vtkIdType centreId = lattice->ElementId(4, 4, 5);
  double cornerRest[3];
  lattice->GetPoints()->GetPoint(cornerId, cornerRest);

  scene.Play(GrabLog);

  // Pinned by 'p', and held by the pin through the drag.
  EXPECT_TRUE(lattice->IsPinned(cornerId));
  EXPECT_EQ(scene.Events[vtkCommand::WidgetValueChangedEvent], 1);
  double cornerNow[3];
  lattice->GetPoints()->GetPoint(cornerId, cornerNow);
  for (int c = 0; c < 3; ++c)
  {
    EXPECT_EQ(cornerNow[c], cornerRest[c]);
  }
  // One grab, one move per mouse move, one release.
  EXPECT_EQ(scene.Events[vtkCommand::StartInteractionEvent], 1);
  EXPECT_EQ(scene.Events[vtkCommand::InteractionEvent], 6);
  EXPECT_EQ(scene.Events[vtkCommand::EndInteractionEvent], 1);
  EXPECT_EQ(scene.Representation->GetNumberOfMoves(), 6);
  EXPECT_EQ(scene.Representation->GetLastGrabbedElement(), centreId);
  EXPECT_EQ(scene.Representation->GetGrabbedElement(), -1);
  EXPECT_FALSE(scene.Widget->IsGrabbing());
  // The element is where the filter's last move put it: the full step reached its target.
  EXPECT_EQ(scene.Representation->GetLastFraction(), 1.0);
  double x[3];
  lattice->GetPoints()->GetPoint(centreId, x);
  const double* target = scene.Representation->GetLastTarget();
  for (int c = 0; c < 3; ++c)
  {
    EXPECT_NEAR(x[c], target[c], 1e-5);
  }
  EXPECT_GT(x[2], 5.5); // dragged up the screen: up in the world
  EXPECT_LE(lattice->GetMaxLimitViolation(), 1e-6);
  EXPECT_EQ(scene.Helper->GetGeometryFilter()->GetTopologyBuildCount(), 1);

  EXPECT_EQ(scene.View3D.Compare(), vtkTesting::PASSED);
}

TEST(Render, GrabWidgetShiftKeepsToOneAxis)
{
  WidgetScene scene;
  vtkChainMailLattice* lattice = scene.Filter->GetLattice();
  const vtkIdType centreId = lattice->ElementId(4, 4, 5);
  double before[3];
  lattice->GetPoints()->GetPoint(centreId, before);
  // A diagonal drag with Shift held (modifier bit 1).
  scene.Play("# StreamVersion 1.1\n"
             "MouseMoveEvent 143 176 1 0 0 0\n"
             "LeftButtonPressEvent 143 176 1 0 0 0\n"
             "MouseMoveEvent 149 180 1 0 0 0\n"
             "MouseMoveEvent 155 184 1 0 0 0\n"
             "MouseMoveEvent 161 188 1 0 0 0\n"
             "LeftButtonReleaseEvent 161 188 1 0 0 0\n");
  ASSERT_EQ(scene.Representation->GetLastGrabbedElement(), centreId);
  double after[3];
  lattice->GetPoints()->GetPoint(centreId, after);
  int moved = 0;
  for (int c = 0; c < 3; ++c)
  {
    moved += std::abs(after[c] - before[c]) > 1e-9;
  }
  EXPECT_EQ(moved, 1);
  EXPECT_LE(lattice->GetMaxLimitViolation(), 1e-6);

  // Pinning the element freezes it; 'p' again frees it. The cursor goes to where the element
  // now is (the constrained drag left it behind the mouse).
  double d[3];
  scene.Display(4, 4, 5, d);
  const std::string x = std::to_string(std::lround(d[0]));
  const std::string y = std::to_string(std::lround(d[1]));
  const std::string y2 = std::to_string(std::lround(d[1]) + 16);
  const std::string hover = "MouseMoveEvent " + x + " " + y + " 0 0 0 0\n";
  const std::string pin = "CharEvent " + x + " " + y + " 0 112 1 p\n";
  scene.Play(("# StreamVersion 1.1\n" + hover + pin).c_str());
  ASSERT_TRUE(lattice->IsPinned(centreId));
  lattice->GetPoints()->GetPoint(centreId, before);
  scene.Play(("# StreamVersion 1.1\n" + hover + "LeftButtonPressEvent " + x + " " + y +
    " 0 0 0 0\nMouseMoveEvent " + x + " " + y2 + " 0 0 0 0\nLeftButtonReleaseEvent " + x + " " +
    y2 + " 0 0 0 0\n" + hover + pin)
               .c_str());
  lattice->GetPoints()->GetPoint(centreId, after);
  for (int c = 0; c < 3; ++c)
  {
    EXPECT_EQ(after[c], before[c]);
  }
  EXPECT_FALSE(lattice->IsPinned(centreId));
}

TEST(Render, GrabWidgetPicksInEveryMode)
{
  for (int mode = vtkChainMailGeometryFilter::Points; mode <= vtkChainMailGeometryFilter::Surface;
       ++mode)
  {
    WidgetScene scene(mode);
    double d[3];
    scene.Display(4, 4, 5, d);
    EXPECT_EQ(scene.Representation->PickElement(
                static_cast<int>(std::lround(d[0])), static_cast<int>(std::lround(d[1]))),
      scene.Filter->GetLattice()->ElementId(4, 4, 5))
      << vtkChainMailGeometryFilter::GetModeAsString(mode);
    // Off the object: nothing.
    EXPECT_EQ(scene.Representation->PickElement(5, 5), -1);
  }
}

TEST(Render, MissingBaselineFails)
{
  // vtkTesting returns NOT_RUN without -V; the scene always passes -V, so a baseline that is
  // not there is a failure (and the candidate image lands in Testing/Temporary).
  WidgetScene scene;
  EXPECT_EQ(scene.View3D.Compare("ChainMailNoSuchBaseline", 10.0), vtkTesting::FAILED);
}
