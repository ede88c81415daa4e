// The float relaxation kernel for interior rows, 4 lanes wide (SSE2), 8 lanes wide (AVX) and
// 16 lanes wide (AVX-512). Each lives in its own translation unit that holds nothing else; the
// AVX ones are compiled with the compiler's AVX / AVX-512F flag (CMakeLists.txt), so no such
// code reaches a machine without it: callers check the CPU first. The arithmetic is the same,
// lane for lane, so results do not depend on which kernel ran.
#ifndef vtkChainMailLatticeRelaxationKernels_h
#define vtkChainMailLatticeRelaxationKernels_h

namespace chainmail
{
// Per-lane constants of a half-sweep for blocks of four elements (12 floats, three vectors
// holding x y z x | y z x y | z x y z), SSE2.
struct alignas(16) RelaxRowSSE2Constants
{
  float ElasticLo[6][3][4];
  float ElasticHi[6][3][4];
  float LimitLo[6][3][4];
  float LimitHi[6][3][4];
  unsigned int Mine[3][4];
  long long Offsets[6]; // in floats
  float Rate;           // alpha / 6
};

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
void PrepareRelaxRowSSE2(const float elastic[6][6], const float limit[6][6], float eps, float alpha,
  long long strideJ, long long strideK, RelaxRowSSE2Constants& out);

// As RelaxRowAVX, four elements a block, while i + 3 <= last; a block that moved widens
// [*movedMin, *movedMax] by both of its elements of this colour.
int RelaxRowSSE2(float* x, long long rowStart, int i, int last, int held,
  const RelaxRowSSE2Constants& c, double* maxMove, int* movedMin, int* movedMax);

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
