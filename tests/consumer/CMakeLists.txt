# A project outside meshlod's tree that uses only the installed package: proves find_package(meshlod) works.
cmake_minimum_required(VERSION 3.25)
project(meshlod_consumer LANGUAGES CXX)
find_package(meshlod 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE meshlod::meshlod)
