// Elastic relaxation (Gibson 1997, section 3.4; Documentation/Algorithm.md, "Elastic
// relaxation") as red-black projected gradient sweeps: elements of one colour share no link,
// so each half-sweep updates them in parallel from fixed neighbours, deterministically for
// any thread count.
#include "vtkChainMailLatticeInternals.h"

#include "vtkImplicitFunction.h"
#include "vtkSMPThreadLocal.h"
#include "vtkSMPTools.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#ifdef __SSE2__
#include "vtkChainMailLatticeRelaxationKernels.h"
#endif

using chainmail::Box3;
using chainmail::LinkBox;
using Internals = vtkChainMailLattice::vtkInternals;

namespace
{
#ifdef __SSE2__
// CHAINMAIL_NO_AVX (set to anything) keeps the SSE2 kernel, CHAINMAIL_NO_AVX512 the 8-lane
// one at most, for tests and comparisons.
// CHAINMAIL_AVX_KERNEL / CHAINMAIL_AVX512_KERNEL: the compiler took the unit's flag
// (CMakeLists.txt), so the kernel exists.
bool HaveAVX()
{
#ifdef CHAINMAIL_AVX_KERNEL
  static const bool have = __builtin_cpu_supports("avx");
  return have && !std::getenv("CHAINMAIL_NO_AVX");
#else
  return false;
#endif
}

bool HaveAVX512()
{
#ifdef CHAINMAIL_AVX512_KERNEL
  static const bool have = __builtin_cpu_supports("avx512f");
  return have && HaveAVX() && !std::getenv("CHAINMAIL_NO_AVX512");
#else
  return false;
#endif
}
#endif

// The force of one link on its element: how far the link vector d = x(n) - x(e) lies
// outside its elastic range, a box around the rest offset (zero inside: plasticity).
template <typename T>
inline void LinkPull(const Internals& in, const T* X, const T* R, vtkIdType e, vtkIdType n,
  int axis, int dir, const LinkBox& box, double pull[3])
{
  double elo[3], ehi[3];
  chainmail::OrientLinkBox(box, dir < 0, true, elo, ehi);
  for (int c = 0; c < 3; ++c)
  {
    const double d = static_cast<double>(X[3 * n + c]) - static_cast<double>(X[3 * e + c]);
    const double r = static_cast<double>(R[3 * n + c]) - static_cast<double>(R[3 * e + c]);
    const double rest = c == axis ? dir * in.RestLength[axis] : 0.0;
    const double lo = r - rest + elo[c];
    const double hi = r - rest + ehi[c];
    // Rounding at a limit must not count as leaving the dead zone of a plastic material.
    pull[c] = d < lo - in.Eps ? d - lo : (d > hi + in.Eps ? d - hi : 0.0);
  }
}

// What a half-sweep reports, per thread: its largest element move and the box it moved.
// (Exemplars, not Initialize(): vtkSMPTools does not see an inherited Initialize.)
struct SweepTally
{
  vtkSMPThreadLocal<double> MaxMove{ 0.0 };
  vtkSMPThreadLocal<Box3> Moved{ Box3::Empty() };

  void Collect(double& maxMove, Box3& moved)
  {
    for (double m : this->MaxMove)
    {
      maxMove = std::max(maxMove, m);
    }
    for (const Box3& b : this->Moved)
    {
      moved.Add(b);
    }
  }
};

template <typename T>
struct HalfSweep : SweepTally
{
  HalfSweep(Internals& in, T* x, const T* r, const Box3& region, int colour, vtkIdType held,
    bool checkCollisions)
    : In(in)
    , X(x)
    , R(r)
    , Region(region)
    , Colour(colour)
    , Held(held)
    , CheckCollisions(checkCollisions)
  {
  }

  Internals& In;
  T* X;
  const T* R;
  Box3 Region;
  int Colour;
  vtkIdType Held;
  bool CheckCollisions;

