// The pipeline face: output structure, shared state, persistence, rebuilds, pins by name,
// parameter errors, batch moves with progress and abort.
#include "ChainMailTestUtilities.h"

#include "vtkCallbackCommand.h"
#include "vtkChainMailFilter.h"
#include "vtkChainMailLattice.h"
#include "vtkChainMailTissueTable.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkExtractGrid.h"
#include "vtkFloatArray.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkPlane.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkSphere.h"
#include "vtkStructuredGrid.h"
#include "vtkUnsignedCharArray.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>
#include <string>

using namespace chainmail_test;

namespace
{
// Collects error and warning events so that tests can assert on them (and keep stderr clean).
class MessageCatcher
{
public:
  explicit MessageCatcher(vtkObject* object)
  {
    this->Callback->SetClientData(this);
    this->Callback->SetCallback(&MessageCatcher::Catch);
    object->AddObserver(vtkCommand::ErrorEvent, this->Callback);
    object->AddObserver(vtkCommand::WarningEvent, this->Callback);
  }
  std::string Errors;
  std::string Warnings;

private:
  static void Catch(vtkObject*, unsigned long event, void* clientData, void* callData)
  {
    auto* self = static_cast<MessageCatcher*>(clientData);
    (event == vtkCommand::ErrorEvent ? self->Errors : self->Warnings) +=
      static_cast<const char*>(callData);
  }
  vtkNew<vtkCallbackCommand> Callback;
};

vtkSmartPointer<vtkStructuredGrid> Block(int n, bool useFloat = true, double x0 = 0.0)
{
  Grid grid;
  grid.Dims[0] = grid.Dims[1] = grid.Dims[2] = n;
  grid.Origin[0] = x0;
  auto sg = MakeStructuredGrid(grid, useFloat);
  vtkNew<vtkFloatArray> scalars;
  scalars->SetName("Density");
  scalars->SetNumberOfTuples(grid.Size());
  for (vtkIdType id = 0; id < grid.Size(); ++id)
  {
    scalars->SetValue(id, static_cast<float>(id));
  }
  sg->GetPointData()->SetScalars(scalars);
  return sg;
}
}

TEST(Filter, OutputHasDeformedPointsDataAndDisplacement)
{
  auto input = Block(6);
  vtkNew<vtkChainMailFilter> filter;
  filter->SetInputData(input);
  const double target[3] = { 8.0, 5.0, 5.0 };
  ASSERT_EQ(1.0, filter->MoveElement(5, 5, 5, target));
  filter->Update();
  vtkStructuredGrid* out = filter->GetOutput();

  int dims[3];
  out->GetDimensions(dims);
  EXPECT_EQ(6, dims[0]);
  EXPECT_EQ(6, dims[1]);
  EXPECT_EQ(6, dims[2]);
  ASSERT_NE(nullptr, out->GetPointData()->GetArray("Density"));
  vtkDataArray* displacement = out->GetPointData()->GetArray("Displacement");
  ASSERT_NE(nullptr, displacement);
  ASSERT_EQ(3, displacement->GetNumberOfComponents());

  double p[3];
  out->GetPoint(5 + 6 * (5 + 6 * 5), p);
  EXPECT_EQ(8.0, p[0]);
  for (vtkIdType id = 0; id < out->GetNumberOfPoints(); ++id)
  {
    double x[3], x0[3], d[3];
    out->GetPoint(id, x);
    input->GetPoint(id, x0);
    displacement->GetTuple(id, d);
    for (int c = 0; c < 3; ++c)
    {
      ASSERT_FLOAT_EQ(static_cast<float>(x[c] - x0[c]), static_cast<float>(d[c]));
    }
  }
  // The input stays the rest shape.
  input->GetPoint(5 + 6 * (5 + 6 * 5), p);
  EXPECT_EQ(5.0, p[0]);

  // The output shows the solver state itself, not a copy.
  EXPECT_EQ(filter->GetLattice()->GetPoints()->GetData()->GetVoidPointer(0),
    out->GetPoints()->GetData()->GetVoidPointer(0));
}

