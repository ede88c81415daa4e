// The 3D view's filter between the deformed grid and vtkChainMailGeometryFilter: passes the
// grid through (shallow, no copy of points) and adds "Visible", 1 for the elements to draw:
// those of the object (Label != 0, Mask != 0) whose label is not hidden (the tissue table's
// Visible flags, ChainMailObjectView::HiddenTissues). The default dataset's k-means labels
// make the air around the head a (near-free) tissue, so the object is the whole box; its
// table hides that tissue, which shows the head while the air still deforms with it. The
// output's ChainMailArrayNames field data names "Visible" as the label array, which the
// geometry filter prefers to its own setting. The array is rebuilt only when the labels, the
// mask or the hidden set change, not per move.
#ifndef ChainMailVisibleLabels_h
#define ChainMailVisibleLabels_h

#include "vtkSmartPointer.h"
#include "vtkStructuredGridAlgorithm.h"

#include <set>

class vtkDataArray;
class vtkUnsignedCharArray;

class ChainMailVisibleLabels : public vtkStructuredGridAlgorithm
{
public:
  static ChainMailVisibleLabels* New();
  vtkTypeMacro(ChainMailVisibleLabels, vtkStructuredGridAlgorithm);

  void SetHiddenLabels(const std::set<int>& labels);
  const std::set<int>& GetHiddenLabels() const { return this->Hidden; }

protected:
  ChainMailVisibleLabels() = default;
  ~ChainMailVisibleLabels() override = default;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  std::set<int> Hidden;
  vtkSmartPointer<vtkUnsignedCharArray> Visible;
  vtkDataArray* BuiltLabels = nullptr; // compared by address and time, never dereferenced
  vtkDataArray* BuiltMask = nullptr;
  vtkMTimeType BuiltTime = 0;
  vtkIdType BuiltCount = -1;

private:
  ChainMailVisibleLabels(const ChainMailVisibleLabels&) = delete;
  void operator=(const ChainMailVisibleLabels&) = delete;
};

#endif
