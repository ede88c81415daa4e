#include "vtkChainMailLattice.h"

#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFloatArray.h"
#include "vtkObjectFactory.h"
#include "vtkPoints.h"
#include "vtkSmartPointer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

vtkStandardNewMacro(vtkChainMailLattice);

namespace
{
constexpr double FractionTolerance = 1e-3; // the blocked-step search stops within 0.1%
const char AxisName[3] = { 'i', 'j', 'k' };

bool ValidLimits(const double c[3], const double s[3], const double h[3], std::string& why)
{
  for (int a = 0; a < 3; ++a)
  {
    std::ostringstream msg;
    if (!std::isfinite(c[a]) || c[a] <= 0.0 || c[a] > 1.0)
    {
      msg << "compression along " << AxisName[a] << " is " << c[a] << ", must be in (0, 1]";
    }
    else if (!std::isfinite(s[a]) || s[a] < 1.0)
    {
      msg << "stretch along " << AxisName[a] << " is " << s[a] << ", must be >= 1";
    }
    else if (!std::isfinite(h[a]) || h[a] < 0.0)
    {
      msg << "shear along " << AxisName[a] << " is " << h[a] << ", must be >= 0";
    }
    if (!msg.str().empty())
    {
      why = msg.str();
      return false;
    }
  }
  return true;
}

// Axis-aligned bounds of a link vector d = neighbour(+a) - element, per lattice axis a.
struct LinkBox
{
  double Lo[3][3];
  double Hi[3][3];
};

LinkBox MakeLinkBox(const double c[3], const double s[3], const double sh[3], const double h[3])
{
  LinkBox box;
  for (int a = 0; a < 3; ++a)
  {
    for (int comp = 0; comp < 3; ++comp)
    {
      box.Lo[a][comp] = comp == a ? c[a] * h[a] : -sh[a] * h[a];
      box.Hi[a][comp] = comp == a ? s[a] * h[a] : sh[a] * h[a];
    }
  }
  return box;
}

struct Violation
{
  double Amount = 0.0; // relative to the rest length of the link's axis
  vtkIdType Element = -1;
  int Axis = -1;
};

struct Box3
{
  int Min[3];
  int Max[3];
  void SetEmpty()
  {
    for (int a = 0; a < 3; ++a)
    {
      this->Min[a] = std::numeric_limits<int>::max();
      this->Max[a] = -1;
    }
  }
  bool IsEmpty() const { return this->Max[0] < this->Min[0]; }
  void Add(const Box3& o)
  {
    for (int a = 0; a < 3; ++a)
    {
      this->Min[a] = std::min(this->Min[a], o.Min[a]);
      this->Max[a] = std::max(this->Max[a], o.Max[a]);
    }
  }
};
}

//------------------------------------------------------------------------------
// Type-erased state; KernelT<T> holds the arrays and the loops in the points' precision.
class vtkChainMailLattice::vtkInternals
{
public:
  virtual ~vtkInternals() = default;

  virtual void SetLinkBox(const LinkBox& box) = 0;
  virtual Violation MaxViolation(const LinkBox& box, const double h[3]) const = 0;
  virtual bool Propagate(int gi, int gj, int gk, const double target[3], bool checked) = 0;
  virtual void Restore() = 0;
  virtual void Reset() = 0;
  virtual void GetPosition(vtkIdType id, double x[3]) const = 0;
  virtual void ReserveMovedList() = 0;
  virtual void WriteDisplacement(vtkDataArray* out, const Box3& box) const = 0;

  vtkSmartPointer<vtkPoints> Rest;
  vtkSmartPointer<vtkPoints> State;
  std::vector<unsigned char> Pinned; // empty when nothing is pinned
  vtkIdType NumberOfPinned = 0;
  vtkIdType Moved = 0;
  Box3 AttemptBox; // region touched by the last propagation
  Box3 DirtyBox;   // region changed since the last displacement update
};

