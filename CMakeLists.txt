cmake_minimum_required(VERSION 3.16)
# C is enabled because Debian's VTK 9.1 pulls MPI::MPI_C into its link interface.
project(vrcm VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Virtual Remote Center of Motion needle placement station")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(VRCM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VRCM_FUZZ "Build the libFuzzer targets (clang; scripts/dev.sh fuzz)" OFF)
option(VRCM_WERROR "Treat warnings as errors" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

# Warnings for our own targets only (third-party headers are included as SYSTEM).
add_library(vrcm_warnings INTERFACE)
target_compile_options(vrcm_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(VRCM_WERROR)
  target_compile_options(vrcm_warnings INTERFACE -Werror)
endif()
# Sanitizers (scripts/dev.sh sanitize): ASan, UBSan and float-cast-overflow (a double that
# does not fit the integer it is cast to, which -fsanitize=undefined leaves out), every finding
# fatal.
set(VRCM_SANITIZERS address,undefined,float-cast-overflow)
if(VRCM_SANITIZE)
  add_compile_options(-fsanitize=${VRCM_SANITIZERS} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${VRCM_SANITIZERS} -fno-sanitize-recover=all)
endif()
# Fuzzing (tests/fuzz, scripts/dev.sh fuzz): the code instrumented for libFuzzer, with the same
# sanitizers.
if(VRCM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "VRCM_FUZZ needs clang (CXX=clang++-14): libFuzzer is part of clang")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,${VRCM_SANITIZERS} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${VRCM_SANITIZERS} -fno-sanitize-recover=all)
endif()

# ---- dependencies ----------------------------------------------------------
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(Qt5 5.15 REQUIRED COMPONENTS Core Gui Widgets Charts Test)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)

# Debian's VTK 9.1 names MPI::MPI_C in its link interface without needing it.
if(NOT TARGET MPI::MPI_C)
  add_library(MPI::MPI_C INTERFACE IMPORTED)
endif()
find_package(VTK 9 REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonTransforms FiltersSources FiltersCore FiltersGeneral
  RenderingCore RenderingOpenGL2 RenderingAnnotation RenderingFreeType RenderingImage
  InteractionStyle InteractionWidgets GUISupportQt IOImage ImagingCore)

# OpenIGTLink defines no imported target; make one (and do not include its USE_FILE).
find_package(OpenIGTLink REQUIRED)
find_library(OPENIGTLINK_LIBRARY NAMES OpenIGTLink HINTS ${OpenIGTLink_LIBRARY_DIRS} REQUIRED)
add_library(vrcm::OpenIGTLink UNKNOWN IMPORTED)
set_target_properties(vrcm::OpenIGTLink PROPERTIES
  IMPORTED_LOCATION "${OPENIGTLINK_LIBRARY}"
  INTERFACE_INCLUDE_DIRECTORIES "${OpenIGTLink_INCLUDE_DIRS}")

# ITK 5.2 (with GDCM) reads and writes the medical volumes; only vrcm_images (devices/images)
# includes its headers (docs/images.md).
find_package(ITK 5.2 REQUIRED COMPONENTS ITKCommon ITKIOImageBase ITKIONRRD ITKIONIFTI ITKIOMeta
  ITKIOGDCM ITKGDCM)
set(VRCM_ITK_INCLUDE_DIRS ${ITK_INCLUDE_DIRS})
list(REMOVE_ITEM VRCM_ITK_INCLUDE_DIRS /usr/include)  # -isystem /usr/include breaks #include_next
list(REMOVE_DUPLICATES VRCM_ITK_INCLUDE_DIRS)

find_package(GTest REQUIRED)
find_package(benchmark QUIET)

set(CMAKE_AUTOMOC OFF)
set(VRCM_RESOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/resources")

add_subdirectory(control)
add_subdirectory(devices)
add_subdirectory(render)
add_subdirectory(widgets)
add_subdirectory(app)

enable_testing()
add_subdirectory(tests)
add_subdirectory(bench)

# control/ is the science: it must never link Qt or VTK.
get_target_property(_control_links vrcm_control LINK_LIBRARIES)
foreach(_lib IN LISTS _control_links)
  if(_lib MATCHES "Qt|VTK|vtk")
    message(FATAL_ERROR "vrcm_control must not link ${_lib}: control/ is plain C++ and Eigen")
  endif()
endforeach()
