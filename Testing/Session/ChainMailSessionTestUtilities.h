// Shared set-up of the session tests: a CT phantom written to real files, element lookup and
// bit-exact snapshots of the deformation state.
#ifndef ChainMailSessionTestUtilities_h
#define ChainMailSessionTestUtilities_h

#include "ChainMailScanPhantom.h"

#include "vtkChainMailFilter.h"
#include "vtkChainMailLattice.h"
#include "vtkChainMailSession.h"
#include "vtkDataArray.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkStructuredGrid.h"

#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

namespace chainmail_test
{
// A CT phantom (int16 HU) and its CT-preset labels, written as NIfTI in a fresh folder,
// with a copy of Data/tissues/ct.json.
struct PhantomFiles
{
  std::string Dir, Scan, Labels, Tissues;
};

inline PhantomFiles WritePhantomFiles(
  const std::string& name, const PhantomGeometry& g = PhantomGeometry())
{
  PhantomFiles f;
  f.Dir = TempDirectory(name);
  f.Scan = f.Dir + "/ct.nii.gz";
  f.Labels = f.Dir + "/labels.nii.gz";
  f.Tissues = f.Dir + "/ct.json";
  auto ct = MakeCTPhantom(g);
  WriteScan(ct, f.Scan);
  WriteScan(PhantomLabels(ct), f.Labels);
  vtkNew<vtkChainMailTissueTable> table;
  EXPECT_TRUE(table->ReadJSON(CHAINMAIL_SOURCE_DIR "/Data/tissues/ct.json"))
    << table->GetLastError();
  EXPECT_TRUE(table->WriteJSON(f.Tissues));
  return f;
}

// Scan, labels, table, build: the phantom object.
inline bool LoadPhantom(vtkChainMailSession* session, const PhantomFiles& f, int stride = 1)
{
  vtkChainMailSession::BuildSettings b;
  b.Stride[0] = b.Stride[1] = b.Stride[2] = stride;
  session->SetBuildSettings(b);
  return session->LoadScan(f.Scan) && session->LoadLabels(f.Labels) &&
    session->LoadTissueTable(f.Tissues) && session->BuildObject();
}

// The state's bytes: equal snapshots are bit-identical states.
inline std::vector<unsigned char> Snapshot(vtkChainMailSession* session)
{
  vtkDataArray* x = session->GetFilter()->GetLattice()->GetPoints()->GetData();
  const size_t n = static_cast<size_t>(x->GetNumberOfValues()) * x->GetDataTypeSize();
  std::vector<unsigned char> bytes(n);
  std::memcpy(bytes.data(), x->GetVoidPointer(0), n);
  return bytes;
}

// An element of `label` whose six neighbours are elements too, nearest to grid fraction
// (fi, fj, fk) of the grid; false when there is none.
inline bool FindElement(
  vtkChainMailSession* session, int label, double fi, double fj, double fk, int ijk[3])
{
  int dims[3];
  session->GetDimensions(dims);
  vtkDataArray* labels = session->GetRestGrid()->GetPointData()->GetArray("Label");
  vtkChainMailLattice* lattice = session->GetFilter()->GetLattice();
  const double want[3] = { fi * (dims[0] - 1), fj * (dims[1] - 1), fk * (dims[2] - 1) };
  double best = 1e300;
  bool found = false;
  for (int k = 1; k + 1 < dims[2]; ++k)
  {
    for (int j = 1; j + 1 < dims[1]; ++j)
    {
      for (int i = 1; i + 1 < dims[0]; ++i)
      {
        const vtkIdType id = lattice->ElementId(i, j, k);
        if (labels->GetComponent(id, 0) != label)
        {
          continue;
        }
        bool inside = true;
        const int d[6][3] = { { 1, 0, 0 }, { -1, 0, 0 }, { 0, 1, 0 }, { 0, -1, 0 }, { 0, 0, 1 },
          { 0, 0, -1 } };
        for (const auto& o : d)
        {
          inside = inside && lattice->IsElement(lattice->ElementId(i + o[0], j + o[1], k + o[2]));
        }
        const double dist = (i - want[0]) * (i - want[0]) + (j - want[1]) * (j - want[1]) +
          (k - want[2]) * (k - want[2]);
        if (inside && dist < best)
        {
          best = dist;
          ijk[0] = i;
          ijk[1] = j;
          ijk[2] = k;
          found = true;
        }
      }
    }
  }
  return found;
}

inline void RestPosition(vtkChainMailSession* session, const int ijk[3], double x[3])
{
  vtkChainMailLattice* lattice = session->GetFilter()->GetLattice();
  lattice->GetRestPoints()->GetPoint(lattice->ElementId(ijk[0], ijk[1], ijk[2]), x);
}

inline void Position(vtkChainMailSession* session, const int ijk[3], double x[3])
{
  vtkChainMailLattice* lattice = session->GetFilter()->GetLattice();
  lattice->GetPoints()->GetPoint(lattice->ElementId(ijk[0], ijk[1], ijk[2]), x);
}
}

#endif
