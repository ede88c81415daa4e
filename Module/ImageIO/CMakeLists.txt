# ITK stays private to this module: no public header includes it, and the IO factories are
# registered here (ITK_USE_FILE) so that readers find NRRD, MetaImage, NIfTI and GDCM.
set(chainmail_itk_components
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
  ITKSmoothing)
find_package(ITK 5.2 REQUIRED COMPONENTS ${chainmail_itk_components})
# The installed package links ITK privately; ChainMailConfig.cmake finds the same components.
set_property(GLOBAL PROPERTY CHAINMAIL_ITK_COMPONENTS "${chainmail_itk_components}")
include(${ITK_USE_FILE})

set(classes
  vtkChainMailDeformedImage
  vtkChainMailImageToGrid
  vtkChainMailScanReader
  vtkChainMailScanSegmentation
  vtkChainMailScanWriter)

set(sources
  vtkChainMailImageIOPipeline.cxx
  vtkChainMailScanChecks.cxx
  vtkChainMailScanITK.cxx)
set(private_headers
  vtkChainMailImageIOPipeline.h
  vtkChainMailScanChecks.h
  vtkChainMailScanITK.h)

vtk_module_add_module(ChainMail::ImageIO
  CLASSES ${classes}
  SOURCES ${sources}
  PRIVATE_HEADERS ${private_headers})
vtk_module_compile_options(ChainMail::ImageIO PRIVATE ${CHAINMAIL_WARNING_FLAGS})
# zlib: the truncation check of .nii.gz files reads their header and counts their bytes.
find_package(ZLIB REQUIRED)
vtk_module_link(ChainMail::ImageIO PRIVATE ${ITK_LIBRARIES} ZLIB::ZLIB)
