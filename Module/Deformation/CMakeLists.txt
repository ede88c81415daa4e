set(classes
  vtkChainMailFilter
  vtkChainMailLattice
  vtkChainMailMoveList
  vtkChainMailOutputFile
  vtkChainMailTissueTable)

set(sources
  vtkChainMailLatticeCollision.cxx
  vtkChainMailLatticeCut.cxx
  vtkChainMailLatticePropagation.cxx
  vtkChainMailLatticeRelaxation.cxx
  vtkChainMailLatticeRelaxationAVX.cxx
  vtkChainMailLatticeRelaxationAVX512.cxx
  vtkChainMailLatticeRelaxationSSE2.cxx
  vtkChainMailLatticeState.cxx
  vtkChainMailTissueTableITKSnap.cxx)
set(private_headers
  vtkChainMailLatticeInternals.h
  vtkChainMailLatticeRelaxationKernels.h)

# The 8- and 16-lane relaxation kernels, called only where the CPU has AVX / AVX-512F
# (checked at run time), each in its own translation unit compiled with that instruction set.
# Without the flag (another compiler, another CPU family) the unit compiles to stubs and the
# kernels are never chosen. AVX-512F brings FMA: no contraction, so that every kernel rounds as
# the SSE2 one does.
include(CheckCXXCompilerFlag)
if (CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set(chainmail_avx_flags -mavx)
  set(chainmail_avx512_flags -mavx512f -ffp-contract=off)
elseif (MSVC)
  set(chainmail_avx_flags /arch:AVX)
  set(chainmail_avx512_flags /arch:AVX512 /fp:precise)
else ()
  set(chainmail_avx_flags)
  set(chainmail_avx512_flags)
endif ()
set(chainmail_relaxation_definitions)
if (chainmail_avx_flags)
  check_cxx_compiler_flag("${chainmail_avx_flags}" CHAINMAIL_HAVE_AVX_FLAG)
endif ()
if (chainmail_avx512_flags)
  string(REPLACE ";" " " chainmail_avx512_check "${chainmail_avx512_flags}")
  check_cxx_compiler_flag("${chainmail_avx512_check}" CHAINMAIL_HAVE_AVX512_FLAG)
endif ()
if (CHAINMAIL_HAVE_AVX_FLAG)
  set_source_files_properties(vtkChainMailLatticeRelaxationAVX.cxx
    PROPERTIES COMPILE_OPTIONS "${chainmail_avx_flags}")
  list(APPEND chainmail_relaxation_definitions CHAINMAIL_AVX_KERNEL)
  if (CHAINMAIL_HAVE_AVX512_FLAG)
    set_source_files_properties(vtkChainMailLatticeRelaxationAVX512.cxx
      PROPERTIES COMPILE_OPTIONS "${chainmail_avx512_flags}")
    list(APPEND chainmail_relaxation_definitions CHAINMAIL_AVX512_KERNEL)
  endif ()
endif ()
set_source_files_properties(vtkChainMailLatticeRelaxation.cxx
  PROPERTIES COMPILE_DEFINITIONS "${chainmail_relaxation_definitions}")

vtk_module_add_module(ChainMail::Deformation
  CLASSES ${classes}
  SOURCES ${sources}
  PRIVATE_HEADERS ${private_headers})
vtk_module_compile_options(ChainMail::Deformation PRIVATE ${CHAINMAIL_WARNING_FLAGS})
