#include "vtkChainMailRenderHelper.h"

#include "vtkActor.h"
#include "vtkAlgorithmOutput.h"
#include "vtkChainMailGeometryFilter.h"
#include "vtkChainMailTissueTable.h"
#include "vtkDataArray.h"
#include "vtkLookupTable.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkPolyDataMapper.h"
#include "vtkProperty.h"
#include "vtkRenderer.h"
#include "vtkScalarBarActor.h"
#include "vtkTextProperty.h"

#include <algorithm>

vtkStandardNewMacro(vtkChainMailRenderHelper);
vtkCxxSetObjectMacro(vtkChainMailRenderHelper, TissueTable, vtkChainMailTissueTable);

//------------------------------------------------------------------------------
vtkChainMailRenderHelper::vtkChainMailRenderHelper()
{
  this->SetLabelArrayName("Label");
  this->SetColorArrayName("Color");
  this->Mapper->SetInputConnection(this->Geometry->GetOutputPort());
  this->Actor->SetMapper(this->Mapper);
  this->Actor->GetProperty()->SetColor(0.85, 0.75, 0.65);
  this->ScalarBar->SetLookupTable(this->LookupTable);
  this->ScalarBar->SetTitle("|Displacement|");
  this->ScalarBar->SetNumberOfLabels(3);
  this->ScalarBar->SetMaximumWidthInPixels(60);
  this->ScalarBar->SetPosition(0.84, 0.1);
  this->ScalarBar->SetWidth(0.14);
  this->ScalarBar->SetHeight(0.8);
  this->ScalarBar->GetTitleTextProperty()->SetFontSize(12);
  this->ScalarBar->GetLabelTextProperty()->SetFontSize(10);
}

vtkChainMailRenderHelper::~vtkChainMailRenderHelper()
{
  this->SetTissueTable(nullptr);
  this->SetLabelArrayName(nullptr);
  this->SetColorArrayName(nullptr);
}

void vtkChainMailRenderHelper::SetInputConnection(vtkAlgorithmOutput* port)
{
  this->Geometry->SetInputConnection(port);
  this->Modified();
}

void vtkChainMailRenderHelper::SetMode(int mode)
{
  this->Geometry->SetMode(mode);
  this->Modified();
}

int vtkChainMailRenderHelper::GetMode()
{
  return this->Geometry->GetMode();
}

//------------------------------------------------------------------------------
void vtkChainMailRenderHelper::BuildTissueTable()
{
  // Entry i is label i over [-0.5, max + 0.5], so each label maps to its own entry.
  int maxLabel = 1;
  const int count = this->TissueTable ? this->TissueTable->GetNumberOfTissues() : 0;
  for (int t = 0; t < count; ++t)
  {
    maxLabel = std::max(maxLabel, this->TissueTable->GetTissue(t).Label);
  }
  if (!this->TissueTable)
  {
    maxLabel = 8;
  }
  // Without a table: a qualitative palette (ColorBrewer Set2).
  static const double palette[8][3] = { { 0.4, 0.76, 0.65 }, { 0.99, 0.55, 0.38 },
    { 0.55, 0.63, 0.8 }, { 0.91, 0.54, 0.76 }, { 0.65, 0.85, 0.33 }, { 1.0, 0.85, 0.18 },
    { 0.9, 0.77, 0.58 }, { 0.7, 0.7, 0.7 } };
  this->LookupTable->SetVectorModeToComponent();
  this->LookupTable->SetNumberOfTableValues(maxLabel + 1);
  this->LookupTable->SetTableRange(-0.5, maxLabel + 0.5);
  for (int label = 0; label <= maxLabel; ++label)
  {
    const double* c = palette[(label + 7) % 8];
    this->LookupTable->SetTableValue(label, c[0], c[1], c[2], 1.0);
  }
  for (int t = 0; t < count; ++t)
  {
    const vtkChainMailTissueTable::Tissue& tissue = this->TissueTable->GetTissue(t);
    this->LookupTable->SetTableValue(
      tissue.Label, tissue.Color[0], tissue.Color[1], tissue.Color[2], 1.0);
  }
}

