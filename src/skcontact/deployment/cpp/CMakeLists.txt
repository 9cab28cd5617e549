# The skcontact C++ runtime: a deployment bundle's contact classifier, one sample at a time.
#
#   cmake -S "$(python -c 'import skcontact.deployment as d; print(d.cpp_dir())')" -B build
#   cmake --build build -j && ctest --test-dir build
#
# Options: SKCONTACT_WITH_TORCH (AUTO: libtorch for "torchscript" nodes when Torch is found,
# e.g. through the torch wheel of the Python on PATH), SKCONTACT_NATIVE_ARCH (-march=native),
# SKCONTACT_BUILD_TESTS, SKCONTACT_BUILD_TOOLS (skcontact-replay).
cmake_minimum_required(VERSION 3.16)
project(skcontact_runtime VERSION 0.2.0 LANGUAGES C CXX)

set(SKCONTACT_WITH_TORCH AUTO CACHE STRING
    "Run \"torchscript\" nodes through libtorch: AUTO (when Torch is found), ON or OFF")
set_property(CACHE SKCONTACT_WITH_TORCH PROPERTY STRINGS AUTO ON OFF)
option(SKCONTACT_NATIVE_ARCH "Compile for this machine's CPU (-march=native)" OFF)
option(SKCONTACT_BUILD_TESTS "Build the ctest tests" ON)
option(SKCONTACT_BUILD_TOOLS "Build skcontact-replay" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
include(GNUInstallDirs)
# an installed library keeps finding libtorch where it was linked; the installed tool finds
# the library beside it
set(CMAKE_INSTALL_RPATH_USE_LINK_PATH ON)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

# -- libtorch (optional) ---------------------------------------------------------------------
set(SKCONTACT_HAS_TORCH OFF CACHE INTERNAL "libtorch found and used")
if(NOT SKCONTACT_WITH_TORCH STREQUAL "OFF")
  find_package(Torch QUIET)
  if(NOT Torch_FOUND)
    # the torch wheel of the Python on PATH (or Python3_EXECUTABLE) ships TorchConfig.cmake
    if(Python3_EXECUTABLE)
      set(_skcontact_python "${Python3_EXECUTABLE}")
    else()
      find_program(_skcontact_python NAMES python3 python)
    endif()
    if(_skcontact_python)
      execute_process(
        COMMAND "${_skcontact_python}" -c "import torch.utils; print(torch.utils.cmake_prefix_path)"
        OUTPUT_VARIABLE _skcontact_torch_prefix OUTPUT_STRIP_TRAILING_WHITESPACE
        RESULT_VARIABLE _skcontact_torch_rc ERROR_QUIET)
      if(_skcontact_torch_rc EQUAL 0 AND EXISTS "${_skcontact_torch_prefix}")
        list(APPEND CMAKE_PREFIX_PATH "${_skcontact_torch_prefix}")
        find_package(Torch QUIET)
      endif()
    endif()
  endif()
  if(Torch_FOUND)
    set(SKCONTACT_HAS_TORCH ON CACHE INTERNAL "libtorch found and used")
  elseif(SKCONTACT_WITH_TORCH STREQUAL "ON")
    message(FATAL_ERROR "SKCONTACT_WITH_TORCH=ON but Torch was not found: set CMAKE_PREFIX_PATH to "
                        "$(python -c 'import torch.utils; print(torch.utils.cmake_prefix_path)')")
  endif()
endif()
message(STATUS "skcontact runtime: torchscript nodes ${SKCONTACT_HAS_TORCH}")

# -- the library -----------------------------------------------------------------------------
set(_skcontact_sources src/json.cpp src/model.cpp src/vote.cpp src/exit.cpp src/cascade.cpp
                        src/runtime.cpp src/c_api.cpp)
if(SKCONTACT_HAS_TORCH)
  list(APPEND _skcontact_sources src/torchscript.cpp)
else()
  list(APPEND _skcontact_sources src/torchscript_missing.cpp)
endif()
add_library(skcontact_runtime SHARED ${_skcontact_sources})
add_library(skcontact::runtime ALIAS skcontact_runtime)
target_include_directories(skcontact_runtime
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(skcontact_runtime PUBLIC cxx_std_17)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  # one rounding per operation, as torch / numpy compute (no fused multiply-add)
  target_compile_options(skcontact_runtime PRIVATE -Wall -Wextra -ffp-contract=off)
  if(SKCONTACT_NATIVE_ARCH)
    target_compile_options(skcontact_runtime PRIVATE -march=native)
  endif()
endif()
if(SKCONTACT_HAS_TORCH)
  target_link_libraries(skcontact_runtime PRIVATE ${TORCH_LIBRARIES})
endif()
set_target_properties(skcontact_runtime PROPERTIES OUTPUT_NAME skcontact_runtime EXPORT_NAME runtime
                      VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})

if(SKCONTACT_BUILD_TOOLS)
  add_executable(skcontact-replay tools/replay.cpp)
  target_include_directories(skcontact-replay PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(skcontact-replay PRIVATE skcontact_runtime)
endif()

# -- find_package(skcontact) from the build tree or an installation --------------------------
include(CMakePackageConfigHelpers)
install(TARGETS skcontact_runtime EXPORT skcontactTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(SKCONTACT_BUILD_TOOLS)
  install(TARGETS skcontact-replay RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT skcontactTargets NAMESPACE skcontact:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/skcontact)
export(EXPORT skcontactTargets NAMESPACE skcontact:: FILE ${CMAKE_CURRENT_BINARY_DIR}/skcontactTargets.cmake)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/skcontactConfig.cmake
     "include(\"\${CMAKE_CURRENT_LIST_DIR}/skcontactTargets.cmake\")\n")
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/skcontactConfigVersion.cmake
                                 COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/skcontactConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/skcontactConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/skcontact)

# -- tests ---------------------------------------------------------------------------------
if(SKCONTACT_BUILD_TESTS)
  enable_testing()
  # one classifier (a Hydra's sliding vote) and an exit cascade (three Hydras, a recall guard)
  set(_skcontact_bundle ${CMAKE_CURRENT_SOURCE_DIR}/tests/data/hydra_bundle)
  set(_skcontact_cascade ${CMAKE_CURRENT_SOURCE_DIR}/tests/data/cascade_bundle)
  add_executable(skcontact-test-no-allocation tests/test_no_allocation.cpp)
  target_link_libraries(skcontact-test-no-allocation PRIVATE skcontact_runtime ${CMAKE_DL_LIBS})
  set_target_properties(skcontact-test-no-allocation PROPERTIES ENABLE_EXPORTS ON)
  add_test(NAME no_allocation_in_update COMMAND skcontact-test-no-allocation ${_skcontact_bundle})
  add_test(NAME no_allocation_in_cascade_update COMMAND skcontact-test-no-allocation
           ${_skcontact_cascade})
  add_executable(skcontact-test-cascade-rule tests/test_cascade_rule.cpp)
  target_include_directories(skcontact-test-cascade-rule PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(skcontact-test-cascade-rule PRIVATE skcontact_runtime)
  add_test(NAME cascade_rule COMMAND skcontact-test-cascade-rule)
  add_executable(skcontact-test-c-api tests/test_c_api.c)
  target_link_libraries(skcontact-test-c-api PRIVATE skcontact_runtime m)
  add_test(NAME c_api COMMAND skcontact-test-c-api ${_skcontact_bundle})
  add_test(NAME c_api_cascade COMMAND skcontact-test-c-api ${_skcontact_cascade})
  if(SKCONTACT_BUILD_TOOLS)
    add_test(NAME golden_replay COMMAND skcontact-replay --check ${_skcontact_bundle})
    add_test(NAME cascade_golden_replay COMMAND skcontact-replay --check ${_skcontact_cascade})
    # the bad stream as 1 kHz robot states (the dropped ticks NaN): the same decisions
    add_test(NAME robot_rate_replay COMMAND skcontact-replay --robot-rate --quiet
             --golden ${_skcontact_bundle}/golden/decisions_001.csv
             ${_skcontact_bundle} ${_skcontact_bundle}/golden/stream_001.csv)
  endif()
endif()
