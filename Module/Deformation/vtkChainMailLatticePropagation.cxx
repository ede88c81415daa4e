// One ChainMail move: the homogeneous plane sweep (Gibson's order, no candidate lists) and
// the general path for varying limits and non-convex objects (Enhanced ChainMail: the most
// violated candidate first, revisits until every link holds).
#include "vtkChainMailLatticeInternals.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

#ifdef __SSE2__
#include <emmintrin.h> // the float fast path's row kernel
#endif

using chainmail::Box3;
using chainmail::LinkBox;
using chainmail::Violation;
using Internals = vtkChainMailLattice::vtkInternals;

// The search's per-neighbour step, six call sites per settled element: GCC stops inlining
// it once the settle grows, which cost 17 % of the soak (a call and its captures reloaded
// per neighbour).
#if defined(__GNUC__)
#define CHAINMAIL_ALWAYS_INLINE __attribute__((always_inline))
#else
#define CHAINMAIL_ALWAYS_INLINE
#endif

namespace
{
template <typename T>
inline void Record(Internals& in, T* X, vtkIdType id)
{
  // The arrays are sized once (Propagate), so a move never allocates.
  const size_t n = in.Log.Size++;
  in.Log.Ids[n] = id;
  T* old = in.Log.Old(X) + 3 * n;
  old[0] = X[3 * id];
  old[1] = X[3 * id + 1];
  old[2] = X[3 * id + 2];
}

//------------------------------------------------------------------------------
// The homogeneous fast path. Each element's sponsor is its neighbour toward the grabbed
// element along k, else along j, else along i (the paper's list order), so propagation is
// a sweep: the grabbed row, the grabbed plane row by row, then plane after plane.
template <typename T, bool Checked>
class FastSweep
{
public:
  FastSweep(Internals& in, T* x, const T* const (*off)[2])
    : In(in)
    , X(x)
    , Off(off)
  {
  }

  // Clamp `child` per component into the link box around `sponsor`. Returns whether it
  // moved; a pinned child that would move sets HitPin instead.
  bool Step(vtkIdType child, vtkIdType sponsor, const T* off)
  {
    T* c = this->X + 3 * child;
    const T* s = this->X + 3 * sponsor;
    T n[3];
    for (int a = 0; a < 3; ++a)
    {
      const T lo = s[a] + off[a];
      const T hi = s[a] + off[3 + a];
      n[a] = c[a] < lo ? lo : (c[a] > hi ? hi : c[a]);
    }
    if (n[0] == c[0] && n[1] == c[1] && n[2] == c[2])
    {
      return false;
    }
    if (Checked)
    {
      if (!this->In.Pins.Flags.empty() && this->In.Pins.Flags[child])
      {
        this->In.Changes.HitPin = true;
        return false;
      }
      Record(this->In, this->X, child);
    }
    c[0] = n[0];
    c[1] = n[1];
    c[2] = n[2];
    ++this->In.Changes.AttemptMoved;
    return true;
  }

  // The unchecked inner loop of the plane sweep, kept in registers: the flag stores
  // (unsigned char, which may alias anything) would otherwise force reloads of every
  // member and offset on each element.
  void SweepRow(vtkIdType rowId, vtkIdType back, int i0, int i1, const unsigned char* pf,
    unsigned char* cf, const T* off, int& rowLo, int& rowHi)
  {
    vtkIdType moved = 0;
    int first = std::numeric_limits<int>::max(), last = -1;
    int i = i0;
#ifdef __SSE2__
    if constexpr (std::is_same<T, float>::value)
    {
      i = SweepRowSSE2(
        this->X + 3 * rowId, this->X + 3 * (rowId - back), pf, cf, i0, i1, off, moved, first, last);
    }
#endif
    const T lo0 = off[0], lo1 = off[1], lo2 = off[2], hi0 = off[3], hi1 = off[4], hi2 = off[5];
    T* c = this->X + 3 * (rowId + i);
    const T* sp = c - 3 * back;
    for (; i <= i1; ++i, c += 3, sp += 3)
    {
      unsigned char m = 0;
      if (pf[i])
      {
        const T c0 = c[0], c1 = c[1], c2 = c[2];
        const T n0 = std::min(std::max(c0, sp[0] + lo0), sp[0] + hi0);
        const T n1 = std::min(std::max(c1, sp[1] + lo1), sp[1] + hi1);
        const T n2 = std::min(std::max(c2, sp[2] + lo2), sp[2] + hi2);
        if (n0 != c0 || n1 != c1 || n2 != c2)
        {
          c[0] = n0;
          c[1] = n1;
          c[2] = n2;
          m = 1;
          ++moved;
          first = std::min(first, i);
          last = i;
        }
      }
      cf[i] = m;
    }
    this->In.Changes.AttemptMoved += moved;
    rowLo = first;
    rowHi = last;
  }

#ifdef __SSE2__
  // Four elements (twelve floats, three vectors) a step; returns where the scalar tail
  // starts. Lanes hold x y z x | y z x y | z x y z, so the offsets come in three rotations.
  static int SweepRowSSE2(float* cx, const float* sx, const unsigned char* pf, unsigned char* cf,
    int i0, int i1, const float* off, vtkIdType& moved, int& first, int& last)
  {
    struct Tables
    {
      unsigned char ElementsOf[4096]; // 12 changed-lane bits -> 4 changed-element bits
      uint32_t FlagBytes[16];         // 4 element bits -> 4 flag bytes
      __m128 Keep[16][3];             // lanes of the flagged elements
      Tables()
      {
        for (int lanes = 0; lanes < 4096; ++lanes)
        {
          int e4 = 0;
          for (int e = 0; e < 4; ++e)
          {
            e4 |= ((lanes >> (3 * e)) & 7) ? 1 << e : 0;
          }
          this->ElementsOf[lanes] = static_cast<unsigned char>(e4);
        }
        for (int f = 0; f < 16; ++f)
        {
          uint32_t bytes = 0;
          alignas(16) uint32_t bits[12];
          for (int e = 0; e < 4; ++e)
          {
            bytes |= (f >> e & 1) ? 1u << (8 * e) : 0u;
          }
          for (int q = 0; q < 12; ++q)
          {
            bits[q] = (f >> (q / 3) & 1) ? 0xffffffffu : 0u;
          }
          this->FlagBytes[f] = bytes;
          for (int v = 0; v < 3; ++v)
          {
            this->Keep[f][v] = _mm_load_ps(reinterpret_cast<const float*>(bits + 4 * v));
          }
        }
      }
    };
    static const Tables tables;
    const __m128 lo[3] = { _mm_setr_ps(off[0], off[1], off[2], off[0]),
      _mm_setr_ps(off[1], off[2], off[0], off[1]), _mm_setr_ps(off[2], off[0], off[1], off[2]) };
    const __m128 hi[3] = { _mm_setr_ps(off[3], off[4], off[5], off[3]),
      _mm_setr_ps(off[4], off[5], off[3], off[4]), _mm_setr_ps(off[5], off[3], off[4], off[5]) };
    int i = i0;
    for (; i + 3 <= i1; i += 4)
    {
      uint32_t flags;
      std::memcpy(&flags, pf + i, 4);
      if (flags == 0)
      {
        std::memcpy(cf + i, &flags, 4);
        continue;
      }
      const int flagged = (_mm_movemask_epi8(_mm_cmpeq_epi8(
                             _mm_cvtsi32_si128(static_cast<int>(flags)), _mm_setzero_si128())) &
                            0xF) ^
        0xF;
      float* c = cx + 3 * i;
      const float* sp = sx + 3 * i;
      __m128 old[3], next[3];
      int changed = 0;
      for (int v = 0; v < 3; ++v)
      {
        old[v] = _mm_loadu_ps(c + 4 * v);
        const __m128 s4 = _mm_loadu_ps(sp + 4 * v);
        next[v] = _mm_min_ps(_mm_max_ps(old[v], _mm_add_ps(s4, lo[v])), _mm_add_ps(s4, hi[v]));
        if (flagged != 0xF) // elements whose sponsor did not move stay
        {
          next[v] = _mm_or_ps(_mm_and_ps(tables.Keep[flagged][v], next[v]),
            _mm_andnot_ps(tables.Keep[flagged][v], old[v]));
        }
        changed |= _mm_movemask_ps(_mm_cmpneq_ps(next[v], old[v])) << (4 * v);
      }
      const int elements = tables.ElementsOf[changed];
      std::memcpy(cf + i, &tables.FlagBytes[elements], 4);
      if (elements)
      {
        for (int v = 0; v < 3; ++v)
        {
          _mm_storeu_ps(c + 4 * v, next[v]);
        }
        moved += __builtin_popcount(elements);
        first = std::min(first, i + __builtin_ctz(elements));
        last = i + 31 - __builtin_clz(elements);
      }
    }
    return i;
  }
#endif

