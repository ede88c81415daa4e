// One ChainMail move: the homogeneous plane sweep (Gibson's order, no candidate lists) and
// the general path for varying limits and non-convex objects (Enhanced ChainMail: the most
// violated candidate first, revisits until every link holds).
#include "vtkChainMailLatticeInternals.h"

#include <algorithm>
#include <cmath>
#include <limits>

using chainmail::Box3;
using chainmail::HeapEntry;
using chainmail::LinkBox;
using chainmail::Violation;
using Internals = vtkChainMailLattice::vtkInternals;

namespace
{
template <typename T>
void Record(Internals& in, T* X, vtkIdType id)
{
  in.MovedIds.push_back(id);
  std::vector<T>& old = in.MovedOld(X);
  old.insert(old.end(), X + 3 * id, X + 3 * id + 3);
}

//------------------------------------------------------------------------------
// The homogeneous fast path. Each element's sponsor is its neighbour toward the grabbed
// element along k, else along j, else along i (the paper's list order), so propagation is
// a sweep: the grabbed row, the grabbed plane row by row, then plane after plane.
template <typename T, bool Checked>
class FastSweep
{
public:
  FastSweep(Internals& in, T* x, const T (*off)[2][6])
    : In(in)
    , X(x)
    , Off(off)
  {
  }

  // Clamp `child` per component into the link box around `sponsor`. Returns whether it
  // moved; a pinned child that would move sets Blocked instead.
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
      if (!this->In.Pinned.empty() && this->In.Pinned[child])
      {
        this->In.Blocked = true;
        return false;
      }
      Record(this->In, this->X, child);
    }
    c[0] = n[0];
    c[1] = n[1];
    c[2] = n[2];
    ++this->In.Moved;
    return true;
  }

  bool Run(int gi, int gj, int gk, const double target[3])
  {
    Internals& in = this->In;
    const int ni = in.Dims[0], nj = in.Dims[1], nk = in.Dims[2];
    const vtkIdType nij = in.Stride[2];
    unsigned char* base = in.Base.data();

    // Clear what the previous sweep left in the grabbed plane's flags.
    for (int j = in.BaseBox[2]; j <= in.BaseBox[3]; ++j)
    {
      std::fill_n(base + j * ni + in.BaseBox[0], in.BaseBox[1] - in.BaseBox[0] + 1, 0);
    }
    in.BaseBox[0] = in.BaseBox[2] = 0;
    in.BaseBox[1] = in.BaseBox[3] = -1;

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
      if (!in.Pinned.empty() && in.Pinned[g])
      {
        return false;
      }
      Record(in, this->X, g);
    }
    std::copy_n(p, 3, x);
    in.Moved = 1;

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
    if (Checked && in.Blocked)
    {
      return false;
    }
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
          pb[0] = std::min(pb[0], a);
          pb[1] = std::max(pb[1], b);
          pb[2] = std::min(pb[2], j);
          pb[3] = std::max(pb[3], j);
        }
        if (Checked && in.Blocked)
        {
          std::copy_n(pb, 4, in.BaseBox);
          return false;
        }
      }
    }
    std::copy_n(pb, 4, in.BaseBox);
    Box3 moved{ { pb[0], pb[2], gk }, { pb[1], pb[3], gk } };

    // Planes k != gk are sponsored by the plane toward gk, element by element: a dense,
    // sequential sweep over the moved region of the previous plane.
    for (int dir = 0; dir < 2; ++dir)
    {
      const int dk = dir == 0 ? 1 : -1;
      const T* off = this->Off[2][dir];
      const unsigned char* prev = base;
      unsigned char* cur = in.Ping.data();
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
          if (rowHi >= 0)
          {
            nb[0] = std::min(nb[0], rowLo);
            nb[1] = std::max(nb[1], rowHi);
            nb[2] = std::min(nb[2], j);
            nb[3] = j;
          }
        }
        if (Checked && in.Blocked)
        {
          return false;
        }
        std::copy_n(nb, 4, box);
        if (box[0] <= box[1])
        {
          moved.Add(Box3{ { box[0], box[2], k }, { box[1], box[3], k } });
        }
        prev = cur;
        cur = cur == in.Ping.data() ? in.Pong.data() : in.Ping.data();
      }
    }
    in.AttemptBox = moved;
    return true;
  }

private:
  Internals& In;
  T* X;
  const T (*Off)[2][6];
};

//------------------------------------------------------------------------------
// Bounds on X[to] - X[from] for neighbours along `axis`, `to` on the `dir` side.
inline void LinkBounds(
  const Internals& in, vtkIdType from, vtkIdType to, int axis, int dir, double lo[3], double hi[3])
{
  const LinkBox& box = in.Link(from, to, axis); // pair boxes are symmetric in the materials
  for (int c = 0; c < 3; ++c)
  {
    lo[c] = dir > 0 ? box.Lo[c] : -box.Hi[c];
    hi[c] = dir > 0 ? box.Hi[c] : -box.Lo[c];
  }
}

