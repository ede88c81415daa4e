// vtkChainMailSession::SetRelaxationTolerance: the relaxation stops once a sweep moves no
// element further than tolerance x the smallest rest length.
#include "ChainMailSessionTestUtilities.h"

#include "vtkChainMailMoveList.h"
#include "vtkImageData.h"
#include "vtkNew.h"

#include <gtest/gtest.h>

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