  bool Run(int gi, int gj, int gk, const double target[3])
  {
    Internals& in = this->In;
    const int ni = in.Dims[0], nj = in.Dims[1], nk = in.Dims[2];
    const vtkIdType nij = in.Stride[2];
    unsigned char* base = in.Sweep.Base.data();

    // Clear what the previous sweep left in the grabbed plane's flags.
    for (int j = in.Sweep.BaseBox[2]; j <= in.Sweep.BaseBox[3]; ++j)
    {
      std::fill_n(
        base + j * ni + in.Sweep.BaseBox[0], in.Sweep.BaseBox[1] - in.Sweep.BaseBox[0] + 1, 0);
    }
    in.Sweep.BaseBox[0] = in.Sweep.BaseBox[2] = 0;
    in.Sweep.BaseBox[1] = in.Sweep.BaseBox[3] = -1;

    const vtkIdType g = gi + gj * static_cast<vtkIdType>(ni) + gk * nij;
    T* x = this->X + 3 * g;
    const T p[3] = { static_cast<T>(target[0]), static_cast<T>(target[1]),
      static_cast<T>(target[2]) };
    if (x[0] == p[0] && x[1] == p[1] && x[2] == p[2])
    {
      return true;
    }
    if (Checked)
    {
      if (!in.Pins.Flags.empty() && in.Pins.Flags[g])
      {
        return false;
      }
      Record(in, this->X, g);
    }
    std::copy_n(p, 3, x);
    in.Changes.AttemptMoved = 1;

    // The grabbed row.
    const vtkIdType row = g - gi;
    int ilo = gi, ihi = gi;
    while (ihi + 1 < ni && this->Step(row + ihi + 1, row + ihi, this->Off[0][0]))
    {
      ++ihi;
    }
    while (ilo > 0 && this->Step(row + ilo - 1, row + ilo, this->Off[0][1]))
    {
      --ilo;
    }
    if (Checked && in.Changes.HitPin)
    {
      return false;
    }
    in.Changes.MarkRow(gj, gk, ilo, ihi);
    std::fill_n(base + gj * ni + ilo, ihi - ilo + 1, 1);
    int pb[4] = { ilo, ihi, gj, gj }; // bounding box of moved elements in the grabbed plane

    // The grabbed plane: rows j != gj are sponsored by the row toward gj.
    const vtkIdType plane = gk * nij;
    for (int dir = 0; dir < 2; ++dir)
    {
      const int dj = dir == 0 ? 1 : -1;
      const T* off = this->Off[1][dir];
      int a = ilo, b = ihi;
      for (int j = gj + dj; j >= 0 && j < nj && a <= b; j += dj)
      {
        const unsigned char* prev = base + (j - dj) * ni;
        unsigned char* cur = base + j * ni;
        const vtkIdType rowId = plane + j * static_cast<vtkIdType>(ni);
        int na = std::numeric_limits<int>::max(), nb = -1;
        for (int i = a; i <= b; ++i)
        {
          if (prev[i] && this->Step(rowId + i, rowId - dj * ni + i, off))
          {
            cur[i] = 1;
            na = std::min(na, i);
            nb = i;
          }
        }
        a = na;
        b = nb;
        if (a <= b)
        {
          in.Changes.MarkRow(j, gk, a, b);
          pb[0] = std::min(pb[0], a);
          pb[1] = std::max(pb[1], b);
          pb[2] = std::min(pb[2], j);
          pb[3] = std::max(pb[3], j);
        }
        if (Checked && in.Changes.HitPin)
        {
          std::copy_n(pb, 4, in.Sweep.BaseBox);
          return false;
        }
      }
    }
    std::copy_n(pb, 4, in.Sweep.BaseBox);
    Box3 moved{ { pb[0], pb[2], gk }, { pb[1], pb[3], gk } };

    // Planes k != gk are sponsored by the plane toward gk, element by element: a dense,
    // sequential sweep over the moved region of the previous plane.
    for (int dir = 0; dir < 2; ++dir)
    {
      const int dk = dir == 0 ? 1 : -1;
      const T* off = this->Off[2][dir];
      const unsigned char* prev = base;
      unsigned char* cur = in.Sweep.Ping.data();
      int box[4] = { pb[0], pb[1], pb[2], pb[3] };
      for (int k = gk + dk; k >= 0 && k < nk && box[0] <= box[1]; k += dk)
      {
        const vtkIdType planeId = k * nij;
        const vtkIdType back = dk * nij;
        int nb[4] = { std::numeric_limits<int>::max(), -1, std::numeric_limits<int>::max(), -1 };
        for (int j = box[2]; j <= box[3]; ++j)
        {
          const vtkIdType rowId = planeId + j * static_cast<vtkIdType>(ni);
          const unsigned char* pf = prev + j * ni;
          unsigned char* cf = cur + j * ni;
          int rowLo = std::numeric_limits<int>::max(), rowHi = -1;
          if (Checked)
          {
            for (int i = box[0]; i <= box[1]; ++i)
            {
              const bool m = pf[i] && this->Step(rowId + i, rowId - back + i, off);
              cf[i] = m;
              if (m)
              {
                rowLo = std::min(rowLo, i);
                rowHi = i;
              }
            }
          }
          else
          {
            this->SweepRow(rowId, back, box[0], box[1], pf, cf, off, rowLo, rowHi);
          }
          if (rowHi >= 0)
          {
            in.Changes.MarkRow(j, k, rowLo, rowHi);
            nb[0] = std::min(nb[0], rowLo);
            nb[1] = std::max(nb[1], rowHi);
            nb[2] = std::min(nb[2], j);
            nb[3] = j;
          }
        }
        if (Checked && in.Changes.HitPin)
        {
          return false;
        }
        std::copy_n(nb, 4, box);
        if (box[0] <= box[1])
        {
          moved.Add(Box3{ { box[0], box[2], k }, { box[1], box[3], k } });
        }
        prev = cur;
        cur = cur == in.Sweep.Ping.data() ? in.Sweep.Pong.data() : in.Sweep.Ping.data();
      }
    }
    in.Changes.AttemptBox = moved;
    return true;
  }

private:
  Internals& In;
  T* X;
  const T* const (*Off)[2]; // [axis][dir]: bounds on child - sponsor, lo[3] then hi[3]
};

//------------------------------------------------------------------------------
// The exact search of one component c and one side: with sign +1 the upper bounds
// U = P + (least sum of link upper bounds over the lattice paths from the grabbed element
// g), with sign -1 the lower bounds L (largest sum of lower bounds), as V = sign * bound:
// V(n) = min over links (e, n) of V(e) + w, w = hi (sign +1) or -lo (sign -1). An element
// whose old coordinate lies past its bound (sign * x > V) moves onto it. Each bound is a
// shortest path, searched in the order of Dijkstra with the rest coordinates as
// potentials: the reduced key V - sign * rest only grows along a link, because the rest
// shape is valid. The reduced weights take few values (one per material pair, axis and
// direction), so the queue is Dial's: buckets a fraction of the least positive reduced
// weight wide, each sorted when its turn comes; a link of zero reduced weight (rigid tissue)
// hands on the same key, so its far end is settled at once (the Now list) and a rigid
// cluster is swept as one front. The keys only order the search (they come from the
// tabulated weights, exact on a regular rest grid); the bounds are the exact sums. Any key
// that lands at or before the current bucket is settled from the Now list, and an element
// is searched again whenever its bound tightens (label correcting), so the result is the
// exact shortest path whatever the order; the order only decides how rarely an element is
// searched twice. The search stops wherever the old position already satisfies the bound:
// the old state satisfies every link, so everything past that element does too.
//
// A dry run (`dry` set) moves nothing. It finds how far along the step the move may go:
// the bounds at a fraction s of the step are those of the whole step shifted back by
// (1 - s) * dry->Delta (the step's length in this component), so each element that would
// move limits s by what keeps it inside the walls and each pinned element by what keeps it
// where it is; dry->Step keeps the least. (The elements that move at any s <= 1 are among
// those that move at s = 1, so one search sees them all.)
struct DryRun
{
  double Delta; // |target - start| in this component
  double Wall;  // the wall the bound moves toward, as sign * coordinate; -inf for none
  double Step;  // the largest fraction found so far
};

//
// With `reuse`, the field of the last
// search (same element, component and side; in.Search.Field) is the start: it holds the exact
// distance of every element that moved in it (an element moves only if every element on
// its shortest path does, so those were all searched), and a tentative one of their
// neighbours. One pass over the moved elements' box clamps the moved ones onto their new
// bound and queues the neighbours, from which the search goes on wherever the move now
// reaches further. Nothing of that depends on the state, so moves, relaxation or a new
// state in between leave it valid.
// Cuts: whether the object has severed links. A template argument, so that the search of an
// uncut object, the hottest loop of the general path, tests no mask per neighbour.
template <bool Cuts, typename T, typename Touch>
bool BoundSearchOver(Internals& in, T* X, const T* R, vtkIdType g, int c, double sign, uint32_t run,
  double grabbed, Touch&& touch, DryRun* dry, bool reuse)
{
  const size_t m = in.Limits.Materials.size();
  // Weights and reduced weights, [((dir * m + mp) * m + me) * 3 + axis] * 2 (+ 1).
  std::vector<double>& w = in.Search.RunWeights;
  w.resize(2 * m * m * 3 * 2);
  double least = HUGE_VAL, most = 0.0;
  for (int dir = 0; dir < 2; ++dir)
  {
    for (size_t mp = 0; mp < m; ++mp)
    {
      for (size_t me = 0; me < m; ++me)
      {
        for (int a = 0; a < 3; ++a)
        {
          const size_t at = (((dir * m + mp) * m + me) * 3 + a) * 2;
          const double* box = in.Limits.Oriented(static_cast<const double*>(nullptr), dir,
            static_cast<int>(mp), static_cast<int>(me), a);
          w[at] = sign > 0 ? box[3 + c] : -box[c];
          // The rest offset's component c: +-h along the link's own axis, 0 across it.
          const double rest = c == a ? (dir == 0 ? 1.0 : -1.0) * in.RestLength[a] : 0.0;
          const double reduced = std::max(0.0, w[at] - sign * rest);
          w[at + 1] = reduced;
          if (mp == 0 || me == 0)
          {
            continue;
          }
          if (reduced > 1e-9 * in.RestLength[a])
          {
            least = std::min(least, reduced);
          }
          most = std::max(most, reduced);
        }
      }
    }
  }
  // Buckets an eighth of the least positive reduced weight wide: a positive link always
  // reaches a later bucket, and a bucket holds few entries to sort.
  constexpr long MaxBuckets = 4096;
  double delta = least == HUGE_VAL ? 1.0 : std::max(least / 8, most / (MaxBuckets - 2));
  if (!(delta > 0.0))
  {
    delta = 1.0;
  }
  const double inverse = 1.0 / delta;
  // A power of two, so that the circular index is a mask.
  const long span = std::min<long>(MaxBuckets, static_cast<long>(std::ceil(most * inverse)) + 2);
  long nb = 1;
  while (nb < span)
  {
    nb *= 2;
  }
  const long mask = nb - 1;
  if (static_cast<long>(in.Search.Buckets.size()) < nb)
  {
    in.Search.Buckets.resize(nb);
    in.Search.BucketSorts.resize(nb);
  }
  for (long b = 0; b < nb; ++b)
  {
    in.Search.Buckets[b].clear();
    in.Search.BucketSorts[b] = 0;
  }
  // Materials with a link of zero reduced weight: an element of one can start a rigid
  // flood, and only a bucket holding such an element needs its keys in order.
  in.Search.RunFloods.assign(m, 0);
  unsigned char* floods = in.Search.RunFloods.data();
  for (int dir = 0; dir < 2; ++dir)
  {
    for (size_t mp = 1; mp < m; ++mp)
    {
      for (size_t me = 1; me < m; ++me)
      {
        for (int a = 0; a < 3; ++a)
        {
          if (!(w[(((dir * m + mp) * m + me) * 3 + a) * 2 + 1] > 1e-9 * in.RestLength[a]))
          {
            floods[mp] = 1;
          }
        }
      }
    }
  }
  in.Search.Now.clear();

  chainmail::SearchSlot* slot = in.Search.Slots.data();
  const uint16_t* material = in.Limits.MaterialOf.data();
  const unsigned char* severed = in.Limits.Severed.empty() ? nullptr : in.Limits.Severed.data();
  const unsigned char* pinned = in.Pins.Flags.empty() ? nullptr : in.Pins.Flags.data();
  const vtkIdType s1 = in.Stride[1], s2 = in.Stride[2];
  const int ni = in.Dims[0], nj = in.Dims[1], nk = in.Dims[2];
  const bool small = in.N <= static_cast<vtkIdType>(0xFFFFFFFFu);

  // Bounds are kept in the frame of the search that started the field (sign * its target),
  // so a fresh search adds exactly as before and a reused one shifts by the target's move.
  chainmail::DistanceField& field = in.Search.Field;
  const double frame = reuse ? field.Frame : sign * grabbed;
  const double shift = sign * grabbed - frame;
  const double key0 = frame - sign * R[3 * g + c];
  long cur = 0;
  size_t pending = 0;
  std::vector<chainmail::QueueEntry>& seeds = in.Search.Seeds;
  int* rowLo = in.Search.ExpandedLo.data();
  int* rowHi = in.Search.ExpandedHi.data();
  seeds.clear();
  size_t seedAt = 0;
  if (reuse)
  {
    const vtkIdType rows = static_cast<vtkIdType>(nj) * nk;
    const vtkIdType r1 = std::min(rows - 1, field.LastRow + nj);
    for (vtkIdType r = std::max<vtkIdType>(0, field.FirstRow - nj); r <= r1; ++r)
    {
      const int k = static_cast<int>(r / nj),
                j = static_cast<int>(r - static_cast<vtkIdType>(k) * nj);
      const vtkIdType row = r * ni;
      // The moved elements of this row and the four rows beside it, and one more on each
      // side: every moved element and every neighbour of one.
      int lo = rowLo[r], hi = rowHi[r];
      auto unite = [&](vtkIdType q)
      {
        lo = std::min(lo, rowLo[q]);
        hi = std::max(hi, rowHi[q]);
      };
      if (j > 0)
      {
        unite(r - 1);
      }
      if (j + 1 < nj)
      {
        unite(r + 1);
      }
      if (k > 0)
      {
        unite(r - nj);
      }
      if (k + 1 < nk)
      {
        unite(r + nj);
      }
      if (hi < 0)
      {
        continue;
      }
      const int i1 = std::min(ni - 1, hi + 1);
      // The row's moved span goes into the attempt's box once, not element by element.
      int movedLo = INT_MAX, movedHi = -1;
      auto addSpan = [&]()
      {
        if (movedHi >= 0)
        {
          in.Changes.AttemptBox.Add(movedLo, j, k);
          in.Changes.AttemptBox.Add(movedHi, j, k);
        }
      };
      for (int i = std::max(0, lo - 1); i <= i1; ++i)
      {
        const vtkIdType e = row + i;
        chainmail::SearchSlot& se = slot[e];
        const uint32_t state = se.Visit - run;
        if (state == 1)
        {
          const double v = se.GetBound() + shift;
          T& xe = X[3 * e + c];
          if (e != g && sign * static_cast<double>(xe) > v)
          {
            if (pinned && pinned[e])
            {
              addSpan();
              return false;
            }
            touch(e, i, j, k, false);
            xe = static_cast<T>(sign * v);
            movedLo = std::min(movedLo, i);
            movedHi = i;
          }
        }
        else if (state == 0)
        {
          // Only a neighbour that its kept bound moves now starts a search: any other
          // can only move through a tighter bound, which a moved neighbour then offers.
          const double d = se.GetBound();
          if (sign * static_cast<double>(X[3 * e + c]) > d + shift)
          {
            se.Visit = run;
            seeds.push_back(chainmail::QueueEntry{ d, d - sign * R[3 * e + c], e });
          }
        }
      }
      addSpan();
    }
    std::sort(seeds.begin(), seeds.end(),
      [](const chainmail::QueueEntry& a, const chainmail::QueueEntry& b) { return a.Key < b.Key; });
  }
  else
  {
    for (vtkIdType r = field.FirstRow; r <= field.LastRow; ++r)
    {
      rowLo[r] = INT_MAX;
      rowHi[r] = -1;
    }
    field.FirstRow = std::numeric_limits<vtkIdType>::max();
    field.LastRow = -1;
    slot[g].SetBound(frame);
    slot[g].Visit = run;
    in.Search.Now.push_back(chainmail::QueueEntry{ frame, key0, g });
  }
  // A dry run leaves a complete field too (it moves nothing, so it stops where the real
  // search would); LargestExactStep keeps it only for a full step, whose search it is.
  field.Valid = true;
  field.Grabbed = g;
  field.Component = c;
  field.Sign = sign;
  field.Run = run;
  field.Frame = frame;

  // Settle one element: move it onto its bound, then offer the bound on to its neighbours.
  // False: a pinned element would move.
  auto settle = [&](const chainmail::QueueEntry& entry) -> bool
  {
    const vtkIdType e = entry.Id;
    chainmail::SearchSlot& se = slot[e];
    const double d = entry.Value;
    if (d != se.GetBound() || se.Visit == run + 1)
    {
      return true; // stale: a tighter path reached e since, or e went on at this bound
    }
    const double v = d + shift;
    int i, j, k;
    if (small)
    {
      const uint32_t id = static_cast<uint32_t>(e), row = id / static_cast<uint32_t>(ni);
      i = static_cast<int>(id - row * static_cast<uint32_t>(ni));
      k = static_cast<int>(row / static_cast<uint32_t>(nj));
      j = static_cast<int>(row - static_cast<uint32_t>(k) * static_cast<uint32_t>(nj));
    }
    else
    {
      const vtkIdType row = e / ni;
      i = static_cast<int>(e - row * ni);
      k = static_cast<int>(row / nj);
      j = static_cast<int>(row - static_cast<vtkIdType>(k) * nj);
    }
    if (dry)
    {
      const double old = sign * static_cast<double>(X[3 * e + c]);
      if (e != g && old <= v)
      {
        return true;
      }
      // At fraction s the bound is v + (1 - s) * Delta; it must stay at or above the wall
      // (and a pinned element's bound at or above its position).
      const double limit = pinned && pinned[e] ? old : dry->Wall;
      if (v < limit)
      {
        dry->Step = std::min(dry->Step, 1.0 - (limit - v) / dry->Delta);
      }
    }
    else if (e != g)
    {
      T& xe = X[3 * e + c];
      if (sign * static_cast<double>(xe) <= v)
      {
        return true; // the old position satisfies the bound: so will everything past it
      }
      if (pinned && pinned[e])
      {
        return false;
      }
      touch(e, i, j, k);
      xe = static_cast<T>(sign * v);
    }
    se.Visit = run + 1;
    const vtkIdType r = j + static_cast<vtkIdType>(k) * nj;
    rowLo[r] = std::min(rowLo[r], i);
    rowHi[r] = std::max(rowHi[r], i);
    field.FirstRow = std::min(field.FirstRow, r);
    field.LastRow = std::max(field.LastRow, r);
    const int me = material[e];
    const double* we[2] = { w.data() + me * m * 6, w.data() + (m + me) * m * 6 };
    const double key = entry.Key;
    auto offer = [&](vtkIdType n, int dir, int a) CHAINMAIL_ALWAYS_INLINE
    {
      const int mn = material[n];
      if (!mn || (Cuts && ((severed[dir == 0 ? e : n] >> a) & 1)))
      {
        return;
      }
      const double* wn = we[dir] + (mn * 3 + a) * 2;
      const double candidate = d + wn[0];
      chainmail::SearchSlot& sn = slot[n];
      if (sn.Visit - run > 1u || candidate < sn.GetBound())
      {
        sn.Visit = run;
        sn.SetBound(candidate);
        const double nkey = key + wn[1];
        const double b = (nkey - key0) * inverse;
        if (!(b >= static_cast<double>(cur + 1)))
        {
          in.Search.Now.push_back(chainmail::QueueEntry{ candidate, nkey, n });
          return;
        }
        const long at =
          (b < static_cast<double>(cur + nb - 1) ? static_cast<long>(b) : cur + nb - 1) & mask;
        in.Search.Buckets[at].push_back(chainmail::QueueEntry{ candidate, nkey, n });
        in.Search.BucketSorts[at] |= floods[mn];
        ++pending;
      }
    };
    // Along k first and i last: the Now list is a stack, so a rigid flood then runs along
    // rows, through memory in order, instead of jumping a plane per step.
    if (k > 0)
    {
      offer(e - s2, 1, 2);
    }
    if (k + 1 < nk)
    {
      offer(e + s2, 0, 2);
    }
    if (j > 0)
    {
      offer(e - s1, 1, 1);
    }
    if (j + 1 < nj)
    {
      offer(e + s1, 0, 1);
    }
    if (i > 0)
    {
      offer(e - 1, 1, 0);
    }
    if (i + 1 < ni)
    {
      offer(e + 1, 0, 0);
    }
    return true;
  };
  auto drainNow = [&]() -> bool
  {
    while (!in.Search.Now.empty())
    {
      const chainmail::QueueEntry entry = in.Search.Now.back();
      in.Search.Now.pop_back();
      if (!settle(entry))
      {
        return false;
      }
    }
    return true;
  };
  // A reused field's frontier joins the queue as the search reaches its keys.
  auto inject = [&]()
  {
    for (; seedAt < seeds.size(); ++seedAt)
    {
      const chainmail::QueueEntry& entry = seeds[seedAt];
      const double b = (entry.Key - key0) * inverse;
      if (!(b < static_cast<double>(cur + nb - 1)))
      {
        break;
      }
      if (!(b >= static_cast<double>(cur + 1)))
      {
        in.Search.Now.push_back(entry);
        continue;
      }
      const long at = static_cast<long>(b) & mask;
      in.Search.Buckets[at].push_back(entry);
      in.Search.BucketSorts[at] |= floods[material[entry.Id]];
      ++pending;
    }
  };
  inject();
  if (!drainNow())
  {
    return false;
  }
  while (pending > 0 || seedAt < seeds.size())
  {
    if (pending == 0)
    {
      // Jump to the next seed's bucket (it then goes to the Now list, whatever the ring).
      const double b = (seeds[seedAt].Key - key0) * inverse;
      cur = std::max(cur, static_cast<long>(std::floor(b)));
      inject();
      if (!drainNow())
      {
        return false;
      }
      continue;
    }
    std::vector<chainmail::QueueEntry>& bucket = in.Search.Buckets[cur & mask];
    if (bucket.empty())
    {
      ++cur;
      inject();
      if (!drainNow())
      {
        return false;
      }
      continue;
    }
    // Nothing lands in this bucket while it is settled (later keys go further on, equal or
    // earlier ones to the Now list), so it is sorted once, and only where the order
    // matters: without rigid floods, entries of one bucket cannot tighten each other.
    if (bucket.size() > 1 && in.Search.BucketSorts[cur & mask])
    {
      std::sort(bucket.begin(), bucket.end(),
        [](const chainmail::QueueEntry& a, const chainmail::QueueEntry& b)
        { return a.Key < b.Key; });
    }
    pending -= bucket.size();
    for (size_t n = 0; n < bucket.size(); ++n)
    {
      if (!settle(bucket[n]) || !drainNow())
      {
        return false;
      }
    }
    bucket.clear();
    in.Search.BucketSorts[cur & mask] = 0;
    ++cur;
    inject();
    if (!drainNow())
    {
      return false;
    }
  }
  return true;
}

template <typename T, typename Touch>
bool BoundSearch(Internals& in, T* X, const T* R, vtkIdType g, int c, double sign, uint32_t run,
  double grabbed, Touch&& touch, DryRun* dry = nullptr, bool reuse = false)
{
  return in.Limits.Severed.empty()
    ? BoundSearchOver<false>(in, X, R, g, c, sign, run, grabbed, touch, dry, reuse)
    : BoundSearchOver<true>(in, X, R, g, c, sign, run, grabbed, touch, dry, reuse);
}

// The general path: varying limits and non-convex objects. The homogeneous closed form
// clamp(x, P + R(offset)) generalises exactly: per component, every element of the grabbed
// element's connected component goes to clamp(old, L, U), L and U the longest and shortest
// constraint paths from it (BoundSearch). Only one side can bind per component: moving
// the grabbed element up (P > old) gives U >= old everywhere, since the old state
// satisfies every link, so only L moves anything; moving it down, only U; and a component
// it does not change moves nothing. Every link holds afterwards: the old state and the
// bound each satisfy every link, and so does their per-component maximum (minimum).
template <typename T>
Internals::Outcome GeneralSweep(
  Internals& in, T* X, const T* R, int gi, int gj, int gk, const double target[3])
{
  const vtkIdType g = gi + gj * in.Stride[1] + gk * in.Stride[2];
  const T p[3] = { static_cast<T>(target[0]), static_cast<T>(target[1]),
    static_cast<T>(target[2]) };
  T* x = X + 3 * g;
  if (x[0] == p[0] && x[1] == p[1] && x[2] == p[2])
  {
    return Internals::Done;
  }
  if (!in.Pins.Flags.empty() && in.Pins.Flags[g])
  {
    return Internals::Blocked;
  }
  const uint32_t moveStamp = in.Search.NextStamp();
  // `box` false: the caller adds the element's row span to the attempt's box itself.
  auto touch = [&](vtkIdType id, int i, int j, int k, bool box = true)
  {
    if (in.Search.Stamp[id] != moveStamp)
    {
      in.Search.Stamp[id] = moveStamp;
      if (in.Log.ExactSearch)
      {
        Record(in, X, id);
      }
      ++in.Changes.AttemptMoved;
      if (box)
      {
        in.Changes.AttemptBox.Add(i, j, k);
      }
    }
  };
  touch(g, gi, gj, gk);
  const T start[3] = { x[0], x[1], x[2] };
  for (int c = 0; c < 3; ++c)
  {
    if (p[c] == start[c])
    {
      continue;
    }
    x[c] = p[c];
    const double sign = p[c] < start[c] ? 1.0 : -1.0;
    const chainmail::DistanceField& field = in.Search.Field;
    const bool reuse =
      field.Valid && field.Grabbed == g && field.Component == c && field.Sign == sign;
    const uint32_t run = reuse ? field.Run : in.Search.NextSearchRun();
    if (!BoundSearch(in, X, R, g, c, sign, run, static_cast<double>(p[c]), touch, nullptr, reuse))
    {
      return Internals::Blocked;
    }
  }
  return Internals::Done;
}
}