TEST(Filter, StatePersistsAcrossMovesAndResets)
{
  auto input = Block(5);
  vtkNew<vtkChainMailFilter> filter;
  filter->SetInputData(input);
  filter->SetCompression(1.0);
  filter->SetStretch(1.0);
  filter->SetShear(0.0);
  filter->MoveElement(0, 0, 0, 1.0, 0.0, 0.0);
  filter->MoveElement(4, 4, 4, 5.0, 4.0, 6.0); // rigid: both moves add up
  filter->Update();
  double p[3];
  filter->GetOutput()->GetPoint(0, p);
  EXPECT_DOUBLE_EQ(1.0, p[0]);
  EXPECT_DOUBLE_EQ(0.0, p[1]);
  EXPECT_DOUBLE_EQ(2.0, p[2]);
  EXPECT_EQ(125, filter->GetLastMovedCount());

  filter->Reset();
  filter->Update();
  filter->GetOutput()->GetPoint(0, p);
  EXPECT_EQ(0.0, p[0]);
  EXPECT_EQ(0.0, p[2]);
  double d[3];
  filter->GetOutput()->GetPointData()->GetArray("Displacement")->GetTuple(124, d);
  EXPECT_EQ(0.0, d[0]);
  EXPECT_EQ(0.0, d[2]);
}

TEST(Filter, ChangedInputRebuildsTheRestShape)
{
  auto input = Block(4);
  vtkNew<vtkChainMailFilter> filter;
  filter->SetInputData(input);
  filter->MoveElement(0, 0, 0, -3.0, 0.0, 0.0);
  input->GetPoints()->SetPoint(63, 3.05, 3.0, 3.0);
  input->Modified();
  filter->Update();
  double p[3];
  filter->GetOutput()->GetPoint(0, p);
  EXPECT_EQ(0.0, p[0]); // deformation dropped with the old rest shape
  filter->GetOutput()->GetPoint(63, p);
  EXPECT_FLOAT_EQ(3.05f, static_cast<float>(p[0]));
}

TEST(Filter, PinnedArrayByName)
{
  auto input = Block(5);
  vtkNew<vtkUnsignedCharArray> pinned;
  pinned->SetName("Pinned");
  pinned->SetNumberOfTuples(125);
  pinned->FillValue(0);
  for (int id = 0; id < 25; ++id)
  {
    pinned->SetValue(id, 1); // the k = 0 face
  }
  input->GetPointData()->AddArray(pinned);
  vtkNew<vtkChainMailFilter> filter;
  filter->SetInputData(input);
  filter->SetPinnedArrayName("Pinned");
  const double fraction = filter->MoveElement(2, 2, 4, 2.0, 2.0, 50.0);
  EXPECT_LT(fraction, 0.1);
  EXPECT_GT(fraction, 0.0);
  filter->Update();
  double p[3];
  for (int id = 0; id < 25; ++id)
  {
    filter->GetOutput()->GetPoint(id, p);
    EXPECT_EQ(0.0, p[2]);
  }
  filter->GetOutput()->GetPoint(2 + 5 * (2 + 5 * 4), p);
  EXPECT_LE(p[2], 4 * 1.2 + 1e-5);
  EXPECT_GE(p[2], 4 * 1.2 - 0.05);

  // Unpinned, the same drag goes all the way.
  filter->SetPinnedArrayName(nullptr);
  EXPECT_EQ(1.0, filter->MoveElement(2, 2, 4, 2.0, 2.0, 50.0));
}

TEST(Filter, BadParametersAndInputsReportErrors)
{
  auto input = Block(4);
  vtkNew<vtkChainMailFilter> filter;
  MessageCatcher catcher(filter);
  filter->SetInputData(input);

  filter->SetCompression(0.0);
  EXPECT_NE(std::string::npos, catcher.Errors.find("Compression"));
  EXPECT_EQ(0.8, filter->GetCompression()[0]);
  catcher.Errors.clear();
  filter->SetStretch(1.5, 0.5, 1.5);
  EXPECT_NE(std::string::npos, catcher.Errors.find("stretch"));
  EXPECT_EQ(1.2, filter->GetStretch()[1]);
  catcher.Errors.clear();
  filter->SetShear(-0.1);
  EXPECT_FALSE(catcher.Errors.empty());

  catcher.Errors.clear();
  EXPECT_EQ(-1.0, filter->MoveElement(9, 0, 0, 0.0, 0.0, 0.0));
  EXPECT_NE(std::string::npos, catcher.Errors.find("outside"));

  catcher.Errors.clear();
  filter->SetPinnedArrayName("NoSuchArray");
  EXPECT_EQ(-1.0, filter->MoveElement(0, 0, 0, 0.0, 0.0, 1.0));
  EXPECT_NE(std::string::npos, catcher.Errors.find("NoSuchArray"));
  EXPECT_EQ(0, filter->GetOutput()->GetNumberOfPoints());

  // A float array cannot pin.
  catcher.Errors.clear();
  filter->SetPinnedArrayName("Density");
  filter->Update();
  EXPECT_NE(std::string::npos, catcher.Errors.find("integer"));

  // A rest shape that violates the limits gives an empty output.
  filter->SetPinnedArrayName(nullptr);
  catcher.Errors.clear();
  input->GetPoints()->SetPoint(1, 1.0, 0.5, 0.0);
  input->Modified();
  filter->Update();
  EXPECT_NE(std::string::npos, catcher.Errors.find("violates"));
  EXPECT_EQ(0, filter->GetOutput()->GetNumberOfPoints());
}

