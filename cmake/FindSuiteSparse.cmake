# SPDX-License-Identifier: Apache-2.0
# FindSuiteSparse: UMFPACK from SuiteSparse (Debian 12's libsuitesparse-dev 5.12 ships no CMake
# config). Defines SuiteSparse_FOUND, SuiteSparse_VERSION and the imported target
# SuiteSparse::UMFPACK (with AMD and SuiteSparse_config as its dependencies).
find_path(SuiteSparse_INCLUDE_DIR NAMES umfpack.h SuiteSparse_config.h
          PATH_SUFFIXES suitesparse)
find_library(SuiteSparse_UMFPACK_LIBRARY NAMES umfpack)
find_library(SuiteSparse_AMD_LIBRARY NAMES amd)
find_library(SuiteSparse_CONFIG_LIBRARY NAMES suitesparseconfig)

if(SuiteSparse_INCLUDE_DIR AND EXISTS "${SuiteSparse_INCLUDE_DIR}/SuiteSparse_config.h")
  file(STRINGS "${SuiteSparse_INCLUDE_DIR}/SuiteSparse_config.h" _ss_version
       REGEX "^#define SUITESPARSE_(MAIN|SUB)_VERSION[ \t]+[0-9]+")
  string(REGEX REPLACE ".*MAIN_VERSION[ \t]+([0-9]+).*" "\\1" _ss_major "${_ss_version}")
  string(REGEX REPLACE ".*SUB_VERSION[ \t]+([0-9]+).*" "\\1" _ss_minor "${_ss_version}")
  set(SuiteSparse_VERSION "${_ss_major}.${_ss_minor}")
endif()

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(SuiteSparse
  REQUIRED_VARS SuiteSparse_UMFPACK_LIBRARY SuiteSparse_AMD_LIBRARY SuiteSparse_CONFIG_LIBRARY
                SuiteSparse_INCLUDE_DIR
  VERSION_VAR SuiteSparse_VERSION)

if(SuiteSparse_FOUND AND NOT TARGET SuiteSparse::UMFPACK)
  add_library(SuiteSparse::UMFPACK UNKNOWN IMPORTED)
  set_target_properties(SuiteSparse::UMFPACK PROPERTIES
    IMPORTED_LOCATION "${SuiteSparse_UMFPACK_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${SuiteSparse_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${SuiteSparse_AMD_LIBRARY};${SuiteSparse_CONFIG_LIBRARY}")
endif()
mark_as_advanced(SuiteSparse_INCLUDE_DIR SuiteSparse_UMFPACK_LIBRARY SuiteSparse_AMD_LIBRARY
                 SuiteSparse_CONFIG_LIBRARY)