//------------------------------------------------------------------------------
// The general path's first try: the paper's sweep generalised. The lattice is swept in the
// eight octants around the grabbed element, outward, and every element whose predecessor
// (its neighbour toward the grabbed element along i, j or k) moved is clamped into the
// intersection of the link boxes of all its predecessors. That is the reach over every
// lattice path that moves away from the grabbed element along each axis: with uniform
// limits it is the closed form; with varying limits and holes it satisfies every link as
// long as no intersection comes out empty. An empty one (a stiff conflict that only a path
// turning back can resolve) returns Conflict, and the exact search takes over.
enum class SweepResult
{
  Done,
  Blocked,
  Conflict
};

// Clamp element e (di, dj, dk steps out in octant s) into the intersection of
// its predecessors' link boxes.
template <bool Cuts, typename T>
inline SweepResult PlaceBetweenPredecessors(
  Internals& in, T* X, vtkIdType e, int di, int dj, int dk, const int s[3], uint32_t stamp)
{
  T lo[3] = { std::numeric_limits<T>::lowest(), std::numeric_limits<T>::lowest(),
    std::numeric_limits<T>::lowest() };
  T hi[3] = { std::numeric_limits<T>::max(), std::numeric_limits<T>::max(),
    std::numeric_limits<T>::max() };
  const int d[3] = { di, dj, dk };
  // The general path always has per-element materials (a full lattice of one is uniform).
  const uint16_t* material = in.Limits.MaterialOf.data();
  const int me = material[e];
  for (int a = 0; a < 3; ++a)
  {
    if (d[a] == 0)
    {
      continue;
    }
    const vtkIdType pr = e - s[a] * in.Stride[a];
    const int mp = material[pr];
    if (mp == 0 || (Cuts && ((in.Limits.Severed[s[a] > 0 ? pr : e] >> a) & 1)))
    {
      continue;
    }
    const T* box = in.Limits.Oriented(X, s[a] > 0 ? 0 : 1, mp, me, a);
    const T* xp = X + 3 * pr;
    for (int c = 0; c < 3; ++c)
    {
      lo[c] = std::max(lo[c], xp[c] + box[c]);
      hi[c] = std::min(hi[c], xp[c] + box[3 + c]);
    }
  }
  T n[3];
  T* xe = X + 3 * e;
  for (int c = 0; c < 3; ++c)
  {
    if (lo[c] > hi[c] + static_cast<T>(in.Eps))
    {
      return SweepResult::Conflict;
    }
    const T h = std::max(lo[c], hi[c]);
    n[c] = xe[c] < lo[c] ? lo[c] : (xe[c] > h ? h : xe[c]);
  }
  if (n[0] == xe[0] && n[1] == xe[1] && n[2] == xe[2])
  {
    return SweepResult::Done;
  }
  if (in.Search.Stamp[e] != stamp)
  {
    if (!in.Pins.Flags.empty() && in.Pins.Flags[e])
    {
      return SweepResult::Blocked;
    }
    in.Search.Stamp[e] = stamp;
    Record(in, X, e);
    ++in.Changes.AttemptMoved;
  }
  std::copy_n(n, 3, xe);
  return SweepResult::Done;
}