// Calls f(neighbour, axis, dir) for each existing lattice neighbour of `id`.
template <typename F>
inline void ForNeighbours(const Internals& in, vtkIdType id, F&& f)
{
  int ijk[3];
  in.Ijk(id, ijk);
  for (int a = 0; a < 3; ++a)
  {
    if (ijk[a] + 1 < in.Dims[a] && in.Exists(id + in.Stride[a]))
    {
      f(id + in.Stride[a], a, 1);
    }
    if (ijk[a] > 0 && in.Exists(id - in.Stride[a]))
    {
      f(id - in.Stride[a], a, -1);
    }
  }
}

template <typename T>
double LinkViolation(const Internals& in, const T* X, vtkIdType from, vtkIdType to, int a, int dir)
{
  double lo[3], hi[3];
  LinkBounds(in, from, to, a, dir, lo, hi);
  double v = 0.0;
  for (int c = 0; c < 3; ++c)
  {
    const double d = static_cast<double>(X[3 * to + c]) - static_cast<double>(X[3 * from + c]);
    v = std::max(v, std::max(lo[c] - d, d - hi[c]));
  }
  return v;
}

// The general path: one candidate heap ordered by violation, largest first. A candidate is
// clamped into the intersection of the link boxes of its neighbours that moved in this
// move (when that is empty, into the box of the one it violates most, the grabbed element
// first), and every neighbour it then violates becomes a candidate, moved ones included.
template <typename T>
bool GeneralSweep(Internals& in, T* X, int gi, int gj, int gk, const double target[3])
{
  if (++in.CurrentStamp == 0)
  {
    std::fill(in.Stamp.begin(), in.Stamp.end(), 0);
    in.CurrentStamp = 1;
  }
  const uint32_t stamp = in.CurrentStamp;
  in.Heap.clear();
  const vtkIdType g = gi + gj * in.Stride[1] + gk * in.Stride[2];
  const T p[3] = { static_cast<T>(target[0]), static_cast<T>(target[1]),
    static_cast<T>(target[2]) };
  T* x = X + 3 * g;
  if (x[0] == p[0] && x[1] == p[1] && x[2] == p[2])
  {
    return true;
  }

  auto moveTo = [&](vtkIdType id, const T n[3]) -> bool {
    if (!in.Pinned.empty() && in.Pinned[id])
    {
      return false;
    }
    if (in.Stamp[id] != stamp)
    {
      in.Stamp[id] = stamp;
      Record(in, X, id);
      ++in.Moved;
      int ijk[3];
      in.Ijk(id, ijk);
      in.AttemptBox.Add(ijk[0], ijk[1], ijk[2]);
    }
    std::copy_n(n, 3, X + 3 * id);
    return true;
  };
  auto pushViolated = [&](vtkIdType id) {
    ForNeighbours(in, id, [&](vtkIdType n, int a, int dir) {
      const double v = LinkViolation(in, X, id, n, a, dir);
      if (v > in.Eps)
      {
        in.Heap.push_back(HeapEntry{ v, n });
        std::push_heap(in.Heap.begin(), in.Heap.end());
      }
    });
  };

  if (!moveTo(g, p))
  {
    return false;
  }
  pushViolated(g);
  const vtkIdType maxPops = 64 * in.N + 1024;
  vtkIdType pops = 0;
  while (!in.Heap.empty())
  {
    std::pop_heap(in.Heap.begin(), in.Heap.end());
    const vtkIdType c = in.Heap.back().Id;
    in.Heap.pop_back();
    if (++pops > maxPops)
    {
      return false; // not converging: the caller tries a smaller step
    }
    if (c == g)
    {
      // The grabbed element is held: its violated neighbours must give way instead.
      pushViolated(g);
      continue;
    }
    double lo[3] = { -HUGE_VAL, -HUGE_VAL, -HUGE_VAL }, hi[3] = { HUGE_VAL, HUGE_VAL, HUGE_VAL };
    vtkIdType worst = -1;
    int worstAxis = 0, worstDir = 0;
    double worstViolation = -1.0;
    ForNeighbours(in, c, [&](vtkIdType n, int a, int dir) {
      if (in.Stamp[n] != stamp)
      {
        return;
      }
      double l[3], h[3];
      LinkBounds(in, n, c, a, -dir, l, h);
      for (int k = 0; k < 3; ++k)
      {
        lo[k] = std::max(lo[k], X[3 * n + k] + l[k]);
        hi[k] = std::min(hi[k], X[3 * n + k] + h[k]);
      }
      const double v = n == g ? HUGE_VAL : LinkViolation(in, X, n, c, a, -dir);
      if (v > worstViolation)
      {
        worstViolation = v;
        worst = n;
        worstAxis = a;
        worstDir = -dir;
      }
    });
    if (worst < 0)
    {
      continue; // pushed by an element that has since been restored: nothing to follow
    }
    if (lo[0] > hi[0] || lo[1] > hi[1] || lo[2] > hi[2])
    {
      double l[3], h[3];
      LinkBounds(in, worst, c, worstAxis, worstDir, l, h);
      for (int k = 0; k < 3; ++k)
      {
        lo[k] = X[3 * worst + k] + l[k];
        hi[k] = X[3 * worst + k] + h[k];
      }
    }
    const T* xc = X + 3 * c;
    T n[3];
    for (int k = 0; k < 3; ++k)
    {
      const T l = static_cast<T>(lo[k]), h = static_cast<T>(hi[k]);
      n[k] = xc[k] < l ? l : (xc[k] > h ? h : xc[k]);
    }
    if (n[0] == xc[0] && n[1] == xc[1] && n[2] == xc[2])
    {
      continue;
    }
    if (!moveTo(c, n))
    {
      return false;
    }
    pushViolated(c);
  }
  return true;
}
}

