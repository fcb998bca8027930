# Derive the compile flags that make our class layouts match the installed YADE build.
#
# YADE's classes change layout with its feature macros (YADE_MPI changes Body and Scene,
# YADE_FEM changes Shape, YADE_OPENMP changes ForceContainer, the Eigen flags change every
# fixed-size matrix). We read the features the installed build was configured with from
# yade.config and map each one to the definitions YADE's own CMakeLists.txt adds for it.
# An unknown feature stops the configuration: guessing would silently corrupt memory.

function(yade_abi_flags YADE_PY_DIR OUT_DEFS OUT_OPTS)
  execute_process(
    COMMAND ${YADE_PYTHON} -c "import sys; sys.path.insert(0, sys.argv[1]); import yade.config as c; print('@@'); print(c.version); print(' '.join(c.features)); print(c.highPrecisionBits, c.highPrecisionDecimalPlaces)" ${YADE_PY_DIR}
    OUTPUT_VARIABLE _out RESULT_VARIABLE _rc ERROR_VARIABLE _err OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "Cannot read yade.config from ${YADE_PY_DIR} with ${YADE_PYTHON}: ${_err}\n"
                        "Install Debian's 'yade' package (scripts/setup does it).")
  endif()
  # yade.config prints a banner first: keep what follows our marker.
  string(REGEX REPLACE ".*@@\n" "" _out "${_out}")
  string(REPLACE "\n" ";" _lines "${_out}")
  list(GET _lines 0 _version)
  list(GET _lines 1 _features)
  list(GET _lines 2 _precision)
  if(NOT _version STREQUAL "${YADE_REQUIRED_VERSION}")
    message(FATAL_ERROR "The installed YADE is version '${_version}', this plugin is built for "
                        "${YADE_REQUIRED_VERSION} (Debian 12's yade package).")
  endif()
  if(NOT _precision STREQUAL "64 15")
    message(FATAL_ERROR "The installed YADE uses Real with '${_precision}' bits/digits; only the double build (yade-double) is supported.")
  endif()
  separate_arguments(_features UNIX_COMMAND "${_features}")
  list(REMOVE_DUPLICATES _features)

  # Feature -> definitions, as in YADE 2023.02a's CMakeLists.txt.
  set(_map_LOGGER "YADE_BOOST_LOG;BOOST_LOG_DYN_LINK")
  set(_map_USEFUL_ERRORS "")
  set(_map_COMPLEX_MP "YADE_COMPLEX_MP")
  set(_map_VTK "YADE_VTK")
  set(_map_OPENMP "YADE_OPENMP")
  set(_map_GTS "YADE_GTS")
  set(_map_QT5 "YADE_OPENGL;YADE_QT5;QT_NO_KEYWORDS")
  set(_map_CGAL "YADE_CGAL;CGAL_DISABLE_ROUNDING_MATH_CHECK")
  set(_map_PFVFLOW "FLOW_ENGINE")
  set(_map_LINSOLV "LINSOLV")
  set(_map_MPI "YADE_MPI")
  set(_map_TWOPHASEFLOW "TWOPHASEFLOW")
  set(_map_LS_DEM "YADE_LS_DEM")
  set(_map_FEMLIKE "YADE_FEM")
  set(_map_GL2PS "YADE_GL2PS")
  set(_map_LBMFLOW "LBM_ENGINE")
  set(_map_THERMAL "THERMAL")
  set(_map_PARTIALSAT "PARTIALSAT")
  set(_map_POTENTIAL_PARTICLES "YADE_POTENTIAL_PARTICLES")
  set(_map_VECTORIZE "")

  set(_defs "MAX_LOG_LEVEL=5;YADE_REAL_BIT=64;YADE_REAL_DEC=15;YADE_ODEINT")
  set(_opts "")
  foreach(_f IN LISTS _features)
    if(NOT DEFINED _map_${_f})
      message(FATAL_ERROR "YADE feature '${_f}' has no known ABI mapping in cmake/YadeAbi.cmake; "
                          "add it from YADE's CMakeLists.txt before building.")
    endif()
    list(APPEND _defs ${_map_${_f}})
  endforeach()
  if(NOT "VECTORIZE" IN_LIST _features)
    list(APPEND _defs EIGEN_DONT_VECTORIZE EIGEN_DONT_ALIGN EIGEN_DISABLE_UNALIGNED_ARRAY_ASSERT)
  endif()
  if("OPENMP" IN_LIST _features)
    list(APPEND _opts -fopenmp)
  endif()
  if("CGAL" IN_LIST _features)
    list(APPEND _opts -frounding-math)
  endif()
  set(YADE_FEATURES "${_features}" PARENT_SCOPE)
  set(${OUT_DEFS} "${_defs}" PARENT_SCOPE)
  set(${OUT_OPTS} "${_opts}" PARENT_SCOPE)
endfunction()
