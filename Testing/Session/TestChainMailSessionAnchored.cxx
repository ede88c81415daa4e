// The tissue editor's "anchored" checkbox through the session model (issue 14): the edit goes
// through SetTissue to the live object, the next drag sees it, the pin tool's pins stay, and a
// session file keeps it.
#include "ChainMailSessionTestUtilities.h"

#include "vtkChainMailFilter.h"
#include "vtkChainMailLattice.h"
#include "vtkChainMailSession.h"
#include "vtkChainMailTissueTable.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkStructuredGrid.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

using namespace chainmail_test;

namespace
{
constexpr int Bone = 3; // the CT preset's label; Data/tissues/ct.json anchors it

// Elements of `label` away from their rest position.
long Moved(vtkChainMailSession* s, int label)
{
  vtkDataArray* labels = s->GetRestGrid()->GetPointData()->GetArray("Label");
  vtkChainMailLattice* lattice = s->GetFilter()->GetLattice();
  long moved = 0;
  for (vtkIdType id = 0; id < labels->GetNumberOfTuples(); ++id)
  {
    double x[3], r[3];
    lattice->GetPoints()->GetPoint(id, x);
    lattice->GetRestPoints()->GetPoint(id, r);
    moved += labels->GetComponent(id, 0) == label && (x[0] != r[0] || x[1] != r[1] || x[2] != r[2]);
  }
  return moved;
}

// The positions of the elements of `label`.
std::vector<double> PositionsOf(vtkChainMailSession* s, int label)
{
  vtkDataArray* labels = s->GetRestGrid()->GetPointData()->GetArray("Label");
  std::vector<double> out;
  for (vtkIdType id = 0; id < labels->GetNumberOfTuples(); ++id)
  {
    if (labels->GetComponent(id, 0) == label)
    {
      double x[3];
      s->GetFilter()->GetLattice()->GetPoints()->GetPoint(id, x);
      out.insert(out.end(), x, x + 3);
    }
  }
  return out;
}

// Drag soft tissue next to the bone rod 6 mm along +x in 6 steps.
void Drag(vtkChainMailSession* s, const int ijk[3])
{
  double x[3];
  Position(s, ijk, x);
  ASSERT_TRUE(s->BeginDrag(ijk[0], ijk[1], ijk[2])) << s->GetLastError();
  for (int step = 1; step <= 6; ++step)
  {
    ASSERT_GE(s->DragTo(x[0] + step, x[1], x[2]), 0.0) << s->GetLastError();
  }
  s->EndDrag();
}
}

TEST(SessionAnchored, CheckboxEditReachesTheNextDragAndTheSessionFile)
{
  const PhantomFiles f = WritePhantomFiles("chainmail-session-anchored");
  vtkNew<vtkChainMailSession> s;
  ASSERT_TRUE(LoadPhantom(s, f)) << s->GetLastError();
  ASSERT_TRUE(s->GetTissueTable()->FindTissue(Bone)->Anchored);
  vtkDataArray* labels = s->GetRestGrid()->GetPointData()->GetArray("Label");
  long bone = 0;
  for (vtkIdType id = 0; id < labels->GetNumberOfTuples(); ++id)
  {
    bone += labels->GetComponent(id, 0) == Bone;
  }
  ASSERT_GT(bone, 10);
  s->GetFilter()->Update();
  EXPECT_EQ(bone, s->GetFilter()->GetNumberOfPinned());
  EXPECT_EQ(0, s->GetNumberOfPinned()); // the pin tool's count

  // The pin tool adds to the anchored bone.
  int pin[3] = { 0, 0, 0 }, grab[3] = { 0, 0, 0 };
  ASSERT_TRUE(FindElement(s, 2, 0.5, 0.5, 0.9, pin));
  ASSERT_TRUE(FindElement(s, 2, 0.5, 0.5, 0.5, grab)); // beside the rod through the centre
  ASSERT_TRUE(s->SetPinned(pin[0], pin[1], pin[2], true));
  EXPECT_EQ(bone + 1, s->GetFilter()->GetNumberOfPinned());
  EXPECT_EQ(1, s->GetNumberOfPinned());
  Drag(s, grab);
  EXPECT_EQ(0, Moved(s, Bone));
  EXPECT_GT(Moved(s, 2), 0);
  double pinned[3], rest[3];
  Position(s, pin, pinned);
  RestPosition(s, pin, rest);
  EXPECT_EQ(rest[0], pinned[0]);
  ASSERT_TRUE(s->Undo()) << s->GetLastError();

  // Unticked: the next drag carries the bone along; the tool's pin stays.
  vtkChainMailTissueTable::Tissue t = *s->GetTissueTable()->FindTissue(Bone);
  t.Anchored = false;
  ASSERT_TRUE(s->SetTissue(t)) << s->GetLastError();
  EXPECT_EQ(1, s->GetFilter()->GetNumberOfPinned());
  Drag(s, grab);
  EXPECT_GT(Moved(s, Bone), 0);
  Position(s, pin, pinned);
  EXPECT_EQ(rest[0], pinned[0]);
  EXPECT_EQ(rest[2], pinned[2]);

  // Ticked again (the deformation kept: the bone stays where the drag left it).
  const std::vector<unsigned char> before = Snapshot(s);
  t.Anchored = true;
  ASSERT_TRUE(s->SetTissue(t)) << s->GetLastError();
  EXPECT_TRUE(Snapshot(s) == before);
  EXPECT_EQ(bone + 1, s->GetFilter()->GetNumberOfPinned());
  const std::vector<double> boneBefore = PositionsOf(s, Bone);
  Drag(s, grab);
  EXPECT_TRUE(PositionsOf(s, Bone) == boneBefore);
  const std::vector<unsigned char> held = Snapshot(s);

  // The session file keeps the flag (and the state); the tool's pin comes back with it.
  const std::string file = f.Dir + "/anchored.chainmail";
  ASSERT_TRUE(s->SaveSession(file)) << s->GetLastError();
  t.Anchored = false;
  ASSERT_TRUE(s->SetTissue(t));
  vtkNew<vtkChainMailSession> r;
  ASSERT_TRUE(r->OpenSession(file)) << r->GetLastError();
  ASSERT_NE(nullptr, r->GetTissueTable()->FindTissue(Bone));
  EXPECT_TRUE(r->GetTissueTable()->FindTissue(Bone)->Anchored);
  r->GetFilter()->Update();
  EXPECT_EQ(bone + 1, r->GetFilter()->GetNumberOfPinned());
  EXPECT_EQ(1, r->GetNumberOfPinned());
  EXPECT_TRUE(Snapshot(r) == held);
}
