// Scan to ChainMail object: segmentation, the image-to-grid filter, the deformation on a scan
// grid, and the deformed image.
#include "ChainMailScanPhantom.h"

#include "vtkCallbackCommand.h"
#include "vtkChainMailDeformedImage.h"
#include "vtkChainMailFilter.h"
#include "vtkChainMailImageToGrid.h"
#include "vtkChainMailLattice.h"
#include "vtkChainMailScanSegmentation.h"
#include "vtkChainMailTissueTable.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkMatrix3x3.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkOutputWindow.h"
#include "vtkPointData.h"
#include "vtkShortArray.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkStructuredGrid.h"
#include "vtkUnsignedCharArray.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace chainmail_test;

namespace
{
vtkSmartPointer<vtkImageData> Segment(vtkChainMailScanSegmentation* s, vtkImageData* scan)
{
  s->SetInputData(scan);
  s->Update();
  EXPECT_EQ(s->GetLastError(), "");
  return s->GetOutput();
}

double Label(vtkImageData* labels, int i, int j, int k)
{
  return labels->GetPointData()->GetScalars()->GetComponent(
    labels->ComputePointId(std::array<int, 3>{ i, j, k }.data()), 0);
}

long Count(vtkImageData* labels, double value)
{
  vtkDataArray* a = labels->GetPointData()->GetScalars();
  long n = 0;
  for (vtkIdType p = 0; p < a->GetNumberOfTuples(); ++p)
  {
    n += a->GetComponent(p, 0) == value;
  }
  return n;
}

// An image of `dims` with value `background` and boxes [lo, hi] (voxel indices) of values.
struct Box
{
  int Lo[3], Hi[3];
  short Value;
};
vtkSmartPointer<vtkImageData> Boxes(const int dims[3], short background, std::vector<Box> boxes)
{
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(dims);
  vtkNew<vtkShortArray> v;
  v->SetNumberOfTuples(static_cast<vtkIdType>(dims[0]) * dims[1] * dims[2]);
  v->FillValue(background);
  for (const Box& b : boxes)
  {
    for (int k = b.Lo[2]; k <= b.Hi[2]; ++k)
      for (int j = b.Lo[1]; j <= b.Hi[1]; ++j)
        for (int i = b.Lo[0]; i <= b.Hi[0]; ++i)
          v->SetValue(i + dims[0] * (j + dims[1] * k), b.Value);
  }
  image->GetPointData()->SetScalars(v);
  return image;
}
}

TEST(Segmentation, ThresholdRulesLaterWins)
{
  vtkSmartPointer<vtkImageData> ct = MakeCTPhantom();
  vtkNew<vtkChainMailScanSegmentation> s;
  s->AddThreshold(-500, 2000, 1);
  s->AddThreshold(0, 100, 2); // soft tissue overrides the first rule
  vtkSmartPointer<vtkImageData> labels = Segment(s, ct);
  vtkDataArray* hu = ct->GetPointData()->GetScalars();
  vtkDataArray* l = labels->GetPointData()->GetScalars();
  EXPECT_EQ(l->GetDataType(), VTK_UNSIGNED_CHAR);
  for (vtkIdType p = 0; p < hu->GetNumberOfTuples(); ++p)
  {
    const double v = hu->GetComponent(p, 0);
    const double expected = (v >= 0 && v < 100) ? 2 : (v >= -500 && v < 2000) ? 1 : 0;
    ASSERT_EQ(l->GetComponent(p, 0), expected) << p;
  }
  // Geometry is the scan's.
  EXPECT_EQ(labels->GetSpacing()[2], ct->GetSpacing()[2]);
  EXPECT_EQ(labels->GetOrigin()[0], ct->GetOrigin()[0]);
  s->RemoveAllThresholds();
  s->AddThreshold(0, 1000, 300);
  EXPECT_EQ(Segment(s, ct)->GetPointData()->GetScalars()->GetDataType(), VTK_UNSIGNED_SHORT);
}

TEST(Segmentation, CTPresetLabelsMaterials)
{
  vtkSmartPointer<vtkImageData> ct = MakeCTPhantom();
  vtkNew<vtkChainMailScanSegmentation> s;
  s->SetMethodToCTPreset();
  vtkSmartPointer<vtkImageData> labels = Segment(s, ct);
  vtkSmartPointer<vtkImageData> expected = PhantomLabels(ct);
  for (int value = 0; value <= 3; ++value)
  {
    EXPECT_EQ(Count(labels, value), Count(expected, value)) << value;
    EXPECT_GT(Count(labels, value), 0) << value;
  }
}

TEST(Segmentation, OtsuSeparatesThreeClasses)
{
  const int dims[3] = { 20, 20, 10 };
  std::mt19937 rng(3);
  vtkSmartPointer<vtkImageData> image =
    Boxes(dims, 10, { { { 2, 2, 2 }, { 8, 17, 7 }, 100 }, { { 11, 2, 2 }, { 17, 17, 7 }, 200 } });
  // Noise that keeps the classes apart.
  vtkDataArray* v = image->GetPointData()->GetScalars();
  std::uniform_int_distribution<int> noise(-8, 8);
  for (vtkIdType p = 0; p < v->GetNumberOfTuples(); ++p)
  {
    v->SetComponent(p, 0, v->GetComponent(p, 0) + noise(rng));
  }
  vtkNew<vtkChainMailScanSegmentation> s;
  s->SetMethodToOtsu();
  s->SetNumberOfOtsuThresholds(2);
  vtkSmartPointer<vtkImageData> labels = Segment(s, image);
  EXPECT_EQ(Count(labels, 1), 7 * 16 * 6);
  EXPECT_EQ(Count(labels, 2), 7 * 16 * 6);
  EXPECT_EQ(Label(labels, 0, 0, 0), 0);
  EXPECT_EQ(Label(labels, 5, 5, 5), 1);
  EXPECT_EQ(Label(labels, 14, 5, 5), 2);
}

TEST(Segmentation, RegionGrowingKeepsTheSeedsComponent)
{
  const int dims[3] = { 20, 12, 10 };
  // Two blobs of the same intensity; the seed is in the first.
  vtkSmartPointer<vtkImageData> image =
    Boxes(dims, 0, { { { 1, 1, 1 }, { 6, 9, 8 }, 50 }, { { 10, 1, 1 }, { 18, 9, 8 }, 55 } });
  vtkNew<vtkChainMailScanSegmentation> s;
  s->SetMethodToConnectedThreshold();
  s->SetSeed(3, 3, 3);
  s->SetSeedLower(40);
  s->SetSeedUpper(60);
  s->SetSeedLabel(4);
  vtkSmartPointer<vtkImageData> labels = Segment(s, image);
  EXPECT_EQ(Count(labels, 4), 6 * 9 * 8);
  EXPECT_EQ(Label(labels, 12, 3, 3), 0);

  s->SetMethodToConfidenceConnected();
  s->SetSeed(14, 5, 5);
  s->SetConfidenceMultiplier(2.5);
  labels = Segment(s, image);
  EXPECT_EQ(Count(labels, 4), 9 * 9 * 8);
  EXPECT_EQ(Label(labels, 3, 3, 3), 0);

  s->SetSeed(30, 0, 0);
  s->SetInputData(image);
  s->Update();
  EXPECT_NE(s->GetLastError().find("outside the image of 20x12x10"), std::string::npos)
    << s->GetLastError();
  EXPECT_EQ(s->GetOutput()->GetNumberOfPoints(), 0);
}