  void operator()(vtkIdType k0, vtkIdType k1)
  {
    Internals& in = this->In;
    double& maxMove = this->MaxMove.Local();
    Box3& moved = this->Moved.Local();
    for (int k = static_cast<int>(k0); k < k1; ++k)
    {
      for (int j = this->Region.Min[1]; j <= this->Region.Max[1]; ++j)
      {
        int i = this->Region.Min[0];
        i += ((i + j + k) & 1) != this->Colour;
        for (; i <= this->Region.Max[0]; i += 2)
        {
          const vtkIdType e = i + j * in.Stride[1] + k * in.Stride[2];
          if (e == this->Held || !in.Exists(e) || (!in.Pins.Flags.empty() && in.Pins.Flags[e]))
          {
            continue;
          }
          const int me = in.Limits.MaterialIndex(e);
          const double alpha = in.Limits.Materials[me].Relaxation;
          if (alpha <= 0.0)
          {
            continue;
          }
          const int ijk[3] = { i, j, k };
          double sum[3] = { 0, 0, 0 };
          double lo[3] = { -HUGE_VAL, -HUGE_VAL, -HUGE_VAL };
          double hi[3] = { HUGE_VAL, HUGE_VAL, HUGE_VAL };
          int links = 0;
          for (int a = 0; a < 3; ++a)
          {
            for (int dir = -1; dir <= 1; dir += 2)
            {
              if (ijk[a] + dir < 0 || ijk[a] + dir >= in.Dims[a])
              {
                continue;
              }
              const vtkIdType n = e + dir * in.Stride[a];
              if (!in.Exists(n) || in.Limits.IsSevered(dir > 0 ? e : n, a))
              {
                continue; // no element there, or the link is cut: no force, no limit
              }
              ++links;
              const LinkBox& box = in.Limits.PairBox(me, in.Limits.MaterialIndex(n), a);
              double pull[3];
              LinkPull(in, this->X, this->R, e, n, a, dir, box, pull);
              double l[3], h[3];
              chainmail::OrientLinkBox(box, dir < 0, false, l, h);
              for (int c = 0; c < 3; ++c)
              {
                sum[c] += pull[c];
                // Keep the deformation limit: x(n) - x(e) stays in the link box.
                lo[c] = std::max(lo[c], this->X[3 * n + c] - h[c]);
                hi[c] = std::min(hi[c], this->X[3 * n + c] - l[c]);
              }
            }
          }
          if (links == 0 || (sum[0] == 0.0 && sum[1] == 0.0 && sum[2] == 0.0))
          {
            continue;
          }
          T* x = this->X + 3 * e;
          double next[3];
          double move = 0.0;
          for (int c = 0; c < 3; ++c)
          {
            // A gradient step of 1/L on this element's energy, then the projection.
            const double v = x[c] + alpha * sum[c] / links;
            next[c] = lo[c] <= hi[c] ? std::min(std::max(v, lo[c]), hi[c]) : x[c];
            move = std::max(move, std::abs(next[c] - x[c]));
          }
          if (move == 0.0 || (this->CheckCollisions && in.PositionCollides(next)))
          {
            continue;
          }
          for (int c = 0; c < 3; ++c)
          {
            x[c] = static_cast<T>(next[c]);
          }
          maxMove = std::max(maxMove, move);
          moved.Add(i, j, k);
        }
      }
    }
  }
};
}

// The common case in its own loop: a full lattice of one material on a regular rest grid,
// where every link's elastic range and limits are constants per axis and direction.
template <typename T>
struct RegularHalfSweep : SweepTally
{
  Internals& In;
  T* X;
  Box3 Region;
  int Colour;
  vtkIdType Held;
  double Alpha;
  // [axis][dir][lo0 lo1 lo2 hi0 hi1 hi2] bounds on x(n) - x(e), elastic and limits.
  T Elastic[3][2][6];
  T Limit[3][2][6];
#ifdef __SSE2__
  bool UseAVX = false;
  bool UseAVX512 = false;
  chainmail::RelaxRowSSE2Constants SSE2;
  chainmail::RelaxRowAVXConstants AVX;
  chainmail::RelaxRowAVX512Constants AVX512;
#endif