namespace
{
template <typename T>
class KernelT final : public vtkChainMailLattice::vtkInternals
{
public:
  KernelT(const int dims[3], vtkPoints* rest, vtkDataArray* state)
    : Ni(dims[0])
    , Nj(dims[1])
    , Nk(dims[2])
    , Nij(static_cast<vtkIdType>(dims[0]) * dims[1])
  {
    this->Rest = rest;
    this->State = vtkSmartPointer<vtkPoints>::New();
    this->State->SetData(state);
    this->R = static_cast<const T*>(rest->GetData()->GetVoidPointer(0));
    this->X = static_cast<T*>(state->GetVoidPointer(0));
    this->Base.assign(this->Nij, 0);
    this->Ping.assign(this->Nij, 0);
    this->Pong.assign(this->Nij, 0);
    this->BaseBox[0] = this->BaseBox[2] = 0;
    this->BaseBox[1] = this->BaseBox[3] = -1;
    this->AttemptBox.SetEmpty();
    this->DirtyBox.SetEmpty();
  }

  void SetLinkBox(const LinkBox& box) override
  {
    for (int a = 0; a < 3; ++a)
    {
      for (int c = 0; c < 3; ++c)
      {
        // [dir][0..2] lower bounds, [dir][3..5] upper bounds; dir 1 walks toward -a.
        this->Off[a][0][c] = static_cast<T>(box.Lo[a][c]);
        this->Off[a][0][3 + c] = static_cast<T>(box.Hi[a][c]);
        this->Off[a][1][c] = static_cast<T>(-box.Hi[a][c]);
        this->Off[a][1][3 + c] = static_cast<T>(-box.Lo[a][c]);
      }
    }
  }

  Violation MaxViolation(const LinkBox& box, const double h[3]) const override
  {
    Violation worst;
    const int dims[3] = { this->Ni, this->Nj, this->Nk };
    const vtkIdType stride[3] = { 1, this->Ni, this->Nij };
    for (int k = 0; k < this->Nk; ++k)
    {
      for (int j = 0; j < this->Nj; ++j)
      {
        for (int i = 0; i < this->Ni; ++i)
        {
          const int ijk[3] = { i, j, k };
          const vtkIdType id = i + j * stride[1] + k * stride[2];
          for (int a = 0; a < 3; ++a)
          {
            if (ijk[a] + 1 >= dims[a])
            {
              continue;
            }
            const T* p = this->X + 3 * id;
            const T* q = this->X + 3 * (id + stride[a]);
            for (int c = 0; c < 3; ++c)
            {
              const double d = static_cast<double>(q[c]) - static_cast<double>(p[c]);
              const double v = std::max(box.Lo[a][c] - d, d - box.Hi[a][c]) / h[a];
              if (v > worst.Amount || std::isnan(d))
              {
                worst.Amount = std::isnan(d) ? std::numeric_limits<double>::infinity() : v;
                worst.Element = id;
                worst.Axis = a;
              }
            }
          }
        }
      }
    }
    return worst;
  }

  bool Propagate(int gi, int gj, int gk, const double target[3], bool checked) override
  {
    return checked ? this->Sweep<true>(gi, gj, gk, target) : this->Sweep<false>(gi, gj, gk, target);
  }

  void Restore() override
  {
    for (size_t n = this->MovedIds.size(); n-- > 0;)
    {
      T* x = this->X + 3 * this->MovedIds[n];
      std::copy_n(this->MovedOld.data() + 3 * n, 3, x);
    }
    this->MovedIds.clear();
    this->MovedOld.clear();
    this->Moved = 0;
    this->AttemptBox.SetEmpty();
  }

  void Reset() override
  {
    std::copy_n(this->R, 3 * this->Nij * this->Nk, this->X);
    this->DirtyBox = Box3{ { 0, 0, 0 }, { this->Ni - 1, this->Nj - 1, this->Nk - 1 } };
  }

  void GetPosition(vtkIdType id, double x[3]) const override
  {
    for (int c = 0; c < 3; ++c)
    {
      x[c] = this->X[3 * id + c];
    }
  }

  void ReserveMovedList() override
  {
    // Reserved once, so that a move never allocates.
    this->MovedIds.reserve(this->Nij * this->Nk);
    this->MovedOld.reserve(3 * this->Nij * this->Nk);
  }

