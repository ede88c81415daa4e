// Private to ChainMail::Deformation: the general path's exact search as sweeps in memory
// order (issue 10), included by vtkChainMailLatticePropagation.cxx only.
#ifndef vtkChainMailLatticeSweep_h
#define vtkChainMailLatticeSweep_h

#include "vtkChainMailLatticeInternals.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace chainmail
{
// One component c and one side of the exact definition (ALGORITHM.md 4b), computed on the
// positions themselves. With y = sign * x and W(e, n) = hi (sign +1) or -lo (sign -1) of
// the link e -> n, the result min(y, sign * t + D), D the shortest-path sums of W from the
// grabbed element g, is the greatest y' <= y with y'(g) = sign * t and
// y'(n) <= y'(e) + W(e, n) over every link: the old state satisfies every link, so the
// Bellman relaxation y(n) <- min(y(n), y(e) + W(e, n)), started from the old state with g
// set, only lowers and stops exactly there, in whatever order it runs. It also stops by
// itself wherever the old position already satisfies the bound.
//
// The order: first the eight octants around g, outward, plane by plane and row by row,
// each element relaxed from its predecessors (its neighbours toward g): every shortest path
// that is monotone along each axis (all of them on a convex box, and through a rigid
// inclusion) is followed in memory order, once. A path that turns back (around a hole, along
// a curved rigid shell) shows up as a predecessor that its successor lowers; that element is
// lowered at once and goes onto a FIFO work list, whose relaxations over all six links run
// after the sweeps until nothing lowers (label correcting). Each relaxation adds the link's
// limit to its neighbour's position in T, as the homogeneous sweep does, so the result is
// the exact definition to the rounding of those sums.
//
// `slot` stamps: run (lowered in this search), run + 1 (lowered and on the work list).
// Returns false where a pinned element would move. `touch(e, i, j, k)` records a move.
template <typename T, typename Touch>
bool SweepSearch(vtkChainMailLattice::vtkInternals& in, T* X, const int g3[3], int c, double sign,
  uint32_t run, Touch&& touch)
{
  using Internals = vtkChainMailLattice::vtkInternals;
  const size_t m = in.Materials.size();
  // W as T, [((dir * m + me) * m + mn) * 3 + axis]: dir 0 when n is e's +axis neighbour.
  std::vector<double>& wd = in.RunWeights;
  wd.resize(2 * m * m * 3);
  for (int dir = 0; dir < 2; ++dir)
  {
    for (size_t me = 0; me < m; ++me)
    {
      for (size_t mn = 0; mn < m; ++mn)
      {
        for (int a = 0; a < 3; ++a)
        {
          const T* box = in.Oriented(
            static_cast<const T*>(nullptr), dir, static_cast<int>(me), static_cast<int>(mn), a);
          wd[((dir * m + me) * m + mn) * 3 + a] = sign > 0 ? box[3 + c] : -box[c];
        }
      }
    }
  }
  const double* w = wd.data();
  const T ys = static_cast<T>(sign);
  const int ni = in.Dims[0], nj = in.Dims[1], nk = in.Dims[2];
  const vtkIdType stride[3] = { 1, in.Stride[1], in.Stride[2] };
  const vtkIdType g = g3[0] + g3[1] * stride[1] + g3[2] * stride[2];
  const uint16_t* material = in.MaterialOf.data();
  const unsigned char* pinned = in.Pinned.empty() ? nullptr : in.Pinned.data();
  Internals::SearchSlot* slot = in.Search.data();
  T* xc = X + c;
  auto movedIn = [&](vtkIdType e) { return slot[e].Visit - run <= 1u; };
  // Lower element e to `v` if that is lower: 1 lowered, 0 not, -1 a pin would move.
  auto lower = [&](vtkIdType e, T v, int i, int j, int k, T slack = T(0)) -> int
  {
    if (!(v + slack < ys * xc[3 * e]) || e == g)
    {
      return 0;
    }
    if (pinned && pinned[e])
    {
      return -1;
    }
    touch(e, i, j, k);
    xc[3 * e] = ys * v;
    if (slot[e].Visit - run > 1u)
    {
      slot[e].Visit = run;
    }
    return 1;
  };
  std::vector<chainmail::QueueEntry>& work = in.Seeds;
  work.clear();
  auto enqueue = [&](vtkIdType e)
  {
    if (slot[e].Visit != run + 1)
    {
      slot[e].Visit = run + 1;
      work.push_back(chainmail::QueueEntry{ 0.0, 0.0, e });
    }
  };
  slot[g].Visit = run;
  // A path that turns back only counts where it lowers by more than rounding: along a rigid
  // link (x + h) - h may come out an ulp below x, and chasing those ulps would send every
  // rigid element through the work list.
  const T slack = static_cast<T>(in.Eps);

  std::vector<int>& prevReach = in.RowReachA;
  std::vector<int>& curReach = in.RowReachB;
  const int* dims = in.Dims;
  for (int oct = 0; oct < 8; ++oct)
  {
    const int s[3] = { oct & 1 ? -1 : 1, oct & 2 ? -1 : 1, oct & 4 ? -1 : 1 };
    const int extent[3] = { s[0] > 0 ? dims[0] - g3[0] : g3[0] + 1,
      s[1] > 0 ? dims[1] - g3[1] : g3[1] + 1, s[2] > 0 ? dims[2] - g3[2] : g3[2] + 1 };
    // An octant one layer thick along an axis is the plane it shares with its mirror octant,
    // with the same predecessors there: sweep that plane once.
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
    // The links from a predecessor (toward g) to its successor, and back.
    const int forward[3] = { s[0] > 0 ? 0 : 1, s[1] > 0 ? 0 : 1, s[2] > 0 ? 0 : 1 };
    const vtkIdType back[3] = { s[0] * stride[0], s[1] * stride[1], s[2] * stride[2] };
    std::fill_n(prevReach.begin(), extent[1], -1);
    int prevRows = -1; // farthest row (from gj) of the previous plane that moved
    for (int dk = 0; dk < extent[2]; ++dk)
    {
      const int k = g3[2] + s[2] * dk;
      int planeRows = -1;
      int prevRowReach = -1; // the previous row of this plane
      for (int dj = 0; dj < extent[1]; ++dj)
      {
        const int j = g3[1] + s[1] * dj;
        const int above = dk > 0 ? prevReach[dj] : -1;
        if ((dk > 0 && dj > prevRows && prevRowReach < 0) ||
          (dk == 0 && dj > 0 && prevRowReach < 0))
        {
          // Nothing moved in the previous row nor in the previous plane from here on.
          std::fill(curReach.begin() + dj, curReach.begin() + extent[1], -1);
          break;
        }
        const int limit = std::max(above, prevRowReach);
        int reach = -1;
        const int d1 = dj, d2 = dk;
        for (int di = 0; di < extent[0]; ++di)
        {
          const int i = g3[0] + s[0] * di;
          const vtkIdType e = i + j * stride[1] + k * stride[2];
          if (e == g)
          {
            reach = 0;
            continue;
          }
          const int d[3] = { di, d1, d2 };
          bool predMoved = false;
          for (int a = 0; a < 3; ++a)
          {
            predMoved = predMoved || (d[a] > 0 && movedIn(e - back[a]));
          }
          if (!predMoved)
          {
            if (di > limit)
            {
              break; // past what moved before, and the row walk stopped
            }
            continue;
          }
          const int me = material[e];
          if (me)
          {
            T v = ys * xc[3 * e];
            for (int a = 0; a < 3; ++a)
            {
              const vtkIdType pr = e - back[a];
              if (d[a] > 0 && material[pr] && movedIn(pr))
              {
                const T cand = ys * xc[3 * pr] +
                  static_cast<T>(w[((forward[a] * m + material[pr]) * m + me) * 3 + a]);
                v = std::min(v, cand);
              }
            }
            const bool before = movedIn(e);
            const int r = lower(e, v, i, j, k);
            if (r < 0)
            {
              return false;
            }
            if (r > 0)
            {
              // Lowered again, or on a plane an earlier octant swept (a fix-up may have
              // lowered its predecessors since): its successors there are behind us.
              if (before || di == 0 || dj == 0 || dk == 0)
              {
                enqueue(e);
              }
              // A predecessor that this element now lowers: a path that turns back.
              const T ye = ys * xc[3 * e];
              for (int a = 0; a < 3; ++a)
              {
                const vtkIdType pr = e - back[a];
                const int mp = material[pr];
                if (d[a] > 0 && mp)
                {
                  const T cand =
                    ye + static_cast<T>(w[(((1 - forward[a]) * m + me) * m + mp) * 3 + a]);
                  const int pi = a == 0 ? i - s[0] : i, pj = a == 1 ? j - s[1] : j,
                            pk = a == 2 ? k - s[2] : k;
                  const int rp = lower(pr, cand, pi, pj, pk, slack);
                  if (rp < 0)
                  {
                    return false;
                  }
                  if (rp > 0)
                  {
                    enqueue(pr);
                  }
                }
              }
            }
          }
          // Lowered in this search, here or before: its successors follow.
          if (movedIn(e))
          {
            reach = di;
          }
        }
        curReach[dj] = reach;
        prevRowReach = reach;
        if (reach >= 0)
        {
          planeRows = dj;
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

  // The paths that turn back: relax over all six links until nothing lowers.
  const bool small = in.N <= static_cast<vtkIdType>(0xFFFFFFFFu);
  for (size_t at = 0; at < work.size(); ++at)
  {
    const vtkIdType e = work[at].Id;
    slot[e].Visit = run;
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
    const int me = material[e];
    const T ye = ys * xc[3 * e];
    const int ijk[3] = { i, j, k };
    const int n3[3] = { ni, nj, nk };
    for (int a = 0; a < 3; ++a)
    {
      for (int dir = 0; dir < 2; ++dir)
      {
        if (dir == 0 ? ijk[a] + 1 >= n3[a] : ijk[a] == 0)
        {
          continue;
        }
        const vtkIdType q = dir == 0 ? e + stride[a] : e - stride[a];
        const int mq = material[q];
        if (!mq)
        {
          continue;
        }
        const T cand = ye + static_cast<T>(w[((dir * m + me) * m + mq) * 3 + a]);
        int q3[3] = { i, j, k };
        q3[a] += dir == 0 ? 1 : -1;
        const int r = lower(q, cand, q3[0], q3[1], q3[2], slack);
        if (r < 0)
        {
          return false;
        }
        if (r > 0)
        {
          enqueue(q);
        }
      }
    }
  }
  static const bool debug = std::getenv("CHAINMAIL_SWEEP_DEBUG") != nullptr;
  if (debug)
  {
    std::fprintf(
      stderr, "sweep c=%d moved=%lld work=%zu\n", c, static_cast<long long>(in.Moved), work.size());
  }
  return true;
}
}

#endif
