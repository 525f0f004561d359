# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
# yade-nsd: a plugin for YADE 2025.2.0, built out of tree against an installed YADE.
#   cmake -S . -B build -DYADE_BUILD_INFO=<dir with the YADE build's flags.make and CMakeCache.txt>
#         -DYADE_SRC=<YADE source root> -DYADE_LIBDIR=<YADE's lib/x86_64-linux-gnu/yade-2025.2.0>
# scripts/setup fills these in from the cached YADE (or from YADE_NSD_YADE_BUILD).
cmake_minimum_required(VERSION 3.18)
project(yade_nsd CXX)

set(YADE_BUILD_INFO "" CACHE PATH "directory holding the YADE build's flags.make (pkg_dem target) and CMakeCache.txt")
set(YADE_SRC "" CACHE PATH "YADE source root (its headers)")
set(YADE_LIBDIR "" CACHE PATH "YADE's installed library directory (libyade.so, py/)")
foreach(v YADE_BUILD_INFO YADE_SRC YADE_LIBDIR)
  if(NOT IS_DIRECTORY "${${v}}")
    message(FATAL_ERROR "${v}='${${v}}' is not a directory; run scripts/setup, which sets it")
  endif()
endforeach()

# The compile definitions must be exactly those of the YADE build: a missing -DYADE_REAL_BIT turns Real
# into float, EIGEN_DONT_ALIGN and YADE_OPENMP change class layouts. Read them from its flags.make.
set(_flags "${YADE_BUILD_INFO}/flags.make")
if(NOT EXISTS "${_flags}")
  set(_flags "${YADE_BUILD_INFO}/CMakeFiles/pkg_dem.dir/flags.make")
endif()
if(NOT EXISTS "${_flags}")
  message(FATAL_ERROR "no flags.make of YADE's pkg_dem target under ${YADE_BUILD_INFO}")
endif()
# Its include directories too: an optional feature brings its own (YADE_MPI: core/Scene.hpp includes <mpi.h>,
# and mpi4py's). YADE's own source and build trees are not taken (the sources are YADE_SRC; the build tree
# is gone after the install): only directories outside them that exist here.
file(STRINGS "${_flags}" _lines REGEX "^CXX_(DEFINES|FLAGS|INCLUDES) = ")
set(YADE_DEFINITIONS "")
set(YADE_INCLUDE_DIRS "")
get_filename_component(_yade_src_real "${YADE_SRC}" REALPATH)
foreach(_line IN LISTS _lines)
  string(REGEX REPLACE "^CXX_[A-Z]+ = " "" _line "${_line}")
  separate_arguments(_tokens UNIX_COMMAND "${_line}")
  foreach(_t IN LISTS _tokens)
    if(_t MATCHES "^-D" AND NOT _t MATCHES "_EXPORTS$")
      list(APPEND YADE_DEFINITIONS "${_t}")
    elseif(_t MATCHES "^-I(.+)$")
      set(_dir "${CMAKE_MATCH_1}")
      if(IS_DIRECTORY "${_dir}" AND NOT EXISTS "${_dir}/core/Scene.hpp" AND NOT EXISTS "${_dir}/CMakeCache.txt")
        list(APPEND YADE_INCLUDE_DIRS "${_dir}")
      endif()
    endif()
  endforeach()
endforeach()
list(REMOVE_DUPLICATES YADE_INCLUDE_DIRS)
foreach(_required -DYADE_REAL_BIT=64 -DYADE_OPENMP -DEIGEN_DONT_ALIGN)
  if(NOT _required IN_LIST YADE_DEFINITIONS)
    message(FATAL_ERROR "${_flags} lacks ${_required}: not the YADE build this project is pinned to")
  endif()
endforeach()
message(STATUS "YADE compile definitions (from ${_flags}): ${YADE_DEFINITIONS}")
message(STATUS "YADE include directories (from ${_flags}): ${YADE_INCLUDE_DIRS}")

