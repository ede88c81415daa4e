set(classes
  vtkChainMailFilter
  vtkChainMailLattice
  vtkChainMailOutputFile
  vtkChainMailTissueTable)

set(sources
  vtkChainMailLatticeCollision.cxx
  vtkChainMailLatticePropagation.cxx
  vtkChainMailLatticeRelaxation.cxx
  vtkChainMailLatticeRelaxationAVX.cxx
  vtkChainMailLatticeRelaxationAVX512.cxx
  vtkChainMailLatticeState.cxx
  vtkChainMailTissueTableITKSnap.cxx)
set(private_headers
  vtkChainMailLatticeInternals.h
  vtkChainMailLatticeRelaxationAVX.h)
# The 8- and 16-lane relaxation kernels, called only where the CPU has AVX / AVX-512F
# (checked at run time).
set_source_files_properties(vtkChainMailLatticeRelaxationAVX.cxx PROPERTIES COMPILE_OPTIONS -mavx)
# -mavx512f brings FMA: no contraction, so that every kernel rounds as the SSE2 one does.
set_source_files_properties(vtkChainMailLatticeRelaxationAVX512.cxx
  PROPERTIES COMPILE_OPTIONS "-mavx512f;-ffp-contract=off")

vtk_module_add_module(ChainMail::Deformation
  CLASSES ${classes}
  SOURCES ${sources}
  PRIVATE_HEADERS ${private_headers})
vtk_module_compile_options(ChainMail::Deformation PRIVATE ${CHAINMAIL_WARNING_FLAGS})