TEST(Segmentation, FillHolesAndLargestComponent)
{
  const int dims[3] = { 24, 14, 14 };
  // A shell of label 2 around a cavity of value 0 (enclosed), a bar of label 1 through it, a
  // small separate blob.
  vtkSmartPointer<vtkImageData> image = Boxes(dims, 0,
    { { { 1, 1, 1 }, { 12, 12, 12 }, 20 }, { { 4, 4, 4 }, { 9, 9, 9 }, 0 },
      { { 4, 6, 6 }, { 9, 7, 7 }, 10 }, { { 18, 2, 2 }, { 20, 4, 4 }, 20 } });
  vtkNew<vtkChainMailScanSegmentation> s;
  s->AddThreshold(5, 15, 1);
  s->AddThreshold(15, 25, 2);
  vtkSmartPointer<vtkImageData> plain = Segment(s, image);
  const long cavity = 6 * 6 * 6 - 6 * 2 * 2;
  EXPECT_EQ(Count(plain, 0), 24 * 14 * 14 - 12 * 12 * 12 - 27 + cavity);

  s->FillHolesOn();
  vtkSmartPointer<vtkImageData> filled = Segment(s, image);
  EXPECT_EQ(Count(filled, 0), 24 * 14 * 14 - 12 * 12 * 12 - 27);
  // Each hole voxel takes a neighbouring label: next to the bar it is 1, next to the shell 2.
  EXPECT_EQ(Label(filled, 6, 5, 6), 1);
  EXPECT_EQ(Label(filled, 4, 4, 4), 2);
  EXPECT_EQ(Count(filled, 1) + Count(filled, 2), 12 * 12 * 12 + 27);

  s->KeepLargestComponentOn();
  vtkSmartPointer<vtkImageData> largest = Segment(s, image);
  EXPECT_EQ(Label(largest, 19, 3, 3), 0);
  EXPECT_EQ(Count(largest, 0), 24 * 14 * 14 - 12 * 12 * 12);
}

TEST(Segmentation, SmoothingRemovesSpeckle)
{
  const int dims[3] = { 16, 16, 16 };
  vtkSmartPointer<vtkImageData> image = Boxes(dims, 0, { { { 4, 4, 4 }, { 11, 11, 11 }, 100 } });
  // Isolated bright voxels outside the box.
  vtkDataArray* v = image->GetPointData()->GetScalars();
  for (int n = 0; n < 5; ++n)
  {
    v->SetComponent(1 + 3 * n + 16 * (1 + 16 * 1), 0, 100);
  }
  vtkNew<vtkChainMailScanSegmentation> s;
  s->AddThreshold(50, 1000, 1);
  EXPECT_EQ(Count(Segment(s, image), 1), 8 * 8 * 8 + 5);
  s->SetSmoothingSigma(1.0);
  vtkSmartPointer<vtkImageData> smooth = Segment(s, image);
  EXPECT_EQ(Label(smooth, 1, 1, 1), 0);
  EXPECT_EQ(Label(smooth, 7, 7, 7), 1);
}

TEST(ImageToGrid, PointsAreTheVoxelsWorldPositions)
{
  PhantomGeometry g;
  const double d[9] = { 1, 0, 0, 0, 0.8, -0.6, 0, 0.6, 0.8 }; // oblique but j near +y
  std::copy(d, d + 9, g.Direction);
  vtkSmartPointer<vtkImageData> ct = MakeCTPhantom(g);
  vtkNew<vtkChainMailImageToGrid> build;
  build->SetInputData(ct);
  build->Update();
  vtkStructuredGrid* grid = build->GetOutput();
  ASSERT_EQ(build->GetLastError(), "");
  int dims[3];
  grid->GetDimensions(dims);
  EXPECT_EQ(dims[0], 24);
  EXPECT_EQ(dims[1], 20);
  EXPECT_EQ(dims[2], 16);
  vtkDataArray* intensity = grid->GetPointData()->GetArray("Intensity");
  ASSERT_NE(intensity, nullptr);
  EXPECT_EQ(intensity->GetDataType(), VTK_SHORT);
  // Full resolution shares the scan's memory.
  EXPECT_EQ(intensity->GetVoidPointer(0), ct->GetPointData()->GetScalars()->GetVoidPointer(0));
  EXPECT_EQ(grid->GetPointData()->GetArray("Label"), nullptr);
  EXPECT_NE(grid->GetPointData()->GetArray("Color"), nullptr);
  for (int k = 0; k < dims[2]; k += 3)
    for (int j = 0; j < dims[1]; j += 2)
      for (int i = 0; i < dims[0]; ++i)
      {
        double expected[3], actual[3];
        ct->TransformIndexToPhysicalPoint(i, j, k, expected);
        grid->GetPoint(i + dims[0] * (j + dims[1] * k), actual);
        for (int c = 0; c < 3; ++c)
        {
          ASSERT_NEAR(actual[c], expected[c], 1e-4);
        }
      }
}

