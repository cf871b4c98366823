cmake_minimum_required(VERSION 3.18)
project(trisect LANGUAGES CXX)

# One build serves three consumers: the Python extension (scikit-build-core), the C++ unit
# tests (CTest) and the Verilator co-simulation harnesses, which link trisect_model.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# The model's bits depend on every operation being rounded separately: no contraction into
# FMA, no fast-math, ever.
add_compile_options(-Wall -Wextra -Wpedantic -ffp-contract=off -fno-fast-math)

option(TRISECT_TESTS "Build the C++ unit tests" OFF)
# scikit-build-core defines SKBUILD (its value is a version number, not a CMake boolean).
if(DEFINED SKBUILD)
  set(trisect_python_default ON)
else()
  set(trisect_python_default OFF)
endif()
option(TRISECT_PYTHON "Build the Python extension" ${trisect_python_default})

file(GLOB MODEL_SRC CONFIGURE_DEPENDS cpp/model/*.cpp)
add_library(trisect_model STATIC ${MODEL_SRC})
target_include_directories(trisect_model PUBLIC cpp generated)

file(GLOB CORE_SRC CONFIGURE_DEPENDS cpp/bvh/*.cpp cpp/render/*.cpp cpp/sim/*.cpp)
find_package(Threads REQUIRED)
add_library(trisect_core STATIC ${CORE_SRC})
target_link_libraries(trisect_core PUBLIC trisect_model Threads::Threads)

if(TRISECT_PYTHON)
  find_package(Python 3.10 COMPONENTS Interpreter Development.Module REQUIRED)
  execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
  find_package(nanobind CONFIG REQUIRED)
  file(GLOB PY_SRC CONFIGURE_DEPENDS cpp/python/*.cpp)
  nanobind_add_module(_core NB_STATIC ${PY_SRC})
  target_link_libraries(_core PRIVATE trisect_core)
  install(TARGETS _core LIBRARY DESTINATION trisect)
endif()

if(TRISECT_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  file(GLOB TEST_SRC CONFIGURE_DEPENDS tests/cpp/*.cpp)
  foreach(src ${TEST_SRC})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE trisect_core GTest::gtest_main)
    add_test(NAME ${name} COMMAND ${name})
  endforeach()
endif()
