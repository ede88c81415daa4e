// What the benchmark programs share: their input grid, their clock, their limit check.
#ifndef ChainMailBenchmarkCommon_h
#define ChainMailBenchmarkCommon_h

#include "ChainMailBenchmarkGrid.h"
#include "vtkChainMailLattice.h"

#include <benchmark/benchmark.h>

#include <chrono>
#include <limits>
#include <string>

using Clock = std::chrono::steady_clock;

inline double Seconds(Clock::time_point t0, Clock::time_point t1)
{
  return std::chrono::duration<double>(t1 - t0).count();
}

// A float state rounds every clamp: a link at its limit may be off by a few ulps of the
// coordinates (up to about 1.5 n here). Anything beyond this is a real violation.
inline double ViolationTolerance(int n)
{
  return 1e-5 + 8.0 * std::numeric_limits<float>::epsilon() * 1.5 * n;
}

// Check the state after the timed loop; false (and the benchmark skipped with an error)
// when a link is violated.
inline bool CheckState(benchmark::State& state, vtkChainMailLattice* lattice)
{
  const double violation = lattice->GetMaxLimitViolation();
  state.counters["violation"] = violation;
  if (violation > ViolationTolerance(lattice->GetDimensions()[0]))
  {
    state.SkipWithError(
      ("the state violates the limits by " + std::to_string(violation) + " of a rest length")
        .c_str());
    return false;
  }
  return true;
}

#endif