TEST(ImageToGrid, StrideCropAndTargetCount)
{
  vtkSmartPointer<vtkImageData> ct = MakeCTPhantom();
  vtkSmartPointer<vtkImageData> labels = PhantomLabels(ct);
  vtkNew<vtkChainMailImageToGrid> build;
  build->SetInputData(ct);
  build->SetLabelsData(labels);
  build->SetStride(2, 3, 1);
  build->SetVOI(3, 20, 2, 18, 4, 9);
  build->Update();
  ASSERT_EQ(build->GetLastError(), "");
  vtkStructuredGrid* grid = build->GetOutput();
  int dims[3];
  grid->GetDimensions(dims);
  EXPECT_EQ(dims[0], 9); // 3, 5, ..., 19
  EXPECT_EQ(dims[1], 6); // 2, 5, ..., 17
  EXPECT_EQ(dims[2], 6); // 4..9
  vtkDataArray* label = grid->GetPointData()->GetArray("Label");
  vtkDataArray* mask = grid->GetPointData()->GetArray("Mask");
  vtkDataArray* intensity = grid->GetPointData()->GetArray("Intensity");
  ASSERT_TRUE(label && mask && intensity);
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i)
      {
        const vtkIdType p = i + dims[0] * (j + dims[1] * k);
        const int voxel[3] = { 3 + 2 * i, 2 + 3 * j, 4 + k };
        const vtkIdType v = ct->ComputePointId(const_cast<int*>(voxel));
        ASSERT_EQ(
          intensity->GetComponent(p, 0), ct->GetPointData()->GetScalars()->GetComponent(v, 0));
        ASSERT_EQ(
          label->GetComponent(p, 0), labels->GetPointData()->GetScalars()->GetComponent(v, 0));
        ASSERT_EQ(mask->GetComponent(p, 0), label->GetComponent(p, 0) != 0 ? 1 : 0);
        double expected[3], actual[3];
        ct->TransformIndexToPhysicalPoint(voxel[0], voxel[1], voxel[2], expected);
        grid->GetPoint(p, actual);
        ASSERT_NEAR(actual[0], expected[0], 1e-5);
        ASSERT_NEAR(actual[2], expected[2], 1e-5);
      }

  build->RemoveVOI();
  build->SetStride(1, 1, 1);
  build->CropToLabelsOn();
  build->Update();
  const int* region = build->GetRegion();
  int box[6] = { 99, -1, 99, -1, 99, -1 };
  for (int k = 0; k < 16; ++k)
    for (int j = 0; j < 20; ++j)
      for (int i = 0; i < 24; ++i)
        if (Label(labels, i, j, k) != 0)
        {
          const int ijk[3] = { i, j, k };
          for (int a = 0; a < 3; ++a)
          {
            box[2 * a] = std::min(box[2 * a], ijk[a]);
            box[2 * a + 1] = std::max(box[2 * a + 1], ijk[a]);
          }
        }
  for (int c = 0; c < 6; ++c)
  {
    EXPECT_EQ(region[c], box[c]) << c;
  }

  build->CropToLabelsOff();
  build->SetTargetElementCount(1000);
  build->Update();
  EXPECT_EQ(build->GetStrideUsed()[0], 2); // 12 x 10 x 8 = 960; stride 1 is 7680
  EXPECT_LE(build->GetOutput()->GetNumberOfPoints(), 1000);
}

TEST(ImageToGrid, FlippedDirectionGivesAxesAlongWorldAxes)
{
  PhantomGeometry g;
  const double d[9] = { -1, 0, 0, 0, 0, 1, 0, -1, 0 }; // image i along -x, j along -z, k along +y
  std::copy(d, d + 9, g.Direction);
  vtkSmartPointer<vtkImageData> ct = MakeCTPhantom(g);
  vtkNew<vtkChainMailImageToGrid> build;
  build->SetInputData(ct);
  build->SetLabelsData(PhantomLabels(ct));
  build->Update();
  vtkStructuredGrid* grid = build->GetOutput();
  int dims[3];
  grid->GetDimensions(dims);
  EXPECT_EQ(dims[0], 24);
  EXPECT_EQ(dims[1], 16); // image axis k runs along world +y
  EXPECT_EQ(dims[2], 20);
  EXPECT_EQ(build->GetGridAxis()[0], -1);
  EXPECT_EQ(build->GetGridAxis()[1], -3);
  EXPECT_EQ(build->GetGridAxis()[2], 2);
  // Neighbours along grid i, j, k step along +x, +y, +z.
  double a[3], b[3];
  for (int axis = 0; axis < 3; ++axis)
  {
    const vtkIdType step[3] = { 1, dims[0], static_cast<vtkIdType>(dims[0]) * dims[1] };
    grid->GetPoint(0, a);
    grid->GetPoint(step[axis], b);
    EXPECT_GT(b[axis] - a[axis], 0.5) << axis;
  }
  // The ChainMail filter takes it.
  vtkNew<vtkChainMailFilter> chainmail;
  chainmail->SetInputConnection(build->GetOutputPort());
  chainmail->SetLabelArrayName("Label");
  chainmail->Update();
  EXPECT_TRUE(chainmail->GetLattice()->IsInitialized()) << chainmail->GetLastError();
}

TEST(ImageToGrid, AlignAxesOffKeepsTheImageOrder)
{
  PhantomGeometry g;
  const double d[9] = { -1, 0, 0, 0, 0, 1, 0, -1, 0 };
  std::copy(d, d + 9, g.Direction);
  vtkSmartPointer<vtkImageData> ct = MakeCTPhantom(g);
  vtkNew<vtkChainMailImageToGrid> build;
  build->SetInputData(ct);
  build->AlignAxesOff();
  build->Update();
  vtkStructuredGrid* grid = build->GetOutput();
  int dims[3], image[3];
  grid->GetDimensions(dims);
  ct->GetDimensions(image);
  EXPECT_EQ(dims[0], image[0]);
  EXPECT_EQ(dims[1], image[1]);
  EXPECT_EQ(dims[2], image[2]);
  EXPECT_EQ(build->GetGridAxis()[0], 1);
  EXPECT_EQ(build->GetGridAxis()[1], 2);
  EXPECT_EQ(build->GetGridAxis()[2], 3);
  // Grid point p is voxel p, at the voxel's world position (image i runs along -x).
  double a[3], b[3];
  for (const vtkIdType p : { vtkIdType(0), vtkIdType(5), ct->GetNumberOfPoints() - 1 })
  {
    grid->GetPoint(p, a);
    ct->GetPoint(p, b);
    for (int c = 0; c < 3; ++c)
    {
      EXPECT_NEAR(a[c], b[c], 1e-4) << p << " " << c;
    }
  }
  grid->GetPoint(0, a);
  grid->GetPoint(1, b);
  EXPECT_LT(b[0] - a[0], -0.5);
}

TEST(ImageToGrid, GeometryToleranceIsRelativeToTheSpacing)
{
  vtkSmartPointer<vtkImageData> ct = MakeCTPhantom();
  vtkSmartPointer<vtkImageData> labels = PhantomLabels(ct);
  labels->SetSpacing(0.8, 0.9, 1.5 * (1 + 1e-2)); // 1% off along k
  vtkNew<vtkChainMailImageToGrid> build;
  build->SetInputData(ct);
  build->SetLabelsData(labels);
  build->Update();
  EXPECT_NE(build->GetLastError().find("spacing"), std::string::npos) << build->GetLastError();
  build->SetGeometryTolerance(2e-2);
  build->Update();
  EXPECT_EQ(build->GetLastError(), "");
  EXPECT_EQ(build->GetOutput()->GetNumberOfPoints(), ct->GetNumberOfPoints());
  build->SetGeometryTolerance(5.0); // clamped to 1
  EXPECT_EQ(build->GetGeometryTolerance(), 1.0);
}

