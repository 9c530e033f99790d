# Every third-party package, found once at the top so that all directories see the
# imported targets. Debian 12 package names are in packaging/install-deps.sh.

find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(TIFF 4.5 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(TBB REQUIRED)
# Debian ships OpenVDB's find module (and the modules it needs) in its own folder.
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)
# Only the modules segmentation and registration use; ITK stays inside
# core/src/segment/segmentation.cpp and core/src/track/registration.cpp.
find_package(ITK 5.2 REQUIRED COMPONENTS ITKCommon ITKDistanceMap ITKMathematicalMorphology
                                        ITKWatersheds ITKConnectedComponents ITKLabelMap
                                        ITKRegistrationMethodsv4 ITKMetricsv4 ITKOptimizersv4
                                        ITKTransform)
# Debian's ITK 5.2 was built with GCC, and its compiler-detection header knows no other
# compiler ("Unsupported compiler"). Clang (the fuzz preset) reads a copy of it that takes
# clang for the GCC it imitates; core/CMakeLists.txt adds it to the files that include ITK.
set(BURROW_ITK_CLANG_OPTIONS "")
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  find_file(BURROW_ITK_DETECTION_HEADER itk_compiler_detection.h PATHS ${ITK_INCLUDE_DIRS}
            NO_DEFAULT_PATH REQUIRED)
  get_filename_component(itk_include_dir ${BURROW_ITK_DETECTION_HEADER} DIRECTORY)
  file(READ ${BURROW_ITK_DETECTION_HEADER} itk_detection)
  set(gnu_only "#  if ITK_COMPILER_IS_GNU\n\n#    include \"compilers/ITK_COMPILER_INFO_GNU_CXX.h\"")
  set(gnu_or_clang "#  if ITK_COMPILER_IS_GNU || ITK_COMPILER_IS_Clang\n\n#    include \"${itk_include_dir}/compilers/ITK_COMPILER_INFO_GNU_CXX.h\"")
  string(FIND "${itk_detection}" "${gnu_only}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "${BURROW_ITK_DETECTION_HEADER} is not the one expected; clang cannot use it")
  endif()
  string(REPLACE "${gnu_only}" "${gnu_or_clang}" itk_detection "${itk_detection}")
  set(itk_for_clang ${CMAKE_BINARY_DIR}/itk-for-clang/itk_compiler_detection.h)
  file(WRITE ${itk_for_clang} "${itk_detection}")
  # The copy's include guard keeps ITK's own out; a GCC 10 version passes its checks (from 11 glibc uses attributes clang lacks).
  set(BURROW_ITK_CLANG_OPTIONS -include ${itk_for_clang} -fgnuc-version=10)
endif()

if(BURROW_BUILD_UI)
  find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets OpenGL OpenGLWidgets Charts Test)
  # List components explicitly: asking for none (or the Qt ones) makes VTK look for Qt5.
  find_package(VTK 9.1 REQUIRED COMPONENTS
    CommonCore CommonDataModel CommonExecutionModel CommonColor
    FiltersCore FiltersSources FiltersGeneral FiltersGeometry
    ImagingCore IOImage InteractionStyle InteractionWidgets
    RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation)
  # Off-screen rendering opens the X display itself (scene/virtual_display.cpp).
  find_package(X11 REQUIRED)
endif()

if(BURROW_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(BURROW_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