  void WriteDisplacement(vtkDataArray* out, const Box3& box) const override
  {
    T* d = static_cast<T*>(out->GetVoidPointer(0));
    for (int k = box.Min[2]; k <= box.Max[2]; ++k)
    {
      for (int j = box.Min[1]; j <= box.Max[1]; ++j)
      {
        const vtkIdType row = 3 * (j * static_cast<vtkIdType>(this->Ni) + k * this->Nij);
        for (vtkIdType c = row + 3 * box.Min[0]; c < row + 3 * (box.Max[0] + 1); ++c)
        {
          d[c] = this->X[c] - this->R[c];
        }
      }
    }
  }

private:
  // Clamp `child` per component into the link box around `sponsor`. Returns whether it
  // moved; a pinned child that would move sets Blocked instead.
  template <bool Checked>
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
      if (this->Pinned[child])
      {
        this->Blocked = true;
        return false;
      }
      this->MovedIds.push_back(child);
      this->MovedOld.insert(this->MovedOld.end(), c, c + 3);
    }
    c[0] = n[0];
    c[1] = n[1];
    c[2] = n[2];
    ++this->Moved;
    return true;
  }

  template <bool Checked>
  bool Sweep(int gi, int gj, int gk, const double target[3])
  {
    const int ni = this->Ni;
    this->Moved = 0;
    this->Blocked = false;
    this->MovedIds.clear();
    this->MovedOld.clear();
    this->AttemptBox.SetEmpty();

    // Clear what the previous sweep left in the grabbed plane's flags.
    for (int j = this->BaseBox[2]; j <= this->BaseBox[3]; ++j)
    {
      std::fill_n(this->Base.data() + j * ni + this->BaseBox[0],
        this->BaseBox[1] - this->BaseBox[0] + 1, 0);
    }
    this->BaseBox[0] = this->BaseBox[2] = 0;
    this->BaseBox[1] = this->BaseBox[3] = -1;

    const vtkIdType g = gi + gj * static_cast<vtkIdType>(ni) + gk * this->Nij;
    T* x = this->X + 3 * g;
    const T p[3] = { static_cast<T>(target[0]), static_cast<T>(target[1]),
      static_cast<T>(target[2]) };
    if (x[0] == p[0] && x[1] == p[1] && x[2] == p[2])
    {
      return true;
    }
    if (Checked)
    {
      if (this->Pinned[g])
      {
        return false;
      }
      this->MovedIds.push_back(g);
      this->MovedOld.insert(this->MovedOld.end(), x, x + 3);
    }
    std::copy_n(p, 3, x);
    this->Moved = 1;

    // The grabbed row: each element is sponsored by its neighbour toward gi.
    const vtkIdType row = g - gi;
    int ilo = gi, ihi = gi;
    while (ihi + 1 < ni && this->Step<Checked>(row + ihi + 1, row + ihi, this->Off[0][0]))
    {
      ++ihi;
    }
    while (ilo > 0 && this->Step<Checked>(row + ilo - 1, row + ilo, this->Off[0][1]))
    {
      --ilo;
    }
    if (Checked && this->Blocked)
    {
      return false;
    }
    std::fill_n(this->Base.data() + gj * ni + ilo, ihi - ilo + 1, 1);
    int pb[4] = { ilo, ihi, gj, gj }; // bounding box of moved elements in the grabbed plane

    // The grabbed plane: rows j != gj are sponsored by the row toward gj.
    const vtkIdType plane = gk * this->Nij;
    for (int dir = 0; dir < 2; ++dir)
    {
      const int dj = dir == 0 ? 1 : -1;
      const T* off = this->Off[1][dir];
      int a = ilo, b = ihi;
      for (int j = gj + dj; j >= 0 && j < this->Nj && a <= b; j += dj)
      {
        const unsigned char* prev = this->Base.data() + (j - dj) * ni;
        unsigned char* cur = this->Base.data() + j * ni;
        const vtkIdType rowId = plane + j * static_cast<vtkIdType>(ni);
        int na = std::numeric_limits<int>::max(), nb = -1;
        for (int i = a; i <= b; ++i)
        {
          if (prev[i] && this->Step<Checked>(rowId + i, rowId - dj * ni + i, off))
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
        if (Checked && this->Blocked)
        {
          this->SetBaseBox(pb);
          return false;
        }
      }
    }
    this->SetBaseBox(pb);
    Box3 moved{ { pb[0], pb[2], gk }, { pb[1], pb[3], gk } };

    // Planes k != gk are sponsored by the plane toward gk, element by element: a dense,
    // sequential sweep over the moved region of the previous plane.
    for (int dir = 0; dir < 2; ++dir)
    {
      const int dk = dir == 0 ? 1 : -1;
      const T* off = this->Off[2][dir];
      const unsigned char* prev = this->Base.data();
      unsigned char* cur = this->Ping.data();
      int box[4] = { pb[0], pb[1], pb[2], pb[3] };
      for (int k = gk + dk; k >= 0 && k < this->Nk && box[0] <= box[1]; k += dk)
      {
        const vtkIdType planeId = k * this->Nij;
        const vtkIdType back = dk * this->Nij;
        int nb[4] = { std::numeric_limits<int>::max(), -1, std::numeric_limits<int>::max(), -1 };
        for (int j = box[2]; j <= box[3]; ++j)
        {
          const vtkIdType rowId = planeId + j * static_cast<vtkIdType>(ni);
          const unsigned char* pf = prev + j * ni;
          unsigned char* cf = cur + j * ni;
          int rowLo = std::numeric_limits<int>::max(), rowHi = -1;
          for (int i = box[0]; i <= box[1]; ++i)
          {
            const bool m = pf[i] && this->Step<Checked>(rowId + i, rowId - back + i, off);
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
        if (Checked && this->Blocked)
        {
          return false;
        }
        std::copy_n(nb, 4, box);
        if (box[0] <= box[1])
        {
          moved.Add(Box3{ { box[0], box[2], k }, { box[1], box[3], k } });
        }
        prev = cur;
        cur = cur == this->Ping.data() ? this->Pong.data() : this->Ping.data();
      }
    }
    this->AttemptBox = moved;
    return true;
  }

  void SetBaseBox(const int pb[4]) { std::copy_n(pb, 4, this->BaseBox); }

  const int Ni, Nj, Nk;
  const vtkIdType Nij;
  const T* R = nullptr;
  T* X = nullptr;
  T Off[3][2][6];
  bool Blocked = false;
  // Moved flags of the grabbed plane and of the two planes in flight, one byte per column.
  std::vector<unsigned char> Base, Ping, Pong;
  int BaseBox[4];
  std::vector<vtkIdType> MovedIds; // recorded only when something can block a move
  std::vector<T> MovedOld;
};
}

//------------------------------------------------------------------------------
vtkChainMailLattice::vtkChainMailLattice() = default;
vtkChainMailLattice::~vtkChainMailLattice() = default;

//------------------------------------------------------------------------------
bool vtkChainMailLattice::IsInitialized() const
{
  return this->Internals != nullptr;
}

vtkIdType vtkChainMailLattice::GetNumberOfElements() const
{
  return static_cast<vtkIdType>(this->Dimensions[0]) * this->Dimensions[1] * this->Dimensions[2];
}

vtkIdType vtkChainMailLattice::ElementId(int i, int j, int k) const
{
  return i + this->Dimensions[0] * (j + static_cast<vtkIdType>(this->Dimensions[1]) * k);
}

vtkPoints* vtkChainMailLattice::GetPoints()
{
  return this->Internals ? this->Internals->State.Get() : nullptr;
}

vtkPoints* vtkChainMailLattice::GetRestPoints()
{
  return this->Internals ? this->Internals->Rest.Get() : nullptr;
}

//------------------------------------------------------------------------------
bool vtkChainMailLattice::Initialize(const int dims[3], vtkPoints* rest)
{
  this->LastError.clear();
  this->ReleaseState();

  std::ostringstream err;
  if (!rest || dims[0] < 1 || dims[1] < 1 || dims[2] < 1)
  {
    this->LastError = "the grid has no points";
    return false;
  }
  const vtkIdType n = static_cast<vtkIdType>(dims[0]) * dims[1] * dims[2];
  if (rest->GetNumberOfPoints() != n)
  {
    err << "the grid has " << rest->GetNumberOfPoints() << " points, its dimensions "
        << dims[0] << "x" << dims[1] << "x" << dims[2] << " need " << n;
    this->LastError = err.str();
    return false;
  }
  if (n < 2)
  {
    this->LastError = "the grid has fewer than 2 points: nothing to link";
    return false;
  }

  // Keep float and double points as they are (no copy); convert anything else to double.
  vtkSmartPointer<vtkPoints> restPoints = rest;
  const int type = rest->GetDataType();
  if (type != VTK_FLOAT && type != VTK_DOUBLE)
  {
    restPoints = vtkSmartPointer<vtkPoints>::New();
    restPoints->SetDataTypeToDouble();
    restPoints->DeepCopy(rest);
  }
  vtkDataArray* restData = restPoints->GetData();
  for (vtkIdType id = 0; id < n; ++id)
  {
    double x[3];
    restData->GetTuple(id, x);
    if (!std::isfinite(x[0]) || !std::isfinite(x[1]) || !std::isfinite(x[2]))
    {
      err << "point " << id << " has a non-finite coordinate (" << x[0] << ", " << x[1] << ", "
          << x[2] << ")";
      this->LastError = err.str();
      return false;
    }
  }

  // Rest length per axis: the mean along-axis extent of its links.
  const vtkIdType stride[3] = { 1, dims[0], static_cast<vtkIdType>(dims[0]) * dims[1] };
  double restLength[3] = { 0, 0, 0 };
  for (int a = 0; a < 3; ++a)
  {
    if (dims[a] < 2)
    {
      continue;
    }
    double sum = 0.0;
    vtkIdType count = 0;
    for (vtkIdType id = 0; id < n; ++id)
    {
      if ((id / stride[a]) % dims[a] + 1 < dims[a])
      {
        sum += restData->GetComponent(id + stride[a], a) - restData->GetComponent(id, a);
        ++count;
      }
    }
    restLength[a] = sum / count;
    if (!(restLength[a] > 0.0))
    {
      err << "links along lattice axis " << AxisName[a] << " do not point along +"
          << static_cast<char>('x' + a) << " (mean extent " << restLength[a]
          << "); ChainMail needs lattice axes i, j, k along +x, +y, +z";
      this->LastError = err.str();
      return false;
    }
  }

  vtkSmartPointer<vtkDataArray> state;
  state.TakeReference(restData->NewInstance());
  state->DeepCopy(restData);
  std::unique_ptr<vtkInternals> internals;
  if (restPoints->GetDataType() == VTK_FLOAT)
  {
    internals.reset(new KernelT<float>(dims, restPoints, state));
  }
  else
  {
    internals.reset(new KernelT<double>(dims, restPoints, state));
  }

  const LinkBox box = MakeLinkBox(this->Compression, this->Stretch, this->Shear, restLength);
  const Violation v = internals->MaxViolation(box, restLength);
  // Rounding of the rest coordinates alone must not count as a violation.
  const double tolerance = 1e-6 + 8.0 * (type == VTK_FLOAT ? 1.2e-7 : 2.3e-16) *
      restPoints->GetData()->GetMaxNorm() /
      std::max({ restLength[0], restLength[1], restLength[2] });
  if (v.Amount > tolerance)
  {
    const int i = static_cast<int>(v.Element % dims[0]);
    const int j = static_cast<int>((v.Element / dims[0]) % dims[1]);
    const int k = static_cast<int>(v.Element / stride[2]);
    err << "the rest shape violates the limits: the link from element (" << i << "," << j << ","
        << k << ") along " << AxisName[v.Axis] << " is off by " << v.Amount
        << " of its rest length";
    this->LastError = err.str();
    return false;
  }
  internals->SetLinkBox(box);

  std::copy_n(dims, 3, this->Dimensions);
  std::copy_n(restLength, 3, this->RestLength);
  this->Internals = std::move(internals);
  return true;
}

//------------------------------------------------------------------------------
bool vtkChainMailLattice::SetLimits(
  const double compression[3], const double stretch[3], const double shear[3])
{
  this->LastError.clear();
  if (!ValidLimits(compression, stretch, shear, this->LastError))
  {
    return false;
  }
  if (this->Internals)
  {
    const LinkBox box = MakeLinkBox(compression, stretch, shear, this->RestLength);
    const Violation v = this->Internals->MaxViolation(box, this->RestLength);
    if (v.Amount > 1e-5)
    {
      std::ostringstream err;
      err << "the current shape violates the new limits by " << v.Amount
          << " of a rest length (Reset() first)";
      this->LastError = err.str();
      return false;
    }
    this->Internals->SetLinkBox(box);
  }
  std::copy_n(compression, 3, this->Compression);
  std::copy_n(stretch, 3, this->Stretch);
  std::copy_n(shear, 3, this->Shear);
  this->Modified();
  return true;
}

void vtkChainMailLattice::GetLimits(double compression[3], double stretch[3], double shear[3]) const
{
  std::copy_n(this->Compression, 3, compression);
  std::copy_n(this->Stretch, 3, stretch);
  std::copy_n(this->Shear, 3, shear);
}

double vtkChainMailLattice::GetMaxLimitViolation() const
{
  if (!this->Internals)
  {
    return 0.0;
  }
  const LinkBox box = MakeLinkBox(this->Compression, this->Stretch, this->Shear, this->RestLength);
  return std::max(0.0, this->Internals->MaxViolation(box, this->RestLength).Amount);
}

//------------------------------------------------------------------------------
bool vtkChainMailLattice::SetPinned(vtkDataArray* mask)
{
  this->LastError.clear();
  if (!this->Internals)
  {
    this->LastError = "the lattice is not initialized";
    return false;
  }
  vtkInternals& in = *this->Internals;
  if (!mask)
  {
    in.Pinned.clear();
    in.NumberOfPinned = 0;
    this->Modified();
    return true;
  }
  const vtkIdType n = this->GetNumberOfElements();
  if (mask->GetNumberOfTuples() != n || mask->GetNumberOfComponents() != 1)
  {
    std::ostringstream err;
    err << "the pinned mask has " << mask->GetNumberOfTuples() << " tuples of "
        << mask->GetNumberOfComponents() << " components; it needs " << n << " of 1";
    this->LastError = err.str();
    return false;
  }
  in.Pinned.assign(n, 0);
  in.NumberOfPinned = 0;
  for (vtkIdType id = 0; id < n; ++id)
  {
    if (mask->GetComponent(id, 0) != 0.0)
    {
      in.Pinned[id] = 1;
      ++in.NumberOfPinned;
    }
  }
  if (in.NumberOfPinned == 0)
  {
    in.Pinned.clear();
  }
  else
  {
    in.ReserveMovedList();
  }
  this->Modified();
  return true;
}

bool vtkChainMailLattice::IsPinned(vtkIdType id) const
{
  return this->Internals && !this->Internals->Pinned.empty() && this->Internals->Pinned[id];
}

vtkIdType vtkChainMailLattice::GetNumberOfPinned() const
{
  return this->Internals ? this->Internals->NumberOfPinned : 0;
}

//------------------------------------------------------------------------------
double vtkChainMailLattice::Move(int i, int j, int k, const double target[3])
{
  this->LastError.clear();
  this->LastMovedCount = 0;
  this->LastAttemptCount = 0;
  if (!this->Internals)
  {
    this->LastError = "the lattice is not initialized";
    return -1.0;
  }
  const int* d = this->Dimensions;
  if (i < 0 || j < 0 || k < 0 || i >= d[0] || j >= d[1] || k >= d[2])
  {
    std::ostringstream err;
    err << "element (" << i << "," << j << "," << k << ") is outside the lattice " << d[0] << "x"
        << d[1] << "x" << d[2];
    this->LastError = err.str();
    return -1.0;
  }
  if (!std::isfinite(target[0]) || !std::isfinite(target[1]) || !std::isfinite(target[2]))
  {
    this->LastError = "the target is not finite";
    return -1.0;
  }

  vtkInternals& in = *this->Internals;
  const bool checked = in.NumberOfPinned > 0;
  double fraction = 1.0;
  ++this->LastAttemptCount;
  if (!in.Propagate(i, j, k, target, checked))
  {
    // Blocked: bisect the step toward the target, undoing each trial from the moved list.
    in.Restore();
    double start[3], step[3], trial[3];
    in.GetPosition(this->ElementId(i, j, k), start);
    for (int c = 0; c < 3; ++c)
    {
      step[c] = target[c] - start[c];
    }
    double lo = 0.0, hi = 1.0;
    while (hi - lo > FractionTolerance)
    {
      const double mid = 0.5 * (lo + hi);
      for (int c = 0; c < 3; ++c)
      {
        trial[c] = start[c] + mid * step[c];
      }
      ++this->LastAttemptCount;
      (in.Propagate(i, j, k, trial, true) ? lo : hi) = mid;
      in.Restore();
    }
    fraction = lo;
    if (lo > 0.0)
    {
      for (int c = 0; c < 3; ++c)
      {
        trial[c] = start[c] + lo * step[c];
      }
      ++this->LastAttemptCount;
      in.Propagate(i, j, k, trial, true);
    }
  }
  this->LastMovedCount = in.Moved;
  if (in.Moved > 0)
  {
    in.DirtyBox.Add(in.AttemptBox);
    in.State->Modified();
    this->Modified();
  }
  return fraction;
}

void vtkChainMailLattice::ReleaseState()
{
  this->Internals.reset();
  std::fill_n(this->Dimensions, 3, 0);
  std::fill_n(this->RestLength, 3, 0.0);
  this->LastMovedCount = 0;
  this->Modified();
}

void vtkChainMailLattice::Reset()
{
  if (this->Internals)
  {
    this->Internals->Reset();
    this->Internals->State->Modified();
    this->Modified();
  }
}

//------------------------------------------------------------------------------
void vtkChainMailLattice::UpdateDisplacement(vtkDataArray* displacement, bool full)
{
  if (!this->Internals || !displacement)
  {
    return;
  }
  vtkInternals& in = *this->Internals;
  if (displacement->GetDataType() != in.State->GetDataType() ||
    displacement->GetNumberOfComponents() != 3 ||
    displacement->GetNumberOfTuples() != this->GetNumberOfElements())
  {
    vtkErrorMacro("UpdateDisplacement needs a 3-component array of the points' type with one "
                  "tuple per element.");
    return;
  }
  if (full)
  {
    in.DirtyBox = Box3{ { 0, 0, 0 },
      { this->Dimensions[0] - 1, this->Dimensions[1] - 1, this->Dimensions[2] - 1 } };
  }
  if (!in.DirtyBox.IsEmpty())
  {
    in.WriteDisplacement(displacement, in.DirtyBox);
    displacement->Modified();
  }
  in.DirtyBox.SetEmpty();
}

//------------------------------------------------------------------------------
void vtkChainMailLattice::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Dimensions: " << this->Dimensions[0] << " " << this->Dimensions[1] << " "
     << this->Dimensions[2] << "\n";
  os << indent << "RestLength: " << this->RestLength[0] << " " << this->RestLength[1] << " "
     << this->RestLength[2] << "\n";
  os << indent << "Compression: " << this->Compression[0] << " " << this->Compression[1] << " "
     << this->Compression[2] << "\n";
  os << indent << "Stretch: " << this->Stretch[0] << " " << this->Stretch[1] << " "
     << this->Stretch[2] << "\n";
  os << indent << "Shear: " << this->Shear[0] << " " << this->Shear[1] << " " << this->Shear[2]
     << "\n";
  os << indent << "NumberOfPinned: " << this->GetNumberOfPinned() << "\n";
  os << indent << "LastMovedCount: " << this->LastMovedCount << "\n";
}