TEST(ImageToGrid, LabelGeometryIsChecked)
{
  vtkSmartPointer<vtkImageData> ct = MakeCTPhantom();
  vtkSmartPointer<vtkImageData> labels = PhantomLabels(ct);
  labels->SetSpacing(0.8, 0.9, 1.6);
  vtkNew<vtkChainMailImageToGrid> build;
  build->SetInputData(ct);
  build->SetLabelsData(labels);
  build->Update();
  EXPECT_NE(build->GetLastError().find("its spacing 0.8,0.9,1.6 differs from 0.8,0.9,1.5"),
    std::string::npos)
    << build->GetLastError();
  EXPECT_EQ(build->GetOutput()->GetNumberOfPoints(), 0);
  // Within the tolerance it is the same geometry.
  labels->SetSpacing(0.8, 0.9, 1.5 * (1 + 1e-5));
  build->Modified();
  build->Update();
  EXPECT_EQ(build->GetLastError(), "");
}

TEST(ImageToGrid, ResampledLabelsAreNearestNeighbour)
{
  vtkSmartPointer<vtkImageData> ct = MakeCTPhantom();
  vtkSmartPointer<vtkImageData> full = PhantomLabels(ct);
  // Labels at half resolution: voxel (i, j, k) of the map is voxel (2i, 2j, 2k) of the scan.
  auto half = vtkSmartPointer<vtkImageData>::New();
  half->SetDimensions(12, 10, 8);
  double spacing[3];
  ct->GetSpacing(spacing);
  half->SetSpacing(2 * spacing[0], 2 * spacing[1], 2 * spacing[2]);
  half->SetOrigin(ct->GetOrigin());
  vtkNew<vtkUnsignedCharArray> l;
  l->SetNumberOfTuples(12 * 10 * 8);
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 12; ++i)
        l->SetValue(
          i + 12 * (j + 10 * k), static_cast<unsigned char>(Label(full, 2 * i, 2 * j, 2 * k)));
  half->GetPointData()->SetScalars(l);
  vtkNew<vtkChainMailImageToGrid> build;
  build->SetInputData(ct);
  build->SetLabelsData(half);
  build->Update();
  EXPECT_NE(build->GetLastError().find("does not match the scan"), std::string::npos);
  build->ResampleLabelsOn();
  build->Update();
  ASSERT_EQ(build->GetLastError(), "");
  vtkDataArray* label = build->GetOutput()->GetPointData()->GetArray("Label");
  for (int k = 0; k < 16; ++k)
    for (int j = 0; j < 20; ++j)
      for (int i = 0; i < 24; ++i)
      {
        // Nearest: round(i / 2), ties up (0.5 rounds away from the lower voxel).
        const int li = std::min(11, (i + 1) / 2), lj = std::min(9, (j + 1) / 2),
                  lk = std::min(7, (k + 1) / 2);
        const double expected = (i + 1) / 2 > 11 || (j + 1) / 2 > 9 || (k + 1) / 2 > 7
          ? 0
          : l->GetValue(li + 12 * (lj + 10 * lk));
        ASSERT_EQ(label->GetComponent(i + 24 * (j + 20 * k), 0), expected)
          << i << " " << j << " " << k;
      }
}

TEST(ImageToGrid, TooLargeGridIsRefused)
{
  vtkSmartPointer<vtkImageData> ct = MakeCTPhantom();
  vtkNew<vtkChainMailImageToGrid> build;
  build->SetInputData(ct);
  build->SetMaximumBytes(10000);
  build->Update();
  EXPECT_NE(build->GetLastError().find("A grid of 24x20x16 elements needs 127.5 KiB, more than "
                                       "the 9.8 KiB allowed"),
    std::string::npos)
    << build->GetLastError();
  build->SetMaximumBytes(0);
  build->SetStride(0, 1, 1);
  build->Update();
  EXPECT_NE(build->GetLastError().find("Stride 0"), std::string::npos);
  build->SetStride(1, 1, 1);
  build->SetVOI(0, 30, 0, 5, 0, 5);
  build->Update();
  EXPECT_NE(build->GetLastError().find("Crop 0..30 along axis 0 is outside the image's 0..23"),
    std::string::npos)
    << build->GetLastError();
}

TEST(ImageToGrid, TissueColoursAndDeformation)
{
  vtkSmartPointer<vtkImageData> ct = MakeCTPhantom();
  vtkNew<vtkChainMailTissueTable> table;
  ASSERT_TRUE(table->ReadJSON(CHAINMAIL_SOURCE_DIR "/Data/tissues/ct.json"))
    << table->GetLastError();
  // The pull below carries the rigid bone rod along: free the bone ct.json anchors (issue 14;
  // the anchored case is tested in Testing/Unit/TestChainMailAnchored.cxx).
  vtkChainMailTissueTable::Tissue rod = *table->FindTissue(3);
  ASSERT_TRUE(rod.Anchored);
  rod.Anchored = false;
  ASSERT_TRUE(table->SetTissue(rod));
  vtkNew<vtkChainMailScanSegmentation> segment;
  segment->SetMethodToCTPreset();
  segment->SetInputData(ct);
  vtkNew<vtkChainMailImageToGrid> build;
  build->SetInputData(ct);
  build->SetLabelsConnection(segment->GetOutputPort());
  build->SetTissueTable(table);
  build->CropToLabelsOn();
  vtkNew<vtkChainMailFilter> chainmail;
  chainmail->SetInputConnection(build->GetOutputPort());
  chainmail->SetLabelArrayName("Label");
  chainmail->SetTissueTable(table);
  chainmail->Update();
  ASSERT_TRUE(chainmail->GetLattice()->IsInitialized()) << chainmail->GetLastError();
  vtkStructuredGrid* grid = build->GetOutput();
  vtkDataArray* color = grid->GetPointData()->GetArray("Color");
  vtkDataArray* label = grid->GetPointData()->GetArray("Label");
  for (vtkIdType p = 0; p < grid->GetNumberOfPoints(); ++p)
  {
    if (const vtkChainMailTissueTable::Tissue* t =
          table->FindTissue(static_cast<int>(label->GetComponent(p, 0))))
    {
      ASSERT_EQ(color->GetComponent(p, 0), std::lround(255 * t->Color[0]));
    }
  }
  // Grab an element of the soft tissue and pull: every link holds, the bone rod stays rigid.
  int dims[3];
  grid->GetDimensions(dims);
  const int gi = dims[0] / 2, gj = dims[1] - 2, gk = dims[2] / 2;
  double x[3];
  grid->GetPoint(gi + dims[0] * (gj + dims[1] * gk), x);
  EXPECT_GT(chainmail->MoveElement(gi, gj, gk, x[0] + 1.0, x[1] + 2.0, x[2]), 0.99);
  // The grid's points are float: limits hold to float precision.
  EXPECT_LE(chainmail->GetLattice()->GetMaxLimitViolation(), 1e-5);
  EXPECT_GT(chainmail->GetLastMovedCount(), 10);
}

