// The 4-lane relaxation kernel (SSE2, part of x86-64): plain loops and intrinsics only, like
// the AVX ones beside it, so that all three stay lane for lane the same arithmetic.
#include "vtkChainMailLatticeRelaxationKernels.h"

#ifdef __SSE2__
#include <emmintrin.h>

namespace chainmail
{
void PrepareRelaxRowSSE2(const float elastic[6][6], const float limit[6][6], float eps, float alpha,
  long long strideJ, long long strideK, RelaxRowSSE2Constants& out)
{
  for (int d = 0; d < 6; ++d)
  {
    for (int v = 0; v < 3; ++v)
    {
      for (int q = 0; q < 4; ++q)
      {
        const int c = (4 * v + q) % 3;
        out.ElasticLo[d][v][q] = elastic[d][c] - eps;
        out.ElasticHi[d][v][q] = elastic[d][3 + c] + eps;
        out.LimitLo[d][v][q] = limit[d][c];
        out.LimitHi[d][v][q] = limit[d][3 + c];
      }
    }
  }
  // Lanes of this colour: elements 0 and 2 of a block that starts on this colour.
  for (int v = 0; v < 3; ++v)
  {
    for (int q = 0; q < 4; ++q)
    {
      out.Mine[v][q] = ((4 * v + q) / 3) % 2 == 0 ? 0xffffffffu : 0u;
    }
  }
  const long long offsets[6] = { 3, -3, 3 * strideJ, -3 * strideJ, 3 * strideK, -3 * strideK };
  for (int d = 0; d < 6; ++d)
  {
    out.Offsets[d] = offsets[d];
  }
  out.Rate = alpha / 6.0f;
}

int RelaxRowSSE2(float* x, long long rowStart, int i, int last, int held,
  const RelaxRowSSE2Constants& c, double* maxMove, int* movedMin, int* movedMax)
{
  __m128 elasticLo[6][3], elasticHi[6][3], limitLo[6][3], limitHi[6][3], mine[3];
  for (int d = 0; d < 6; ++d)
  {
    for (int v = 0; v < 3; ++v)
    {
      elasticLo[d][v] = _mm_load_ps(c.ElasticLo[d][v]);
      elasticHi[d][v] = _mm_load_ps(c.ElasticHi[d][v]);
      limitLo[d][v] = _mm_load_ps(c.LimitLo[d][v]);
      limitHi[d][v] = _mm_load_ps(c.LimitHi[d][v]);
    }
  }
  for (int v = 0; v < 3; ++v)
  {
    mine[v] = _mm_load_ps(reinterpret_cast<const float*>(c.Mine[v]));
  }
  const __m128 rate = _mm_set1_ps(c.Rate);
  const __m128 signBits = _mm_set1_ps(-0.0f);
  const __m128 zero = _mm_setzero_ps();
  const float big = 3.402823466e+38f;
  for (; i + 3 <= last; i += 4)
  {
    if (held >= i && held < i + 4)
    {
      break; // the held element stays: the caller takes this block the scalar way
    }
    float* p = x + 3 * (rowStart + i);
    __m128 old[3], sum[3], lo[3], hi[3];
    for (int v = 0; v < 3; ++v)
    {
      old[v] = _mm_loadu_ps(p + 4 * v);
      sum[v] = zero;
      lo[v] = _mm_set1_ps(-big);
      hi[v] = _mm_set1_ps(big);
    }
    for (int d = 0; d < 6; ++d)
    {
      const float* q = p + c.Offsets[d];
      for (int v = 0; v < 3; ++v)
      {
        const __m128 n = _mm_loadu_ps(q + 4 * v);
        const __m128 dd = _mm_sub_ps(n, old[v]);
        const __m128 inside = _mm_min_ps(_mm_max_ps(dd, elasticLo[d][v]), elasticHi[d][v]);
        sum[v] = _mm_add_ps(sum[v], _mm_sub_ps(dd, inside));
        lo[v] = _mm_max_ps(lo[v], _mm_sub_ps(n, limitHi[d][v]));
        hi[v] = _mm_min_ps(hi[v], _mm_sub_ps(n, limitLo[d][v]));
      }
    }
    __m128 change = zero;
    for (int v = 0; v < 3; ++v)
    {
      const __m128 step = _mm_add_ps(old[v], _mm_mul_ps(rate, sum[v]));
      const __m128 clamped = _mm_min_ps(_mm_max_ps(step, lo[v]), hi[v]);
      // Keep a lane where its limits leave no room, where nothing pulls, or of the other
      // colour.
      const __m128 take =
        _mm_and_ps(_mm_and_ps(_mm_cmple_ps(lo[v], hi[v]), _mm_cmpneq_ps(sum[v], zero)), mine[v]);
      const __m128 next = _mm_or_ps(_mm_and_ps(take, clamped), _mm_andnot_ps(take, old[v]));
      change = _mm_max_ps(change, _mm_andnot_ps(signBits, _mm_sub_ps(next, old[v])));
      _mm_storeu_ps(p + 4 * v, next);
    }
    alignas(16) float lanes[4];
    _mm_store_ps(lanes, change);
    const float m01 = lanes[0] < lanes[1] ? lanes[1] : lanes[0];
    const float m23 = lanes[2] < lanes[3] ? lanes[3] : lanes[2];
    const double most = m01 < m23 ? m23 : m01;
    if (most > 0.0)
    {
      *maxMove = most > *maxMove ? most : *maxMove;
      *movedMin = i < *movedMin ? i : *movedMin;
      *movedMax = i + 2 > *movedMax ? i + 2 : *movedMax;
    }
  }
  return i;
}
}
#endif
