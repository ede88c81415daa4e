// Scripted drags through the session: the relaxation tolerance of PlayMoves' sweeps, and what
// the player does with a MOVES file's cut lines.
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

TEST(Session, PlayMovesRefusesCutLinesNamingTheLine)
{
  // The one MOVES parser reads cut lines (issue 13); the viewer does not play them yet, and
  // says so at the line instead of skipping it. The moves before it are applied.
  const PhantomFiles f = WritePhantomFiles("session-cut-line");
  vtkNew<vtkChainMailSession> s;
  const std::string text =
    LoadAndPickMove(s, f, -0.5, 0.0) + "# then a cut\ncut 0 0 0 1 0 0 0 1 0 1 1 0\n";
  vtkNew<vtkChainMailMoveList> moves;
  ASSERT_TRUE(moves->Parse(text, "cut.txt")) << moves->GetLastError();
  EXPECT_EQ(s->PlayMoves(moves), 1);
  EXPECT_EQ(s->GetLastError(), "cut.txt:3: the viewer does not play cut lines yet");
  EXPECT_EQ(s->GetHistory()->GetNumberOfUndoSteps(), 1);
}