namespace
{
// A rigid object over columns 2..12 of a 20x10x8 image (cropped so that it has room to move
// inside the image): every element moves with the grabbed one.
vtkSmartPointer<vtkChainMailFilter> RigidCroppedObject(vtkImageData* image)
{
  vtkNew<vtkChainMailImageToGrid> build;
  build->SetInputData(image);
  build->SetVOI(2, 12, 0, 9, 0, 7);
  auto chainmail = vtkSmartPointer<vtkChainMailFilter>::New();
  chainmail->SetInputConnection(build->GetOutputPort());
  chainmail->SetCompression(1.0);
  chainmail->SetStretch(1.0);
  chainmail->SetShear(0.0);
  return chainmail;
}
}

TEST(DeformedImage, UndeformedIsTheScanAndRigidShiftMovesIt)
{
  // A box of intensities, rigid material, no labels: every element moves with the grabbed one.
  PhantomGeometry g;
  g.Dims[0] = 20;
  g.Dims[1] = 10;
  g.Dims[2] = 8;
  g.Spacing[0] = g.Spacing[1] = g.Spacing[2] = 1.0;
  vtkSmartPointer<vtkImageData> scan = MakeRamp(VTK_FLOAT, g);
  vtkSmartPointer<vtkChainMailFilter> chainmail = RigidCroppedObject(scan);
  vtkNew<vtkChainMailDeformedImage> deformed;
  deformed->SetInputConnection(chainmail->GetOutputPort());
  deformed->SetScanData(scan);
  deformed->SetBackgroundValue(-50);
  deformed->Update();
  ASSERT_EQ(deformed->GetLastError(), "");
  vtkDataArray* out = deformed->GetOutput()->GetPointData()->GetScalars();
  vtkDataArray* in = scan->GetPointData()->GetScalars();
  ASSERT_EQ(out->GetNumberOfTuples(), in->GetNumberOfTuples());
  for (vtkIdType p = 0; p < in->GetNumberOfTuples(); ++p)
  {
    ASSERT_EQ(out->GetComponent(p, 0), in->GetComponent(p, 0));
  }

  // Shift by exactly 3 voxels along +x.
  double x[3];
  chainmail->Update();
  chainmail->GetOutput()->GetPoint(0, x);
  ASSERT_EQ(chainmail->MoveElement(0, 0, 0, x[0] + 3, x[1], x[2]), 1.0);
  deformed->Update();
  out = deformed->GetOutput()->GetPointData()->GetScalars();
  auto at = [&](vtkDataArray* a, int i, int j, int k)
  { return a->GetComponent(i + 20 * (j + 10 * k), 0); };
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 20; ++i)
      {
        double expected;
        if (i >= 5 && i <= 15)
        {
          expected = at(in, i - 3, j, k); // the object, moved
        }
        else if (i >= 2 && i <= 4)
        {
          expected = -50; // left behind
        }
        else
        {
          expected = at(in, i, j, k); // never part of the grid
        }
        ASSERT_NEAR(at(out, i, j, k), expected, 1e-4) << i << " " << j << " " << k;
      }
}

TEST(DeformedImage, NearestNeighborModeMovesLabelsWithoutMixingThem)
{
  // A label image (labels 1, 4, 7 by column), rigid object over columns 2..12, shifted by
  // 2.4 voxels along +x: each moved voxel takes the label of the voxel its rest place is
  // nearest to; trilinear sampling would make labels that are not in the image.
  vtkNew<vtkImageData> labels;
  labels->SetDimensions(20, 10, 8);
  labels->AllocateScalars(VTK_UNSIGNED_CHAR, 1);
  auto label = [](int i) { return 1 + 3 * (i % 3); };
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 20; ++i)
      {
        labels->GetPointData()->GetScalars()->SetComponent(i + 20 * (j + 10 * k), 0, label(i));
      }
  vtkSmartPointer<vtkChainMailFilter> chainmail = RigidCroppedObject(labels);
  vtkNew<vtkChainMailDeformedImage> nearest, linear, both;
  for (vtkChainMailDeformedImage* d : { nearest.Get(), linear.Get(), both.Get() })
  {
    d->SetInputConnection(chainmail->GetOutputPort());
    d->SetScanData(labels);
    d->SetBackgroundValue(0);
  }
  nearest->SetInterpolationModeToNearestNeighbor();
  nearest->Update();
  linear->Update();
  // The scan (trilinear) and its label map (nearest) deformed in one pass.
  both->SetLabelsData(labels);
  both->Update();
  double x[3];
  chainmail->Update();
  chainmail->GetOutput()->GetPoint(0, x);
  ASSERT_EQ(chainmail->MoveElement(0, 0, 0, x[0] + 2.4, x[1], x[2]), 1.0);
  nearest->Update();
  linear->Update();
  vtkDataArray* out = nearest->GetOutput()->GetPointData()->GetScalars();
  vtkDataArray* mixed = linear->GetOutput()->GetPointData()->GetScalars();
  ASSERT_EQ(out->GetDataType(), VTK_UNSIGNED_CHAR);
  int notALabel = 0;
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 20; ++i)
      {
        const vtkIdType v = i + 20 * (j + 10 * k);
        // Covered after the shift: 4.4 .. 14.4; left behind: 2 .. 4.
        const int expected = i >= 5 && i <= 14 ? label(i - 2) : (i >= 2 && i <= 4 ? 0 : label(i));
        ASSERT_EQ(out->GetComponent(v, 0), expected) << i << " " << j << " " << k;
        const int m = static_cast<int>(mixed->GetComponent(v, 0));
        notALabel += m != 0 && m != 1 && m != 4 && m != 7;
      }
  EXPECT_GT(notALabel, 0);
  both->Update();
  for (vtkIdType v = 0; v < out->GetNumberOfTuples(); ++v)
  {
    ASSERT_EQ(both->GetOutput()->GetPointData()->GetScalars()->GetComponent(v, 0),
      mixed->GetComponent(v, 0))
      << v;
    ASSERT_EQ(both->GetLabelsOutput()->GetPointData()->GetScalars()->GetComponent(v, 0),
      out->GetComponent(v, 0))
      << v;
  }
  // Back to linear: recomputed in full, the same voxels as the linear filter's.
  nearest->SetInterpolationModeToLinear();
  nearest->Update();
  out = nearest->GetOutput()->GetPointData()->GetScalars();
  for (vtkIdType v = 0; v < out->GetNumberOfTuples(); ++v)
  {
    ASSERT_EQ(out->GetComponent(v, 0), mixed->GetComponent(v, 0)) << v;
  }
}

