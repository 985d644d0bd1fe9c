# Every dependency is a Debian package found on the system (scripts/install-deps.sh installs
# them); nothing is vendored or downloaded at build time.
find_package(TBB REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(embree 3 REQUIRED)
find_package(PNG REQUIRED)
find_package(CLI11 REQUIRED)
# Debian's libstb-dev ships the headers and libstb.so with the implementations compiled in.
find_path(SHADE_STB_INCLUDE_DIR stb/stb_image_write.h REQUIRED)
find_library(SHADE_STB_LIBRARY stb REQUIRED)
