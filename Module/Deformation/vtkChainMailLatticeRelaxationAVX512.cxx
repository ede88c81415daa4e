// Compiled with -mavx512f or /arch:AVX512 (see CMakeLists.txt): plain loops and intrinsics only, no
// inline functions shared with other translation units.
#include "vtkChainMailLatticeRelaxationKernels.h"

#ifdef __AVX512F__ // else the compiler took no -mavx512f (or its equivalent): nothing here

// GCC 12's AVX-512 headers start some casts and extracts from an undefined vector and then
// warn about it (-Wmaybe-uninitialized) where they are inlined: a known false positive.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <immintrin.h>

namespace chainmail
{
void PrepareRelaxRowAVX512(const float elastic[6][6], const float limit[6][6], float eps,
  float alpha, long long strideJ, long long strideK, RelaxRowAVX512Constants& out)
{
  for (int d = 0; d < 6; ++d)
  {
    for (int v = 0; v < 3; ++v)
    {
      for (int q = 0; q < 16; ++q)
      {
        const int c = (16 * v + q) % 3;
        out.ElasticLo[d][v][q] = elastic[d][c] - eps;
        out.ElasticHi[d][v][q] = elastic[d][3 + c] + eps;
        out.LimitLo[d][v][q] = limit[d][c];
        out.LimitHi[d][v][q] = limit[d][3 + c];
      }
    }
  }
  for (int v = 0; v < 3; ++v)
  {
    unsigned short mask = 0;
    for (int q = 0; q < 16; ++q)
    {
      mask |= ((16 * v + q) / 3) % 2 == 0 ? static_cast<unsigned short>(1u << q) : 0;
    }
    out.Mine[v] = mask;
  }
  const long long offsets[6] = { 3, -3, 3 * strideJ, -3 * strideJ, 3 * strideK, -3 * strideK };
  for (int d = 0; d < 6; ++d)
  {
    out.Offsets[d] = offsets[d];
  }
  out.Rate = alpha / 6.0f;
}

int RelaxRowAVX512(float* x, long long rowStart, int i, int last, int held,
  const RelaxRowAVX512Constants& c, double* maxMove, int* movedMin, int* movedMax)
{
  __m512 elasticLo[6][3], elasticHi[6][3], limitLo[6][3], limitHi[6][3];
  for (int d = 0; d < 6; ++d)
  {
    for (int v = 0; v < 3; ++v)
    {
      elasticLo[d][v] = _mm512_load_ps(c.ElasticLo[d][v]);
      elasticHi[d][v] = _mm512_load_ps(c.ElasticHi[d][v]);
      limitLo[d][v] = _mm512_load_ps(c.LimitLo[d][v]);
      limitHi[d][v] = _mm512_load_ps(c.LimitHi[d][v]);
    }
  }
  const __m512 rate = _mm512_set1_ps(c.Rate);
  const __m512 zero = _mm512_setzero_ps();
  const float big = 3.402823466e+38f;
  for (; i + 15 <= last; i += 16)
  {
    if (held >= i && held < i + 16)
    {
      break; // the held element stays: the caller's kernel takes this block
    }
    float* p = x + 3 * (rowStart + i);
    __m512 old[3], sum[3], lo[3], hi[3];
    for (int v = 0; v < 3; ++v)
    {
      old[v] = _mm512_loadu_ps(p + 16 * v);
      sum[v] = zero;
      lo[v] = _mm512_set1_ps(-big);
      hi[v] = _mm512_set1_ps(big);
    }
    for (int d = 0; d < 6; ++d)
    {
      const float* q = p + c.Offsets[d];
      for (int v = 0; v < 3; ++v)
      {
        const __m512 n = _mm512_loadu_ps(q + 16 * v);
        const __m512 dd = _mm512_sub_ps(n, old[v]);
        const __m512 inside = _mm512_min_ps(_mm512_max_ps(dd, elasticLo[d][v]), elasticHi[d][v]);
        sum[v] = _mm512_add_ps(sum[v], _mm512_sub_ps(dd, inside));
        lo[v] = _mm512_max_ps(lo[v], _mm512_sub_ps(n, limitHi[d][v]));
        hi[v] = _mm512_min_ps(hi[v], _mm512_sub_ps(n, limitLo[d][v]));
      }
    }
    const __m512i magnitude = _mm512_set1_epi32(0x7fffffff);
    __m512 change = zero;
    for (int v = 0; v < 3; ++v)
    {
      const __m512 step = _mm512_add_ps(old[v], _mm512_mul_ps(rate, sum[v]));
      const __m512 clamped = _mm512_min_ps(_mm512_max_ps(step, lo[v]), hi[v]);
      const __mmask16 take = _mm512_cmp_ps_mask(lo[v], hi[v], _CMP_LE_OQ) &
        _mm512_cmp_ps_mask(sum[v], zero, _CMP_NEQ_UQ) & c.Mine[v];
      const __m512 next = _mm512_mask_blend_ps(take, old[v], clamped);
      const __m512 delta = _mm512_sub_ps(next, old[v]);
      change = _mm512_max_ps(
        change, _mm512_castsi512_ps(_mm512_and_si512(_mm512_castps_si512(delta), magnitude)));
      _mm512_storeu_ps(p + 16 * v, next);
    }
    // Largest lane (GCC 12's _mm512_reduce_max_ps trips -Wmaybe-uninitialized).
    const __m256 halves = _mm256_max_ps(_mm512_castps512_ps256(change),
      _mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(change), 1)));
    __m128 m = _mm_max_ps(_mm256_castps256_ps128(halves), _mm256_extractf128_ps(halves, 1));
    m = _mm_max_ps(m, _mm_movehl_ps(m, m));
    m = _mm_max_ss(m, _mm_shuffle_ps(m, m, 1));
    const float most = _mm_cvtss_f32(m);
    if (most > 0.0f)
    {
      *maxMove = most > *maxMove ? most : *maxMove;
      *movedMin = i < *movedMin ? i : *movedMin;
      *movedMax = i + 14 > *movedMax ? i + 14 : *movedMax;
    }
  }
  return i;
}
}
#endif