find_package(Python3 3.11 EXACT REQUIRED COMPONENTS Interpreter Development NumPy)
# the Boost libraries YADE itself links (its headers instantiate serialization and logging)
find_package(Boost REQUIRED COMPONENTS python311 serialization log log_setup thread filesystem iostreams regex system date_time chrono atomic)
find_package(OpenMP REQUIRED)
find_path(EIGEN3_INCLUDE_DIR Eigen/Core PATH_SUFFIXES eigen3 REQUIRED)
# A YADE built with MPI: the plugin calls MPI itself (DepthTimeStepper.parallelMode) and must link it.
set(YADE_HAS_MPI OFF)
if("-DYADE_MPI" IN_LIST YADE_DEFINITIONS)
  find_package(MPI REQUIRED COMPONENTS CXX)
  set(YADE_HAS_MPI ON)
endif()
message(STATUS "YADE with MPI: ${YADE_HAS_MPI}")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_EXTENSIONS ON) # gnu++17, as YADE
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# Physics kernels: no YADE headers, shared by the plugin and the python test module.
add_library(nsd_kernels STATIC pkg/nsd/kernels/NSDKernels.cpp pkg/nsd/kernels/ContactSpectrum.cpp)
set_target_properties(nsd_kernels PROPERTIES POSITION_INDEPENDENT_CODE ON)
# kernels/: free of YADE; law/ and stepper/ the YADE adapters. Sources include each other by file name.
target_include_directories(nsd_kernels PUBLIC pkg/nsd/kernels ${Boost_INCLUDE_DIRS})
# -ffp-contract=off: no fused multiply-add where a build for a newer CPU would allow it, so that the threaded and
# serial sums of ContactSpectrum stay the same to the last bit
target_compile_options(nsd_kernels PRIVATE -Wall -Wextra -ffp-contract=off)
# ContactSpectrum's estimate runs on the caller's OpenMP threads (YADE's -j)
target_link_libraries(nsd_kernels PUBLIC OpenMP::OpenMP_CXX)

# The YADE plugin. YADE loads every lib*.so in its library directory; scripts/setup links this one into
# a shadow prefix. Class indices live in inline statics shared across libraries: default visibility.
add_library(yade_nsd SHARED
  pkg/nsd/law/Ip2_FrictMat_FrictMat_NSDPhys.cpp
  pkg/nsd/law/Law2_ScGeom_NSDPhys_NSD.cpp
  pkg/nsd/stepper/CellRamp.cpp
  pkg/nsd/stepper/ContactCollector.cpp
  pkg/nsd/stepper/DepthTimeStepper.cpp
  pkg/nsd/stepper/SceneEngines.cpp
  pkg/nsd/stepper/StepChange.cpp
  pkg/nsd/stepper/collision/CollisionHold.cpp
  pkg/nsd/stepper/collision/CollisionOnset.cpp
  pkg/nsd/stepper/collision/CollisionSteps.cpp
  pkg/nsd/stepper/collision/LinearPairs.cpp
  pkg/nsd/law/InputErrorRaiser.cpp
  pkg/nsd/stepper/SubdomainDistribution.cpp)
target_include_directories(yade_nsd PRIVATE pkg/nsd/law pkg/nsd/stepper pkg/nsd/stepper/collision ${YADE_SRC} ${Python3_INCLUDE_DIRS} ${Python3_NumPy_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIR} ${YADE_INCLUDE_DIRS})
target_compile_options(yade_nsd PRIVATE ${YADE_DEFINITIONS} -Wall -fopenmp)
target_link_directories(yade_nsd PRIVATE ${YADE_LIBDIR})
target_link_libraries(yade_nsd PRIVATE nsd_kernels yade pkg_common pkg_dem Boost::python311 Boost::serialization Boost::log Boost::log_setup
  Boost::thread Boost::filesystem Boost::iostreams Boost::regex Boost::system Python3::Python OpenMP::OpenMP_CXX)
if(YADE_HAS_MPI)
  target_link_libraries(yade_nsd PRIVATE MPI::MPI_CXX)
endif()
set_target_properties(yade_nsd PROPERTIES BUILD_RPATH "${YADE_LIBDIR}" INSTALL_RPATH "${YADE_LIBDIR}")
target_link_options(yade_nsd PRIVATE -Wl,--no-undefined)

# Python access to the kernels alone (fast tests of the physics without YADE).
Python3_add_library(_nsd_kernels MODULE pkg/nsd/kernels/py_kernels.cpp)
target_link_libraries(_nsd_kernels PRIVATE nsd_kernels Boost::python311)
set_target_properties(_nsd_kernels PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/python")
