set(classes
  vtkChainMailGeometryFilter
  vtkChainMailGrabRepresentation
  vtkChainMailGrabWidget
  vtkChainMailRenderHelper)

vtk_module_add_module(ChainMail::Interaction
  CLASSES ${classes})
vtk_module_compile_options(ChainMail::Interaction PRIVATE ${CHAINMAIL_WARNING_FLAGS})