template <bool Cuts, typename T>
SweepResult OctantSweepOver(Internals& in, T* X, int gi, int gj, int gk, const double target[3])
{
  const int* dims = in.Dims;
  const vtkIdType g = gi + gj * in.Stride[1] + gk * in.Stride[2];
  const T p[3] = { static_cast<T>(target[0]), static_cast<T>(target[1]),
    static_cast<T>(target[2]) };
  T* x = X + 3 * g;
  if (x[0] == p[0] && x[1] == p[1] && x[2] == p[2])
  {
    return SweepResult::Done;
  }
  if (!in.Pins.Flags.empty() && in.Pins.Flags[g])
  {
    return SweepResult::Blocked;
  }
  const uint32_t stamp = in.Search.NextStamp();
  in.Search.Stamp[g] = stamp;
  Record(in, X, g);
  in.Changes.AttemptMoved = 1;
  in.Changes.AttemptBox.Add(gi, gj, gk);
  std::copy_n(p, 3, x);

  // Per octant: how far from gi each row of the previous plane moved (-1: not at all).
  std::vector<int>& prevReach = in.Search.RowReachA;
  std::vector<int>& curReach = in.Search.RowReachB;
  for (int oct = 0; oct < 8; ++oct)
  {
    const int s[3] = { oct & 1 ? -1 : 1, oct & 2 ? -1 : 1, oct & 4 ? -1 : 1 };
    const int extent[3] = { s[0] > 0 ? dims[0] - gi : gi + 1, s[1] > 0 ? dims[1] - gj : gj + 1,
      s[2] > 0 ? dims[2] - gk : gk + 1 };
    // An octant one layer thick along an axis is the plane it shares with its mirror octant,
    // with the same predecessors there: sweep that plane once.
    const int g3[3] = { gi, gj, gk };
    bool duplicate = false;
    for (int a = 0; a < 3; ++a)
    {
      const int mirror = s[a] > 0 ? g3[a] + 1 : dims[a] - g3[a];
      duplicate = duplicate || (extent[a] == 1 && (s[a] < 0 || mirror > 1));
    }
    if (duplicate)
    {
      continue;
    }
    std::fill_n(prevReach.begin(), extent[1], -1);
    int prevRows = -1; // farthest row (from gj) of the previous plane that moved
    for (int dk = 0; dk < extent[2]; ++dk)
    {
      const int k = gk + s[2] * dk;
      int planeRows = -1;
      int prevRowReach = -1; // the previous row of this plane
      for (int dj = 0; dj < extent[1]; ++dj)
      {
        const int j = gj + s[1] * dj;
        const int above = dk > 0 ? prevReach[dj] : -1;
        if (dk > 0 && dj > prevRows && prevRowReach < 0 && !(dk == 0 && dj == 0))
        {
          // Nothing moved in the previous row nor in the previous plane from here on.
          std::fill(curReach.begin() + dj, curReach.begin() + extent[1], -1);
          break;
        }
        if (dk == 0 && dj > 0 && prevRowReach < 0)
        {
          std::fill(curReach.begin() + dj, curReach.begin() + extent[1], -1);
          break;
        }
        const int limit = std::max(above, prevRowReach);
        int reach = -1;
        for (int di = 0; di < extent[0]; ++di)
        {
          const int i = gi + s[0] * di;
          const vtkIdType e = i + j * in.Stride[1] + k * in.Stride[2];
          if (e == g)
          {
            reach = 0;
            continue;
          }
          const bool predMoved = (di > 0 && in.Search.Stamp[e - s[0]] == stamp) ||
            (dj > 0 && in.Search.Stamp[e - s[1] * in.Stride[1]] == stamp) ||
            (dk > 0 && in.Search.Stamp[e - s[2] * in.Stride[2]] == stamp);
          if (!predMoved)
          {
            if (di > limit)
            {
              break; // past what moved before, and the row walk stopped
            }
            continue;
          }
          if (in.Limits.MaterialOf[e])
          {
            const SweepResult r = PlaceBetweenPredecessors<Cuts>(in, X, e, di, dj, dk, s, stamp);
            if (r != SweepResult::Done)
            {
              return r;
            }
          }
          // Moved in this attempt, here or in an octant swept before: its successors follow.
          if (in.Search.Stamp[e] == stamp)
          {
            reach = di;
          }
        }
        curReach[dj] = reach;
        prevRowReach = reach;
        if (reach >= 0)
        {
          planeRows = dj;
          // The row's moved span (elements placed here or by an earlier octant): from the
          // grabbed element's column out to the reach.
          in.Changes.AttemptBox.Add(gi, j, k);
          in.Changes.AttemptBox.Add(gi + s[0] * reach, j, k);
        }
      }
      std::swap(prevReach, curReach);
      prevRows = planeRows;
      if (planeRows < 0)
      {
        break; // the plane did not move: nothing further out in this octant will
      }
    }
  }
  return SweepResult::Done;
}

