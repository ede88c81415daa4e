// vtkChainMailSession on real files: load, segment, build, drag, edit, undo, sessions, errors.
#include "ChainMailSessionTestUtilities.h"

#include "vtkCallbackCommand.h"
#include "vtkChainMailDeformedImage.h"
#include "vtkChainMailMoveList.h"
#include "vtkChainMailRecentFiles.h"
#include "vtkChainMailScanSegmentation.h"
#include "vtkChainMailSessionTask.h"
#include "vtkChainMailTissueTable.h"
#include "vtkChainMailUndoHistory.h"
#include "vtkCommand.h"
#include "vtkDoubleArray.h"
#include "vtkIdList.h"
#include "vtkImageData.h"
#include "vtkLookupTable.h"
#include "vtkNew.h"
#include "vtkUnsignedCharArray.h"
#include "vtkXMLStructuredGridReader.h"

#include <gtest/gtest.h>

#include <cerrno>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

using namespace chainmail_test;
namespace fs = std::filesystem;

namespace
{
// Counts the events a session emits, and keeps the last error message.
struct EventLog
{
  std::map<unsigned long, int> Count;
  std::string LastError;
  vtkNew<vtkCallbackCommand> Command;
  vtkChainMailSession* Session;
  unsigned long Tag;
  ~EventLog() { this->Session->RemoveObserver(this->Tag); }
  explicit EventLog(vtkChainMailSession* s)
    : Session(s)
  {
    this->Command->SetClientData(this);
    this->Command->SetCallback(
      [](vtkObject*, unsigned long event, void* client, void* call)
      {
        auto* self = static_cast<EventLog*>(client);
        ++self->Count[event];
        if (event == vtkCommand::ErrorEvent && call)
        {
          self->LastError = static_cast<const char*>(call);
        }
      });
    this->Tag = s->AddObserver(vtkCommand::AnyEvent, this->Command);
  }
};

double MaxViolation(vtkChainMailSession* s)
{
  return s->GetFilter()->GetLattice()->GetMaxLimitViolation();
}

// Drag element `ijk` by `offset` from its current position in `steps` mouse moves.
double DragBy(vtkChainMailSession* s, const int ijk[3], const double offset[3], int steps = 4)
{
  double x[3];
  Position(s, ijk, x);
  EXPECT_TRUE(s->BeginDrag(ijk[0], ijk[1], ijk[2])) << s->GetLastError();
  double fraction = 0.0;
  for (int n = 1; n <= steps; ++n)
  {
    const double t = double(n) / steps;
    fraction = s->DragTo(x[0] + t * offset[0], x[1] + t * offset[1], x[2] + t * offset[2]);
    EXPECT_GE(fraction, 0.0) << s->GetLastError();
  }
  s->EndDrag();
  return fraction;
}

std::string ReadAll(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
}

//------------------------------------------------------------------------------
TEST(Session, PhantomLoadSegmentBuildDrag)
{
  const PhantomFiles f = WritePhantomFiles("session-basic");
  vtkNew<vtkChainMailSession> s;
  EventLog log(s);
  ASSERT_TRUE(s->LoadScan(f.Scan)) << s->GetLastError();
  EXPECT_EQ(log.Count[vtkChainMailSession::ScanChangedEvent], 1);
  double range[2];
  s->GetScanRange(range);
  EXPECT_EQ(range[0], AirHU);
  EXPECT_EQ(range[1], BoneHU);

  // The CT preset reproduces the phantom's labels exactly.
  vtkChainMailSession::SegmentationSettings seg;
  seg.Method = vtkChainMailScanSegmentation::CT_PRESET;
  s->SetSegmentationSettings(seg);
  ASSERT_TRUE(s->Segment()) << s->GetLastError();
  EXPECT_EQ(s->GetLabelsSource(), "segmentation");
  auto expected = PhantomLabels(s->GetScan());
  vtkDataArray* got = s->GetLabels()->GetPointData()->GetScalars();
  vtkDataArray* want = expected->GetPointData()->GetScalars();
  ASSERT_EQ(got->GetNumberOfTuples(), want->GetNumberOfTuples());
  vtkIdType bone = 0;
  for (vtkIdType p = 0; p < got->GetNumberOfTuples(); ++p)
  {
    ASSERT_EQ(got->GetComponent(p, 0), want->GetComponent(p, 0)) << "voxel " << p;
    bone += want->GetComponent(p, 0) == 3;
  }
  const auto counts = s->GetLabelCounts();
  ASSERT_EQ(counts.size(), 3u);
  EXPECT_EQ(counts[2].first, 3);
  EXPECT_EQ(counts[2].second, bone);

  ASSERT_TRUE(s->LoadTissueTable(f.Tissues)) << s->GetLastError();
  ASSERT_TRUE(s->BuildObject()) << s->GetLastError();
  EXPECT_EQ(log.Count[vtkChainMailSession::ObjectChangedEvent], 1);
  ASSERT_TRUE(s->HasObject());
  int dims[3];
  s->GetDimensions(dims);
  EXPECT_EQ(s->GetNumberOfElements(), vtkIdType(dims[0]) * dims[1] * dims[2]);
  EXPECT_LT(dims[0], 24); // cropped to the labels' box

  int ijk[3] = { 0, 0, 0 };
  ASSERT_TRUE(FindElement(s, 2, 0.25, 0.5, 0.5, ijk));
  // This drag carries the bone rod along: ct.json anchors bone (issue 14, tested in
  // TestChainMailSessionAnchored.cxx), so free it here.
  vtkChainMailTissueTable::Tissue rod = *s->GetTissueTable()->FindTissue(3);
  ASSERT_TRUE(rod.Anchored);
  rod.Anchored = false;
  ASSERT_TRUE(s->SetTissue(rod)) << s->GetLastError();
  double before[3], after[3];
  Position(s, ijk, before);
  const double offset[3] = { -1.5, 0.5, 0.8 };
  EXPECT_DOUBLE_EQ(DragBy(s, ijk, offset), 1.0);
  Position(s, ijk, after);
  for (int c = 0; c < 3; ++c)
  {
    EXPECT_NEAR(after[c], before[c] + offset[c], 1e-5);
  }
  EXPECT_LE(MaxViolation(s), 1e-5);
  EXPECT_GT(s->GetLastMoveStatistics().MovedCount, 1);
  EXPECT_GT(s->GetLastMoveStatistics().SliceVoxels, 0);
  EXPECT_GE(log.Count[vtkChainMailSession::DeformedEvent], 4);
  EXPECT_EQ(s->GetUndoLabel(), "Drag");

  // The deformed scan shows the move: some voxels differ from the scan.
  vtkImageData* deformed = s->GetDeformedImage()->GetOutput();
  vtkDataArray* a = deformed->GetPointData()->GetScalars();
  vtkDataArray* b = s->GetScan()->GetPointData()->GetScalars();
  vtkIdType changed = 0;
  for (vtkIdType p = 0; p < a->GetNumberOfTuples(); ++p)
  {
    changed += a->GetComponent(p, 0) != b->GetComponent(p, 0);
  }
  EXPECT_GT(changed, 0);

  // The tissue colours: label 0 transparent, label 3 the bone colour.
  vtkLookupTable* lut = s->GetTissueLookupTable();
  double rgba[4];
  lut->GetIndexedColor(lut->GetAnnotatedValueIndex(vtkVariant(3)), rgba);
  const auto* boneTissue = s->GetTissueTable()->FindTissue(3);
  ASSERT_NE(boneTissue, nullptr);
  EXPECT_NEAR(rgba[0], boneTissue->Color[0], 0.5 / 255.0);
  lut->GetIndexedColor(lut->GetAnnotatedValueIndex(vtkVariant(0)), rgba);
  EXPECT_EQ(rgba[3], 0.0);
}

TEST(Session, SeedRegionGrowingOnThePhantom)
{
  const PhantomFiles f = WritePhantomFiles("session-seed");
  vtkNew<vtkChainMailSession> s;
  ASSERT_TRUE(s->LoadScan(f.Scan)) << s->GetLastError();
  // A seed in the bone rod, the range of bone: the region is the rod, every bone voxel.
  vtkChainMailSession::SegmentationSettings seg;
  seg.Method = vtkChainMailScanSegmentation::CONNECTED_THRESHOLD;
  seg.Seed[0] = 12;
  seg.Seed[1] = 10;
  seg.Seed[2] = 8;
  seg.SeedLower = 300;
  seg.SeedUpper = 2000;
  seg.SeedLabel = 5;
  s->SetSegmentationSettings(seg);
  vtkSmartPointer<vtkChainMailSessionTask> task;
  task.TakeReference(s->NewSegmentTask());
  ASSERT_TRUE(task->Run()) << task->GetError();
  // The preview is there before the commit; the session has no labels yet.
  ASSERT_NE(task->GetImage(), nullptr);
  EXPECT_EQ(s->GetLabels(), nullptr);
  ASSERT_TRUE(s->Commit(task)) << s->GetLastError();
  vtkDataArray* got = s->GetLabels()->GetPointData()->GetScalars();
  vtkDataArray* hu = s->GetScan()->GetPointData()->GetScalars();
  vtkIdType region = 0;
  for (vtkIdType p = 0; p < got->GetNumberOfTuples(); ++p)
  {
    const bool isBone = hu->GetComponent(p, 0) == BoneHU;
    EXPECT_EQ(got->GetComponent(p, 0), isBone ? 5 : 0) << "voxel " << p;
    region += isBone;
  }
  EXPECT_GT(region, 0);
  // A fresh segmentation builds: label 5 gets the default tissue, with a warning.
  ASSERT_TRUE(s->BuildObject()) << s->GetLastError();
  EXPECT_NE(s->GetTissueTable()->FindTissue(5), nullptr);
  EXPECT_EQ(s->GetNumberOfElements() > 0, true);

  // A seed outside the scan is an error that keeps the labels.
  seg.Seed[0] = 99;
  s->SetSegmentationSettings(seg);
  EXPECT_FALSE(s->Segment());
  EXPECT_NE(s->GetLastError().find("outside the scan"), std::string::npos) << s->GetLastError();
  EXPECT_NE(s->GetLabels(), nullptr);
  EXPECT_TRUE(s->HasObject());
}

TEST(Session, MRHeadDefaultDataset)
{
  std::string scan, labels, tissues, why;
  ASSERT_TRUE(vtkChainMailSession::FindDefaultDataset(scan, labels, tissues, why)) << why;
  vtkNew<vtkChainMailSession> s;
  ASSERT_TRUE(s->LoadDefaultDataset(2)) << s->GetLastError();
  int dims[3];
  s->GetDimensions(dims);
  // 128x128x62 at stride 2 (the head fills the volume: label 1 is the air around it); the
  // grid's axes follow world x, y, z, whatever the image's order.
  std::sort(dims, dims + 3);
  EXPECT_EQ(dims[0], 31);
  EXPECT_EQ(dims[1], 64);
  EXPECT_EQ(dims[2], 64);
  EXPECT_EQ(s->GetTissueTable()->GetNumberOfTissues(), 6);
  int ijk[3] = { 0, 0, 0 };
  ASSERT_TRUE(FindElement(s, 5, 0.5, 0.5, 0.5, ijk)); // grey matter
  const double offset[3] = { 6.0, -4.0, 3.0 };
  EXPECT_GT(DragBy(s, ijk, offset), 0.0);
  EXPECT_LE(MaxViolation(s), 1e-5);
  EXPECT_GT(s->GetLastMoveStatistics().MovedCount, 1);

  // Threshold ranges and a seed on the real MR head.
  vtkChainMailSession::SegmentationSettings seg;
  seg.Method = vtkChainMailScanSegmentation::THRESHOLDS;
  seg.Thresholds = { { 30, 100, 1 }, { 100, 256, 2 } };
  s->SetSegmentationSettings(seg);
  ASSERT_TRUE(s->Segment()) << s->GetLastError();
  vtkDataArray* l = s->GetLabels()->GetPointData()->GetScalars();
  vtkDataArray* v = s->GetScan()->GetPointData()->GetScalars();
  for (vtkIdType p = 0; p < l->GetNumberOfTuples(); p += 97)
  {
    const double x = v->GetComponent(p, 0);
    EXPECT_EQ(l->GetComponent(p, 0), x >= 100 ? 2 : (x >= 30 ? 1 : 0)) << "voxel " << p;
  }
  EXPECT_FALSE(s->HasObject()); // new labels drop the object
  ASSERT_TRUE(s->BuildObject()) << s->GetLastError();

  int vdims[3];
  s->GetScan()->GetDimensions(vdims);
  seg.Method = vtkChainMailScanSegmentation::CONNECTED_THRESHOLD;
  seg.Seed[0] = vdims[0] / 2;
  seg.Seed[1] = vdims[1] / 2;
  seg.Seed[2] = vdims[2] / 2;
  const double seedValue =
    v->GetComponent(seg.Seed[0] + vdims[0] * (seg.Seed[1] + vdims[1] * seg.Seed[2]), 0);
  seg.SeedLower = seedValue - 20;
  seg.SeedUpper = seedValue + 20;
  seg.SeedLabel = 1;
  s->SetSegmentationSettings(seg);
  ASSERT_TRUE(s->Segment()) << s->GetLastError();
  const auto counts = s->GetLabelCounts();
  ASSERT_EQ(counts.size(), 1u);
  EXPECT_GT(counts[0].second, 100);
  EXPECT_LT(counts[0].second, vtkIdType(vdims[0]) * vdims[1] * vdims[2] / 2);
}

TEST(Session, StifferTissueMovesLessWithoutRebuild)
{
  // A bar of soft tissue (one label), pinned at its left end and pulled at its right end:
  // how far the end gets is what the tissue's stretch allows along the bar.
  PhantomFiles f = WritePhantomFiles("session-stiffer");
  PhantomGeometry g;
  g.Dims[0] = 20;
  g.Dims[1] = 8;
  g.Dims[2] = 8;
  auto ct = MakeCTPhantom(g);
  vtkDataArray* hu = ct->GetPointData()->GetScalars();
  for (int k = 0; k < g.Dims[2]; ++k)
  {
    for (int j = 0; j < g.Dims[1]; ++j)
    {
      for (int i = 0; i < g.Dims[0]; ++i)
      {
        const bool inside =
          i > 0 && j > 0 && k > 0 && i + 1 < g.Dims[0] && j + 1 < g.Dims[1] && k + 1 < g.Dims[2];
        hu->SetComponent(i + g.Dims[0] * (j + g.Dims[1] * k), 0, inside ? SoftHU : AirHU);
      }
    }
  }
  WriteScan(ct, f.Scan);
  WriteScan(PhantomLabels(ct), f.Labels);
  vtkNew<vtkChainMailSession> s;
  ASSERT_TRUE(LoadPhantom(s, f)) << s->GetLastError();
  vtkChainMailFilter* filter = s->GetFilter();
  vtkStructuredGrid* rest = s->GetRestGrid();
  int dims[3];
  s->GetDimensions(dims);
  ASSERT_EQ(dims[0], 18);
  for (int k = 0; k < dims[2]; ++k)
  {
    for (int j = 0; j < dims[1]; ++j)
    {
      ASSERT_TRUE(s->SetPinned(0, j, k, true)) << s->GetLastError();
    }
  }
  EXPECT_EQ(s->GetNumberOfPinned(), dims[1] * dims[2]);
  const int grab[3] = { dims[0] - 1, dims[1] / 2, dims[2] / 2 };
  auto reach = [&]()
  {
    double before[3], after[3];
    Position(s, grab, before);
    const double pull[3] = { 40.0, 0, 0 };
    DragBy(s, grab, pull, 1);
    Position(s, grab, after);
    EXPECT_LE(MaxViolation(s), 1e-5);
    return after[0] - before[0];
  };
  const double h = filter->GetLattice()->GetRestLength(0);
  const double soft = reach();
  const double softStretch = s->GetTissueTable()->FindTissue(2)->Stretch[0];
  EXPECT_NEAR(soft, (softStretch - 1.0) * h * (dims[0] - 1), 0.01 * soft);
  ASSERT_TRUE(s->ResetToRest());

  vtkChainMailTissueTable::Tissue t = *s->GetTissueTable()->FindTissue(2);
  for (int a = 0; a < 3; ++a)
  {
    t.Compression[a] = 0.97;
    t.Stretch[a] = 1.03;
    t.Shear[a] = 0.02;
    t.ElasticCompression[a] = 1.0;
    t.ElasticStretch[a] = 1.0;
    t.ElasticShear[a] = 0.0;
  }
  ASSERT_TRUE(s->SetTissue(t)) << s->GetLastError();
  EXPECT_EQ(s->GetFilter(), filter); // no rebuild
  EXPECT_EQ(s->GetRestGrid(), rest);
  EXPECT_EQ(s->GetNumberOfPinned(), dims[1] * dims[2]);
  const double stiff = reach();
  EXPECT_NEAR(stiff, 0.03 * h * (dims[0] - 1), 0.01 * stiff);
  EXPECT_LT(stiff, 0.25 * soft) << "soft " << soft << " stiff " << stiff;

  // Stiffer still while deformed past the new limits: refused, unless reset is allowed.
  for (int a = 0; a < 3; ++a)
  {
    t.Compression[a] = 0.995;
    t.Stretch[a] = 1.005;
    t.Shear[a] = 0.004;
  }
  const auto state = Snapshot(s);
  EXPECT_FALSE(s->SetTissue(t));
  EXPECT_NE(s->GetLastError().find("violates"), std::string::npos) << s->GetLastError();
  EXPECT_EQ(Snapshot(s), state);
  EXPECT_DOUBLE_EQ(s->GetTissueTable()->FindTissue(2)->Stretch[0], 1.03);
  ASSERT_TRUE(s->SetTissue(t, true)) << s->GetLastError();
  EXPECT_EQ(s->GetUndoLabel(), "Reset");
  EXPECT_DOUBLE_EQ(s->GetTissueTable()->FindTissue(2)->Stretch[0], 1.005);
  EXPECT_NEAR(reach(), 0.005 * h * (dims[0] - 1), 0.0005 * h * dims[0]);

  // A bad tissue is refused with its reason.
  t.Stretch[0] = 0.5;
  EXPECT_FALSE(s->SetTissue(t));
  EXPECT_NE(s->GetLastError().find("bad tissue"), std::string::npos);
}

//------------------------------------------------------------------------------
namespace
{
// A series of user actions on the phantom, with the state after each.
struct Scripted
{
  std::vector<std::vector<unsigned char>> States; // [0] before anything
  std::vector<std::string> Labels;
};

Scripted RunScript(vtkChainMailSession* s)
{
  Scripted out;
  out.States.push_back(Snapshot(s));
  int a[3] = { 0, 0, 0 }, b[3] = { 0, 0, 0 };
  EXPECT_TRUE(FindElement(s, 2, 0.25, 0.5, 0.5, a));
  EXPECT_TRUE(FindElement(s, 1, 0.75, 0.5, 0.5, b));
  auto step = [&](const std::string& label)
  {
    out.States.push_back(Snapshot(s));
    out.Labels.push_back(label);
    EXPECT_EQ(s->GetUndoLabel(), label);
  };
  const double o1[3] = { -1.2, 0.4, 0.6 };
  DragBy(s, a, o1);
  step("Drag");
  EXPECT_TRUE(s->SetPinned(b[0], b[1], b[2], true));
  step("Pin");
  const double o2[3] = { 0.8, -0.9, 0.3 };
  DragBy(s, b, o2); // pinned: does not move, neighbours do not either
  EXPECT_NE(s->GetUndoLabel(), "Drag");
  const double o3[3] = { 0.0, 1.1, -0.7 };
  int c[3] = { 0, 0, 0 };
  EXPECT_TRUE(FindElement(s, 2, 0.5, 0.3, 0.4, c));
  DragBy(s, c, o3);
  step("Drag");
  EXPECT_GT(s->Relax(5), 0);
  step("Relax");
  double x[3];
  Position(s, a, x);
  vtkChainMailSession::Obstacle sphere;
  sphere.Center[0] = x[0] - 30.0;
  sphere.Center[1] = x[1];
  sphere.Center[2] = x[2];
  sphere.Radius = 2.0;
  EXPECT_EQ(s->AddObstacle(sphere), 0) << s->GetLastError();
  step("Add sphere");
  sphere.Center[0] += 1.0;
  EXPECT_TRUE(s->SetObstacle(0, sphere));
  sphere.Center[0] += 1.0;
  EXPECT_TRUE(s->SetObstacle(0, sphere)); // one step for the widget drag
  step("Move obstacle");
  EXPECT_TRUE(s->ResetToRest());
  step("Reset");
  const double o4[3] = { 0.5, 0.5, 0.5 };
  DragBy(s, a, o4);
  step("Drag");
  return out;
}
}

TEST(Session, UndoRedoIsBitExact)
{
  const PhantomFiles f = WritePhantomFiles("session-undo");
  vtkNew<vtkChainMailSession> s;
  ASSERT_TRUE(LoadPhantom(s, f)) << s->GetLastError();
  const Scripted script = RunScript(s);
  const size_t steps = script.Labels.size();
  ASSERT_EQ(s->GetHistory()->GetNumberOfUndoSteps(), static_cast<int>(steps));
  for (size_t n = steps; n-- > 0;)
  {
    EXPECT_EQ(s->GetUndoLabel(), script.Labels[n]);
    ASSERT_TRUE(s->Undo()) << s->GetLastError();
    EXPECT_TRUE(Snapshot(s) == script.States[n]) << "after undoing step " << n;
  }
  EXPECT_FALSE(s->CanUndo());
  EXPECT_EQ(s->GetNumberOfObstacles(), 0);
  EXPECT_EQ(s->GetNumberOfPinned(), 0);
  for (size_t n = 0; n < steps; ++n)
  {
    ASSERT_TRUE(s->Redo()) << s->GetLastError();
    EXPECT_TRUE(Snapshot(s) == script.States[n + 1]) << "after redoing step " << n;
  }
  EXPECT_FALSE(s->CanRedo());
  EXPECT_EQ(s->GetNumberOfObstacles(), 1);
  EXPECT_EQ(s->GetNumberOfPinned(), 1);
  // The filter's output and displacement follow the restored state.
  vtkStructuredGrid* out = s->GetDeformedGrid();
  vtkDataArray* d = out->GetPointData()->GetArray("Displacement");
  vtkChainMailLattice* lattice = s->GetFilter()->GetLattice();
  for (vtkIdType id = 0; id < out->GetNumberOfPoints(); id += 7)
  {
    double x[3], r[3], dv[3];
    lattice->GetPoints()->GetPoint(id, x);
    lattice->GetRestPoints()->GetPoint(id, r);
    d->GetTuple(id, dv);
    for (int c = 0; c < 3; ++c)
    {
      EXPECT_NEAR(dv[c], x[c] - r[c], 1e-5);
    }
  }
  // A new action after undo drops the redo steps; one that changes nothing does not.
  ASSERT_TRUE(s->Undo());
  EXPECT_TRUE(s->CanRedo());
  ASSERT_TRUE(s->ResetToRest()); // already at rest
  EXPECT_TRUE(s->CanRedo());
  int e[3] = { 0, 0, 0 };
  ASSERT_TRUE(FindElement(s, 2, 0.5, 0.5, 0.5, e));
  const double o[3] = { 0.2, 0.2, 0.2 };
  DragBy(s, e, o);
  EXPECT_FALSE(s->CanRedo());
}

// The slice views' planes: with SetSliceIndices the session's deformed image computes only
// those three planes on a move or undo, each equal to the same plane of a full recompute of
// the same state; ClearSliceIndices completes the volume.
TEST(Session, SliceIndicesComputeTheShownPlanesExactly)
{
  const PhantomFiles f = WritePhantomFiles("session-slices");
  vtkNew<vtkChainMailSession> s;
  ASSERT_TRUE(LoadPhantom(s, f)) << s->GetLastError();
  int e[3] = { 0, 0, 0 };
  ASSERT_TRUE(FindElement(s, 2, 0.5, 0.5, 0.5, e));
  double x[3], ijk[3];
  Position(s, e, x);
  vtkChainMailDeformedImage* image = s->GetDeformedImage();
  image->GetOutput()->TransformPhysicalPointToContinuousIndex(x, ijk);
  int slices[3];
  for (int c = 0; c < 3; ++c)
  {
    slices[c] = static_cast<int>(std::lround(ijk[c]));
  }
  int got[3];
  EXPECT_FALSE(s->GetSliceIndices(got));
  s->SetSliceIndices(slices[0], slices[1], slices[2]);
  ASSERT_TRUE(s->GetSliceIndices(got));
  EXPECT_TRUE(std::equal(got, got + 3, slices));
  int dims[3];
  s->GetScan()->GetDimensions(dims);
  auto planesDiffer = [&](bool wholeVolume)
  {
    vtkNew<vtkChainMailDeformedImage> fresh;
    fresh->SetInputData(0, s->GetDeformedGrid());
    fresh->SetScanData(s->GetScan());
    fresh->Update();
    vtkImageData* a = image->GetOutput();
    vtkImageData* b = fresh->GetOutput();
    long differ = 0;
    for (int k = 0; k < dims[2]; ++k)
      for (int j = 0; j < dims[1]; ++j)
        for (int i = 0; i < dims[0]; ++i)
        {
          if (wholeVolume || i == slices[0] || j == slices[1] || k == slices[2])
          {
            differ += a->GetScalarComponentAsDouble(i, j, k, 0) !=
              b->GetScalarComponentAsDouble(i, j, k, 0);
          }
        }
    return differ;
  };
  const double o[3] = { 1.5, -1.0, 1.0 };
  DragBy(s, e, o);
  const vtkIdType plane =
    vtkIdType(dims[1]) * dims[2] + vtkIdType(dims[0]) * dims[2] + vtkIdType(dims[0]) * dims[1];
  EXPECT_GT(s->GetLastMoveStatistics().SliceVoxels, 0);
  EXPECT_LE(s->GetLastMoveStatistics().SliceVoxels, plane);
  EXPECT_EQ(planesDiffer(false), 0);
  EXPECT_GT(image->GetPendingVoxels(), 0); // the rest of the volume waits
  // Scrolling a view computes the newly shown plane.
  slices[2] = std::max(0, slices[2] - 2);
  s->SetSliceIndices(slices[0], slices[1], slices[2]);
  EXPECT_EQ(planesDiffer(false), 0);
  ASSERT_TRUE(s->Undo());
  EXPECT_EQ(planesDiffer(false), 0);
  ASSERT_TRUE(s->Redo());
  EXPECT_EQ(planesDiffer(false), 0);
  s->ClearSliceIndices();
  EXPECT_FALSE(s->GetSliceIndices(got));
  image->Update();
  EXPECT_EQ(image->GetPendingVoxels(), 0);
  EXPECT_EQ(planesDiffer(true), 0);
}

TEST(Session, DeformedLabelsShowTheMovedTissueOnTheSlices)
{
  // After a drag the label overlay is the label map deformed like the scan: the voxel the
  // grabbed element moved onto shows its tissue, and the shown planes equal a fresh
  // nearest-neighbour resampling of the labels; undo brings the rest labels back.
  const PhantomFiles f = WritePhantomFiles("session-deformed-labels");
  vtkNew<vtkChainMailSession> s;
  ASSERT_TRUE(LoadPhantom(s, f)) << s->GetLastError();
  int e[3] = { 0, 0, 0 };
  ASSERT_TRUE(FindElement(s, 2, 0.5, 0.5, 0.5, e));
  double x[3];
  Position(s, e, x);
  // Deformed with the scan from the build on: at rest, the labels themselves.
  ASSERT_NE(s->GetDeformedLabels(), nullptr);
  // ct.json anchors the bone rod (issue 14), which would hold this drag: free it.
  vtkChainMailTissueTable::Tissue rod = *s->GetTissueTable()->FindTissue(3);
  rod.Anchored = false;
  ASSERT_TRUE(s->SetTissue(rod)) << s->GetLastError();
  // Planes through the grabbed element's rest place during the drag, then through where it
  // is after it.
  int slices[3];
  for (int c = 0; c < 3; ++c)
  {
    double t[3];
    s->GetScan()->TransformPhysicalPointToContinuousIndex(x, t);
    slices[c] = static_cast<int>(std::lround(t[c]));
  }
  s->SetSliceIndices(slices[0], slices[1], slices[2]);
  const double o[3] = { 2.0, -1.0, 1.0 };
  EXPECT_GT(DragBy(s, e, o), 0.0);
  double now[3], at[3];
  Position(s, e, now);
  s->GetScan()->TransformPhysicalPointToContinuousIndex(now, at);
  const int v[3] = { static_cast<int>(std::lround(at[0])), static_cast<int>(std::lround(at[1])),
    static_cast<int>(std::lround(at[2])) };
  ASSERT_FALSE(std::equal(v, v + 3, slices)); // it moved to another voxel
  std::copy_n(v, 3, slices);
  s->SetSliceIndices(slices[0], slices[1], slices[2]);
  vtkImageData* shown = s->GetDeformedLabels();
  ASSERT_NE(shown, nullptr);
  EXPECT_EQ(shown, s->GetDeformedImage()->GetLabelsOutput()); // one pass for both
  vtkImageData* rest = s->GetLabels();
  int dims[3];
  rest->GetDimensions(dims);
  ASSERT_EQ(shown->GetNumberOfPoints(), rest->GetNumberOfPoints());
  ASSERT_EQ(shown->GetScalarType(), rest->GetScalarType());
  // Where the grabbed element is now (on all three planes), its tissue.
  EXPECT_EQ(shown->GetScalarComponentAsDouble(v[0], v[1], v[2], 0), 2.0);
  auto planes = [&](vtkImageData* a, vtkImageData* b)
  {
    long differ = 0;
    for (int k = 0; k < dims[2]; ++k)
      for (int j = 0; j < dims[1]; ++j)
        for (int i = 0; i < dims[0]; ++i)
        {
          if (i == slices[0] || j == slices[1] || k == slices[2])
          {
            differ += a->GetScalarComponentAsDouble(i, j, k, 0) !=
              b->GetScalarComponentAsDouble(i, j, k, 0);
          }
        }
    return differ;
  };
  EXPECT_GT(planes(shown, rest), 0); // the overlay moved
  vtkNew<vtkChainMailDeformedImage> fresh;
  fresh->SetInputData(0, s->GetDeformedGrid());
  vtkNew<vtkImageData> labels; // on the scan's grid, as the session resamples them
  labels->ShallowCopy(rest);
  labels->SetOrigin(s->GetScan()->GetOrigin());
  labels->SetSpacing(s->GetScan()->GetSpacing());
  labels->SetDirectionMatrix(s->GetScan()->GetDirectionMatrix());
  fresh->SetScanData(labels);
  fresh->SetInterpolationModeToNearestNeighbor();
  fresh->SetBackgroundValue(0);
  fresh->Update();
  EXPECT_EQ(planes(shown, fresh->GetOutput()), 0);
  // Nearest neighbour: only labels of the map (or 0 where the object left).
  std::set<double> known;
  for (vtkIdType p = 0; p < rest->GetNumberOfPoints(); ++p)
  {
    known.insert(rest->GetPointData()->GetScalars()->GetComponent(p, 0));
  }
  known.insert(0.0);
  for (vtkIdType p = 0; p < shown->GetNumberOfPoints(); ++p)
  {
    ASSERT_TRUE(known.count(shown->GetPointData()->GetScalars()->GetComponent(p, 0))) << p;
  }
  ASSERT_TRUE(s->Undo());
  EXPECT_EQ(planes(s->GetDeformedLabels(), rest), 0);
}

TEST(Session, SetStateThenMovesMatchMoves)
{
  // After undo restores a state, a move and a relaxation give exactly what the same moves
  // give on a state reached by moves.
  const PhantomFiles f = WritePhantomFiles("session-setstate");
  vtkNew<vtkChainMailSession> a, b;
  ASSERT_TRUE(LoadPhantom(a, f)) << a->GetLastError();
  ASSERT_TRUE(LoadPhantom(b, f)) << b->GetLastError();
  int e[3] = { 0, 0, 0 }, g[3] = { 0, 0, 0 };
  ASSERT_TRUE(FindElement(a, 2, 0.25, 0.5, 0.5, e));
  ASSERT_TRUE(FindElement(a, 2, 0.6, 0.4, 0.5, g));
  const double o1[3] = { -1.0, 0.5, 0.5 }, o2[3] = { 0.7, 0.7, -0.4 };
  DragBy(a, e, o1);
  DragBy(b, e, o1);
  DragBy(b, g, o2); // b goes on, then comes back by undo
  ASSERT_TRUE(b->Undo());
  ASSERT_EQ(Snapshot(a), Snapshot(b));
  DragBy(a, g, o2);
  DragBy(b, g, o2);
  EXPECT_TRUE(Snapshot(a) == Snapshot(b));
  EXPECT_EQ(a->Relax(20), b->Relax(20));
  EXPECT_TRUE(Snapshot(a) == Snapshot(b));
  // Bounds and relaxation region follow SetState: a reset, undone, relaxes like the original.
  ASSERT_TRUE(b->ResetToRest());
  ASSERT_TRUE(b->Undo());
  EXPECT_TRUE(Snapshot(a) == Snapshot(b));
  EXPECT_FALSE(b->IsAtRest());
  EXPECT_EQ(a->Relax(50), b->Relax(50));
  EXPECT_TRUE(Snapshot(a) == Snapshot(b));
}

TEST(Session, RelaxationInIdleTimeIsOneUndoStep)
{
  const PhantomFiles f = WritePhantomFiles("session-idle");
  vtkNew<vtkChainMailSession> s;
  ASSERT_TRUE(LoadPhantom(s, f)) << s->GetLastError();
  int e[3] = { 0, 0, 0 };
  ASSERT_TRUE(FindElement(s, 2, 0.25, 0.5, 0.5, e));
  const double o[3] = { -2.0, 1.0, 1.0 };
  DragBy(s, e, o);
  const auto dragged = Snapshot(s);
  s->SetRelaxationPlaying(true);
  s->SetRelaxationSweepsPerStep(2);
  int total = 0;
  for (int n = 0; n < 5; ++n)
  {
    const int sweeps = s->RelaxStep(1000.0);
    EXPECT_LE(sweeps, 2);
    total += sweeps;
  }
  EXPECT_GT(total, 0);
  EXPECT_NE(Snapshot(s), dragged);
  EXPECT_EQ(s->GetUndoLabel(), "Relax"); // pending, not yet in the history
  s->SetRelaxationPlaying(false);
  EXPECT_EQ(s->GetHistory()->GetUndoLabel(), "Relax");
  ASSERT_TRUE(s->Undo());
  EXPECT_TRUE(Snapshot(s) == dragged);
  // Relaxation during a drag holds the grabbed element and joins the drag's step.
  double x[3];
  Position(s, e, x);
  ASSERT_TRUE(s->BeginDrag(e[0], e[1], e[2]));
  ASSERT_GE(s->DragTo(x[0] + 0.5, x[1], x[2]), 0.0);
  double held[3];
  Position(s, e, held);
  EXPECT_GT(s->RelaxStep(1000.0), 0);
  double after[3];
  Position(s, e, after);
  EXPECT_EQ(held[0], after[0]);
  s->EndDrag();
  EXPECT_EQ(s->GetHistory()->GetUndoLabel(), "Drag");
}

//------------------------------------------------------------------------------
TEST(Session, SaveAndReopenRestoresExactlyAndUndoWorks)
{
  const PhantomFiles f = WritePhantomFiles("session-file");
  const std::string file = f.Dir + "/s.chainmail.json";
  Scripted script;
  {
    vtkNew<vtkChainMailSession> s;
    ASSERT_TRUE(LoadPhantom(s, f)) << s->GetLastError();
    script = RunScript(s);
    ASSERT_TRUE(s->Undo()); // one step on the redo stack too
    ASSERT_TRUE(s->SaveSession(file)) << s->GetLastError();
    EXPECT_EQ(s->GetSessionPath(), file);
    EXPECT_EQ(s->GetRecentFiles()->GetEntry(0).Kind, vtkChainMailRecentFiles::SESSION);
  }
  vtkNew<vtkChainMailSession> r;
  EventLog log(r);
  ASSERT_TRUE(r->OpenSession(file)) << r->GetLastError();
  const size_t steps = script.Labels.size();
  EXPECT_TRUE(Snapshot(r) == script.States[steps - 1]);
  EXPECT_EQ(r->GetNumberOfObstacles(), 1);
  EXPECT_EQ(r->GetNumberOfPinned(), 1); // the pin of step 2
  EXPECT_EQ(log.Count[vtkChainMailSession::ObjectChangedEvent], 1);
  EXPECT_TRUE(r->CanRedo());
  ASSERT_TRUE(r->Redo()) << r->GetLastError();
  EXPECT_TRUE(Snapshot(r) == script.States[steps]);
  for (size_t n = steps; n-- > 0;)
  {
    ASSERT_TRUE(r->Undo()) << r->GetLastError();
    EXPECT_TRUE(Snapshot(r) == script.States[n]) << "undo " << n << " after reopening";
  }
  EXPECT_EQ(r->GetScanPath(), fs::absolute(f.Scan).string());
  EXPECT_EQ(r->GetLabelsSource(), "file");

  // Saving again over the session file is Ctrl+S, not refused; the saved text reopens.
  ASSERT_TRUE(r->SaveSession(file)) << r->GetLastError();
  vtkNew<vtkChainMailSession> again;
  ASSERT_TRUE(again->OpenSession(file)) << again->GetLastError();
  EXPECT_TRUE(Snapshot(again) == script.States[0]);
}

TEST(Session, SegmentedLabelsReopenBySegmentingAgain)
{
  const PhantomFiles f = WritePhantomFiles("session-segmented");
  const std::string file = f.Dir + "/seg.json";
  std::vector<unsigned char> state;
  {
    vtkNew<vtkChainMailSession> s;
    ASSERT_TRUE(s->LoadScan(f.Scan));
    vtkChainMailSession::SegmentationSettings seg;
    seg.Method = vtkChainMailScanSegmentation::CT_PRESET;
    s->SetSegmentationSettings(seg);
    ASSERT_TRUE(s->Segment());
    ASSERT_TRUE(s->LoadTissueTable(f.Tissues));
    ASSERT_TRUE(s->BuildObject()) << s->GetLastError();
    int e[3] = { 0, 0, 0 };
    ASSERT_TRUE(FindElement(s, 2, 0.3, 0.5, 0.5, e));
    const double o[3] = { 1.0, 1.0, 1.0 };
    DragBy(s, e, o);
    state = Snapshot(s);
    ASSERT_TRUE(s->SaveSession(file)) << s->GetLastError();
  }
  vtkNew<vtkChainMailSession> r;
  ASSERT_TRUE(r->OpenSession(file)) << r->GetLastError();
  EXPECT_EQ(r->GetLabelsSource(), "segmentation");
  EXPECT_TRUE(Snapshot(r) == state);
}

TEST(Session, RefusesAChangedOrMissingScanAndKeepsTheOpenObject)
{
  const PhantomFiles f = WritePhantomFiles("session-changed");
  const std::string file = f.Dir + "/s.json";
  {
    vtkNew<vtkChainMailSession> s;
    ASSERT_TRUE(LoadPhantom(s, f));
    ASSERT_TRUE(s->SaveSession(file)) << s->GetLastError();
  }
  // Another session with an object of its own tries to open it.
  const PhantomFiles other = WritePhantomFiles("session-changed-other");
  vtkNew<vtkChainMailSession> s;
  ASSERT_TRUE(LoadPhantom(s, other));
  int e[3] = { 0, 0, 0 };
  ASSERT_TRUE(FindElement(s, 2, 0.3, 0.5, 0.5, e));
  const double o[3] = { 1.0, 0.0, 0.0 };
  DragBy(s, e, o);
  const auto state = Snapshot(s);
  vtkChainMailFilter* filter = s->GetFilter();

  // The scan's voxels change (same file name, same size).
  auto ct = MakeCTPhantom();
  vtkDataArray* hu = ct->GetPointData()->GetScalars();
  hu->SetComponent(hu->GetNumberOfTuples() / 2, 0, 123);
  WriteScan(ct, f.Scan);
  EventLog log(s);
  EXPECT_FALSE(s->OpenSession(file));
  EXPECT_NE(s->GetLastError().find("changed since the session was saved"), std::string::npos)
    << s->GetLastError();
  EXPECT_EQ(log.LastError, s->GetLastError());
  EXPECT_EQ(s->GetFilter(), filter);
  EXPECT_TRUE(Snapshot(s) == state);
  EXPECT_TRUE(s->CanUndo());

  fs::remove(f.Scan);
  EXPECT_FALSE(s->OpenSession(file));
  EXPECT_NE(s->GetLastError().find("is missing"), std::string::npos) << s->GetLastError();
  EXPECT_EQ(s->GetFilter(), filter);
  EXPECT_TRUE(Snapshot(s) == state);
}

TEST(Session, CorruptFilesGiveErrorsAndKeepEverything)
{
  const PhantomFiles f = WritePhantomFiles("session-corrupt");
  vtkNew<vtkChainMailSession> s;
  ASSERT_TRUE(LoadPhantom(s, f));
  int e[3] = { 0, 0, 0 };
  ASSERT_TRUE(FindElement(s, 2, 0.3, 0.5, 0.5, e));
  const double o[3] = { 0.0, 1.0, 0.0 };
  DragBy(s, e, o);
  const auto state = Snapshot(s);
  vtkChainMailFilter* filter = s->GetFilter();
  vtkImageData* scan = s->GetScan();
  const std::string table = s->GetTissueTable()->ToJSON();
  auto unchanged = [&]()
  {
    EXPECT_EQ(s->GetFilter(), filter);
    EXPECT_EQ(s->GetScan(), scan);
    EXPECT_TRUE(Snapshot(s) == state);
    EXPECT_EQ(s->GetTissueTable()->ToJSON(), table);
    EXPECT_EQ(s->GetUndoLabel(), "Drag");
  };

  // A truncated scan.
  const std::string bad = f.Dir + "/bad.nii.gz";
  WriteText(bad, ReadAll(f.Scan).substr(0, 200));
  EXPECT_FALSE(s->LoadScan(bad));
  EXPECT_NE(s->GetLastError().find("bad.nii.gz"), std::string::npos) << s->GetLastError();
  unchanged();
  EXPECT_FALSE(s->LoadScan(f.Dir + "/nonexistent.nrrd"));
  EXPECT_NE(s->GetLastError().find("does not exist"), std::string::npos);
  unchanged();
  // Labels of another geometry.
  PhantomGeometry g;
  g.Dims[0] = 10;
  WriteScan(PhantomLabels(MakeCTPhantom(g)), f.Dir + "/small.nii.gz");
  EXPECT_FALSE(s->LoadLabels(f.Dir + "/small.nii.gz"));
  EXPECT_NE(s->GetLastError().find("does not match the scan"), std::string::npos)
    << s->GetLastError();
  unchanged();
  // A bad tissue table: invalid JSON, a bad value, a label missing for the object.
  WriteText(f.Dir + "/bad.json", "{\"tissues\": [{\"label\": 1, ");
  EXPECT_FALSE(s->LoadTissueTable(f.Dir + "/bad.json"));
  unchanged();
  WriteText(f.Dir + "/bad2.json", "{\"tissues\": [{\"label\": 1, \"stretch\": 0.5}]}");
  EXPECT_FALSE(s->LoadTissueTable(f.Dir + "/bad2.json"));
  EXPECT_NE(s->GetLastError().find("bad2.json"), std::string::npos) << s->GetLastError();
  unchanged();
  WriteText(f.Dir + "/partial.json", "{\"tissues\": [{\"label\": 1}]}");
  EXPECT_FALSE(s->LoadTissueTable(f.Dir + "/partial.json"));
  EXPECT_NE(s->GetLastError().find("label"), std::string::npos) << s->GetLastError();
  unchanged();
  WriteText(f.Dir + "/bad.txt", "1 255 0 0 1 1 1 \"x\"\n2 0 0\n");
  EXPECT_FALSE(s->ImportITKSnapLabels(f.Dir + "/bad.txt"));
  EXPECT_NE(s->GetLastError().find("line 2"), std::string::npos) << s->GetLastError();
  unchanged();
  // Corrupt session files.
  const std::string file = f.Dir + "/good.json";
  ASSERT_TRUE(s->SaveSession(file)) << s->GetLastError();
  const std::string text = ReadAll(file);
  const std::pair<std::string, std::string> corrupt[] = {
    { text.substr(0, text.size() / 2), "not valid JSON" },
    { "{\"format\": \"something else\"}", "not a ChainMail session" },
    { "{\"format\": \"chainmail-session\", \"version\": 99}", "version" },
    { "{\"format\": \"chainmail-session\", \"version\": 1}", "incomplete" },
  };
  for (const auto& [content, expected] : corrupt)
  {
    WriteText(f.Dir + "/corrupt.json", content);
    EXPECT_FALSE(s->OpenSession(f.Dir + "/corrupt.json"));
    EXPECT_NE(s->GetLastError().find(expected), std::string::npos)
      << expected << " -> " << s->GetLastError();
    unchanged();
  }
  // The state data damaged inside a valid file.
  std::string damaged = text;
  const size_t at = damaged.find("\"data\": \"");
  ASSERT_NE(at, std::string::npos);
  damaged[at + 12] = damaged[at + 12] == 'A' ? 'B' : 'A';
  WriteText(f.Dir + "/damaged.json", damaged);
  EXPECT_FALSE(s->OpenSession(f.Dir + "/damaged.json"));
  EXPECT_NE(s->GetLastError().find("corrupt"), std::string::npos) << s->GetLastError();
  unchanged();
}

TEST(Session, BuildCancelAndWorkerThread)
{
  const PhantomFiles f = WritePhantomFiles("session-cancel");
  vtkNew<vtkChainMailSession> s;
  ASSERT_TRUE(LoadPhantom(s, f));
  int e[3] = { 0, 0, 0 };
  ASSERT_TRUE(FindElement(s, 2, 0.3, 0.5, 0.5, e));
  const double o[3] = { 1.0, 0.0, 0.0 };
  DragBy(s, e, o);
  const auto state = Snapshot(s);
  vtkChainMailFilter* filter = s->GetFilter();

  // Cancel from the progress callback, as a dialog's button would.
  vtkSmartPointer<vtkChainMailSessionTask> task;
  task.TakeReference(s->NewBuildTask());
  vtkNew<vtkCallbackCommand> cancel;
  cancel->SetClientData(task.GetPointer());
  cancel->SetCallback(
    [](vtkObject*, unsigned long, void* client, void* call)
    {
      if (*static_cast<double*>(call) > 0.1)
      {
        static_cast<vtkChainMailSessionTask*>(client)->Abort();
      }
    });
  task->AddObserver(vtkCommand::ProgressEvent, cancel);
  EXPECT_FALSE(task->Run());
  EXPECT_EQ(task->GetState(), vtkChainMailSessionTask::ABORTED);
  EXPECT_FALSE(s->Commit(task));
  EXPECT_NE(s->GetLastError().find("cancelled"), std::string::npos);
  EXPECT_EQ(s->GetFilter(), filter);
  EXPECT_TRUE(Snapshot(s) == state);
  EXPECT_TRUE(s->CanUndo());

  // A build on a worker thread while the GUI thread keeps dragging the old object.
  vtkChainMailSession::BuildSettings b = s->GetBuildSettings();
  b.Stride[0] = b.Stride[1] = b.Stride[2] = 2;
  s->SetBuildSettings(b);
  vtkSmartPointer<vtkChainMailSessionTask> build;
  build.TakeReference(s->NewBuildTask());
  std::atomic<bool> done{ false };
  std::thread worker(
    [&]()
    {
      build->Run();
      done = true;
    });
  int drags = 0;
  while (!done || drags < 2)
  {
    const double back[3] = { drags % 2 ? 0.3 : -0.3, 0.0, 0.0 };
    DragBy(s, e, back, 1);
    ++drags;
  }
  worker.join();
  EXPECT_EQ(build->GetState(), vtkChainMailSessionTask::SUCCEEDED) << build->GetError();
  EXPECT_EQ(build->GetProgress(), 1.0);
  ASSERT_TRUE(s->Commit(build)) << s->GetLastError();
  EXPECT_NE(s->GetFilter(), filter);
  int dims[3];
  s->GetDimensions(dims);
  EXPECT_LE(dims[0], 12);
  EXPECT_FALSE(s->CanUndo());     // a new object starts a new history
  EXPECT_FALSE(s->Commit(build)); // once only

  // A stale task: labels replaced after it was made.
  vtkSmartPointer<vtkChainMailSessionTask> stale;
  stale.TakeReference(s->NewBuildTask());
  ASSERT_TRUE(s->LoadLabels(f.Labels));
  ASSERT_TRUE(stale->Run());
  EXPECT_FALSE(s->Commit(stale));
  EXPECT_NE(s->GetLastError().find("changed while the task ran"), std::string::npos);
}

TEST(Session, PlayMatchesDirectMoves)
{
  const PhantomFiles f = WritePhantomFiles("session-play");
  vtkNew<vtkChainMailSession> s;
  ASSERT_TRUE(LoadPhantom(s, f));
  int e[3] = { 0, 0, 0 }, g[3] = { 0, 0, 0 };
  ASSERT_TRUE(FindElement(s, 2, 0.3, 0.5, 0.5, e));
  ASSERT_TRUE(FindElement(s, 1, 0.7, 0.6, 0.5, g));
  double x[3], y[3];
  RestPosition(s, e, x);
  RestPosition(s, g, y);
  std::ostringstream text;
  text.precision(17);
  text << "# a scripted drag\n";
  for (int n = 1; n <= 5; ++n)
  {
    text << e[0] << ' ' << e[1] << ' ' << e[2] << ' ' << x[0] - 0.3 * n << ' ' << x[1] + 0.1 * n
         << ' ' << x[2] << '\n';
  }
  text << g[0] << ' ' << g[1] << ' ' << g[2] << ' ' << y[0] + 1 << ' ' << y[1] << ' ' << y[2] - 1
       << '\n';
  const std::string moves = f.Dir + "/moves.txt";
  WriteText(moves, text.str());
  ASSERT_TRUE(s->PlayMovesFile(moves, 3)) << s->GetLastError();
  EXPECT_EQ(s->GetHistory()->GetNumberOfUndoSteps(), 6);

  // The same moves straight through a filter on the same grid (the CLI's code path).
  vtkNew<vtkChainMailFilter> direct;
  direct->SetInputData(s->GetRestGrid());
  direct->SetLabelArrayName("Label");
  direct->SetTissueTable(s->GetTissueTable());
  vtkNew<vtkChainMailMoveList> list;
  ASSERT_TRUE(list->ReadFile(moves));
  double h = 1e300;
  for (int a = 0; a < 3; ++a)
  {
    h = std::min(h, s->GetFilter()->GetLattice()->GetRestLength(a));
  }
  for (int n = 0; n < list->GetNumberOfEntries(); ++n)
  {
    const auto& m = list->GetEntry(n);
    ASSERT_GE(direct->MoveElement(m.Index[0], m.Index[1], m.Index[2], m.Target), 0.0);
    direct->Relax(3, 1e-6 * h, m.Index[0], m.Index[1], m.Index[2]);
  }
  vtkDataArray* a = direct->GetLattice()->GetPoints()->GetData();
  const auto state = Snapshot(s);
  ASSERT_EQ(state.size(), static_cast<size_t>(a->GetNumberOfValues()) * a->GetDataTypeSize());
  EXPECT_EQ(std::memcmp(state.data(), a->GetVoidPointer(0), state.size()), 0);

  // A bad line stops the playback, naming it.
  WriteText(f.Dir + "/bad.txt", "1 1 1 0 0 0\n1 1\n");
  EXPECT_FALSE(s->PlayMovesFile(f.Dir + "/bad.txt"));
  EXPECT_NE(s->GetLastError().find("bad.txt:2"), std::string::npos) << s->GetLastError();
  WriteText(f.Dir + "/outside.txt", "999 0 0 0 0 0\n");
  EXPECT_FALSE(s->PlayMovesFile(f.Dir + "/outside.txt"));
  EXPECT_NE(s->GetLastError().find("outside the object"), std::string::npos) << s->GetLastError();
  EXPECT_TRUE(Snapshot(s) == state);
}

TEST(Session, ObstaclesRefuseToCutIntoTheObjectAndStopIt)
{
  const PhantomFiles f = WritePhantomFiles("session-obstacles");
  vtkNew<vtkChainMailSession> s;
  ASSERT_TRUE(LoadPhantom(s, f));
  int e[3] = { 0, 0, 0 };
  ASSERT_TRUE(FindElement(s, 2, 0.3, 0.5, 0.5, e));
  double x[3];
  Position(s, e, x);
  vtkChainMailSession::Obstacle inside;
  std::copy_n(x, 3, inside.Center);
  inside.Radius = 1.0;
  EXPECT_EQ(s->AddObstacle(inside), -1);
  EXPECT_NE(s->GetLastError().find("cut into the object"), std::string::npos) << s->GetLastError();
  EXPECT_EQ(s->GetNumberOfObstacles(), 0);
  EXPECT_FALSE(s->CanUndo());
  vtkChainMailSession::Obstacle bad;
  bad.Radius = -1;
  EXPECT_EQ(s->AddObstacle(bad), -1);
  EXPECT_NE(s->GetLastError().find("radius"), std::string::npos);

  // A wall (plane) just above the element: dragging up ends at the plane.
  vtkChainMailSession::Obstacle plane;
  plane.Type = vtkChainMailSession::PLANE;
  double bounds[6];
  s->GetRestGrid()->GetBounds(bounds);
  plane.Center[0] = x[0];
  plane.Center[1] = x[1];
  plane.Center[2] = bounds[5] + 0.5;
  plane.Normal[0] = 0;
  plane.Normal[1] = 0;
  plane.Normal[2] = -2; // normalised: the object stays below
  ASSERT_EQ(s->AddObstacle(plane), 0) << s->GetLastError();
  EXPECT_DOUBLE_EQ(s->GetObstacle(0).Normal[2], -1.0);
  ASSERT_NE(s->GetObstacleFunction(0), nullptr);
  const double up[3] = { 0, 0, 30.0 };
  const double fraction = DragBy(s, e, up, 1);
  EXPECT_LT(fraction, 1.0);
  double top[6];
  s->GetDeformedGrid()->GetBounds(top);
  EXPECT_LE(top[5], bounds[5] + 0.5 + 1e-6);
  // Moving the plane into the deformed object is refused; the old plane stays.
  plane.Center[2] = bounds[5] - 3.0;
  EXPECT_FALSE(s->SetObstacle(0, plane));
  EXPECT_DOUBLE_EQ(s->GetObstacle(0).Center[2], bounds[5] + 0.5);
  ASSERT_TRUE(s->RemoveObstacle(0));
  EXPECT_EQ(s->GetUndoLabel(), "Remove obstacle");
  ASSERT_TRUE(s->Undo());
  EXPECT_EQ(s->GetNumberOfObstacles(), 1);
}

TEST(Session, SavesAreAtomicAndNeverOverInputs)
{
  const PhantomFiles f = WritePhantomFiles("session-save");
  vtkNew<vtkChainMailSession> s;
  ASSERT_TRUE(LoadPhantom(s, f));
  int e[3] = { 0, 0, 0 };
  ASSERT_TRUE(FindElement(s, 2, 0.3, 0.5, 0.5, e));
  const double o[3] = { -1.0, 0.0, 1.0 };
  DragBy(s, e, o);
  const std::string scanBytes = ReadAll(f.Scan);
  const std::string tableBytes = ReadAll(f.Tissues);
  EXPECT_TRUE(s->IsInputFile(f.Scan));
  EXPECT_TRUE(s->IsInputFile(f.Dir + "/../" + fs::path(f.Dir).filename().string() + "/ct.nii.gz"));
  EXPECT_FALSE(s->SaveDeformedScan(f.Scan));
  EXPECT_NE(s->GetLastError().find("refusing to write over"), std::string::npos);
  EXPECT_FALSE(s->SaveObject(f.Labels));
  EXPECT_FALSE(s->SaveTissueTable(f.Tissues));
  EXPECT_FALSE(s->SaveSession(f.Tissues));
  EXPECT_EQ(ReadAll(f.Scan), scanBytes);
  EXPECT_EQ(ReadAll(f.Tissues), tableBytes);
  // With the flag it writes (the same table, so the file's content stays valid).
  ASSERT_TRUE(s->SaveTissueTable(f.Tissues, true)) << s->GetLastError();

  const std::string vts = f.Dir + "/deformed.vts";
  ASSERT_TRUE(s->SaveObject(vts)) << s->GetLastError();
  vtkNew<vtkXMLStructuredGridReader> reader;
  reader->SetFileName(vts.c_str());
  reader->Update();
  vtkStructuredGrid* back = reader->GetOutput();
  ASSERT_EQ(back->GetNumberOfPoints(), s->GetNumberOfElements());
  ASSERT_NE(back->GetPointData()->GetArray("Displacement"), nullptr);
  ASSERT_NE(back->GetPointData()->GetArray("Label"), nullptr);
  vtkDataArray* pts = back->GetPoints()->GetData();
  const auto state = Snapshot(s);
  ASSERT_EQ(static_cast<size_t>(pts->GetNumberOfValues()) * pts->GetDataTypeSize(), state.size());
  EXPECT_EQ(std::memcmp(pts->GetVoidPointer(0), state.data(), state.size()), 0);

  const std::string nii = f.Dir + "/deformed.nii.gz";
  ASSERT_TRUE(s->SaveDeformedScan(nii)) << s->GetLastError();
  auto image = ReadScan(nii);
  ASSERT_NE(image, nullptr);
  vtkDataArray* a = image->GetPointData()->GetScalars();
  vtkDataArray* b = s->GetDeformedImage()->GetOutput()->GetPointData()->GetScalars();
  ASSERT_EQ(a->GetNumberOfTuples(), b->GetNumberOfTuples());
  for (vtkIdType p = 0; p < a->GetNumberOfTuples(); ++p)
  {
    ASSERT_EQ(a->GetComponent(p, 0), b->GetComponent(p, 0)) << "voxel " << p;
  }
  EXPECT_FALSE(s->SaveDeformedScan(f.Dir + "/deformed.png"));
  EXPECT_NE(s->GetLastError().find("format"), std::string::npos);
  // A failed write says the reason (vtkChainMailOutputFile's checks), not a VTK error code.
  EXPECT_FALSE(s->SaveObject(f.Dir + "/no_such_folder/deformed.vts"));
  EXPECT_NE(s->GetLastError().find("no_such_folder\" does not exist"), std::string::npos)
    << s->GetLastError();
  EXPECT_EQ(s->GetLastError().find("error code"), std::string::npos) << s->GetLastError();
  EXPECT_FALSE(s->SaveObject(f.Dir));
  EXPECT_NE(s->GetLastError().find("is a directory"), std::string::npos) << s->GetLastError();
  // No temporary files (nor vtkChainMailOutputFile's ".cm" staging folders) left behind.
  for (const auto& entry : fs::directory_iterator(f.Dir))
  {
    const std::string name = entry.path().filename().string();
    EXPECT_EQ(name.find(".tmp"), std::string::npos) << entry.path();
    EXPECT_NE(name.rfind(".cm", 0), 0u) << entry.path();
  }
}

TEST(Session, ITKSnapImportAndExportThroughTheSession)
{
  const PhantomFiles f = WritePhantomFiles("session-itksnap");
  vtkNew<vtkChainMailSession> s;
  ASSERT_TRUE(LoadPhantom(s, f));
  const double stretch = s->GetTissueTable()->FindTissue(3)->Stretch[0];
  WriteText(f.Dir + "/snap.txt",
    "# ITK-SnAP Label Description File\n"
    "    0     0    0    0        0  0  0    \"Clear Label\"\n"
    "    3   200  100   50        1  1  1    \"Cortical bone\"\n");
  EventLog log(s);
  ASSERT_TRUE(s->ImportITKSnapLabels(f.Dir + "/snap.txt")) << s->GetLastError();
  EXPECT_EQ(log.Count[vtkChainMailSession::TissuesChangedEvent], 1);
  const auto* bone = s->GetTissueTable()->FindTissue(3);
  ASSERT_NE(bone, nullptr);
  EXPECT_EQ(bone->Name, "Cortical bone");
  EXPECT_DOUBLE_EQ(bone->Color[0], 200 / 255.0);
  EXPECT_DOUBLE_EQ(bone->Stretch[0], stretch);
  vtkLookupTable* lut = s->GetTissueLookupTable();
  EXPECT_EQ(lut->GetAnnotation(lut->GetAnnotatedValueIndex(vtkVariant(3))), "Cortical bone");
  ASSERT_TRUE(s->ExportITKSnapLabels(f.Dir + "/out.txt"));
  EXPECT_NE(ReadAll(f.Dir + "/out.txt").find("\"Cortical bone\""), std::string::npos);
  // Loading a .txt as a table merges names and colours the same way.
  ASSERT_TRUE(s->LoadTissueTable(f.Dir + "/snap.txt"));
  EXPECT_EQ(s->GetTissueTable()->GetNumberOfTissues(), 3);
}

TEST(Session, DefaultDatasetReportsWhatIsMissing)
{
  setenv("CHAINMAIL_ITK_EXAMPLES_DATA", "/nonexistent", 1);
  std::string scan, labels, tissues, why;
  const bool found = vtkChainMailSession::FindDefaultDataset(scan, labels, tissues, why);
  unsetenv("CHAINMAIL_ITK_EXAMPLES_DATA");
  // The environment folder is tried first and the system one after it.
  if (!found)
  {
    EXPECT_NE(why.find("insighttoolkit5-examples"), std::string::npos) << why;
  }
  else
  {
    EXPECT_TRUE(fs::exists(scan));
    EXPECT_TRUE(fs::exists(labels));
    EXPECT_TRUE(fs::exists(tissues));
  }
}

TEST(Session, LatticeSetStateRefusesBrokenLinksAndBadInput)
{
  const PhantomFiles f = WritePhantomFiles("session-setstate-bad");
  vtkNew<vtkChainMailSession> s;
  ASSERT_TRUE(LoadPhantom(s, f));
  vtkChainMailLattice* lattice = s->GetFilter()->GetLattice();
  int e[3] = { 0, 0, 0 };
  ASSERT_TRUE(FindElement(s, 2, 0.5, 0.5, 0.5, e));
  const auto rest = Snapshot(s);
  vtkNew<vtkIdList> ids;
  ids->InsertNextId(lattice->ElementId(e[0], e[1], e[2]));
  vtkNew<vtkDoubleArray> far;
  far->SetNumberOfComponents(3);
  double x[3];
  RestPosition(s, e, x);
  far->InsertNextTuple3(x[0] + 5.0, x[1], x[2]); // one element alone, 5 mm away
  EXPECT_FALSE(lattice->SetState(ids, far));
  EXPECT_NE(lattice->GetLastError().find("violates the limits"), std::string::npos)
    << lattice->GetLastError();
  EXPECT_TRUE(Snapshot(s) == rest);
  vtkNew<vtkDoubleArray> nan;
  nan->SetNumberOfComponents(3);
  nan->InsertNextTuple3(x[0], std::nan(""), x[2]);
  EXPECT_FALSE(lattice->SetState(ids, nan));
  EXPECT_NE(lattice->GetLastError().find("not finite"), std::string::npos);
  ids->SetId(0, -3);
  EXPECT_FALSE(lattice->SetState(ids, far));
  EXPECT_NE(lattice->GetLastError().find("outside the lattice"), std::string::npos);
  vtkNew<vtkDoubleArray> wrong;
  wrong->SetNumberOfComponents(3);
  wrong->SetNumberOfTuples(5);
  EXPECT_FALSE(lattice->SetState(wrong));
  EXPECT_TRUE(Snapshot(s) == rest);
  // A small move of one element (within every link's limits) is accepted.
  ids->SetId(0, lattice->ElementId(e[0], e[1], e[2]));
  vtkNew<vtkDoubleArray> near;
  near->SetNumberOfComponents(3);
  near->InsertNextTuple3(x[0] + 0.01, x[1], x[2]);
  EXPECT_TRUE(lattice->SetState(ids, near)) << lattice->GetLastError();
  EXPECT_FALSE(Snapshot(s) == rest);
  EXPECT_LE(lattice->GetMaxLimitViolation(), 1e-5);
}

TEST(Session, BuildTooLargeForMemoryKeepsTheObject)
{
  const PhantomFiles f = WritePhantomFiles("session-toolarge");
  vtkNew<vtkChainMailSession> s;
  ASSERT_TRUE(LoadPhantom(s, f));
  vtkChainMailFilter* filter = s->GetFilter();
  const auto state = Snapshot(s);
  vtkChainMailSession::BuildSettings b = s->GetBuildSettings();
  b.MaximumBytes = 1000; // far below what the grid needs
  s->SetBuildSettings(b);
  EXPECT_FALSE(s->BuildObject());
  EXPECT_NE(s->GetLastError().find("cannot build the object"), std::string::npos)
    << s->GetLastError();
  EXPECT_NE(s->GetLastError().find("use a stride or a crop"), std::string::npos)
    << s->GetLastError();
  EXPECT_EQ(s->GetFilter(), filter);
  EXPECT_TRUE(Snapshot(s) == state);
  // A build without labels names what is missing.
  vtkNew<vtkChainMailSession> empty;
  ASSERT_TRUE(empty->LoadScan(f.Scan));
  EXPECT_FALSE(empty->BuildObject());
  EXPECT_NE(empty->GetLastError().find("needs a label map"), std::string::npos);
  EXPECT_FALSE(empty->BeginDrag(0, 0, 0));
  EXPECT_NE(empty->GetLastError().find("no object"), std::string::npos);
  EXPECT_FALSE(empty->Undo());
}

//------------------------------------------------------------------------------
// A target the points cannot resolve (1e30 with float points) would wreck the object: the
// lattice refuses it, so every caller (drag, MOVES files, the CLI, Python) gets the error.
TEST(Session, TargetsThePointPrecisionCannotResolveAreRefused)
{
  const PhantomFiles f = WritePhantomFiles("session-far");
  vtkNew<vtkChainMailSession> s;
  ASSERT_TRUE(LoadPhantom(s, f));
  int e[3] = { 0, 0, 0 };
  ASSERT_TRUE(FindElement(s, 2, 0.5, 0.5, 0.5, e));
  const auto before = Snapshot(s);
  ASSERT_TRUE(s->BeginDrag(e[0], e[1], e[2])) << s->GetLastError();
  EXPECT_EQ(s->DragTo(1e30, 0.0, 0.0), -1.0);
  EXPECT_NE(s->GetLastError().find("too far from the origin"), std::string::npos)
    << s->GetLastError();
  s->EndDrag();
  EXPECT_EQ(Snapshot(s), before);

  const std::string moves = f.Dir + "/far_moves.txt";
  std::ofstream(moves) << e[0] << " " << e[1] << " " << e[2] << " 1e30 0 0\n";
  EXPECT_FALSE(s->PlayMovesFile(moves));
  EXPECT_NE(s->GetLastError().find("too far from the origin"), std::string::npos)
    << s->GetLastError();
  EXPECT_EQ(Snapshot(s), before);

  // Within the precision: the lattice's own helper agrees with what moves.
  std::string why;
  EXPECT_TRUE(vtkChainMailLattice::IsResolvable(1e3, 1.0, true, why));
  EXPECT_FALSE(vtkChainMailLattice::IsResolvable(1e5, 1.0, true, why));
  EXPECT_NE(why.find("float points resolve only"), std::string::npos) << why;
  EXPECT_TRUE(vtkChainMailLattice::IsResolvable(1e9, 1.0, false, why));
}

//------------------------------------------------------------------------------
// A failing MOVES line is one error ("FILE:LINE: why", like the list's parse errors), not one
// per nesting level.
TEST(Session, AFailingMoveIsReportedOnceAsFileColonLine)
{
  const PhantomFiles f = WritePhantomFiles("session-move-error");
  vtkNew<vtkChainMailSession> s;
  ASSERT_TRUE(LoadPhantom(s, f));
  int errors = 0;
  vtkNew<vtkCallbackCommand> count;
  count->SetClientData(&errors);
  count->SetCallback(
    [](vtkObject*, unsigned long, void* data, void*) { ++*static_cast<int*>(data); });
  s->AddObserver(vtkCommand::ErrorEvent, count);
  const std::string moves = f.Dir + "/outside.txt";
  std::ofstream(moves) << "# comment\n999 0 0 1 2 3\n";
  EXPECT_FALSE(s->PlayMovesFile(moves));
  EXPECT_EQ(errors, 1);
  EXPECT_EQ(s->GetLastError().rfind(moves + ":2: element (999, 0, 0)", 0), 0u) << s->GetLastError();
  EXPECT_EQ(s->GetLastError().find("line"), std::string::npos) << s->GetLastError();
}

//------------------------------------------------------------------------------
TEST(Session, TheCTPresetWithoutATableGetsTheShippedCTTable)
{
  const PhantomFiles f = WritePhantomFiles("session-ct-table");
  vtkNew<vtkChainMailSession> s;
  ASSERT_TRUE(s->LoadScan(f.Scan)) << s->GetLastError();
  EXPECT_EQ(s->GetTissueTable()->GetNumberOfTissues(), 0);
  vtkChainMailSession::SegmentationSettings seg;
  seg.Method = vtkChainMailScanSegmentation::CT_PRESET;
  s->SetSegmentationSettings(seg);
  ASSERT_TRUE(s->Segment()) << s->GetLastError();
  vtkChainMailTissueTable* table = s->GetTissueTable();
  ASSERT_EQ(table->GetNumberOfTissues(), 3);
  const vtkChainMailTissueTable::Tissue* bone = table->FindTissue(3);
  ASSERT_NE(bone, nullptr);
  EXPECT_EQ(bone->Name, "bone");
  EXPECT_EQ(bone->Compression[0], 1.0);
  EXPECT_EQ(bone->Stretch[0], 1.0);
  for (int a = 0; a < 3; ++a)
  {
    for (int b = a + 1; b < 3; ++b)
    {
      const double* ca = table->GetTissue(a).Color;
      const double* cb = table->GetTissue(b).Color;
      EXPECT_FALSE(ca[0] == cb[0] && ca[1] == cb[1] && ca[2] == cb[2]);
    }
  }
  // A table the user loaded stays.
  ASSERT_TRUE(s->LoadTissueTable(f.Tissues)) << s->GetLastError();
  vtkChainMailTissueTable::Tissue custom = *s->GetTissueTable()->FindTissue(1);
  custom.Name = "my fat";
  ASSERT_TRUE(s->SetTissue(custom));
  ASSERT_TRUE(s->Segment()) << s->GetLastError();
  EXPECT_EQ(s->GetTissueTable()->FindTissue(1)->Name, "my fat");
}