//------------------------------------------------------------------------------
bool Internals::Propagate(int gi, int gj, int gk, const double target[3])
{
  const bool checked = this->HasConstraints() || !this->Uniform;
  this->Moved = 0;
  this->Blocked = false;
  this->MovedIds.clear();
  this->MovedOldF.clear();
  this->MovedOldD.clear();
  this->AttemptBox.SetEmpty();
  if (checked && this->MovedIds.capacity() < static_cast<size_t>(this->N))
  {
    // Once, so that moves do not allocate.
    this->MovedIds.reserve(this->N);
    (this->UseFloat ? static_cast<void>(this->MovedOldF.reserve(3 * this->N))
                    : static_cast<void>(this->MovedOldD.reserve(3 * this->N)));
  }
  const bool ok = this->Dispatch([&](auto* X, const auto*) {
    using T = std::remove_pointer_t<decltype(X)>;
    const T(*off)[2][6] = nullptr;
    if constexpr (std::is_same<T, float>::value)
    {
      off = this->OffF;
    }
    else
    {
      off = this->OffD;
    }
    if (!this->Uniform)
    {
      return GeneralSweep(*this, X, gi, gj, gk, target);
    }
    return checked ? FastSweep<T, true>(*this, X, off).Run(gi, gj, gk, target)
                   : FastSweep<T, false>(*this, X, off).Run(gi, gj, gk, target);
  });
  if (!ok)
  {
    return false;
  }
  return !this->MovedCollide();
}

void Internals::Restore()
{
  this->Dispatch([&](auto* X, const auto*) {
    const auto& old = this->MovedOld(X);
    for (size_t n = this->MovedIds.size(); n-- > 0;)
    {
      std::copy_n(old.data() + 3 * n, 3, X + 3 * this->MovedIds[n]);
    }
  });
  this->MovedIds.clear();
  this->MovedOldF.clear();
  this->MovedOldD.clear();
  this->Moved = 0;
  this->AttemptBox.SetEmpty();
}

Violation Internals::MaxViolation(bool elastic) const
{
  Violation worst;
  this->Dispatch([&](const auto* X, const auto* R) {
    for (vtkIdType id = 0; id < this->N; ++id)
    {
      if (!this->Exists(id))
      {
        continue;
      }
      int ijk[3];
      this->Ijk(id, ijk);
      for (int a = 0; a < 3; ++a)
      {
        const vtkIdType n = id + this->Stride[a];
        if (ijk[a] + 1 >= this->Dims[a] || !this->Exists(n))
        {
          continue;
        }
        const LinkBox& box = this->Link(id, n, a);
        for (int c = 0; c < 3; ++c)
        {
          const double d = static_cast<double>(X[3 * n + c]) - static_cast<double>(X[3 * id + c]);
          double lo = box.Lo[c], hi = box.Hi[c];
          if (elastic) // the elastic range sits around the rest offset
          {
            const double r = static_cast<double>(R[3 * n + c]) - static_cast<double>(R[3 * id + c]);
            const double rest = c == a ? this->RestLength[a] : 0.0;
            lo = r + box.ElasticLo[c] - rest;
            hi = r + box.ElasticHi[c] - rest;
          }
          const double v = std::max(lo - d, d - hi) / this->RestLength[a];
          if (v > worst.Amount || std::isnan(d))
          {
            worst.Amount = std::isnan(d) ? HUGE_VAL : v;
            worst.Element = id;
            worst.Axis = a;
          }
        }
      }
    }
  });
  return worst;
}
