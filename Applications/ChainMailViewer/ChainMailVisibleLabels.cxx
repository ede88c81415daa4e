#include "ChainMailVisibleLabels.h"

#include "vtkChainMailFilter.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkStringArray.h"
#include "vtkStructuredGrid.h"
#include "vtkUnsignedCharArray.h"

#include <algorithm>

vtkStandardNewMacro(ChainMailVisibleLabels);

void ChainMailVisibleLabels::SetHiddenLabels(const std::set<int>& labels)
{
  if (labels != this->Hidden)
  {
    this->Hidden = labels;
    this->BuiltCount = -1;
    this->Modified();
  }
}

int ChainMailVisibleLabels::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkStructuredGrid* input = vtkStructuredGrid::GetData(inputVector[0]);
  vtkStructuredGrid* output = vtkStructuredGrid::GetData(outputVector);
  if (!input || !output)
  {
    return 0;
  }
  output->ShallowCopy(input);
  vtkDataArray* labels = input->GetPointData()->GetArray("Label");
  vtkDataArray* mask = input->GetPointData()->GetArray("Mask");
  const vtkIdType n = input->GetNumberOfPoints();
  const vtkMTimeType time = std::max(labels ? labels->GetMTime() : 0, mask ? mask->GetMTime() : 0);
  if (!this->Visible || labels != this->BuiltLabels || mask != this->BuiltMask ||
    time != this->BuiltTime || n != this->BuiltCount)
  {
    this->Visible = vtkSmartPointer<vtkUnsignedCharArray>::New();
    this->Visible->SetName("Visible");
    this->Visible->SetNumberOfValues(n);
    unsigned char* v = this->Visible->GetPointer(0);
    for (vtkIdType p = 0; p < n; ++p)
    {
      const int label = labels ? static_cast<int>(labels->GetTuple1(p)) : 1;
      const bool on =
        (!mask || mask->GetTuple1(p) != 0) && label != 0 && !this->Hidden.count(label);
      v[p] = on ? 1 : 0;
    }
    this->BuiltLabels = labels;
    this->BuiltMask = mask;
    this->BuiltTime = time;
    this->BuiltCount = n;
  }
  output->GetPointData()->AddArray(this->Visible);
  // vtkChainMailGeometryFilter takes its existence arrays from these field data names over its
  // own settings: name "Visible" there, else every element of the object is drawn.
  vtkNew<vtkStringArray> names;
  names->SetName(vtkChainMailFilter::GetArrayNamesFieldName());
  names->InsertNextValue("Visible");
  names->InsertNextValue("");
  output->GetFieldData()->AddArray(names);
  return 1;
}