template <typename T>
SweepResult OctantSweep(Internals& in, T* X, int gi, int gj, int gk, const double target[3])
{
  return in.Limits.Severed.empty() ? OctantSweepOver<false>(in, X, gi, gj, gk, target)
                                   : OctantSweepOver<true>(in, X, gi, gj, gk, target);
}

//------------------------------------------------------------------------------
double Internals::LargestPinnedStep(int gi, int gj, int gk, const double target[3]) const
{
  if (!this->Limits.FastPath || this->Pins.Ids.empty() || this->Constraints.Any())
  {
    return 1.0;
  }
  const int g[3] = { gi, gj, gk };
  const vtkIdType gid = gi + gj * this->Stride[1] + gk * this->Stride[2];
  double start[3];
  this->GetPosition(gid, start);
  double t = 1.0;
  for (vtkIdType q : this->Pins.Ids)
  {
    int o[3];
    this->Ijk(q, o);
    double x[3];
    this->GetPosition(q, x);
    double lo[3] = { 0, 0, 0 }, hi[3] = { 0, 0, 0 }; // R(offset): the reach box of q from g
    for (int a = 0; a < 3; ++a)
    {
      const int d = o[a] - g[a];
      const double* off = this->Limits.Oriented(static_cast<const double*>(nullptr), d > 0 ? 0 : 1,
        this->Limits.SoleMaterial, this->Limits.SoleMaterial, a);
      for (int c = 0; c < 3; ++c)
      {
        lo[c] += std::abs(d) * off[c];
        hi[c] += std::abs(d) * off[3 + c];
      }
    }
    if (q == gid)
    {
      return 0.0;
    }
    // q stays iff the target lies in [x - hi, x - lo]; the start does.
    for (int c = 0; c < 3; ++c)
    {
      const double d = target[c] - start[c];
      if (d > 0.0)
      {
        t = std::min(t, (x[c] - lo[c] - start[c]) / d);
      }
      else if (d < 0.0)
      {
        t = std::min(t, (x[c] - hi[c] - start[c]) / d);
      }
    }
  }
  return std::max(0.0, t);
}

