// Scripted drags through the session: the relaxation tolerance of PlayMoves' sweeps, and what
// the player does with a MOVES file's cut lines.
#include "ChainMailSessionTestUtilities.h"

#include "vtkChainMailMoveList.h"
#include "vtkChainMailUndoHistory.h"
#include "vtkImageData.h"
#include "vtkNew.h"

#include <gtest/gtest.h>

#include <sstream>

namespace
{
using namespace chainmail_test;

// The phantom after one drag of its soft tissue and `sweeps` relaxation sweeps at `tolerance`.
std::vector<unsigned char> Relaxed(const PhantomFiles& f, double tolerance, int sweeps)
{
  vtkNew<vtkChainMailSession> s;
  EXPECT_TRUE(LoadPhantom(s, f));
  s->SetRelaxationTolerance(tolerance);
  EXPECT_EQ(s->GetRelaxationTolerance(), tolerance);
  int e[3] = { 0, 0, 0 };
  EXPECT_TRUE(FindElement(s, 2, 0.3, 0.5, 0.5, e));
  double x[3];
  RestPosition(s, e, x);
  vtkNew<vtkChainMailMoveList> moves;
  moves->AddMove(e[0], e[1], e[2], x[0] - 1.5, x[1] + 0.5, x[2]);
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

TEST(Session, PlayMovesRefusesCutLinesNamingTheLine)
{
  // The one MOVES parser reads cut lines (issue 13); the viewer does not play them yet, and
  // says so at the line instead of skipping it. The moves before it are applied.
  const PhantomFiles f = WritePhantomFiles("session-cut-line");
  vtkNew<vtkChainMailSession> s;
  ASSERT_TRUE(LoadPhantom(s, f));
  int e[3] = { 0, 0, 0 };
  ASSERT_TRUE(FindElement(s, 2, 0.3, 0.5, 0.5, e));
  double x[3];
  RestPosition(s, e, x);
  std::ostringstream text;
  text.precision(17);
  text << e[0] << ' ' << e[1] << ' ' << e[2] << ' ' << x[0] - 0.5 << ' ' << x[1] << ' ' << x[2]
       << "\n# then a cut\ncut 0 0 0 1 0 0 0 1 0 1 1 0\n";
  vtkNew<vtkChainMailMoveList> moves;
  ASSERT_TRUE(moves->Parse(text.str(), "cut.txt")) << moves->GetLastError();
  EXPECT_EQ(s->PlayMoves(moves), 1);
  EXPECT_EQ(s->GetLastError(), "cut.txt:3: the viewer does not play cut lines yet");
  EXPECT_EQ(s->GetHistory()->GetNumberOfUndoSteps(), 1);
}
