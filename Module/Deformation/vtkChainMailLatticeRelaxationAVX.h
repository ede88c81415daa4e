// The float relaxation kernel for interior rows, 8 lanes wide (AVX). Its own translation unit
// is compiled with -mavx and holds nothing else, so no AVX code reaches a machine without AVX:
// callers check HaveAVX() first. The arithmetic is the SSE2 kernel's, lane for lane, so
// results do not depend on which kernel ran.
#ifndef vtkChainMailLatticeRelaxationAVX_h
#define vtkChainMailLatticeRelaxationAVX_h

namespace chainmail
{
// Per-lane constants of a half-sweep: for the six link directions (+i, -i, +j, -j, +k, -k)
// and the three vectors of a block of eight elements (24 floats), the dead zone (widened by
// rounding), the limits, and the lanes of the colour being updated.
struct alignas(32) RelaxRowAVXConstants
{
  float ElasticLo[6][3][8];
  float ElasticHi[6][3][8];
  float LimitLo[6][3][8];
  float LimitHi[6][3][8];
  unsigned int Mine[3][8];
  long long Offsets[6]; // in floats
  float Rate;           // alpha / 6
};

// elastic[d][0..5] = lo x, y, z, hi x, y, z of the dead zone for direction d; limit likewise.
void PrepareRelaxRowAVX(const float elastic[6][6], const float limit[6][6], float eps, float alpha,
  long long strideJ, long long strideK, RelaxRowAVXConstants& out);

// Update this colour's elements of blocks [i, i + 8) of the row whose element 0 is
// `rowStart`, while i + 7 <= last, stopping before a block holding element `held` (row
// index, or -1). Returns the next i; raises *maxMove and widens [*movedMin, *movedMax] (row
// indices of updated elements that moved).
int RelaxRowAVX(float* x, long long rowStart, int i, int last, int held,
  const RelaxRowAVXConstants& c, double* maxMove, int* movedMin, int* movedMax);
}

#endif