TEST(DeformedImage, IncrementalUpdateEqualsFullRecompute)
{
  vtkSmartPointer<vtkImageData> ct = MakeCTPhantom();
  vtkNew<vtkChainMailImageToGrid> build;
  build->SetInputData(ct);
  build->SetLabelsData(PhantomLabels(ct));
  vtkNew<vtkChainMailFilter> chainmail;
  chainmail->SetInputConnection(build->GetOutputPort());
  chainmail->SetLabelArrayName("Label");
  chainmail->SetCompression(0.7);
  chainmail->SetStretch(1.4);
  chainmail->SetShear(0.3);
  vtkNew<vtkChainMailDeformedImage> incremental;
  incremental->SetInputConnection(chainmail->GetOutputPort());
  incremental->SetScanData(ct);
  incremental->Update();
  chainmail->Update();
  vtkStructuredGrid* grid = chainmail->GetOutput();
  int dims[3];
  grid->GetDimensions(dims);
  const vtkIdType total = ct->GetNumberOfPoints();
  const int moves[3][3] = { { 12, 17, 8 }, { 12, 16, 8 }, { 5, 10, 8 } };
  for (const auto& m : moves)
  {
    double x[3];
    grid->GetPoint(m[0] + dims[0] * (m[1] + dims[1] * m[2]), x);
    ASSERT_GT(chainmail->MoveElement(m[0], m[1], m[2], x[0] + 0.5, x[1] + 0.7, x[2] - 0.3), 0.0);
    incremental->Update();
    EXPECT_GT(incremental->GetLastUpdatedVoxels(), 0);
    EXPECT_LT(incremental->GetLastUpdatedVoxels(), total);
    // Only the extent the filter logged as moved is compared, not every point.
    EXPECT_GE(incremental->GetLastScannedPoints(), chainmail->GetLastMovedCount());
    EXPECT_LT(incremental->GetLastScannedPoints(), grid->GetNumberOfPoints());

    vtkNew<vtkChainMailDeformedImage> fresh;
    fresh->SetInputConnection(chainmail->GetOutputPort());
    fresh->SetScanData(ct);
    fresh->Update();
    vtkDataArray* a = incremental->GetOutput()->GetPointData()->GetScalars();
    vtkDataArray* b = fresh->GetOutput()->GetPointData()->GetScalars();
    EXPECT_EQ(a->GetDataType(), VTK_SHORT);
    long differ = 0, changed = 0;
    for (vtkIdType p = 0; p < total; ++p)
    {
      differ += a->GetComponent(p, 0) != b->GetComponent(p, 0);
      changed += a->GetComponent(p, 0) != ct->GetPointData()->GetScalars()->GetComponent(p, 0);
    }
    EXPECT_EQ(differ, 0);
    EXPECT_GT(changed, 0);
  }
  // Nothing moved: nothing recomputed.
  chainmail->Modified();
  incremental->Update();
  EXPECT_EQ(incremental->GetLastUpdatedVoxels(), 0);
}

TEST(DeformedImage, RebuiltGridOfTheSameSizeRecomputesEverything)
{
  // Strides (2, 1, 1) and (1, 2, 1) give grids of the same point count over other voxels.
  PhantomGeometry g;
  g.Dims[0] = g.Dims[1] = 20;
  g.Dims[2] = 12;
  vtkSmartPointer<vtkImageData> ct = MakeCTPhantom(g);
  vtkNew<vtkChainMailImageToGrid> build;
  build->SetInputData(ct);
  build->SetStride(2, 1, 1);
  vtkNew<vtkChainMailFilter> chainmail;
  chainmail->SetInputConnection(build->GetOutputPort());
  vtkNew<vtkChainMailDeformedImage> incremental;
  incremental->SetInputConnection(chainmail->GetOutputPort());
  incremental->SetScanData(ct);
  for (int pass = 0; pass < 2; ++pass)
  {
    chainmail->Update();
    double x[3];
    chainmail->GetOutput()->GetPoint(0, x);
    ASSERT_GT(chainmail->MoveElement(4, 4, 4, x[0] + 4, x[1] + 4, x[2] + 5), 0.0);
    incremental->Update();
    vtkNew<vtkChainMailDeformedImage> fresh;
    fresh->SetInputConnection(chainmail->GetOutputPort());
    fresh->SetScanData(ct);
    fresh->Update();
    vtkDataArray* a = incremental->GetOutput()->GetPointData()->GetScalars();
    vtkDataArray* b = fresh->GetOutput()->GetPointData()->GetScalars();
    long differ = 0;
    for (vtkIdType p = 0; p < a->GetNumberOfTuples(); ++p)
    {
      differ += a->GetComponent(p, 0) != b->GetComponent(p, 0);
    }
    EXPECT_EQ(differ, 0) << "pass " << pass;
    build->SetStride(1, 2, 1);
  }
}