TEST(Filter, TighterLimitsOnDeformedStateResetWithWarning)
{
  auto input = Block(5);
  vtkNew<vtkChainMailFilter> filter;
  MessageCatcher catcher(filter);
  filter->SetInputData(input);
  filter->MoveElement(4, 0, 0, 12.0, 0.0, 0.0);
  filter->SetStretch(1.1);
  filter->Update();
  EXPECT_NE(std::string::npos, catcher.Warnings.find("Resetting"));
  double p[3];
  filter->GetOutput()->GetPoint(4, p);
  EXPECT_EQ(4.0, p[0]);
  // Looser limits keep the state.
  filter->MoveElement(4, 0, 0, 6.0, 0.0, 0.0);
  filter->SetStretch(1.5);
  filter->Update();
  filter->GetOutput()->GetPoint(4, p);
  EXPECT_EQ(6.0, p[0]);
}

TEST(Filter, ApplyMovesReportsProgressAndHonoursAbort)
{
  auto input = Block(6);
  vtkNew<vtkChainMailFilter> filter;
  filter->SetInputData(input);
  vtkNew<vtkIntArray> indices;
  indices->SetNumberOfComponents(3);
  vtkNew<vtkDoubleArray> targets;
  targets->SetNumberOfComponents(3);
  for (int m = 0; m < 10; ++m)
  {
    indices->InsertNextTypedTuple(std::array<int, 3>{ { 5, 5, 5 } }.data());
    targets->InsertNextTuple3(5.0 + 0.5 * m, 5.0, 5.0);
  }
  int progressEvents = 0;
  vtkNew<vtkCallbackCommand> onProgress;
  onProgress->SetClientData(&progressEvents);
  onProgress->SetCallback(
    [](vtkObject* caller, unsigned long, void* data, void*)
    {
      auto* count = static_cast<int*>(data);
      if (++*count == 4)
      {
        static_cast<vtkChainMailFilter*>(caller)->SetAbortExecute(1);
      }
    });
  vtkNew<vtkDoubleArray> fractions;
  vtkNew<vtkChainMailFilter> plain;
  plain->SetInputData(input);
  EXPECT_EQ(10, plain->ApplyMoves(indices, targets, fractions));
  EXPECT_EQ(10, fractions->GetNumberOfTuples());
  plain->Update();
  double p[3];
  plain->GetOutput()->GetPoint(215, p);
  EXPECT_EQ(9.5, p[0]);

  filter->AddObserver(vtkCommand::ProgressEvent, onProgress);
  const vtkIdType applied = filter->ApplyMoves(indices, targets, nullptr);
  EXPECT_LT(applied, 10);
  EXPECT_GT(applied, 0);
}

TEST(Filter, PrintSelfNamesTheParameters)
{
  vtkNew<vtkChainMailFilter> filter;
  filter->SetShear(0.1, 0.2, 0.3);
  std::ostringstream os;
  filter->Print(os);
  EXPECT_NE(std::string::npos, os.str().find("Shear: 0.1 0.2 0.3"));
  EXPECT_NE(std::string::npos, os.str().find("Lattice"));
}

