# Every third-party dependency, found once. Light ones are used by the decoder
# side; VTK, ITK and Qt only by volume/, app/, ui/, bench/.
find_package(ZLIB REQUIRED)
find_package(zstd REQUIRED)
find_package(PNG REQUIRED)
find_package(TBB REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)

# Image files: depth as EXR (OpenEXR), Fig. 6's JPEG and GIF (libjpeg-turbo, giflib). OpenImageIO
# only in bench/ (its 260 libraries took 0.3 s to load in every ibrac process).
find_package(OpenEXR CONFIG REQUIRED)
find_package(JPEG REQUIRED)
find_package(GIF REQUIRED)
find_package(OpenImageIO REQUIRED)
# Debian's OIIO config lists a missing /usr/include/opencv4 (ENVIRONMENT.md pitfall 9).
get_target_property(_oiio_inc OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
if(_oiio_inc)
  list(FILTER _oiio_inc EXCLUDE REGEX "opencv4")
  set_target_properties(OpenImageIO::OpenImageIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_oiio_inc}")
endif()

find_package(ITK 5.2 REQUIRED COMPONENTS ITKCommon ITKIOImageBase ITKIONIFTI ITKIONRRD ITKIOMeta
             ITKIOGDCM ITKGDCM ITKIOVTK)
# Qt before VTK: VTK's imported targets are all made by the first find_package(VTK), and
# VTK::GUISupportQt's link interface names Qt5::OpenGL.
find_package(Qt5 5.15 REQUIRED COMPONENTS Gui Widgets Charts OpenGL)
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML IOImage IOGeometry IOPLY
             IOLegacy FiltersCore FiltersGeneral
             RenderingCore RenderingVolume RenderingVolumeOpenGL2 RenderingOpenGL2 InteractionStyle
             GUISupportQt)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavcodec libavformat libavutil libswscale)
# Asio is header-only with no CMake config (ENVIRONMENT.md pitfall 10).
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED)  # TLS for the remote protocol, through asio::ssl
add_library(asio_standalone INTERFACE)
target_compile_definitions(asio_standalone INTERFACE ASIO_STANDALONE)
target_link_libraries(asio_standalone INTERFACE Threads::Threads)
# libaom: the video coding's AV1 encoder and decoder (codec/av1_coder.cc, the decoder side too).
pkg_check_modules(AOM REQUIRED IMPORTED_TARGET aom)
pkg_check_modules(DAV1D REQUIRED IMPORTED_TARGET dav1d)  # the fast AV1 decoder (codec/dav1d_decoder.h)
pkg_check_modules(HWY REQUIRED IMPORTED_TARGET libhwy)  # Highway: SIMD with runtime dispatch
# JPEG XL 0.7 (lossless I-frame planes of the paper coding); its threads come from TBB.
pkg_check_modules(JXL REQUIRED IMPORTED_TARGET libjxl)
# CharLS (JPEG-LS near-lossless): the error-bounded mode's baseline in `ibrac compare`.
pkg_check_modules(CHARLS REQUIRED IMPORTED_TARGET charls)
# Embree 3: R_M's surfaces (volume/surface_tracer.cc only); target `embree`.
find_package(embree 3 REQUIRED)
