// Scripted drags through the session: the relaxation tolerance of PlayMoves' sweeps, and what
// the player does with a MOVES file's cut lines (the scalpel's cuts, in file order).
#include "ChainMailSessionTestUtilities.h"

#include "vtkChainMailMoveList.h"
#include "vtkChainMailUndoHistory.h"
#include "vtkImageData.h"
#include "vtkNew.h"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

namespace
{
using namespace chainmail_test;

// The phantom object in `s`, and the move "`dx` from the rest position" of a soft element as
// the text of a MOVES line.
std::string LoadAndPickMove(vtkChainMailSession* s, const PhantomFiles& f, double dx, double dy)
{
  EXPECT_TRUE(LoadPhantom(s, f));
  int e[3] = { 0, 0, 0 };
  EXPECT_TRUE(FindElement(s, 2, 0.3, 0.5, 0.5, e));
  double x[3];
  RestPosition(s, e, x);
  std::ostringstream line;
  line.precision(17);
  line << e[0] << ' ' << e[1] << ' ' << e[2] << ' ' << x[0] + dx << ' ' << x[1] + dy << ' ' << x[2]
       << '\n';
  return line.str();
}

// The phantom after one drag of its soft tissue and `sweeps` relaxation sweeps at `tolerance`.
std::vector<unsigned char> Relaxed(const PhantomFiles& f, double tolerance, int sweeps)
{
  vtkNew<vtkChainMailSession> s;
  vtkNew<vtkChainMailMoveList> moves;
  EXPECT_TRUE(moves->Parse(LoadAndPickMove(s, f, -1.5, 0.5)));
  s->SetRelaxationTolerance(tolerance);
  EXPECT_EQ(s->GetRelaxationTolerance(), tolerance);
  EXPECT_EQ(s->PlayMoves(moves, sweeps), 1) << s->GetLastError();
  return Snapshot(s);
}
}

TEST(Session, RelaxationToleranceStopsTheSweeps)
{
  const PhantomFiles f = WritePhantomFiles("session-tolerance");
  // A tolerance larger than any sweep's motion: the first sweep ends the relaxation.
  const std::vector<unsigned char> loose = Relaxed(f, 1e6, 40);
  EXPECT_EQ(loose, Relaxed(f, 1e6, 1));
  // The default tolerance keeps sweeping: another state than after one sweep.
  const std::vector<unsigned char> tight = Relaxed(f, 1e-6, 40);
  EXPECT_NE(tight, loose);
  // Negative values clamp to 0 (sweep until the budget ends).
  vtkNew<vtkChainMailSession> s;
  s->SetRelaxationTolerance(-1.0);
  EXPECT_EQ(s->GetRelaxationTolerance(), 0.0);
}

TEST(Session, PlayMovesCutsInFileOrderLikeTheScalpel)
{
  // A MOVES file's cut lines are the scalpel's cuts (issue 13), in file order: a move, a cut
  // across the object at mid height, a move again; each its own undo step. Played, the file
  // gives the state of the same drags and cut made directly.
  const PhantomFiles f = WritePhantomFiles("session-cut-line");
  vtkNew<vtkChainMailSession> played;
  const std::string move = LoadAndPickMove(played, f, -1.5, 0.5);
  double b[6];
  played->GetRestGrid()->GetBounds(b);
  const double y = 0.5 * (b[2] + b[3]);
  std::ostringstream cut;
  cut.precision(17);
  cut << "cut " << b[0] - 1 << ' ' << y << ' ' << b[4] - 1 << ' ' << b[0] - 1 << ' ' << y << ' '
      << b[5] + 1 << ' ' << b[1] + 1 << ' ' << y << ' ' << b[4] - 1 << ' ' << b[1] + 1 << ' ' << y
      << ' ' << b[5] + 1 << '\n';
  // The same element again, 1 mm back toward its rest position (the same target would move
  // nothing).
  vtkNew<vtkChainMailMoveList> first;
  ASSERT_TRUE(first->Parse(move)) << first->GetLastError();
  const auto& m0 = first->GetEntry(0);
  std::ostringstream again;
  again.precision(17);
  again << m0.Index[0] << ' ' << m0.Index[1] << ' ' << m0.Index[2] << ' ' << m0.Target[0] + 1.0
        << ' ' << m0.Target[1] << ' ' << m0.Target[2] << '\n';
  vtkNew<vtkChainMailMoveList> moves;
  ASSERT_TRUE(moves->Parse(move + "# then a cut\n" + cut.str() + again.str(), "cut.txt"))
    << moves->GetLastError();
  ASSERT_EQ(moves->GetNumberOfEntries(), 3);
  const int before = played->GetHistory()->GetNumberOfUndoSteps();
  EXPECT_EQ(played->PlayMoves(moves), 3) << played->GetLastError();
  EXPECT_GT(played->GetNumberOfSeveredLinks(), 0);
  EXPECT_EQ(played->GetHistory()->GetNumberOfUndoSteps(), before + 3);

  vtkNew<vtkChainMailSession> direct;
  ASSERT_TRUE(LoadPhantom(direct, f)) << direct->GetLastError();
  for (int n = 0; n < 3; ++n)
  {
    const auto& m = moves->GetEntry(n);
    if (m.Kind == vtkChainMailMoveList::CUT)
    {
      EXPECT_GT(direct->Cut(m.Blade, m.Blade + 3, m.Blade + 6, m.Blade + 9), 0);
      continue;
    }
    ASSERT_TRUE(direct->BeginDrag(m.Index[0], m.Index[1], m.Index[2]));
    EXPECT_GE(direct->DragTo(m.Target[0], m.Target[1], m.Target[2]), 0.0);
    direct->EndDrag();
  }
  EXPECT_EQ(Snapshot(played), Snapshot(direct));
  EXPECT_EQ(played->GetNumberOfSeveredLinks(), direct->GetNumberOfSeveredLinks());
  // The cut's undo step heals it, as the scalpel's does.
  ASSERT_TRUE(played->Undo());
  ASSERT_TRUE(played->Undo());
  EXPECT_EQ(played->GetNumberOfSeveredLinks(), 0);
}

TEST(Session, PlayMovesStopsAtAFailingCutLineNamingIt)
{
  // A degenerate blade is refused at its line; the moves before it are applied.
  const PhantomFiles f = WritePhantomFiles("session-bad-cut-line");
  vtkNew<vtkChainMailSession> s;
  const std::string text =
    LoadAndPickMove(s, f, -0.5, 0.0) + "# then a cut\ncut 0 0 0 0 0 0 0 0 0 0 0 0\n";
  vtkNew<vtkChainMailMoveList> moves;
  ASSERT_TRUE(moves->Parse(text, "cut.txt")) << moves->GetLastError();
  const int before = s->GetHistory()->GetNumberOfUndoSteps();
  EXPECT_EQ(s->PlayMoves(moves), 1);
  EXPECT_EQ(s->GetLastError().rfind("cut.txt:3: cannot cut: ", 0), 0u) << s->GetLastError();
  EXPECT_EQ(s->GetHistory()->GetNumberOfUndoSteps(), before + 1);
}
