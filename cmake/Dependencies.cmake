# Third-party packages, all from Debian 12 (see ../shared/DEPENDENCIES.md for the traps).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(embree 3 REQUIRED)
find_package(nanoflann REQUIRED)
find_package(assimp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(fcl REQUIRED)
find_package(ompl REQUIRED)
find_package(urdfdom REQUIRED)
# OpenCASCADE 7.6 (libocct-data-exchange-dev, libocct-modeling-algorithms-dev): variables, no
# targets; only the cad stage links it (PRIVATE). The toolkits it uses:
find_package(OpenCASCADE REQUIRED)
set(SIGHTLINE_OCCT_LIBRARIES TKSTEP TKIGES TKXSBase TKShHealing TKMesh TKBO TKPrim TKTopAlgo
    TKGeomAlgo TKBRep TKGeomBase TKG3d TKG2d TKMath TKernel)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CBC REQUIRED IMPORTED_TARGET cbc osi-clp)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
find_package(Open3D REQUIRED)  # libopen3d-dev 0.16: ICP of the check stage only (docs/scan.md)
if(SIGHTLINE_BUILD_BASELINES)
  find_package(VTK 9 REQUIRED COMPONENTS CommonCore CommonDataModel FiltersCore)
endif()
if(SIGHTLINE_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(SIGHTLINE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

# Helper: sightline_include_root(NAME OUT): a folder holding only include/sightline/NAME (a link).
function(sightline_include_root name out)
  set(root ${CMAKE_BINARY_DIR}/include_roots/${name})
  if(NOT EXISTS ${root}/sightline/${name})
    file(MAKE_DIRECTORY ${root}/sightline)
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/include/sightline/${name} ${root}/sightline/${name}
         SYMBOLIC)
  endif()
  set(${out} ${root} PARENT_SCOPE)
endfunction()

# Helper: sightline_add_stage(NAME SOURCES... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
function(sightline_add_stage name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(sightline_${name} STATIC ${ARG_SOURCES})
  # Layering enforced by the build: each stage exports an include root holding only its own
  # headers (a link to include/sightline/<name>), so a stage, test or app sees the headers of the
  # stages it links (and their public dependencies) and an include of an undeclared stage fails
  # to compile. docs/architecture.md.
  sightline_include_root(${name} root)
  target_include_directories(sightline_${name} PUBLIC ${root} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(sightline_${name} PUBLIC Eigen3::Eigen ${ARG_PUBLIC_DEPS}
                                          PRIVATE sightline_warnings ${ARG_PRIVATE_DEPS})
  set_target_properties(sightline_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# Helper: sightline_add_test(NAME SOURCES... DEPS ...) -> a gtest executable registered with ctest.
function(sightline_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} sightline_testing GTest::gtest_main GTest::gmock
                                        sightline_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()