// Random drags of a soft phantom; after each, the same voxels by three routes must equal a
// full recompute exactly: a streaming request for one plane, three planes by SetSlices(),
// and (at the end) the whole extent after only planes were requested in between.
TEST(DeformedImage, SliceRequestsEqualThePlanesOfAFullRecompute)
{
  PhantomGeometry g;
  g.Dims[0] = 30;
  g.Dims[1] = 26;
  g.Dims[2] = 18;
  vtkSmartPointer<vtkImageData> ct = MakeCTPhantom(g);
  vtkNew<vtkChainMailImageToGrid> build;
  build->SetInputData(ct);
  build->SetLabelsData(PhantomLabels(ct));
  vtkNew<vtkChainMailFilter> chainmail;
  chainmail->SetInputConnection(build->GetOutputPort());
  chainmail->SetLabelArrayName("Label");
  chainmail->SetCompression(0.7);
  chainmail->SetStretch(1.4);
  chainmail->SetShear(0.3);
  vtkNew<vtkChainMailDeformedImage> streamed, sliced;
  for (vtkChainMailDeformedImage* f : { streamed.Get(), sliced.Get() })
  {
    f->SetInputConnection(chainmail->GetOutputPort());
    f->SetScanData(ct);
    f->UpdateWholeExtent();
    ASSERT_EQ(f->GetLastError(), "");
  }
  chainmail->Update();
  vtkStructuredGrid* grid = chainmail->GetOutput();
  int dims[3];
  grid->GetDimensions(dims);
  const int* sd = g.Dims;
  std::mt19937 random(20261216);
  auto uniform = [&](int n) { return std::uniform_int_distribution<int>(0, n - 1)(random); };
  std::uniform_real_distribution<double> offset(-1.5, 1.5);
  // Voxel (i, j, k) of the output equals voxel (i, j, k) of `expected`, over `extent`.
  auto expectSame = [](vtkImageData* image, vtkImageData* expected, const int extent[6])
  {
    long differ = 0;
    for (int k = extent[4]; k <= extent[5]; ++k)
      for (int j = extent[2]; j <= extent[3]; ++j)
        for (int i = extent[0]; i <= extent[1]; ++i)
        {
          differ += image->GetScalarComponentAsDouble(i, j, k, 0) !=
            expected->GetScalarComponentAsDouble(i, j, k, 0);
        }
    return differ;
  };
  bool sawPending = false;
  int slices[3] = { sd[0] / 2, sd[1] / 2, sd[2] / 2 };
  sliced->SetSlices(slices);
  for (int move = 0; move < 14; ++move)
  {
    int m[3];
    do
    {
      m[0] = uniform(dims[0]);
      m[1] = uniform(dims[1]);
      m[2] = uniform(dims[2]);
    } while (!chainmail->GetLattice()->IsElement(m[0] + dims[0] * (m[1] + dims[1] * m[2])));
    double x[3];
    grid->GetPoint(m[0] + dims[0] * (m[1] + dims[1] * m[2]), x);
    ASSERT_GE(chainmail->MoveElement(m[0], m[1], m[2], x[0] + offset(random), x[1] + offset(random),
                x[2] + offset(random)),
      0.0);
    vtkNew<vtkChainMailDeformedImage> fresh;
    fresh->SetInputConnection(chainmail->GetOutputPort());
    fresh->SetScanData(ct);
    fresh->Update();
    vtkImageData* full = fresh->GetOutput();

    // One plane along each axis, at random (often through the grabbed element).
    for (int axis = 0; axis < 3; ++axis)
    {
      int plane[6] = { 0, sd[0] - 1, 0, sd[1] - 1, 0, sd[2] - 1 };
      plane[2 * axis] = plane[2 * axis + 1] = uniform(sd[axis]);
      ASSERT_TRUE(streamed->UpdateExtent(plane));
      vtkImageData* out = streamed->GetOutput();
      int got[6];
      out->GetExtent(got);
      ASSERT_TRUE(std::equal(got, got + 6, plane)) << "move " << move << " axis " << axis;
      EXPECT_LE(streamed->GetLastUpdatedVoxels(), out->GetNumberOfPoints());
      EXPECT_EQ(expectSame(out, full, plane), 0) << "move " << move << " axis " << axis;
      sawPending = sawPending || streamed->GetPendingVoxels() > 0;
    }

    // The three planes the views show; sometimes the user scrolls one.
    if (move % 3 == 2)
    {
      slices[move % 9 / 3] = uniform(sd[move % 9 / 3]);
      sliced->SetSlices(slices);
    }
    sliced->Update();
    EXPECT_LE(sliced->GetLastUpdatedVoxels(),
      vtkIdType(sd[1]) * sd[2] + vtkIdType(sd[0]) * sd[2] + vtkIdType(sd[0]) * sd[1]);
    for (int axis = 0; axis < 3; ++axis)
    {
      int plane[6] = { 0, sd[0] - 1, 0, sd[1] - 1, 0, sd[2] - 1 };
      plane[2 * axis] = plane[2 * axis + 1] = slices[axis];
      EXPECT_EQ(expectSame(sliced->GetOutput(), full, plane), 0)
        << "move " << move << " slice axis " << axis;
    }
  }
  EXPECT_TRUE(sawPending); // planes alone left changed voxels elsewhere for later
  EXPECT_GT(streamed->GetNumberOfDeformedCells(), 0);

  // The whole volume, after only planes were computed since the first update.
  vtkNew<vtkChainMailDeformedImage> fresh;
  fresh->SetInputConnection(chainmail->GetOutputPort());
  fresh->SetScanData(ct);
  fresh->Update();
  const int whole[6] = { 0, sd[0] - 1, 0, sd[1] - 1, 0, sd[2] - 1 };
  streamed->UpdateWholeExtent();
  EXPECT_EQ(streamed->GetPendingVoxels(), 0);
  EXPECT_EQ(expectSame(streamed->GetOutput(), fresh->GetOutput(), whole), 0);
  sliced->ClearSlices();
  sliced->UpdateWholeExtent();
  EXPECT_EQ(sliced->GetPendingVoxels(), 0);
  EXPECT_EQ(expectSame(sliced->GetOutput(), fresh->GetOutput(), whole), 0);
  // Nothing moved since: a plane request (executed anew) recomputes nothing.
  int plane[6] = { 0, sd[0] - 1, 3, 3, 0, sd[2] - 1 };
  chainmail->Modified();
  streamed->UpdateExtent(plane);
  EXPECT_EQ(streamed->GetLastUpdatedVoxels(), 0);
}

// The bound index follows cells in and out of the deformed set: back at rest, no deformed
// cell is left and the image is the scan again, through plane requests only.
TEST(DeformedImage, BackAtRestThroughPlaneRequests)
{
  vtkSmartPointer<vtkImageData> ct = MakeCTPhantom();
  vtkNew<vtkChainMailImageToGrid> build;
  build->SetInputData(ct);
  build->SetLabelsData(PhantomLabels(ct));
  vtkNew<vtkChainMailFilter> chainmail;
  chainmail->SetInputConnection(build->GetOutputPort());
  chainmail->SetLabelArrayName("Label");
  vtkNew<vtkChainMailDeformedImage> deformed;
  deformed->SetInputConnection(chainmail->GetOutputPort());
  deformed->SetScanData(ct);
  deformed->UpdateWholeExtent();
  chainmail->Update();
  int dims[3];
  chainmail->GetOutput()->GetDimensions(dims);
  double x[3];
  chainmail->GetOutput()->GetPoint(12 + dims[0] * (10 + dims[1] * 8), x);
  ASSERT_GT(chainmail->MoveElement(12, 10, 8, x[0] + 1.2, x[1] - 0.8, x[2] + 0.6), 0.0);
  int plane[6] = { 0, 23, 0, 19, 8, 8 };
  deformed->UpdateExtent(plane);
  EXPECT_GT(deformed->GetNumberOfDeformedCells(), 0);
  EXPECT_GT(deformed->GetLastUpdatedVoxels(), 0);
  chainmail->Reset();
  deformed->UpdateExtent(plane);
  EXPECT_EQ(deformed->GetNumberOfDeformedCells(), 0);
  deformed->UpdateWholeExtent();
  vtkDataArray* a = deformed->GetOutput()->GetPointData()->GetScalars();
  vtkDataArray* b = ct->GetPointData()->GetScalars();
  long differ = 0;
  for (vtkIdType p = 0; p < b->GetNumberOfTuples(); ++p)
  {
    differ += a->GetComponent(p, 0) != b->GetComponent(p, 0);
  }
  EXPECT_EQ(differ, 0);
}

