// A fixed 300x300 scene for ChainMail regression images: no multisampling, a camera fixed by
// the caller's bounds (not the deformed data), and the comparison with
// Testing/Data/Baseline/ChainMail<TestName>.png. A missing baseline fails (vtkTesting writes
// the candidate into the build's Testing/Temporary folder).
#ifndef ChainMailRenderingTestScene_h
#define ChainMailRenderingTestScene_h

#include "vtkCamera.h"
#include "vtkNew.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkTesting.h"

#include <gtest/gtest.h>

#include <string>

namespace chainmail_render_test
{
struct Scene
{
  vtkNew<vtkRenderer> Renderer;
  vtkNew<vtkRenderWindow> Window;

  Scene()
  {
    this->Window->SetSize(300, 300);
    this->Window->SetMultiSamples(0);
    this->Window->AddRenderer(this->Renderer);
    this->Renderer->SetBackground(0.1, 0.1, 0.15);
  }

  // Look at `bounds` from `direction` with +z (or `up`) up.
  void SetCamera(const double bounds[6], const double direction[3], const double up[3] = nullptr)
  {
    vtkCamera* camera = this->Renderer->GetActiveCamera();
    camera->SetFocalPoint(0, 0, 0);
    camera->SetPosition(direction);
    const double z[3] = { 0, 0, 1 };
    camera->SetViewUp(up ? up : z);
    camera->SetViewAngle(30);
    this->Renderer->ResetCamera(bounds);
  }

  // Render and compare with the baseline named after the running test.
  int Compare(double threshold = 10.0)
  {
    return this->Compare(
      std::string("ChainMail") + ::testing::UnitTest::GetInstance()->current_test_info()->name(),
      threshold);
  }

  int Compare(const std::string& name, double threshold)
  {
    this->Renderer->ResetCameraClippingRange();
    this->Window->Render();
    const std::string baseline = std::string(CHAINMAIL_BASELINE_DIR) + "/" + name + ".png";
    vtkNew<vtkTesting> testing;
    testing->AddArgument("-T");
    testing->AddArgument(CHAINMAIL_RENDER_TEMP_DIR);
    testing->AddArgument("-V");
    testing->AddArgument(baseline.c_str());
    testing->SetRenderWindow(this->Window);
    return testing->RegressionTest(threshold);
  }
};
}

#endif