// The general path's counterpart of LargestPinnedStep, for pins and walls (ALGORITHM.md
// 4b): one dry run of the exact search per component the step changes, so that a blocked
// move costs about two searches instead of a bisection of them.
double Internals::LargestExactStep(int gi, int gj, int gk, const double target[3])
{
  if (this->Limits.FastPath || !this->Constraints.Obstacles.empty() ||
    !this->Constraints.Colliders.empty() || (this->Pins.Count == 0 && !this->Constraints.HasWalls))
  {
    return 1.0;
  }
  const vtkIdType g = gi + gj * this->Stride[1] + gk * this->Stride[2];
  if (!this->Pins.Flags.empty() && this->Pins.Flags[g])
  {
    return 0.0;
  }
  return this->Dispatch(
    [&](auto* X, const auto* R)
    {
      using T = std::remove_pointer_t<decltype(X)>;
      const T p[3] = { static_cast<T>(target[0]), static_cast<T>(target[1]),
        static_cast<T>(target[2]) };
      DryRun dry{ 0.0, 0.0, 1.0 };
      auto none = [](vtkIdType, int, int, int, bool = true) {};
      // Last component first: the field of the last dry run (component 0) is the start of
      // the move's first search.
      for (int c = 2; c >= 0; --c)
      {
        const double start = X[3 * g + c];
        if (static_cast<double>(p[c]) == start)
        {
          continue;
        }
        const double sign = p[c] < start ? 1.0 : -1.0;
        dry.Delta = std::abs(static_cast<double>(p[c]) - start);
        dry.Wall = !this->Constraints.HasWalls
          ? -HUGE_VAL
          : (sign > 0 ? this->Constraints.Walls[2 * c] : -this->Constraints.Walls[2 * c + 1]);
        BoundSearch(*this, X, R, g, c, sign, this->Search.NextSearchRun(),
          static_cast<double>(p[c]), none, &dry);
      }
      // A move short of the full step searches afresh: the kept bounds shifted onto its
      // target would round differently from that search, and a replay must give the same.
      chainmail::DistanceField& field = this->Search.Field;
      field.Valid = field.Valid && dry.Step >= 1.0;
      return std::max(0.0, dry.Step);
    });
}

