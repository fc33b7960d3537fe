# ipsim — switched-circuit netlist solver for shipboard integrated power systems.
cmake_minimum_required(VERSION 3.18)
project(ipsim VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
add_compile_options(-Wall -Wextra)
add_compile_definitions(_POSIX_C_SOURCE=200809L IPSIM_VERSION="${PROJECT_VERSION}")

option(IPSIM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(IPSIM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# libFuzzer target for the netlist front end (tests/fuzz/): clang only.  The
# whole engine is instrumented for coverage, ASan and UBSan (every UBSan
# report aborts, so the fuzzer counts it as a crash).
option(IPSIM_FUZZ "Build the libFuzzer target tests/fuzz/fuzz_netlist (clang)" OFF)
if(IPSIM_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "IPSIM_FUZZ needs clang (cmake -DCMAKE_C_COMPILER=clang)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# --- dependencies, as Debian's libsuitesparse-dev and libsundials-dev install them
find_path(KLU_INCLUDE_DIR klu.h PATH_SUFFIXES suitesparse REQUIRED)
foreach(lib klu amd colamd btf suitesparseconfig)
  find_library(${lib}_LIBRARY NAMES ${lib} REQUIRED)
  list(APPEND SUITESPARSE_LIBRARIES ${${lib}_LIBRARY})
endforeach()
find_path(SUNDIALS_INCLUDE_DIR ida/ida.h REQUIRED)
foreach(lib sundials_ida sundials_nvecserial sundials_sunmatrixsparse)
  find_library(${lib}_LIBRARY NAMES ${lib} REQUIRED)
  list(APPEND SUNDIALS_LIBRARIES ${${lib}_LIBRARY})
endforeach()
# cairo draws --plot's PNG, SVG and PDF (Debian: libcairo2-dev)
find_path(CAIRO_INCLUDE_DIR cairo.h PATH_SUFFIXES cairo REQUIRED)
find_library(CAIRO_LIBRARY NAMES cairo REQUIRED)
find_library(FONTCONFIG_LIBRARY NAMES fontconfig REQUIRED) # its caches are released after a plot
file(READ ${SUNDIALS_INCLUDE_DIR}/sundials/sundials_config.h _sunconfig)
string(REGEX MATCH "SUNDIALS_VERSION_MAJOR ([0-9]+)" _m "${_sunconfig}")
if(NOT CMAKE_MATCH_1 EQUAL 6)
  message(FATAL_ERROR "ipsim needs SUNDIALS 6.x (found major version '${CMAKE_MATCH_1}')")
endif()

# --- the engine library: everything under src/ but the command line
file(GLOB IPSIM_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_SOURCE_DIR}/src/util/*.c ${CMAKE_SOURCE_DIR}/src/netlist/*.c
     ${CMAKE_SOURCE_DIR}/src/circuit/*.c ${CMAKE_SOURCE_DIR}/src/elements/*.c
     ${CMAKE_SOURCE_DIR}/src/solver/*.c ${CMAKE_SOURCE_DIR}/src/analysis/*.c
     ${CMAKE_SOURCE_DIR}/src/stochastic/*.c
     ${CMAKE_SOURCE_DIR}/src/output/*.c)
add_library(ipsimcore STATIC ${IPSIM_SOURCES})
target_include_directories(ipsimcore PUBLIC ${CMAKE_SOURCE_DIR}/src/include ${CMAKE_SOURCE_DIR}/src
                           ${KLU_INCLUDE_DIR} ${SUNDIALS_INCLUDE_DIR} ${CAIRO_INCLUDE_DIR})
target_link_libraries(ipsimcore PUBLIC ${SUNDIALS_LIBRARIES} ${SUITESPARSE_LIBRARIES} ${CAIRO_LIBRARY} ${FONTCONFIG_LIBRARY} m)

# Stochastic analysis over MPI ranks (mpirun -np N ipsim deck.cir); Debian:
# libopenmpi-dev openmpi-bin.  Without it, -j N still uses the local cores.
option(IPSIM_MPI "Build with MPI (Open MPI) for the stochastic analysis" OFF)
if(IPSIM_MPI)
  find_package(MPI REQUIRED COMPONENTS C)
  target_link_libraries(ipsimcore PUBLIC MPI::MPI_C)
  target_compile_definitions(ipsimcore PUBLIC IPSIM_MPI=1)
endif()

add_executable(ipsim src/main.c)
target_link_libraries(ipsim PRIVATE ipsimcore)

if(EXISTS ${CMAKE_SOURCE_DIR}/src/tools/rawstat.c)
  add_executable(rawstat src/tools/rawstat.c)
  target_link_libraries(rawstat PRIVATE ipsimcore)
endif()

install(TARGETS ipsim DESTINATION bin)
install(FILES src/include/ipsim.h DESTINATION include)

enable_testing()
add_subdirectory(tests)
if(IPSIM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
