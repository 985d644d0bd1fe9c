# Every dependency is a Debian package found on the system (scripts/install-deps.sh installs
# them); nothing is vendored or downloaded at build time.
find_package(TBB REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(embree 3 REQUIRED)
find_package(PNG REQUIRED)
find_package(assimp REQUIRED)
find_package(draco REQUIRED)
find_package(nlohmann_json REQUIRED) # tinygltf's JSON parser
# tinygltf: Debian's header, compiled in src/io/model_gltf.cpp with Draco enabled (Debian's own
# libtinygltf.so is built without it).
find_path(SHADE_TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)
find_package(CLI11 REQUIRED)
# Debian's libstb-dev ships the headers and libstb.so with the implementations compiled in.
find_path(SHADE_STB_INCLUDE_DIR stb/stb_image_write.h REQUIRED)
find_library(SHADE_STB_LIBRARY stb REQUIRED)