  RegularHalfSweep(Internals& in, T* x, const Box3& region, int colour, vtkIdType held,
    double alpha, const LinkBox* const box[3])
    : In(in)
    , X(x)
    , Region(region)
    , Colour(colour)
    , Held(held)
    , Alpha(alpha)
  {
    for (int a = 0; a < 3; ++a)
    {
      for (int dir = 0; dir < 2; ++dir)
      {
        double el[3], eh[3], l[3], h[3];
        chainmail::OrientLinkBox(*box[a], dir == 1, true, el, eh);
        chainmail::OrientLinkBox(*box[a], dir == 1, false, l, h);
        for (int c = 0; c < 3; ++c)
        {
          this->Elastic[a][dir][c] = static_cast<T>(el[c]);
          this->Elastic[a][dir][3 + c] = static_cast<T>(eh[c]);
          this->Limit[a][dir][c] = static_cast<T>(l[c]);
          this->Limit[a][dir][3 + c] = static_cast<T>(h[c]);
        }
      }
    }
#ifdef __SSE2__
    if constexpr (std::is_same<T, float>::value)
    {
      this->UseAVX = HaveAVX();
      this->UseAVX512 = HaveAVX512();
#ifdef CHAINMAIL_AVX512_KERNEL
      if (this->UseAVX512)
      {
        chainmail::PrepareRelaxRowAVX512(reinterpret_cast<const float(*)[6]>(this->Elastic),
          reinterpret_cast<const float(*)[6]>(this->Limit), static_cast<float>(in.Eps),
          static_cast<float>(alpha), in.Stride[1], in.Stride[2], this->AVX512);
      }
#endif
      chainmail::PrepareRelaxRowSSE2(reinterpret_cast<const float(*)[6]>(this->Elastic),
        reinterpret_cast<const float(*)[6]>(this->Limit), static_cast<float>(in.Eps),
        static_cast<float>(alpha), in.Stride[1], in.Stride[2], this->SSE2);
#ifdef CHAINMAIL_AVX_KERNEL
      if (this->UseAVX)
      {
        chainmail::PrepareRelaxRowAVX(reinterpret_cast<const float(*)[6]>(this->Elastic),
          reinterpret_cast<const float(*)[6]>(this->Limit), static_cast<float>(in.Eps),
          static_cast<float>(alpha), in.Stride[1], in.Stride[2], this->AVX);
      }
#endif
    }
#endif
  }