TEST(ImageToGrid, ExtentsNotStartingAtZero)
{
  vtkSmartPointer<vtkImageData> ct = MakeCTPhantom();
  // The same voxels at the same places, indexed from (5, -3, 2).
  auto shifted = vtkSmartPointer<vtkImageData>::New();
  shifted->ShallowCopy(ct);
  shifted->SetExtent(5, 28, -3, 16, 2, 17);
  double origin[3];
  ct->GetOrigin(origin);
  const double* s = ct->GetSpacing();
  shifted->SetOrigin(origin[0] - 5 * s[0], origin[1] + 3 * s[1], origin[2] - 2 * s[2]);
  vtkNew<vtkChainMailImageToGrid> a, b;
  a->SetInputData(ct);
  b->SetInputData(shifted);
  a->Update();
  b->Update();
  ASSERT_EQ(b->GetLastError(), "");
  ASSERT_EQ(a->GetOutput()->GetNumberOfPoints(), b->GetOutput()->GetNumberOfPoints());
  for (vtkIdType p = 0; p < a->GetOutput()->GetNumberOfPoints(); p += 7)
  {
    double xa[3], xb[3];
    a->GetOutput()->GetPoint(p, xa);
    b->GetOutput()->GetPoint(p, xb);
    for (int c = 0; c < 3; ++c)
    {
      ASSERT_NEAR(xa[c], xb[c], 1e-5);
    }
  }
  // Written and read back, the image keeps its voxels' places.
  const std::string path = TempDirectory("extent") + "/shifted.nrrd";
  WriteScan(shifted, path);
  vtkSmartPointer<vtkImageData> back = ReadScan(path);
  ASSERT_NE(back, nullptr);
  double first[3], expected[3];
  back->TransformIndexToPhysicalPoint(0, 0, 0, first);
  shifted->TransformIndexToPhysicalPoint(5, -3, 2, expected);
  for (int c = 0; c < 3; ++c)
  {
    EXPECT_NEAR(first[c], expected[c], 1e-9);
  }
}

namespace
{
// Collects what VTK reports (errors and warnings), for tests that require silence.
class RecordingOutputWindow : public vtkOutputWindow
{
public:
  static RecordingOutputWindow* New();
  vtkTypeMacro(RecordingOutputWindow, vtkOutputWindow);
  void DisplayText(const char* text) override { this->Text += text; }
  std::string Text;
};
vtkStandardNewMacro(RecordingOutputWindow);
}

TEST(ImageToGrid, AnnouncedExtentIsTheDeliveredOne)
{
  // Cropped to the labels and reordered along the world axes: the extent depends on the data.
  PhantomGeometry g;
  const double d[9] = { -1, 0, 0, 0, 0, 1, 0, -1, 0 };
  std::copy(d, d + 9, g.Direction);
  vtkSmartPointer<vtkImageData> ct = MakeCTPhantom(g);
  vtkNew<vtkChainMailScanSegmentation> segment;
  segment->SetInputData(ct);
  segment->SetMethodToCTPreset();
  vtkNew<vtkChainMailImageToGrid> build;
  build->SetInputData(ct);
  build->SetLabelsConnection(segment->GetOutputPort());
  build->CropToLabelsOn();
  build->SetStride(2, 1, 1);
  vtkNew<vtkChainMailFilter> chainmail;
  chainmail->SetInputConnection(build->GetOutputPort());
  chainmail->SetLabelArrayName("Label");
  vtkNew<RecordingOutputWindow> window;
  vtkSmartPointer<vtkOutputWindow> previous = vtkOutputWindow::GetInstance();
  vtkOutputWindow::SetInstance(window);
  chainmail->Update();
  build->Modified();
  chainmail->Update();
  vtkOutputWindow::SetInstance(previous);
  EXPECT_EQ(window->Text, "");
  int whole[6], extent[6];
  build->GetOutputInformation(0)->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), whole);
  build->GetOutput()->GetExtent(extent);
  for (int c = 0; c < 6; ++c)
  {
    EXPECT_EQ(whole[c], extent[c]) << c;
  }
  EXPECT_TRUE(chainmail->GetLattice()->IsInitialized()) << chainmail->GetLastError();
}

// RequestInformation announces the extent from the inputs' information alone: the producers
// do not execute until data is asked for. With CropToLabels the labels' box needs their data:
// the first execution refines the announced extent, and later information passes announce
// the crop while the label map is unchanged.
TEST(ImageToGrid, InformationDoesNotExecuteTheProducers)
{
  PhantomGeometry g;
  const double d[9] = { -1, 0, 0, 0, 0, 1, 0, -1, 0 };
  std::copy(d, d + 9, g.Direction);
  vtkSmartPointer<vtkImageData> ct = MakeCTPhantom(g);
  vtkNew<vtkChainMailScanSegmentation> segment;
  segment->SetInputData(ct);
  segment->SetMethodToCTPreset();
  int executions = 0;
  vtkNew<vtkCallbackCommand> counter;
  counter->SetClientData(&executions);
  counter->SetCallback(
    [](vtkObject*, unsigned long, void* count, void*) { ++*static_cast<int*>(count); });
  segment->AddObserver(vtkCommand::StartEvent, counter);

  vtkNew<vtkChainMailImageToGrid> build;
  build->SetInputData(ct);
  build->SetLabelsConnection(segment->GetOutputPort());
  build->SetStride(2, 1, 3);
  build->UpdateInformation();
  EXPECT_EQ(0, executions);
  int whole[6];
  auto announced = [&]()
  {
    build->GetOutputInformation(0)->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), whole);
    return std::vector<int>(whole, whole + 6);
  };
  // 24 x 20 x 16 voxels; image i (stride 2) along -x, j along -z, k (stride 3) along +y.
  EXPECT_EQ((std::vector<int>{ 0, 11, 0, 5, 0, 19 }), announced());
  build->Update();
  EXPECT_EQ(1, executions);
  int extent[6];
  build->GetOutput()->GetExtent(extent);
  EXPECT_EQ(announced(), std::vector<int>(extent, extent + 6));

  // Cropped to the labels: announced, delivered and re-announced agree once the box is known.
  build->CropToLabelsOn();
  build->UpdateInformation();
  EXPECT_EQ(1, executions);
  build->Update();
  build->GetOutput()->GetExtent(extent);
  const std::vector<int> cropped(extent, extent + 6);
  EXPECT_EQ(announced(), cropped);
  EXPECT_LT(cropped[1], 11); // the phantom's body is smaller than the scan
  build->Modified();
  build->UpdateInformation();
  EXPECT_EQ(announced(), cropped);
  const int before = executions;
  build->Update();
  EXPECT_EQ(before, executions); // the labels were current: not executed again
  build->GetOutput()->GetExtent(extent);
  EXPECT_EQ(cropped, std::vector<int>(extent, extent + 6));

  // A downstream filter keeps working across re-executions (no extent mismatch loop).
  vtkNew<vtkChainMailFilter> chainmail;
  chainmail->SetInputConnection(build->GetOutputPort());
  chainmail->SetLabelArrayName("Label");
  chainmail->Update();
  EXPECT_TRUE(chainmail->GetLattice()->IsInitialized()) << chainmail->GetLastError();
  const vtkMTimeType built = build->GetOutput()->GetMTime();
  chainmail->Update();
  EXPECT_EQ(built, build->GetOutput()->GetMTime());
}
