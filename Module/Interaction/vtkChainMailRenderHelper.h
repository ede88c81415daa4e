/**
 * @class   vtkChainMailRenderHelper
 * @brief   the actor, mapper, colours and colour bar that show a ChainMail object
 *
 * Wires a vtkChainMailGeometryFilter (the render mode) to a mapper and an actor, and
 * colours them:
 *
 * - Solid: the actor's colour.
 * - ElementColor: a 3-component "Color" point array (ColorArrayName) as direct colours
 *   (unsigned char 0-255 or floating point 0-1); without one, as Tissue.
 * - Tissue: the label array through a lookup table of the tissue table's colours (entry i is
 *   label i, so every label keeps its colour whatever labels the object holds); without a
 *   table, a fixed qualitative palette.
 * - DisplacementMagnitude: |Displacement| through a blue-to-red table over
 *   [0, DisplacementRange], with a vtkScalarBarActor (GetScalarBar) that AddToRenderer adds.
 *   A fixed range keeps the colours of a sequence of frames comparable.
 *
 * Points are drawn as squares of PointSize pixels and links as lines, unlit; surfaces are
 * lit with the geometry's point normals. Call Update() after changing a mode; the pipeline
 * itself follows the moves.
 */

#ifndef vtkChainMailRenderHelper_h
#define vtkChainMailRenderHelper_h

#include "ChainMailInteractionModule.h" // For export macro
#include "vtkNew.h"                     // For vtkNew members
#include "vtkObject.h"

#include <string> // For std::string

class vtkActor;
class vtkAlgorithmOutput;
class vtkChainMailGeometryFilter;
class vtkChainMailTissueTable;
class vtkLookupTable;
class vtkPolyDataMapper;
class vtkRenderer;
class vtkScalarBarActor;

class CHAINMAILINTERACTION_EXPORT vtkChainMailRenderHelper : public vtkObject
{
public:
  static vtkChainMailRenderHelper* New();
  vtkTypeMacro(vtkChainMailRenderHelper, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum ColorModes
  {
    Solid = 0,
    ElementColor,
    Tissue,
    DisplacementMagnitude
  };

  /** The ChainMail object: usually a vtkChainMailFilter's output port. */
  void SetInputConnection(vtkAlgorithmOutput* port);

  ///@{
  /** Render mode, forwarded to the geometry filter (vtkChainMailGeometryFilter::Modes). */
  void SetMode(int mode);
  int GetMode();
  ///@}

  ///@{
  /** How to colour (default ElementColor). */
  vtkSetClampMacro(ColorMode, int, Solid, DisplacementMagnitude);
  vtkGetMacro(ColorMode, int);
  ///@}

  ///@{
  /** Tissue colours for Tissue (and ElementColor without a colour array). */
  void SetTissueTable(vtkChainMailTissueTable* table);
  vtkGetObjectMacro(TissueTable, vtkChainMailTissueTable);
  ///@}

  ///@{
  /** Point arrays used for colouring (defaults "Label" and "Color"). */
  vtkSetStringMacro(LabelArrayName);
  vtkGetStringMacro(LabelArrayName);
  vtkSetStringMacro(ColorArrayName);
  vtkGetStringMacro(ColorArrayName);
  ///@}

  ///@{
  /** Upper end of the displacement colour scale, in world units (default 1). */
  vtkSetMacro(DisplacementRange, double);
  vtkGetMacro(DisplacementRange, double);
  ///@}

  ///@{
  /** Size of points (pixels, default 4) and width of links (default 1). */
  vtkSetMacro(PointSize, double);
  vtkGetMacro(PointSize, double);
  vtkSetMacro(LineWidth, double);
  vtkGetMacro(LineWidth, double);
  ///@}

  /** Configure mapper, actor and colours for the current modes. */
  void Update();

  /** Add the actor (and the colour bar in DisplacementMagnitude mode) to `renderer`. */
  void AddToRenderer(vtkRenderer* renderer);

  vtkChainMailGeometryFilter* GetGeometryFilter() { return this->Geometry; }
  vtkPolyDataMapper* GetMapper() { return this->Mapper; }
  vtkActor* GetActor() { return this->Actor; }
  vtkLookupTable* GetLookupTable() { return this->LookupTable; }
  vtkScalarBarActor* GetScalarBar() { return this->ScalarBar; }

protected:
  vtkChainMailRenderHelper();
  ~vtkChainMailRenderHelper() override;

  void BuildTissueTable();

  int ColorMode = ElementColor;
  vtkChainMailTissueTable* TissueTable = nullptr;
  char* LabelArrayName = nullptr;
  char* ColorArrayName = nullptr;
  double DisplacementRange = 1.0;
  double PointSize = 4.0;
  double LineWidth = 1.0;

  vtkNew<vtkChainMailGeometryFilter> Geometry;
  vtkNew<vtkPolyDataMapper> Mapper;
  vtkNew<vtkActor> Actor;
  vtkNew<vtkLookupTable> LookupTable;
  vtkNew<vtkScalarBarActor> ScalarBar;

private:
  vtkChainMailRenderHelper(const vtkChainMailRenderHelper&) = delete;
  void operator=(const vtkChainMailRenderHelper&) = delete;
};

#endif