//------------------------------------------------------------------------------
TEST(Filter, TissueLabelsObstaclesAndRelaxation)
{
  auto input = Block(8, false);
  vtkNew<vtkIntArray> labels;
  labels->SetName("Label");
  labels->SetNumberOfTuples(512);
  for (vtkIdType id = 0; id < 512; ++id)
  {
    const int i = id % 8, j = (id / 8) % 8, k = static_cast<int>(id / 64);
    labels->SetValue(id, i == 0 ? 0 : ((j >= 3 && j < 5 && k >= 3 && k < 5) ? 2 : 1));
  }
  input->GetPointData()->AddArray(labels);
  vtkNew<vtkChainMailTissueTable> table;
  ASSERT_TRUE(table->ParseJSON(R"({"tissues": [
    {"label": 1, "compression": 0.7, "stretch": 1.4, "shear": 0.2, "relaxation": 1.0},
    {"label": 2, "compression": 1, "stretch": 1, "shear": 0}]})"));
  vtkNew<vtkChainMailFilter> filter;
  MessageCatcher catcher(filter);
  filter->SetInputData(input);
  filter->SetLabelArrayName("Label");
  filter->SetTissueTable(table);
  vtkNew<vtkSphere> ball;
  ball->SetCenter(20.0, 3.5, 3.5);
  ball->SetRadius(5.0);
  filter->AddObstacle(ball);

  // Drag the rod's end into the ball: the move stops outside it.
  const double fraction = filter->MoveElement(7, 3, 3, 30.0, 3.0, 3.0);
  EXPECT_GT(fraction, 0.0);
  EXPECT_LT(fraction, 1.0);
  filter->Update();
  vtkStructuredGrid* out = filter->GetOutput();
  for (vtkIdType id = 0; id < 512; ++id)
  {
    double p[3];
    out->GetPoint(id, p);
    ASSERT_GE(ball->EvaluateFunction(p), 0.0);
    if (labels->GetValue(id) == 0)
    {
      double p0[3];
      input->GetPoint(id, p0);
      ASSERT_EQ(p0[0], p[0]);
    }
  }
  // The rigid rod (label 2, i = 1..7) keeps its rest link vectors.
  double a[3], b[3];
  out->GetPoint(1 + 8 * (3 + 8 * 3), a);
  out->GetPoint(7 + 8 * (3 + 8 * 3), b);
  EXPECT_NEAR(6.0, b[0] - a[0], 1e-9);
  EXPECT_GT(filter->GetEnergy(), 0.0);

  // Released, the fully elastic soft tissue relaxes and the energy falls.
  const double before = filter->GetEnergy();
  EXPECT_GT(filter->Relax(50, 1e-9), 0);
  EXPECT_LT(filter->GetEnergy(), before);
  EXPECT_TRUE(catcher.Errors.empty()) << catcher.Errors;

  // A label missing from the table is an error naming it.
  labels->SetValue(100, 9);
  labels->Modified();
  input->Modified();
  filter->Update();
  EXPECT_NE(std::string::npos, filter->GetLastError().find("label 9"));
  EXPECT_EQ(0, filter->GetOutput()->GetNumberOfPoints());
}

TEST(Filter, ObstacleContainingTheObjectIsAnError)
{
  auto input = Block(4);
  vtkNew<vtkChainMailFilter> filter;
  MessageCatcher catcher(filter);
  filter->SetInputData(input);
  vtkNew<vtkPlane> plane;
  plane->SetOrigin(0, 0, 1.5);
  plane->SetNormal(0, 0, 1); // half the block is below it
  filter->AddObstacle(plane);
  filter->Update();
  EXPECT_NE(std::string::npos, filter->GetLastError().find("collides"));
  filter->RemoveAllObstacles();
  const double walls[6] = { -1, 5, -1, 5, -1, 5 };
  filter->SetWalls(walls);
  filter->Update();
  EXPECT_TRUE(filter->GetLastError().empty()) << filter->GetLastError();
  EXPECT_LT(filter->MoveElement(3, 3, 3, 10.0, 3.0, 3.0), 1.0);
}

TEST(Filter, TwoObjectsThroughTheirFilters)
{
  auto left = Block(4);
  auto right = Block(4, true, 5.0);
  vtkNew<vtkChainMailFilter> a, b;
  a->SetInputData(left);
  b->SetInputData(right);
  b->Update();
  a->AddCollider(b);
  b->AddCollider(a);
  a->Update();
  // Pushing a's right face into b stops short of it.
  const double fraction = a->MoveElement(3, 2, 2, 12.0, 2.0, 2.0);
  EXPECT_GT(fraction, 0.0);
  EXPECT_LT(fraction, 1.0);
  a->Update();
  for (vtkIdType id = 0; id < 64; ++id)
  {
    double p[3];
    a->GetOutput()->GetPoint(id, p);
    EXPECT_FALSE(b->GetLattice()->ContainsPoint(p));
  }
  // A rebuilt input keeps the collider.
  left->Modified();
  EXPECT_LT(a->MoveElement(3, 2, 2, 12.0, 2.0, 2.0), 1.0);
}

