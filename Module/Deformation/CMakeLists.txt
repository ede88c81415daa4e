set(classes
  vtkChainMailFilter
  vtkChainMailLattice
  vtkChainMailTissueTable)

set(sources
  vtkChainMailLatticeCollision.cxx
  vtkChainMailLatticePropagation.cxx
  vtkChainMailLatticeRelaxation.cxx)
set(private_headers
  vtkChainMailLatticeInternals.h)

vtk_module_add_module(ChainMail::Deformation
  CLASSES ${classes}
  SOURCES ${sources}
  PRIVATE_HEADERS ${private_headers})
vtk_module_compile_options(ChainMail::Deformation PRIVATE ${CHAINMAIL_WARNING_FLAGS})
