# The Python module: _sightline (pybind11) placed beside the pure-Python package sightline, so
# build/<type>/python/ is importable: PYTHONPATH=build/release/python /usr/bin/python3.
pybind11_add_module(_sightline MODULE src/module.cpp)
target_link_libraries(_sightline PRIVATE sightline_pipeline sightline_viewer sightline_warnings)
target_compile_definitions(_sightline PRIVATE SIGHTLINE_VERSION="${PROJECT_VERSION}")
# pybind11 links with -flto; let gcc pick the LTRANS job count (no "serial compilation" warning).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_link_options(_sightline PRIVATE -flto=auto)
endif()
set(SIGHTLINE_PYTHON_DIR ${CMAKE_CURRENT_BINARY_DIR})
set_target_properties(_sightline PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${SIGHTLINE_PYTHON_DIR}/sightline)

# The package's Python files, copied at build time (and again whenever they change).
set(SIGHTLINE_PY_FILES sightline/__init__.py sightline/__init__.pyi sightline/py.typed
                       sightline/batch.py)
set(copied)
foreach(f IN LISTS SIGHTLINE_PY_FILES)
  add_custom_command(OUTPUT ${SIGHTLINE_PYTHON_DIR}/${f}
                     COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${f}
                             ${SIGHTLINE_PYTHON_DIR}/${f}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${f})
  list(APPEND copied ${SIGHTLINE_PYTHON_DIR}/${f})
endforeach()
add_custom_target(sightline_python_files ALL DEPENDS ${copied})
add_dependencies(_sightline sightline_python_files)

if(SIGHTLINE_BUILD_TESTS)
  file(GLOB SIGHTLINE_PY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(t IN LISTS SIGHTLINE_PY_TESTS)
    get_filename_component(name ${t} NAME_WE)
    add_test(NAME python.${name}
             COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t}
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(python.${name} PROPERTIES TIMEOUT 600 ENVIRONMENT
      "PYTHONPATH=${SIGHTLINE_PYTHON_DIR};SIGHTLINE_CLI=$<TARGET_FILE:sightline>;SIGHTLINE_DATA_DIR=${PROJECT_SOURCE_DIR}/data;SIGHTLINE_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endforeach()
  # The example runs (the cup at 3 mm) and saves its plan.
  add_test(NAME python.example_plan_part
           COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/plan_part.py --delta 3mm -q
                   -o ${CMAKE_CURRENT_BINARY_DIR}/example_plan.json)
  set_tests_properties(python.example_plan_part PROPERTIES TIMEOUT 300
                       ENVIRONMENT "PYTHONPATH=${SIGHTLINE_PYTHON_DIR}")
endif()