  void operator()(vtkIdType k0, vtkIdType k1)
  {
    Internals& in = this->In;
    double& maxMove = this->MaxMove.Local();
    Box3& moved = this->Moved.Local();
    const T eps = static_cast<T>(in.Eps);
    const T alpha = static_cast<T>(this->Alpha);
    for (int k = static_cast<int>(k0); k < k1; ++k)
    {
      for (int j = this->Region.Min[1]; j <= this->Region.Max[1]; ++j)
      {
        int i = this->Region.Min[0];
        i += ((i + j + k) & 1) != this->Colour;
        const bool interiorRow = j > 0 && j + 1 < in.Dims[1] && k > 0 && k + 1 < in.Dims[2];
#ifdef __SSE2__
        if constexpr (std::is_same<T, float>::value)
        {
          if (interiorRow && in.Pins.Flags.empty())
          {
            i = this->InteriorRowSSE2(i, j, k, alpha, maxMove, moved);
          }
        }
#endif
        for (; i <= this->Region.Max[0]; i += 2)
        {
          const vtkIdType e = i + j * in.Stride[1] + k * in.Stride[2];
          if (e == this->Held || (!in.Pins.Flags.empty() && in.Pins.Flags[e]))
          {
            continue;
          }
          const bool interior = interiorRow && i > 0 && i + 1 < in.Dims[0];
          const double move = interior ? this->Update<true>(e, i, j, k, eps, alpha)
                                       : this->Update<false>(e, i, j, k, eps, alpha);
          if (move > 0.0)
          {
            maxMove = std::max(maxMove, move);
            moved.Add(i, j, k);
          }
        }
      }
    }
  }

#ifdef __SSE2__
  // Four elements (twelve floats, three vectors) a step along an interior row, both colours
  // computed and the other colour's lanes left as they were: every link is separable by
  // component, so the update is the same per lane with per-component constants (three
  // rotations of x y z). Starts at the row's first element of this colour (`i`), stops
  // before the last interior block; returns where the scalar loop goes on (this colour).
  int InteriorRowSSE2(int i, int j, int k, float alpha, double& maxMove, Box3& moved)
  {
    const Internals& in = this->In;
    const int last = std::min(this->Region.Max[0], in.Dims[0] - 2);
    const float eps = static_cast<float>(in.Eps);
    // One element the scalar way (it has no -i link, or it is held).
    auto scalar = [&](int at)
    {
      const vtkIdType e = at + j * in.Stride[1] + k * in.Stride[2];
      if (e == this->Held)
      {
        return;
      }
      const double move = at > 0 && at + 1 < in.Dims[0]
        ? this->Update<true>(e, at, j, k, eps, alpha)
        : this->Update<false>(e, at, j, k, eps, alpha);
      if (move > 0.0)
      {
        maxMove = std::max(maxMove, move);
        moved.Add(at, j, k);
      }
    };
    if (i == 0)
    {
      scalar(0);
      i = 2;
    }
    // Sixteen, then eight, then four lanes at a time while they fit; a held element's block
    // goes the scalar way.
    const vtkIdType rowStart = j * in.Stride[1] + k * in.Stride[2];
    const vtkIdType heldInRow = this->Held - rowStart;
    const int held = heldInRow >= 0 && heldInRow < in.Dims[0] ? static_cast<int>(heldInRow) : -1;
    int movedMin = std::numeric_limits<int>::max(), movedMax = -1;
#ifdef CHAINMAIL_AVX512_KERNEL
    if (this->UseAVX512)
    {
      i = chainmail::RelaxRowAVX512(
        this->X, rowStart, i, last, held, this->AVX512, &maxMove, &movedMin, &movedMax);
    }
#endif
#ifdef CHAINMAIL_AVX_KERNEL
    if (this->UseAVX)
    {
      i = chainmail::RelaxRowAVX(
        this->X, rowStart, i, last, held, this->AVX, &maxMove, &movedMin, &movedMax);
    }
#endif
    for (;;)
    {
      i = chainmail::RelaxRowSSE2(
        this->X, rowStart, i, last, held, this->SSE2, &maxMove, &movedMin, &movedMax);
      if (i + 3 > last)
      {
        break;
      }
      scalar(i); // the held element stays; its block goes the scalar way
      scalar(i + 2);
      i += 4;
    }
    if (movedMax >= 0)
    {
      moved.Add(movedMin, j, k);
      moved.Add(movedMax, j, k);
    }
    return i;
  }
#endif