// Colliders given before the other object was ever updated are added once it is.
TEST(Filter, CollidersGivenBeforeTheOtherIsBuilt)
{
  auto left = Block(4);
  auto right = Block(4, true, 5.0);
  vtkNew<vtkChainMailFilter> a, b;
  a->SetInputData(left);
  b->SetInputData(right);
  a->AddCollider(b);
  b->AddCollider(a);
  a->Update(); // b has no lattice yet
  b->Update();
  EXPECT_LT(a->MoveElement(3, 2, 2, 8.0, 2.0, 2.0), 1.0);
  a->Update();
  for (vtkIdType id = 0; id < 64; ++id)
  {
    double p[3];
    a->GetOutput()->GetPoint(id, p);
    EXPECT_FALSE(b->GetLattice()->ContainsPoint(p));
  }
}

//------------------------------------------------------------------------------
// Pipeline correctness (issue 11): what the filter refers to, downstream requests, output
// consistency.
namespace
{
vtkSmartPointer<vtkStructuredGrid> LabelledBlock(int n)
{
  auto input = Block(n, false);
  vtkNew<vtkIntArray> labels;
  labels->SetName("Label");
  labels->SetNumberOfTuples(input->GetNumberOfPoints());
  labels->Fill(1);
  input->GetPointData()->AddArray(labels);
  return input;
}

const char* SoftTable = R"({"tissues": [
  {"label": 1, "compression": 0.8, "stretch": 1.2, "shear": 0.1}]})";
const char* StiffTable = R"({"tissues": [
  {"label": 1, "compression": 1, "stretch": 1, "shear": 0}]})";

vtkIdType MovedByCentreDrag(vtkChainMailFilter* filter)
{
  EXPECT_EQ(1.0, filter->MoveElement(4, 4, 4, 5.5, 4.0, 4.0));
  return filter->GetLastMovedCount();
}
}

TEST(FilterPipeline, TissueTableEditedInPlaceAppliesToTheNextMove)
{
  auto input = LabelledBlock(9);
  vtkNew<vtkChainMailTissueTable> table;
  ASSERT_TRUE(table->ParseJSON(SoftTable));
  vtkNew<vtkChainMailFilter> filter;
  filter->SetInputData(input);
  filter->SetLabelArrayName("Label");
  filter->SetTissueTable(table);
  filter->Update();
  const vtkMTimeType before = filter->GetMTime();

  ASSERT_TRUE(table->ParseJSON(StiffTable)); // the same object, edited in place
  EXPECT_GT(filter->GetMTime(), before);
  const vtkIdType edited = MovedByCentreDrag(filter);

  vtkNew<vtkChainMailTissueTable> stiff;
  ASSERT_TRUE(stiff->ParseJSON(StiffTable));
  vtkNew<vtkChainMailFilter> fresh;
  fresh->SetInputData(LabelledBlock(9));
  fresh->SetLabelArrayName("Label");
  fresh->SetTissueTable(stiff);
  EXPECT_EQ(729, MovedByCentreDrag(fresh)); // rigid: everything follows
  EXPECT_EQ(729, edited);

  // And back to soft: a local move again.
  filter->Reset();
  ASSERT_TRUE(table->ParseJSON(SoftTable));
  EXPECT_LT(MovedByCentreDrag(filter), 729);
}

TEST(FilterPipeline, ObstacleGrownInPlaceStopsTheNextMove)
{
  auto input = Block(4);
  vtkNew<vtkChainMailFilter> filter;
  filter->SetInputData(input);
  vtkNew<vtkSphere> ball;
  ball->SetCenter(10.0, 1.5, 1.5);
  ball->SetRadius(1.0);
  filter->AddObstacle(ball);
  EXPECT_EQ(1.0, filter->MoveElement(3, 1, 1, 4.0, 1.0, 1.0));
  filter->Reset();
  ball->SetRadius(5.5); // reaches x = 4.5: the same move is now blocked before x = 4
  const double fraction = filter->MoveElement(3, 1, 1, 6.0, 1.0, 1.0);
  EXPECT_GT(fraction, 0.0);
  EXPECT_LT(fraction, 1.0);
  filter->Update();
  for (vtkIdType id = 0; id < 64; ++id)
  {
    double p[3];
    filter->GetOutput()->GetPoint(id, p);
    ASSERT_GE(ball->EvaluateFunction(p), 0.0);
  }
}

