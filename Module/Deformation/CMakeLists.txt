set(classes
  vtkChainMailFilter
  vtkChainMailLattice)

vtk_module_add_module(ChainMail::Deformation
  CLASSES ${classes})
vtk_module_compile_options(ChainMail::Deformation PRIVATE ${CHAINMAIL_WARNING_FLAGS})
