# A tiny project that uses an installed mpe through find_package(mpe).
cmake_minimum_required(VERSION 3.25)
project(mpe_consumer LANGUAGES CXX)
find_package(mpe REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE mpe::mpe)