Internals::Outcome Internals::Propagate(int gi, int gj, int gk, const double target[3])
{
  // Record the moved list only when something could make the move impermissible.
  const int g[3] = { gi, gj, gk };
  const bool collisions = this->Constraints.Any();
  const bool mayCollide = collisions && this->MayCollide(target, g);
  const bool checked = this->Pins.Count > 0 || mayCollide || !this->Limits.FastPath;
  this->Changes.AttemptMoved = 0;
  this->Changes.HitPin = false;
  this->Log.Size = 0;
  this->Changes.AttemptBox.SetEmpty();
  // Tearing reads the old positions of what the move dragged from the log too.
  this->Log.ExactSearch = this->Pins.Count > 0 || mayCollide || this->Limits.Tears;
  if (checked)
  {
    this->ReserveMoveLog(); // normally done already, when the constraint was set
  }
  const Outcome outcome = this->Dispatch(
    [&](auto* X, const auto* R)
    {
      using T = std::remove_pointer_t<decltype(X)>;
      const int m = this->Limits.SoleMaterial;
      const T* const off[3][2] = { { this->Limits.Oriented(X, 0, m, m, 0),
                                     this->Limits.Oriented(X, 1, m, m, 0) },
        { this->Limits.Oriented(X, 0, m, m, 1), this->Limits.Oriented(X, 1, m, m, 1) },
        { this->Limits.Oriented(X, 0, m, m, 2), this->Limits.Oriented(X, 1, m, m, 2) } };
      if (!this->Limits.FastPath)
      {
        if (this->Search.SkipOctantSweep > 0)
        {
          --this->Search.SkipOctantSweep;
          return GeneralSweep(*this, X, R, gi, gj, gk, target);
        }
        const SweepResult sweep = OctantSweep(*this, X, gi, gj, gk, target);
        if (sweep != SweepResult::Conflict)
        {
          return sweep == SweepResult::Done ? Internals::Done : Internals::Blocked;
        }
        // Conflicts come from the object's shape, so the next moves likely meet them too.
        this->Search.SkipOctantSweep = 15;
        this->Restore();
        return GeneralSweep(*this, X, R, gi, gj, gk, target);
      }
      const bool done = checked ? FastSweep<T, true>(*this, X, off).Run(gi, gj, gk, target)
                                : FastSweep<T, false>(*this, X, off).Run(gi, gj, gk, target);
      return done ? Internals::Done : Internals::Blocked;
    });
  if (outcome != Done)
  {
    return outcome;
  }
  if (collisions && !mayCollide)
  {
    // No moved list to take exact bounds from: the reach bound stands in for them.
    for (int c = 0; c < 3; ++c)
    {
      this->Constraints.ObjectBounds[2 * c] =
        std::min(this->Constraints.ObjectBounds[2 * c], this->Constraints.ReachBounds[2 * c]);
      this->Constraints.ObjectBounds[2 * c + 1] = std::max(
        this->Constraints.ObjectBounds[2 * c + 1], this->Constraints.ReachBounds[2 * c + 1]);
    }
    this->Constraints.ObjectBoundsInflated = true;
  }
  return mayCollide && this->MovedCollide() ? Blocked : Done;
}