void vtkChainMailRenderHelper::Update()
{
  const int mode = this->Geometry->GetMode();
  vtkProperty* property = this->Actor->GetProperty();
  const bool points =
    mode == vtkChainMailGeometryFilter::Points || mode == vtkChainMailGeometryFilter::SurfacePoints;
  const bool lines = mode == vtkChainMailGeometryFilter::Links;
  property->SetPointSize(this->PointSize);
  property->SetLineWidth(this->LineWidth);
  property->SetLighting(!points && !lines);
  property->SetRepresentationToSurface();
  // The colour bar is in the renderer from AddToRenderer on; it shows when it means something.
  this->ScalarBar->SetVisibility(this->ColorMode == DisplacementMagnitude);

  // The surface carries "Displacement" only to be coloured by it (a read per moved point).
  this->Geometry->SetPassDisplacement(this->ColorMode == DisplacementMagnitude);
  this->Geometry->Update();
  vtkPointData* pd = this->Geometry->GetOutput()->GetPointData();
  int colorMode = this->ColorMode;
  vtkDataArray* colors = this->ColorArrayName ? pd->GetArray(this->ColorArrayName) : nullptr;
  if (colorMode == ElementColor && (!colors || colors->GetNumberOfComponents() != 3))
  {
    colorMode = Tissue;
  }
  if (colorMode == Tissue && !(this->LabelArrayName && pd->GetArray(this->LabelArrayName)))
  {
    colorMode = Solid;
  }

  this->Mapper->SetLookupTable(this->LookupTable);
  this->Mapper->UseLookupTableScalarRangeOn();
  this->Mapper->SetScalarModeToUsePointFieldData();
  this->Mapper->InterpolateScalarsBeforeMappingOff();
  switch (colorMode)
  {
    case ElementColor:
      this->Mapper->ScalarVisibilityOn();
      this->Mapper->SetColorModeToDirectScalars();
      this->Mapper->SelectColorArray(this->ColorArrayName);
      break;
    case Tissue:
      this->BuildTissueTable();
      this->Mapper->ScalarVisibilityOn();
      this->Mapper->SetColorModeToMapScalars();
      this->Mapper->SelectColorArray(this->LabelArrayName);
      this->Mapper->SetArrayComponent(0);
      break;
    case DisplacementMagnitude:
      this->LookupTable->SetNumberOfTableValues(256);
      this->LookupTable->SetHueRange(0.667, 0.0);
      this->LookupTable->SetSaturationRange(1.0, 1.0);
      this->LookupTable->SetValueRange(1.0, 1.0);
      this->LookupTable->SetTableRange(0.0, std::max(this->DisplacementRange, 1e-12));
      this->LookupTable->ForceBuild();
      this->LookupTable->SetVectorModeToMagnitude();
      this->Mapper->ScalarVisibilityOn();
      this->Mapper->SetColorModeToMapScalars();
      this->Mapper->SelectColorArray("Displacement");
      // -1: map the vector through the table's vector mode, its magnitude.
      this->Mapper->SetArrayComponent(-1);
      this->Mapper->InterpolateScalarsBeforeMappingOn();
      break;
    default:
      this->Mapper->ScalarVisibilityOff();
      break;
  }
  this->ScalarBar->SetVisibility(colorMode == DisplacementMagnitude);
}

void vtkChainMailRenderHelper::AddToRenderer(vtkRenderer* renderer)
{
  if (!renderer)
  {
    return;
  }
  this->Update();
  renderer->AddActor(this->Actor);
  renderer->AddViewProp(this->ScalarBar); // visible in DisplacementMagnitude mode only
}

//------------------------------------------------------------------------------
void vtkChainMailRenderHelper::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Mode: " << vtkChainMailGeometryFilter::GetModeAsString(this->GetMode()) << "\n";
  os << indent << "ColorMode: " << this->ColorMode << "\n";
  os << indent << "TissueTable: " << this->TissueTable << "\n";
  os << indent << "LabelArrayName: " << (this->LabelArrayName ? this->LabelArrayName : "(none)")
     << "\n";
  os << indent << "ColorArrayName: " << (this->ColorArrayName ? this->ColorArrayName : "(none)")
     << "\n";
  os << indent << "DisplacementRange: " << this->DisplacementRange << "\n";
  os << indent << "PointSize: " << this->PointSize << "\n";
  os << indent << "LineWidth: " << this->LineWidth << "\n";
}