TEST(FilterPipeline, DeletedColliderIsDropped)
{
  auto left = Block(4);
  auto right = Block(4, true, 5.0);
  vtkNew<vtkChainMailFilter> a;
  auto b = vtkSmartPointer<vtkChainMailFilter>::New();
  a->SetInputData(left);
  b->SetInputData(right);
  b->Update();
  a->AddCollider(b);
  b->AddCollider(a);
  EXPECT_LT(a->MoveElement(3, 2, 2, 8.0, 2.0, 2.0), 1.0); // b is in the way
  a->Reset();
  EXPECT_EQ(1, a->GetNumberOfColliders());

  b = nullptr; // released: a must neither crash nor keep colliding with it
  EXPECT_EQ(0, a->GetNumberOfColliders());
  EXPECT_EQ(1.0, a->MoveElement(3, 2, 2, 8.0, 2.0, 2.0));
  EXPECT_TRUE(a->GetLastError().empty()) << a->GetLastError();
  EXPECT_GE(a->Relax(2, 1e-9), 0);

  // And the other way round: a collider outliving the object that referred to it.
  auto c = vtkSmartPointer<vtkChainMailFilter>::New();
  c->SetInputData(Block(4, true, 20.0));
  c->AddCollider(a);
  EXPECT_EQ(1.0, c->MoveElement(0, 0, 0, 19.0, 0.0, 0.0));
  EXPECT_TRUE(c->GetLastError().empty()) << c->GetLastError();
  EXPECT_EQ(1, c->GetNumberOfColliders());
}

TEST(FilterPipeline, CollidersRebuildIsSeen)
{
  auto left = Block(4);
  auto right = Block(4, true, 20.0);
  vtkNew<vtkChainMailFilter> a, b;
  a->SetInputData(left);
  b->SetInputData(right);
  b->Update();
  a->AddCollider(b);
  EXPECT_EQ(1.0, a->MoveElement(3, 2, 2, 8.0, 2.0, 2.0)); // b is far away
  a->Reset();
  const vtkMTimeType before = a->GetMTime();
  // b's rest shape moves next to a: a's next move sees the rebuilt collider.
  b->SetInputData(Block(4, true, 5.0));
  b->Update();
  EXPECT_GT(a->GetMTime(), before);
  EXPECT_LT(a->MoveElement(3, 2, 2, 8.0, 2.0, 2.0), 1.0);
}

TEST(FilterPipeline, PointsAndDisplacementAgreeWithoutUpdate)
{
  auto input = Block(6);
  vtkNew<vtkChainMailFilter> filter;
  filter->SetInputData(input);
  filter->Update();
  vtkStructuredGrid* out = filter->GetOutput();
  auto agree = [&](const char* when)
  {
    vtkDataArray* d = out->GetPointData()->GetArray("Displacement");
    ASSERT_NE(nullptr, d) << when;
    for (vtkIdType id = 0; id < input->GetNumberOfPoints(); ++id)
    {
      double p[3], p0[3], u[3];
      out->GetPoint(id, p);
      input->GetPoint(id, p0);
      d->GetTuple(id, u);
      for (int c = 0; c < 3; ++c)
      {
        ASSERT_NEAR(p[c] - p0[c], u[c], 1e-6) << when << ", point " << id;
      }
    }
  };
  // A consumer holding the output sees the move at once (shared points): Displacement too.
  ASSERT_EQ(1.0, filter->MoveElement(5, 5, 5, 8.0, 5.0, 5.0));
  agree("after MoveElement");
  ASSERT_EQ(1.0, filter->MoveElement(0, 0, 0, -2.0, -1.0, 0.0));
  agree("after a second MoveElement");
  filter->Update();
  agree("after Update");
  filter->Relax(5, 1e-9);
  agree("after Relax");
  filter->Reset();
  agree("after Reset");
}