void Internals::Restore()
{
  this->Dispatch(
    [&](auto* X, const auto*)
    {
      const auto* old = this->Log.Old(X);
      for (size_t n = this->Log.Size; n-- > 0;)
      {
        std::copy_n(old + 3 * n, 3, X + 3 * this->Log.Ids[n]);
      }
    });
  this->Log.Size = 0;
  this->Changes.AttemptMoved = 0;
  this->Changes.AttemptBox.SetEmpty();
}

Violation Internals::MaxViolation() const
{
  Violation worst;
  this->Dispatch(
    [&](const auto* X, const auto*)
    {
      this->ForEachLink(
        [&](vtkIdType e, vtkIdType n, int a)
        {
          const LinkBox& box = this->Limits.Link(e, n, a);
          for (int c = 0; c < 3; ++c)
          {
            const double d = static_cast<double>(X[3 * n + c]) - static_cast<double>(X[3 * e + c]);
            const double lo = box.Lo[c], hi = box.Hi[c];
            const double v = std::max(lo - d, d - hi) / this->RestLength[a];
            if (v > worst.Amount || std::isnan(d))
            {
              worst.Amount = std::isnan(d) ? HUGE_VAL : v;
              worst.Element = e;
              worst.Axis = a;
            }
          }
        });
    });
  return worst;
}
