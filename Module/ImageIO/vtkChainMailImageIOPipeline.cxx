#include "vtkChainMailImageIOPipeline.h"

#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationDoubleVectorKey.h"
#include "vtkInformationIntegerVectorKey.h"
#include "vtkInformationVector.h"
#include "vtkStreamingDemandDrivenPipeline.h"

namespace vtkChainMailImageIOPipeline
{
void RequestWholeInputs(vtkInformationVector** inputVector, int ports)
{
  for (int port = 0; port < ports; ++port)
  {
    if (vtkInformation* info = inputVector[port]->GetInformationObject(0))
    {
      int whole[6];
      info->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), whole);
      info->Set(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(), whole, 6);
      info->Set(vtkStreamingDemandDrivenPipeline::EXACT_EXTENT(), 1);
    }
  }
}

vtkSmartPointer<vtkImageData> ZeroBased(vtkImageData* image)
{
  int extent[6];
  image->GetExtent(extent);
  if (extent[0] == 0 && extent[2] == 0 && extent[4] == 0)
  {
    return image;
  }
  double origin[3];
  image->TransformIndexToPhysicalPoint(extent[0], extent[2], extent[4], origin);
  auto shifted = vtkSmartPointer<vtkImageData>::New();
  shifted->ShallowCopy(image);
  shifted->SetExtent(0, extent[1] - extent[0], 0, extent[3] - extent[2], 0, extent[5] - extent[4]);
  shifted->SetOrigin(origin);
  return shifted;
}

void ZeroBasedInformation(vtkInformation* info)
{
  int extent[6];
  double spacing[3] = { 1, 1, 1 }, origin[3] = { 0, 0, 0 };
  double direction[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
  info->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent);
  if (extent[0] == 0 && extent[2] == 0 && extent[4] == 0)
  {
    return;
  }
  if (info->Has(vtkDataObject::SPACING()))
  {
    info->Get(vtkDataObject::SPACING(), spacing);
  }
  if (info->Has(vtkDataObject::ORIGIN()))
  {
    info->Get(vtkDataObject::ORIGIN(), origin);
  }
  if (info->Has(vtkDataObject::DIRECTION()))
  {
    info->Get(vtkDataObject::DIRECTION(), direction);
  }
  for (int r = 0; r < 3; ++r)
  {
    for (int a = 0; a < 3; ++a)
    {
      origin[r] += direction[3 * r + a] * spacing[a] * extent[2 * a];
    }
  }
  const int zero[6] = { 0, extent[1] - extent[0], 0, extent[3] - extent[2], 0,
    extent[5] - extent[4] };
  info->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), zero, 6);
  info->Set(vtkDataObject::ORIGIN(), origin, 3);
}
}
