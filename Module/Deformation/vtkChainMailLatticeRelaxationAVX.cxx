// Compiled with -mavx or /arch:AVX (see CMakeLists.txt): plain loops and intrinsics
// only, no inline functions shared with other translation units.
#include "vtkChainMailLatticeRelaxationKernels.h"

#ifdef __AVX__ // else the compiler took no -mavx (or its equivalent): nothing here

#include <immintrin.h>

namespace chainmail
{
void PrepareRelaxRowAVX(const float elastic[6][6], const float limit[6][6], float eps, float alpha,
  long long strideJ, long long strideK, RelaxRowAVXConstants& out)
{
  for (int d = 0; d < 6; ++d)
  {
    for (int v = 0; v < 3; ++v)
    {
      for (int q = 0; q < 8; ++q)
      {
        const int c = (8 * v + q) % 3;
        out.ElasticLo[d][v][q] = elastic[d][c] - eps;
        out.ElasticHi[d][v][q] = elastic[d][3 + c] + eps;
        out.LimitLo[d][v][q] = limit[d][c];
        out.LimitHi[d][v][q] = limit[d][3 + c];
      }
    }
  }
  for (int v = 0; v < 3; ++v)
  {
    for (int q = 0; q < 8; ++q)
    {
      out.Mine[v][q] = ((8 * v + q) / 3) % 2 == 0 ? 0xffffffffu : 0u;
    }
  }
  const long long offsets[6] = { 3, -3, 3 * strideJ, -3 * strideJ, 3 * strideK, -3 * strideK };
  for (int d = 0; d < 6; ++d)
  {
    out.Offsets[d] = offsets[d];
  }
  out.Rate = alpha / 6.0f;
}

int RelaxRowAVX(float* x, long long rowStart, int i, int last, int held,
  const RelaxRowAVXConstants& c, double* maxMove, int* movedMin, int* movedMax)
{
  __m256 elasticLo[6][3], elasticHi[6][3], limitLo[6][3], limitHi[6][3], mine[3];
  for (int d = 0; d < 6; ++d)
  {
    for (int v = 0; v < 3; ++v)
    {
      elasticLo[d][v] = _mm256_load_ps(c.ElasticLo[d][v]);
      elasticHi[d][v] = _mm256_load_ps(c.ElasticHi[d][v]);
      limitLo[d][v] = _mm256_load_ps(c.LimitLo[d][v]);
      limitHi[d][v] = _mm256_load_ps(c.LimitHi[d][v]);
    }
  }
  for (int v = 0; v < 3; ++v)
  {
    mine[v] = _mm256_load_ps(reinterpret_cast<const float*>(c.Mine[v]));
  }
  const __m256 rate = _mm256_set1_ps(c.Rate);
  const __m256 signBits = _mm256_set1_ps(-0.0f);
  const __m256 zero = _mm256_setzero_ps();
  const float big = 3.402823466e+38f;
  for (; i + 7 <= last; i += 8)
  {
    if (held >= i && held < i + 8)
    {
      break; // the held element stays: the caller's kernel takes this block
    }
    float* p = x + 3 * (rowStart + i);
    __m256 old[3], sum[3], lo[3], hi[3];
    for (int v = 0; v < 3; ++v)
    {
      old[v] = _mm256_loadu_ps(p + 8 * v);
      sum[v] = zero;
      lo[v] = _mm256_set1_ps(-big);
      hi[v] = _mm256_set1_ps(big);
    }
    for (int d = 0; d < 6; ++d)
    {
      const float* q = p + c.Offsets[d];
      for (int v = 0; v < 3; ++v)
      {
        const __m256 n = _mm256_loadu_ps(q + 8 * v);
        const __m256 dd = _mm256_sub_ps(n, old[v]);
        const __m256 inside = _mm256_min_ps(_mm256_max_ps(dd, elasticLo[d][v]), elasticHi[d][v]);
        sum[v] = _mm256_add_ps(sum[v], _mm256_sub_ps(dd, inside));
        lo[v] = _mm256_max_ps(lo[v], _mm256_sub_ps(n, limitHi[d][v]));
        hi[v] = _mm256_min_ps(hi[v], _mm256_sub_ps(n, limitLo[d][v]));
      }
    }
    __m256 change = zero;
    for (int v = 0; v < 3; ++v)
    {
      const __m256 step = _mm256_add_ps(old[v], _mm256_mul_ps(rate, sum[v]));
      const __m256 clamped = _mm256_min_ps(_mm256_max_ps(step, lo[v]), hi[v]);
      const __m256 take = _mm256_and_ps(_mm256_and_ps(_mm256_cmp_ps(lo[v], hi[v], _CMP_LE_OQ),
                                          _mm256_cmp_ps(sum[v], zero, _CMP_NEQ_UQ)),
        mine[v]);
      const __m256 next =
        _mm256_or_ps(_mm256_and_ps(take, clamped), _mm256_andnot_ps(take, old[v]));
      change = _mm256_max_ps(change, _mm256_andnot_ps(signBits, _mm256_sub_ps(next, old[v])));
      _mm256_storeu_ps(p + 8 * v, next);
    }
    __m128 m = _mm_max_ps(_mm256_castps256_ps128(change), _mm256_extractf128_ps(change, 1));
    m = _mm_max_ps(m, _mm_movehl_ps(m, m));
    m = _mm_max_ss(m, _mm_shuffle_ps(m, m, 1));
    const double most = _mm_cvtss_f32(m);
    if (most > 0.0)
    {
      *maxMove = most > *maxMove ? most : *maxMove;
      *movedMin = i < *movedMin ? i : *movedMin;
      *movedMax = i + 6 > *movedMax ? i + 6 : *movedMax;
    }
  }
  return i;
}
}
#endif