  // One element; Interior: all six neighbours exist, so no bounds checks in the loop.
  template <bool Interior>
  double Update(vtkIdType e, int i, int j, int k, T eps, T alpha)
  {
    const Internals& in = this->In;
    const int at[3] = { i, j, k };
    T* x = this->X + 3 * e;
    T sum[3] = { 0, 0, 0 };
    T lo[3] = { std::numeric_limits<T>::lowest(), std::numeric_limits<T>::lowest(),
      std::numeric_limits<T>::lowest() };
    T hi[3] = { std::numeric_limits<T>::max(), std::numeric_limits<T>::max(),
      std::numeric_limits<T>::max() };
    int links = 0;
    for (int a = 0; a < 3; ++a)
    {
      for (int dir = 0; dir < 2; ++dir)
      {
        const int step = dir == 0 ? 1 : -1;
        if (!Interior && (at[a] + step < 0 || at[a] + step >= in.Dims[a]))
        {
          continue;
        }
        ++links;
        const T* xn = this->X + 3 * (e + step * in.Stride[a]);
        const T* el = this->Elastic[a][dir];
        const T* li = this->Limit[a][dir];
        for (int c = 0; c < 3; ++c)
        {
          const T d = xn[c] - x[c];
          // Zero inside the dead zone (widened by rounding), the excess outside it.
          sum[c] += d - std::min(std::max(d, el[c] - eps), el[3 + c] + eps);
          lo[c] = std::max(lo[c], xn[c] - li[3 + c]);
          hi[c] = std::min(hi[c], xn[c] - li[c]);
        }
      }
    }
    if (links == 0 || (sum[0] == 0 && sum[1] == 0 && sum[2] == 0))
    {
      return 0.0;
    }
    const T rate = alpha / static_cast<T>(links);
    double move = 0.0;
    for (int c = 0; c < 3; ++c)
    {
      const T v = x[c] + rate * sum[c];
      const T next = lo[c] <= hi[c] ? std::min(std::max(v, lo[c]), hi[c]) : x[c];
      move = std::max(move, static_cast<double>(std::abs(next - x[c])));
      x[c] = next;
    }
    return move;
  }
};

double Internals::RelaxSweep(vtkIdType held)
{
  const Box3 region = this->Changes.RelaxBox.Dilated(1, this->Dims);
  if (region.IsEmpty())
  {
    return 0.0;
  }
  const bool collisions = this->Constraints.Any();
  this->BuildColliderHashes(); // before the parallel sweeps read them
  double maxMove = 0.0;
  Box3 moved = Box3::Empty();
  this->Dispatch(
    [&](auto* X, const auto* R)
    {
      using T = std::remove_pointer_t<decltype(X)>;
      if (this->Limits.FastPath && this->RestIsRegular && !collisions)
      {
        const LinkBox* box[3] = { &this->Limits.PairBox(1, 1, 0), &this->Limits.PairBox(1, 1, 1),
          &this->Limits.PairBox(1, 1, 2) };
        if (!this->Limits.MaterialOf.empty())
        {
          const int m = this->Limits.MaterialIndex(0);
          for (int a = 0; a < 3; ++a)
          {
            box[a] = &this->Limits.PairBox(m, m, a);
          }
        }
        const double alpha = this->Limits.Materials[this->Limits.MaterialIndex(0)].Relaxation;
        if (alpha <= 0.0)
        {
          return;
        }
        for (int colour = 0; colour < 2; ++colour)
        {
          RegularHalfSweep<T> sweep(*this, X, region, colour, held, alpha, box);
          vtkSMPTools::For(region.Min[2], region.Max[2] + 1, sweep);
          sweep.Collect(maxMove, moved);
        }
        return;
      }
      for (int colour = 0; colour < 2; ++colour)
      {
        HalfSweep<T> sweep(*this, X, R, region, colour, held, collisions);
        vtkSMPTools::For(region.Min[2], region.Max[2] + 1, sweep);
        sweep.Collect(maxMove, moved);
      }
    });
  this->Changes.RelaxBox = moved;
  this->Changes.DirtyBox.Add(moved);
  this->Changes.EverMoved.Add(moved);
  this->Changes.DirtyRowsOnly = false;
  return maxMove;
}

double Internals::Energy() const
{
  double energy = 0.0;
  this->Dispatch(
    [&](const auto* X, const auto* R)
    {
      this->ForEachLink(
        [&](vtkIdType e, vtkIdType n, int a)
        {
          double pull[3];
          LinkPull(*this, X, R, e, n, a, 1, this->Limits.Link(e, n, a), pull);
          energy += pull[0] * pull[0] + pull[1] * pull[1] + pull[2] * pull[2];
        });
    });
  return energy;
}
