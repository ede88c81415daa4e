// The float relaxation kernel for interior rows, 8 lanes wide (AVX) and 16 lanes wide
// (AVX-512). Each lives in its own translation unit compiled with -mavx or -mavx512f that holds
// nothing else, so no such code reaches a machine without it: callers check the CPU first. The
// arithmetic is the SSE2 kernel's, lane for lane, so results do not depend on which kernel ran.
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

// The same for blocks of sixteen elements (48 floats), AVX-512 (AVX512F).
struct alignas(64) RelaxRowAVX512Constants
{
  float ElasticLo[6][3][16];
  float ElasticHi[6][3][16];
  float LimitLo[6][3][16];
  float LimitHi[6][3][16];
  unsigned short Mine[3]; // lane masks
  long long Offsets[6];
  float Rate;
};

void PrepareRelaxRowAVX512(const float elastic[6][6], const float limit[6][6], float eps,
  float alpha, long long strideJ, long long strideK, RelaxRowAVX512Constants& out);

// As RelaxRowAVX, sixteen elements a block, while i + 15 <= last.
int RelaxRowAVX512(float* x, long long rowStart, int i, int last, int held,
  const RelaxRowAVX512Constants& c, double* maxMove, int* movedMin, int* movedMax);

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