TEST(FilterPipeline, SubExtentAndPieceRequestsKeepTheState)
{
  auto input = Block(6);
  vtkNew<vtkChainMailFilter> filter;
  filter->SetInputData(input);
  ASSERT_EQ(1.0, filter->MoveElement(5, 5, 5, 8.0, 5.0, 5.0));
  vtkNew<vtkPoints> expected;
  filter->Update();
  expected->DeepCopy(filter->GetOutput()->GetPoints());

  // vtkExtractGrid downstream: its VOI holds the deformed state of those elements.
  vtkNew<vtkExtractGrid> extract;
  extract->SetInputConnection(filter->GetOutputPort());
  extract->SetVOI(2, 5, 3, 5, 1, 4);
  extract->Update();
  vtkStructuredGrid* sub = extract->GetOutput();
  int dims[3];
  sub->GetDimensions(dims);
  EXPECT_EQ(4, dims[0]);
  EXPECT_EQ(3, dims[1]);
  EXPECT_EQ(4, dims[2]);
  for (int k = 1; k <= 4; ++k)
  {
    for (int j = 3; j <= 5; ++j)
    {
      for (int i = 2; i <= 5; ++i)
      {
        double p[3], q[3];
        sub->GetPoint((i - 2) + dims[0] * ((j - 3) + dims[1] * (k - 1)), p);
        expected->GetPoint(i + 6 * (j + 6 * k), q);
        ASSERT_EQ(q[0], p[0]);
        ASSERT_EQ(q[1], p[1]);
        ASSERT_EQ(q[2], p[2]);
      }
    }
  }
  ASSERT_NE(nullptr, sub->GetPointData()->GetArray("Displacement"));

  // A sub-extent asked of the filter itself, then pieces with ghosts: the state survives,
  // the whole object is delivered, and the next move carries on from it.
  const int extent[6] = { 0, 2, 0, 2, 0, 2 };
  filter->UpdateExtent(extent);
  filter->UpdatePiece(1, 2, 1);
  vtkStructuredGrid* out = filter->GetOutput();
  ASSERT_EQ(216, out->GetNumberOfPoints());
  for (vtkIdType id = 0; id < 216; ++id)
  {
    double p[3], q[3];
    out->GetPoint(id, p);
    expected->GetPoint(id, q);
    ASSERT_EQ(q[0], p[0]);
  }
  EXPECT_EQ(1.0, filter->MoveElement(5, 5, 5, 8.5, 5.0, 5.0));
  EXPECT_EQ(1, filter->GetLastMovedCount() > 1);
}

// The displacement follows every kind of move exactly, whichever path wrote it (the fast
// path's row spans, the general path's box, relaxation, limits changed under a state).
TEST(FilterPipeline, DisplacementMatchesThePointsAfterRandomMoves)
{
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> step(-2.5, 2.5);
  std::uniform_int_distribution<int> index(0, 11);
  auto input = LabelledBlock(12);
  vtkNew<vtkChainMailTissueTable> table;
  ASSERT_TRUE(table->ParseJSON(SoftTable));
  vtkNew<vtkChainMailFilter> filter;
  filter->SetInputData(input);
  filter->Update();
  vtkStructuredGrid* out = filter->GetOutput();
  for (int move = 0; move < 60; ++move)
  {
    if (move == 20)
    {
      filter->SetLabelArrayName("Label"); // the general path from here
      filter->SetTissueTable(table);
    }
    if (move == 40)
    {
      filter->SetTissueTable(nullptr); // and the fast path again
      filter->SetLabelArrayName(nullptr);
    }
    const int i = index(rng), j = index(rng), k = index(rng);
    double p[3];
    filter->Update();
    out->GetPoint(i + 12 * (j + 12 * k), p);
    ASSERT_GE(
      filter->MoveElement(i, j, k, p[0] + step(rng), p[1] + step(rng), p[2] + step(rng)), 0.0);
    if (move % 7 == 3)
    {
      filter->Relax(2, 1e-9);
    }
    vtkDataArray* d = out->GetPointData()->GetArray("Displacement");
    ASSERT_NE(nullptr, d);
    for (vtkIdType id = 0; id < out->GetNumberOfPoints(); ++id)
    {
      double x[3], x0[3], u[3];
      out->GetPoint(id, x);
      input->GetPoint(id, x0);
      d->GetTuple(id, u);
      for (int c = 0; c < 3; ++c)
      {
        ASSERT_EQ(x[c] - x0[c], u[c]) << "move " << move << ", point " << id;
      }
    }
  }
}

