# A project outside shade's tree that uses the installed package.
cmake_minimum_required(VERSION 3.25)
project(shade_downstream LANGUAGES CXX)
find_package(shade CONFIG REQUIRED)
add_executable(downstream main.cpp)
target_link_libraries(downstream PRIVATE shade::shade)
