set(classes
  vtkChainMailFilter
  vtkChainMailLattice
  vtkChainMailTissueTable)

set(sources
  vtkChainMailLatticeCollision.cxx
  vtkChainMailLatticePropagation.cxx
  vtkChainMailLatticeRelaxation.cxx
  vtkChainMailLatticeRelaxationAVX.cxx)
set(private_headers
  vtkChainMailLatticeInternals.h
  vtkChainMailLatticeRelaxationAVX.h)
# The 8-lane relaxation kernel, called only where the CPU has AVX (checked at run time).
set_source_files_properties(vtkChainMailLatticeRelaxationAVX.cxx PROPERTIES COMPILE_OPTIONS -mavx)

vtk_module_add_module(ChainMail::Deformation
  CLASSES ${classes}
  SOURCES ${sources}
  PRIVATE_HEADERS ${private_headers})
vtk_module_compile_options(ChainMail::Deformation PRIVATE ${CHAINMAIL_WARNING_FLAGS})