TEST(FilterPipeline, DisplacementCanBeSwitchedOff)
{
  auto input = Block(6);
  vtkNew<vtkChainMailFilter> filter;
  filter->SetInputData(input);
  filter->ComputeDisplacementOff();
  ASSERT_EQ(1.0, filter->MoveElement(5, 5, 5, 8.0, 5.0, 5.0));
  filter->Update();
  EXPECT_EQ(nullptr, filter->GetOutput()->GetPointData()->GetArray("Displacement"));
  ASSERT_EQ(1.0, filter->MoveElement(0, 0, 0, -1.0, 0.0, 0.0));
  // Back on: in full, for the moves made while it was off too.
  filter->ComputeDisplacementOn();
  filter->Update();
  vtkDataArray* d = filter->GetOutput()->GetPointData()->GetArray("Displacement");
  ASSERT_NE(nullptr, d);
  for (vtkIdType id = 0; id < input->GetNumberOfPoints(); ++id)
  {
    double x[3], x0[3], u[3];
    filter->GetOutput()->GetPoint(id, x);
    input->GetPoint(id, x0);
    d->GetTuple(id, u);
    for (int c = 0; c < 3; ++c)
    {
      ASSERT_NEAR(x[c] - x0[c], u[c], 1e-6) << id;
    }
  }
}

// A full displacement update writes every element, also after fast-path moves marked rows.
TEST(FilterPipeline, FullDisplacementUpdateWritesEveryElement)
{
  auto input = Block(6);
  vtkNew<vtkChainMailFilter> filter;
  filter->SetInputData(input);
  ASSERT_EQ(1.0, filter->MoveElement(5, 5, 5, 6.0, 5.0, 5.0));
  vtkChainMailLattice* lattice = filter->GetLattice();
  const double corner[3] = { -1.0, 0.0, 0.0 };
  ASSERT_EQ(1.0, lattice->Move(0, 0, 0, corner)); // rows marked, not yet written
  vtkNew<vtkFloatArray> d;
  d->SetNumberOfComponents(3);
  d->SetNumberOfTuples(216);
  d->Fill(std::numeric_limits<float>::quiet_NaN());
  lattice->UpdateDisplacement(d, true);
  for (vtkIdType id = 0; id < 216; ++id)
  {
    double x[3], x0[3], u[3];
    lattice->GetPoints()->GetPoint(id, x);
    input->GetPoint(id, x0);
    d->GetTuple(id, u);
    for (int c = 0; c < 3; ++c)
    {
      ASSERT_NEAR(x[c] - x0[c], u[c], 1e-6) << id; // NaN where not written
    }
  }
}

TEST(FilterPipeline, DisplacementFollowsSetStateAfterFastPathMoves)
{
  // The fast path records only the rows it changed; a state set from outside (undo) must
  // not be lost behind those row marks.
  auto input = Block(8);
  vtkNew<vtkChainMailFilter> filter;
  filter->SetInputData(input);
  filter->Update();
  vtkSmartPointer<vtkDataArray> before;
  before.TakeReference(filter->GetOutput()->GetPoints()->GetData()->NewInstance());
  before->DeepCopy(filter->GetOutput()->GetPoints()->GetData());
  ASSERT_EQ(1.0, filter->MoveElement(7, 7, 7, 9.5, 8.0, 7.0));
  ASSERT_GT(filter->GetLastMovedCount(), 1);
  filter->Update();
  ASSERT_EQ(1.0, filter->MoveElement(0, 0, 0, -0.3, 0.0, 0.0)); // row marks pending
  ASSERT_TRUE(filter->GetLattice()->SetState(before));
  filter->Update();
  vtkStructuredGrid* out = filter->GetOutput();
  vtkDataArray* d = out->GetPointData()->GetArray("Displacement");
  ASSERT_NE(nullptr, d);
  for (vtkIdType id = 0; id < out->GetNumberOfPoints(); ++id)
  {
    double x[3], x0[3], u[3];
    out->GetPoint(id, x);
    input->GetPoint(id, x0);
    d->GetTuple(id, u);
    for (int c = 0; c < 3; ++c)
    {
      ASSERT_EQ(x[c] - x0[c], u[c]) << "point " << id;
      ASSERT_EQ(0.0, u[c]) << "point " << id;
    }
  }
}
