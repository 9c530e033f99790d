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
