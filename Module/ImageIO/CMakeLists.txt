# ITK stays private to this module: no public header includes it, and the IO factories are
# registered here (ITK_USE_FILE) so that readers find NRRD, MetaImage, NIfTI and GDCM.
find_package(ITK 5.2 REQUIRED COMPONENTS
  ITKCommon
  ITKIOImageBase
  ITKIONRRD
  ITKIOMeta
  ITKIONIFTI
  ITKIOGDCM
  ITKGDCM
  ITKImageFilterBase
  ITKThresholding
  ITKRegionGrowing
  ITKSmoothing
  ITKLabelMap
  ITKConnectedComponents)
include(${ITK_USE_FILE})

set(classes
  vtkChainMailDeformedImage
  vtkChainMailImageToGrid
  vtkChainMailScanReader
  vtkChainMailScanSegmentation
  vtkChainMailScanWriter)

set(sources
  vtkChainMailScanITK.cxx)
set(private_headers
  vtkChainMailScanITK.h)

vtk_module_add_module(ChainMail::ImageIO
  CLASSES ${classes}
  SOURCES ${sources}
  PRIVATE_HEADERS ${private_headers})
vtk_module_compile_options(ChainMail::ImageIO PRIVATE ${CHAINMAIL_WARNING_FLAGS})
vtk_module_link(ChainMail::ImageIO PRIVATE ${ITK_LIBRARIES})
